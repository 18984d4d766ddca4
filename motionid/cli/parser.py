"""The argument parser of the ``motionid`` command, built from one ``register(subparsers)`` per
subcommand module (in the order ``motionid --help`` lists them)."""

from __future__ import annotations

import argparse

import motionid
from motionid.cli import data, demo, emg, exo, identify, simulate, stability, study, validate

#: The subcommand modules, each with ``register(subparsers)``.
COMMANDS = (demo, identify, simulate, stability, validate, data, study, exo, emg)


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of the ``motionid`` command."""
    ap = argparse.ArgumentParser(prog="motionid", description=(
        "Identify human balance controllers from recordings by closed-loop direct collocation."))
    ap.add_argument("--version", action="version", version=f"motionid {motionid.__version__}")
    sub = ap.add_subparsers(dest="command", required=True)
    for module in COMMANDS:
        module.register(sub)
    return ap
