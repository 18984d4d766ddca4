"""Gait events from vertical ground reaction force, gait cycles and stance/swing timelines.

Heel strike and toe off are found with a Schmitt trigger on the vertical force of one foot: the
foot is in contact once the force exceeds ``threshold + hysteresis`` and stays in contact until it
falls below ``threshold``; the event times are the crossings of ``threshold`` (linearly
interpolated between samples). Contacts shorter than ``min_stance`` and flight phases shorter
than ``min_swing`` are noise and are removed (a short flight is merged into the stance around it).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from motionid.errors import MotionIdError


@dataclass(frozen=True)
class GaitEvents:
    """Heel strikes and toe offs of one foot [s], each sorted.

    Attributes
    ----------
    heel_strikes, toe_offs : ndarray
        Event times [s].
    threshold, hysteresis : float
        Trigger levels used [N].
    """

    heel_strikes: np.ndarray
    toe_offs: np.ndarray
    threshold: float
    hysteresis: float

    @property
    def stride_times(self) -> np.ndarray:
        """Durations of the complete cycles, heel strike to heel strike [s]."""
        return np.diff(self.heel_strikes)

    def stance_fractions(self) -> np.ndarray:
        """Stance duration over cycle duration of each complete cycle."""
        out = []
        for a, b in zip(self.heel_strikes[:-1], self.heel_strikes[1:], strict=True):
            to = self.toe_offs[(self.toe_offs > a) & (self.toe_offs < b)]
            out.append((to[0] - a) / (b - a) if to.size else np.nan)
        return np.asarray(out)


def _crossing(t: np.ndarray, f: np.ndarray, i: int, level: float) -> float:
    """Time where f crosses ``level`` between samples i-1 and i."""
    f0, f1 = f[i - 1], f[i]
    if f1 == f0:
        return float(t[i])
    return float(t[i - 1] + (level - f0) / (f1 - f0) * (t[i] - t[i - 1]))


def detect_events(time: np.ndarray, force: np.ndarray, threshold: float = 30.0,
                  hysteresis: float = 20.0, min_stance: float = 0.2, min_swing: float = 0.1
                  ) -> GaitEvents:
    """Heel strikes and toe offs from one foot's vertical ground reaction force.

    Parameters
    ----------
    time : ndarray, shape (n,)
        Sample times [s], increasing.
    force : ndarray, shape (n,)
        Vertical ground reaction force [N] (positive up, on the foot).
    threshold : float
        Contact ends below this force [N]; events are its crossings (default 30 N).
    hysteresis : float
        Contact starts above ``threshold + hysteresis`` [N] (default 20 N).
    min_stance, min_swing : float
        Shortest accepted contact and flight [s].

    Returns
    -------
    GaitEvents
    """
    t = np.asarray(time, dtype=float)
    f = np.asarray(force, dtype=float)
    if t.ndim != 1 or f.shape != t.shape:
        raise MotionIdError(f"time and force must be 1-D of equal length, got {t.shape} "
                            f"and {f.shape}")
    if t.size < 3 or not np.all(np.diff(t) > 0):
        raise MotionIdError("gait events need at least 3 samples with increasing time")
    if not np.isfinite(f).all():
        i = int(np.flatnonzero(~np.isfinite(f))[0])
        raise MotionIdError(f"vertical force is {f[i]} at t = {t[i]:g} s")
    if hysteresis < 0 or min_stance < 0 or min_swing < 0:
        raise MotionIdError("hysteresis, min_stance and min_swing must not be negative")
    if np.max(f) < threshold + hysteresis:
        raise MotionIdError(
            f"vertical force never exceeds {threshold + hysteresis:g} N (max {np.max(f):.3g} N):"
            f" no foot contact found (force in N, positive up?)"
        )
    on_level = threshold + hysteresis
    contacts: list[list[float]] = []  # [start time or nan, end time or nan]
    state = f[0] >= threshold
    start = np.nan if state else None
    last_below = 0
    for i in range(1, f.size):
        if not state:
            if f[i] < threshold:
                last_below = i
            elif f[i] >= on_level:
                state = True
                start = _crossing(t, f, last_below + 1, threshold)
        elif f[i] < threshold:
            state = False
            contacts.append([start, _crossing(t, f, i, threshold)])
            last_below = i
    if state:
        contacts.append([start, np.nan])
    contacts = _clean(contacts, min_stance, min_swing)
    hs = np.array([c[0] for c in contacts if np.isfinite(c[0])])
    to = np.array([c[1] for c in contacts if np.isfinite(c[1])])
    return GaitEvents(heel_strikes=hs, toe_offs=to, threshold=threshold, hysteresis=hysteresis)


def _clean(contacts: list[list[float]], min_stance: float, min_swing: float) -> list[list[float]]:
    merged: list[list[float]] = []
    for c in contacts:
        if merged and np.isfinite(merged[-1][1]) and np.isfinite(c[0]) \
                and c[0] - merged[-1][1] < min_swing:
            merged[-1][1] = c[1]
        else:
            merged.append(list(c))
    return [c for c in merged
            if not (np.isfinite(c[0]) and np.isfinite(c[1]) and c[1] - c[0] < min_stance)]


def phase_timeline(time: np.ndarray, events: GaitEvents) -> np.ndarray:
    """Phase of every sample: stance (1) or swing (0); -1 when no event was found.

    Before the first event the phase is the one that event ends (swing before a heel strike).
    """
    t = np.asarray(time, dtype=float)
    marks = sorted([(s, 1) for s in events.heel_strikes] + [(s, 0) for s in events.toe_offs])
    out = np.full(t.size, -1, dtype=int)
    for (s, kind), nxt in zip(marks, [*marks[1:], (np.inf, None)], strict=True):
        out[(t >= s) & (t < nxt[0])] = kind
    if marks:  # before the first event: the opposite of what it starts
        first_time, first_kind = marks[0]
        out[t < first_time] = 1 - first_kind
    return out


@dataclass(frozen=True)
class GaitCycles:
    """Signals cut into cycles (heel strike to next heel strike) and time-normalized.

    Attributes
    ----------
    percent : ndarray, shape (p,)
        Cycle percentage 0-100 of each normalized sample.
    cycles : dict of str to ndarray
        By signal, shape (n_cycles, p).
    starts, durations : ndarray
        Start time [s] and duration [s] of each cycle.
    stance_fraction : ndarray
        Toe-off time within each cycle over its duration (NaN without a toe off).
    """

    percent: np.ndarray
    cycles: dict[str, np.ndarray]
    starts: np.ndarray
    durations: np.ndarray
    stance_fraction: np.ndarray

    def mean(self, name: str) -> np.ndarray:
        """Mean over cycles of signal ``name``, shape (p,)."""
        return self.cycles[name].mean(axis=0)

    def std(self, name: str) -> np.ndarray:
        """Standard deviation over cycles of signal ``name``, shape (p,)."""
        return self.cycles[name].std(axis=0, ddof=1) if len(self.starts) > 1 \
            else np.zeros_like(self.percent)


def gait_cycles(time: np.ndarray, signals: dict[str, np.ndarray], events: GaitEvents,
                points: int = 101, min_duration: float = 0.4, max_duration: float = 3.0
                ) -> GaitCycles:
    """Cut signals into gait cycles and resample each cycle to ``points`` samples (0-100 %).

    Cycles whose duration lies outside ``[min_duration, max_duration]`` [s] (a missed event)
    are dropped.
    """
    t = np.asarray(time, dtype=float)
    if points < 2:
        raise MotionIdError(f"points per cycle must be at least 2, got {points}")
    hs = events.heel_strikes
    pairs = [(a, b) for a, b in zip(hs[:-1], hs[1:], strict=True)
             if min_duration <= b - a <= max_duration and a >= t[0] and b <= t[-1]]
    if not pairs:
        raise MotionIdError(
            f"no complete gait cycle between {min_duration:g} and {max_duration:g} s "
            f"({hs.size} heel strikes found)"
        )
    pct = np.linspace(0.0, 100.0, points)
    out = {}
    for name, sig in signals.items():
        s = np.asarray(sig, dtype=float)
        if s.shape != t.shape:
            raise MotionIdError(f"signal {name!r} has shape {s.shape}, time has {t.shape}")
        out[name] = np.array([np.interp(a + pct / 100.0 * (b - a), t, s) for a, b in pairs])
    starts = np.array([a for a, _ in pairs])
    durations = np.array([b - a for a, b in pairs])
    stance = []
    for a, b in pairs:
        to = events.toe_offs[(events.toe_offs > a) & (events.toe_offs < b)]
        stance.append((to[0] - a) / (b - a) if to.size else np.nan)
    return GaitCycles(percent=pct, cycles=out, starts=starts, durations=durations,
                      stance_fraction=np.asarray(stance))
