"""Swings of a recorded walk and the leg geometry along them (for personalisation and replay)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from motionid.exo import layout as L


@dataclass(frozen=True)
class SwingSegment:
    """Samples ``start .. end`` (inclusive) of one swing of ``leg`` (0 right, 1 left): ``start``
    the first swing sample (toe off), ``end`` the first stance sample again (heel strike); the
    other leg stands throughout."""

    leg: int
    start: int
    end: int


def swing_segments(stance: np.ndarray) -> list[SwingSegment]:
    """Swings from a (samples, 2) stance timeline (1 stance, 0 swing; right, left), in time order.

    Swings cut by the ends of the timeline, and swings during which the other leg leaves the
    ground, are left out.
    """
    out = []
    for leg in (0, 1):
        s = stance[:, leg].astype(int)
        d = np.diff(s)
        offs = np.flatnonzero(d == -1) + 1
        ons = np.flatnonzero(d == 1) + 1
        for i in offs:
            later = ons[ons > i]
            if later.size and np.all(stance[i:later[0] + 1, 1 - leg] == 1):
                out.append(SwingSegment(leg, int(i), int(later[0])))
    return sorted(out, key=lambda g: g.start)


def ankles(sensors: np.ndarray, leg: int, thigh: float, shank: float
           ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Ankle of ``leg`` relative to its hip, position and velocity ``(x, y, vx, vy)`` per row of a
    sensor matrix (:func:`motionid.exo.sensors.sensor_matrix`) [m, m/s]; the array form of
    :func:`motionid.exo.kinematics.ankle_from_hip` and ``ankle_velocity``."""
    o = L.S_LEG[leg]
    tr, trd = sensors[:, L.S_TRUNK], sensors[:, L.S_TRUNK_RATE]
    h, hd = sensors[:, o + L.S_HIP], sensors[:, o + L.S_HIP_RATE]
    k, kd = sensors[:, o + L.S_KNEE], sensors[:, o + L.S_KNEE_RATE]
    phi = tr + h
    a = phi - k
    x = thigh * np.sin(phi) + shank * np.sin(a)
    y = -thigh * np.cos(phi) - shank * np.cos(a)
    wt = trd + hd
    ws = wt - kd
    vx = thigh * np.cos(phi) * wt + shank * np.cos(a) * ws
    vy = thigh * np.sin(phi) * wt + shank * np.sin(a) * ws
    return x, y, vx, vy

