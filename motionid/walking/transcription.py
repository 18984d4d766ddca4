r"""Backward-Euler direct collocation of the closed loop *gait plant + foot-placement controller*.

Unknowns per node ``k`` (26): the state ``x_k`` (9 coordinates, 9 rates), six open-loop torques
(stored divided by ``TORQUE_SCALE``) and the swing leg's two IK reference angles
``(phi_ref, knee_ref)`` (absolute thigh angle and knee [rad]); globally the six controller
parameters divided by their typical magnitudes. Constraints at nodes ``k = 1 .. N-1``:

* dynamics ``f(x_k, (x_k - x_{k-1})/h, tau_k, v_belt,k) = 0`` (18 rows; dynamic rows divided by
  ``FORCE_SCALE``), where at a swing node the swing hip and knee torques are the PD law
  ``Kp (ref - theta) + Kd ((ref_k - ref_{k-1})/h - theta')`` (their open-loop torques are fixed
  at zero) and elsewhere all six torques are open-loop;
* at a swing node, the inverse kinematics of the swing leg as equations (2 rows, [m] times
  ``IK_SCALE``): the leg's forward kinematics at ``(phi_ref, knee_ref)`` equals the swing
  target relative to the hip; the target comes from the swing path between the swing ankle's
  position at the swing's first node and the landing point
  ``x_fp = (P1 x_p + P2 x_p'/omega0) exp(omega0 (T - t))``, all in stance-ankle coordinates;
* at the other nodes (and node 0) the reference angles equal the actual ones of the next leg to
  swing (2 rows), so the reference rate at a swing's first node is the leg's actual rate.

The scales are those of :mod:`motionid.walking.footplacement_blocks`.

Objective: mean over nodes of the summed squared error of the seven tracked angles [rad^2],
plus ``effort`` times the mean summed squared open-loop torque over ``TORQUE_SCALE``, plus
optionally ``smoothness`` times the mean summed squared accelerations and a pelvis tracking
term (see :class:`WalkingProblem`).

The constraints and their exact sparse Jacobian and Hessian are assembled from per-interval
blocks (:mod:`motionid.walking.footplacement_blocks`, on :mod:`motionid.core.assembly`); the
objective is quadratic, with a constant Hessian. IPOPT with MUMPS solves it.
"""

from __future__ import annotations

import time as _time
from dataclasses import dataclass, field, replace

import casadi as ca
import numpy as np

from motionid.controllers.footplacement import inverse_kinematics
from motionid.core.assembly import assemble_blocks
from motionid.core.hints import hints_for
from motionid.core.layout import Layout
from motionid.core.monitors import Monitors
from motionid.core.multistart import solve_start
from motionid.core.solution import Solution, rms_by_name
from motionid.core.solver import SolverOptions
from motionid.core.transcribed import IpoptRun, TranscribedNLP, build_solvers
from motionid.core.uncertainty import Uncertainty
from motionid.errors import MotionIdError
from motionid.plants.gait import NQ
from motionid.walking.footplacement_blocks import (
    LEG_JOINTS,
    NODE_SCALE,
    interval_functions,
    interval_kinds,
    objective_hessian,
)
from motionid.walking.init_report import initialization_options, report_initialization
from motionid.walking.initial import initial_states
from motionid.walking.problem import ANGLE_ROWS, NTAU, NW, NX, WalkingProblem

#: Default weight of the squared accelerations in the synthetic generator (without it the
#: generated walk chattered from node to node: 40 % of the accelerations changed sign every
#: node, ankle rates up to 30 rad/s).
DEFAULT_SMOOTHNESS = 1e-6
#: Effort weight of the open-loop initialization (the synthetic generator's; with the
#: identification's 1e-6 that solve did not converge in 500 iterations on 3 s of data).
OPEN_LOOP_EFFORT = 1e-3


