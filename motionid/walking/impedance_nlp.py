r"""Backward-Euler direct collocation of the gait model with joint-impedance control.

Unknowns per node ``k`` (24): the state ``x_k`` (9 coordinates, 9 rates) and six open-loop
torques (stored divided by :data:`~motionid.walking.transcription.TORQUE_SCALE`; those of the
controlled joints are held at zero); globally the law's gains and baseline-torque samples
divided by their scales. Constraints at nodes ``k = 1 .. N-1``: the dynamics
``f(x_k, (x_k - x_{k-1})/h, tau_k, v_belt,k) = 0`` (dynamic rows divided by ``FORCE_SCALE``),
where the controlled joints' torque is the impedance law of
:mod:`motionid.controllers.impedance`. The baseline torque at the nodes is ``B @ samples`` and
each node's gains ``S @ gains`` with the constant sparse interpolation and phase matrices of
:class:`~motionid.walking.impedance_problem.ImpedanceProblem`, so the Jacobian keeps the
sparsity of the law (a node sees the two baseline samples around its cycle fraction and the
gains of its phase). Objective: the five weighted terms of
:mod:`motionid.walking.impedance_problem`. CasADi derives the exact sparse Jacobian and
Hessian; IPOPT with MUMPS solves it.

Every start begins from one open-loop tracking solve shared by the starts (all six joints
driven by open-loop torques, as the walking family's initialization), and the baseline samples
from the least-squares fit of that solve's torques at the controlled joints.
"""

from __future__ import annotations

import time as _time
from dataclasses import dataclass, field, replace

import casadi as ca
import numpy as np

from motionid.core.layout import Layout
from motionid.core.monitors import Monitors
from motionid.core.multistart import solve_start
from motionid.core.solution import Solution, rms_by_name
from motionid.core.solver import SolverOptions
from motionid.core.transcribed import TranscribedNLP, build_solvers
from motionid.plants.gait import NQ
from motionid.walking.impedance_problem import TORQUE_INDEX, ImpedanceProblem
from motionid.walking.initial import initial_states
from motionid.walking.problem import NTAU, NX, WalkingProblem
from motionid.walking.reference import foot_placement_controller
from motionid.walking.schedule import NodeSchedule
from motionid.walking.transcription import FORCE_SCALE, TORQUE_SCALE, transcribe_walking

#: Per-node unknowns: states and open-loop torques.
NWI = NX + NTAU
NODE_SCALE = np.r_[np.ones(NX), np.full(NTAU, TORQUE_SCALE)]
#: Ridge weight of the baseline fit to the initialization's torques (on sample differences).
BASELINE_RIDGE = 1e-3


def _rows(pb: ImpedanceProblem) -> list[int]:
    return [TORQUE_INDEX[(pb.controller.leg, j)] for j in pb.controller.joints]


def _law_torques(pb: ImpedanceProblem, X: ca.MX, P: ca.MX) -> tuple[list, list]:
    """Per controlled joint, the baseline and impedance torque rows (1 x N) [N m]."""
    ctrl = pb.controller
    B = ca.sparsify(ca.DM(pb.baseline_matrix()))
    S = ca.sparsify(ca.DM(pb.phase_matrix()))
    thm, dthm = pb.reference_at_nodes()
    base, imp = [], []
    for i, j in enumerate(ctrl.joints):
        c = pb.coordinate(j)
        kp = ca.vertcat(*[P[ctrl.gain_index(j, ph, "kp")] for ph in range(ctrl.phases)])
        kd = ca.vertcat(*[P[ctrl.gain_index(j, ph, "kd")] for ph in range(ctrl.phases)])
        sl = ctrl.baseline_slice(j)
        tb = P[sl.start:sl.stop]
        base.append(ca.mtimes(B, tb).T)
        imp.append(ca.mtimes(S, kp).T * (ca.DM(thm[:, i]).T - X[c, :])
                   + ca.mtimes(S, kd).T * (ca.DM(dthm[:, i]).T - X[NQ + c, :]))
    return base, imp


