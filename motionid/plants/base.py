"""The contract every plant (body-dynamics model) fills in.

Rules for implementers
----------------------
1. A plant has ``n_q`` generalized coordinates and ``n_x = 2 n_q`` states
   ``x = [q, q']`` (radians, metres, and their rates), named by ``state_names``.
2. ``coordinate_names`` name the ``q`` entries; the first ``len(tracked)`` of them that the
   recording holds are the ones an identification tracks.
3. ``n_tau`` joint torques [N m] enter the dynamics; ``torque_names`` name them.
4. ``input_names`` name the exogenous inputs ``u(t)`` (e.g. platform acceleration [m/s^2]).
5. :meth:`residual` returns the implicit dynamics ``f(x, x', tau, u)`` as a CasADi expression of
   length ``n_x`` that is zero on every solution: first the kinematic rows ``q' - v``, then the
   dynamic rows ``M(q) v' + bias(q, v, u) - tau`` in N m.
6. :meth:`forward` returns ``x'`` (explicit form) for simulation, as a CasADi expression.
7. Expressions must accept CasADi ``SX`` and ``MX`` symbols, so that the transcription can build
   one function per interval and map it over all nodes.
8. Plants are immutable; the parameters they hold are numbers, not decision variables.
9. ``to_dict`` returns what is needed to rebuild the plant (for results files and worker
   processes); ``from_dict`` of the module's registry rebuilds it.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from typing import Any

import casadi as ca


class Plant(ABC):
    """Abstract body-dynamics model; see the module docstring for the contract."""

    name: str = "plant"
    coordinate_names: tuple[str, ...] = ()
    torque_names: tuple[str, ...] = ()
    input_names: tuple[str, ...] = ()

    @property
    def n_q(self) -> int:
        """Number of generalized coordinates."""
        return len(self.coordinate_names)

    @property
    def n_x(self) -> int:
        """Number of states."""
        return 2 * self.n_q

    @property
    def n_tau(self) -> int:
        """Number of joint torques."""
        return len(self.torque_names)

    @property
    def state_names(self) -> tuple[str, ...]:
        """Names of ``x = [q, q']``."""
        return self.coordinate_names + tuple(f"{n}_rate" for n in self.coordinate_names)

    @abstractmethod
    def residual(self, x: Any, xdot: Any, tau: Any, u: Any) -> ca.SX | ca.MX:
        """Implicit dynamics, zero on every solution (rule 5)."""

    @abstractmethod
    def forward(self, x: Any, tau: Any, u: Any) -> ca.SX | ca.MX:
        """Explicit state derivative ``x'`` (rule 6)."""

    @abstractmethod
    def to_dict(self) -> dict:
        """Description from which the plant can be rebuilt (rule 9)."""
