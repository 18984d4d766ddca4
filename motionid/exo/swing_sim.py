r"""Swing-leg simulation: the controller drives a thigh and shank hanging from the recorded hip.

During every swing the swing leg's sensors come from a simulated two-link pendulum instead of
the recording; the hip joint moves as recorded (its position relative to the stance ankle from
the stance leg's angles, low-passed and differentiated twice) and the trunk angle is the recorded one. The
thigh (absolute angle :math:`\phi_1`) and the shank with the foot lumped at the ankle
(:math:`\phi_2`) obey

.. math::

    M(\phi) \ddot\phi + c(\phi, \dot\phi) = Q_g(\phi, \ddot r_\mathrm{hip}) +
    (\tau_h + \tau_k,\; -\tau_k),

with the hip torque :math:`\tau_h` acting on the thigh against the trunk and the knee torque
:math:`\tau_k` on the knee flexion :math:`\phi_1 - \phi_2`. The commanded torques are held over
each 5 ms tick and integrated by RK4 in substeps. Masses, centres of mass and inertias come from
:class:`~motionid.plants.gait_parameters.GaitParameters` (Winter's proportions scaled to the
wearer) plus the device's own parts and motors (:class:`DeviceInertia`, assumed values). The
motors' reflected inertia matters: with the human leg alone the knee's D term (80 N m s/rad
over a 5 ms hold) is close to the limit of a sampled PD loop and rings at the Nyquist rate.
At the controller's heel strike (from the recorded force) the simulated ankle's
distance from where the last references sent it is the landing error; how far that commanded
point lies from the estimator's target (reach and angle limits) is reported apart. The knee
has a passive hard stop at full extension.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from motionid.errors import MotionIdError
from motionid.exo import layout as L
from motionid.exo.config import ExoConfig
from motionid.exo.controller import ExoController
from motionid.exo.leg_inertia import DeviceInertia, LegInertia
from motionid.exo.strides import ankles
from motionid.filters import lowpass
from motionid.plants.gait_parameters import GaitParameters

#: Passive hard stop of the knee at full extension: N m/rad and N m s/rad below 0 rad.
KNEE_STOP_STIFFNESS = 1000.0
KNEE_STOP_DAMPING = 10.0


def _rhs(s: np.ndarray, tau_h: float, tau_k: float, ax: float, ay: float, g: float,
         leg: LegInertia) -> np.ndarray:
    p1, p2, w1, w2 = s
    gx, gy = -ax, -g - ay
    knee = p1 - p2
    if knee < 0.0:  # the knee's hard stop at full extension
        tau_k += -KNEE_STOP_STIFFNESS * knee - KNEE_STOP_DAMPING * (w1 - w2)
    m12 = leg.m2 * leg.l1 * leg.c2 * math.cos(p1 - p2) - leg.j_knee
    m11 = leg.i1 + leg.m1 * leg.c1**2 + leg.m2 * leg.l1**2 + leg.j_hip + leg.j_knee
    m22 = leg.i2 + leg.m2 * leg.c2**2 + leg.j_knee
    h = leg.m2 * leg.l1 * leg.c2 * math.sin(p1 - p2)
    q1 = (leg.m1 * leg.c1 + leg.m2 * leg.l1) * (gx * math.cos(p1) + gy * math.sin(p1)) \
        - h * w2 * w2 + tau_h + tau_k
    q2 = leg.m2 * leg.c2 * (gx * math.cos(p2) + gy * math.sin(p2)) + h * w1 * w1 - tau_k
    det = m11 * m22 - m12 * m12
    return np.array([w1, w2, (m22 * q1 - m12 * q2) / det, (m11 * q2 - m12 * q1) / det])


@dataclass(frozen=True)
class SwingSimulation:
    """Result of :func:`simulate_swings`.

    Attributes
    ----------
    landing_error : ndarray
        Distance of the simulated ankle at each heel strike from where the controller's last
        references sent it (the landing target, pulled inside the leg's reach and the angle
        limits) [m].
    landing_error_x, landing_error_y : ndarray
        Its components (simulated minus target) [m].
    landing_time : ndarray
        Heel-strike times [s].
    commands : ndarray
        Every tick's commands.
    sensors : ndarray
        Every tick's sensors as the controller saw them (swing legs simulated).
    driven_fraction : ndarray
        Per driven swing, the fraction of its ticks with the leg driven.
    passive_landings : ndarray
        Heel-strike times of swings that were not driven at their end (a fault, see the
        controller's log) [s]; they have no target and are left out of the errors.
    target_shortfall : ndarray
        Per driven swing, the distance from the commanded ankle position of the last tick to
        the estimator's landing target [m]: nonzero where the target was beyond the leg's
        reach (pulled in by ``reach_fraction``) or outside the angle limits.
    """

    landing_error: np.ndarray
    landing_error_x: np.ndarray
    landing_error_y: np.ndarray
    landing_time: np.ndarray
    commands: np.ndarray
    sensors: np.ndarray
    driven_fraction: np.ndarray
    passive_landings: np.ndarray
    target_shortfall: np.ndarray

    def summary(self) -> dict[str, Any]:
        """JSON-ready figures."""
        e = self.landing_error
        return {"foot_landing_error_m": e.tolist(), "foot_landing_error_max_m": float(e.max()),
                "foot_landing_error_median_m": float(np.median(e)), "strides": int(e.size),
                "landing_time_s": self.landing_time.tolist(),
                "passive_landings_s": self.passive_landings.tolist(),
                "target_shortfall_m": self.target_shortfall.tolist()}


def _hip_accelerations(sensors: np.ndarray, config: ExoConfig, lowpass_hz: float
                       ) -> list[tuple[np.ndarray, np.ndarray]]:
    """Per stance leg, the hip's acceleration (x, y) [m/s^2] relative to that leg's ankle,
    from the low-passed recorded kinematics."""
    t = sensors[:, 0]
    rate = 1.0 / float(np.median(np.diff(t)))
    out = []
    for stance in (0, 1):
        x, y, _, _ = ankles(sensors, stance, config.thigh, config.shank)
        x, y = lowpass(-x, rate, lowpass_hz), lowpass(-y, rate, lowpass_hz)
        out.append((np.gradient(np.gradient(x, t), t), np.gradient(np.gradient(y, t), t)))
    return out


def _filled(sensors: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The sensors with rows lost to a recording hole (NaN, :func:`motionid.exo.sensors.
    sensor_matrix` ``max_gap``) interpolated in time, and which rows were lost: the body moved
    on while the data were lost, so the simulated hip follows the interpolated motion."""
    out = sensors.copy()
    lost = ~np.isfinite(sensors[:, 1:]).all(axis=1)
    if lost.any() and not lost.all():
        t = sensors[:, 0]
        for j in range(1, sensors.shape[1]):
            out[lost, j] = np.interp(t[lost], t[~lost], sensors[~lost, j])
    return out, lost


def _swing_ankle(row: list[float], leg: int, config: ExoConfig) -> tuple[float, float]:
    """Leg ``leg``'s ankle relative to the other leg's ankle [m] for one sensor row."""
    r = np.array([row])
    sx, sy, _, _ = ankles(r, leg, config.thigh, config.shank)
    tx, ty, _, _ = ankles(r, 1 - leg, config.thigh, config.shank)
    return float(sx[0] - tx[0]), float(sy[0] - ty[0])


def _with_simulated_legs(row: list[float], state: list[np.ndarray | None]) -> list[float]:
    """The sensor row with each simulated swing leg's hip and knee (angles and rates) in place
    of the recorded ones; ``state`` per leg: thigh and shank absolute angles and rates."""
    trunk, trunk_rate = row[L.S_TRUNK], row[L.S_TRUNK_RATE]
    for i in (0, 1):
        if state[i] is not None:
            p1, p2, w1, w2 = state[i]
            o = L.S_LEG[i]
            row[o + L.S_HIP] = p1 - trunk
            row[o + L.S_HIP_RATE] = w1 - trunk_rate
            row[o + L.S_KNEE] = p1 - p2
            row[o + L.S_KNEE_RATE] = w1 - w2
    return row


def _recorded_leg(row: list[float], leg: int) -> np.ndarray:
    """The leg's absolute thigh and shank angles and rates in a sensor row (a swing's start)."""
    so = L.S_LEG[leg]
    trunk, trunk_rate = row[L.S_TRUNK], row[L.S_TRUNK_RATE]
    ph = trunk + row[so + L.S_HIP]
    return np.array([ph, ph - row[so + L.S_KNEE], trunk_rate + row[so + L.S_HIP_RATE],
                     trunk_rate + row[so + L.S_HIP_RATE] - row[so + L.S_KNEE_RATE]])


def _advance(s: np.ndarray, out: list[float], leg: int, hip_acc: tuple[np.ndarray, np.ndarray],
             k: int, h: float, substeps: int, g: float, leg_i: LegInertia) -> np.ndarray:
    """The swing leg's state one tick on: RK4 substeps of ``h`` [s] under the commanded
    torques, the hip acceleration interpolated within the tick."""
    ax_, ay_ = hip_acc
    th, tk = out[L.C_LEG[leg] + L.C_HIP_TORQUE], out[L.C_LEG[leg] + L.C_KNEE_TORQUE]
    for j in range(substeps):
        f = (j + 0.5) / substeps
        a_x = ax_[k] + f * (ax_[k + 1] - ax_[k])
        a_y = ay_[k] + f * (ay_[k + 1] - ay_[k])
        k1 = _rhs(s, th, tk, a_x, a_y, g, leg_i)
        k2 = _rhs(s + h / 2 * k1, th, tk, a_x, a_y, g, leg_i)
        k3 = _rhs(s + h / 2 * k2, th, tk, a_x, a_y, g, leg_i)
        k4 = _rhs(s + h * k3, th, tk, a_x, a_y, g, leg_i)
        s = s + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    return s


def simulate_swings(sensors: np.ndarray, config: ExoConfig, body: GaitParameters,
                    substeps: int = 5, accel_lowpass_hz: float = 8.0,
                    device: DeviceInertia | None = None) -> SwingSimulation:
    """Replay ``sensors`` with every swing leg simulated and driven by the controller.

    Parameters
    ----------
    sensors : ndarray, shape (ticks, 13)
        Recorded sensors (:func:`motionid.exo.sensors.sensor_matrix`) at ``config.rate_hz``.
        Rows of NaN (a hole in the recording, ``max_gap``) reach the controller as lost data;
        the simulated hip follows the motion interpolated across them.
    config : ExoConfig
    body : GaitParameters
        Segment masses and inertias of the wearer.
    substeps : int
        RK4 substeps per tick (default 5, 1 ms at 200 Hz).
    device : DeviceInertia, optional
        The exoskeleton's swing-leg parts and motors (default :class:`DeviceInertia`).
    accel_lowpass_hz : float
        Zero-lag low-pass of the hip position before it is differentiated twice [Hz] (8).

    Returns
    -------
    SwingSimulation
    """
    if substeps < 1:
        raise MotionIdError(f"swing simulation substeps must be at least 1, got {substeps}")
    leg_i = LegInertia.from_parameters(body, config.thigh, config.shank, device)
    g = body["g"]
    t = sensors[:, 0]
    phys, lost = _filled(sensors)
    hip_acc = _hip_accelerations(phys, config, accel_lowpass_hz)
    ctl = ExoController(config)
    cmds = np.empty((t.size, L.N_COMMANDS))
    seen = np.empty_like(sensors)
    state: list[np.ndarray | None] = [None, None]
    errs, ex, ey, when, frac, passive = [], [], [], [], [], []
    driven_last = [False, False]
    short: list[float] = []
    last_short = [math.nan, math.nan]
    driven_ticks = [0, 0]
    swing_ticks = [0, 0]
    prev_phase = [None, None]
    last_target = [(math.nan, math.nan), (math.nan, math.nan)]
    for k in range(t.size):
        row = _with_simulated_legs(phys[k].tolist(), state)
        seen[k] = sensors[k] if lost[k] else row
        out = ctl.step(seen[k].tolist() if lost[k] else row)
        cmds[k] = out
        for i in (0, 1):
            o, so = L.C_LEG[i], L.S_LEG[i]
            phase = out[o + L.C_PHASE]
            if prev_phase[i] == 1.0 and phase == 0.0:  # toe off: start from the recording
                state[i] = _recorded_leg(row, i)
                driven_ticks[i] = swing_ticks[i] = 0
                last_target[i] = (math.nan, math.nan)
            elif prev_phase[i] == 0.0 and phase == 1.0 and state[i] is not None:  # heel strike
                lx, ly = _swing_ankle(row, i, config)
                dx, dy = lx - last_target[i][0], ly - last_target[i][1]
                errs.append(math.hypot(dx, dy))
                short.append(last_short[i])
                ex.append(dx)
                ey.append(dy)
                when.append(t[k])
                frac.append(driven_ticks[i] / max(swing_ticks[i], 1))
                passive.append(not driven_last[i])
                state[i] = None
            prev_phase[i] = phase
            driven_last[i] = out[o + L.C_ACTIVE] == 1.0
            if driven_last[i]:  # where the references send the ankle (stance ankle frame)
                r = list(row)
                r[so + L.S_HIP], r[so + L.S_KNEE] = out[o + L.C_HIP_REF], out[o + L.C_KNEE_REF]
                last_target[i] = _swing_ankle(r, i, config)
                last_short[i] = math.hypot(last_target[i][0] - out[o + L.C_TARGET_X],
                                           last_target[i][1] - out[o + L.C_TARGET_Y])
                driven_ticks[i] += 1
            if state[i] is not None:
                swing_ticks[i] += 1
        if k + 1 < t.size:
            h = (t[k + 1] - t[k]) / substeps
            for i in (0, 1):
                if state[i] is not None:
                    state[i] = _advance(state[i], out, i, hip_acc[1 - i], k, h, substeps, g, leg_i)
    keep = ~np.asarray(passive, dtype=bool)
    if not keep.any():
        raise MotionIdError("swing simulation: no driven swing ended in a heel strike")
    w = np.asarray(when)
    return SwingSimulation(np.asarray(errs)[keep], np.asarray(ex)[keep], np.asarray(ey)[keep],
                           w[keep], cmds, seen, np.asarray(frac)[keep], w[~keep],
                           np.asarray(short)[keep])
