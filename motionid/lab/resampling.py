"""Tables on a uniform time grid (D-Flow time stamps step irregularly, 8-12 ms).

:func:`uniform` interpolates every column linearly onto ``t0 + k / rate``; a marker sample that
is missing (all coordinates exactly zero, the D-Flow way, or NaN) is NaN first, and every new
sample next to a missing one is missing too, so gaps stay gaps instead of being drawn towards
zero. ``meta["resampled"]`` states the method, the old step range and the new rate.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from motionid.errors import MotionIdError
from motionid.signal_table import SignalTable, is_marker_column

#: Time steps within this relative spread of their median count as uniform.
UNIFORM_TOLERANCE = 0.01
METHOD = ("linear interpolation onto a uniform grid; a sample next to a missing marker sample "
          "is missing")


def is_uniform(time: np.ndarray) -> bool:
    """Whether the steps of ``time`` are all within :data:`UNIFORM_TOLERANCE` of their median."""
    steps = np.diff(np.asarray(time, dtype=float))
    median = float(np.median(steps))
    return bool(np.all(np.abs(steps - median) <= UNIFORM_TOLERANCE * median))


#: Usual motion-capture rates [Hz]; a measured rate within 3 % of one is taken to be it.
COMMON_RATES = (25, 30, 50, 60, 100, 120, 150, 200, 240, 250, 300, 360, 400, 480, 500, 960,
                1000, 2000)


def nominal_rate(time: np.ndarray) -> float:
    """The sample rate [Hz] the mean step stands for: the nearest of :data:`COMMON_RATES` when
    within 3 %, else rounded to a whole number of Hz."""
    t = np.asarray(time, dtype=float)
    rate = (t.size - 1) / float(t[-1] - t[0])
    near = min(COMMON_RATES, key=lambda r: abs(r - rate))
    return float(near) if abs(near - rate) <= 0.03 * near else float(max(1, round(rate)))


def _interp_with_gaps(t: np.ndarray, v: np.ndarray, tu: np.ndarray) -> np.ndarray:
    idx = np.clip(np.searchsorted(t, tu, side="right") - 1, 0, t.size - 2)
    w = (tu - t[idx]) / (t[idx + 1] - t[idx])
    a, b = v[idx], v[idx + 1]
    out = a + w * (b - a)  # NaN when either neighbour is NaN
    exact = np.isclose(w, 0.0, atol=1e-9)
    out[exact] = a[exact]
    return out


def uniform(table: SignalTable, rate_hz: float | None = None,
            span: tuple[float, float] | None = None,
            extra: dict[str, tuple[np.ndarray, np.ndarray, str]] | None = None) -> SignalTable:
    """``table`` on a uniform grid (module docstring).

    Parameters
    ----------
    table : SignalTable
    rate_hz : float, optional
        The new rate [Hz]; default :func:`nominal_rate` of the table.
    span : (float, float), optional
        First and last time [s] (inside the table); default the table's span.
    extra : dict, optional
        Columns of another time base to put on the same grid: name -> (time [s], values, unit)
        (a D-Flow record file's channels).

    Returns
    -------
    SignalTable
    """
    rate = nominal_rate(table.time) if rate_hz is None else float(rate_hz)
    if not rate > 0:
        raise MotionIdError(f"resampling rate must be positive, got {rate_hz!r}")
    t0, t1 = span if span is not None else (float(table.time[0]), float(table.time[-1]))
    tu = t0 + np.arange(int(np.floor((t1 - t0) * rate + 1e-9)) + 1) / rate
    if tu.size < 2:
        raise MotionIdError(f"{table.source}: {t0:g}-{t1:g} s at {rate:g} Hz gives fewer than 2 "
                            f"samples")
    data, units = {}, dict(table.units)
    markers = set(table.markers)
    for name in markers:
        cols = table.marker_columns(name)
        xyz = np.column_stack([table.data[c] for c in cols])
        missing = np.isnan(xyz).any(axis=1) | (xyz == 0.0).all(axis=1)
        for c in cols:
            v = table.data[c].copy()
            v[missing] = np.nan
            data[c] = _interp_with_gaps(table.time, v, tu)
    for c, v in table.data.items():
        if not is_marker_column(c):
            data[c] = np.interp(tu, table.time, v)
    for c, (t, v, unit) in (extra or {}).items():
        if t[0] > t0 + 1e-9 or t[-1] < t1 - 1e-9:
            raise MotionIdError(f"{table.source}: column {c!r} spans {t[0]:g}-{t[-1]:g} s, "
                                f"not all of {t0:g}-{t1:g} s")
        data[c], units[c] = np.interp(tu, t, v), unit
    steps = np.diff(table.time)
    note = {"method": METHOD, "rate_hz": rate,
            "steps_before_ms": [float(steps.min() * 1e3), float(steps.max() * 1e3)]}
    return replace(table, time=tu, data=data, units=units,
                   meta={**table.meta, "resampled": note})