@dataclass
class TranscribedWalking(TranscribedNLP):
    """The NLP of a :class:`WalkingProblem` on the engine, built once and solved from many
    starts (:func:`transcribe_walking`).

    Attributes
    ----------
    fns : dict
        The per-interval CasADi functions (residual blocks, PD torques, swing targets).
    start : ndarray, shape (N, 26), optional
        Per-node unknowns the starts begin from (physical units), set by :meth:`prepare`.
    fixed_parameters : bool
        The parameters are held at each start's values (the open-loop initialization and the
        synthetic generator).
    open_loop : Solution, optional
        The open-loop initialization's solve, after :meth:`prepare`.
    options : SolverOptions, optional
        What the NLP was built with (for the initialization's own NLP).
    """

    fns: dict = field(default_factory=dict)
    start: np.ndarray | None = None
    fixed_parameters: bool = False
    open_loop: Solution | None = None
    options: SolverOptions | None = None

    @property
    def n_unknowns(self) -> int:
        """Unknowns of the NLP (without the probe)."""
        return self.layout.size

    def pack(self, states: np.ndarray, torques: np.ndarray | None, refs: np.ndarray | None,
             parameters: np.ndarray) -> np.ndarray:
        """Decision vector from trajectories (N x 18, N x 6 [N m], N x 2) and parameters (SI)."""
        return self.layout.pack(self.nodes(states, torques, refs)[None], parameters)

    def nodes(self, states: np.ndarray, torques: np.ndarray | None = None,
              refs: np.ndarray | None = None) -> np.ndarray:
        """Per-node unknowns (N x 26) from states (N x 18), open-loop torques (N x 6 [N m],
        default 0) and reference angles (N x 2, default tied to the actual ones)."""
        tau = np.zeros((self.problem.n_nodes, NTAU)) if torques is None else torques
        refs = self.tied_references(states) if refs is None else refs
        return np.column_stack([states, tau, refs])

    def tied_references(self, states: np.ndarray) -> np.ndarray:
        """Reference angles equal to each node's tied/swinging leg's actual ones (N x 2)."""
        sch = self.problem.schedule
        out = np.zeros((states.shape[0], 2))
        for k in range(states.shape[0]):
            code = sch.kind[k] - 1 if sch.kind[k] else sch.tied_leg[k]
            hip, knee = LEG_JOINTS[("right", "left")[code]]
            out[k] = states[k, 2] + states[k, hip], states[k, knee]
        return out

    def ik_references(self, states: np.ndarray, parameters: np.ndarray) -> np.ndarray:
        """Reference angles (N x 2) consistent with ``states`` and the controller ``parameters``
        (SI): tied ones at nodes without a controlled swing, the closed-form IK of the swing
        target at swing nodes (the target pulled into reach when it is not)."""
        pb = self.problem
        sch = pb.schedule
        ctrl = pb.controller
        out = self.tied_references(states)
        ps = np.asarray(parameters, dtype=float) / ctrl.scale()
        w = np.zeros((states.shape[0], NW))
        w[:, 0:NX] = states
        reach = 0.999 * (ctrl.thigh + ctrl.shank)
        for k in np.flatnonzero(sch.kind):
            leg = ("right", "left")[sch.kind[k] - 1]
            ax, ay = np.asarray(self.fns[f"target_{leg}"](
                w[k], w[sch.swing_start[k]], ps, sch.swing_time[k], sch.swing_duration[k])).ravel()
            d = np.hypot(ax, ay)
            if d > reach:
                ax, ay = ax * reach / d, ay * reach / d
            out[k] = inverse_kinematics(ax, ay, ctrl.thigh, ctrl.shank)
        return out

    def unpack(self, z: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """States (N x 18), applied torques (N x 6, PD included) [N m], refs (N x 2), parameters."""
        pb = self.problem
        nodes, p = self.layout.unpack(np.asarray(z, dtype=float).ravel()[: self.layout.size])
        w = nodes[0]
        ws = w / self.layout.state_scale  # the scaled unknowns the interval functions take
        ps = p / self.layout.parameter_scale
        tau = w[:, NX:NX + NTAU].copy()
        for code, leg in ((1, "right"), (2, "left")):
            j = LEG_JOINTS[leg][0] - 3
            for k in np.flatnonzero(pb.schedule.kind == code):
                tau[k, j:j + 2] = np.asarray(self.fns[f"pd_{leg}"](ws[k], ws[k - 1], ps)).ravel()
        return w[:, 0:NX], tau, w[:, NX + NTAU:], p

    def start_nodes(self, parameters: np.ndarray) -> np.ndarray:
        """The per-node unknowns start ``parameters`` begins from: :attr:`start` (or the
        data's states), with the reference angles on the closed-form IK of its swing targets
        where the states came from the open-loop initialization."""
        nodes = np.array(self.start if self.start is not None else self.data_nodes(), dtype=float)
        if self.open_loop is not None and self.open_loop.success:
            nodes[:, NX + NTAU:] = self.ik_references(nodes[:, :NX], parameters)
        return nodes

    def data_nodes(self) -> np.ndarray:
        """States from the data (pelvis guessed, :func:`initial_states`), zero torques and
        tied references."""
        pb = self.problem
        return self.nodes(initial_states(pb.plant, pb.time, pb.measured))

    def prepare(self, timeout: float | None = None, monitors: Monitors | None = None
                ) -> TranscribedWalking:
        """With ``init="open_loop"``: one tracking solve with every joint driven by open-loop
        torques (no controller, effort weight :data:`OPEN_LOOP_EFFORT`), in a forked process
        killed after ``timeout`` [s] and watched by ``monitors`` (without their checkpoint),
        turns the data-derived states into dynamically consistent ones that every start begins
        from. Done once; a problem with ``start_nodes`` or ``init="data"`` needs none."""
        pb = self.problem
        if self.start is not None:
            return self
        if pb.start_nodes is not None or pb.init == "data" or self.fixed_parameters:
            start = pb.start_nodes if pb.start_nodes is not None else self.data_nodes()
            return replace(self, start=np.asarray(start, dtype=float))
        sch0 = replace(pb.schedule, kind=np.zeros_like(pb.schedule.kind))
        pb0 = replace(pb, schedule=sch0, effort=max(pb.effort, OPEN_LOOP_EFFORT))
        options = initialization_options(self.options)
        tw0 = transcribe_walking(pb0, options, fixed_parameters=True,
                                 label="open-loop initialization")
        watch = replace(monitors or Monitors(), checkpoint=None)
        sol = solve_start(tw0, 0.5 * (pb.lower + pb.upper), 0, timeout or 1e9, watch, options)
        report_initialization(self.label, sol, monitors, "the data's states")
        start = self.data_nodes()
        if sol.success:
            start[:, :NX] = sol.states[0]
            start[:, NX:NX + NTAU] = sol.extras["torques"]
        return replace(self, start=start, open_loop=sol)

    def _bounds(self, fixed: bool, parameters: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        if not fixed:
            return self.z_lower, self.z_upper
        return self.layout.fix_parameters(self.z_lower, self.z_upper, parameters)

    def solve(self, parameters: np.ndarray, seed: int = 0,
              states: np.ndarray | None = None) -> Solution:
        """Solve from a parameter guess (SI); failures are returned as data, never raised.

        ``states``, per-node unknowns (N x 26 or 1 x N x 26, physical), is where the solve
        begins, in one stage (a resumed start); otherwise :meth:`start_nodes`, in two stages
        with ``two_stage`` (first the states with the gains held, then everything; iterations
        and seconds are those of both).
        """
        pb = self.problem
        p0 = np.clip(pb.controller.check_parameters(parameters), pb.lower, pb.upper)
        if states is not None:
            nodes = np.asarray(states, dtype=float).reshape(pb.n_nodes, NW)
            stages = [self.fixed_parameters]
        else:
            nodes = self.start_nodes(p0)
            stages = [True] if self.fixed_parameters else [True, False][int(not pb.two_stage):]
        iterations, seconds = 0, 0.0
        for i, fixed in enumerate(stages):
            run = self.run_ipopt(self.layout.pack(nodes[None], p0), seed,
                                 *self._bounds(fixed, p0))
            iterations, seconds = iterations + run.iterations, seconds + run.seconds
            if i + 1 < len(stages) and run.success:
                nodes = self.layout.unpack(run.z)[0][0]
        return self._solution(run, p0, seed, iterations, seconds)

    def _solution(self, run: IpoptRun, p0: np.ndarray, seed: int, iterations: int,
                  seconds: float) -> Solution:
        pb = self.problem
        ctrl = pb.controller
        states, tau, refs, p = self.unpack(run.z)
        err = pb.tracking_errors(states[None])
        rms = rms_by_name(err, pb.tracked)
        return Solution(
            status=run.status, success=run.success, message=run.message, iterations=iterations,
            seconds=seconds, objective=run.objective if run.success else float("inf"),
            parameters=ctrl.as_dict(p), initial_parameters=ctrl.as_dict(p0),
            time=pb.time.copy(), states=states[None], state_names=pb.plant.state_names,
            rms=rms, seed=int(seed),
            extras={"torques": tau, "references": refs, "open_loop_torques": self._open_loop(run.z)})

    def _open_loop(self, z: np.ndarray) -> np.ndarray:
        """The open-loop torque unknowns (N x 6) [N m] of ``z`` (the PD's joints' are held)."""
        nodes, _ = self.layout.unpack(np.asarray(z, dtype=float).ravel()[: self.layout.size])
        return nodes[0][:, NX:NX + NTAU]

    def uncertainty(self, solution: Solution) -> Uncertainty:
        """Standard errors, correlation and flat directions of ``solution``'s gains
        (:func:`~motionid.core.uncertainty.parameter_uncertainty`): the residuals are the
        tracking errors [rad] of the seven angles at every node; the objective's tracking term
        is their summed squares over ``N``."""
        pb = self.problem
        if "open_loop_torques" not in solution.extras:
            raise MotionIdError(f"{self.label}: the solution has no open-loop torques")
        z = self.pack(solution.states[0], solution.extras["open_loop_torques"],
                      solution.extras["references"],
                      [solution.parameters[n] for n in pb.controller.parameter_names])
        return self.laplace_uncertainty(z, pb.tracking_errors(solution.states), 1.0 / pb.n_nodes)


def _node_bounds(problem: WalkingProblem) -> tuple[np.ndarray, np.ndarray]:
    """Physical bounds of the per-node unknowns (N x 26)."""
    sch = problem.schedule
    n = problem.n_nodes
    lw = np.full((n, NW), -np.inf)
    uw = np.full((n, NW), np.inf)
    lw[:, 0], uw[:, 0] = -50.0, 50.0  # pelvis x [m]
    lw[:, 1], uw[:, 1] = 0.5, 1.2  # pelvis y [m]
    lw[:, 2:NQ], uw[:, 2:NQ] = -np.pi, np.pi
    lw[:, NQ:NX], uw[:, NQ:NX] = -30.0, 30.0
    lw[:, NX:NX + NTAU], uw[:, NX:NX + NTAU] = -500.0, 500.0  # [N m]
    lw[:, NX + NTAU], uw[:, NX + NTAU] = -np.pi, np.pi
    lw[:, NX + NTAU + 1], uw[:, NX + NTAU + 1] = -np.pi, 0.05
    lw[0, NX:NX + NTAU] = uw[0, NX:NX + NTAU] = 0.0  # node 0 has no dynamics
    for code, leg in ((1, "right"), (2, "left")):
        hip = LEG_JOINTS[leg][0] - 3
        k = sch.kind == code
        for j in (hip, hip + 1):
            lw[k, NX + j] = uw[k, NX + j] = 0.0  # PD drives these joints
    return lw, uw


def _objective(problem: WalkingProblem, W: ca.MX) -> tuple[ca.MX, ca.MX]:
    """The objective and its tracking term (mean summed squared angle error [rad^2])."""
    pb = problem
    n = pb.n_nodes
    tracking = ca.sumsqr(W[list(ANGLE_ROWS), :] - ca.DM(pb.measured.T)) / n
    f = tracking + pb.effort * ca.sumsqr(W[NX:NX + NTAU, :]) / n
    if pb.smoothness > 0:
        acc = (W[NQ:NX, 1:] - W[NQ:NX, :-1]) / pb.h
        f = f + pb.smoothness * ca.sumsqr(acc) / n
    if pb.pelvis_target is not None and pb.pelvis_weight > 0:
        pel = ca.DM(np.asarray(pb.pelvis_target, dtype=float).T)
        f = f + pb.pelvis_weight * ca.sumsqr(W[0:2, :] - pel) / n
    return f, tracking


def transcribe_walking(problem: WalkingProblem, options: SolverOptions | None = None, *,
                       fixed_parameters: bool = False, label: str | None = None
                       ) -> TranscribedWalking:
    """Build the NLP and the IPOPT solver of ``problem`` (see the module docstring).

    Parameters
    ----------
    problem : WalkingProblem
    options : SolverOptions, optional
        IPOPT settings, progress lines, checkpoint and stall watchdog (default
        ``SolverOptions()``).
    fixed_parameters : bool
        Hold the parameters at each start's values; such solves (the open-loop initialization,
        the synthetic generation) run without the law's MUMPS scaling
        (:mod:`motionid.core.hints`).
    label : str, optional
        What progress lines name (default: the law).
    """
    options = options or SolverOptions()
    t0 = _time.perf_counter()
    ctrl = problem.controller
    layout = Layout(NX, problem.n_nodes, 1, ctrl.n_p, NODE_SCALE, ctrl.scale(), NW - NX)
    fns = interval_functions(problem)
    kinds = interval_kinds(problem, fns, layout.n_states_total)
    m = sum(k.n_rows * k.n_intervals for k in kinds)
    z = ca.MX.sym("z", layout.size)
    lam_f, lam_g = ca.MX.sym("lam_f"), ca.MX.sym("lam_g", m)
    nlp = assemble_blocks(kinds, z, lam_f, lam_g, objective_hessian(problem))
    f, tracking = _objective(problem, layout.scaled_nodes(z))
    functions = {"objective": ca.Function("f", [z], [f]),
                 "gradient": ca.Function("grad_f", [z], [ca.gradient(f, z)]),
                 "constraints": ca.Function("g", [z], [nlp.constraints]),
                 "jacobian": ca.Function("jac_g", [z], [nlp.jacobian]),
                 "hessian": ca.Function("hess_l", [z, lam_f, lam_g], [nlp.hessian]),
                 "tracking": ca.Function("tracking", [z], [tracking])}
    hints = hints_for(ctrl)
    if fixed_parameters:  # the solves with the gains held stay unscaled (the hint's comment)
        hints = replace(hints, mumps_scaling=0)
    solvers = build_solvers(label or ctrl.name, functions, m, options, hints)
    lw, uw = _node_bounds(problem)
    z_lo, z_hi = layout.bounds(lw, uw, problem.lower, problem.upper)
    return TranscribedWalking(
        problem=problem, layout=layout, z_lower=z_lo, z_upper=z_hi,
        n_constraints=m, build_seconds=_time.perf_counter() - t0,
        functions=functions, fns=fns, fixed_parameters=fixed_parameters, options=options,
        **solvers)

