"""Transcription of an identification problem into a sparse NLP solved by IPOPT.

The closed-loop residual of one interval is a function of ``v = [x_k, x_k+1, P]`` only. Three
small CasADi functions give its value, its Jacobian nonzeros and the nonzeros of its
multiplier-weighted Hessian (exact, by automatic differentiation); they are mapped over all
intervals of all episodes and scattered into the global sparse constraint Jacobian and Hessian
of the Lagrangian (:mod:`motionid.transcription.assembly`; Hessian entries are summed over the
intervals that share a node by shifting whole blocks, parameter-parameter entries by the map
itself), which are handed to IPOPT. Cost of construction and of every evaluation grows
linearly with the number of nodes.

All unknowns are scaled (see :class:`~motionid.transcription.layout.Layout`); the objective
handed to IPOPT is the mean squared tracking error in degrees squared; dynamic residual rows are
divided by a torque scale and kinematic rows by the rate scales.
"""

from __future__ import annotations

import time as _time
from dataclasses import dataclass, replace
from typing import Any

import casadi as ca
import numpy as np

from motionid.controllers.delay import DelayLine, lags_needed
from motionid.errors import MotionIdError
from motionid.problem import IdentificationProblem
from motionid.solution import Solution
from motionid.solver import SolverOptions, ipopt_nlpsol, with_probe
from motionid.transcription.assembly import Scatter, SharedNodeSum
from motionid.transcription.checkpoint import Checkpoint
from motionid.transcription.iteration_report import IterationReporter
from motionid.transcription.layout import Layout

DEG = 180.0 / np.pi

#: CasADi's common-subexpression elimination for the per-interval functions. The exact second
#: derivatives repeat many terms (the midpoint state enters through both nodes, a delay line
#: through several): on 20 s of the bundled recording it cut one Hessian evaluation by 10-40 %
#: (PD 2.1 -> 1.5 ms, LSCTD 6.7 -> 3.9 ms, table 90 -> 57 ms, NNTD 191 -> 170 ms) and one NN
#: iteration on 10 s from about 20 to 16 ms (2026-12-14).
_CSE = {"cse": True}


