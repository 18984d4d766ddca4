"""The foot-placement walking NLP's per-interval blocks and where their entries go (the
engine's assembly, :mod:`motionid.core.assembly`).

The residual of each node is one of a few small SX functions (:func:`interval_functions`);
each kind of interval (:func:`interval_kinds`) maps its function, its exact Jacobian and the
exact Hessian of ``lam' residual`` over its nodes, and the entries are scattered into the
global sparse matrices. Kinds, in the order of the constraint rows, for the right then the
left leg:

* ``open``: nodes ``k >= 1`` without a controlled swing whose tied leg is this one; local
  unknowns ``[x_{k-1}, w_k]`` (18 + 26), data ``v_belt,k``; rows: dynamics (18), references
  tied to the leg's angles (2);
* ``swing``: this leg's controlled swing nodes; local unknowns ``[w_{k-1}, w_k, q_{k0}, p]``
  (26 + 26 + 9 + 6; ``k0`` the swing's first node, which may be ``k``), data
  ``(v_belt,k, t, T)``; rows: dynamics with the PD torques (18), swing-leg IK (2);

then node 0's tie (local unknowns ``w_0``, 2 rows). The objective is quadratic in the
unknowns; its Hessian is the constant :func:`objective_hessian`.
"""

from __future__ import annotations

import casadi as ca
import numpy as np

from motionid.controllers.footplacement import ik_residual, pelvis_relative_state
from motionid.core.assembly import IntervalKind
from motionid.plants.gait import NQ
from motionid.walking.problem import ANGLE_ROWS, NTAU, NW, NX, WalkingProblem

TORQUE_SCALE = 100.0  # [N m]
FORCE_SCALE = 100.0  # [N, N m]
IK_SCALE = 10.0  # [1/m]
LEG_JOINTS = {"right": (3, 4), "left": (6, 7)}  # hip, knee coordinate indices
ANKLE_COLUMN = {"right": 2, "left": 4}  # landmark columns
OTHER = {"right": "left", "left": "right"}
#: Scale of the per-node unknowns in the decision vector: states 1, open-loop torques
#: :data:`TORQUE_SCALE`, reference angles 1.
NODE_SCALE = np.r_[np.ones(NX), np.full(NTAU, TORQUE_SCALE), np.ones(2)]


def interval_functions(problem: WalkingProblem) -> dict[str, ca.Function]:
    """SX functions of one node's scaled unknowns: per leg the ``open_``, ``tie_`` and
    ``swing_`` residuals, the swing PD torques ``pd_`` [N m] and the swing target relative
    to the hip ``target_`` [m] (see :mod:`motionid.walking.transcription`)."""
    plant, ctrl = problem.plant, problem.controller
    h = problem.h
    scale = np.asarray(ctrl.scale(), dtype=float)
    x_prev = ca.SX.sym("x_prev", NX)
    w = ca.SX.sym("w", NW)
    w_prev = ca.SX.sym("w_prev", NW)
    w0 = ca.SX.sym("w0", NW)
    ps = ca.SX.sym("p", 6)
    u = ca.SX.sym("u", 1)
    t_sw = ca.SX.sym("t", 1)
    t_dur = ca.SX.sym("T", 1)
    x = w[0:NX]
    tau = w[NX:NX + NTAU] * TORQUE_SCALE
    ref = w[NX + NTAU:NW]
    xdot = (x - x_prev) / h
    row_scale = ca.DM(np.r_[np.ones(NQ), np.full(NQ, 1.0 / FORCE_SCALE)])

    def dyn(torque):
        return plant.residual(x, xdot, torque, u) * row_scale

    def tie(leg, ww):
        hip, knee = LEG_JOINTS[leg]
        r = ww[NX + NTAU:NW]
        return ca.vertcat(r[0] - (ww[2] + ww[hip]), r[1] - ww[knee])

    out = {}
    for leg in ("right", "left"):
        out[f"open_{leg}"] = ca.Function(f"open_{leg}", [x_prev, w, u],
                                         [ca.vertcat(dyn(tau), tie(leg, w))])
        out[f"tie_{leg}"] = ca.Function(f"tie_{leg}", [w], [tie(leg, w)])
        stance = OTHER[leg]
        hip, knee = LEG_JOINTS[leg]
        xp, yp, vxp, _ = pelvis_relative_state(plant, x, stance)
        marks0 = plant.landmarks(w0[0:NQ])
        start = marks0[:, ANKLE_COLUMN[leg]] - marks0[:, ANKLE_COLUMN[stance]]
        p = ps * scale
        tx, ty = ctrl.swing_target(t_sw, t_dur, (start[0], start[1]), xp, vxp, p[0], p[1],
                                   problem.y_target)
        ik = ik_residual(ref[0], ref[1], tx - xp, ty - yp, ctrl.thigh, ctrl.shank) * IK_SCALE
        hip_ref = ref[0] - x[2]
        hip_ref_prev = w_prev[NX + NTAU] - w_prev[2]
        th, tk = ctrl.torques(p, x[hip], x[NQ + hip], x[knee], x[NQ + knee],
                              hip_ref, (hip_ref - hip_ref_prev) / h,
                              ref[1], (ref[1] - w_prev[NX + NTAU + 1]) / h)
        j = hip - 3
        tau_eff = ca.vertcat(tau[0:j], th, tk, tau[j + 2:NTAU])
        out[f"swing_{leg}"] = ca.Function(
            f"swing_{leg}", [x_prev, w, w_prev, w0, ps, u, t_sw, t_dur],
            [ca.vertcat(dyn(tau_eff), ik)])
        out[f"pd_{leg}"] = ca.Function(
            f"pd_{leg}", [w, w_prev, ps], [ca.vertcat(th, tk)])
        out[f"target_{leg}"] = ca.Function(
            f"target_{leg}", [w, w0, ps, t_sw, t_dur], [ca.vertcat(tx - xp, ty - yp)])
    return out


