"""IPOPT and MUMPS options as a small validated object (what watches a run is
:class:`motionid.core.monitors.Monitors`)."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import casadi as ca
import numpy as np

from motionid.errors import MotionIdError

#: IPOPT settings of a start near an optimum (``SolverOptions.warm_start``).
WARM_START = {"mu_init": 1e-5, "bound_push": 1e-8, "bound_frac": 1e-8}

#: MUMPS settings of a problem with several episodes (unless overridden): the episodes share
#: their initial state, so while the law is unstable the KKT matrix spans many orders of
#: magnitude and, unscaled, MUMPS delays pivots for minutes per factorization; scaling and
#: accepting small pivots avoids that (BENCHMARKS.md, "Practical stability evaluation").
MULTI_EPISODE = {"mumps_scaling": 77, "mumps_pivtol": 1e-10}

#: The values IPOPT accepts for ``mumps_scaling`` (MUMPS ICNTL(8)).
MUMPS_SCALINGS = frozenset({-2, -1, 0, 1, 2, 3, 4, 5, 6, 7, 8, 77})
#: MUMPS's orderings: 0 AMD, 2 AMF, 3 SCOTCH, 4 PORD, 5 METIS, 6 QAMD, 7 automatic.
MUMPS_PIVOT_ORDERS = frozenset({0, 2, 3, 4, 5, 6, 7})  # 1 would be an ordering given by us
#: MUMPS's orderings by name: QAMD, the default, and the automatic choice (METIS on these
#: problems), the impedance law's (BENCHMARKS.md, "Growth with data length").
QAMD, AUTOMATIC_ORDER = 6, 7


def stall_scaling(scaling: int) -> int:
    """The MUMPS scaling to resume a stalled start with: 8 (row and column scaling, which the
    NNTD and LSCTD solves on the bundled recording never stalled with), or 77 (MUMPS's
    automatic choice) for a start that stalled with 8."""
    return 77 if scaling == 8 else 8


def ipopt_nlpsol(name: str, nlp: dict, options: dict) -> ca.Function:
    """``casadi.nlpsol(name, "ipopt", nlp, options)``, where IPOPT's refusal of an option (a
    name it does not know, a value of the wrong type) is a :class:`MotionIdError` that names
    the IPOPT options given, instead of CasADi's ``RuntimeError``."""
    try:
        return ca.nlpsol(name, "ipopt", nlp, options)
    except RuntimeError as exc:
        text = str(exc)
        if "IpoptInterface::finalize" not in text:
            raise
        reason = text.strip().splitlines()[-1].split(": ", 1)[-1].strip()
        given = {k: v for k, v in options.get("ipopt", {}).items() if k != "sb"}
        raise MotionIdError(f"IPOPT rejected the solver options ({reason}); the IPOPT options "
                            f"were {given}") from None


def check_ipopt_options(options: SolverOptions) -> None:
    """Let IPOPT refuse ``options`` now (an unknown name, a value of the wrong type), on a
    one-unknown problem (milliseconds), instead of in every start of a long run.

    Raises
    ------
    MotionIdError
        Naming the option IPOPT refused (see :func:`ipopt_nlpsol`).
    """
    x = ca.MX.sym("x")
    ipopt_nlpsol("check_options", {"x": x, "f": x**2},
                 {"ipopt": options.ipopt(), "print_time": False})


def with_probe(x0: np.ndarray, lower: np.ndarray, upper: np.ndarray, n_probe: int
               ) -> dict[str, np.ndarray]:
    """``x0``, ``lbx`` and ``ubx`` of a solver whose unknowns end with ``n_probe`` probes
    (``SolverOptions.probe``): each starts at 0 and is unbounded."""
    free = np.full(int(n_probe), np.inf)
    return {"x0": np.r_[x0, np.zeros(free.size)], "lbx": np.r_[lower, -free],
            "ubx": np.r_[upper, free]}


