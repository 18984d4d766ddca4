r"""Backward-Euler direct collocation of the gait model with joint-impedance control.

Unknowns per node ``k`` (24): the state ``x_k`` (9 coordinates, 9 rates) and six open-loop
torques (stored divided by :data:`~motionid.walking.footplacement_blocks.TORQUE_SCALE`; those of the
controlled joints are held at zero); globally the law's gains and baseline-torque samples
divided by their scales. Constraints at nodes ``k = 1 .. N-1``: the dynamics
``f(x_k, (x_k - x_{k-1})/h, tau_k, v_belt,k) = 0`` (dynamic rows divided by ``FORCE_SCALE``),
where the controlled joints' torque is the impedance law of
:mod:`motionid.controllers.impedance` (a node sees the gains of its phase and the two baseline
samples around its cycle fraction). Objective: the five weighted terms of
:mod:`motionid.walking.impedance_problem`. The exact sparse Jacobian and Hessian of the
Lagrangian are assembled from per-interval blocks (:mod:`motionid.walking.impedance_blocks`,
on :mod:`motionid.core.assembly`); IPOPT with MUMPS solves it.

Every start begins from one open-loop tracking solve of the same NLP shared by the starts (the
law's parameters held at zero, all six joints on open-loop torques, the walking family's
initialization objective: :meth:`TranscribedImpedance.open_loop_nlp`), and the baseline samples
from the least-squares fit of that solve's torques at the controlled joints; the law fitted
to those torques (gains and baseline) is the first start
(:mod:`motionid.walking.impedance_start`).
"""

from __future__ import annotations

import time as _time
from dataclasses import dataclass, field, replace

import casadi as ca
import numpy as np

from motionid.core.assembly import assemble_blocks
from motionid.core.hints import hints_for
from motionid.core.layout import Layout
from motionid.core.monitors import Monitors
from motionid.core.multistart import solve_start
from motionid.core.solution import Solution, rms_by_name
from motionid.core.solver import SolverOptions
from motionid.core.transcribed import TranscribedNLP, build_solvers
from motionid.core.uncertainty import Uncertainty
from motionid.plants.gait import NQ
from motionid.walking.footplacement_blocks import TORQUE_SCALE
from motionid.walking.impedance_blocks import NODE_SCALE, NWI, interval_blocks, interval_data
from motionid.walking.impedance_problem import TORQUE_INDEX, ImpedanceProblem
from motionid.walking.impedance_start import baseline_fit, law_fit
from motionid.walking.init_report import initialization_options, report_initialization
from motionid.walking.initial import initial_states
from motionid.walking.problem import NTAU, NX

#: Objective weights of the open-loop initialization: the walking family's (tracking [rad^2],
#: effort on the torques over 100 N m, squared accelerations). From the data's states, with
#: the source's terms (or without the accelerations) IPOPT's regularization grew to 1e11-1e20
#: within a dozen iterations.
OPEN_LOOP_WEIGHTS = {"tracking": 1.0, "motion": 0.0, "torque": 0.0, "impedance": 0.0,
                     "periodicity": 0.0, "effort": 1e-3, "acceleration": 1e-6}
#: The second open-loop solve, from the first's solution: its effort and accelerations kept
#: the first 0.5-0.7 deg RMS off exact generated data (10 s), which left the law fitted to its
#: torques, and every start, in a local optimum (BENCHMARKS.md, "Condition 1").
REFINE_WEIGHTS = {**OPEN_LOOP_WEIGHTS, "effort": 1e-7, "acceleration": 1e-10}


