r"""Backward-Euler direct collocation of the closed loop *gait plant + foot-placement controller*.

Unknowns per node ``k`` (26): the state ``x_k`` (9 coordinates, 9 rates), six open-loop torques
(stored divided by :data:`TORQUE_SCALE`) and the swing leg's two IK reference angles
``(phi_ref, knee_ref)`` (absolute thigh angle and knee [rad]); globally the six controller
parameters divided by their typical magnitudes. Constraints at nodes ``k = 1 .. N-1``:

* dynamics ``f(x_k, (x_k - x_{k-1})/h, tau_k, v_belt,k) = 0`` (18 rows; dynamic rows divided by
  :data:`FORCE_SCALE`), where at a swing node the swing hip and knee torques are the PD law
  ``Kp (ref - theta) + Kd ((ref_k - ref_{k-1})/h - theta')`` (their open-loop torques are fixed
  at zero) and elsewhere all six torques are open-loop;
* at a swing node, the inverse kinematics of the swing leg as equations (2 rows, [m] times
  :data:`IK_SCALE`): the leg's forward kinematics at ``(phi_ref, knee_ref)`` equals the swing
  target relative to the hip; the target comes from the swing path between the swing ankle's
  position at the swing's first node and the landing point
  ``x_fp = (P1 x_p + P2 x_p'/omega0) exp(omega0 (T - t))``, all in stance-ankle coordinates;
* at the other nodes (and node 0) the reference angles equal the actual ones of the next leg to
  swing (2 rows), so the reference rate at a swing's first node is the leg's actual rate.

Objective: mean over nodes of the summed squared error of the seven tracked angles [rad^2],
plus ``effort`` times the mean summed squared open-loop torque over ``TORQUE_SCALE``, plus
optionally ``smoothness`` times the mean summed squared accelerations and a pelvis tracking
term (see :class:`WalkingProblem`).

The NLP is written as CasADi MX over mapped SX functions of one interval (one per constraint
type), so the exact sparse Jacobian and Hessian come from CasADi's AD; IPOPT with MUMPS solves it.
"""

from __future__ import annotations

import time as _time
from dataclasses import dataclass, field
from functools import cached_property

import casadi as ca
import numpy as np

from motionid.controllers.footplacement import (
    FootPlacementController,
    ik_residual,
    inverse_kinematics,
    pelvis_relative_state,
)
from motionid.errors import MotionIdError
from motionid.plants.gait import NQ, GaitPlant
from motionid.solver import ipopt_nlpsol, with_probe
from motionid.transcription.iteration_report import IterationReporter
from motionid.walking.schedule import NodeSchedule

NX = 2 * NQ
NTAU = 6
NW = NX + NTAU + 2
TORQUE_SCALE = 100.0  # [N m]
FORCE_SCALE = 100.0  # [N, N m]
IK_SCALE = 10.0  # [1/m]
#: Default weight of the squared accelerations in the synthetic generator (without it the
#: generated walk chattered from node to node: 40 % of the accelerations changed sign every
#: node, ankle rates up to 30 rad/s).
DEFAULT_SMOOTHNESS = 1e-6
ANGLE_ROWS = tuple(range(2, NQ))  # trunk, right hip/knee/ankle, left hip/knee/ankle
LEG_JOINTS = {"right": (3, 4), "left": (6, 7)}  # hip, knee coordinate indices
ANKLE_COLUMN = {"right": 2, "left": 4}  # landmark columns
OTHER = {"right": "left", "left": "right"}


