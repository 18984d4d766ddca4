"""The ``motionid`` command: a thin layer over the library.

Every user error is a :class:`~motionid.errors.MotionIdError`; it is printed as one line and the
command exits with status 2, without a traceback.
"""

from __future__ import annotations

import argparse
import json
import sys
import warnings
from pathlib import Path

from motionid import cli_types
from motionid.errors import MotionIdError, MotionIdWarning
from motionid.progress import start_printer


def _plant_from_args(args, recording):
    from motionid.plants import SegmentParameters, StandingPlant

    if args.segments:
        return StandingPlant(SegmentParameters.from_file(args.segments))
    if args.mass is not None or args.height is not None:
        if args.mass is None or args.height is None:
            raise MotionIdError("give both --mass KG and --height M (or --segments FILE)")
        return StandingPlant(SegmentParameters.from_winter(args.height, args.mass))
    if recording is not None and "segments" in recording.meta:
        return StandingPlant(SegmentParameters(**recording.meta["segments"]))
    raise MotionIdError("no body model: give --segments FILE or --mass KG --height M")


def _prepare(recording, args):
    if args.window is not None:
        recording = recording.window(*args.window)
    if args.filter_hz is not None and args.filter_hz > 0:
        recording = recording.filtered(args.filter_hz)
    return recording


def _assignments(items: list[str] | None, flag: str, strings: bool = False) -> dict:
    """``NAME=VALUE`` items of a repeated ``flag`` as a dictionary, each value read as JSON (a
    number, list, true/false); with ``strings`` a value that is not JSON is kept as text."""
    out = {}
    for item in items or []:
        if "=" not in item:
            raise MotionIdError(f"{flag} expects NAME=VALUE, got {item!r}")
        k, v = item.split("=", 1)
        try:
            out[k] = json.loads(v)
        except json.JSONDecodeError:
            if not strings:
                raise MotionIdError(f"{flag} {k}: {v!r} is not a number, list or "
                                    "JSON value") from None
            out[k] = v
    return out


def _controller_from_args(args, recording=None):
    from motionid.controllers import LookupTable, make_controller

    options = _assignments(getattr(args, "controller_option", None), "--controller-option")
    if args.controller == "table" and recording is not None and "ranges" not in options:
        return LookupTable.for_data(recording, **options)  # the grid spans the data
    return make_controller(args.controller, **options)


def cmd_identify(args) -> int:
    if args.plant == "gait":
        from motionid.cli_walking import cmd_identify_gait

        return cmd_identify_gait(args)
    if args.controller == "foot-placement":
        raise MotionIdError("--controller foot-placement needs --plant gait")
    from motionid.identify import identify
    from motionid.io import read_recording

    rec = _prepare(read_recording(args.recording), args)
    plant = _plant_from_args(args, rec)
    chosen = {k: v for k, v in (("starts", args.starts), ("start_from", args.start_from))
              if v is not None}
    res = identify(
        rec, _controller_from_args(args, rec), plant=plant, **chosen, seed=args.seed,
        workers=args.workers, nodes_per_second=args.nodes_per_second, scheme=args.scheme,
        episodes=args.episodes, process_noise=args.process_noise, noise_seed=args.noise_seed,
        solver_options=solver_options_from_args(args),
        progress=start_printer(args.controller),
    )
    path = res.save(args.output)
    _print_table({args.controller: res.to_dict(trajectories=False)})
    print(f"wrote {path}")
    if args.plot:
        from motionid.report import plot_fit

        print(f"wrote {plot_fit(res.to_dict(), args.plot)}")
    return 0 if res.best is not None else 1


def solver_options_from_args(args) -> dict:
    """``solver_options`` of ``motionid identify``: the iteration and wall-time limits, the
    progress lines (``--progress-every 0`` turns them off) and the checkpoint file."""
    if args.progress_every < 0:
        raise MotionIdError(f"--progress-every must be >= 0 seconds, got {args.progress_every}")
    out = {"max_iter": args.max_iter, "progress_every": args.progress_every or None}
    if args.max_wall_time is not None:
        out["max_wall_time"] = args.max_wall_time
    if getattr(args, "checkpoint", None):
        out["checkpoint"] = args.checkpoint
        out["checkpoint_every"] = args.checkpoint_every
    given = _assignments(getattr(args, "solver_option", None), "--solver-option", strings=True)
    for k in given:
        if k in _SOLVER_FLAGS:
            raise MotionIdError(f"--solver-option {k}: use {_SOLVER_FLAGS[k]} for this setting")
    return {**out, **given}