def _rows(pb: ImpedanceProblem) -> list[int]:
    return [TORQUE_INDEX[(pb.controller.leg, j)] for j in pb.controller.joints]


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
    law_start : ndarray, optional
        The law's parameters (SI) fitted to the initialization's torques
        (:func:`~motionid.walking.impedance_start.law_fit`).
    open_loop : Solution, optional
        The open-loop initialization's solve.
    options : SolverOptions, optional
        What the NLP was built with.
    """

    start: np.ndarray | None = None
    baseline_start: np.ndarray | None = None
    law_start: np.ndarray | None = None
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
        joints' torques there give the baseline estimate and the law fitted to them
        (:mod:`motionid.walking.impedance_start`), and are then zeroed."""
        pb = self.problem
        nodes = np.array(nodes, dtype=float).reshape(pb.n_nodes, NWI)
        baseline = baseline_fit(pb, nodes)
        law, _ = law_fit(pb, nodes)
        nodes[:, [NX + r for r in _rows(pb)]] = 0.0
        return replace(self, start=nodes, baseline_start=baseline, law_start=law)

    def with_data_angles(self) -> TranscribedImpedance:
        """A copy whose start has the tracked angles of the data and their backward-difference
        rates (the collocation's), the pelvis and torques of :attr:`start` kept. From the
        initialization's own angles (0.05 deg RMS off exact generated data, 2.6 deg at one
        impact) every start ended in another optimum; from these, in the truth's. For exact
        angles only: from angles with 0.5 deg noise the first iterations had constraint
        violations of 30 and took minutes each (BENCHMARKS.md, "Condition 1")."""
        pb = self.problem
        nodes = np.array(self.start, dtype=float)
        nodes[:, 2:NQ] = pb.measured
        nodes[1:, NQ + 2:NX] = np.diff(pb.measured, axis=0) / pb.h
        return replace(self, start=nodes)

    def prepare(self, timeout: float | None = None, monitors: Monitors | None = None,
                refine: bool = True, data_angles: bool = False) -> TranscribedImpedance:
        """The starts' trajectory: the problem's ``start_nodes``, else the open-loop
        initialization (:meth:`open_loop_nlp`) from the data's states, then again with
        :data:`REFINE_WEIGHTS` from its solution, each in a forked process killed after
        ``timeout`` [s] and watched by ``monitors`` (without their checkpoint); the last that
        converged gives the nodes (``refine=False``: the first solve only) and the law's fitted
        start its torques; with ``data_angles`` the data give the angles
        (:meth:`with_data_angles`). Done once for all starts."""
        pb = self.problem
        if self.start is not None:
            return self
        if pb.start_nodes is not None:
            return self.with_start(pb.start_nodes)
        watch = replace(monitors or Monitors(), checkpoint=None)
        nodes = self.data_nodes()
        first = None
        for weights in (OPEN_LOOP_WEIGHTS, REFINE_WEIGHTS)[:2 if refine else 1]:
            tw0 = self.open_loop_nlp(weights, nodes)
            sol = solve_start(tw0, np.zeros(pb.controller.n_p), 0, timeout or 1e9, watch,
                              tw0.options)
            report_initialization(self.label, sol, monitors, "the data's states" if first is None
                                  else "the first stage's solution")
            if not sol.success:
                break
            nodes = np.column_stack([sol.states[0], sol.extras["torques"]])
            first = first or sol
        out = replace(self.with_start(nodes), open_loop=sol if sol.success else first or sol)
        return out.with_data_angles() if data_angles and first is not None else out

    def open_loop_nlp(self, weights: dict[str, float] | None = None,
                      start: np.ndarray | None = None) -> TranscribedImpedance:
        """The problem's NLP with every joint on open-loop torques (the law's parameters held
        at zero, the controlled joints' open-loop torques free), the objective weights
        :data:`OPEN_LOOP_WEIGHTS` and the initialization's solver settings
        (:func:`~motionid.walking.init_report.initialization_options`): the
        tracking solve that makes the data's states dynamically consistent before the starts,
        beginning at the data's states."""
        pb = replace(self.problem, weights=dict(weights or OPEN_LOOP_WEIGHTS))
        options = initialization_options(self.options)
        tw = transcribe_impedance(pb, options, label="open-loop initialization")
        lo, hi = tw.z_lower.copy(), tw.z_upper.copy()
        for r in _rows(pb):
            i = np.arange(1, pb.n_nodes) * NWI + NX + r
            lo[i], hi[i] = -500.0 / TORQUE_SCALE, 500.0 / TORQUE_SCALE
        return replace(tw, z_lower=lo, z_upper=hi, fixed=np.ones(tw.layout.n_p, dtype=bool),
                       start=self.data_nodes() if start is None else start)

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


    def uncertainty(self, solution: Solution) -> Uncertainty:
        """Standard errors, correlation and flat directions of ``solution``'s gains and
        baseline samples (:func:`~motionid.core.uncertainty.parameter_uncertainty`): the
        residuals are the tracking errors [rad] of the seven angles at every node; the
        objective weighs their squares by ``weights["tracking"] / N``."""
        pb = self.problem
        nodes = np.column_stack([solution.states[0], solution.extras["open_loop_torques"]])
        z = self.layout.pack(nodes[None],
                             [solution.parameters[n] for n in pb.controller.parameter_names])
        return self.laplace_uncertainty(z, pb.tracking_errors(solution.states),
                                        pb.weights["tracking"] / pb.n_nodes)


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
    blk = interval_blocks(pb, layout.n_states_total, layout.parameter_scale)
    z = ca.MX.sym("z", layout.size)
    V, D = blk.kind.local(z)
    T = ca.sum2(blk.terms(V, D))
    meas0 = ca.DM(pb.measured[0])
    pel0 = ca.DM(np.zeros(2) if pb.pelvis_target is None else np.asarray(pb.pelvis_target)[0])
    P = layout.parameters(z)
    ends = [(ctrl.baseline_slice(j).start, ctrl.baseline_slice(j).stop - 1) for j in ctrl.joints]
    terms = {"tracking": T[0] + ca.sumsqr(z[2:NQ] - meas0) / n, "motion": T[1], "torque": T[2],
             "impedance": T[3], "effort": T[4], "acceleration": T[5],
             "periodicity": sum((P[i] - P[k]) ** 2 for i, k in ends)}
    pelvis = T[6] + ca.sumsqr(z[0:2] - pel0) / n
    f = sum(pb.weights[k] * v for k, v in terms.items()) + pb.pelvis_weight * pelvis
    # the intervals' nonzeros scattered, with node 0's tracking and pelvis terms and the
    # periodicity (constant Hessians)
    m = blk.kind.n_rows * blk.kind.n_intervals
    lam_f, lam_g = ca.MX.sym("lam_f"), ca.MX.sym("lam_g", m)
    nlp = assemble_blocks([blk.kind], z, lam_f, lam_g, _constant_hessian(pb, layout, ends))
    g, J, H = nlp.constraints, nlp.jacobian, nlp.hessian
    idx0, data0 = interval_data(pb, layout.n_states_total, layout.parameter_scale, first=0)
    V0 = ca.reshape(z[idx0.ravel(order="F").tolist()], idx0.shape[0], n)
    functions = {"objective": ca.Function("f", [z], [f]),
                 "gradient": ca.Function("grad_f", [z], [ca.gradient(f, z)]),
                 "constraints": ca.Function("g", [z], [g]),
                 "jacobian": ca.Function("jac_g", [z], [J]),
                 "hessian": ca.Function("hess_l", [z, lam_f, lam_g], [H]),
                 "tracking": ca.Function("tracking", [z], [terms["tracking"]]),
                 "torques": ca.Function("torques", [z], [blk.applied.map(n)(V0, ca.DM(data0))]),
                 **{f"term_{k}": ca.Function(f"term_{k}", [z], [v]) for k, v in terms.items()}}
    solvers = build_solvers(label or ctrl.name, functions, m, options, hints_for(ctrl))
    lw, uw = _node_bounds(pb)
    z_lo, z_hi = layout.bounds(lw, uw, pb.lower, pb.upper)
    return TranscribedImpedance(
        problem=pb, layout=layout, z_lower=z_lo, z_upper=z_hi, n_constraints=m,
        build_seconds=_time.perf_counter() - t0, functions=functions, options=options,
        fixed=np.zeros(ctrl.n_p, dtype=bool) if fixed is None else np.asarray(fixed, dtype=bool),
        **solvers)


def _constant_hessian(pb: ImpedanceProblem, layout: Layout, ends: list[tuple[int, int]]
                      ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Upper-triangle entries (rows, cols, values per unit ``lam_f``) of node 0's tracking and
    pelvis terms and of the baseline periodicity (states are unscaled, parameters scaled)."""
    n = pb.n_nodes
    rows = list(range(2, NQ))
    vals = [2 * pb.weights["tracking"] / n] * (NQ - 2)
    if pb.pelvis_weight > 0:
        rows += [0, 1]
        vals += [2 * pb.pelvis_weight / n] * 2
    cols = list(rows)
    s, p0, w = layout.parameter_scale, layout.n_states_total, pb.weights["periodicity"]
    for i, k in ends:
        rows += [p0 + i, p0 + k, p0 + i]
        cols += [p0 + i, p0 + k, p0 + k]
        vals += [2 * w * s[i] ** 2, 2 * w * s[k] ** 2, -2 * w * s[i] * s[k]]
    return np.array(rows), np.array(cols), np.array(vals, dtype=float)
