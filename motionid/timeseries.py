"""The time-series base of the data objects: one time vector and the samples that go with it.

:class:`TimeSeries` owns what :class:`~motionid.recording.Recording`,
:class:`~motionid.walking_recording.WalkingRecording` and :class:`~motionid.signal_table.SignalTable`
share: the checks of the time vector and of each per-sample column, :meth:`~TimeSeries.window`,
:attr:`~TimeSeries.duration`, :attr:`~TimeSeries.rate_hz`, interpolation at other times and
:meth:`~TimeSeries.resampled`. A subclass is a frozen dataclass with a ``meta`` dict field; it
names its per-sample fields in :attr:`~TimeSeries.sample_fields` (each an array of shape (n,), a
dict of such arrays, or None) and calls ``super().__post_init__()`` first in its own.

Errors are :class:`~motionid.errors.MotionIdError` naming the object (:meth:`TimeSeries.label`),
the column and the offending sample and value.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any, ClassVar, TypeVar

import numpy as np

from motionid.errors import MotionIdError

T = TypeVar("T", bound="TimeSeries")

#: Relative tolerance [-] on window and resampling limits (times are compared to within
#: ``TIME_TOLERANCE * max(1, |t_end|)`` seconds).
TIME_TOLERANCE = 1e-9


@dataclass(frozen=True)
class TimeSeries:
    """Samples at strictly increasing times (base of the data objects; see the module docstring).

    Parameters
    ----------
    time : ndarray, shape (n,)
        Sample times [s]: finite, strictly increasing, at least :attr:`min_samples` of them.
    """

    time: np.ndarray

    #: What the data are called in messages ("recording", "table" ...).
    noun: ClassVar[str] = "time series"
    #: Fewest samples an instance may hold.
    min_samples: ClassVar[int] = 3
    #: Fields holding one value per sample (arrays, dicts of arrays, or None).
    sample_fields: ClassVar[tuple[str, ...]] = ()
    #: Of :attr:`sample_fields`, those resampled by holding a sample rather than interpolating
    #: (0/1 event timelines); see :meth:`held_at`.
    held_fields: ClassVar[tuple[str, ...]] = ()

    def __post_init__(self) -> None:
        where = self.label()
        t = _float_array(where, "time", self.time)
        if t.ndim != 1:
            raise MotionIdError(f"{where}, column 'time': must be one-dimensional, got {t.shape}")
        if t.size < self.min_samples:
            raise MotionIdError(
                f"{where} has {t.size} samples; at least {self.min_samples} are needed"
            )
        check_time(where, t)
        object.__setattr__(self, "time", t)

    def label(self) -> str:
        """What error messages call this object (:attr:`noun`, or e.g. its source file)."""
        return self.noun

    # ---- basic facts -------------------------------------------------------------------------
    @property
    def duration(self) -> float:
        """Length [s] from the first to the last sample."""
        return float(self.time[-1] - self.time[0])

    @property
    def rate_hz(self) -> float:
        """Median sampling rate [Hz]."""
        return float(1.0 / np.median(np.diff(self.time)))

    # ---- checks for subclasses ---------------------------------------------------------------
    def column(self, name: str, values: Any, *, finite: bool = True, hint: str = "") -> np.ndarray:
        """``values`` as a float array of one value per sample, or a :class:`MotionIdError`.

        Checks that they are numeric, one-dimensional, as many as the samples and (unless
        ``finite`` is False) finite; ``hint`` is appended to the non-finite message.
        """
        where = self.label()
        arr = _float_array(where, name, values)
        if arr.ndim != 1:
            raise MotionIdError(
                f"{where}, column {name!r}: must be one-dimensional, got {arr.shape}"
            )
        if arr.size != self.time.size:
            raise MotionIdError(
                f"{where}, column {name!r}: {arr.size} samples, time has {self.time.size}"
            )
        bad = np.flatnonzero(~np.isfinite(arr)) if finite else np.empty(0, int)
        if bad.size:
            i = bad[0]
            raise MotionIdError(
                f"{where}, column {name!r}: {bad.size} non-finite value(s); first at sample {i} "
                f"(t = {self.time[i]:g} s): {arr[i]}{hint}"
            )
        return arr

    # ---- values at other times ---------------------------------------------------------------
    def values_at(self, values: np.ndarray, times: np.ndarray) -> np.ndarray:
        """Linear interpolation of per-sample ``values`` (shape (n,) or (n, k)) at ``times`` [s].

        Times outside the recorded span take the end values (:func:`numpy.interp`).
        """
        tt = np.asarray(times, dtype=float)
        v = np.asarray(values, dtype=float)
        if v.ndim == 1:
            return np.interp(tt, self.time, v)
        return np.column_stack([np.interp(tt, self.time, v[:, j]) for j in range(v.shape[1])])

    def held_at(self, values: np.ndarray, times: np.ndarray) -> np.ndarray:
        """``values`` of the first sample at or after each of ``times`` [s] (within 1e-9 s).

        For event timelines (1 in stance, 0 in swing) that must not be interpolated; times past
        the last sample take its value.
        """
        tt = np.asarray(times, dtype=float)
        idx = np.clip(np.searchsorted(self.time, tt - 1e-9), 0, self.time.size - 1)
        return np.asarray(values)[idx]

    # ---- transformations ---------------------------------------------------------------------
    def window(self: T, t0: float, t1: float) -> T:
        """The part with ``t0 <= t <= t1`` [s]; times keep their values, ``meta["window"]`` is set.

        Raises
        ------
        MotionIdError
            When ``t0`` is not before ``t1``, the window reaches outside the recorded span, or
            it holds fewer than :attr:`min_samples` samples.
        """
        lo, hi = float(self.time[0]), float(self.time[-1])
        if not (t0 < t1):
            raise MotionIdError(f"window start {t0} s must be before its end {t1} s")
        tol = TIME_TOLERANCE * max(1.0, abs(hi))
        if t0 < lo - tol or t1 > hi + tol:
            where = "" if self.label() == self.noun else f"{self.label()}: "
            raise MotionIdError(
                f"{where}window {t0}-{t1} s lies outside the {self.noun}, which spans "
                f"{lo:g}-{hi:g} s"
            )
        keep = (self.time >= t0 - tol) & (self.time <= t1 + tol)
        n = int(keep.sum())
        if n < self.min_samples:
            raise MotionIdError(
                f"{self.label()}: window {t0}-{t1} s holds {n} samples; at least "
                f"{self.min_samples} are needed"
            )
        return self._rebuilt(self.time[keep], lambda v, held: v[keep],
                             window=[float(t0), float(t1)])

    def resampled(self: T, times: np.ndarray) -> T:
        """The same signals at ``times`` [s] (strictly increasing, inside the recorded span).

        Signals are interpolated linearly, event timelines (:attr:`held_fields`) hold the
        sample at or after each time (:meth:`held_at`); ``meta["resampled"]`` records the rate
        before and the number of samples after.
        """
        tt = np.asarray(times, dtype=float)
        where = f"{self.label()}: resampling times"
        if tt.ndim != 1 or tt.size < self.min_samples:
            raise MotionIdError(
                f"{where}: need a 1-D array of at least {self.min_samples}, got shape {tt.shape}"
            )
        check_time(where, tt)
        lo, hi = float(self.time[0]), float(self.time[-1])
        tol = TIME_TOLERANCE * max(1.0, abs(hi))
        if tt[0] < lo - tol or tt[-1] > hi + tol:
            raise MotionIdError(
                f"{where}: {tt[0]:g}-{tt[-1]:g} s lie outside the recorded span {lo:g}-{hi:g} s"
            )

        def at(v: np.ndarray, held: bool) -> np.ndarray:
            return self.held_at(v, tt) if held else self.values_at(v, tt)

        return self._rebuilt(tt, at, resampled={"from_hz": self.rate_hz, "samples": int(tt.size)})

    def _rebuilt(self: T, time: np.ndarray, fn, **meta: Any) -> T:
        """A copy at ``time`` with ``fn(values, held)`` applied to every per-sample field."""
        changes: dict[str, Any] = {}
        for name in self.sample_fields:
            value = getattr(self, name)
            held = name in self.held_fields
            if isinstance(value, dict):
                changes[name] = {k: fn(v, held) for k, v in value.items()}
            elif value is not None:
                changes[name] = fn(value, held)
        return replace(self, time=time, **changes, meta={**self.meta, **meta})


def _float_array(where: str, name: str, values: Any) -> np.ndarray:
    try:
        return np.asarray(values, dtype=float)
    except (TypeError, ValueError):
        raise MotionIdError(f"{where}, column {name!r}: not numeric") from None


def check_time(where: str | Path, t: np.ndarray, lines: np.ndarray | None = None,
               column: str = "time") -> None:
    """Raise unless ``t`` is finite and strictly increasing.

    ``where`` names the object or file; ``lines`` (the file line of each sample, for readers)
    names the line of the first bad sample instead of its index.
    """
    def loc(i: int) -> str:
        return f"line {int(lines[i])}" if lines is not None else f"sample {i}"

    bad = np.flatnonzero(~np.isfinite(t))
    if bad.size:
        raise MotionIdError(f"{where}, {loc(bad[0])}, column {column!r}: time {t[bad[0]]} s")
    steps = np.diff(t)
    bad = np.flatnonzero(steps <= 0)
    if not bad.size:
        return
    i = bad[0] + 1
    if lines is None:
        raise MotionIdError(
            f"{where}: time must be strictly increasing: sample {i} has t = {t[i]} s after "
            f"t = {t[i - 1]} s"
        )
    what = "repeats" if steps[bad[0]] == 0 else "goes back from"
    raise MotionIdError(
        f"{where}, {loc(i)}, column {column!r}: time {t[i]:.6g} s {what} {t[i - 1]:.6g} s on "
        f"the previous row (time must increase strictly)"
    )
