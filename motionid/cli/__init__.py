"""The ``motionid`` command: a thin layer over the library.

One module per subcommand (:mod:`~motionid.cli.identify`, :mod:`~motionid.cli.simulate`,
:mod:`~motionid.cli.stability`, :mod:`~motionid.cli.validate`, :mod:`~motionid.cli.demo`,
:mod:`~motionid.cli.data` for ``inspect``/``convert``, :mod:`~motionid.cli.study`), each with a
``register(subparsers)`` that :func:`~motionid.cli.parser.build_parser` calls; helpers they share
are in :mod:`~motionid.cli.options`, :mod:`~motionid.cli.types` and
:mod:`~motionid.cli.lab_input` (reading lab files for ``convert`` and ``identify``). Imports go
downward only: no
subcommand module imports another, and nothing outside this package imports it.

Every user error is a :class:`~motionid.errors.MotionIdError`; it is printed as one line and the
command exits with status 2, without a traceback. motionid's own warnings are printed as one
``motionid: warning: ...`` line.
"""

from __future__ import annotations

import sys
import warnings

from motionid.cli.parser import build_parser
from motionid.errors import MotionIdError, MotionIdWarning

__all__ = ["build_parser", "main"]

#: Python's own way of showing a warning, for the warnings that are not motionid's.
_SHOW_WARNING = warnings.showwarning


def _show_warning(message, category, filename, lineno, file=None, line=None) -> None:
    """Print motionid's own warnings as one line without a source location."""
    if issubclass(category, MotionIdWarning):
        print(f"motionid: warning: {message}", file=sys.stderr)
    else:
        _SHOW_WARNING(message, category, filename, lineno, file, line)


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``motionid`` command: 0 on success, 2 on a user error, 130 on Ctrl-C,
    141 when the reader of the output closed the pipe (some commands return 1 when nothing
    succeeded)."""
    args = build_parser().parse_args(argv)
    args.command_line = ["motionid", *(sys.argv[1:] if argv is None else argv)]
    with warnings.catch_warnings():
        warnings.showwarning = _show_warning
        return _run(args)


def _run(args) -> int:
    try:
        status = int(args.func(args) or 0)
        sys.stdout.flush()  # a closed pipe shows here, not at exit
        return status
    except BrokenPipeError:
        return _closed_pipe()
    except MotionIdError as exc:
        print(f"motionid: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("motionid: interrupted", file=sys.stderr)
        return 130


#: Exit status when the reader of the output went away (``motionid inspect F | head``): the
#: status a shell gives a command killed by SIGPIPE (128 + 13).
EXIT_CLOSED_PIPE = 141


def _closed_pipe() -> int:
    """The output's reader closed the pipe: stop quietly, with no traceback at exit (Python
    flushes stdout again on exit, so it is pointed at the null device first)."""
    import os

    devnull = os.open(os.devnull, os.O_WRONLY)
    os.dup2(devnull, sys.stdout.fileno())
    os.close(devnull)
    return EXIT_CLOSED_PIPE
