"""Which leg swings at which collocation node (stance/swing timing from gait events).

A *swing* of a leg runs from its toe off to its next heel strike. Only swings that lie wholly
inside the window (toe off after the first node, heel strike not after the last) are under
foot-placement control; at the nodes of a swing cut by the window edge, and in double support,
every joint is driven by its open-loop torque.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from motionid.errors import MotionIdError

LEGS = ("right", "left")


@dataclass(frozen=True)
class Swing:
    """One swing: ``leg`` lifts off at ``start`` and touches down at ``end`` [s]."""

    leg: str
    start: float
    end: float


@dataclass(frozen=True)
class NodeSchedule:
    """Per-node controller phase of a node grid.

    Attributes
    ----------
    time : ndarray, shape (N,)
        Node times [s].
    kind : ndarray of int, shape (N,)
        0: no swing under control; 1: right leg swinging; 2: left leg swinging.
    tied_leg : ndarray of int, shape (N,)
        At nodes of kind 0, the leg (0 right, 1 left) whose reference angles are tied to its
        actual ones (the next leg to swing), so that the reference rate at the first swing node
        is the leg's actual rate.
    swing_start : ndarray of int, shape (N,)
        Index of the first node of the node's swing (-1 at kind 0).
    swing_time, swing_duration : ndarray, shape (N,)
        Time since the swing's first node and from that node to touch-down [s] (0 at kind 0).
    swings : tuple of Swing
        The controlled swings.
    """

    time: np.ndarray
    kind: np.ndarray
    tied_leg: np.ndarray
    swing_start: np.ndarray
    swing_time: np.ndarray
    swing_duration: np.ndarray
    swings: tuple[Swing, ...]


def swings_from_stance(time: np.ndarray, stance: dict[str, np.ndarray]) -> list[Swing]:
    """Swings from stance (1) / swing (0) timelines sampled at ``time`` [s].

    Event times are taken at the first sample of the new phase. A swing without a toe off or
    heel strike inside the samples is left out.
    """
    t = np.asarray(time, dtype=float)
    out = []
    for leg in LEGS:
        if leg not in stance:
            raise MotionIdError(f"gait events: no stance timeline for the {leg} foot")
        s = np.asarray(stance[leg]).astype(int)
        if s.shape != t.shape:
            raise MotionIdError(f"gait events: {leg} timeline has {s.size} samples, time has {t.size}")
        if np.any(s < 0):
            raise MotionIdError(f"gait events: the {leg} timeline has samples without an event "
                                f"before them (-1)")
        d = np.diff(s)
        offs = np.flatnonzero(d == -1) + 1
        ons = np.flatnonzero(d == 1) + 1
        for i in offs:
            later = ons[ons > i]
            if later.size:
                out.append(Swing(leg, float(t[i]), float(t[later[0]])))
    return sorted(out, key=lambda s: s.start)


def schedule_nodes(time: np.ndarray, swings: list[Swing]) -> NodeSchedule:
    """Assign the controlled swings to the nodes ``time`` [s].

    Raises
    ------
    MotionIdError
        When no swing lies wholly inside the window.
    """
    t = np.asarray(time, dtype=float)
    n = t.size
    kind = np.zeros(n, dtype=int)
    start = np.full(n, -1, dtype=int)
    tau = np.zeros(n)
    dur = np.zeros(n)
    used = []
    for sw in swings:
        if sw.start <= t[0] or sw.end > t[-1]:
            continue
        idx = np.flatnonzero((t >= sw.start) & (t < sw.end))
        if idx.size < 3 or idx[0] == 0:
            continue
        k0 = int(idx[0])
        kind[idx] = 1 if sw.leg == "right" else 2
        start[idx] = k0
        tau[idx] = t[idx] - t[k0]
        dur[idx] = sw.end - t[k0]
        used.append(sw)
    if not used:
        raise MotionIdError(
            f"window {t[0]:.3f}-{t[-1]:.3f} s contains no complete swing (toe off and the next "
            f"heel strike of one foot both inside it); {len(swings)} swing(s) found in all")
    tied = np.zeros(n, dtype=int)
    upcoming = 0
    for k in range(n - 1, -1, -1):  # the next leg to swing, scanning backwards
        if kind[k]:
            upcoming = kind[k] - 1
        tied[k] = upcoming
    return NodeSchedule(t, kind, tied, start, tau, dur, tuple(used))
