"""The validated data object that every identification starts from."""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from motionid.errors import MotionIdError
from motionid.lab.signals import lowpass


def _as_1d(name: str, values: Any, n: int | None = None) -> np.ndarray:
    try:
        arr = np.asarray(values, dtype=float)
    except (TypeError, ValueError):
        raise MotionIdError(f"recording column {name!r} is not numeric") from None
    if arr.ndim != 1:
        raise MotionIdError(f"recording column {name!r} must be one-dimensional, got {arr.shape}")
    if n is not None and arr.size != n:
        raise MotionIdError(f"recording column {name!r} has {arr.size} samples, time has {n}")
    bad = np.flatnonzero(~np.isfinite(arr))
    if bad.size:
        raise MotionIdError(
            f"recording column {name!r} has {bad.size} non-finite value(s); first at sample "
            f"{bad[0]} ({arr[bad[0]]})"
        )
    return arr


@dataclass(frozen=True)
class Recording:
    """Measured joint angles and platform motion, in the plant's conventions (SI units).

    Parameters
    ----------
    time : ndarray, shape (n,)
        Sample times [s], strictly increasing.
    angles : dict of str to ndarray
        Joint angles [rad] by joint name (``"ankle"``, ``"hip"``), counter-clockwise positive.
    platform_acceleration : ndarray, shape (n,)
        Platform acceleration [m/s^2], positive along +x of the plant.
    platform_velocity : ndarray, optional
        Platform velocity [m/s]. When given, the mean acceleration over a collocation interval
        is computed from it; otherwise from the integral of ``platform_acceleration``.
    rates : dict of str to ndarray, optional
        Joint angular velocities [rad/s] (initial guess only; finite differences otherwise).
    meta : dict
        Free-form metadata (source file, participant, sign convention ...).
    """

    time: np.ndarray
    angles: dict[str, np.ndarray]
    platform_acceleration: np.ndarray
    platform_velocity: np.ndarray | None = None
    rates: dict[str, np.ndarray] | None = None
    meta: dict[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        t = _as_1d("time", self.time)
        if t.size < 3:
            raise MotionIdError(f"recording has {t.size} samples; at least 3 are needed")
        steps = np.diff(t)
        bad = np.flatnonzero(steps <= 0)
        if bad.size:
            i = bad[0]
            raise MotionIdError(
                f"recording time must be strictly increasing: sample {i + 1} has t = {t[i + 1]} s "
                f"after t = {t[i]} s"
            )
        if not self.angles:
            raise MotionIdError("recording has no joint angles")
        angles = {k: _as_1d(f"{k}_angle", v, t.size) for k, v in self.angles.items()}
        for k, v in angles.items():
            if np.max(np.abs(v)) > 2 * np.pi:
                raise MotionIdError(
                    f"recording column '{k}_angle' reaches {np.max(np.abs(v)):.3g}, more than "
                    f"2 pi: angles must be in radians (convert degrees at the input edge)"
                )
        object.__setattr__(self, "time", t)
        object.__setattr__(self, "angles", angles)
        object.__setattr__(
            self, "platform_acceleration",
            _as_1d("platform_acceleration", self.platform_acceleration, t.size),
        )
        if self.platform_velocity is not None:
            object.__setattr__(
                self, "platform_velocity",
                _as_1d("platform_velocity", self.platform_velocity, t.size),
            )
        if self.rates is not None:
            object.__setattr__(
                self, "rates", {k: _as_1d(f"{k}_rate", v, t.size) for k, v in self.rates.items()}
            )
        object.__setattr__(self, "meta", dict(self.meta))

    # ---- basic facts -------------------------------------------------------------------------
    @property
    def joints(self) -> tuple[str, ...]:
        """Names of the recorded joints."""
        return tuple(self.angles)

    @property
    def duration(self) -> float:
        """Length of the recording [s]."""
        return float(self.time[-1] - self.time[0])

    @property
    def rate_hz(self) -> float:
        """Median sampling rate [Hz]."""
        return float(1.0 / np.median(np.diff(self.time)))

    def angle_matrix(self, joints: tuple[str, ...]) -> np.ndarray:
        """Angles of ``joints`` as an ``(n, len(joints))`` array [rad]."""
        missing = [j for j in joints if j not in self.angles]
        if missing:
            raise MotionIdError(
                f"recording has no angle for joint(s) {missing}; it has {list(self.angles)}"
            )
        return np.column_stack([self.angles[j] for j in joints])

    # ---- transformations ---------------------------------------------------------------------
    def window(self, t0: float, t1: float) -> Recording:
        """The part with ``t0 <= t <= t1`` [s] (times keep their values)."""
        lo, hi = float(self.time[0]), float(self.time[-1])
        if not (t0 < t1):
            raise MotionIdError(f"window start {t0} s must be before its end {t1} s")
        tol = 1e-9 * max(1.0, abs(hi))
        if t0 < lo - tol or t1 > hi + tol:
            raise MotionIdError(
                f"window {t0}-{t1} s lies outside the recording, which spans {lo:g}-{hi:g} s"
            )
        keep = (self.time >= t0 - tol) & (self.time <= t1 + tol)

        def cut(d):
            return None if d is None else {k: v[keep] for k, v in d.items()}

        vel = None if self.platform_velocity is None else self.platform_velocity[keep]
        return replace(
            self, time=self.time[keep], angles=cut(self.angles),
            platform_acceleration=self.platform_acceleration[keep], platform_velocity=vel,
            rates=cut(self.rates), meta={**self.meta, "window": [float(t0), float(t1)]},
        )

    def filtered(self, cutoff_hz: float, order: int = 2) -> Recording:
        """Angles (and rates) low-passed with a zero-lag Butterworth filter."""
        rate = self.rate_hz

        def filt(d):
            return None if d is None else {k: lowpass(v, rate, cutoff_hz, order) for k, v in d.items()}

        return replace(
            self, angles=filt(self.angles), rates=filt(self.rates),
            meta={**self.meta, "filter": {"cutoff_hz": cutoff_hz, "order": order,
                                          "type": "butterworth, zero-lag"}},
        )

    def node_times(self, nodes_per_second: float) -> np.ndarray:
        """Uniform collocation node times [s] spanning the recording."""
        if not nodes_per_second > 0:
            raise MotionIdError(f"nodes per second must be positive, got {nodes_per_second}")
        n = int(np.floor(self.duration * nodes_per_second + 1e-9)) + 1
        if n < 3:
            raise MotionIdError(
                f"{self.duration:g} s at {nodes_per_second:g} nodes/s gives {n} nodes; need >= 3"
            )
        return self.time[0] + np.arange(n) / nodes_per_second

    def angles_at(self, times: np.ndarray, joints: tuple[str, ...]) -> np.ndarray:
        """Angles [rad] at ``times`` by linear interpolation, shape ``(len(times), len(joints))``."""
        m = self.angle_matrix(joints)
        return np.column_stack([np.interp(times, self.time, m[:, j]) for j in range(m.shape[1])])

    def rates_at(self, times: np.ndarray, joints: tuple[str, ...]) -> np.ndarray:
        """Angular velocities [rad/s] at ``times``: recorded rates, or finite differences."""
        if self.rates is not None and all(j in self.rates for j in joints):
            m = np.column_stack([self.rates[j] for j in joints])
        else:
            m = np.gradient(self.angle_matrix(joints), self.time, axis=0)
        return np.column_stack([np.interp(times, self.time, m[:, j]) for j in range(m.shape[1])])

    def interval_acceleration(self, times: np.ndarray) -> np.ndarray:
        """Mean platform acceleration [m/s^2] over each interval ``[t_k, t_k+1]``.

        Computed as the change of platform velocity over the interval divided by its length, so
        that steps of acceleration at pulse edges enter with their true impulse (point samples
        would not). Velocity is the recorded one when present, else the cumulative trapezoidal
        integral of the acceleration.
        """
        vel = self.platform_velocity
        if vel is None:
            acc = self.platform_acceleration
            vel = np.concatenate(
                ([0.0], np.cumsum(0.5 * (acc[1:] + acc[:-1]) * np.diff(self.time)))
            )
        v = np.interp(times, self.time, vel)
        return np.diff(v) / np.diff(times)
