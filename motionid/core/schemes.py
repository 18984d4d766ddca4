"""Collocation schemes as data.

A scheme turns the implicit dynamics ``f(x, x', tau, u) = 0`` into one algebraic equation per
interval ``[t_k, t_k+1]``:

    f((1 - w) x_k + w x_k+1, (x_k+1 - x_k) / h, tau(...), u_k) = 0

where ``u_k`` is the input averaged over the interval and ``w`` is the scheme's weight.
"""

from __future__ import annotations

from dataclasses import dataclass

from motionid.errors import MotionIdError


@dataclass(frozen=True)
class Scheme:
    """A one-step implicit collocation scheme.

    Attributes
    ----------
    name : str
        Name used on the command line.
    weight_next : float
        Weight ``w`` of ``x_k+1`` in the state at which the dynamics are evaluated.
    order : int
        Order of accuracy.
    citation : str
        Where the scheme is described.
    """

    name: str
    weight_next: float
    order: int
    citation: str


MIDPOINT = Scheme(
    "midpoint", 0.5, 2,
    "Implicit midpoint rule; van den Bogert, Blana & Heinrich (2011), Procedia IUTAM 2:297-316.",
)
BACKWARD_EULER = Scheme(
    "backward-euler", 1.0, 1,
    "Backward (implicit) Euler; adds numerical damping of order h. Ackermann & van den Bogert "
    "(2010), J Biomech 43:1055-1060.",
)

SCHEMES: dict[str, Scheme] = {s.name: s for s in (MIDPOINT, BACKWARD_EULER)}


def get_scheme(scheme: str | Scheme) -> Scheme:
    """Look a scheme up by name (``"midpoint"``, ``"backward-euler"``) or pass one through."""
    if isinstance(scheme, Scheme):
        return scheme
    key = str(scheme).lower().replace("_", "-").replace(" ", "-")
    if key not in SCHEMES:
        raise MotionIdError(f"unknown scheme {scheme!r}; known: {', '.join(SCHEMES)}")
    return SCHEMES[key]
