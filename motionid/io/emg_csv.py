"""Readers of the EMG comparison's inputs: raw EMG channels and heel-strike times.

EMG CSV: one header line, comma separated, ``#`` lines are comments; a ``time`` column [s]
(increasing, uniform rate) and one column of raw EMG per muscle (any unit, e.g. mV).
Events CSV: a ``heel_strike`` column [s], or the gait-event layout ``lhs, lto, rhs, rto`` [s]
(of the Moore et al. data; empty cells allowed) from which one leg's heel strikes are taken.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from motionid.errors import MotionIdError
from motionid.lab.gait_events import GaitEvents


def _read(path: Path, what: str) -> tuple[list[str], np.ndarray]:
    if not path.is_file():
        raise MotionIdError(f"{what} file {path} does not exist")
    lines = [ln for ln in path.read_text(errors="replace").splitlines()
             if ln.strip() and not ln.startswith("#")]
    if len(lines) < 2:
        raise MotionIdError(f"{path}: needs a header and at least one data line")
    header = [h.strip() for h in lines[0].split(",")]
    rows = []
    for n, ln in enumerate(lines[1:], start=2):
        cells = ln.split(",")
        if len(cells) != len(header):
            raise MotionIdError(f"{path}: line {n} has {len(cells)} values, the header {len(header)}")
        try:
            rows.append([float(c) if c.strip() else np.nan for c in cells])
        except ValueError:
            raise MotionIdError(f"{path}: line {n} holds a non-numeric value") from None
    return header, np.array(rows)


def read_emg_csv(path: str | Path) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    """Time [s] and raw EMG per muscle column."""
    path = Path(path)
    header, data = _read(path, "EMG")
    if "time" not in header:
        raise MotionIdError(f"{path}: no time column")
    t = data[:, header.index("time")]
    if not np.all(np.diff(t) > 0):
        raise MotionIdError(f"{path}: time must increase")
    emg = {h: data[:, i] for i, h in enumerate(header) if h != "time"}
    if not emg:
        raise MotionIdError(f"{path}: no EMG column besides time")
    for h, v in emg.items():
        if not np.isfinite(v).all():
            raise MotionIdError(f"{path}: column {h} holds empty or non-finite values")
    return t, emg


def read_heel_strikes(path: str | Path, leg: str = "right") -> np.ndarray:
    """Heel-strike times [s] of ``leg`` ("right" or "left"), sorted."""
    path = Path(path)
    header, data = _read(path, "events")
    col = "heel_strike" if "heel_strike" in header else {"right": "rhs", "left": "lhs"}.get(leg)
    if col not in header:
        raise MotionIdError(f"{path}: no heel_strike column (or rhs/lhs for --leg {leg})")
    hs = data[:, header.index(col)]
    hs = np.sort(hs[np.isfinite(hs)])
    if hs.size < 3:
        raise MotionIdError(f"{path}: column {col} holds {hs.size} heel strikes, need at least 3")
    return hs


def read_gait_events(path: str | Path) -> dict[str, GaitEvents]:
    """Heel strikes and toe offs per leg from the ``lhs, lto, rhs, rto`` layout [s]."""
    path = Path(path)
    header, data = _read(path, "events")
    out = {}
    for leg, s in (("right", "r"), ("left", "l")):
        cols = [f"{s}hs", f"{s}to"]
        missing = [c for c in cols if c not in header]
        if missing:
            raise MotionIdError(f"{path}: no {missing[0]} column (gait events of the {leg} leg)")
        hs, to = (data[:, header.index(c)] for c in cols)
        out[leg] = GaitEvents(np.sort(hs[np.isfinite(hs)]), np.sort(to[np.isfinite(to)]), 0.0, 0.0)
    return out
