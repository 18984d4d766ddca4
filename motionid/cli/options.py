"""Helpers shared by the subcommands: arguments every body model takes, ``NAME=VALUE`` items,
the solver settings of ``identify``, and the progress lines of walking starts."""

from __future__ import annotations

import argparse
import json

from motionid.errors import MotionIdError

#: The standing laws' command-line names, the keys of
#: :data:`motionid.controllers.CONTROLLERS` (written out so that building the parser, and
#: ``--help``, need not import the laws and CasADi; a test keeps the two equal).
STANDING_LAWS = ("fpd", "fpdtd", "lsctd", "nn", "nntd", "pd", "table")

#: Solver settings that have a flag of their own (``--solver-option`` refuses them).
SOLVER_FLAGS = {"max_iter": "--max-iter", "max_wall_time": "--max-wall-time",
                "progress_every": "--progress-every", "checkpoint": "--checkpoint",
                "checkpoint_every": "--checkpoint-every"}


def add_body_arguments(p: argparse.ArgumentParser) -> None:
    """``--segments`` or ``--mass``/``--height``: the standing body model (see
    :func:`plant_from_args`)."""
    p.add_argument("--segments", help="segment file: 7 numbers (Para_Winter layout) or YAML/JSON")
    p.add_argument("--mass", type=float, help="body mass [kg] (with --height: Winter's table)")
    p.add_argument("--height", type=float, help="body height [m]")


def plant_from_args(args, recording):
    """The standing plant of ``--segments``, else ``--mass``/``--height`` (both needed), else the
    segments a recording carries in its ``meta``."""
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


def gait_plant_from_args(args):
    """The gait plant scaled to ``--mass``/``--height`` (both needed; Winter's proportions),
    or None for the model's reference set (75 kg, 1.8 m). ``--segments`` is refused: it is the
    standing model's segment file."""
    if getattr(args, "segments", None):
        raise MotionIdError(f"--segments {args.segments}: a segment file describes the standing "
                            f"model; scale the gait model with --mass KG --height M")
    mass, height = getattr(args, "mass", None), getattr(args, "height", None)
    if mass is None and height is None:
        return None
    if mass is None or height is None:
        raise MotionIdError("give both --mass KG and --height M to scale the gait model")
    from motionid.plants.gait import GaitPlant
    from motionid.plants.gait_parameters import GaitParameters

    return GaitPlant(GaitParameters.from_winter(mass, height))


def assignments(items: list[str] | None, flag: str, strings: bool = False) -> dict:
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
    return verbose_solver(args, {**out, **given_solver_options(args)})


def given_solver_options(args) -> dict:
    """The ``--solver-option NAME=VALUE`` settings, refusing those that have a flag of their
    own (:data:`SOLVER_FLAGS`)."""
    given = assignments(getattr(args, "solver_option", None), "--solver-option", strings=True)
    for k in given:
        if k in SOLVER_FLAGS:
            raise MotionIdError(f"--solver-option {k}: use {SOLVER_FLAGS[k]} for this setting")
    return given


def walking_printer(label: str):
    """A ``progress(done, total, solution)`` callback printing one line per finished walking
    start (to stdout): seed, status, iterations, seconds, objective and parameters."""
    def progress(done: int, total: int, sol) -> None:
        p = ", ".join(f"{k} {v:.4g}" for k, v in sol.parameters.items())
        print(f"{label}: start {done}/{total} (seed {sol.seed}) {sol.status}, {sol.iterations} "
              f"iterations, {sol.seconds:.1f} s, objective {sol.objective:.4g}; {p}", flush=True)
    return progress


def add_verbosity(p: argparse.ArgumentParser) -> None:
    """``-q/--quiet`` (no progress lines; results, warnings and errors only) and ``-v/--verbose``
    (also the solver's own iteration log: IPOPT ``print_level`` 5), for the long commands."""
    g = p.add_mutually_exclusive_group()
    g.add_argument("-q", "--quiet", action="store_true",
                   help="no progress lines: only results, warnings and errors")
    g.add_argument("-v", "--verbose", action="store_true",
                   help="more detail: the solver's iteration log (IPOPT print_level 5)")


def verbose_solver(args, options: dict) -> dict:
    """``options`` with IPOPT's iteration log on for ``--verbose`` (unless a print level was
    given) and the in-solve progress lines off for ``--quiet``."""
    out = dict(options)
    if getattr(args, "verbose", False):
        out.setdefault("print_level", 5)
    if getattr(args, "quiet", False):
        out["progress_every"] = None
    return out


def print_trust(result: dict) -> None:
    """How far to trust a result (its ``diagnostics``, :mod:`motionid.core.diagnostics`):
    explained variance, closed-loop verdict and warnings, one indented line each."""
    from motionid.core.diagnostics import format_diagnostics

    for line in format_diagnostics(result.get("diagnostics") or {}):
        print(f"  {line}")
