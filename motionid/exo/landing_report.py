"""Per-stride diagnosis of a swing-leg simulation: why a foot lands where it lands.

For every swing of :func:`motionid.exo.swing_sim.simulate_swings` that ends in a heel strike
(:func:`stride_report`): its timing against the controller's planned swing duration, the
landing error and how far the commanded point was pulled in from the estimator's target
(reach, angle limits), how often the torques sat at their limits, the ankle's distance from
its reference in the last ticks, how far and how fast the landing target moved late in the
swing, whether the knee ran onto its extension stop, and
whether the swing was passive (the controller's fault bits) or had lost sensor data (a hole in
the recording).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from motionid.exo import layout as L
from motionid.exo.config import ExoConfig
from motionid.exo.strides import ankles
from motionid.exo.swing_sim import SwingSimulation

#: Ticks before the heel strike at which the tracking error is reported (5 ms each at 200 Hz).
TRACKING_TICKS = (10, 5, 2, 1)
#: Ticks over which the landing target's speed is measured (50 ms at 200 Hz).
TARGET_SPEED_TICKS = 10


def _reference_ankle(sim: SwingSimulation, leg: int, config: ExoConfig
                     ) -> tuple[np.ndarray, np.ndarray]:
    """Per tick, the swing ankle where the references put it, relative to the stance ankle [m]
    (NaN where the leg is not driven)."""
    o, so = L.C_LEG[leg], L.S_LEG[leg]
    ref = sim.sensors.copy()
    ref[:, so + L.S_HIP] = sim.commands[:, o + L.C_HIP_REF]
    ref[:, so + L.S_KNEE] = sim.commands[:, o + L.C_KNEE_REF]
    rx, ry, _, _ = ankles(ref, leg, config.thigh, config.shank)
    sx, sy, _, _ = ankles(sim.sensors, 1 - leg, config.thigh, config.shank)
    return rx - sx, ry - sy


def _one(sim: SwingSimulation, config: ExoConfig, leg: int, k0: int, k1: int,
         geo: tuple[np.ndarray, ...]) -> dict[str, Any]:
    o = L.C_LEG[leg]
    c, t = sim.commands, sim.sensors[:, 0]
    act = c[k0:k1, o + L.C_ACTIVE] == 1.0
    ax, ay, rx, ry = geo
    row: dict[str, Any] = {
        "leg": L.LEGS[leg], "toe_off_s": float(t[k0]), "heel_strike_s": float(t[k1]),
        "swing_s": float(t[k1] - t[k0]), "planned_swing_s": config.swing_duration,
        "driven_fraction": float(act.mean()),
        "fault_bits": int(c[k1 - 1, o + L.C_FAULT]),
        "lost_data": bool((~np.isfinite(sim.sensors[k0:k1 + 1, 1:])).any()),
        "passive": bool(c[k1 - 1, o + L.C_ACTIVE] != 1.0)}
    j = np.flatnonzero(np.isclose(sim.landing_time, t[k1]))
    row["landing_error_m"] = float(sim.landing_error[j[0]]) if j.size else None
    row["target_shortfall_m"] = float(sim.target_shortfall[j[0]]) if j.size else None
    if row["passive"]:
        return row
    th, tk = c[k0:k1, o + L.C_HIP_TORQUE][act], c[k0:k1, o + L.C_KNEE_TORQUE][act]
    row["hip_saturated_fraction"] = float(np.mean(np.abs(th) >= config.hip_torque_max * (1 - 1e-9)))
    row["knee_saturated_fraction"] = float(np.mean(np.abs(tk) >= config.knee_torque_max
                                                   * (1 - 1e-9)))
    row["tracking_error_m"] = {f"{-5 * n}ms": float(np.hypot(ax[k1 - n] - rx[k1 - n],
                                                            ay[k1 - n] - ry[k1 - n]))
                               for n in TRACKING_TICKS}
    n = min(TARGET_SPEED_TICKS, k1 - 1 - k0)
    tg = c[:, o + L.C_TARGET_X]
    row["target_speed_m_s"] = float(abs(tg[k1 - 1] - tg[k1 - 1 - n]) / (t[k1 - 1] - t[k1 - 1 - n]))
    knee = sim.sensors[k1 - TARGET_SPEED_TICKS:k1 + 1, L.S_LEG[leg] + L.S_KNEE]
    row["knee_min_late_rad"] = float(np.min(knee))
    half = k0 + int(np.searchsorted(t[k0:k1] - t[k0], config.swing_duration / 2))
    row["target_travel_m"] = float(tg[k1 - 1] - tg[min(half, k1 - 1)])
    return row


def stride_report(sim: SwingSimulation, config: ExoConfig) -> list[dict[str, Any]]:
    """One record per swing (toe off to heel strike), in time order (module docstring).

    Parameters
    ----------
    sim : SwingSimulation
    config : ExoConfig
        The controller's settings of the simulation.

    Returns
    -------
    list of dict
        ``leg``, ``toe_off_s``, ``heel_strike_s``, ``swing_s`` and ``planned_swing_s`` [s],
        ``driven_fraction``, ``fault_bits`` (at the last swing tick), ``lost_data`` (a NaN
        sensor during the swing), ``passive``, ``landing_error_m`` and ``target_shortfall_m``
        (None when passive) and, for driven swings, ``hip_saturated_fraction`` and
        ``knee_saturated_fraction`` (of the driven ticks), ``tracking_error_m`` (ankle minus its
        reference at 50, 25, 10 and 5 ms before the heel strike), ``target_speed_m_s`` (of
        the landing target over the last 50 ms) and ``target_travel_m`` (how far the target
        moved from half the planned swing to the landing), ``knee_min_late_rad`` (the least
        knee flexion over the last 50 ms; below 0 the knee is on its extension stop).
    """
    out = []
    for leg in (0, 1):
        o = L.C_LEG[leg]
        ph = sim.commands[:, o + L.C_PHASE]
        d = np.diff(ph)
        offs, ons = np.flatnonzero(d < 0) + 1, np.flatnonzero(d > 0) + 1
        sx, sy, _, _ = ankles(sim.sensors, leg, config.thigh, config.shank)
        tx, ty, _, _ = ankles(sim.sensors, 1 - leg, config.thigh, config.shank)
        geo = (sx - tx, sy - ty, *_reference_ankle(sim, leg, config))
        for k0 in offs:
            later = ons[ons > k0]
            if later.size:
                out.append(_one(sim, config, leg, int(k0), int(later[0]), geo))
    return sorted(out, key=lambda r: r["heel_strike_s"])
