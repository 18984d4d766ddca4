"""``motionid identify --plant gait --controller impedance`` and ``motionid validate
impedance``: joint impedance in walking (source chapter VIII)."""

from __future__ import annotations

import argparse

from motionid.cli.options import (
    add_verbosity,
    assignments,
    gait_plant_from_args,
    given_solver_options,
    print_trust,
    solver_options_from_args,
    verbose_solver,
    walking_printer,
)
from motionid.cli.outputs import check_output, save_result, write_json_or_keep
from motionid.errors import MotionIdError


def add_law_arguments(p: argparse.ArgumentParser) -> None:
    """The impedance law's flags (used with ``--controller impedance``)."""
    g = p.add_argument_group("impedance law (--plant gait --controller impedance)")
    g.add_argument("--joints", nargs="+", choices=["knee", "ankle"], default=None,
                   help="controlled joints [knee ankle]")
    g.add_argument("--phases", type=int, choices=[1, 2, 4], default=4,
                   help="gait phases with their own gains [4]")
    g.add_argument("--leg", choices=["left", "right"], default="left",
                   help="controlled leg [left]")
    g.add_argument("--knots", type=int, default=50,
                   help="baseline-torque intervals over the gait cycle [50]")
    g.add_argument("--zero-reference", action="store_true",
                   help="track zero angles instead of the average cycle (source §8.3)")
    add_weight_arguments(g)


def add_weight_arguments(g) -> None:
    """``--weights PRESET`` and ``--weight NAME=VALUE`` of the identification's objective."""
    g.add_argument("--weights", choices=["tracking", "source", "generation"], default="tracking",
                   help="objective weights of the identification: tracking alone (motion 0, "
                        "torque 1e-10, impedance 0), the source's Table VIII, or the "
                        "generation's [tracking]")
    g.add_argument("--weight", action="append", metavar="NAME=VALUE",
                   help="one objective weight over --weights: tracking, motion, torque, "
                        "impedance, periodicity (repeatable)")


def weights_from_args(args: argparse.Namespace) -> dict[str, float]:
    """The identification's weights: the ``--weights`` preset under ``--weight`` values."""
    from motionid.walking.impedance_problem import check_weights

    return check_weights(assignments(args.weight, "--weight"),
                         check_weights(getattr(args, "weights", None) or "tracking"))


def law_from_args(args: argparse.Namespace):
    """The :class:`~motionid.controllers.impedance.ImpedanceController` the flags describe."""
    from motionid.controllers.impedance import ImpedanceController

    return ImpedanceController(joints=tuple(args.joints or ("knee", "ankle")),
                               phases=args.phases, leg=args.leg, knots=args.knots,
                               zero_reference=args.zero_reference)


def read_walk(path: str, mass: float | None = None):
    """A walking recording: the walking CSV, or a Moore et al. data file with its events
    (``mass`` [kg] goes to its metadata)."""
    from motionid.io.moore_walking import is_moore_walking, read_moore_walking
    from motionid.io.walking_csv import read_walking_csv

    if is_moore_walking(path):
        return read_moore_walking(path, mass=mass)
    return read_walking_csv(path)


def cmd_identify_impedance(args: argparse.Namespace) -> int:
    """Identify the impedance law; write the result JSON, print the gains; exit 1 when no
    start succeeded."""
    from motionid.identify import identify

    rec = read_walk(args.recording, args.mass)
    weights = weights_from_args(args)
    res = identify(rec, law_from_args(args), plant=gait_plant_from_args(args),
                   starts=args.starts, seed=args.seed,
                   workers=args.workers, window=tuple(args.window) if args.window else None,
                   weights=weights, solver_options=solver_options_from_args(args),
                   progress=None if args.quiet else walking_printer("impedance"))
    path = save_result(res, args)
    print_gains(res.to_dict(trajectories=False))
    print(f"wrote {path}")
    return 0 if res.best is not None else 1


def print_gains(result: dict) -> None:
    """The status, R^2, the gains with their standard errors ("held" at a bound) and the
    uncertainty's summary lines (the baseline samples are in the JSON)."""
    print(f"status {result['status']}; R^2 {result['r2']}; {result['agreeing_starts']}/"
          f"{len(result['starts'])} starts within 5 % of the best")
    from motionid.core.uncertainty import format_uncertainty

    print_trust(result)
    se = result.get("standard_errors") or {}
    for n, v in (result["parameters"] or {}).items():
        if n.startswith("tb_"):
            continue
        sp = result["spread"].get(n, {}).get("percent", float("nan"))
        err = se.get(n)
        err_text = "" if not se else (" ±       held" if err is None else f" ± {err:>10.4f}")
        print(f"  {n:<14}{v:>12.4f}{err_text}  spread {sp:6.2f} %  "
              f"{result['parameter_units'][n]}")
    for line in format_uncertainty(result):
        print(f"  {line}")


