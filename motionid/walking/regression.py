"""Controller parameters from a dynamically consistent open-loop solution, by least squares.

Given states and joint torques that explain a walking recording with every joint driven open
loop (:func:`motionid.walking.identify.identify_walking` computes them once, ``init="open_loop"``),
the foot-placement controller's parameters that best reproduce the swing hip and knee torques
follow from a small nonlinear least-squares problem: at every swing node the swing target, its
inverse kinematics and the PD law are evaluated on the given states (no dynamics), and the PD
torques are compared with the open-loop ones. It costs seconds and gives each start of the
closed-loop identification a point near the basin of the data's controller, instead of the
controller-off basin (swing gains near zero) that random starts fell into (measured: start
P1 0.001, Kp_hip 84 N m/rad against the true 0.9 and 800).
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np
from scipy.optimize import least_squares

from motionid.walking.transcription import LEG_JOINTS, TORQUE_SCALE, TranscribedWalking


@dataclass(frozen=True)
class TorqueFit:
    """Result of :func:`fit_swing_torques`."""

    parameters: np.ndarray  # SI units, in the controller's parameter order
    rms_torque: float  # [N m], PD minus open-loop swing torques
    evaluations: int
    seconds: float


def swing_rows(tw: TranscribedWalking) -> np.ndarray:
    """``(node, torque column)`` pairs of the PD-driven joints (swing hip and knee)."""
    sch = tw.problem.schedule
    rows = []
    for code, leg in ((1, "right"), (2, "left")):
        j = LEG_JOINTS[leg][0] - 3
        for k in np.flatnonzero(sch.kind == code):
            rows += [(k, j), (k, j + 1)]
    return np.array(rows, dtype=int).reshape(-1, 2)


def fit_swing_torques(tw: TranscribedWalking, states: np.ndarray, torques: np.ndarray,
                      start: np.ndarray) -> TorqueFit:
    """Parameters whose PD torques match ``torques`` at the swing hips and knees.

    Parameters
    ----------
    tw : TranscribedWalking
        The identification NLP (its schedule, controller and bounds are used).
    states : ndarray, shape (N, 18)
        States of an open-loop solution.
    torques : ndarray, shape (N, 6)
        Its joint torques [N m].
    start : ndarray, shape (6,)
        Parameters to start from (SI units).

    Returns
    -------
    TorqueFit
    """
    pb = tw.problem
    scale = np.asarray(pb.controller.scale(), dtype=float)
    rows = swing_rows(tw)
    target = torques[rows[:, 0], rows[:, 1]]

    def residual(ps: np.ndarray) -> np.ndarray:
        p = ps * scale
        z = tw.pack(states, torques, tw.ik_references(states, p), p)
        applied = tw.unpack(z)[1]
        return (applied[rows[:, 0], rows[:, 1]] - target) / TORQUE_SCALE

    lo, hi = pb.lower / scale, pb.upper / scale
    x0 = np.clip(np.asarray(start, dtype=float) / scale, lo, hi)
    t0 = time.perf_counter()
    res = least_squares(residual, x0, bounds=(lo, hi))
    return TorqueFit(res.x * scale, float(np.sqrt(np.mean(res.fun ** 2)) * TORQUE_SCALE),
                     int(res.nfev), time.perf_counter() - t0)
