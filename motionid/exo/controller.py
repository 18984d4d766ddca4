"""The exoskeleton foot-placement controller: one 200 Hz step from sensors to commands.

Per tick (:meth:`ExoController.step`):

1. **Checks**: the packet time must advance by at most ``stale_after``; every sensor must be
   finite and in its plausible range (:mod:`motionid.exo.safety`). A bad sensor faults its leg
   (a bad time or trunk sensor both legs); a bad stance-leg sensor also faults the swinging leg.
2. **Phases**: each leg's :class:`~motionid.exo.state_machine.PhaseDetector` on its vertical
   force; a phase longer than ``max_stance`` / ``max_swing`` is a fault.
3. **Estimator** (source eq. 7.1): pelvis position and velocity relative to the stance ankle by
   forward kinematics of the stance leg (:mod:`motionid.exo.kinematics`), the velocity
   low-passed from the swing's first tick on (``velocity_filter``);
   ``x_ifl = P1 x_p + P2 x_p' / omega0`` projected to the end of the planned swing,
   ``x_fp = x_ifl exp(omega0 (T - t))`` (``t`` time since toe off, ``T - t >= 0``), clamped to
   ``step_range`` and moving at most ``target_rate_max`` (one bad sample of the stance leg
   cannot throw the swing).
4. **Path** (eq. 7.2): per axis ``P_sta + (P_des - P_sta) sum_n A_n (t/T)^n`` relative to the
   stance ankle, ``P_sta`` the swing ankle at toe off, ``P_des = (x_fp, landing_height)`` (the
   leg's own landing height); with ``vertical_path="lift"`` the vertical axis is instead the
   line from ``P_sta`` to ``P_des`` plus the leg's lift in metres (:mod:`motionid.exo.lift_path`).
5. **IK** (eq. 7.3), the target first pulled inside ``reach_fraction`` of the leg's reach
   (smoothly from ``reach_soft_fraction`` on, so the knee does not arrive at its limit at speed), by
   Newton's method from the last reference (:mod:`motionid.exo.ik`); the reference rates are
   the backward differences of the reference angles over the tick, as in the walking
   identification (the measured rates on the first tick of a swing). Differencing the
   reference follows the motion of the landing target too, which the path's own velocity
   leaves out (in the swing-leg simulation that omission left the foot 8 cm behind).
6. **PD** at hip and knee of the swing leg, angles, rates and torques clamped; with a
   ``swing_leg_model``, plus the leg's inverse dynamics along the references
   (:mod:`motionid.exo.feedforward`; reference accelerations from the backward difference of
   the reference rates, zero on a swing's first two ticks); zero torque in stance, in double
   support and in every faulted leg.

A leg is driven only in a swing that began (toe off seen) while the other leg stood, with no
fault on it. Faults recover after one full stance with valid sensors. The step creates no array
and calls no solver; the C version (:mod:`motionid.exo.codegen`) does the same operations in
the same order.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from motionid.exo import layout as L
from motionid.exo import safety as S
from motionid.exo.config import ExoConfig
from motionid.exo.feedforward import swing_leg_torques
from motionid.exo.ik import newton_ik
from motionid.exo.kinematics import ankle_from_hip, ankle_velocity
from motionid.exo.state_machine import HEEL_STRIKE, STANCE, SWING, TOE_OFF, PhaseDetector


class _Leg:
    __slots__ = ("detector", "fault", "clean_stance", "swing_ok", "swing_start", "sta_x", "sta_y",
                 "hip_ref", "knee_ref", "ref_time", "target", "bits", "event", "fresh",
                 "hip_rate_ref", "knee_rate_ref", "rate_history", "vel")

    def __init__(self, cfg: ExoConfig) -> None:
        self.detector = PhaseDetector(cfg.grf_threshold, cfg.grf_hysteresis, cfg.min_stance,
                                      cfg.min_swing)
        self.fault = 0
        self.clean_stance = False
        self.swing_ok = False
        self.swing_start = 0.0
        self.sta_x = 0.0
        self.sta_y = 0.0
        self.hip_ref = 0.0
        self.knee_ref = 0.0
        self.ref_time = 0.0
        self.target = 0.0
        self.bits = 0
        self.event = 0
        self.fresh = False
        self.hip_rate_ref = 0.0
        self.knee_rate_ref = 0.0
        self.rate_history = False
        self.vel = 0.0


def _shape(coef: tuple[float, ...], s: float) -> float:
    out = 0.0
    for a in reversed(coef):
        out = (out + a) * s
    return out


class ExoController:
    """The foot-placement controller of a hip-knee exoskeleton (see the module docstring).

    Parameters
    ----------
    config : ExoConfig
        Gains, geometry, swing paths and limits.

    Attributes
    ----------
    log : list of (float, str, int)
        ``(time [s], leg, fault bits)`` each time a leg's fault bits change (set or cleared).
    """

    def __init__(self, config: ExoConfig) -> None:
        self.config = config
        self.out = np.zeros(L.N_COMMANDS)
        self.log: list[tuple[float, str, int]] = []
        self._sensors: Sequence[float] = ()
        c = config
        self._omega0 = c.omega0
        self._px, self._py = c.path_x, c.path_y
        self._reach = c.reach_fraction * (c.thigh + c.shank)
        self._soft = c.reach_soft_fraction * (c.thigh + c.shank)
        self._lift = c.vertical_path == "lift"
        self._lifts = c.lift_horner
        self._model = c.swing_leg_model
        self.reset()

    def reset(self) -> None:
        """Back to the state before the first tick (no phase known, no fault)."""
        self.legs = (_Leg(self.config), _Leg(self.config))
        self._last_time = 0.0
        self._have_time = False
        self.out[:] = 0.0
        self.log = []

    def _checks(self, s: Sequence[float]) -> None:
        c = self.config
        t = s[L.S_TIME]
        packet = 0
        if not math.isfinite(t):
            packet = S.SENSOR_NAN
        elif self._have_time and (t <= self._last_time or t - self._last_time > c.stale_after):
            packet = S.SENSOR_STALE
        if math.isfinite(t) and (not self._have_time or t > self._last_time):
            self._last_time = t
            self._have_time = True
        packet |= S.check_value(s[L.S_TRUNK], *c.trunk_sensor_range)
        packet |= S.check_value(s[L.S_TRUNK_RATE], -c.rate_sensor_max, c.rate_sensor_max)
        r = c.rate_sensor_max
        for i in (0, 1):
            o = L.S_LEG[i]
            b = packet
            b |= S.check_value(s[o + L.S_HIP], *c.hip_sensor_range)
            b |= S.check_value(s[o + L.S_HIP_RATE], -r, r)
            b |= S.check_value(s[o + L.S_KNEE], *c.knee_sensor_range)
            b |= S.check_value(s[o + L.S_KNEE_RATE], -r, r)
            b |= S.check_value(s[o + L.S_GRF], *c.grf_sensor_range)
            self.legs[i].bits = b

    def _set_fault(self, i: int, t: float, bits: int) -> None:
        leg = self.legs[i]
        new = leg.fault | bits
        if new != leg.fault:
            self.log.append((t, L.LEGS[i], new))
        leg.fault = new
        leg.clean_stance = False

    def _phases(self, t: float) -> None:
        c = self.config
        for i in (0, 1):
            leg = self.legs[i]
            leg.event = 0
            if leg.bits:
                continue
            leg.event = leg.detector.update(t, self._sensors[L.S_LEG[i] + L.S_GRF])
        for i in (0, 1):
            leg, other = self.legs[i], self.legs[1 - i]
            if leg.bits:
                self._set_fault(i, t, leg.bits)
                if leg.detector.phase == STANCE and other.detector.phase == SWING and other.swing_ok:
                    self._set_fault(1 - i, t, S.STANCE_LEG_SENSOR)
                continue
            if leg.event == HEEL_STRIKE:
                leg.clean_stance = True
                leg.swing_ok = False
            elif leg.event == TOE_OFF:
                if leg.fault and leg.clean_stance:
                    leg.fault = 0
                    self.log.append((t, L.LEGS[i], 0))
                leg.clean_stance = False
                leg.swing_start = t
                leg.swing_ok = other.detector.phase == STANCE
                leg.fresh = True
            d = t - leg.detector.since
            if leg.detector.phase == STANCE and d > c.max_stance:
                self._set_fault(i, t, S.STANCE_TOO_LONG)
            elif leg.detector.phase == SWING and d > c.max_swing:
                self._set_fault(i, t, S.SWING_TOO_LONG)

    def _drive(self, i: int, t: float, s: Sequence[float]) -> bool:
        """Fill leg ``i``'s commands while it swings under control; False when passive."""
        c = self.config
        leg = self.legs[i]
        out, o = self.out, L.C_LEG[i]
        thigh, shank = c.thigh, c.shank
        so, wo = L.S_LEG[1 - i], L.S_LEG[i]
        trunk = s[L.S_TRUNK]
        ax, ay = ankle_from_hip(trunk, s[so + L.S_HIP], s[so + L.S_KNEE], thigh, shank)
        avx, _ = ankle_velocity(trunk, s[so + L.S_HIP], s[so + L.S_KNEE], s[L.S_TRUNK_RATE],
                                s[so + L.S_HIP_RATE], s[so + L.S_KNEE_RATE], thigh, shank)
        fresh = leg.fresh
        if fresh:  # first driven tick of this swing: path start and IK guess
            leg.fresh = False
            hip, knee = s[wo + L.S_HIP], s[wo + L.S_KNEE]
            sx, sy = ankle_from_hip(trunk, hip, knee, thigh, shank)
            leg.sta_x, leg.sta_y = sx - ax, sy - ay
            leg.hip_ref, leg.knee_ref = hip, knee
            leg.rate_history = False
            leg.vel = avx
        tau = t - leg.swing_start
        x_fp = self._landing_target(leg, t, tau, fresh, ax, avx)
        tx, ty = self._path_point(i, leg, x_fp, tau, ax, ay)
        h, k, ok, iters = newton_ik(tx, ty, trunk, leg.hip_ref, leg.knee_ref, thigh, shank,
                                    c.ik_max_iter, c.ik_tol)
        if not ok:
            self._set_fault(i, t, S.IK_FAILED)
            return False
        h_cmd = S.clamp(h, *c.hip_ref_range)
        k_cmd = S.clamp(k, *c.knee_ref_range)
        tau_h, tau_k = self._torques(leg, t, s, wo, fresh, h, k, h_cmd, k_cmd)
        out[o + L.C_HIP_TORQUE] = S.clamp(tau_h, -c.hip_torque_max, c.hip_torque_max)
        out[o + L.C_KNEE_TORQUE] = S.clamp(tau_k, -c.knee_torque_max, c.knee_torque_max)
        out[o + L.C_HIP_REF] = h_cmd
        out[o + L.C_KNEE_REF] = k_cmd
        out[o + L.C_TARGET_X] = x_fp
        out[o + L.C_TARGET_Y] = c.landing_height[i]
        out[o + L.C_IK_ITER] = iters
        return True

    def _landing_target(self, leg: _Leg, t: float, tau: float, fresh: bool, ax: float,
                        avx: float) -> float:
        """Step 3: the pelvis velocity filtered, the estimator's target projected to the planned
        swing end, clamped and rate limited [m]; ``ax``, ``avx``: the stance ankle's x and x rate
        relative to the hip."""
        c = self.config
        if not fresh:
            if c.velocity_filter > 0.0:  # first-order low-pass, exact for a held input
                leg.vel = leg.vel + (1.0 - math.exp(-(t - leg.ref_time) / c.velocity_filter)) * (
                    avx - leg.vel)
            else:
                leg.vel = avx
        rem = c.swing_duration - tau
        if rem < 0.0:
            rem = 0.0
        w0 = self._omega0
        x_fp = S.clamp((c.p1 * -ax + c.p2 * -leg.vel / w0) * math.exp(w0 * rem), *c.step_range)
        if not fresh:  # the target moves at most target_rate_max
            dmax = c.target_rate_max * (t - leg.ref_time)
            x_fp = S.clamp(x_fp, leg.target - dmax, leg.target + dmax)
        leg.target = x_fp
        return x_fp

    def _path_point(self, i: int, leg: _Leg, x_fp: float, tau: float, ax: float, ay: float
                    ) -> tuple[float, float]:
        """Steps 4-5: the swing ankle's point on the path relative to the hip [m], pulled
        smoothly inside the leg's reach."""
        sn = tau / self.config.swing_duration
        if sn > 1.0:
            sn = 1.0
        dx, dy = x_fp - leg.sta_x, self.config.landing_height[i] - leg.sta_y
        tx = leg.sta_x + dx * _shape(self._px, sn) + ax
        if self._lift:
            coef, total = self._lifts[i]
            ty = leg.sta_y + dy * sn + (_shape(coef, sn) - sn * total) + ay
        else:
            ty = leg.sta_y + dy * _shape(self._py, sn) + ay
        dist = math.sqrt(tx * tx + ty * ty)
        if dist > self._soft:  # smooth pull inside the reach (tanh < 1)
            span = self._reach - self._soft
            pulled = self._soft + span * math.tanh((dist - self._soft) / span)
            tx *= pulled / dist
            ty *= pulled / dist
        return tx, ty

    def _torques(self, leg: _Leg, t: float, s: Sequence[float], wo: int, fresh: bool, h: float,
                 k: float, h_cmd: float, k_cmd: float) -> tuple[float, float]:
        """Step 6 before the torque limits: reference rates, PD and the feedforward [N m]; the
        leg's reference history moves on to this tick."""
        c = self.config
        rm = c.ref_rate_max
        if fresh:  # no reference history yet: follow the measured rates
            hd_ref = S.clamp(s[wo + L.S_HIP_RATE], -rm, rm)
            kd_ref = S.clamp(s[wo + L.S_KNEE_RATE], -rm, rm)
        else:  # backward difference of the reference, as in the walking identification
            dt = t - leg.ref_time
            hd_ref = S.clamp((h - leg.hip_ref) / dt, -rm, rm)
            kd_ref = S.clamp((k - leg.knee_ref) / dt, -rm, rm)
        tau_h = c.kp_hip * (h_cmd - s[wo + L.S_HIP]) + c.kd_hip * (hd_ref - s[wo + L.S_HIP_RATE])
        tau_k = c.kp_knee * (k_cmd - s[wo + L.S_KNEE]) + c.kd_knee * (
            kd_ref - s[wo + L.S_KNEE_RATE])
        if self._model:
            hdd = kdd = 0.0
            if leg.rate_history:  # backward difference of the reference rates
                am = c.ref_accel_max
                dt = t - leg.ref_time
                hdd = S.clamp((hd_ref - leg.hip_rate_ref) / dt, -am, am)
                kdd = S.clamp((kd_ref - leg.knee_rate_ref) / dt, -am, am)
            trunk = s[L.S_TRUNK]
            w1 = s[L.S_TRUNK_RATE] + hd_ref
            ff_h, ff_k = swing_leg_torques(self._model, c.thigh, c.gravity, trunk + h_cmd,
                                           trunk + h_cmd - k_cmd, w1, w1 - kd_ref, hdd, hdd - kdd)
            tau_h += ff_h
            tau_k += ff_k
        leg.rate_history = not fresh
        leg.hip_rate_ref, leg.knee_rate_ref = hd_ref, kd_ref
        leg.hip_ref, leg.knee_ref, leg.ref_time = h, k, t
        return tau_h, tau_k

    def step(self, sensors: Sequence[float]) -> np.ndarray:
        """One control tick.

        Parameters
        ----------
        sensors : sequence of float, length 13
            In :data:`motionid.exo.layout.SENSOR_NAMES` order (a tuple or list of floats is
            fastest).

        Returns
        -------
        ndarray, shape (20,)
            The commands in :data:`motionid.exo.layout.COMMAND_NAMES` order. The same array is
            overwritten by the next tick: copy it to keep it.
        """
        self._sensors = sensors
        self._checks(sensors)
        t = sensors[L.S_TIME]
        self._phases(t)
        out = self.out
        for i in (0, 1):
            leg, other = self.legs[i], self.legs[1 - i]
            o = L.C_LEG[i]
            if leg.swing_ok and other.detector.phase != STANCE:
                leg.swing_ok = False
            driven = (leg.detector.phase == SWING and leg.swing_ok and leg.fault == 0
                      and not leg.bits and not other.bits and self._drive(i, t, sensors))
            if not driven:
                out[o + L.C_HIP_TORQUE] = 0.0
                out[o + L.C_KNEE_TORQUE] = 0.0
                out[o + L.C_HIP_REF] = math.nan
                out[o + L.C_KNEE_REF] = math.nan
                out[o + L.C_TARGET_X] = math.nan
                out[o + L.C_TARGET_Y] = math.nan
                out[o + L.C_IK_ITER] = 0.0
            out[o + L.C_PHASE] = leg.detector.phase
            out[o + L.C_ACTIVE] = 1.0 if driven else 0.0
            out[o + L.C_FAULT] = leg.fault
        return out
