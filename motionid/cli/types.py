"""Argument types of the command line: a bad value is refused by argparse, naming the option."""

from __future__ import annotations

import argparse


def seed(text: str) -> int:
    """A random seed: an integer >= 0 (NumPy's generators refuse negative seeds)."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be an integer >= 0, got {text!r}") from None
    if value < 0:
        raise argparse.ArgumentTypeError(f"must be an integer >= 0, got {value}")
    return value


def _number(text: str, unit: str) -> float:
    try:
        return float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a number of {unit}, got {text!r}") from None


def cutoff_hz(text: str) -> float:
    """A low-pass cut-off [Hz]: a number >= 0, where 0 turns the filter off."""
    value = _number(text, "Hz")
    if not value >= 0:  # also refuses nan
        raise argparse.ArgumentTypeError(f"must be >= 0 Hz (0: off), got {text}")
    return value


def seconds(text: str) -> float:
    """A positive, finite number of seconds."""
    value = _number(text, "seconds")
    if not 0 < value < float("inf"):  # also refuses nan
        raise argparse.ArgumentTypeError(f"must be a positive number of seconds, got {text}")
    return value
