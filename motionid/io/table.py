"""A table of time series with units: what the lab-format readers return before any processing.

Markers are stored as three (or two) columns named ``NAME.PosX``, ``NAME.PosY`` (and
``NAME.PosZ``) in metres, whatever the source format called them. Missing marker samples are NaN
(readers of formats that write missing markers as zeros keep the zeros; :mod:`motionid.markers`
treats both as gaps). ``frame`` names the axis convention of the coordinates:

* ``"dflow"`` — D-Flow / Cortex treadmill frame: X to the right, Y up, Z backwards;
* ``"opensim"`` — OpenSim / ISB: X forwards, Y up, Z to the right;
* ``"sagittal"`` — already two-dimensional: X forwards, Y up (``rawdata.txt``).
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np

from motionid.errors import MotionIdError

FRAMES = ("dflow", "opensim", "sagittal", "unknown")
#: For each frame: (column of the forward axis, its sign) and the column of the up axis.
_SAGITTAL_AXES = {"dflow": (("PosZ", -1.0), "PosY"), "opensim": (("PosX", 1.0), "PosY"),
                  "sagittal": (("PosX", 1.0), "PosY")}
#: Largest believable marker coordinate [m]; larger values are millimetres or garbage.
MAX_MARKER_M = 20.0


@dataclass(frozen=True)
class SignalTable:
    """Time series by column name, with units.

    Parameters
    ----------
    time : ndarray, shape (n,)
        Sample times [s], strictly increasing.
    data : dict of str to ndarray
        Columns, each shape (n,). Marker columns may hold NaN (missing); others must be finite.
    units : dict of str to str
        Unit of each column (``"m"``, ``"N"``, ``"N*m"``, ``"V"``, ``"deg"``, ``"1"`` ...).
    source : str
        File the table came from (used in messages).
    frame : str
        Axis convention of marker and force coordinates (see the module docstring).
    events : dict of str to list of float
        Named events and their times [s] (D-Flow record files).
    meta : dict
        Anything else (trial metadata ...).
    """

    time: np.ndarray
    data: dict[str, np.ndarray]
    units: dict[str, str]
    source: str = ""
    frame: str = "unknown"
    events: dict[str, list[float]] = field(default_factory=dict)
    meta: dict[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        where = self.source or "table"
        t = np.asarray(self.time, dtype=float)
        if t.ndim != 1 or t.size < 2:
            raise MotionIdError(f"{where}: needs at least 2 samples, got {t.size}")
        check_time(where, t)
        if self.frame not in FRAMES:
            raise MotionIdError(f"{where}: frame must be one of {FRAMES}, got {self.frame!r}")
        data = {}
        for name, v in self.data.items():
            arr = np.asarray(v, dtype=float)
            if arr.shape != t.shape:
                raise MotionIdError(
                    f"{where}, column {name!r}: {arr.size} samples, time has {t.size}"
                )
            if not is_marker_column(name):
                bad = np.flatnonzero(~np.isfinite(arr))
                if bad.size:
                    raise MotionIdError(
                        f"{where}, column {name!r}: sample {bad[0]} (t = {t[bad[0]]:g} s) is "
                        f"{arr[bad[0]]}; only marker columns may have missing values"
                    )
            data[name] = arr
        missing_units = [c for c in data if c not in self.units]
        if missing_units:
            raise MotionIdError(f"{where}: no unit given for column(s) {missing_units[:5]}")
        object.__setattr__(self, "time", t)
        object.__setattr__(self, "data", data)
        object.__setattr__(self, "units", {c: self.units[c] for c in data})
        self._check_marker_units()

    def _check_marker_units(self) -> None:
        for name in self.markers:
            for col in self.marker_columns(name):
                v = self.data[col]
                if self.units[col] != "m":
                    raise MotionIdError(
                        f"{self.source}, column {col!r}: marker coordinates must be in metres, "
                        f"the unit is {self.units[col]!r}"
                    )
                big = np.flatnonzero(np.abs(np.nan_to_num(v)) > MAX_MARKER_M)
                if big.size:
                    raise MotionIdError(
                        f"{self.source}, column {col!r}: {v[big[0]]:g} at t = "
                        f"{self.time[big[0]]:g} s is not a position in metres (millimetres, or "
                        f"units mixed between columns?)"
                    )

    # ---- facts ------------------------------------------------------------------------------
    @property
    def columns(self) -> list[str]:
        """Column names in order."""
        return list(self.data)

    @property
    def markers(self) -> list[str]:
        """Names of the markers (columns ``NAME.PosX`` ...), in order of appearance."""
        out: list[str] = []
        for c in self.data:
            if is_marker_column(c) and c[:-5] not in out:
                out.append(c[:-5])
        return out

    def marker_columns(self, name: str) -> list[str]:
        """The coordinate columns of marker ``name``."""
        cols = [f"{name}.Pos{a}" for a in "XYZ" if f"{name}.Pos{a}" in self.data]
        if not cols:
            raise MotionIdError(
                f"{self.source}: no marker {name!r}; markers are {self.markers[:20]}"
            )
        return cols

    def marker(self, name: str) -> np.ndarray:
        """Coordinates of marker ``name`` [m], shape (n, 2 or 3)."""
        return np.column_stack([self.data[c] for c in self.marker_columns(name)])

    def sagittal(self, name: str) -> np.ndarray:
        """Marker ``name`` in the sagittal plane [m], shape (n, 2): (forward, up)."""
        if self.frame not in _SAGITTAL_AXES:
            raise MotionIdError(
                f"{self.source}: axis convention unknown (frame {self.frame!r}); cannot tell "
                f"the sagittal plane"
            )
        (fwd, sign), up = _SAGITTAL_AXES[self.frame]
        cols = {c[-4:]: self.data[c] for c in self.marker_columns(name)}
        if fwd not in cols or up not in cols:
            raise MotionIdError(f"{self.source}: marker {name!r} has no {fwd} and {up} columns")
        return np.column_stack([sign * cols[fwd], cols[up]])

    def channel(self, name: str) -> np.ndarray:
        """Column ``name``."""
        if name not in self.data:
            raise MotionIdError(
                f"{self.source}: no column {name!r}; columns are {self.columns[:20]}"
                f"{' ...' if len(self.data) > 20 else ''}"
            )
        return self.data[name]

    @property
    def duration(self) -> float:
        """Length [s]."""
        return float(self.time[-1] - self.time[0])

    @property
    def rate_hz(self) -> float:
        """Median sampling rate [Hz]."""
        return float(1.0 / np.median(np.diff(self.time)))

    # ---- transformations -------------------------------------------------------------------
    def with_columns(self, data: dict[str, np.ndarray], units: dict[str, str]) -> SignalTable:
        """A copy with columns added or replaced."""
        return replace(self, data={**self.data, **data}, units={**self.units, **units})

    def window(self, t0: float, t1: float) -> SignalTable:
        """The part with ``t0 <= t <= t1`` [s]."""
        if not t0 < t1:
            raise MotionIdError(f"window start {t0} s must be before its end {t1} s")
        keep = (self.time >= t0) & (self.time <= t1)
        if keep.sum() < 2:
            raise MotionIdError(
                f"{self.source}: window {t0:g}-{t1:g} s holds {int(keep.sum())} samples; the "
                f"table spans {self.time[0]:g}-{self.time[-1]:g} s"
            )
        return replace(self, time=self.time[keep], data={k: v[keep] for k, v in self.data.items()},
                       meta={**self.meta, "window": [float(t0), float(t1)]})


def is_marker_column(name: str) -> bool:
    """True for ``NAME.PosX``/``PosY``/``PosZ`` column names."""
    return len(name) > 5 and name[-5:] in (".PosX", ".PosY", ".PosZ")


def check_time(where: str | Path, t: np.ndarray, lines: np.ndarray | None = None,
               column: str = "time") -> None:
    """Raise unless ``t`` is finite and strictly increasing; name the line when known."""
    def loc(i: int) -> str:
        return f"line {int(lines[i])}" if lines is not None else f"sample {i}"

    bad = np.flatnonzero(~np.isfinite(t))
    if bad.size:
        raise MotionIdError(f"{where}, {loc(bad[0])}, column {column!r}: time {t[bad[0]]} s")
    steps = np.diff(t)
    bad = np.flatnonzero(steps <= 0)
    if bad.size:
        i = bad[0] + 1
        what = "repeats" if steps[bad[0]] == 0 else "goes back from"
        raise MotionIdError(
            f"{where}, {loc(i)}, column {column!r}: time {t[i]:.6g} s {what} "
            f"{t[i - 1]:.6g} s on the previous row (time must increase strictly)"
        )
