r"""Foot-placement (stepping) controller of the swing leg (SPEC §8, source 6.2.3).

Four stages, each a small function usable with NumPy numbers or CasADi expressions:

1. **Foot placement** from the pelvis (hip joint) position ``x_p`` and velocity ``x_p'``
   relative to the stance ankle: :math:`x_{ifp} = P_1 x_p + P_2 \dot x_p/\omega_0`,
   :math:`\omega_0 = \sqrt{g/L_{leg}}`, projected to touch-down
   :math:`x_{fp} = x_{ifp} e^{\omega_0 \Delta t}` with :math:`\Delta t` the remaining swing time.
   For ``P1 = P2 = 1`` this is the capture point of the linear inverted pendulum
   :math:`\ddot x = \omega_0^2 x` at the moment of touch-down.
2. **Swing path**: the swing ankle moves, in stance-ankle coordinates, from its position at
   swing start to the target ``(x_fp, y_target)`` along normalized polynomials
   (:class:`motionid.swing_path.SwingPath`, one per axis).
3. **Inverse kinematics** of the two-link leg (source eq. 6.3):
   ``r = l_t (sin phi, -cos phi) + l_s (sin(phi + k), -cos(phi + k))`` with ``phi`` the absolute
   thigh angle (trunk + hip) and ``k`` the knee angle (extension positive, so a bent knee is
   negative), ``r`` the ankle relative to the hip. :func:`ik_residual` gives the equations as
   collocation constraints; :func:`inverse_kinematics` the closed-form solution.
4. **PD tracking** at the swing hip and knee:
   ``tau = Kp (theta_ref - theta) + Kd (theta_ref' - theta')``.

Stance and swing timing (which leg swings, swing start and duration) come from gait events in
the data; they are inputs here, not unknowns. The walking family
(:mod:`motionid.walking.transcription`) imposes the four stages as collocation constraints.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, ClassVar

import casadi as ca
import numpy as np

from motionid.controllers.base import Law
from motionid.errors import MotionIdError
from motionid.swing_path import SwingPath

PARAMETER_NAMES = ("p1_position", "p2_velocity", "kp_hip", "kd_hip", "kp_knee", "kd_knee")
PARAMETER_UNITS = ("-", "-", "N m/rad", "N m s/rad", "N m/rad", "N m s/rad")
#: Ranges the random starts are drawn from (SI units), inside the wider bounds
#: (:meth:`FootPlacementController.default_bounds`): around capture-point theory's P1 = P2 = 1
#: and the exoskeleton's PD gains (source §7).
START_RANGES = {"p1_position": (0.5, 1.5), "p2_velocity": (0.5, 1.5), "kp_hip": (200.0, 2000.0),
                "kd_hip": (10.0, 150.0), "kp_knee": (200.0, 2000.0), "kd_knee": (10.0, 150.0)}
SIDES = ("right", "left")


def _sin(v: Any) -> Any:
    return ca.sin(v) if isinstance(v, ca.SX | ca.MX) else np.sin(v)


def _cos(v: Any) -> Any:
    return ca.cos(v) if isinstance(v, ca.SX | ca.MX) else np.cos(v)


def _exp(v: Any) -> Any:
    return ca.exp(v) if isinstance(v, ca.SX | ca.MX) else np.exp(v)


def leg_forward_kinematics(thigh_angle: Any, knee: Any, thigh: float, shank: float) -> tuple[Any, Any]:
    """Ankle position relative to the hip [m] from the absolute thigh angle and the knee [rad]."""
    a = thigh_angle + knee
    return (thigh * _sin(thigh_angle) + shank * _sin(a),
            -thigh * _cos(thigh_angle) - shank * _cos(a))


def ik_residual(thigh_angle: Any, knee: Any, ankle_x: Any, ankle_y: Any, thigh: float,
                shank: float) -> Any:
    """Inverse kinematics as equations (2 rows, [m]): forward kinematics minus the target."""
    fx, fy = leg_forward_kinematics(thigh_angle, knee, thigh, shank)
    if any(isinstance(v, ca.SX | ca.MX) for v in (fx, fy, ankle_x, ankle_y)):
        return ca.vertcat(fx - ankle_x, fy - ankle_y)
    return np.array([fx - ankle_x, fy - ankle_y], dtype=float)


def inverse_kinematics(ankle_x: float, ankle_y: float, thigh: float, shank: float
                       ) -> tuple[float, float]:
    """Absolute thigh angle and knee angle [rad] (knee bent, i.e. <= 0) that put the ankle at
    ``(ankle_x, ankle_y)`` relative to the hip [m].

    Raises
    ------
    MotionIdError
        When the target is out of reach of the leg.
    """
    dist2 = ankle_x**2 + ankle_y**2
    c = (dist2 - thigh**2 - shank**2) / (2.0 * thigh * shank)
    if not -1.0 <= c <= 1.0:
        raise MotionIdError(
            f"swing ankle target ({ankle_x:.4f}, {ankle_y:.4f}) m is {math.sqrt(dist2):.4f} m from "
            f"the hip, out of reach of thigh {thigh} m and shank {shank} m")
    knee = -math.acos(c)
    phi = math.atan2(ankle_x, -ankle_y) - math.atan2(shank * math.sin(knee),
                                                     thigh + shank * math.cos(knee))
    return phi, knee


def ik_rates(thigh_angle: float, knee: float, ankle_vx: float, ankle_vy: float, thigh: float,
             shank: float) -> tuple[float, float]:
    """Joint rates [rad/s] that move the ankle with velocity ``(vx, vy)`` relative to the hip."""
    a = thigh_angle + knee
    jac = np.array([[thigh * math.cos(thigh_angle) + shank * math.cos(a), shank * math.cos(a)],
                    [thigh * math.sin(thigh_angle) + shank * math.sin(a), shank * math.sin(a)]])
    rates = np.linalg.solve(jac, [ankle_vx, ankle_vy])
    return float(rates[0]), float(rates[1])


@dataclass(frozen=True)
class FootPlacementController(Law):
    """The swing-leg controller; geometry and swing-path shapes fixed, gains identified.

    Parameters
    ----------
    path_x, path_y : SwingPath
        Normalized swing-path shapes of the horizontal and vertical ankle motion.
    thigh, shank : float
        Segment lengths of the swing leg [m].
    leg_length : float
        Pendulum length ``L_leg`` of ``omega_0`` (hip to sole) [m].
    gravity : float
        [m/s^2].
    """

    name: ClassVar[str] = "foot-placement"

    path_x: SwingPath
    path_y: SwingPath
    thigh: float
    shank: float
    leg_length: float
    gravity: float = 9.81

    def __post_init__(self) -> None:
        for name in ("path_x", "path_y"):
            if not isinstance(getattr(self, name), SwingPath):
                raise MotionIdError(f"{name} must be a SwingPath, got {getattr(self, name)!r}")
        for name in ("thigh", "shank", "leg_length", "gravity"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, int | float) or not math.isfinite(v) or v <= 0:
                raise MotionIdError(f"foot-placement setting {name} must be a positive number, "
                                    f"got {v!r}")
        if self.leg_length < max(self.thigh, self.shank):
            raise MotionIdError(f"leg_length = {self.leg_length} m is shorter than a segment "
                                f"(thigh {self.thigh} m, shank {self.shank} m)")

    parameter_names = PARAMETER_NAMES
    parameter_units = PARAMETER_UNITS

    @property
    def omega0(self) -> float:
        """``sqrt(g / L_leg)`` [1/s]."""
        return math.sqrt(self.gravity / self.leg_length)

    def default_bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """P1, P2 in [0, 3]; PD gains up to 5000 N m/rad and 500 N m s/rad."""
        return (np.zeros(6), np.array([3.0, 3.0, 5000.0, 500.0, 5000.0, 500.0]))

    def random_parameters(self, rng: np.random.Generator, lower: np.ndarray,
                          upper: np.ndarray) -> np.ndarray:
        """Uniform within :data:`START_RANGES` (one draw per parameter in their order), then
        within ``[lower, upper]``."""
        p = np.array([rng.uniform(*START_RANGES[k]) for k in self.parameter_names])
        return np.clip(p, lower, upper)

    def to_dict(self) -> dict:
        """Configuration: the swing paths, segment lengths [m] and gravity [m/s^2]."""
        return {"controller": self.name, "path_x": self.path_x.to_dict(),
                "path_y": self.path_y.to_dict(), "thigh": self.thigh, "shank": self.shank,
                "leg_length": self.leg_length, "gravity": self.gravity}

    def scale(self) -> np.ndarray:
        """Typical magnitudes: capture-point gains 1, the exoskeleton's PD gains (source §7)."""
        return np.array([1.0, 1.0, 1600.0, 120.0, 1200.0, 80.0])

    # ---- stage 1 ---------------------------------------------------------------------------
    def instantaneous_placement(self, x_p: Any, xd_p: Any, p1: Any, p2: Any) -> Any:
        """``x_ifp = P1 x_p + P2 x_p' / omega0`` [m], relative to the stance ankle."""
        return p1 * x_p + p2 * xd_p / self.omega0

    def landing_placement(self, x_p: Any, xd_p: Any, remaining: Any, p1: Any, p2: Any) -> Any:
        """Desired touch-down position ``x_ifp exp(omega0 remaining)`` [m]."""
        return self.instantaneous_placement(x_p, xd_p, p1, p2) * _exp(self.omega0 * remaining)

    # ---- stage 2 ---------------------------------------------------------------------------
    def swing_target(self, t: Any, duration: Any, start: tuple[Any, Any], x_p: Any, xd_p: Any,
                     p1: Any, p2: Any, y_target: Any = 0.0) -> tuple[Any, Any]:
        """Desired swing-ankle position ``(x, y)`` [m] in stance-ankle coordinates at swing time
        ``t`` of a swing of ``duration`` [s], starting at ``start``."""
        x_fp = self.landing_placement(x_p, xd_p, duration - t, p1, p2)
        return (self.path_x.position(start[0], x_fp, t, duration),
                self.path_y.position(start[1], y_target, t, duration))

    # ---- stages 3 and 4 --------------------------------------------------------------------
    def reference_angles(self, ankle_rel_hip: tuple[float, float], trunk: float
                         ) -> tuple[float, float]:
        """Hip (thigh relative to trunk) and knee reference angles [rad] by closed-form IK."""
        phi, knee = inverse_kinematics(ankle_rel_hip[0], ankle_rel_hip[1], self.thigh, self.shank)
        return phi - trunk, knee

    def torques(self, p: Any, hip: Any, hip_rate: Any, knee: Any, knee_rate: Any,
                hip_ref: Any, hip_ref_rate: Any, knee_ref: Any, knee_ref_rate: Any
                ) -> tuple[Any, Any]:
        """PD torques [N m] at the swing hip and knee; ``p`` in :data:`PARAMETER_NAMES` order."""
        return (p[2] * (hip_ref - hip) + p[3] * (hip_ref_rate - hip_rate),
                p[4] * (knee_ref - knee) + p[5] * (knee_ref_rate - knee_rate))


def pelvis_relative_state(plant: Any, x: Any, stance: str) -> tuple[Any, Any, Any, Any]:
    """Hip position and velocity relative to the stance ankle of a
    :class:`~motionid.plants.gait.GaitPlant`: ``(x_p, y_p, x_p', y_p')`` [m, m/s].

    ``x`` may be NumPy numbers or a CasADi symbol; CasADi expressions are returned either way.
    """
    if stance not in SIDES:
        raise MotionIdError(f"stance must be one of {SIDES}, got {stance!r}")
    col = 2 if stance == "right" else 4  # landmarks: hip, r knee, r ankle, l knee, l ankle
    q_sym = ca.SX.sym("q", plant.n_q)
    marks = plant.landmarks(q_sym)
    rel = marks[:, 0] - marks[:, col]
    f = ca.Function("pelvis_rel", [q_sym], [rel, ca.jacobian(rel, q_sym)])
    q, v = x[0:plant.n_q], x[plant.n_q:2 * plant.n_q]
    pos, jac = f(q)
    vel = jac @ v
    return pos[0], pos[1], vel[0], vel[1]
