"""What every family's NLP has in common: its IPOPT solvers, one IPOPT run, and how both are
built.

A family's ``transcribe`` builds the CasADi functions of its NLP (objective, constraints and
the assembled sparse Jacobian and Hessian of the Lagrangian) over the
decision vector of a :class:`~motionid.core.layout.Layout`, then calls :func:`build_solvers`;
its transcribed problem subclasses :class:`TranscribedNLP` and adds ``solve(parameters, seed,
states) -> Solution``. The multistart runner (:mod:`motionid.core.multistart`) needs nothing
else.
"""

from __future__ import annotations

import time as _time
from dataclasses import dataclass, replace
from typing import Any

import casadi as ca
import numpy as np

from motionid.core.checkpoint import Checkpoint
from motionid.core.hints import DEFAULT as DEFAULT_HINTS
from motionid.core.hints import SolverHints
from motionid.core.iteration_report import IterationReporter, casadi_name
from motionid.core.layout import Layout
from motionid.core.monitors import Monitors
from motionid.core.solver import SolverOptions, ipopt_nlpsol, with_probe
from motionid.core.status import Status
from motionid.errors import MotionIdError

_MESSAGES = {
    "Solve_Succeeded": "optimal solution found",
    "Solved_To_Acceptable_Level": "acceptable solution found",
    "Maximum_Iterations_Exceeded": "iteration limit reached before convergence",
    "Maximum_WallTime_Exceeded": "wall-time limit reached before convergence",
    "Infeasible_Problem_Detected": "IPOPT detected local infeasibility",
    "Restoration_Failed": "restoration phase failed",
}


def status_message(status: str) -> str:
    """A sentence for IPOPT's return status."""
    return _MESSAGES.get(status, status.replace("_", " ").lower())


@dataclass(frozen=True)
class IpoptRun:
    """One IPOPT run of a transcribed NLP (failure included, never raised).

    Attributes
    ----------
    status : str
        IPOPT's return status, or ``Status.EXCEPTION``.
    success : bool
        Optimal or acceptable point.
    message : str
        :func:`status_message`, or the exception text.
    iterations : int
    seconds : float
        Wall time of the run [s].
    z : ndarray
        Final scaled decision vector (the start where the run raised).
    objective : float
        The NLP's objective at ``z`` as IPOPT saw it (NaN where the run raised).
    """

    status: str
    success: bool
    message: str
    iterations: int
    seconds: float
    z: np.ndarray
    objective: float


