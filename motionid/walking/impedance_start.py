"""A start for the impedance law from the data: the law fitted to the torques of the open-loop
initialization.

The initialization (:meth:`~motionid.walking.impedance_nlp.TranscribedImpedance.open_loop_nlp`)
makes the data's states dynamically consistent with an open-loop torque at every joint. At the
controlled joints the law is linear in its parameters given those states,
``tau_k = B_k tb + Kp_phase(k) (theta_m,k - theta_k) + Kd_phase(k) (theta'_m,k - theta'_k)``,
so the gains and baseline samples that best explain the initialization's torques are a small
bounded linear least-squares problem (seconds at most), solved per joint with a ridge on the
baseline's sample-to-sample differences. It is what the networks' pre-trained start is to the
standing family: a start near the data's optimum, from which the random starts are a check.
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import lsq_linear

from motionid.plants.gait import NQ
from motionid.walking.impedance_problem import TORQUE_INDEX, ImpedanceProblem
from motionid.walking.problem import NX

#: Ridge weight of the baseline-only fit on the baseline's sample differences (per node).
BASELINE_RIDGE = 1e-3
#: The same for the fit of gains and baseline: weaker, since a smoothed baseline leaves torque
#: the gains then take (tests/test_impedance.py measures both).
LAW_RIDGE = 1e-5


def law_columns(problem: ImpedanceProblem, nodes: np.ndarray, joint: str
                ) -> tuple[np.ndarray, np.ndarray]:
    """The law's regressors for ``joint`` at nodes 1 .. N-1 (node 0 has no dynamics): columns
    in the law's order of that joint's gains (``kp``, ``kd`` per phase) then its baseline
    samples; and the torque they are to explain [N m] (the controlled joint's open-loop torque
    in ``nodes``, N x 24)."""
    ctrl = problem.controller
    k = np.arange(1, problem.n_nodes)
    ji = ctrl.joints.index(joint)
    c = problem.coordinate(joint)
    thm, dthm = problem.reference_at_nodes()
    e, ed = thm[k, ji] - nodes[k, c], dthm[k, ji] - nodes[k, NQ + c]
    phase = problem.cycles.phase(ctrl.phases)[k]
    gains = np.zeros((k.size, 2 * ctrl.phases))
    for ph in range(ctrl.phases):
        on = phase == ph
        gains[:, 2 * ph] = np.where(on, e, 0.0)
        gains[:, 2 * ph + 1] = np.where(on, ed, 0.0)
    a = np.hstack([gains, problem.baseline_matrix()[k]])
    return a, nodes[k, NX + TORQUE_INDEX[(ctrl.leg, joint)]]


def _joint_indices(problem: ImpedanceProblem, joint: str) -> np.ndarray:
    ctrl = problem.controller
    gains = [ctrl.gain_index(joint, ph, kind) for ph in range(ctrl.phases) for kind in ("kp", "kd")]
    return np.r_[gains, np.arange(ctrl.baseline_slice(joint).start,
                                  ctrl.baseline_slice(joint).stop)]


def _ridge_rows(n_gains: int, n_knots: int, rows: int, ridge: float) -> np.ndarray:
    d = np.diff(np.eye(n_knots), axis=0)
    return np.hstack([np.zeros((n_knots - 1, n_gains)), np.sqrt(ridge * rows) * d])


def baseline_fit(problem: ImpedanceProblem, nodes: np.ndarray,
                 ridge: float = BASELINE_RIDGE) -> np.ndarray:
    """Baseline samples [N m] (all joints, the law's order) fitted to the initialization's
    torques with the gains at zero (ridge on sample differences)."""
    out = []
    for j in problem.controller.joints:
        a, tau = law_columns(problem, nodes, j)
        b = a[:, 2 * problem.controller.phases:]
        d = np.diff(np.eye(b.shape[1]), axis=0)
        lhs = b.T @ b + ridge * len(b) * d.T @ d
        out.append(np.linalg.solve(lhs, b.T @ tau))
    return np.concatenate(out)


def law_fit(problem: ImpedanceProblem, nodes: np.ndarray, ridge: float = LAW_RIDGE
            ) -> tuple[np.ndarray, dict[str, float]]:
    """The law's parameters (SI, the law's order) that best explain the controlled joints'
    torques of ``nodes`` (N x 24, torques [N m]) within the problem's bounds, and the RMS of
    the torque left unexplained per joint [N m]."""
    ctrl = problem.controller
    p = np.zeros(ctrl.n_p)
    rms = {}
    n_gains = 2 * ctrl.phases
    for j in ctrl.joints:
        a, tau = law_columns(problem, nodes, j)
        idx = _joint_indices(problem, j)
        scale = np.maximum(np.linalg.norm(a, axis=0), 1e-12)
        lhs = np.vstack([a, _ridge_rows(n_gains, a.shape[1] - n_gains, len(a), ridge)]) / scale
        rhs = np.r_[tau, np.zeros(a.shape[1] - n_gains - 1)]
        lo, hi = problem.lower[idx] * scale, problem.upper[idx] * scale
        sol = lsq_linear(lhs, rhs, bounds=(lo, hi), method="bvls")
        p[idx] = sol.x / scale
        rms[j] = float(np.sqrt(np.mean((a @ p[idx] - tau) ** 2)))
    return p, rms