@dataclass(frozen=True)
class WalkingProblem:
    """Everything one walking NLP needs.

    Attributes
    ----------
    plant : GaitPlant
    controller : FootPlacementController
    y_target : float
        Swing-ankle height relative to the stance ankle at touch-down [m].
    schedule : NodeSchedule
        Node times and swing phases (from gait events).
    belt_velocity : ndarray, shape (N,)
        Belt surface velocity at the nodes [m/s] (negative when walking forward).
    measured : ndarray, shape (N, 7)
        Tracked angles at the nodes [rad].
    lower, upper : ndarray, shape (6,)
        Bounds of the controller parameters (SI units).
    effort : float
        Weight of the open-loop torque term.
    smoothness : float
        Weight of the mean summed squared accelerations of the nine coordinates
        [(rad/s^2)^2, (m/s^2)^2], from the differences of the rates: it keeps the solution free
        of node-to-node chatter.
    pelvis_target : ndarray, shape (N, 2), optional
        Pelvis ``x, y`` [m] to track with weight ``pelvis_weight`` (used by the synthetic
        generator, where nothing else holds the walker on the belt at a realistic height).
    """

    plant: GaitPlant
    controller: FootPlacementController
    y_target: float
    schedule: NodeSchedule
    belt_velocity: np.ndarray
    measured: np.ndarray
    lower: np.ndarray
    upper: np.ndarray
    effort: float = 1e-4
    meta: dict = field(default_factory=dict)
    smoothness: float = 0.0
    pelvis_target: np.ndarray | None = None
    pelvis_weight: float = 0.0

    @property
    def time(self) -> np.ndarray:
        """Node times [s]."""
        return self.schedule.time

    @property
    def n_nodes(self) -> int:
        """Number of nodes N."""
        return int(self.schedule.time.size)

    @property
    def h(self) -> float:
        """Node spacing [s]."""
        return float(np.mean(np.diff(self.schedule.time)))


@dataclass(frozen=True)
class WalkingSolution:
    """One IPOPT run: status, numbers and trajectories by name (see :class:`motionid.solution.Solution`)."""

    status: str
    success: bool
    message: str
    iterations: int
    seconds: float
    objective: float
    tracking: float
    parameters: dict[str, float]
    initial_parameters: dict[str, float]
    time: np.ndarray = field(repr=False)
    states: np.ndarray = field(repr=False)  # (N, 18)
    torques: np.ndarray = field(repr=False)  # (N, 6) applied torques [N m], PD included
    references: np.ndarray = field(repr=False)  # (N, 2)
    seed: int = 0

    def summary(self) -> dict:
        """JSON-ready record of the start (no trajectories)."""
        def f(v: float) -> float | None:
            return float(v) if np.isfinite(v) else None

        return {"seed": self.seed, "status": self.status, "success": self.success,
                "message": self.message, "objective": f(self.objective), "tracking": f(self.tracking),
                "iterations": self.iterations, "seconds": round(self.seconds, 3),
                "parameters": self.parameters, "initial_parameters": self.initial_parameters}


def _interval_functions(problem: WalkingProblem) -> dict[str, ca.Function]:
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