@dataclass
class TranscribedProblem:
    """A problem turned into a CasADi/IPOPT solver; reusable for many starts.

    ``functions`` holds ``objective``, ``gradient``, ``constraints``, ``jacobian`` and
    ``hessian`` (upper triangle of the Hessian of ``lam_f f + lam_g' g``) of the scaled NLP,
    as CasADi functions of ``z`` (and multipliers), for checks and benchmarks. The solver's
    unknowns are ``z`` followed by ``n_probe`` unknowns that enter nothing (see
    :func:`_with_probe`).
    """

    problem: IdentificationProblem
    layout: Layout
    solver: ca.Function
    z_lower: np.ndarray
    z_upper: np.ndarray
    n_constraints: int
    build_seconds: float
    functions: dict[str, ca.Function]
    reporter: IterationReporter | None = None
    n_probe: int = 0
    #: the solver of the random starts where the law wants other IPOPT settings for them
    #: (:attr:`~motionid.controllers.base.Controller.random_start_mumps_scaling`)
    random_solver: ca.Function | None = None
    #: what the solvers were built from, for :meth:`with_ipopt`: the NLP, CasADi's nlpsol
    #: options without ``ipopt``, and the ``ipopt`` options of :attr:`solver` and
    #: :attr:`random_solver`
    nlp: dict | None = None
    nlpsol_options: dict | None = None
    ipopt_options: dict | None = None
    random_ipopt_options: dict | None = None

    def _random(self, seed: int) -> bool:
        """Whether start ``seed`` is solved by :attr:`random_solver` (see :meth:`solve`)."""
        return seed >= 0 and self.random_solver is not None

    def ipopt_of(self, seed: int) -> dict:
        """The IPOPT options that start ``seed`` is solved with (see :meth:`solve`)."""
        return dict((self.random_ipopt_options if self._random(seed) else self.ipopt_options)
                    or {})

    def with_ipopt(self, seed: int, **changes: Any) -> TranscribedProblem:
        """A copy with one solver, for every start: the IPOPT options start ``seed`` is solved
        with here, with ``changes`` applied (e.g. ``mumps_scaling=8, max_wall_time=600.0``).

        Raises
        ------
        MotionIdError
            If this problem was not built by :func:`transcribe`.
        """
        if self.nlp is None or self.nlpsol_options is None:
            raise MotionIdError("with_ipopt needs a problem built by transcribe")
        ipopt = {**self.ipopt_of(seed), **changes}
        solver = ipopt_nlpsol("identify_resumed", self.nlp,
                              {**self.nlpsol_options, "ipopt": ipopt})
        return replace(self, solver=solver, random_solver=None, ipopt_options=ipopt,
                       random_ipopt_options=None)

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
        solver = self.random_solver if self._random(seed) else self.solver
        ctrl = pb.controller
        p0 = ctrl.check_parameters(parameters)
        z0 = self.initial_guess(p0, states)
        if self.reporter is not None:
            self.reporter.begin(seed)
        start = _time.perf_counter()
        try:
            out = solver(**with_probe(z0, self.z_lower, self.z_upper, self.n_probe),
                         lbg=0.0, ubg=0.0)
            stats = solver.stats()
            status = str(stats.get("return_status", "Unknown"))
            success = bool(stats.get("success", False)) or status == "Solved_To_Acceptable_Level"
            iterations = int(stats.get("iter_count", -1))
            message = _message(status)
            z = np.asarray(out["x"]).ravel()[: self.layout.size]
            g = np.asarray(out["g"]).ravel()
        except Exception as exc:  # noqa: BLE001 - a start that fails is recorded, not raised
            status, success, iterations = "Exception", False, 0
            message = f"{type(exc).__name__}: {exc}"
            z = z0
        seconds = _time.perf_counter() - start
        checkpoint = self.reporter.checkpoint if self.reporter is not None else None
        if checkpoint is not None and not success and status != "Exception":
            checkpoint.write(z, g, iterations, seed, seconds, status=status)  # to resume from
        states_opt, p_opt = self.layout.unpack(z)
        err = pb.tracking_errors(states_opt)
        objective = float(np.mean(err**2)) if success else float("inf")
        rms = {j: float(np.sqrt(np.mean(err[:, :, i] ** 2))) for i, j in enumerate(pb.tracked)}
        return Solution(
            status=status, success=success, message=message, iterations=iterations,
            seconds=seconds, objective=objective,
            parameters=ctrl.as_dict(p_opt), initial_parameters=ctrl.as_dict(p0),
            time=pb.time.copy(), states=states_opt, state_names=pb.plant.state_names,
            rms=rms, seed=int(seed),
        )


def _message(status: str) -> str:
    return {
        "Solve_Succeeded": "optimal solution found",
        "Solved_To_Acceptable_Level": "acceptable solution found",
        "Maximum_Iterations_Exceeded": "iteration limit reached before convergence",
        "Maximum_WallTime_Exceeded": "wall-time limit reached before convergence",
        "Infeasible_Problem_Detected": "IPOPT detected local infeasibility",
        "Restoration_Failed": "restoration phase failed",
    }.get(status, status.replace("_", " ").lower())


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