@dataclass
class TranscribedNLP:
    """An NLP turned into IPOPT solvers; reusable for many starts.

    ``functions`` holds CasADi functions of the scaled decision vector ``z``: at least
    ``objective`` and ``constraints`` (the stall watchdog evaluates them) and the assembled
    sparse ``jacobian`` and ``hessian``. The solvers' unknowns are ``z``
    followed by ``n_probe`` unknowns that enter nothing (``SolverOptions.skip_unperturbed``).
    """

    problem: Any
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
    random_solver: ca.Function | None = None
    #: what the solvers were built from, for :meth:`with_ipopt`
    nlp: dict | None = None
    nlpsol_options: dict | None = None
    ipopt_options: dict | None = None
    random_ipopt_options: dict | None = None
    #: what progress lines and watchdog notes name (the law, or the solve's purpose)
    label: str = "nlp"

    def _random(self, seed: int) -> bool:
        """Whether start ``seed`` is solved by :attr:`random_solver` (``seed >= 0``: random)."""
        return seed >= 0 and self.random_solver is not None

    def ipopt_of(self, seed: int) -> dict:
        """The IPOPT options that start ``seed`` is solved with."""
        return dict((self.random_ipopt_options if self._random(seed) else self.ipopt_options)
                    or {})

    def with_ipopt(self, seed: int, **changes: Any) -> TranscribedNLP:
        """A copy with one solver, for every start: the IPOPT options start ``seed`` is solved
        with here, with ``changes`` applied (e.g. ``mumps_scaling=8, max_wall_time=600.0``).

        Raises
        ------
        MotionIdError
            If this problem was not built by :func:`build_solvers`.
        """
        if self.nlp is None or self.nlpsol_options is None:
            raise MotionIdError("with_ipopt needs a problem built by a family's transcribe")
        ipopt = {**self.ipopt_of(seed), **changes}
        solver = ipopt_nlpsol(f"{casadi_name(self.label)}_resumed", self.nlp,
                              {**self.nlpsol_options, "ipopt": ipopt})
        return replace(self, solver=solver, random_solver=None, ipopt_options=ipopt,
                       random_ipopt_options=None)

    def prepare(self, timeout: float | None = None, monitors: Monitors | None = None
                ) -> TranscribedNLP:
        """A copy ready for its starts: work shared by all starts of the problem that is
        done once, before they run (default: none). ``timeout`` [s] bounds that work;
        ``monitors`` watch it (their checkpoint excepted)."""
        return self

    def monitored(self, monitors: Monitors) -> TranscribedNLP:
        """This NLP with its iteration callback set to ``monitors`` for the next solves:
        progress lines every ``monitors.progress_every`` seconds and the iterate written to
        ``monitors.checkpoint`` (the stall watchdog's heartbeat is handed to it by the
        forked start). Returns this object."""
        if self.reporter is not None:
            self.reporter.every = (None if monitors.progress_every is None
                                   else float(monitors.progress_every))
            self.reporter.checkpoint = (
                None if monitors.checkpoint is None else
                Checkpoint(monitors.checkpoint, monitors.checkpoint_every, self.problem,
                           self.layout))
        return self

    def uncertainty(self, solution: Any) -> Any:
        """The :class:`~motionid.core.uncertainty.Uncertainty` of ``solution``'s parameters: a
        family computes it with :func:`~motionid.core.uncertainty.parameter_uncertainty` from
        its residuals.

        Raises
        ------
        MotionIdError
            Here, for a family that does not.
        """
        raise MotionIdError(f"{self.label}: no parameter uncertainty for this family yet")

    def laplace_uncertainty(self, z: Any, residuals: np.ndarray, objective_weight: float) -> Any:
        """:func:`~motionid.core.uncertainty.parameter_uncertainty` at the packed optimum ``z``
        (physical units), the law's parameters being the layout's last ``n_p`` unknowns: what
        a family's :meth:`uncertainty` calls with its tracking ``residuals`` and the weight
        ``objective_weight`` of their squares in the objective."""
        from motionid.core.uncertainty import parameter_uncertainty

        lay = self.layout
        return parameter_uncertainty(
            self.functions, np.asarray(z), self.z_lower, self.z_upper,
            lay.n_states_total + np.arange(lay.n_p), lay.parameter_scale,
            tuple(self.problem.controller.parameter_names), residuals=residuals,
            objective_weight=objective_weight)

    def run_ipopt(self, z0: np.ndarray, seed: int, lower: np.ndarray | None = None,
                  upper: np.ndarray | None = None) -> IpoptRun:
        """Run IPOPT once from the scaled ``z0`` within ``[lower, upper]`` (default the NLP's
        bounds); a run that raises is returned with ``Status.EXCEPTION``. A run that ends
        unconverged leaves its iterate in the checkpoint, where one is set."""
        lower = self.z_lower if lower is None else lower
        upper = self.z_upper if upper is None else upper
        z0 = np.clip(np.asarray(z0, dtype=float), lower, upper)
        solver = self.random_solver if self._random(seed) else self.solver
        if self.reporter is not None:
            self.reporter.begin(seed)
        start = _time.perf_counter()
        try:
            out = solver(**with_probe(z0, lower, upper, self.n_probe), lbg=0.0, ubg=0.0)
            stats = solver.stats()
            status = str(stats.get("return_status", "Unknown"))
            success = bool(stats.get("success", False)) or status == "Solved_To_Acceptable_Level"
            iterations = int(stats.get("iter_count", -1))
            message = status_message(status)
            z = np.asarray(out["x"]).ravel()[: self.layout.size]
            g = np.asarray(out["g"]).ravel()
            f = float(out["f"])
        except Exception as exc:  # noqa: BLE001 - a start that fails is recorded, not raised
            status, success, iterations = Status.EXCEPTION, False, 0
            message, z, g, f = f"{type(exc).__name__}: {exc}", z0, None, float("nan")
        seconds = _time.perf_counter() - start
        checkpoint = self.reporter.checkpoint if self.reporter is not None else None
        if checkpoint is not None and not success and g is not None:
            checkpoint.write(z, g, iterations, seed, seconds, status=status)  # to resume from
        return IpoptRun(status, success, message, iterations, seconds, z, f)


