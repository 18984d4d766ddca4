"""The contract every feedback controller fills in.

Adding a controller is one new small module with a subclass of :class:`Controller`.

Rules for implementers
----------------------
1. ``parameter_names`` lists the unknowns P in a fixed order; ``parameter_units`` gives their
   units (``"N m/rad"``, ``"N m s/rad"``, ``"rad"`` ...). Results and files use these names.
2. :meth:`default_bounds` returns ``(lower, upper)`` arrays in SI units. They must be finite:
   random starts are drawn between them (:meth:`random_parameters`, uniform unless a law
   overrides it).
3. :meth:`scale` returns a typical magnitude per parameter (positive). The NLP optimizes
   ``P / scale`` so that all unknowns are of order one.
4. :meth:`torque` maps the plant state ``x`` (CasADi symbol, ``[q, q']``), parameters ``p``
   (CasADi symbol or numbers, length ``n_p``) and a ``delayed`` callable to joint torques [N m]
   as a CasADi expression. ``delayed(d)`` is the state at ``t - d`` (``d`` [s], a number or an
   expression of ``p``; see :class:`~motionid.controllers.delay.DelayLine`). It must be smooth
   in ``x`` and ``p``: IPOPT uses exact Hessians (C^1 with piecewise-continuous second
   derivatives is tolerated, as for interpolated delays). A law with delays also overrides
   :meth:`max_delay`, the longest ``d`` it can ask for with parameters up to ``upper`` [s].
5. Sign convention: a positive torque acts in the positive (counter-clockwise) direction of the
   joint. Errors are ``e = ref - theta`` and velocity errors ``-theta'``; stabilizing gains are
   positive.
6. :meth:`evaluate` evaluates the law with NumPy values (for simulation and plots); the default
   implementation compiles :meth:`torque` once, so subclasses rarely override it.
7. :meth:`summary` returns physically meaningful quantities (gains, references, delays) by name.
8. Controllers are immutable and cheap to pickle; ``to_dict``/``controller_from_dict`` rebuild
   them in worker processes.
9. The constructor validates its configuration and raises :class:`MotionIdError` naming the
   setting and its value.
10. :meth:`penalty` (optional) is a smooth regularization of ``p`` added to the objective
   (deg^2 units, like the tracking error), e.g. the smoothness of a lookup table.
11. :meth:`random_parameters` (optional) draws a random start within the bounds. The default
   is uniform; a law whose uniform draws are not a sensible law overrides it (the lookup
   table draws smooth maps, not independent grid values).
12. :meth:`parameters_from` reads a result of the same law saved with another configuration:
   unchanged where the configurations agree; a law overrides it where a setting only
   reparameterizes the law (the networks convert their weights between hidden scales).

What the solver does with a law's NLP (regularization, MUMPS scaling, whether its random starts
converge) is measured per law and kept next to the solver (:mod:`motionid.core.hints`); how a
start at a simpler law's optimum begins is the nesting's (:mod:`motionid.standing.nesting`);
how an old saved configuration is read is the reader's (:mod:`motionid.controllers.saved`).
"""

from __future__ import annotations

import json
from abc import ABC, abstractmethod
from collections.abc import Callable
from functools import cached_property
from typing import Any

import casadi as ca
import numpy as np

from motionid.controllers.delay import DelayLine
from motionid.errors import MotionIdError


