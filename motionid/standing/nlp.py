"""Transcription of an identification problem into a sparse NLP solved by IPOPT.

The closed-loop residual of one interval is a function of ``v = [x_k, x_k+1, P]`` only. Three
small CasADi functions give its value, its Jacobian nonzeros and the nonzeros of its
multiplier-weighted Hessian (exact, by automatic differentiation); they are mapped over all
intervals of all episodes and scattered into the global sparse constraint Jacobian and Hessian
of the Lagrangian (:mod:`motionid.core.assembly`; Hessian entries are summed over the
intervals that share a node by shifting whole blocks, parameter-parameter entries by the map
itself), which are handed to IPOPT. Cost of construction and of every evaluation grows
linearly with the number of nodes.

All unknowns are scaled (see :class:`~motionid.core.layout.Layout`); the objective
handed to IPOPT is the mean squared tracking error in degrees squared; dynamic residual rows are
divided by a torque scale and kinematic rows by the rate scales.
"""

from __future__ import annotations

import time as _time
from dataclasses import dataclass

import casadi as ca
import numpy as np

from motionid.controllers.delay import DelayLine, lags_needed
from motionid.core.assembly import Scatter, SharedNodeSum
from motionid.core.hints import hints_for
from motionid.core.layout import Layout
from motionid.core.solution import Solution, rms_by_name
from motionid.core.solver import SolverOptions
from motionid.core.transcribed import TranscribedNLP, build_solvers
from motionid.core.uncertainty import Uncertainty
from motionid.errors import MotionIdError
from motionid.standing.problem import IdentificationProblem

DEG = 180.0 / np.pi

#: CasADi's common-subexpression elimination for the per-interval functions. The exact second
#: derivatives repeat many terms (the midpoint state enters through both nodes, a delay line
#: through several): on 20 s of the bundled recording it cut one Hessian evaluation by 10-40 %
#: (PD 2.1 -> 1.5 ms, LSCTD 6.7 -> 3.9 ms, table 90 -> 57 ms, NNTD 191 -> 170 ms) and one NN
#: iteration on 10 s from about 20 to 16 ms (2026-12-14).
_CSE = {"cse": True}


@dataclass
class TranscribedProblem(TranscribedNLP):
    """A standing problem turned into IPOPT solvers; reusable for many starts.

    ``functions`` holds ``objective``, ``gradient``, ``constraints``, ``jacobian`` and
    ``hessian`` (upper triangle of the Hessian of ``lam_f f + lam_g' g``) of the scaled NLP,
    as CasADi functions of ``z`` (and multipliers), for checks and benchmarks.
    """

    def initial_guess(self, parameters: np.ndarray, states: np.ndarray | None = None) -> np.ndarray:
        """Scaled ``z``: states from the data (or ``states``), the given parameters."""
        pb = self.problem
        if states is None:
            start = pb.initial_states if pb.start_states is None else pb.start_states
            states = np.broadcast_to(start, (pb.episodes, *pb.initial_states.shape))
        z = self.layout.pack(states, parameters)
        return np.clip(z, self.z_lower, self.z_upper)

    def solve(self, parameters: np.ndarray, seed: int = 0,
              states: np.ndarray | None = None) -> Solution:
        """Solve from a parameter guess; a failure is returned as data, not raised.

        ``seed >= 0`` marks a random start (``identify`` numbers given guesses -1, -2, ...),
        solved by :attr:`random_solver` where there is one.
        """
        pb = self.problem
        ctrl = pb.controller
        p0 = ctrl.check_parameters(parameters)
        run = self.run_ipopt(self.initial_guess(p0, states), seed)
        states_opt, p_opt = self.layout.unpack(run.z)
        err = pb.tracking_errors(states_opt)
        objective = float(np.mean(err**2)) if run.success else float("inf")
        rms = rms_by_name(err, pb.tracked)
        return Solution(
            status=run.status, success=run.success, message=run.message,
            iterations=run.iterations, seconds=run.seconds, objective=objective,
            parameters=ctrl.as_dict(p_opt), initial_parameters=ctrl.as_dict(p0),
            time=pb.time.copy(), states=states_opt, state_names=pb.plant.state_names,
            rms=rms, seed=int(seed),
        )

    def uncertainty(self, solution: Solution) -> Uncertainty:
        """Standard errors, correlation and flat directions of ``solution``'s parameters
        (:func:`~motionid.core.uncertainty.parameter_uncertainty`): the residuals are the
        tracking errors [rad] of every tracked angle, node and episode (episodes counted as
        independent observations); the objective weighs their squares by
        ``(180/pi)^2 / count``."""
        pb = self.problem
        err = pb.tracking_errors(solution.states)
        z = self.layout.pack(solution.states,
                             [solution.parameters[n] for n in pb.controller.parameter_names])
        return self.laplace_uncertainty(z, err, DEG**2 / err.size)


