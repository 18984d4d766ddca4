"""``motionid validate walking`` and the gait branch of ``motionid identify`` (SPEC §8).

``register(sub)`` adds a ``validate`` command whose only sub-command is ``walking``; when another
module also needs ``validate``, create the group once and call
``register_walking(validate_subparsers)`` instead. ``cmd_identify_gait(args)`` runs
``motionid identify RECORDING --plant gait --controller foot-placement``.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np

from motionid import cli_types
from motionid.errors import MotionIdError


def _printer(label: str):
    def progress(done: int, total: int, sol) -> None:
        p = ", ".join(f"{k} {v:.4g}" for k, v in sol.parameters.items())
        print(f"{label}: start {done}/{total} (seed {sol.seed}) {sol.status}, {sol.iterations} "
              f"iterations, {sol.seconds:.1f} s, objective {sol.objective:.4g}; {p}", flush=True)
    return progress


def _summary(result: dict) -> None:
    print(f"status {result['status']}; R^2 {result['r2']}; {result['agreeing_starts']}/"
          f"{len(result['starts'])} starts within 5 % of the best")
    for n, v in (result["parameters"] or {}).items():
        sp = result["spread"].get(n, {}).get("percent", float("nan"))
        print(f"  {n:<14}{v:>12.4f}  spread {sp:6.2f} %  {result['parameter_units'][n]}")


def cmd_identify_gait(args: argparse.Namespace) -> int:
    """``motionid identify RECORDING --plant gait --controller foot-placement``."""
    from motionid.cli import solver_options_from_args
    from motionid.walking.identify import identify_walking
    from motionid.walking.recording import read_walking_csv

    if getattr(args, "controller", "foot-placement") != "foot-placement":
        raise MotionIdError(f"--plant gait works with --controller foot-placement, got "
                            f"{args.controller!r}")
    if getattr(args, "start_from", None):
        raise MotionIdError("--start-from works with the standing plant only")
    rec = read_walking_csv(args.recording)
    res = identify_walking(rec, starts=10 if args.starts is None else args.starts, seed=args.seed,
                           window=tuple(args.window) if args.window else None,
                           solver_options=solver_options_from_args(args),
                           progress=_printer("foot-placement"))
    path = res.save(args.output)
    _summary(res.to_dict(trajectories=False))
    print(f"wrote {path}")
    if getattr(args, "plot", None):
        from motionid.report.walking_figures import plot_angles

        print(f"wrote {plot_angles(res.to_dict(), args.plot)}")
    return 0 if res.best is not None else 1


def run_validation(speed: float = 1.2, duration: float = 10.0, starts: int = 10, seed: int = 0,
                   noise_deg: float = 0.5, max_iter: int = 1500, progress=None) -> tuple[dict, dict, object]:
    """Synthetic walking with a known controller, then its identification (items 3-4).

    Returns the validation record (``true``, ``identified``, ``errors_percent``, ``r2``,
    ``r2_per_angle``, ``starts``, timings), the full identification result dict and the
    generator's info.
    """
    from motionid.walking.identify import identify_walking
    from motionid.walking.synthetic import generate_walking

    rec, info = generate_walking(speed=speed, duration=duration, seed=seed, noise_deg=noise_deg)
    t0 = time.perf_counter()
    res = identify_walking(rec, starts=starts, seed=seed, solver_options={"max_iter": max_iter},
                           progress=progress)
    seconds = time.perf_counter() - t0
    d = res.to_dict()
    true = info["true"]
    ident = d["parameters"] or {}
    out = {
        "speed": speed, "duration": duration, "seed": seed, "noise_deg": noise_deg,
        "true": true, "identified": ident,
        "errors_percent": {k: 100 * (ident[k] - v) / v for k, v in true.items() if k in ident},
        "r2": d["r2"], "r2_per_angle": d["r2_per_angle"],
        "agreeing_starts": d["agreeing_starts"], "spread": d["spread"], "starts": d["starts"],
        "generation": {"status": info["status"], "iterations": info["iterations"],
                       "seconds": info["seconds"], "nodes": info["nodes"],
                       "rms_from_winter_deg": info["rms_from_winter_deg"]},
        "identification_seconds": seconds,
    }
    return out, d, info


def cmd_validate_walking(args: argparse.Namespace) -> int:
    """``motionid validate walking``: items 3-4 end to end."""
    if args.starts < 1:
        raise MotionIdError(f"--starts must be at least 1, got {args.starts}")
    out, full, info = run_validation(args.speed, args.duration, args.starts, args.seed,
                                     args.noise_deg, args.max_iter, _printer("walking"))
    path = Path(args.output)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(out, indent=1))
    print(f"true {out['true']}\nidentified {out['identified']}\nR^2 {out['r2']}")
    print(f"wrote {path}")
    if args.figures:
        from motionid.report.walking_figures import write_figures

        for f in write_figures(full, args.figures, true=out["true"]):
            print(f"wrote {f}")
    if args.result:
        Path(args.result).write_text(json.dumps(full, indent=1))
        print(f"wrote {args.result}")
    return 0 if np.isfinite(out["r2"] or np.nan) else 1


def register_walking(validate_subparsers) -> None:
    """Add ``walking`` to an existing ``validate`` sub-command group."""
    w = validate_subparsers.add_parser(
        "walking", help="synthetic perturbed walking with a known foot-placement controller, "
        "then its identification",
        description="Generates walking of the 9-DOF gait model under known foot-placement "
        "gains (tracking optimization of Winter's cycle, random belt-speed changes, angle "
        "noise) and identifies the gains from it by multi-start direct collocation.")
    w.add_argument("--speed", type=float, default=1.2, help="belt speed [m/s] [1.2]")
    w.add_argument("--duration", type=float, default=10.0, help="length [s] [10]")
    w.add_argument("--starts", type=int, default=10, help="random starts [10]")
    w.add_argument("--seed", type=cli_types.seed, default=0, help="seed of perturbation, noise, starts [0]")
    w.add_argument("--noise-deg", type=float, default=0.5, help="angle noise std [deg] [0.5]")
    w.add_argument("--max-iter", type=int, default=1500, help="IPOPT iteration limit [1500]")
    w.add_argument("--output", required=True, help="validation JSON")
    w.add_argument("--result", help="also write the full identification result JSON")
    w.add_argument("--figures", help="folder for the PNG figures")
    w.set_defaults(func=cmd_validate_walking)


def register(sub) -> None:
    """Add ``validate`` with the ``walking`` sub-command to the top-level parser's subparsers."""
    v = sub.add_parser("validate", help="end-to-end validations on synthetic data")
    vs = v.add_subparsers(dest="validation", required=True)
    register_walking(vs)