class TranscribedWalking:
    """The NLP of a :class:`WalkingProblem`, built once and solved from many starts."""

    def __init__(self, problem: WalkingProblem) -> None:
        t0 = _time.perf_counter()
        self.problem = problem
        sch = problem.schedule
        n = problem.n_nodes
        if problem.measured.shape != (n, len(ANGLE_ROWS)):
            raise MotionIdError(f"measured angles must have shape ({n}, 7), got {problem.measured.shape}")
        fns = _interval_functions(problem)
        W = ca.MX.sym("W", NW, n)
        P = ca.MX.sym("P", 6)
        U = ca.DM(np.asarray(problem.belt_velocity, dtype=float).reshape(1, n))
        rows = []
        self._pd_calls = []
        ks = np.arange(1, n)
        for leg, code in (("right", 1), ("left", 2)):
            # open nodes whose tied leg is this one
            idx = ks[(sch.kind[ks] == 0) & (sch.tied_leg[ks] == code - 1)]
            if idx.size:
                f = fns[f"open_{leg}"].map(int(idx.size))
                rows.append(f(W[0:NX, (idx - 1).tolist()], W[:, idx.tolist()], U[:, idx.tolist()]))
            idx = ks[sch.kind[ks] == code]
            if idx.size:
                f = fns[f"swing_{leg}"].map(int(idx.size))
                k0 = sch.swing_start[idx]
                rows.append(f(W[0:NX, (idx - 1).tolist()], W[:, idx.tolist()], W[:, (idx - 1).tolist()],
                              W[:, k0.tolist()], ca.repmat(P, 1, int(idx.size)), U[:, idx.tolist()],
                              ca.DM(sch.swing_time[idx]).T, ca.DM(sch.swing_duration[idx]).T))
        leg0 = "right" if sch.tied_leg[0] == 0 else "left"
        rows.append(fns[f"tie_{leg0}"](W[:, 0]))
        g = ca.veccat(*rows)
        meas = ca.DM(problem.measured.T)
        err = W[list(ANGLE_ROWS), :] - meas
        tracking = ca.sumsqr(err) / n
        effort = ca.sumsqr(W[NX:NX + NTAU, :]) / n
        f = tracking + problem.effort * effort
        if problem.smoothness > 0:
            acc = (W[NQ:NX, 1:] - W[NQ:NX, :-1]) / problem.h
            f = f + problem.smoothness * ca.sumsqr(acc) / n
        if problem.pelvis_target is not None and problem.pelvis_weight > 0:
            pel = ca.DM(np.asarray(problem.pelvis_target, dtype=float).T)
            f = f + problem.pelvis_weight * ca.sumsqr(W[0:2, :] - pel) / n
        self._fns = fns
        self._nlp = {"x": ca.veccat(ca.vec(W), P), "f": f, "g": g}
        self._tracking_fn = ca.Function("tracking", [W], [tracking])
        self.n_constraints = int(g.numel())
        self.n_unknowns = NW * n + 6
        self.build_seconds = _time.perf_counter() - t0

    @cached_property
    def _bounds(self) -> tuple[np.ndarray, np.ndarray]:
        pb = self.problem
        sch = pb.schedule
        n = pb.n_nodes
        lw = np.full((NW, n), -np.inf)
        uw = np.full((NW, n), np.inf)
        lw[0, :], uw[0, :] = -50.0, 50.0  # pelvis x [m]
        lw[1, :], uw[1, :] = 0.5, 1.2  # pelvis y [m]
        lw[2:NQ, :], uw[2:NQ, :] = -np.pi, np.pi
        lw[NQ:NX, :], uw[NQ:NX, :] = -30.0, 30.0
        lw[NX:NX + NTAU, :], uw[NX:NX + NTAU, :] = -5.0, 5.0  # 500 N m
        lw[NX + NTAU, :], uw[NX + NTAU, :] = -np.pi, np.pi
        lw[NX + NTAU + 1, :], uw[NX + NTAU + 1, :] = -np.pi, 0.05
        lw[NX:NX + NTAU, 0] = uw[NX:NX + NTAU, 0] = 0.0  # node 0 has no dynamics
        for code, leg in ((1, "right"), (2, "left")):
            hip = LEG_JOINTS[leg][0] - 3
            k = sch.kind == code
            for j in (hip, hip + 1):
                lw[NX + j, k] = uw[NX + j, k] = 0.0  # PD drives these joints
        scale = np.asarray(pb.controller.scale(), dtype=float)
        lower = np.r_[lw.T.ravel(), pb.lower / scale]
        upper = np.r_[uw.T.ravel(), pb.upper / scale]
        return lower, upper

    def solver(self, options: dict, progress_every: float | None = None, probe: bool = False
               ) -> tuple[ca.Function, IterationReporter | None]:
        """The IPOPT solver (built on first use per option set) and, with ``progress_every``
        [s], the :class:`IterationReporter` that prints its progress lines to stderr.

        With ``probe`` the unknowns end with one that enters nothing, so that IPOPT starts
        every iteration's factorization from the last regularization
        (:class:`~motionid.solver.SolverOptions` ``skip_unperturbed``).
        """
        key = repr((sorted(options.items()), progress_every, bool(probe)))
        cache = self.__dict__.setdefault("_solvers", {})
        if key not in cache:
            nlp = dict(self._nlp)
            if probe:
                nlp["x"] = ca.vertcat(nlp["x"], ca.MX.sym("probe"))
            opts = {"ipopt": options, "print_time": False}
            reporter = None
            if progress_every is not None:
                reporter = IterationReporter("walking", nlp["x"].numel(), nlp["g"].numel(),
                                             progress_every)
                opts["iteration_callback"] = reporter
            cache[key] = ipopt_nlpsol("walking", nlp, opts), reporter
        return cache[key]

    def pack(self, states: np.ndarray, torques: np.ndarray | None, refs: np.ndarray | None,
             parameters: np.ndarray) -> np.ndarray:
        """Decision vector from trajectories (N x 18, N x 6 [N m], N x 2) and parameters (SI)."""
        n = self.problem.n_nodes
        w = np.zeros((n, NW))
        w[:, 0:NX] = states
        if torques is not None:
            w[:, NX:NX + NTAU] = torques / TORQUE_SCALE
        if refs is None:
            refs = self.tied_references(states)
        w[:, NX + NTAU:] = refs
        return np.r_[w.ravel(), np.asarray(parameters, dtype=float) / self.problem.controller.scale()]

    def tied_references(self, states: np.ndarray) -> np.ndarray:
        """Reference angles equal to each node's tied/swinging leg's actual ones (N x 2)."""
        sch = self.problem.schedule
        out = np.zeros((states.shape[0], 2))
        for k in range(states.shape[0]):
            leg = ("right", "left")[sch.kind[k] - 1] if sch.kind[k] else ("right", "left")[sch.tied_leg[k]]
            hip, knee = LEG_JOINTS[leg]
            out[k] = states[k, 2] + states[k, hip], states[k, knee]
        return out

    def ik_references(self, states: np.ndarray, parameters: np.ndarray) -> np.ndarray:
        """Reference angles (N x 2) consistent with ``states`` and the controller ``parameters``
        (SI): tied ones at nodes without a controlled swing, the closed-form IK of the swing target
        at swing nodes (the target pulled into reach when it is not)."""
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
            ax, ay = np.asarray(self._fns[f"target_{leg}"](
                w[k], w[sch.swing_start[k]], ps, sch.swing_time[k], sch.swing_duration[k])).ravel()
            d = np.hypot(ax, ay)
            if d > reach:
                ax, ay = ax * reach / d, ay * reach / d
            out[k] = inverse_kinematics(ax, ay, ctrl.thigh, ctrl.shank)
        return out

    def unpack(self, z: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """States (N x 18), applied torques (N x 6, PD included) [N m], refs (N x 2), parameters."""
        pb = self.problem
        n = pb.n_nodes
        w = np.asarray(z[:NW * n], dtype=float).reshape(n, NW)
        p_scaled = np.asarray(z[NW * n:], dtype=float)
        tau = w[:, NX:NX + NTAU] * TORQUE_SCALE
        sch = pb.schedule
        for code, leg in ((1, "right"), (2, "left")):
            j = LEG_JOINTS[leg][0] - 3
            for k in np.flatnonzero(sch.kind == code):
                tau[k, j:j + 2] = np.asarray(self._fns[f"pd_{leg}"](w[k], w[k - 1], p_scaled)).ravel()
        return w[:, 0:NX], tau, w[:, NX + NTAU:], p_scaled * pb.controller.scale()

    def solve(self, z0: np.ndarray, options: dict, seed: int = 0, fix_parameters: bool = False,
              progress_every: float | None = None, probe: bool = False) -> WalkingSolution:
        """Run IPOPT from ``z0``; failures are returned with IPOPT's status, never raised.

        With ``fix_parameters`` the controller parameters stay at their values in ``z0``;
        ``progress_every`` [s] prints progress lines during the solve (``None``: silent);
        ``probe`` skips IPOPT's unregularized factorizations (see :meth:`solver`).
        """
        pb = self.problem
        names = pb.controller.parameter_names
        n = pb.n_nodes
        p0 = dict(zip(names, (z0[NW * n:] * pb.controller.scale()).tolist(), strict=True))
        lower, upper = (b.copy() for b in self._bounds)
        if fix_parameters:
            lower[NW * n:] = upper[NW * n:] = z0[NW * n:]
        z0 = np.clip(z0, lower, upper)
        solver, reporter = self.solver(options, progress_every, probe)  # bad options raise
        t0 = _time.perf_counter()
        try:
            if reporter is not None:
                reporter.begin(seed)
            res = solver(**with_probe(z0, lower, upper, int(bool(probe))), lbg=0.0, ubg=0.0)
            stats = solver.stats()
        except Exception as exc:  # noqa: BLE001 - a failed start is recorded, never raised
            return WalkingSolution("Exception", False, str(exc), 0, _time.perf_counter() - t0,
                                   float("nan"), float("nan"), {k: float("nan") for k in names}, p0,
                                   pb.time, np.full((n, NX), np.nan), np.full((n, NTAU), np.nan),
                                   np.full((n, 2), np.nan), seed)
        seconds = _time.perf_counter() - t0
        z = np.asarray(res["x"]).ravel()[: self.n_unknowns]
        states, tau, refs, p = self.unpack(z)
        status = stats.get("return_status", "unknown")
        success = bool(stats.get("success", False))
        tracking = float(self._tracking_fn(z[:NW * n].reshape(n, NW).T))
        return WalkingSolution(status, success, "", int(stats.get("iter_count", 0)), seconds,
                               float(res["f"]), tracking,
                               dict(zip(names, p.tolist(), strict=True)), p0, pb.time,
                               states, tau, refs, seed)