def transcribe(problem: IdentificationProblem, options: SolverOptions | None = None
               ) -> TranscribedProblem:
    """Build the NLP and the IPOPT solver of ``problem`` (see the module docstring)."""
    options = options or SolverOptions()
    t0 = _time.perf_counter()
    pb = problem
    plant, ctrl = pb.plant, pb.controller
    nx, nq, ntau, n_p = plant.n_x, plant.n_q, plant.n_tau, ctrl.n_p
    N, M = pb.n_nodes, pb.episodes
    sx = state_scale(pb)
    sp = ctrl.scale()
    layout = Layout(nx, N, M, n_p, sx, sp)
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
    n_nodes_v = L + 2
    nv = n_nodes_v * nx + n_p

    # ---- one interval, in scaled unknowns --------------------------------------------------
    v = ca.SX.sym("v", nv)
    u = ca.SX.sym("u", pb.inputs.shape[1])
    noise = ca.SX.sym("n", ntau)
    lam = ca.SX.sym("lam", nx)
    nodes = [v[i * nx:(i + 1) * nx] * ca.DM(sx) for i in range(n_nodes_v)]  # x_{k-L} ... x_{k+1}
    p = v[n_nodes_v * nx:] * ca.DM(sp)
    w = pb.scheme.weight_next
    # the state the dynamics see on interval k - j, for the delay line (j = 0: this interval)
    evaluated = [(1 - w) * nodes[L - j] + w * nodes[L - j + 1] for j in range(L + 1)]
    x0, x1 = nodes[L], nodes[L + 1]
    xm = evaluated[0]
    xdot = (x1 - x0) / pb.step
    tau = ctrl.torque(xm, p, DelayLine(evaluated, pb.step)) + noise
    row_scale = np.r_[sx[nq:], np.full(nq, _torque_scale(plant))]
    res = plant.residual(xm, xdot, tau, u) / ca.DM(row_scale)
    jac = ca.jacobian(res, v)
    hess = ca.triu(ca.hessian(ca.dot(lam, res), v)[0])
    hr, hc = (np.asarray(a) for a in hess.sparsity().get_triplet())
    h_nz = hess.nonzeros()
    n_sv = n_nodes_v * nx  # unknowns of v that are states; the parameters follow
    local = np.flatnonzero(hr < n_sv)  # entries with a state row
    shared = np.flatnonzero(hr >= n_sv)  # parameter-parameter: one sum over all intervals
    f_res = ca.Function("residual", [v, u, noise], [res], _CSE).map(K)
    f_jac = ca.Function("interval_jac", [v, u, noise], [ca.vertcat(*jac.nonzeros())],
                        _CSE).map(K)
    # entries with a state row are summed over the intervals sharing their node (one
    # output per node slot, see SharedNodeSum); parameter-parameter entries over all
    # intervals by the map itself
    node_sum = SharedNodeSum.build(hr[local], hc[local], nx, L, N, M, n_sv)
    f_hess = ca.Function("interval_hess", [v, u, noise, lam],
                         node_sum.slot_outputs([h_nz[i] for i in local]), _CSE).map(K)
    f_hess_p = ca.Function("interval_hess_p", [v, u, noise, lam],
                           [ca.vertcat(*(h_nz[i] for i in shared))], _CSE).map(
                               "interval_hess_p_sum", "serial", K, [], [0])

    # ---- where each interval's unknowns sit in z -------------------------------------------
    e_idx = np.repeat(np.arange(M), N - 1 - L)
    k_idx = np.tile(np.arange(L, N - 1), M)
    node = k_idx[None, :] - L + np.arange(n_nodes_v)[:, None]  # node k - L + i, shape (L + 2, K)
    state_rows = [e_idx * nx * N + node[i] * nx + c for i in range(n_nodes_v) for c in range(nx)]
    idx = np.vstack(state_rows
                    + [np.full(K, layout.n_states_total + j) for j in range(n_p)])  # (nv, K)
    U = ca.DM(np.tile(pb.inputs[L:].T, (1, M)))
    NZ = ca.DM(np.concatenate([w[L:] for w in pb.process_noise], axis=0).T)

    z = ca.MX.sym("z", layout.size)
    V = ca.reshape(z[idx.ravel(order="F").tolist()], nv, K)
    g_dyn = ca.vec(f_res(V, U, NZ))
    n_dyn = K * nx

    # episodes share their initial state (source §4.2.4): z_0 - z_e = 0 at node 0, and with
    # delays the whole history (nodes 0 ... L), which is the same measured past for all
    n_tie = (L + 1) * nx
    tie_rows, tie_cols, tie_vals = [], [], []
    g_tie = []
    for e in range(1, M):
        for i in range(n_tie):
            r = n_dyn + (e - 1) * n_tie + i
            tie_rows += [r, r]
            tie_cols += [i, e * nx * N + i]
            tie_vals += [1.0, -1.0]
        g_tie.append(z[0:n_tie] - z[e * nx * N:e * nx * N + n_tie])
    g = ca.vertcat(g_dyn, *g_tie)
    m = int(g.shape[0])

    # ---- Jacobian --------------------------------------------------------------------------
    jr, jc = (np.asarray(a) for a in jac.sparsity().get_triplet())
    kk = np.repeat(np.arange(K), jr.size)
    rows = kk * nx + np.tile(jr, K)
    cols = idx[np.tile(jc, K), kk]
    jac_scatter = Scatter.from_triplets(
        m, layout.size, np.r_[rows, tie_rows], np.r_[cols, tie_cols]
    )
    jac_vals = ca.vertcat(ca.vec(f_jac(V, U, NZ)), ca.DM(tie_vals))
    J = jac_scatter.assemble(jac_vals)

    # ---- objective -------------------------------------------------------------------------
    tracked_states = [plant.coordinate_names.index(j) for j in pb.tracked]
    n_err = M * N * len(tracked_states)
    obj_idx = np.array([e * nx * N + k * nx + j for e in range(M) for k in range(N)
                        for j in tracked_states])
    obj_scale = np.tile(sx[tracked_states], M * N)
    meas = np.tile(pb.measured.reshape(-1), M)
    c = DEG**2 / n_err
    err = z[obj_idx.tolist()] * ca.DM(obj_scale) - ca.DM(meas)
    f = c * ca.sumsqr(err)
    p_z = z[layout.n_states_total:]
    penalty = ctrl.penalty(p_z * ca.DM(sp))
    if not _is_zero(penalty):
        f = f + penalty

    # ---- Hessian of the Lagrangian (upper triangle) -----------------------------------------
    p0_idx = layout.n_states_total
    pen_v = ca.SX.sym("pen_v", n_p)
    pen = ctrl.penalty(pen_v * ca.DM(sp))
    pen_hess = ca.triu(ca.hessian(pen, pen_v)[0]) if not _is_zero(pen) else ca.SX(n_p, n_p)
    pr, pc = (np.asarray(a) for a in pen_hess.sparsity().get_triplet())
    hess_scatter = Scatter.from_triplets(
        layout.size, layout.size,
        np.r_[node_sum.rows, p0_idx + hr[shared] - n_sv, obj_idx, p0_idx + pr],
        np.r_[node_sum.cols, p0_idx + hc[shared] - n_sv, obj_idx, p0_idx + pc],
    )
    lam_f = ca.MX.sym("lam_f")
    lam_g = ca.MX.sym("lam_g", m)
    LAM = ca.reshape(lam_g[:n_dyn], nx, K)
    f_pen_h = ca.Function("penalty_hess", [pen_v], [ca.vertcat(*pen_hess.nonzeros())])
    hess_vals = ca.vertcat(node_sum.values(f_hess(V, U, NZ, LAM)),
                           f_hess_p(V, U, NZ, LAM),
                           lam_f * ca.DM(2 * c * obj_scale**2),
                           lam_f * f_pen_h(z[layout.n_states_total:]))
    H = hess_scatter.assemble(hess_vals)

    functions = {
        "objective": ca.Function("f", [z], [f]),
        "gradient": ca.Function("grad_f", [z], [ca.gradient(f, z)]),
        "constraints": ca.Function("g", [z], [g]),
        "jacobian": ca.Function("jac_g", [z], [J]),
        "hessian": ca.Function("hess_l", [z, lam_f, lam_g], [H]),
    }
    n_probe = int(options.probe(ctrl.indefinite_hessian))
    x, nlp, derivatives = _with_probe(functions, n_probe, m)
    solver_opts = {"print_time": False, "error_on_fail": False, "jac_g": derivatives["jac_g"]}
    if options.hessian == "exact":
        solver_opts["hess_lag"] = derivatives["hess_lag"]
    reporter = None
    checkpoint = (None if options.checkpoint is None else
                  Checkpoint(options.checkpoint, options.checkpoint_every, pb, layout))
    if (options.progress_every is not None or checkpoint is not None
            or options.stall_seconds is not None):  # the watchdog's heartbeat rides on it
        reporter = IterationReporter(ctrl.name, x.numel(), m, options.progress_every,
                                     objective_unit="deg²", checkpoint=checkpoint)
        solver_opts["iteration_callback"] = reporter
    ipopt = options.ipopt(pb.episodes, ctrl.mumps_scaling)
    solver = ipopt_nlpsol("identify", nlp, {**solver_opts, "ipopt": ipopt})
    random_solver, ipopt_random = None, None
    if ctrl.random_start_mumps_scaling is not None:
        ipopt_random = options.ipopt(pb.episodes, ctrl.random_start_mumps_scaling)
        if ipopt_random != ipopt:
            random_solver = ipopt_nlpsol("identify_random", nlp,
                                         {**solver_opts, "ipopt": ipopt_random})
        else:
            ipopt_random = None
    z_lo, z_hi = layout.bounds(pb.state_lower, pb.state_upper, pb.lower, pb.upper)
    return TranscribedProblem(
        problem=pb, layout=layout, solver=solver, z_lower=z_lo, z_upper=z_hi,
        n_constraints=m, build_seconds=_time.perf_counter() - t0, functions=functions,
        reporter=reporter, n_probe=n_probe, random_solver=random_solver, nlp=nlp,
        nlpsol_options=solver_opts, ipopt_options=ipopt, random_ipopt_options=ipopt_random,
    )