def _dynamics(pb: ImpedanceProblem) -> ca.Function:
    x_prev, x, tau = ca.SX.sym("x_prev", NX), ca.SX.sym("x", NX), ca.SX.sym("tau", NTAU)
    u = ca.SX.sym("u", 1)
    row_scale = ca.DM(np.r_[np.ones(NQ), np.full(NQ, 1.0 / FORCE_SCALE)])
    r = pb.plant.residual(x, (x - x_prev) / pb.h, tau, u) * row_scale
    return ca.Function("impedance_dynamics", [x_prev, x, tau, u], [r])


def _objective_terms(pb: ImpedanceProblem, X: ca.MX, tau_open: ca.MX, base: list, imp: list,
                     P: ca.MX) -> dict[str, ca.MX]:
    n, h = pb.n_nodes, pb.h
    ang = X[2:NQ, :]
    terms = {"tracking": ca.sumsqr(ang - ca.DM(pb.measured.T)) / n,
             "motion": ca.sumsqr((ang[:, 1:] - ang[:, :-1]) / h) / n}
    torque = ca.sumsqr((tau_open[:, 2:] - tau_open[:, 1:-1]) / h)
    for b in base:
        torque = torque + ca.sumsqr((b[:, 2:] - b[:, 1:-1]) / h)
    terms["torque"] = torque / n
    terms["impedance"] = sum(ca.sumsqr(m[:, 1:]) for m in imp) / n
    ctrl = pb.controller
    terms["periodicity"] = sum((P[ctrl.baseline_slice(j).start] - P[ctrl.baseline_slice(j).stop - 1]) ** 2
                               for j in ctrl.joints)
    return terms