def _is_zero(expr) -> bool:
    return isinstance(expr, int | float) and expr == 0

def state_scale(problem: IdentificationProblem) -> np.ndarray:
    """Scale of each state: three times its spread in the initial guess (at least 1e-3)."""
    return np.maximum(np.std(problem.initial_states, axis=0) * 3.0, 1e-3)


def _torque_scale(plant) -> float:
    """A torque of one hundredth of the body's gravitational moment [N m]."""
    seg = getattr(plant, "segments", None)
    if seg is None:
        return 1.0
    return max(seg.total_mass * 9.81 * seg.l_leg / 100.0, 1e-3)


@dataclass(frozen=True)
class _IntervalBlock:
    """The mapped CasADi functions of one interval's residual, Jacobian and Hessian
    nonzeros, and where those nonzeros sit within the interval's unknowns ``v``."""

    residual: ca.Function
    jacobian: ca.Function
    hessian: ca.Function  # entries with a state row, one output per node slot
    hessian_p: ca.Function  # parameter-parameter entries, summed over the intervals
    jac_rows: np.ndarray
    jac_cols: np.ndarray
    hess_rows: np.ndarray
    hess_cols: np.ndarray
    local: np.ndarray
    shared: np.ndarray
    n_sv: int
    node_sum: SharedNodeSum


def _interval_block(pb: IdentificationProblem, sx: np.ndarray, sp: np.ndarray, lags: int,
                    intervals: int) -> _IntervalBlock:
    """The closed-loop residual of one interval in scaled unknowns ``v = [x_{k-L} ... x_{k+1},
    P]``, with its exact derivatives, mapped over ``intervals`` intervals."""
    plant, ctrl = pb.plant, pb.controller
    nx, L = plant.n_x, lags
    n_nodes_v = L + 2
    v = ca.SX.sym("v", n_nodes_v * nx + ctrl.n_p)
    u = ca.SX.sym("u", pb.inputs.shape[1])
    noise = ca.SX.sym("n", plant.n_tau)
    lam = ca.SX.sym("lam", nx)
    nodes = [v[i * nx:(i + 1) * nx] * ca.DM(sx) for i in range(n_nodes_v)]  # x_{k-L} ... x_{k+1}
    p = v[n_nodes_v * nx:] * ca.DM(sp)
    w = pb.scheme.weight_next
    # the state the dynamics see on interval k - j, for the delay line (j = 0: this interval)
    evaluated = [(1 - w) * nodes[L - j] + w * nodes[L - j + 1] for j in range(L + 1)]
    xdot = (nodes[L + 1] - nodes[L]) / pb.step
    tau = ctrl.torque(evaluated[0], p, DelayLine(evaluated, pb.step)) + noise
    row_scale = np.r_[sx[plant.n_q:], np.full(plant.n_q, _torque_scale(plant))]
    res = plant.residual(evaluated[0], xdot, tau, u) / ca.DM(row_scale)
    jac = ca.jacobian(res, v)
    hess = ca.triu(ca.hessian(ca.dot(lam, res), v)[0])
    hr, hc = (np.asarray(a) for a in hess.sparsity().get_triplet())
    jr, jc = (np.asarray(a) for a in jac.sparsity().get_triplet())
    h_nz = hess.nonzeros()
    n_sv = n_nodes_v * nx  # unknowns of v that are states; the parameters follow
    local = np.flatnonzero(hr < n_sv)  # entries with a state row
    shared = np.flatnonzero(hr >= n_sv)  # parameter-parameter: one sum over all intervals
    # entries with a state row are summed over the intervals sharing their node (one output
    # per node slot, see SharedNodeSum); parameter-parameter entries by the map itself
    node_sum = SharedNodeSum.build(hr[local], hc[local], nx, L, pb.n_nodes, pb.episodes, n_sv)
    K = intervals
    return _IntervalBlock(
        residual=ca.Function("residual", [v, u, noise], [res], _CSE).map(K),
        jacobian=ca.Function("interval_jac", [v, u, noise], [ca.vertcat(*jac.nonzeros())],
                             _CSE).map(K),
        hessian=ca.Function("interval_hess", [v, u, noise, lam],
                            node_sum.slot_outputs([h_nz[i] for i in local]), _CSE).map(K),
        hessian_p=ca.Function("interval_hess_p", [v, u, noise, lam],
                              [ca.vertcat(*(h_nz[i] for i in shared))], _CSE).map(
                                  "interval_hess_p_sum", "serial", K, [], [0]),
        jac_rows=jr, jac_cols=jc, hess_rows=hr, hess_cols=hc, local=local, shared=shared,
        n_sv=n_sv, node_sum=node_sum)


