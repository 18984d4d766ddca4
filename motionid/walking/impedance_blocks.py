"""The impedance NLP's per-interval blocks and where their entries go (the engine's assembly,
:mod:`motionid.core.assembly`).

Interval ``k = 1 .. N-1`` sees ``v_k = [w_{k-1}, w_k, p_k]``: the scaled per-node unknowns of
its two nodes and, per controlled joint, the six parameters it touches (the gains ``Kp``,
``Kd`` of node ``k``'s phase and the two baseline samples around the cycle fraction of node
``k - 1`` and of node ``k``; the same parameter may appear twice). Its dynamics residual, its
objective terms and their exact first and second derivatives with respect to ``v_k`` are small
SX functions mapped over the intervals; the entries are scattered into the global sparse
Jacobian and Hessian. Node 0's tracking and the periodicity of the baseline have constant
Hessians.
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np

from motionid.core.assembly import IntervalKind
from motionid.plants.gait import NQ
from motionid.walking.footplacement_blocks import FORCE_SCALE, TORQUE_SCALE
from motionid.walking.impedance_problem import TORQUE_INDEX, ImpedanceProblem
from motionid.walking.problem import NTAU, NX

NWI = NX + NTAU
NODE_SCALE = np.r_[np.ones(NX), np.full(NTAU, TORQUE_SCALE)]
#: Parameters an interval touches per joint: Kp, Kd, two samples at node k-1, two at node k.
NL = 6
#: Objective terms of an interval, in this order (unweighted, each divided by N).
TERMS = ("tracking", "motion", "torque", "impedance", "effort", "acceleration", "pelvis")


def _law(pb: ImpedanceProblem, x, pl, a, thm, dthm):
    """Per controlled joint: (baseline, impedance torque) [N m] at a node with state ``x``,
    physical local parameters ``pl`` (``NL`` per joint, the node's knots at 4, 5) and knot
    weights ``a``."""
    out = []
    for i, j in enumerate(pb.controller.joints):
        c = pb.coordinate(j)
        q = pl[NL * i:NL * (i + 1)]
        base = a[0] * q[4] + a[1] * q[5]
        imp = q[0] * (thm[i] - x[c]) + q[1] * (dthm[i] - x[NQ + c])
        out.append((base, imp))
    return out


@dataclass(frozen=True)
class IntervalBlocks:
    """The mapped interval functions.

    Attributes
    ----------
    kind : IntervalKind
        The intervals' dynamics residual (18 rows), its Jacobian and the Hessian of
        ``lam_f * weights . terms + lam' residual``, mapped, and where each local unknown sits
        (its data: belt velocity, knot weights, reference, measured angles, pelvis target,
        first-interval flag, parameter scales).
    terms : casadi.Function
        The objective terms (:data:`TERMS`), mapped over the intervals.
    applied : casadi.Function
        The applied torques (6) [N m] of one node, not mapped.
    """

    kind: IntervalKind
    terms: ca.Function
    applied: ca.Function


def interval_data(pb: ImpedanceProblem, n_states_total: int, parameter_scale: np.ndarray,
                  first: int = 1) -> tuple[np.ndarray, np.ndarray]:
    """The global index of every interval's local unknowns and its data, one column per node
    ``k = first .. N-1`` (node 0, with ``first=0``, is its own previous node)."""
    ctrl = pb.controller
    n = pb.n_nodes
    k = np.arange(first, n)
    kp_ = np.maximum(k - 1, 0)
    knot, weights = pb.knot_weights()
    phase = pb.cycles.phase(ctrl.phases)
    thm, dthm = pb.reference_at_nodes()
    rows = [kp_ * NWI + i for i in range(NWI)] + [k * NWI + i for i in range(NWI)]
    for j in ctrl.joints:
        b0 = ctrl.baseline_slice(j).start
        kp = np.array([ctrl.gain_index(j, ph, "kp") for ph in phase[k]])
        kd = np.array([ctrl.gain_index(j, ph, "kd") for ph in phase[k]])
        rows += [kp, kd, b0 + knot[kp_], b0 + knot[kp_] + 1, b0 + knot[k], b0 + knot[k] + 1]
    index = np.vstack(rows[:2 * NWI] + [n_states_total + r for r in rows[2 * NWI:]])
    pel = (np.zeros((n, 2)) if pb.pelvis_target is None
           else np.asarray(pb.pelvis_target, dtype=float))
    scales = np.asarray(parameter_scale)[index[2 * NWI:] - n_states_total]
    data = np.vstack([np.asarray(pb.belt_velocity, dtype=float)[k][None],
                      weights[kp_].T, weights[k].T, thm[k].T, dthm[k].T,
                      pb.measured[k].T, pel[k].T, (k > 1).astype(float)[None], scales])
    return index, data


def interval_blocks(pb: ImpedanceProblem, n_states_total: int, parameter_scale: np.ndarray
                    ) -> IntervalBlocks:
    """Build the mapped interval functions of ``pb`` (module docstring)."""
    nj = len(pb.controller.joints)
    index, data = interval_data(pb, n_states_total, parameter_scale)
    K = index.shape[1]
    v = ca.SX.sym("v", 2 * NWI + NL * nj)
    d = ca.SX.sym("d", data.shape[0])
    u, ap, a = d[0], d[1:3], d[3:5]
    thm, dthm = d[5:5 + nj], d[5 + nj:5 + 2 * nj]
    o = 5 + 2 * nj
    meas, pel, first, ps = d[o:o + 7], d[o + 7:o + 9], d[o + 9], d[o + 10:]
    wp = v[0:NWI] * ca.DM(NODE_SCALE)
    w = v[NWI:2 * NWI] * ca.DM(NODE_SCALE)
    pl = v[2 * NWI:] * ps
    x_prev, x = wp[0:NX], w[0:NX]
    law = _law(pb, x, pl, a, thm, dthm)
    tau = w[NX:NWI]
    for (base, imp), j in zip(law, pb.controller.joints, strict=True):
        r = TORQUE_INDEX[(pb.controller.leg, j)]
        tau = ca.vertcat(tau[:r], tau[r] + base + imp, tau[r + 1:])
    h, n = pb.h, pb.n_nodes
    row_scale = ca.DM(np.r_[np.ones(NQ), np.full(NQ, 1.0 / FORCE_SCALE)])
    res = pb.plant.residual(x, (x - x_prev) / h, tau, u) * row_scale
    base_prev = [ap[0] * pl[NL * i + 2] + ap[1] * pl[NL * i + 3] for i in range(nj)]
    torque = ca.sumsqr((w[NX:NWI] - wp[NX:NWI]) / h) + sum(
        ((b - bp) / h) ** 2 for (b, _), bp in zip(law, base_prev, strict=True))
    terms = ca.vertcat(ca.sumsqr(x[2:NQ] - meas), ca.sumsqr((x[2:NQ] - x_prev[2:NQ]) / h),
                       first * torque, sum(m ** 2 for _, m in law),
                       ca.sumsqr(w[NX:NWI] / TORQUE_SCALE),
                       ca.sumsqr((x[NQ:NX] - x_prev[NQ:NX]) / h), ca.sumsqr(x[0:2] - pel)) / n
    wts = ca.DM([pb.weights[t] for t in TERMS[:-1]] + [pb.pelvis_weight])
    opts = {"cse": True}
    return IntervalBlocks(
        kind=IntervalKind.build("imp", v, d, res, index, data, objective=ca.dot(wts, terms)),
        terms=ca.Function("imp_terms", [v, d], [terms], opts).map(K),
        applied=ca.Function("imp_applied", [v, d], [tau], opts))