@dataclass
class TranscribedImpedance(TranscribedNLP):
    """The NLP of an :class:`ImpedanceProblem`, built once and solved from many starts.

    Attributes
    ----------
    start : ndarray, shape (N, 24), optional
        States and open-loop torques [N m] the starts begin from (after :meth:`prepare`).
    baseline_start : ndarray, optional
        Baseline samples [N m] (all joints, the law's order) a start without its own begins
        from.
    open_loop : Solution, optional
        The open-loop initialization's solve.
    options : SolverOptions, optional
        What the NLP was built with.
    """

    start: np.ndarray | None = None
    baseline_start: np.ndarray | None = None
    open_loop: Solution | None = None
    options: SolverOptions | None = None
    fixed: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=bool))

    def data_nodes(self) -> np.ndarray:
        """States from the data (pelvis guessed, :func:`initial_states`), zero torques."""
        pb = self.problem
        return np.column_stack([initial_states(pb.plant, pb.time, pb.measured),
                                np.zeros((pb.n_nodes, NTAU))])

    def with_start(self, nodes: np.ndarray) -> TranscribedImpedance:
        """A copy whose starts begin from ``nodes`` (N x 24, torques [N m]); the controlled
        joints' torques there give the baseline estimate and are then zeroed."""
        pb = self.problem
        nodes = np.array(nodes, dtype=float).reshape(pb.n_nodes, NWI)
        b = pb.baseline_matrix()[1:]
        k = b.shape[1]
        d = np.diff(np.eye(k), axis=0)
        lhs = b.T @ b + BASELINE_RIDGE * len(b) * d.T @ d
        samples = [np.linalg.solve(lhs, b.T @ nodes[1:, NX + r]) for r in _rows(pb)]
        nodes[:, [NX + r for r in _rows(pb)]] = 0.0
        return replace(self, start=nodes, baseline_start=np.concatenate(samples))

    def prepare(self, timeout: float | None = None, monitors: Monitors | None = None
                ) -> TranscribedImpedance:
        """The starts' trajectory: the problem's ``start_nodes``, else one open-loop tracking
        solve (every joint on open-loop torques) from the data's states, in a forked process
        killed after ``timeout`` [s] and watched by ``monitors`` (without their checkpoint).
        Done once for all starts."""
        pb = self.problem
        if self.start is not None:
            return self
        if pb.start_nodes is not None:
            return self.with_start(pb.start_nodes)
        options = self.options or SolverOptions()
        pb0 = open_loop_problem(pb)
        tw0 = transcribe_walking(pb0, options, fixed_parameters=True,
                                 label="open-loop initialization")
        watch = replace(monitors or Monitors(), checkpoint=None)
        sol = solve_start(tw0, 0.5 * (pb0.lower + pb0.upper), 0, timeout or 1e9, watch, options)
        nodes = self.data_nodes()
        if sol.success:
            nodes[:, :NX] = sol.states[0]
            nodes[:, NX:] = sol.extras["torques"]
        return replace(self.with_start(nodes), open_loop=sol)

    def start_parameters(self, parameters: np.ndarray) -> np.ndarray:
        """``parameters`` (SI) within the bounds, with the baseline estimate where all its
        baseline samples are zero (a random start)."""
        pb = self.problem
        ctrl = pb.controller
        p0 = np.array(ctrl.check_parameters(parameters), dtype=float)
        if self.baseline_start is not None and not np.any(p0[ctrl.n_gains:]):
            p0[ctrl.n_gains:] = self.baseline_start
        return np.clip(p0, pb.lower, pb.upper)

    def solve(self, parameters: np.ndarray, seed: int = 0,
              states: np.ndarray | None = None) -> Solution:
        """Solve from a parameter guess (SI) and :attr:`start` (or ``states``, N x 24
        physical); failures are returned as data, never raised."""
        pb = self.problem
        p0 = self.start_parameters(parameters)
        if states is not None:
            nodes = np.asarray(states, dtype=float).reshape(pb.n_nodes, NWI)
        else:
            nodes = self.start if self.start is not None else self.with_start(self.data_nodes()).start
        lo, hi = self.z_lower, self.z_upper
        if self.fixed.size and self.fixed.any():
            lo, hi = lo.copy(), hi.copy()
            i = self.layout.n_states_total + np.flatnonzero(self.fixed)
            lo[i] = hi[i] = p0[self.fixed] / self.layout.parameter_scale[self.fixed]
        run = self.run_ipopt(self.layout.pack(nodes[None], p0), seed, lo, hi)
        nodes_out, p = self.layout.unpack(run.z)
        tau = np.asarray(self.functions["torques"](run.z)).T
        states = nodes_out[0][:, :NX]
        rms = rms_by_name(pb.tracking_errors(states[None]), pb.tracked)
        terms = {k: float(f(run.z)) for k, f in self.functions.items() if k.startswith("term_")}
        return Solution(
            status=run.status, success=run.success, message=run.message,
            iterations=run.iterations, seconds=run.seconds,
            objective=run.objective if run.success else float("inf"),
            parameters=pb.controller.as_dict(p), initial_parameters=pb.controller.as_dict(p0),
            time=pb.time.copy(), states=states[None], state_names=pb.plant.state_names,
            rms=rms, seed=int(seed),
            extras={"torques": tau, "open_loop_torques": nodes_out[0][:, NX:],
                    "objective_terms": {k[5:]: v for k, v in terms.items()}})


def open_loop_problem(pb: ImpedanceProblem) -> WalkingProblem:
    """The walking family's problem with every joint on open-loop torques, tracking the same
    angles (and pelvis target): the initialization of the impedance starts."""
    n = pb.n_nodes
    sch = NodeSchedule(pb.time, np.zeros(n, dtype=int), np.zeros(n, dtype=int),
                       np.full(n, -1, dtype=int), np.zeros(n), np.zeros(n), ())
    ctrl, y_target = foot_placement_controller(pb.plant)
    lo, hi = ctrl.default_bounds()
    return WalkingProblem(pb.plant, ctrl, y_target, sch, pb.belt_velocity, pb.measured, lo, hi,
                          effort=1e-3, smoothness=1e-6, pelvis_target=pb.pelvis_target,
                          pelvis_weight=pb.pelvis_weight, init="data", two_stage=False)


