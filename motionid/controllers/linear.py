"""Linear state-feedback controllers: PD (diagonal) and FPD (full gain matrix).

Laws (source eqs. 4.1-4.2, with e = ref - theta):

* PD:  ``tau_a = kp_ankle e_a - kd_ankle theta_a'``, ``tau_h = kp_hip e_h - kd_hip theta_h'``
* FPD: ``tau_o = sum_i kp_<o>_<i> e_i - kd_<o>_<i> theta_i'`` for o, i in {ankle, hip}
"""

from __future__ import annotations

from typing import Any

import casadi as ca
import numpy as np

from motionid.controllers.base import Controller

JOINTS = ("ankle", "hip")
#: Default bound on the magnitude of a gain (N m/rad or N m s/rad), as in the source.
GAIN_BOUND = 5000.0
#: Default bound on the magnitude of a reference angle [rad].
REF_BOUND = 0.5


class PD(Controller):
    """Proportional-derivative control of each joint on its own angle and rate (6 parameters).

    Parameters: ``kp_ankle, kd_ankle, kp_hip, kd_hip`` (N m/rad, N m s/rad; bounds 0...5000)
    and ``ref_ankle, ref_hip`` (rad; bounds -0.5...0.5).
    """

    #: the two-link standing plant: ankle and hip angles and rates, ankle and hip torques
    n_x = 4
    n_tau = 2

    name = "pd"
    parameter_names = ("kp_ankle", "kd_ankle", "kp_hip", "kd_hip", "ref_ankle", "ref_hip")
    parameter_units = ("N m/rad", "N m s/rad", "N m/rad", "N m s/rad", "rad", "rad")

    def default_bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """Gains in [0, 5000], references in [-0.5, 0.5] rad."""
        g, r = GAIN_BOUND, REF_BOUND
        return np.array([0, 0, 0, 0, -r, -r], float), np.array([g, g, g, g, r, r], float)

    def scale(self) -> np.ndarray:
        """Gains of order 1000 N m/rad, 100 N m s/rad; references of order 0.1 rad."""
        return np.array([1000.0, 100.0, 1000.0, 100.0, 0.1, 0.1])

    def torque(self, x: Any, p: Any, delayed: Any = None) -> Any:
        """Joint torques [N m]."""
        kp_a, kd_a, kp_h, kd_h, r_a, r_h = (p[i] for i in range(6))
        return ca.vertcat(
            kp_a * (r_a - x[0]) - kd_a * x[2],
            kp_h * (r_h - x[1]) - kd_h * x[3],
        )

    def gain_matrix(self, p: Any) -> np.ndarray:
        """The 2x4 gain matrix K with ``tau = K (ref_state - x)``."""
        v = self.check_parameters(p)
        return np.array([[v[0], 0, v[1], 0], [0, v[2], 0, v[3]]])

    def to_dict(self) -> dict:
        """``{"controller": "pd"}``."""
        return {"controller": self.name}


class FPD(Controller):
    """Full-state proportional-derivative control (10 parameters).

    Parameters ``kp_<out>_<in>`` [N m/rad] and ``kd_<out>_<in>`` [N m s/rad] for
    out, in in {ankle, hip} (own-joint gains bounded 0...5000, cross gains -5000...5000, as in
    the source), then ``ref_ankle, ref_hip`` [rad].
    """

    #: the two-link standing plant: ankle and hip angles and rates, ankle and hip torques
    n_x = 4
    n_tau = 2

    name = "fpd"
    parameter_names = (
        "kp_ankle_ankle", "kp_ankle_hip", "kd_ankle_ankle", "kd_ankle_hip",
        "kp_hip_ankle", "kp_hip_hip", "kd_hip_ankle", "kd_hip_hip",
        "ref_ankle", "ref_hip",
    )
    parameter_units = ("N m/rad", "N m/rad", "N m s/rad", "N m s/rad") * 2 + ("rad", "rad")

    def default_bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """Own-joint gains [0, 5000], cross gains [-5000, 5000], references [-0.5, 0.5] rad."""
        g, r = GAIN_BOUND, REF_BOUND
        lo = np.array([0, -g, 0, -g, -g, 0, -g, 0, -r, -r], float)
        hi = np.array([g] * 8 + [r, r], float)
        return lo, hi

    def scale(self) -> np.ndarray:
        """Order-of-magnitude scaling: 1000 (stiffness), 100 (damping), 0.1 rad (references)."""
        return np.array([1000.0, 1000.0, 100.0, 100.0, 1000.0, 1000.0, 100.0, 100.0, 0.1, 0.1])

    def torque(self, x: Any, p: Any, delayed: Any = None) -> Any:
        """Joint torques [N m]."""
        err = ca.vertcat(p[8] - x[0], p[9] - x[1], -x[2], -x[3])
        k = ca.vertcat(ca.horzcat(p[0], p[1], p[2], p[3]), ca.horzcat(p[4], p[5], p[6], p[7]))
        return k @ err

    @staticmethod
    def embed_pd(pd_parameters: dict[str, float]) -> dict[str, float]:
        """The FPD parameters equal to a PD controller (zero cross-joint gains).

        PD is nested in FPD, so an identified PD optimum is a feasible FPD start that already
        fits the data; :func:`motionid.identify` takes it through ``initial=[...]``.
        """
        p = pd_parameters
        return {
            "kp_ankle_ankle": p["kp_ankle"], "kp_ankle_hip": 0.0,
            "kd_ankle_ankle": p["kd_ankle"], "kd_ankle_hip": 0.0,
            "kp_hip_ankle": 0.0, "kp_hip_hip": p["kp_hip"],
            "kd_hip_ankle": 0.0, "kd_hip_hip": p["kd_hip"],
            "ref_ankle": p["ref_ankle"], "ref_hip": p["ref_hip"],
        }

    def gain_matrix(self, p: Any) -> np.ndarray:
        """The 2x4 gain matrix K on ``[e_a, e_h, -theta_a', -theta_h']``."""
        v = self.check_parameters(p)
        return v[:8].reshape(2, 4)

    def to_dict(self) -> dict:
        """``{"controller": "fpd"}``."""
        return {"controller": self.name}