def _with_probe(functions: dict[str, ca.Function], n_probe: int, m: int):
    """The NLP and its derivative functions over ``x = [z, probe]``, where the ``n_probe``
    unknowns (0 or 1) enter neither the objective nor the constraints.

    The probe is an unbounded unknown with an empty row and column in the KKT matrix, so an
    unregularized factorization is singular. After three such tests IPOPT takes the Hessian
    for "structurally degenerate" and from then on begins every iteration's factorization from
    a third of the last regularization, instead of an unregularized one that, with a nonconvex
    Hessian, has the wrong inertia and is thrown away (``SolverOptions.skip_unperturbed``).
    The probe's step is always zero.
    """
    x = ca.MX.sym("x", functions["objective"].size1_in(0) + n_probe)
    z = x[: x.numel() - n_probe]
    nlp = {"x": x, "f": functions["objective"](z), "g": functions["constraints"](z)}
    lam_f, lam_g, p = ca.MX.sym("lam_f"), ca.MX.sym("lam_g", m), ca.MX.sym("p", 0)
    jac = ca.horzcat(functions["jacobian"](z), ca.MX(m, n_probe))
    hess = ca.diagcat(functions["hessian"](z, lam_f, lam_g), ca.MX(n_probe, n_probe))
    return x, nlp, {"jac_g": ca.Function("nlp_jac_g", [x, p], [nlp["g"], jac]),
                    "hess_lag": ca.Function("nlp_hess_l", [x, p, lam_f, lam_g], [hess])}


def build_solvers(label: str, functions: dict[str, ca.Function], n_constraints: int,
                  options: SolverOptions, hints: SolverHints = DEFAULT_HINTS, *,
                  episodes: int = 1, objective_unit: str = "") -> dict[str, Any]:
    """The solver fields of a :class:`TranscribedNLP` (``solver``, ``reporter``, ``n_probe``,
    ``random_solver``, ``nlp``, ``nlpsol_options``, ``ipopt_options``,
    ``random_ipopt_options``) for the NLP given by ``functions``.

    Parameters
    ----------
    label : str
        Name of the solver and of its progress lines (the law).
    functions : dict
        CasADi functions of ``z``: ``objective``, ``constraints``, ``jacobian`` and
        ``hessian`` (see :class:`TranscribedNLP`).
    n_constraints : int
        Rows of the constraints.
    options : SolverOptions
        IPOPT settings. The solvers get one iteration callback, silent until a run sets its
        monitors (:meth:`TranscribedNLP.monitored`).
    hints : SolverHints
        The law's solver settings (:func:`~motionid.core.hints.hints_for`): whether its
        Hessian needs regularizing in most iterations (``SolverOptions.probe``), its MUMPS
        scalings of its starts, of its random starts and of starts with several episodes,
        and its MUMPS ordering, each overridden by the ``options`` that set them
        (:meth:`SolverOptions.ipopt`).
    episodes : int
        Episodes of the problem.
    objective_unit : str
        Unit of the objective in the progress lines.
    """
    n_probe = int(options.probe(hints.indefinite_hessian))
    x, nlp, derivatives = _with_probe(functions, n_probe, n_constraints)
    solver_opts: dict[str, Any] = {"print_time": False, "error_on_fail": False,
                                   "jac_g": derivatives["jac_g"]}
    if options.hessian == "exact":
        solver_opts["hess_lag"] = derivatives["hess_lag"]
    # progress lines, checkpoints and the watchdog's heartbeat ride on it, set per run
    reporter = IterationReporter(label, x.numel(), n_constraints, None,
                                 objective_unit=objective_unit)
    solver_opts["iteration_callback"] = reporter
    multi, order = hints.multi_episode_mumps_scaling, hints.mumps_pivot_order
    ipopt = options.ipopt(episodes, hints.mumps_scaling, multi, order)
    name = casadi_name(label)
    solver = ipopt_nlpsol(name, nlp, {**solver_opts, "ipopt": ipopt})
    random_solver, ipopt_random = None, None
    if hints.random_start_mumps_scaling is not None:
        ipopt_random = options.ipopt(episodes, hints.random_start_mumps_scaling, multi, order)
        if ipopt_random != ipopt:
            random_solver = ipopt_nlpsol(f"{name}_random", nlp,
                                         {**solver_opts, "ipopt": ipopt_random})
        else:
            ipopt_random = None
    return {"label": label, "solver": solver, "reporter": reporter, "n_probe": n_probe,
            "random_solver": random_solver, "nlp": nlp, "nlpsol_options": solver_opts,
            "ipopt_options": ipopt, "random_ipopt_options": ipopt_random}