def cmd_validate_impedance(args: argparse.Namespace) -> int:
    """``motionid validate impedance``: generate, identify in the chosen conditions, write
    V.json (true, identified, absolute and relative errors per gain and condition)."""
    from pathlib import Path

    from motionid.core.provenance import provenance
    from motionid.walking.impedance_validation import run_impedance_validation

    check_output(args.output, "--output", suffixes=(".json",))
    if args.plot:
        check_output(args.plot, "--plot", suffixes=(".png",))
    store = Path(args.store) if args.store else Path(args.output).with_suffix(".parts")
    out = run_impedance_validation(
        speed=args.speed, duration=args.duration, seed=args.seed, starts=args.starts,
        generation_starts=args.generation_starts, conditions=tuple(args.conditions),
        instances=args.instances, workers=args.workers, noise_deg=args.noise_deg,
        progress=None if args.quiet else walking_printer("impedance"),
        solver_options=verbose_solver(args, {"max_iter": args.max_iter,
                                             "progress_every": args.progress_every,
                                             **given_solver_options(args)}),
        identify_weights=weights_from_args(args), store=store,
        log=(lambda _line: None) if args.quiet else print)
    out["provenance"] = provenance(args.seed, command=getattr(args, "command_line", None))
    path = write_json_or_keep(out, args.output, "validation record")
    from motionid.walking.impedance_table import validation_markdown

    table = Path(path).with_suffix(".md")
    table.write_text(validation_markdown(out))
    if args.plot:
        from motionid.report.impedance_figures import plot_impedance_validation

        print(f"wrote {plot_impedance_validation(out, args.plot)}")
    for c, r in out["conditions"].items():
        rel = [v for v in r.get("rel_error", {}).values() if v is not None]
        near = [v for n, v in r.get("bound_error", {}).items() if r["rel_error"].get(n) is None]
        print(f"condition {c}: {r['instances']} instance(s), largest relative gain error "
              f"{max(rel, default=float('nan')):.1f} %"
              + (f" (gains with a near-zero truth: up to {max(near):.1f} % of their bound)"
                 if near else "")
              + f", baseline RMS error {r['baseline_rms_error_percent']:.2f} %")
    print(f"wrote {path} and {table}")
    return 0


def register_validate(sub: argparse._SubParsersAction) -> None:
    """Add ``validate impedance`` to the ``validate`` subcommands."""
    v = sub.add_parser("impedance", help="recover known impedance gains from synthetic walking",
                       description="Generate perturbed walking under a four-phase knee and ankle "
                                   "impedance law (gains optimized in the generation) and "
                                   "identify them in the source's test conditions (§8.2.1).")
    v.add_argument("--speed", type=float, default=1.2, help="belt speed [m/s] [1.2]")
    v.add_argument("--duration", type=float, default=10.0, help="walking [s] [10]")
    v.add_argument("--seed", type=int, default=0, help="seed of perturbation and starts [0]")
    v.add_argument("--starts", type=int, default=10, help="random starts per identification [10]")
    v.add_argument("--generation-starts", type=int, default=10,
                   help="random starts of the generation, the best kept [10]")
    v.add_argument("--conditions", nargs="+", type=int, choices=[1, 2, 3, 4], default=[1],
                   help="1 exact, 2 pink sensor noise, 3 body parameters +-10 %%, 4 foot size "
                        "+-10 %% [1]")
    v.add_argument("--instances", type=int, default=10,
                   help="noise realizations / model instances of conditions 2-4 [10]")
    v.add_argument("--noise-deg", type=float, default=0.5,
                   help="RMS of the pink sensor noise of condition 2 [deg] [0.5]")
    v.add_argument("--workers", type=int, default=None, help="worker processes [cores]")
    v.add_argument("--max-iter", type=int, default=1500, help="IPOPT iteration limit [1500]")
    v.add_argument("--progress-every", type=float, default=30.0,
                   help="a progress line at most every this many seconds [30]")
    v.add_argument("--solver-option", action="append", metavar="NAME=VALUE",
                   help="a SolverOptions field or an IPOPT option for the generation and the "
                        "identifications, e.g. tol=1e-10, which an exact-data check needs "
                        "(BENCHMARKS.md, 'Condition 1') (repeatable)")
    add_weight_arguments(v)
    v.add_argument("--output", required=True, help="V.json")
    v.add_argument("--plot", default=None,
                   help="figure of the gains and baseline torques against the truth (PNG)")
    v.add_argument("--store", default=None,
                   help="folder where the generated walk and each finished identification are "
                        "saved at once and reused by a rerun with the same settings "
                        "[OUTPUT with .parts for .json]")
    add_verbosity(v)
    v.set_defaults(func=cmd_validate_impedance)


def check_gait_controller(args: argparse.Namespace) -> None:
    """Refuse impedance flags with another law."""
    if args.controller != "impedance" and (args.joints or args.weight or args.zero_reference
                                           or args.weights != "tracking"):
        raise MotionIdError(f"--joints, --weights, --weight and --zero-reference belong to "
                            f"--controller "
                            f"impedance, got --controller {args.controller}")