def _interval_unknowns(pb: IdentificationProblem, layout: Layout, lags: int) -> np.ndarray:
    """Index in ``z`` of every interval's unknowns ``v``, shape ``(len(v), K)``: the states
    at nodes ``k - L ... k + 1`` of its episode, then the parameters."""
    nx, N, M, L = layout.n_x, pb.n_nodes, pb.episodes, lags
    K = M * (N - 1 - L)
    e_idx = np.repeat(np.arange(M), N - 1 - L)
    k_idx = np.tile(np.arange(L, N - 1), M)
    node = k_idx[None, :] - L + np.arange(L + 2)[:, None]  # node k - L + i, shape (L + 2, K)
    state_rows = [e_idx * nx * N + node[i] * nx + c for i in range(L + 2) for c in range(nx)]
    return np.vstack(state_rows
                     + [np.full(K, layout.n_states_total + j) for j in range(layout.n_p)])


def _episode_ties(z: ca.MX, layout: Layout, lags: int, first_row: int):
    """Episodes share their initial state (source §4.2.4): ``z_0 - z_e = 0`` at node 0, and
    with delays the whole history (nodes 0 ... L), the same measured past for all. Returns the
    rows and their Jacobian triplets (rows from ``first_row``)."""
    nx, N = layout.n_x, layout.n_nodes
    n_tie = (lags + 1) * nx
    rows, cols, vals, g = [], [], [], []
    for e in range(1, layout.n_episodes):
        for i in range(n_tie):
            r = first_row + (e - 1) * n_tie + i
            rows += [r, r]
            cols += [i, e * nx * N + i]
            vals += [1.0, -1.0]
        g.append(z[0:n_tie] - z[e * nx * N:e * nx * N + n_tie])
    return g, rows, cols, vals


def _tracking(pb: IdentificationProblem, layout: Layout, z: ca.MX):
    """The objective (mean squared tracking error [deg^2] plus the law's penalty), the index
    in ``z`` of each tracked entry, its scale and the weight ``c`` of its square."""
    nx, N, M = layout.n_x, pb.n_nodes, pb.episodes
    tracked_states = [pb.plant.coordinate_names.index(j) for j in pb.tracked]
    obj_idx = np.array([e * nx * N + k * nx + j for e in range(M) for k in range(N)
                        for j in tracked_states])
    obj_scale = np.tile(layout.state_scale[tracked_states], M * N)
    meas = np.tile(pb.measured.reshape(-1), M)
    c = DEG**2 / obj_idx.size
    f = c * ca.sumsqr(z[obj_idx.tolist()] * ca.DM(obj_scale) - ca.DM(meas))
    penalty = pb.controller.penalty(layout.parameters(z))
    if not _is_zero(penalty):
        f = f + penalty
    return f, obj_idx, obj_scale, c


def _penalty_hessian(ctrl, sp: np.ndarray):
    """The law's penalty Hessian (upper triangle) as a function of the scaled parameters, and
    its triplets."""
    pen_v = ca.SX.sym("pen_v", ctrl.n_p)
    pen = ctrl.penalty(pen_v * ca.DM(sp))
    pen_hess = ca.triu(ca.hessian(pen, pen_v)[0]) if not _is_zero(pen) else ca.SX(ctrl.n_p,
                                                                                    ctrl.n_p)
    pr, pc = (np.asarray(a) for a in pen_hess.sparsity().get_triplet())
    return ca.Function("penalty_hess", [pen_v], [ca.vertcat(*pen_hess.nonzeros())]), pr, pc


