"""Gait cycles of one leg on a node grid, and a reference cycle time-scaled to them.

A cycle runs from a heel strike of the leg to its next one. At each node the cycle fraction
``c`` (0 at heel strike, 1 at the next) and the phase of the impedance law
(:mod:`motionid.controllers.impedance`) follow from the leg's heel strikes and toe offs.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from motionid.errors import MotionIdError

#: Harmonics of the Fourier series a reference cycle is fitted with.
HARMONICS = 8


@dataclass(frozen=True)
class CycleNodes:
    """Where each node lies in its gait cycle.

    Attributes
    ----------
    fraction : ndarray, shape (N,)
        Cycle fraction 0-1 at each node.
    duration : ndarray, shape (N,)
        Duration of the node's cycle [s].
    phase4 : ndarray of int, shape (N,)
        Four-phase phase 0-3 (early stance, late stance, early swing, late swing).
    heel_strikes : ndarray
        Heel-strike times [s] bounding the cycles (first to last).
    """

    fraction: np.ndarray
    duration: np.ndarray
    phase4: np.ndarray
    heel_strikes: np.ndarray

    def phase(self, phases: int) -> np.ndarray:
        """Phase index 0 .. ``phases - 1`` of each node for a 1-, 2- or 4-phase law."""
        return {1: np.zeros_like(self.phase4), 2: self.phase4 // 2, 4: self.phase4}[phases]


def leg_events(time: np.ndarray, stance: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Heel strikes (swing to stance) and toe offs (stance to swing) [s] of a stance (1) /
    swing (0) timeline sampled at ``time``: the first sample of the new phase."""
    t = np.asarray(time, dtype=float)
    d = np.diff(np.asarray(stance).astype(int))
    return t[np.flatnonzero(d == 1) + 1], t[np.flatnonzero(d == -1) + 1]


def cycle_nodes(time: np.ndarray, heel_strikes: np.ndarray, toe_offs: np.ndarray,
                stance_split: float = 0.5, swing_split: float = 0.5, leg: str = "left"
                ) -> CycleNodes:
    """Cycle fraction, duration and phase at nodes ``time`` [s] from the leg's event times
    [s] (:func:`leg_events` of the recording).

    Nodes of complete cycles (heel strike to heel strike) are placed by their own cycle; nodes
    in the swing before the first heel strike (after a toe off) by the first cycle's duration,
    nodes in the stance after the last heel strike (before the next toe off) by the last
    cycle's (:func:`event_window` gives the nodes that can be placed).

    Raises
    ------
    MotionIdError
        Naming the leg, when there is no complete cycle, a cycle lacks its toe off, or a node
        cannot be placed.
    """
    t = np.asarray(time, dtype=float)
    hs, to = np.asarray(heel_strikes, dtype=float), np.asarray(toe_offs, dtype=float)
    lo, hi = event_window(hs, to, leg)
    if t[0] < lo - 1e-9 or t[-1] > hi + 1e-9:
        raise MotionIdError(f"gait events: nodes {t[0]:.3f}-{t[-1]:.3f} s reach outside what the "
                            f"{leg} leg's events place ({lo:.3f}-{hi:.3f} s: from the toe off "
                            f"before its first heel strike to the toe off after its last)")
    k = np.searchsorted(hs, t + 1e-9, side="right") - 1
    k[(k == hs.size - 1) & (t <= hs[-1] + 1e-9)] = hs.size - 2  # the last heel strike itself
    frac = np.zeros(t.size)
    dur = np.zeros(t.size)
    phase4 = np.zeros(t.size, dtype=int)
    for c in range(-1, hs.size):
        sel = k == c
        if not sel.any():
            continue
        tc = t[sel]
        if c == -1:  # the swing before the first heel strike
            period, start = hs[1] - hs[0], hs[0] - (hs[1] - hs[0])
            off, end = to[to < hs[0]].max(), hs[0]
        elif c == hs.size - 1:  # the stance after the last heel strike
            period, start = hs[-1] - hs[-2], hs[-1]
            off, end = to[to > hs[-1]].min(), hs[-1] + (hs[-1] - hs[-2])
        else:
            period, start, end = hs[c + 1] - hs[c], hs[c], hs[c + 1]
            offs = to[(to > hs[c]) & (to < hs[c + 1])]
            if offs.size != 1:
                raise MotionIdError(f"gait events: the {leg} cycle {hs[c]:.3f}-{hs[c + 1]:.3f} s "
                                    f"has {offs.size} toe offs (needs one)")
            off = offs[0]
        frac[sel] = np.clip((tc - start) / period, 0.0, 1.0)
        dur[sel] = period
        split1 = start + stance_split * (off - start) if c >= 0 else -np.inf
        split2 = off + swing_split * (end - off)
        # an event 1e-9 s or less after a node is at it (as held_at takes the stance): node
        # times built as t0 + k h miss the events by rounding
        eps = 1e-9
        phase4[sel] = np.select([tc < split1 - eps, tc < off - eps, tc < split2 - eps], [0, 1, 2], 3)
    return CycleNodes(frac, dur, phase4, hs)


