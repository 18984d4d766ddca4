"""Linear controllers with feedback delays: FPDTD and LSCTD (source §4.2.2).

Both act on the error state ``s = [e_a, e_h, -theta_a', -theta_h']`` with ``e = ref - theta``.

* FPDTD (14 parameters): ``tau_o = kpass_o e_o(t) + sum_i K_oi s_i(t - delay_o)`` — passive
  stiffness on the present angle plus a full PD gain matrix on the state delayed by one
  identified, continuous delay per joint (Goodworth & Peterka 2018).
* LSCTD (34 parameters): ``tau = sum_i K^i s(t - d_i)`` with fixed delays ``d_i``
  (default 0, 60, 120, 180 ms) and one 2x4 gain matrix per delay.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import casadi as ca
import numpy as np

from motionid.controllers.base import Controller
from motionid.controllers.linear import FPD, GAIN_BOUND, JOINTS, REF_BOUND
from motionid.errors import MotionIdError

STATES = ("ankle", "hip", "ankle_rate", "hip_rate")
#: Default upper bound on identified delays [s].
DELAY_BOUND = 0.3


def error_state(x: Any, ref_a: Any, ref_h: Any) -> Any:
    """``[ref_a - theta_a, ref_h - theta_h, -theta_a', -theta_h']``."""
    return ca.vertcat(ref_a - x[0], ref_h - x[1], -x[2], -x[3])


class FPDTD(Controller):
    """Passive stiffness plus full PD on per-joint delayed states (14 parameters).

    Parameters: ``kpass_ankle, kpass_hip`` [N m/rad], the eight FPD gains (names as in
    :class:`~motionid.controllers.linear.FPD`), ``delay_ankle, delay_hip`` [s] and
    ``ref_ankle, ref_hip`` [rad].

    Parameters
    ----------
    max_delay : float
        Upper bound of the identified delays [s] (default 0.3 s).
    """

    #: the two-link standing plant: ankle and hip angles and rates, ankle and hip torques
    n_x = 4
    n_tau = 2

    name = "fpdtd"
    parameter_names = ("kpass_ankle", "kpass_hip") + FPD.parameter_names[:8] + (
        "delay_ankle", "delay_hip", "ref_ankle", "ref_hip")
    parameter_units = ("N m/rad", "N m/rad") + FPD.parameter_units[:8] + ("s", "s", "rad", "rad")

    def __init__(self, max_delay: float = DELAY_BOUND) -> None:
        if not (isinstance(max_delay, int | float) and np.isfinite(max_delay) and max_delay > 0):
            raise MotionIdError(f"fpdtd: max_delay must be a positive number of seconds, "
                                f"got {max_delay!r}")
        self.delay_bound = float(max_delay)

    def default_bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """Passive stiffness [0, 5000]; FPD gains as FPD; delays [0, max_delay]; refs +-0.5 rad."""
        g, r = GAIN_BOUND, REF_BOUND
        flo, fhi = FPD().default_bounds()
        lo = np.r_[0.0, 0.0, flo[:8], 0.0, 0.0, -r, -r]
        hi = np.r_[g, g, fhi[:8], self.delay_bound, self.delay_bound, r, r]
        return lo, hi

    def scale(self) -> np.ndarray:
        """1000 (stiffness), 100 (damping), 0.1 s (delays), 0.1 rad (references)."""
        return np.r_[1000.0, 1000.0, FPD().scale()[:8], 0.1, 0.1, 0.1, 0.1]

    def max_delay(self, upper: np.ndarray) -> float:
        """The larger of the two delays' upper bounds [s]."""
        return float(max(upper[10], upper[11]))

    def torque(self, x: Any, p: Any, delayed: Any = None) -> Any:
        """Joint torques [N m]."""
        ref_a, ref_h = p[12], p[13]
        taus = []
        for o in range(2):
            xd = x if delayed is None else delayed(p[10 + o])
            s = error_state(xd, ref_a, ref_h)
            gains = ca.horzcat(*(p[2 + 4 * o + i] for i in range(4)))
            passive = p[o] * ((ref_a, ref_h)[o] - x[o])
            taus.append(passive + gains @ s)
        return ca.vertcat(*taus)

    def summary(self, p: Any) -> dict[str, float]:
        """Parameters, with the delays also in milliseconds."""
        out = self.as_dict(p)
        out["delay_ankle_ms"] = 1000 * out["delay_ankle"]
        out["delay_hip_ms"] = 1000 * out["delay_hip"]
        return out

    def to_dict(self) -> dict:
        """``{"controller": "fpdtd", "max_delay": ...}``."""
        return {"controller": self.name, "max_delay": self.delay_bound}