def transcribe(problem: IdentificationProblem, options: SolverOptions | None = None
               ) -> TranscribedProblem:
    """Build the NLP and the IPOPT solver of ``problem`` (see the module docstring)."""
    options = options or SolverOptions()
    t0 = _time.perf_counter()
    pb = problem
    ctrl = pb.controller
    nx, N, M = pb.plant.n_x, pb.n_nodes, pb.episodes
    layout = Layout(nx, N, M, ctrl.n_p, state_scale(pb), ctrl.scale())
    # An interval sees nodes k - L ... k + 1 (L > 0 only for laws with feedback delays). The
    # first L intervals of the window are its history: their states are tracked but their
    # dynamics are not imposed, since the controller's inputs there lie before the window.
    L = lags_needed(ctrl.max_delay(pb.upper), pb.step)
    if L >= N - 1:
        raise MotionIdError(
            f"controller {ctrl.name!r}: its delays need {L} nodes of history, the window has "
            f"only {N} nodes; use a longer window"
        )
    K = M * (N - 1 - L)  # intervals with dynamics, over all episodes
    blk = _interval_block(pb, layout.state_scale, layout.parameter_scale, L, K)
    idx = _interval_unknowns(pb, layout, L)
    U = ca.DM(np.tile(pb.inputs[L:].T, (1, M)))
    NZ = ca.DM(np.concatenate([w[L:] for w in pb.process_noise], axis=0).T)
    z = ca.MX.sym("z", layout.size)
    V = ca.reshape(z[idx.ravel(order="F").tolist()], idx.shape[0], K)
    n_dyn = K * nx
    g_tie, tie_rows, tie_cols, tie_vals = _episode_ties(z, layout, L, n_dyn)
    g = ca.vertcat(ca.vec(blk.residual(V, U, NZ)), *g_tie)
    m = int(g.shape[0])
    # Jacobian: the intervals' nonzeros and the ties' constants, scattered
    kk = np.repeat(np.arange(K), blk.jac_rows.size)
    jac_scatter = Scatter.from_triplets(
        m, layout.size, np.r_[kk * nx + np.tile(blk.jac_rows, K), tie_rows],
        np.r_[idx[np.tile(blk.jac_cols, K), kk], tie_cols])
    J = jac_scatter.assemble(ca.vertcat(ca.vec(blk.jacobian(V, U, NZ)), ca.DM(tie_vals)))
    f, obj_idx, obj_scale, c = _tracking(pb, layout, z)
    # Hessian of the Lagrangian (upper triangle): intervals, objective, penalty
    p0_idx = layout.n_states_total
    f_pen_h, pr, pc = _penalty_hessian(ctrl, layout.parameter_scale)
    sh = blk.shared
    hess_scatter = Scatter.from_triplets(
        layout.size, layout.size,
        np.r_[blk.node_sum.rows, p0_idx + blk.hess_rows[sh] - blk.n_sv, obj_idx, p0_idx + pr],
        np.r_[blk.node_sum.cols, p0_idx + blk.hess_cols[sh] - blk.n_sv, obj_idx, p0_idx + pc],
    )
    lam_f = ca.MX.sym("lam_f")
    lam_g = ca.MX.sym("lam_g", m)
    LAM = ca.reshape(lam_g[:n_dyn], nx, K)
    H = hess_scatter.assemble(ca.vertcat(blk.node_sum.values(blk.hessian(V, U, NZ, LAM)),
                                         blk.hessian_p(V, U, NZ, LAM),
                                         lam_f * ca.DM(2 * c * obj_scale**2),
                                         lam_f * f_pen_h(z[p0_idx:])))
    functions = {
        "objective": ca.Function("f", [z], [f]),
        "gradient": ca.Function("grad_f", [z], [ca.gradient(f, z)]),
        "constraints": ca.Function("g", [z], [g]),
        "jacobian": ca.Function("jac_g", [z], [J]),
        "hessian": ca.Function("hess_l", [z, lam_f, lam_g], [H]),
    }
    solvers = build_solvers(ctrl.name, functions, m, options, hints_for(ctrl), episodes=M,
                            objective_unit="deg²")
    z_lo, z_hi = layout.bounds(pb.state_lower, pb.state_upper, pb.lower, pb.upper)
    return TranscribedProblem(
        problem=pb, layout=layout, z_lower=z_lo, z_upper=z_hi, n_constraints=m,
        build_seconds=_time.perf_counter() - t0, functions=functions, **solvers)