def event_window(heel_strikes: np.ndarray, toe_offs: np.ndarray, leg: str = "left"
                 ) -> tuple[float, float]:
    """The times [s] whose gait-cycle place the leg's events fix: from the toe off before the
    first heel strike (else that heel strike) to the toe off after the last (else that heel
    strike).

    Raises
    ------
    MotionIdError
        For fewer than two heel strikes.
    """
    hs, to = np.asarray(heel_strikes, dtype=float), np.asarray(toe_offs, dtype=float)
    if hs.size < 2:
        raise MotionIdError(f"gait events: the {leg} leg has {hs.size} heel strike(s); an "
                            f"impedance law needs at least one complete gait cycle (two heel "
                            f"strikes)")
    before, after = to[to < hs[0]], to[to > hs[-1]]
    return (float(before.max()) if before.size else float(hs[0]),
            float(after.min()) - 1e-6 if after.size else float(hs[-1]))


def _basis(fraction: np.ndarray, derivative: bool = False) -> np.ndarray:
    w = 2 * np.pi * np.asarray(fraction, dtype=float)
    cols = [np.zeros_like(w) if derivative else np.ones_like(w)]
    for n in range(1, HARMONICS + 1):
        if derivative:
            cols += [-2 * np.pi * n * np.sin(n * w), 2 * np.pi * n * np.cos(n * w)]
        else:
            cols += [np.cos(n * w), np.sin(n * w)]
    return np.column_stack(cols)


@dataclass(frozen=True)
class ReferenceCycle:
    """A periodic reference motion per joint over the gait cycle, as Fourier coefficients.

    Attributes
    ----------
    coefficients : dict of str to ndarray
        Per joint, ``2 * HARMONICS + 1`` coefficients of the angle [rad] in the cycle fraction.
    """

    coefficients: dict[str, np.ndarray]

    @classmethod
    def fit(cls, fraction: np.ndarray, angles: dict[str, np.ndarray]) -> ReferenceCycle:
        """Least-squares fit to samples ``angles[joint]`` [rad] at cycle fractions 0-1.

        Raises
        ------
        MotionIdError
            For fewer samples than coefficients, or samples that are not finite.
        """
        c = np.asarray(fraction, dtype=float).ravel()
        if c.size < 2 * HARMONICS + 1:
            raise MotionIdError(f"reference cycle: {c.size} samples, needs at least "
                                f"{2 * HARMONICS + 1}")
        b = _basis(c)
        out = {}
        for j, y in angles.items():
            y = np.asarray(y, dtype=float).ravel()
            if y.shape != c.shape or not np.all(np.isfinite(y)):
                raise MotionIdError(f"reference cycle: column {j} must hold {c.size} finite "
                                    f"angles [rad]")
            out[j] = np.linalg.lstsq(b, y, rcond=None)[0]
        return cls(out)

    @classmethod
    def zero(cls, joints: tuple[str, ...]) -> ReferenceCycle:
        """Zero angles (the source's real-data variant)."""
        return cls({j: np.zeros(2 * HARMONICS + 1) for j in joints})

    def angle(self, joint: str, fraction: np.ndarray) -> np.ndarray:
        """Reference angle [rad] of ``joint`` at cycle fractions."""
        return _basis(np.asarray(fraction) % 1.0) @ self.coefficients[joint]

    def rate(self, joint: str, fraction: np.ndarray, duration: np.ndarray) -> np.ndarray:
        """Reference rate [rad/s] time-scaled to cycles of ``duration`` [s]."""
        return (_basis(np.asarray(fraction) % 1.0, derivative=True) @ self.coefficients[joint]
                / np.asarray(duration, dtype=float))

    def to_dict(self) -> dict:
        """``{joint: coefficients}`` (JSON-ready)."""
        return {j: c.tolist() for j, c in self.coefficients.items()}

    @classmethod
    def from_dict(cls, data: dict) -> ReferenceCycle:
        """Inverse of :meth:`to_dict`."""
        return cls({j: np.asarray(c, dtype=float) for j, c in data.items()})


def average_cycle(time: np.ndarray, angles: dict[str, np.ndarray], stance: np.ndarray,
                  leg: str = "left", samples: int = 101) -> ReferenceCycle:
    """The average cycle of ``angles`` [rad] over the leg's complete cycles (each
    time-normalized heel strike to heel strike), fitted as a :class:`ReferenceCycle`."""
    t = np.asarray(time, dtype=float)
    hs, _ = leg_events(t, stance)
    if hs.size < 2:
        raise MotionIdError(f"reference cycle: the {leg} leg has no complete gait cycle")
    grid = np.linspace(0.0, 1.0, samples)
    mean = {}
    for j, y in angles.items():
        cyc = [np.interp(hs[c] + grid * (hs[c + 1] - hs[c]), t, y) for c in range(hs.size - 1)]
        mean[j] = np.mean(cyc, axis=0)
    return ReferenceCycle.fit(grid, mean)
