"""``motionid study run|status|report``: studies described in one file (see motionid.study)."""

from __future__ import annotations

import argparse
import json

from motionid.cli.outputs import check_folder
from motionid.errors import MotionIdError


def cmd_run(args: argparse.Namespace) -> int:
    """Run or resume a study; exit 0 when every start has a record."""
    from motionid.study import load_study, run_study

    if args.workers is not None and args.workers < 1:
        raise MotionIdError(f"--workers must be >= 1, got {args.workers}")
    if args.output is not None:
        check_folder(args.output, "--output", inputs=(args.study,))
    spec = load_study(args.study, output=args.output)
    check_folder(spec.output, "the study's output", inputs=(args.study,))
    run = run_study(spec, workers=args.workers, scheduler=args.scheduler,
                    progress=not args.quiet, retry_crashed=not args.keep_crashed,
                    replace=args.replace, log=print if args.verbose else None)
    print(f"study {spec.name!r}: {run.total} starts, {run.skipped} already done, {run.ran} run now "
          f"({run.done} succeeded, {run.failed} failed in all"
          + (f"; {run.redone_corrupt} corrupt records redone" if run.redone_corrupt else "")
          + f") in {run.seconds:.1f} s; results in {run.output}")
    return _all_failed(run.output)


def _all_failed(output) -> int:
    """1 (and a line naming them) when every start of some problem failed, else 0."""
    import sys

    from motionid.study import study_status

    dead = [r for r in study_status(output)["problems"]
            if r["missing"] == 0 and r["done"] == 0 and r["starts"] > 0]
    if not dead:
        return 0
    print(f"motionid: every start failed in {len(dead)} problem(s): "
          f"{', '.join(r['id'] for r in dead[:5])}{', ...' if len(dead) > 5 else ''} "
          "(see the records' status and message in OUT/starts/)", file=sys.stderr)
    return 1


def cmd_status(args: argparse.Namespace) -> int:
    """Print how far a study has got (works while it runs)."""
    from motionid.study import format_status, study_status

    _study_folder(args.output)
    st = study_status(args.output)
    print(json.dumps(st, indent=1) if args.json else format_status(st))
    return 0


def cmd_report(args: argparse.Namespace) -> int:
    """Write the study's tables, figures and HTML page."""
    from motionid.study import write_report

    _study_folder(args.output)
    if args.to is not None:
        check_folder(args.to, "--to")
    files = write_report(args.output, args.to)
    print(f"wrote {files['report.html']} ({len(files)} files)")
    return 0


def _study_folder(output: str) -> None:
    """The study folder read by ``status`` and ``report``: a folder, not a file."""
    from pathlib import Path

    if Path(output).is_file():
        raise MotionIdError(f"{output} is a file; give the study's output folder (the one "
                            "holding study.json)")


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``study`` command (``run``, ``status``, ``report``) to the ``motionid`` parser."""
    st = sub.add_parser("study", help="run, watch and report a study described in one file")
    ss = st.add_subparsers(dest="study_command", required=True)

    r = ss.add_parser("run", help="run or resume a study (finished starts are kept)")
    r.add_argument("study", help="study file (.toml, .yml, .yaml)")
    r.add_argument("--workers", type=int, default=None, help="local worker processes [cores]")
    r.add_argument("--scheduler", default=None,
                   help="Dask scheduler address (tcp://HOST:PORT), or 'local' for a LocalCluster")
    r.add_argument("--output", default=None, help="output folder [the study file's `output`]")
    r.add_argument("--keep-crashed", action="store_true",
                   help="do not redo starts recorded as Exception/WorkerDied/Timeout")
    r.add_argument("--replace", action="store_true",
                   help="redo problems the edited study file solves differently over the earlier "
                        "records in OUTPUT (refused without it)")
    g = r.add_mutually_exclusive_group()
    g.add_argument("-q", "--quiet", action="store_true", help="no progress bar")
    g.add_argument("-v", "--verbose", action="store_true",
                   help="also one line per finished start (problem, start, status, objective)")
    r.set_defaults(func=cmd_run)

    s = ss.add_parser("status", help="how far a study has got (also while it runs)")
    s.add_argument("output", help="the study's output folder")
    s.add_argument("--json", action="store_true", help="machine-readable")
    s.set_defaults(func=cmd_status)

    p = ss.add_parser("report", help="tables, figures and one self-contained HTML page")
    p.add_argument("output", help="the study's output folder")
    p.add_argument("--to", default=None, help="report folder [OUT/report]")
    p.set_defaults(func=cmd_report)