def _node_rows(nodes: np.ndarray, width: int) -> list[np.ndarray]:
    """Positions in ``z`` of the first ``width`` unknowns of each of ``nodes``."""
    return [nodes * NW + i for i in range(width)]


def interval_kinds(problem: WalkingProblem, fns: dict[str, ca.Function], n_states_total: int
                   ) -> list[IntervalKind]:
    """The kinds of intervals of ``problem`` (module docstring), with the residuals of
    :func:`interval_functions` ``fns``; the parameters sit at ``n_states_total`` in ``z``."""
    sch = problem.schedule
    n = problem.n_nodes
    belt = np.asarray(problem.belt_velocity, dtype=float)
    ks = np.arange(1, n)
    kinds = []
    for leg, code in (("right", 1), ("left", 2)):
        idx = ks[(sch.kind[ks] == 0) & (sch.tied_leg[ks] == code - 1)]
        if idx.size:
            v, d = ca.SX.sym("v", NX + NW), ca.SX.sym("d", 1)
            res = fns[f"open_{leg}"](v[0:NX], v[NX:], d[0])
            index = np.vstack(_node_rows(idx - 1, NX) + _node_rows(idx, NW))
            kinds.append(IntervalKind.build(f"open_{leg}", v, d, res, index, belt[idx][None]))
        idx = ks[sch.kind[ks] == code]
        if idx.size:
            v, d = ca.SX.sym("v", 2 * NW + NQ + 6), ca.SX.sym("d", 3)
            wp, w = v[0:NW], v[NW:2 * NW]
            w0 = ca.vertcat(v[2 * NW:2 * NW + NQ], ca.SX.zeros(NW - NQ))  # only q_k0 enters
            res = fns[f"swing_{leg}"](wp[0:NX], w, wp, w0, v[2 * NW + NQ:], d[0], d[1], d[2])
            k0 = sch.swing_start[idx]
            index = np.vstack(_node_rows(idx - 1, NW) + _node_rows(idx, NW) + _node_rows(k0, NQ)
                              + [np.full(idx.size, n_states_total + i) for i in range(6)])
            data = np.vstack([belt[idx], sch.swing_time[idx], sch.swing_duration[idx]])
            kinds.append(IntervalKind.build(f"swing_{leg}", v, d, res, index, data))
    leg0 = "right" if sch.tied_leg[0] == 0 else "left"
    v = ca.SX.sym("v", NW)
    kinds.append(IntervalKind.build("tie_0", v, ca.SX.sym("d", 0), fns[f"tie_{leg0}"](v),
                                    np.arange(NW)[:, None], np.zeros((0, 1))))
    return kinds


def objective_hessian(problem: WalkingProblem) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Upper-triangle ``(rows, cols, values)`` of the objective's constant Hessian in the
    scaled per-node unknowns (the objective of :mod:`motionid.walking.transcription`)."""
    pb = problem
    n = pb.n_nodes
    k = np.arange(n)
    rows, vals = [], []

    def diag(coords, weight):
        for i in coords:
            rows.append(k * NW + i)
            vals.append(np.full(n, 2.0 * weight / n))

    diag(ANGLE_ROWS, 1.0)
    diag(range(NX, NX + NTAU), pb.effort)
    if pb.pelvis_target is not None and pb.pelvis_weight > 0:
        diag((0, 1), pb.pelvis_weight)
    cols = list(rows)
    if pb.smoothness > 0:  # sum over k of ((v_k - v_{k-1}) / h)^2
        c = 2.0 * pb.smoothness / (n * pb.h ** 2)
        ends = np.where((k == 0) | (k == n - 1), 1.0, 2.0)
        for i in range(NQ, NX):
            rows += [k * NW + i, k[:-1] * NW + i]
            cols += [k * NW + i, k[1:] * NW + i]
            vals += [c * ends, np.full(n - 1, -c)]
    return np.concatenate(rows), np.concatenate(cols), np.concatenate(vals)