def is_positive_number(v: Any) -> bool:
    """A positive int or float; ``True`` is not a number of seconds or iterations."""
    return isinstance(v, int | float) and not isinstance(v, bool) and v > 0


@dataclass(frozen=True)
class SolverOptions:
    """Options passed to IPOPT (bundled with CasADi).

    Parameters
    ----------
    tol : float
        IPOPT's convergence tolerance (``tol``).
    acceptable_tol : float
        Tolerance of an "acceptable" point.
    max_iter : int
        Iteration limit.
    max_wall_time : float
        Wall-time limit of one solve [s].
    hessian : {"exact", "limited-memory"}
        Exact Hessian of the Lagrangian (CasADi AD) or L-BFGS.
    linear_solver : str
        IPOPT linear solver (``"mumps"`` ships with CasADi).
    print_level : int
        IPOPT verbosity 0-12.
    warm_start : bool
        The start is already near an optimum (e.g. a network embedding a nested law's optimum,
        with its states): IPOPT begins with the barrier parameter at 1e-5 instead of 0.1 and
        moves the start only 1e-8 into its bounds (``mu_init``, ``bound_push``,
        ``bound_frac``). Off by default: fewer iterations, but worse local optima where
        measured (BENCHMARKS.md, "NN identification: motionid vs opty").
    mumps_scaling : int, optional
        MUMPS's scaling of the KKT matrix (IPOPT's ``mumps_scaling``). ``None`` (default)
        chooses by the problem: with one episode the law's
        (:class:`~motionid.core.hints.SolverHints`: 0, off, for most laws, whose unknowns and
        rows are already scaled to order one; 8 for LSCTD's random starts); with several
        episodes ``MULTI_EPISODE``'s, or the law's (8 for the networks). Set, it applies to
        every start.
    skip_unperturbed : bool, optional
        Start every iteration's factorization from the last Hessian regularization instead of
        an unregularized one. ``None`` (default) leaves it to the law
        (:attr:`~motionid.core.hints.SolverHints.indefinite_hessian`: on for the networks and
        LSCTD). With a Hessian that is indefinite in most iterations IPOPT's first,
        unregularized factorization is always thrown away; no IPOPT option skips it, so the
        NLP gets one unbounded unknown that enters nothing, which IPOPT takes for a
        structurally singular Hessian (:func:`motionid.core.transcribed.build_solvers`).
        docs/notes/benchmarks-chronicle.md, "One factorization fewer per iteration".
    mumps_pivot_order : int, optional
        MUMPS's fill-reducing ordering of the KKT matrix (IPOPT's ``mumps_pivot_order``, 0-7).
        ``None`` (default) takes the law's
        (:attr:`~motionid.core.hints.SolverHints.mumps_pivot_order`): 6, QAMD, whose analysis
        of the banded KKT matrices takes a tenth of the automatic choice's and whose standing
        and walking solves are faster; 7, the automatic choice, for the impedance law, where
        QAMD stalled the generation in MUMPS (BENCHMARKS.md, "Growth with data length"). Set,
        it applies to every solve.
    extra : dict
        Any other IPOPT option by its IPOPT name (applied last, so it overrides the above).
    """

    tol: float = 1e-8
    acceptable_tol: float = 1e-6
    max_iter: int = 1000
    max_wall_time: float = 3600.0
    hessian: str = "exact"
    linear_solver: str = "mumps"
    print_level: int = 0
    warm_start: bool = False
    mumps_scaling: int | None = None
    skip_unperturbed: bool | None = None
    mumps_pivot_order: int | None = None
    extra: dict[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if self.hessian not in {"exact", "limited-memory"}:
            raise MotionIdError(
                f"solver option hessian must be 'exact' or 'limited-memory', got {self.hessian!r}"
            )
        for name in ("tol", "acceptable_tol", "max_wall_time"):
            if not is_positive_number(getattr(self, name)):
                raise MotionIdError(f"solver option {name} must be positive, got {getattr(self, name)!r}")
        if not isinstance(self.warm_start, bool):
            raise MotionIdError(f"solver option warm_start must be True or False, got {self.warm_start!r}")
        if self.skip_unperturbed is not None and not isinstance(self.skip_unperturbed, bool):
            raise MotionIdError(f"solver option skip_unperturbed must be True, False or None, "
                                f"got {self.skip_unperturbed!r}")
        if self.mumps_scaling is not None and self.mumps_scaling not in MUMPS_SCALINGS:
            raise MotionIdError(
                f"solver option mumps_scaling must be one of {sorted(MUMPS_SCALINGS)} or None, "
                f"got {self.mumps_scaling!r}"
            )
        if self.mumps_pivot_order is not None and (
                self.mumps_pivot_order not in MUMPS_PIVOT_ORDERS
                or isinstance(self.mumps_pivot_order, bool)):
            raise MotionIdError(f"solver option mumps_pivot_order must be one of "
                                f"{sorted(MUMPS_PIVOT_ORDERS)}, got {self.mumps_pivot_order!r}")
        if not (is_positive_number(self.max_iter) and isinstance(self.max_iter, int)):
            raise MotionIdError(f"solver option max_iter must be a positive integer, got {self.max_iter!r}")

    def ipopt(self, episodes: int = 1, law_scaling: int = 0,
              multi_episode_scaling: int | None = None,
              pivot_order: int = QAMD) -> dict[str, Any]:
        """The ``ipopt.*`` dictionary for ``casadi.nlpsol``.

        Parameters
        ----------
        episodes : int
            Episodes of the problem; above 1 the ``MULTI_EPISODE`` MUMPS settings apply.
        law_scaling : int
            MUMPS scaling of a one-episode problem unless ``mumps_scaling`` is set: the law's
            (:attr:`~motionid.core.hints.SolverHints.mumps_scaling`).
        multi_episode_scaling : int, optional
            MUMPS scaling of a problem with several episodes in place of ``MULTI_EPISODE``'s,
            unless ``mumps_scaling`` is set: the law's
            (:attr:`~motionid.core.hints.SolverHints.multi_episode_mumps_scaling`).
        pivot_order : int
            MUMPS ordering unless ``mumps_pivot_order`` is set: the law's.
        """
        opts = {
            "tol": self.tol,
            "acceptable_tol": self.acceptable_tol,
            "max_iter": self.max_iter,
            "max_wall_time": float(self.max_wall_time),
            "hessian_approximation": self.hessian,
            "linear_solver": self.linear_solver,
            "print_level": self.print_level,
            "sb": "yes",
            "mumps_scaling": law_scaling,
            "mumps_pivot_order": (pivot_order if self.mumps_pivot_order is None
                                  else self.mumps_pivot_order),
        }
        if episodes > 1:
            opts.update(MULTI_EPISODE)
            if multi_episode_scaling is not None:
                opts["mumps_scaling"] = multi_episode_scaling
        if self.mumps_scaling is not None:
            opts["mumps_scaling"] = self.mumps_scaling
        if self.warm_start:
            opts.update(WARM_START)
        opts.update(self.extra)
        return opts

    def probe(self, indefinite_hessian: bool) -> bool:
        """Whether the NLP gets the unknown that makes IPOPT skip the unregularized
        factorizations (``skip_unperturbed``; ``None`` follows ``indefinite_hessian``, the
        law's). Only with the exact Hessian: L-BFGS's is positive definite."""
        skip = indefinite_hessian if self.skip_unperturbed is None else self.skip_unperturbed
        return bool(skip) and self.hessian == "exact"

    @classmethod
    def from_mapping(cls, data: dict | None) -> SolverOptions:
        """Build from a mapping; unknown keys go to ``extra`` as raw IPOPT options."""
        data = dict(data or {})
        known = {k: data.pop(k) for k in list(data) if k in cls.__dataclass_fields__}
        extra = {**known.pop("extra", {}), **data}
        return cls(**known, extra=extra)