#: Solver settings that have a flag of their own (``--solver-option`` refuses them).
_SOLVER_FLAGS = {"max_iter": "--max-iter", "max_wall_time": "--max-wall-time",
                 "progress_every": "--progress-every", "checkpoint": "--checkpoint",
                 "checkpoint_every": "--checkpoint-every"}


def _print_table(results: dict[str, dict]) -> None:
    for label, r in results.items():
        print(f"\n{label}: status {r['status']}, RMS ankle {_deg(r, 'ankle')}, hip "
              f"{_deg(r, 'hip')}, total {r['rms_total_deg'] or float('nan'):.3f} deg; "
              f"{r['agreeing_starts']}/{len(r['starts'])} starts within 5 % of the best; "
              f"{sum(s['seconds'] for s in r['starts']):.1f} s of solver time")
        if r["parameters"] is None:
            continue
        units = r["parameter_units"]
        print(f"  {'parameter':<16}{'value':>12}  {'spread %':>9}  unit")
        for n, v in r["parameters"].items():
            sp = r["spread"].get(n, {}).get("percent", float("nan"))
            print(f"  {n:<16}{v:>12.4f}  {sp:>9.2f}  {units[n]}")


def _deg(r: dict, j: str) -> str:
    return "n/a" if not r.get("rms_deg") else f"{r['rms_deg'][j]:.3f} deg"


def cmd_simulate(args) -> int:
    from motionid.controllers import make_controller
    from motionid.demo import TRUE_PARAMETERS, bundled_recording
    from motionid.io import write_csv
    from motionid.simulate import synthetic_recording

    ctrl = make_controller(args.controller)
    params = dict(TRUE_PARAMETERS[args.controller])
    for item in args.param or []:
        if "=" not in item:
            raise MotionIdError(f"--param expects NAME=VALUE, got {item!r}")
        k, v = item.split("=", 1)
        if k not in ctrl.parameter_names:
            raise MotionIdError(f"--param: {ctrl.name} has no parameter {k!r}; "
                                f"it has {', '.join(ctrl.parameter_names)}")
        try:
            params[k] = float(v)
        except ValueError:
            raise MotionIdError(f"--param {k}: {v!r} is not a number") from None
    plant = _plant_from_args(args, bundled_recording())
    rec = synthetic_recording(plant, ctrl, params, duration=args.duration, seed=args.seed,
                              process_noise=args.process_noise, sensor_noise=args.sensor_noise,
                              measurement_noise=args.measurement_noise)
    comment = "synthetic: " + json.dumps({"true_parameters": params, "seed": args.seed,
                                          "segments": plant.segments.to_dict()})
    print(f"wrote {write_csv(rec, args.output, comment=comment)}")
    return 0


