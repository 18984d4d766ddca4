"""``motionid validate standing|walking``: recover known controllers from synthetic data.

``standing`` runs :func:`motionid.standing.validation.run_standing_validation` (SPEC 6),
``walking`` runs :func:`motionid.walking.validation.run_validation` (SPEC §8).
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path

from motionid.cli import types
from motionid.cli.options import (
    add_body_arguments,
    add_verbosity,
    plant_from_args,
    verbose_solver,
    walking_printer,
)
from motionid.cli.outputs import check_distinct, check_folder, check_output, write_json_or_keep
from motionid.errors import MotionIdError
from motionid.progress import start_printer


def cmd_validate_standing(args) -> int:
    """``motionid validate standing``: print the table, write it and the figure to OUTPUT."""
    from motionid.bundled import bundled_recording
    from motionid.report.validation_plots import plot_validation
    from motionid.standing.validation import run_standing_validation

    check_folder(args.output, "--output", inputs=(args.segments,))
    plant = plant_from_args(args, bundled_recording())
    summary = run_standing_validation(
        args.output, plant, realizations=args.realizations, lengths=args.lengths,
        starts=args.starts, workers=args.workers, nodes_per_second=args.nodes_per_second,
        sensor_noise=args.sensor_noise, seed=args.seed,
        solver_options=verbose_solver(args, {"max_iter": args.max_iter,
                                             "max_wall_time": args.max_wall_time}),
        progress=None if args.quiet else start_printer,
        log=(lambda line: None) if args.quiet else print,
    )
    print((Path(args.output) / "validation.md").read_text())
    print(f"wrote {plot_validation(summary, Path(args.output) / 'validation.png')}")
    return 0


def cmd_validate_walking(args: argparse.Namespace) -> int:
    """``motionid validate walking``: items 3-4 end to end; exit 1 when R^2 is not finite."""
    from motionid.walking.validation import run_validation

    if args.starts < 1:
        raise MotionIdError(f"--starts must be at least 1, got {args.starts}")
    check_output(args.output, "--output", suffixes=(".json",))
    if args.result:
        check_output(args.result, "--result", suffixes=(".json",))
    if args.figures:
        check_folder(args.figures, "--figures")
    check_distinct(output=args.output, result=args.result)
    if args.progress_every < 0:
        raise MotionIdError(f"--progress-every must be >= 0 seconds, got {args.progress_every}")
    every = None if args.quiet else args.progress_every or None
    if not args.quiet:
        print(f"walking: generating {args.duration:g} s at {args.speed:g} m/s, then the "
              f"open-loop initialization and {args.starts} start(s)", flush=True)
    out, full, info = run_validation(args.speed, args.duration, args.starts, args.seed,
                                     args.noise_deg, args.max_iter,
                                     None if args.quiet else walking_printer("walking"),
                                     progress_every=every)
    from motionid.core.provenance import provenance

    out["provenance"] = provenance(args.seed, command=args.command_line)
    print_truth_table(out)
    if args.result:  # the full result first: it is what an hour of solving made
        print(f"wrote {write_json_or_keep(full, args.result, 'identification result')}")
    print(f"wrote {write_json_or_keep(out, args.output, 'validation record')}")
    if args.figures:
        from motionid.report.walking_figures import write_figures

        for f in write_figures(full, args.figures, true=out["true"]):
            print(f"wrote {f}")
    return 0 if math.isfinite(out["r2"] or math.nan) else 1


def _register_standing(vsub: argparse._SubParsersAction) -> None:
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
    vs.add_argument("--seed", type=types.seed, default=0, help="seed [0]")
    vs.add_argument("--max-iter", type=int, default=500, help="IPOPT iteration limit [500]")
    vs.add_argument("--max-wall-time", type=float, default=900.0, help="per start [s] [900]")
    add_body_arguments(vs)
    add_verbosity(vs)
    vs.set_defaults(func=cmd_validate_standing)


def print_truth_table(out: dict) -> None:
    """Per parameter: true, identified, error [%], standard error and whether it is weakly
    determined (standard error over 25 % of the value); then R^2."""
    se = out.get("standard_errors") or {}
    weak = set(out.get("weakly_determined") or [])
    errors = out.get("errors_percent") or {}
    print(f"  {'parameter':<14}{'true':>10}{'identified':>12}{'error %':>9}{'std error':>11}")
    for n, t in out["true"].items():
        v = out["identified"].get(n, float("nan"))
        e = se.get(n)
        flag = "  weakly determined" if n in weak else ("  held at a bound" if n in se and e is None
                                                         else "")
        print(f"  {n:<14}{t:>10.4g}{v:>12.4g}{errors.get(n, float('nan')):>9.2f}"
              f"{float('nan') if e is None else e:>11.3g}{flag}")
    print(f"R^2 {out['r2']}")


def _register_walking(vsub: argparse._SubParsersAction) -> None:
    w = vsub.add_parser(
        "walking", help="synthetic perturbed walking with a known foot-placement controller, "
        "then its identification",
        description="Generates walking of the 9-DOF gait model under known foot-placement "
        "gains (tracking optimization of Winter's cycle, random belt-speed changes, angle "
        "noise) and identifies the gains from it by multi-start direct collocation.")
    w.add_argument("--speed", type=float, default=1.2, help="belt speed [m/s] [1.2]")
    w.add_argument("--duration", type=float, default=10.0, help="length [s] [10]")
    w.add_argument("--starts", type=int, default=10, help="random starts [10]")
    w.add_argument("--seed", type=types.seed, default=0,
                   help="seed of perturbation, noise, starts [0]")
    w.add_argument("--noise-deg", type=float, default=0.5, help="angle noise std [deg] [0.5]")
    w.add_argument("--max-iter", type=int, default=1500, help="IPOPT iteration limit [1500]")
    w.add_argument("--progress-every", type=float, default=30.0,
                   help="during generation, initialization and every start, a progress line "
                        "(iteration, objective, constraint violation) at most every this many "
                        "seconds [30; 0: off]")
    w.add_argument("--output", required=True, help="validation JSON")
    w.add_argument("--result", help="also write the full identification result JSON")
    w.add_argument("--figures", help="folder for the PNG figures")
    add_verbosity(w)
    w.set_defaults(func=cmd_validate_walking)


def register(sub: argparse._SubParsersAction) -> None:
    """Add ``validate`` with its ``standing``, ``walking`` and ``impedance`` studies to the
    ``motionid`` parser."""
    from motionid.cli.impedance import register_validate

    v = sub.add_parser("validate", help="synthetic validation studies with known controllers")
    vsub = v.add_subparsers(dest="study", required=True)
    _register_standing(vsub)
    _register_walking(vsub)
    register_validate(vsub)
