"""``motionid demo``: identify PD and FPD on the bundled real and synthetic data."""

from __future__ import annotations

import argparse
from pathlib import Path

from motionid.cli.options import add_verbosity
from motionid.cli.outputs import check_folder


def cmd_demo(args) -> int:
    """``motionid demo``: run :func:`motionid.demo.run_demo` into ``--output``."""
    from motionid.demo import run_demo

    check_folder(args.output, "--output")
    run_demo(Path(args.output), starts=args.starts, workers=args.workers, quick=args.quick,
             quiet=args.quiet, solver_log=args.verbose)
    return 0


def register(sub: argparse._SubParsersAction) -> None:
    """Add ``demo`` to the ``motionid`` parser."""
    d = sub.add_parser("demo", help="identify PD and FPD on bundled real and synthetic data")
    d.add_argument("--output", default="motionid-demo", help="output folder [motionid-demo]")
    d.add_argument("--starts", type=int, default=10, help="random starts per problem [10]")
    d.add_argument("--workers", type=int, default=None, help="worker processes [cores]")
    d.add_argument("--quick", action="store_true", help="30 s of real data, 4 starts")
    add_verbosity(d)
    d.set_defaults(func=cmd_demo)