def cmd_stability(args) -> int:
    from motionid.controllers import controller_from_dict
    from motionid.io import read_recording
    from motionid.plants import StandingPlant
    from motionid.practical_stability import data_ranges, evaluate_stability, held_out_window

    path = Path(args.result)
    try:
        result = json.loads(path.read_text())
    except (OSError, json.JSONDecodeError) as exc:
        raise MotionIdError(f"{path}: cannot read an identification result ({exc})") from None
    for key in ("controller_config", "plant", "parameters", "problem"):
        if key not in result:
            raise MotionIdError(f"{path}: no {key!r}: not a 'motionid identify' result")
    if result["parameters"] is None:
        raise MotionIdError(f"{path}: the identification has no successful start to evaluate")
    ctrl = controller_from_dict(result["controller_config"])
    plant = StandingPlant.from_dict(result["plant"])
    source = args.recording or result.get("recording", {}).get("source")
    if not source:
        raise MotionIdError(f"{path}: the result names no recording; give --recording FILE")
    rec = read_recording(source)
    if args.filter_hz:
        rec = rec.filtered(args.filter_hz)
    fit = tuple(result["problem"]["window"])
    ranges = data_ranges(rec.window(*fit), plant.coordinate_names)
    held = (rec.window(*args.window) if args.window else
            held_out_window(rec, fit, args.duration))
    print(f"stability of {ctrl.name} from {path.name}: {args.points}^4 grid over the data of "
          f"{fit[0]:.0f}-{fit[1]:.0f} s, {args.duration:.0f} s simulations on "
          f"{held.time[0]:.0f}-{held.time[-1]:.0f} s ...", flush=True)
    report = evaluate_stability(plant, ctrl, result["parameters"], ranges=ranges, held_out=held,
                                points=args.points, duration=args.duration, dt=args.dt,
                                eigen_step=args.eigen_step)
    out = report.to_dict()
    out.update({"controller": ctrl.name, "result": str(path), "fit_window": list(fit)})
    ev = ", ".join(f"{re:.3f}{im:+.3f}i" for re, im in out["upright_eigenvalues"] or [])
    step = out["upright_eigen_step"]
    print(f"upright eigenvalues [1/s]: {ev}"
          + ("" if step is None else f" (delays discretized with {1e3 * step:g} ms steps"
             + ("" if out["upright_eigen_converged"] else ", still moving at the finest step")
             + ")"))
    if not out["grid_eigen_step_agrees"]:
        print(f"warning: the grid's {1e3 * args.eigen_step:g} ms discretization of the delays "
              f"gives another rightmost upright eigenvalue than {1e3 * step:g} ms, so the "
              f"eigenvalue-stable percentage is approximate; --eigen-step {step:g} gives it at "
              "more cost", file=sys.stderr)
    print(f"eigenvalue-stable: {out['eigen_stable_percent']:.1f} % of {out['grid_points']} points;"
          f" practically stable in simulation: {out['forward_stable_percent']:.1f} % "
          f"({out['seconds']:.1f} s)")
    if args.output:
        Path(args.output).parent.mkdir(parents=True, exist_ok=True)
        Path(args.output).write_text(json.dumps(out, indent=1))
        print(f"wrote {args.output}")
    if args.plot:
        from motionid.report.stability_plots import plot_stability

        print(f"wrote {plot_stability(report, args.plot, title=f'{ctrl.name}: practical stability')}")
    return 0


def cmd_validate_standing(args) -> int:
    from motionid.demo import bundled_recording
    from motionid.report.validation_plots import plot_validation
    from motionid.validation import run_standing_validation

    plant = _plant_from_args(args, bundled_recording())
    summary = run_standing_validation(
        args.output, plant, realizations=args.realizations, lengths=args.lengths,
        starts=args.starts, workers=args.workers, nodes_per_second=args.nodes_per_second,
        sensor_noise=args.sensor_noise, seed=args.seed,
        solver_options={"max_iter": args.max_iter, "max_wall_time": args.max_wall_time},
        progress=start_printer,
    )
    print((Path(args.output) / "validation.md").read_text())
    print(f"wrote {plot_validation(summary, Path(args.output) / 'validation.png')}")
    return 0