def _node_bounds(pb: ImpedanceProblem) -> tuple[np.ndarray, np.ndarray]:
    n = pb.n_nodes
    lw, uw = np.full((n, NWI), -np.inf), np.full((n, NWI), np.inf)
    lw[:, 0], uw[:, 0] = -50.0, 50.0  # pelvis x [m]
    lw[:, 1], uw[:, 1] = 0.5, 1.2  # pelvis y [m]
    lw[:, 2:NQ], uw[:, 2:NQ] = -np.pi, np.pi
    lw[:, NQ:NX], uw[:, NQ:NX] = -30.0, 30.0
    lw[:, NX:], uw[:, NX:] = -500.0, 500.0  # [N m]
    lw[0, NX:] = uw[0, NX:] = 0.0  # node 0 has no dynamics
    for r in _rows(pb):
        lw[:, NX + r] = uw[:, NX + r] = 0.0  # the law drives these joints
    return lw, uw


def transcribe_impedance(problem: ImpedanceProblem, options: SolverOptions | None = None, *,
                         label: str | None = None, fixed: np.ndarray | None = None
                         ) -> TranscribedImpedance:
    """Build the NLP and the IPOPT solver of ``problem`` (see the module docstring).

    Parameters
    ----------
    problem : ImpedanceProblem
    options : SolverOptions, optional
        IPOPT settings (default ``SolverOptions()``).
    label : str, optional
        What progress lines name (default ``"impedance"``).
    fixed : ndarray of bool, optional
        Parameters held at each start's values.
    """
    options = options or SolverOptions()
    t0 = _time.perf_counter()
    pb = problem
    ctrl = pb.controller
    n = pb.n_nodes
    layout = Layout(NX, n, 1, ctrl.n_p, NODE_SCALE, ctrl.scale(), NTAU)
    z = ca.MX.sym("z", layout.size)
    W = layout.scaled_nodes(z)
    P = layout.parameters(z)
    X = W[0:NX, :]
    tau_open = W[NX:NWI, :] * TORQUE_SCALE
    base, imp = _law_torques(pb, X, P)
    rows = _rows(pb)
    law = [ca.MX(1, n) for _ in range(NTAU)]
    for i, r in enumerate(rows):
        law[r] = base[i] + imp[i]
    tau = tau_open + ca.vertcat(*law)
    U = ca.DM(np.asarray(pb.belt_velocity, dtype=float).reshape(1, n))
    g = _dynamics(pb).map(n - 1)(X[:, :-1], X[:, 1:], tau[:, 1:], U[:, 1:])
    g = ca.vec(g)
    terms = _objective_terms(pb, X, tau_open, base, imp, P)
    f = sum(pb.weights[k] * v for k, v in terms.items())
    if pb.pelvis_target is not None and pb.pelvis_weight > 0:
        pel = ca.DM(np.asarray(pb.pelvis_target, dtype=float).T)
        f = f + pb.pelvis_weight * ca.sumsqr(X[0:2, :] - pel) / n
    functions = {"objective": ca.Function("f", [z], [f]),
                 "constraints": ca.Function("g", [z], [g]),
                 "tracking": ca.Function("tracking", [z], [terms["tracking"]]),
                 "torques": ca.Function("torques", [z], [tau]),
                 **{f"term_{k}": ca.Function(f"term_{k}", [z], [v]) for k, v in terms.items()}}
    solvers = build_solvers(label or ctrl.name, functions, int(g.numel()), options,
                            expressions=(z, f, g))
    lw, uw = _node_bounds(pb)
    z_lo, z_hi = layout.bounds(lw, uw, pb.lower, pb.upper)
    return TranscribedImpedance(
        problem=pb, layout=layout, z_lower=z_lo, z_upper=z_hi, n_constraints=int(g.numel()),
        build_seconds=_time.perf_counter() - t0, functions=functions, options=options,
        fixed=np.zeros(ctrl.n_p, dtype=bool) if fixed is None else np.asarray(fixed, dtype=bool),
        **solvers)