def _with_probe(functions: dict[str, ca.Function], n_probe: int, m: int):
    """The NLP and its derivative functions over ``x = [z, probe]``, where the ``n_probe``
    unknowns (0 or 1) enter neither the objective nor the constraints.

    The probe is an unbounded unknown with an empty row and column in the KKT matrix, so an
    unregularized factorization is singular. After three such tests (in the first iteration
    or three) IPOPT takes the Hessian for "structurally degenerate" (``PDPerturbationHandler``:
    singular with no regularization, regular with one; the log shows ``Dh``) and from then on
    begins every iteration's
    factorization from a third of the last regularization, instead of an unregularized one
    that, with a nonconvex Hessian, has the wrong inertia and is thrown away
    (``SolverOptions.skip_unperturbed``). With a Hessian that needs no regularization the
    first try still succeeds and the regularization decays by 3 per iteration towards
    IPOPT's ``min_hessian_perturbation`` (1e-20). The probe's step is always zero.
    """
    x = ca.MX.sym("x", functions["objective"].size1_in(0) + n_probe)
    z = x[: x.numel() - n_probe]
    lam_f, lam_g, p = ca.MX.sym("lam_f"), ca.MX.sym("lam_g", m), ca.MX.sym("p", 0)
    g = functions["constraints"](z)
    jac = ca.horzcat(functions["jacobian"](z), ca.MX(m, n_probe))
    hess = ca.diagcat(functions["hessian"](z, lam_f, lam_g), ca.MX(n_probe, n_probe))
    nlp = {"x": x, "f": functions["objective"](z), "g": g}
    return x, nlp, {"jac_g": ca.Function("nlp_jac_g", [x, p], [g, jac]),
                    "hess_lag": ca.Function("nlp_hess_l", [x, p, lam_f, lam_g], [hess])}