class LSCTD(Controller):
    """Sum of full gain matrices on the state now and at fixed delays (``8 D + 2`` parameters).

    Parameter names ``kp_<out>_<in>_d<i>`` [N m/rad] and ``kd_<out>_<in>_d<i>`` [N m s/rad] for
    delay index ``i``, then ``ref_ankle, ref_hip`` [rad]. With the default delays
    (0, 60, 120, 180 ms) there are 34 parameters, as in the source.

    Parameters
    ----------
    delays : sequence of float
        Feedback delays [s], non-negative, distinct, increasing; default (0, 0.06, 0.12, 0.18).
    """

    #: the two-link standing plant: ankle and hip angles and rates, ankle and hip torques
    n_x = 4
    n_tau = 2

    name = "lsctd"

    def __init__(self, delays: Sequence[float] = (0.0, 0.06, 0.12, 0.18)) -> None:
        try:
            d = np.asarray([float(v) for v in delays])
        except (TypeError, ValueError):
            raise MotionIdError(f"lsctd: delays must be numbers of seconds, got {delays!r}") from None
        if d.size < 1:
            raise MotionIdError("lsctd: delays must list at least one delay, got none")
        if not np.all(np.isfinite(d)) or np.any(d < 0):
            raise MotionIdError(f"lsctd: delays must be >= 0 s, got {d.tolist()}")
        if np.any(np.diff(d) <= 0):
            raise MotionIdError(f"lsctd: delays must be strictly increasing, got {d.tolist()}")
        self.delays = tuple(float(v) for v in d)
        names, units = [], []
        for i in range(d.size):
            for o in JOINTS:
                for kind, unit in (("kp", "N m/rad"), ("kd", "N m s/rad")):
                    for j in JOINTS:
                        names.append(f"{kind}_{o}_{j}_d{i}")
                        units.append(unit)
        self._names = tuple(names) + ("ref_ankle", "ref_hip")
        self._units = tuple(units) + ("rad", "rad")

    @property
    def parameter_names(self) -> tuple[str, ...]:
        """Gains per delay (ankle row, hip row: kp on e_a, e_h, kd on rates), references."""
        return self._names

    @property
    def parameter_units(self) -> tuple[str, ...]:
        """Units of :attr:`parameter_names`."""
        return self._units

    def default_bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """All gains within +-5000 (delayed gains can take either sign); refs +-0.5 rad."""
        n = 8 * len(self.delays)
        g, r = GAIN_BOUND, REF_BOUND
        return np.r_[np.full(n, -g), -r, -r], np.r_[np.full(n, g), r, r]

    def scale(self) -> np.ndarray:
        """1000 for stiffness-like, 100 for damping-like gains, 0.1 rad for references."""
        one = np.array([1000.0, 1000.0, 100.0, 100.0] * 2)
        return np.r_[np.tile(one, len(self.delays)), 0.1, 0.1]

    def max_delay(self, upper: np.ndarray) -> float:
        """The longest configured delay [s]."""
        return self.delays[-1]

    def torque(self, x: Any, p: Any, delayed: Any = None) -> Any:
        """Joint torques [N m]."""
        nd = len(self.delays)
        ref_a, ref_h = p[8 * nd], p[8 * nd + 1]
        tau = 0
        for i, d in enumerate(self.delays):
            xd = x if (delayed is None or d == 0) else delayed(d)
            k = ca.vertcat(*(ca.horzcat(*(p[8 * i + 4 * o + c] for c in range(4))) for o in range(2)))
            tau = tau + k @ error_state(xd, ref_a, ref_h)
        return tau

    def gain_matrices(self, p: Any) -> np.ndarray:
        """Gain matrices ``K^i``, shape ``(n_delays, 2, 4)``, on ``[e_a, e_h, -theta_a', -theta_h']``."""
        v = self.check_parameters(p)
        return v[: 8 * len(self.delays)].reshape(len(self.delays), 2, 4)

    def summary(self, p: Any) -> dict[str, float]:
        """Parameters, and the steady-state (summed over delays) gains ``kp_<o>_<i>_sum``."""
        out = self.as_dict(p)
        total = self.gain_matrices(p).sum(axis=0)
        labels = [f"{k}_{j}" for k in ("kp", "kd") for j in JOINTS]
        for o, jo in enumerate(JOINTS):
            for c, lab in enumerate(labels):
                kind, j = lab.split("_")
                out[f"{kind}_{jo}_{j}_sum"] = float(total[o, c])
        return out

    def to_dict(self) -> dict:
        """``{"controller": "lsctd", "delays": [...]}``."""
        return {"controller": self.name, "delays": list(self.delays)}