def cmd_demo(args) -> int:
    from motionid.demo import run_demo

    run_demo(Path(args.output), starts=args.starts, workers=args.workers, quick=args.quick)
    return 0


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of the ``motionid`` command."""
    from motionid.controllers import CONTROLLERS
    from motionid.transcription.schemes import SCHEMES

    ap = argparse.ArgumentParser(prog="motionid", description=(
        "Identify human balance controllers from recordings by closed-loop direct collocation."))
    sub = ap.add_subparsers(dest="command", required=True)

    d = sub.add_parser("demo", help="identify PD and FPD on bundled real and synthetic data")
    d.add_argument("--output", default="motionid-demo", help="output folder [motionid-demo]")
    d.add_argument("--starts", type=int, default=10, help="random starts per problem [10]")
    d.add_argument("--workers", type=int, default=None, help="worker processes [cores]")
    d.add_argument("--quick", action="store_true", help="30 s of real data, 4 starts")
    d.set_defaults(func=cmd_demo)

    def body(p):
        p.add_argument("--segments", help="segment file: 7 numbers (Para_Winter layout) or YAML/JSON")
        p.add_argument("--mass", type=float, help="body mass [kg] (with --height: Winter's table)")
        p.add_argument("--height", type=float, help="body height [m]")

    i = sub.add_parser("identify", help="identify a controller from a recording")
    i.add_argument("recording", help="recording CSV or excerpt folder (JointsGF*/Sway*)")
    i.add_argument("--controller", choices=[*sorted(CONTROLLERS), "foot-placement"], default="pd")
    i.add_argument("--plant", choices=["standing", "gait"], default="standing",
                   help="standing (2-link, platform) or gait (9-DOF walking, belt speed) [standing]")
    i.add_argument("--controller-option", action="append", metavar="NAME=VALUE",
                   help="controller setting, e.g. hidden=8, delays=[0,0.06], max_delay=0.2, "
                        "points=6 (see the controller's docstring)")
    body(i)
    i.add_argument("--window", nargs=2, type=float, metavar=("T0", "T1"), help="time window [s]")
    i.add_argument("--starts", type=int, default=None,
                   help="random starts [10; 0 with --start-from]")
    i.add_argument("--start-from", metavar="RESULT.json",
                   help="start at a simpler law's identified optimum (PD for fpd/table, FPD for "
                        "fpdtd/lsctd/nn/nntd, FPD or NN for nntd), or the same law's result "
                        "with fewer --episodes: its parameters embedded and its states")
    i.add_argument("--seed", type=cli_types.seed, default=0, help="seed of the starts [0]")
    i.add_argument("--workers", type=int, default=None, help="worker processes [cores]")
    i.add_argument("--scheme", choices=sorted(SCHEMES), default="midpoint")
    i.add_argument("--filter-hz", type=cli_types.cutoff_hz, default=6.0,
                   help="zero-lag 2nd-order Butterworth low-pass of the angles [6 Hz; 0: off]")
    i.add_argument("--nodes-per-second", type=float, default=50.0, help="collocation nodes/s [50]")
    i.add_argument("--max-iter", type=int, default=1000, help="IPOPT iteration limit [1000]")
    i.add_argument("--max-wall-time", type=float, default=None,
                   help="wall-time limit of one start [s] [3600 standing, 1800 gait]")
    i.add_argument("--progress-every", type=float, default=60.0,
                   help="during a start, a progress line (iteration, objective, constraint "
                        "violation) at most every this many seconds [60; 0: off]")
    i.add_argument("--checkpoint", metavar="FILE.json",
                   help="write the current iterate to FILE.json every --checkpoint-every "
                        "seconds (and the last one if a start ends unconverged), to resume a "
                        "long solve with --start-from FILE.json; {seed} in the name is replaced "
                        "by the start's seed (needed with several starts)")
    i.add_argument("--checkpoint-every", type=cli_types.seconds, default=60.0,
                   help="least time between two checkpoint writes [s] [60]")
    i.add_argument("--solver-option", action="append", metavar="NAME=VALUE",
                   help="a motionid.solver.SolverOptions field or an IPOPT option by its IPOPT "
                        "name, e.g. mumps_scaling=8, skip_unperturbed=true, tol=1e-6 "
                        "(repeatable)")
    i.add_argument("--episodes", type=int, default=1,
                   help="episodes of stochastic identification, each with its own fixed torque "
                        "noise [1 = deterministic]")
    i.add_argument("--process-noise", type=float, default=0.25,
                   help="torque noise std per episode [N m] [0.25]")
    i.add_argument("--noise-seed", type=int, default=0, help="seed of the episodes' noise [0]")
    i.add_argument("--output", required=True, help="result JSON")
    i.add_argument("--plot", help="also write a measured-vs-model PNG")
    i.set_defaults(func=cmd_identify)

    s = sub.add_parser("simulate", help="write a synthetic recording CSV from a known controller",
                       description="Simulate a known controller under random platform pulses. "
                       "Body model: --segments or --mass/--height; default the bundled "
                       "participant 5.")
    s.add_argument("--controller", choices=sorted(CONTROLLERS), default="pd")
    s.add_argument("--param", action="append", metavar="NAME=VALUE",
                   help="controller parameter (SI units); defaults: the demo's true values")
    body(s)
    s.add_argument("--duration", type=float, default=30.0, help="length [s] [30]")
    s.add_argument("--seed", type=cli_types.seed, default=0, help="seed of perturbation and noise [0]")
    s.add_argument("--process-noise", type=float, default=0.25, help="torque noise std [N m]")
    s.add_argument("--sensor-noise", type=float, default=0.0005,
                   help="pink feedback noise RMS [rad]")
    s.add_argument("--measurement-noise", type=float, default=0.0,
                   help="noise std on recorded angles [rad]")
    s.add_argument("--output", required=True, help="CSV to write")
    s.set_defaults(func=cmd_simulate)

    st = sub.add_parser("stability", help="practical stability of an identified controller",
                        description="Eigenvalues on a grid of operating points spanning the fit's "
                        "data and forward simulations from every point under held-out platform "
                        "motion (source 4.2.5).")
    st.add_argument("result", help="result JSON of 'motionid identify'")
    st.add_argument("--recording", help="recording (default: the one the result names)")
    st.add_argument("--window", nargs=2, type=float, metavar=("T0", "T1"),
                    help="held-out window [s] (default: the DURATION after the fit window)")
    st.add_argument("--points", type=int, default=11, help="grid values per state [11]")
    st.add_argument("--duration", type=float, default=40.0, help="simulated time [s] [40]")
    st.add_argument("--dt", type=float, default=0.01, help="RK4 step [s] [0.01]")
    st.add_argument("--eigen-step", type=cli_types.seconds, default=0.01,
                    help="discretization of the delays for the grid's eigenvalues [s] [0.01] "
                         "(the upright eigenvalues are refined until they settle)")
    st.add_argument("--filter-hz", type=cli_types.cutoff_hz, default=6.0, help="low-pass of the data [6 Hz]")
    st.add_argument("--output", help="JSON to write")
    st.add_argument("--plot", help="PNG to write")
    st.set_defaults(func=cmd_stability)

    v = sub.add_parser("validate", help="synthetic validation studies with known controllers")
    vsub = v.add_subparsers(dest="study", required=True)
    vs = vsub.add_parser("standing", help="recover a known FPDTD from synthetic data (SPEC 6)",
                         description="Synthetic FPDTD data with pink sensor noise; identify from "
                         "several data lengths and noise realizations; bias and spread table "
                         "and figure. Resumable: finished problems in OUTPUT/problems are kept.")
    vs.add_argument("--output", default="motionid-validation", help="folder [motionid-validation]")
    vs.add_argument("--realizations", type=int, default=10, help="sensor-noise realizations [10]")
    vs.add_argument("--lengths", type=float, nargs="+", default=[10, 30, 50, 70, 90],
                    help="data lengths [s] [10 30 50 70 90]")
    vs.add_argument("--starts", type=int, default=10, help="random starts per problem [10]")
    vs.add_argument("--workers", type=int, default=None, help="worker processes [cores]")
    vs.add_argument("--nodes-per-second", type=float, default=100.0, help="nodes/s [100]")
    vs.add_argument("--sensor-noise", type=float, default=0.0001, help="pink noise RMS [rad]")
    vs.add_argument("--seed", type=cli_types.seed, default=0, help="seed [0]")
    vs.add_argument("--max-iter", type=int, default=500, help="IPOPT iteration limit [500]")
    vs.add_argument("--max-wall-time", type=float, default=900.0, help="per start [s] [900]")
    body(vs)
    vs.set_defaults(func=cmd_validate_standing)
    from motionid.cli_walking import register_walking

    register_walking(vsub)

    # Subcommands that live in their own modules register here, one line each.
    from motionid import cli_data, cli_study

    for module in (cli_data, cli_study):
        module.register(sub)
    return ap


#: Python's own way of showing a warning, for the warnings that are not motionid's.
_SHOW_WARNING = warnings.showwarning


def _show_warning(message, category, filename, lineno, file=None, line=None) -> None:
    """Print motionid's own warnings as one line without a source location."""
    if issubclass(category, MotionIdWarning):
        print(f"motionid: warning: {message}", file=sys.stderr)
    else:
        _SHOW_WARNING(message, category, filename, lineno, file, line)


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``motionid`` command."""
    args = build_parser().parse_args(argv)
    with warnings.catch_warnings():
        warnings.showwarning = _show_warning
        return _run(args)


def _run(args) -> int:
    try:
        return int(args.func(args) or 0)
    except MotionIdError as exc:
        print(f"motionid: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("motionid: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