class Law(ABC):
    """What every identified law has, whatever it drives (rules 1-3, 7-9, 11-16): named
    parameters with units, bounds, scales, random starts, and a configuration to rebuild it.
    A state-feedback law of a plant is a :class:`Controller`; the walking family's
    foot-placement law (:class:`~motionid.controllers.footplacement.FootPlacementController`)
    is a law of its own shape.

    Rules 1-3 and 7-9, 11 and 12 of the module docstring are its contract."""

    name: str = "law"

    @property
    @abstractmethod
    def parameter_names(self) -> tuple[str, ...]:
        """Names of the unknowns (rule 1)."""

    @property
    @abstractmethod
    def parameter_units(self) -> tuple[str, ...]:
        """Units of the unknowns (rule 1)."""

    @property
    def n_p(self) -> int:
        """Number of unknown parameters."""
        return len(self.parameter_names)

    @abstractmethod
    def default_bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """Lower and upper bounds in SI units (rule 2)."""

    def scale(self) -> np.ndarray:
        """Typical magnitude of each parameter (rule 3); default: the larger bound magnitude."""
        lo, hi = self.default_bounds()
        s = np.maximum(np.abs(lo), np.abs(hi))
        return np.where(s > 0, s, 1.0)

    def perturbation_scale(self) -> np.ndarray:
        """Unit of each parameter for random starts drawn around a given law (e.g. a
        pre-trained one, :mod:`motionid.standing.pretrain`); default :meth:`scale`."""
        return self.scale()

    def random_parameters(self, rng: np.random.Generator, lower: np.ndarray,
                          upper: np.ndarray) -> np.ndarray:
        """A random start within ``[lower, upper]`` (SI units, rule 11): uniform by default.

        Parameters
        ----------
        rng : numpy.random.Generator
            Source of the draw (the caller seeds it per start).
        lower, upper : ndarray
            The problem's bounds, shape ``(n_p,)``.
        """
        return rng.uniform(lower, upper)

    def check_parameters(self, p: Any) -> np.ndarray:
        """Return ``p`` as a float array, from an array or a ``{name: value}`` mapping."""
        if isinstance(p, dict):
            missing = [n for n in self.parameter_names if n not in p]
            extra = [k for k in p if k not in self.parameter_names]
            if missing or extra:
                raise MotionIdError(
                    f"{self.name} parameters: missing {missing}, unknown {extra}"
                )
            p = [p[n] for n in self.parameter_names]
        arr = np.asarray(p, dtype=float).ravel()
        if arr.shape != (self.n_p,):
            raise MotionIdError(
                f"{self.name} expects {self.n_p} parameters {self.parameter_names}, got {arr.size}"
            )
        if not np.all(np.isfinite(arr)):
            bad = {n: v for n, v in zip(self.parameter_names, arr, strict=True) if not np.isfinite(v)}
            raise MotionIdError(f"{self.name} parameters must be finite, got {bad}")
        return arr

    def as_dict(self, p: Any) -> dict[str, float]:
        """``{name: value}`` for a parameter vector."""
        return dict(zip(self.parameter_names, map(float, self.check_parameters(p)), strict=True))

    def config_differences(self, other: Law) -> set[str]:
        """Settings of :meth:`to_dict` whose values differ between this law and ``other``."""
        mine, theirs = (json.loads(json.dumps(c.to_dict())) for c in (self, other))
        return {k for k in mine.keys() | theirs.keys() if mine.get(k) != theirs.get(k)}

    def parameters_from(self, saved: Law, parameters: Any) -> np.ndarray | None:
        """This law's parameters for ``parameters`` of the same law configured as ``saved``
        (rule 12): unchanged where the configurations agree, else None."""
        return None if self.config_differences(saved) else self.check_parameters(parameters)

    def summary(self, p: Any) -> dict[str, float]:
        """Physically meaningful quantities (rule 7); default: the parameters by name."""
        return self.as_dict(p)

    @abstractmethod
    def to_dict(self) -> dict:
        """Configuration from which the controller can be rebuilt (rule 8)."""


class Controller(Law):
    """Abstract state-feedback controller of a plant; see the module docstring for the
    contract (rules 4-6 and 10 are this class's)."""

    name: str = "controller"
    #: state and torque sizes of the plant the law fits; every law sets its own
    n_x: int
    n_tau: int

    @abstractmethod
    def torque(self, x: Any, p: Any, delayed: Callable[[Any], Any] | None = None) -> Any:
        """Joint torques [N m] as a CasADi expression (rule 4)."""

    def max_delay(self, upper: np.ndarray) -> float:
        """Longest feedback delay [s] the law can request with parameters up to ``upper``."""
        return 0.0

    def penalty(self, p: Any) -> Any:
        """Regularization of the parameters added to the objective [deg^2] (rule 10)."""
        return 0.0

    @cached_property
    def _compiled(self) -> ca.Function:
        x = ca.SX.sym("x", self.n_x)
        p = ca.SX.sym("p", self.n_p)
        steady = DelayLine([x], 1.0)
        return ca.Function(f"{self.name}_torque", [x, p], [self.torque(x, p, steady)])

    def history_function(self, step: float, n_lags: int, p: Any) -> ca.Function:
        """``tau = f(X)`` for fixed numeric parameters ``p``, where column ``j`` of ``X``
        (``n_x x (n_lags + 1)``) is the state ``j * step`` seconds ago (for simulation)."""
        pv = self.check_parameters(p)
        hist = ca.SX.sym("X", self.n_x, n_lags + 1)
        line = DelayLine([hist[:, j] for j in range(n_lags + 1)], step)
        tau = self.torque(hist[:, 0], ca.DM(pv), line)
        return ca.Function(f"{self.name}_history_torque", [hist], [tau])

    def evaluate(self, x: np.ndarray, p: np.ndarray) -> np.ndarray:
        """Torques [N m] for states ``x`` (shape ``(n_x,)`` or ``(n, n_x)``), parameters ``p``.

        Delayed states are taken equal to the present one (a state held steady), which is what
        equilibria and gain maps need; :mod:`motionid.standing.simulate` feeds real histories."""
        x = np.asarray(x, dtype=float)
        p = self.check_parameters(p)
        if x.ndim == 1:
            return np.asarray(self._compiled(x, p)).ravel()
        f = self._compiled.map(x.shape[0])
        return np.asarray(f(x.T, np.tile(p[:, None], (1, x.shape[0])))).T
