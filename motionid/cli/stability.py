"""``motionid stability``: practical stability of an identified standing controller."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from motionid.cli import types
from motionid.cli.options import add_verbosity
from motionid.cli.outputs import FIGURE_SUFFIXES, check_distinct, check_output, write_or_keep
from motionid.errors import MotionIdError


def _read_result(path: Path) -> dict:
    """The result JSON of ``motionid identify`` at ``path`` (any format version), checked to
    be a standing result that has what is evaluated."""
    from motionid.core.result_file import read_result

    result, _ = read_result(path)
    if result["family"] != "standing":
        raise MotionIdError(f"{path}: a {result['family']} result; motionid stability evaluates "
                            "standing controllers")
    for key in ("controller_config", "plant", "parameters", "problem"):
        if key not in result:
            raise MotionIdError(f"{path}: no {key!r}: not a 'motionid identify' result")
    if result["parameters"] is None:
        raise MotionIdError(f"{path}: the identification has no successful start to evaluate")
    return result


def _print_report(out: dict, args) -> None:
    ev = ", ".join(f"{re:.3f}{im:+.3f}i" for re, im in out["upright_eigenvalues"] or [])
    step = out["upright_eigen_step"]
    from motionid.core.diagnostics import eigenvalue_verdict

    verdict = eigenvalue_verdict(out["upright_eigenvalues"]) or "unknown"
    print(f"upright eigenvalues [1/s]: {ev}; closed loop at upright: {verdict}"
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


def cmd_stability(args) -> int:
    """``motionid stability RESULT``: eigenvalues over a grid spanning the fit's data and
    simulations under held-out platform motion; optionally a JSON and a PNG."""
    from motionid.controllers import controller_from_dict
    from motionid.core.provenance import provenance
    from motionid.io import read_recording
    from motionid.plants import StandingPlant
    from motionid.standing.practical_stability import (
        data_ranges,
        evaluate_stability,
        held_out_window,
    )

    path = Path(args.result)
    inputs = (args.result, args.recording)
    if args.output:
        check_output(args.output, "--output", suffixes=(".json",), inputs=inputs)
    if args.plot:
        check_output(args.plot, "--plot", suffixes=FIGURE_SUFFIXES, inputs=inputs)
    check_distinct(output=args.output, plot=args.plot)
    result = _read_result(path)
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
    if not args.quiet:
        print(f"stability of {ctrl.name} from {path.name}: {args.points}^4 grid over the data "
              f"of {fit[0]:.0f}-{fit[1]:.0f} s, {args.duration:.0f} s simulations on "
              f"{held.time[0]:.0f}-{held.time[-1]:.0f} s ...", file=sys.stderr, flush=True)
    if args.verbose:
        for name, (lo, hi) in zip(plant.state_names, ranges, strict=True):
            print(f"  grid of {name}: {lo:.4g} ... {hi:.4g} (SI units)", file=sys.stderr)
    report = evaluate_stability(plant, ctrl, result["parameters"], ranges=ranges, held_out=held,
                                points=args.points, duration=args.duration, dt=args.dt,
                                eigen_step=args.eigen_step)
    out = report.to_dict()
    out.update({"controller": ctrl.name, "result": str(path), "fit_window": list(fit),
                "provenance": provenance(command=args.command_line)})
    _print_report(out, args)
    if args.output:
        text = json.dumps(out, indent=1)

        def write(p: Path) -> Path:
            p.parent.mkdir(parents=True, exist_ok=True)
            p.write_text(text)
            return p

        print(f"wrote {write_or_keep(write, args.output, lambda: text, 'report')}")
    if args.plot:
        from motionid.report.stability_plots import plot_stability

        print(f"wrote {plot_stability(report, args.plot, title=f'{ctrl.name}: practical stability')}")
    return 0


def register(sub: argparse._SubParsersAction) -> None:
    """Add ``stability`` to the ``motionid`` parser."""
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
    st.add_argument("--eigen-step", type=types.seconds, default=0.01,
                    help="discretization of the delays for the grid's eigenvalues [s] [0.01] "
                         "(the upright eigenvalues are refined until they settle)")
    st.add_argument("--filter-hz", type=types.cutoff_hz, default=6.0,
                    help="low-pass of the data [6 Hz]")
    st.add_argument("--output", help="JSON to write")
    st.add_argument("--plot", help="PNG to write")
    add_verbosity(st)
    st.set_defaults(func=cmd_stability)
