"""A table of time series with units: what the lab-format readers return before any processing.

Markers are stored as three (or two) columns named ``NAME.PosX``, ``NAME.PosY`` (and
``NAME.PosZ``) in metres, whatever the source format called them. Missing marker samples are NaN
(readers of formats that write missing markers as zeros keep the zeros; :mod:`motionid.markers`
treats both as gaps). ``frame`` names the axis convention
of the coordinates (:mod:`motionid.frames`: ``"dflow"``, ``"opensim"``, ``"sagittal"``,
``"zup"``, a description such as ``"x forward, z up"``, or ``"unknown"``).
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Any, ClassVar

import numpy as np

from motionid.errors import MotionIdError
from motionid.frames import NAMED_FRAMES, UNKNOWN, check_frame, parse_frame
from motionid.timeseries import TimeSeries

#: The named frames (any description :func:`motionid.frames.parse_frame` reads is accepted too).
FRAMES = (*NAMED_FRAMES, UNKNOWN)
#: Largest believable marker coordinate [m]; larger values are millimetres or garbage.
MAX_MARKER_M = 20.0


@dataclass(frozen=True)
class SignalTable(TimeSeries):
    """Time series by column name, with units: a :class:`~motionid.timeseries.TimeSeries`
    (``time`` [s], at least 2 samples) whose columns are ``data``.

    Parameters
    ----------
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

    data: dict[str, np.ndarray]
    units: dict[str, str]
    source: str = ""
    frame: str = "unknown"
    events: dict[str, list[float]] = field(default_factory=dict)
    meta: dict[str, Any] = field(default_factory=dict)

    noun: ClassVar[str] = "table"
    min_samples: ClassVar[int] = 2
    sample_fields: ClassVar[tuple[str, ...]] = ("data",)

    def __post_init__(self) -> None:
        super().__post_init__()
        try:
            object.__setattr__(self, "frame", check_frame(self.frame))
        except MotionIdError as exc:
            raise MotionIdError(f"{self.label()}: {exc}") from None
        hint = "; only marker columns may have missing values"
        data = {name: self.column(name, v, finite=not is_marker_column(name), hint=hint)
                for name, v in self.data.items()}
        missing_units = [c for c in data if c not in self.units]
        if missing_units:
            raise MotionIdError(f"{self.label()}: no unit given for column(s) {missing_units[:5]}")
        object.__setattr__(self, "data", data)
        object.__setattr__(self, "units", {c: self.units[c] for c in data})
        self._check_marker_units()

    def label(self) -> str:
        return self.source or self.noun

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
        """Marker ``name`` in the sagittal plane [m], shape (n, 2): (forward, up), by the
        table's :attr:`frame`."""
        if self.frame == UNKNOWN:
            raise MotionIdError(
                f"{self.source}: axis convention unknown (frame 'unknown'); cannot tell the "
                f"sagittal plane: give the lab frame (--frame zup, dflow, opensim, or "
                f"'x forward, z up')"
            )
        return parse_frame(self.frame).sagittal(self.marker(name))

    def channel(self, name: str) -> np.ndarray:
        """Column ``name``."""
        if name not in self.data:
            raise MotionIdError(
                f"{self.source}: no column {name!r}; columns are {self.columns[:20]}"
                f"{' ...' if len(self.data) > 20 else ''}"
            )
        return self.data[name]

    # ---- transformations -------------------------------------------------------------------
    def with_columns(self, data: dict[str, np.ndarray], units: dict[str, str]) -> SignalTable:
        """A copy with columns added or replaced."""
        return replace(self, data={**self.data, **data}, units={**self.units, **units})


def is_marker_column(name: str) -> bool:
    """True for ``NAME.PosX``/``PosY``/``PosZ`` column names."""
    return len(name) > 5 and name[-5:] in (".PosX", ".PosY", ".PosZ")
