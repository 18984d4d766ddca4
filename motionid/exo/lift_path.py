r"""Vertical swing path as a lift in metres, independent of the start and landing heights.

The source's eq. 7.2 scales the vertical path by the landing height minus the height at toe
off, :math:`y = P_{sta} + (P_{des} - P_{sta}) \sum A_n s^n`. That difference is a few
centimetres and its sign differs between legs and steps (on the bundled walk, with one landing
height for both legs, the right ankle ends 2.1 cm above where it left the ground and the left
1.1 cm below), so the same coefficients lift one foot and push the other into the ground, and
the right leg's reference lifted the foot about 0.2 s after the foot itself lifted. Here the
path goes straight from the start to the landing height and adds a lift that vanishes at both
ends,

.. math:: y(s) = P_{sta} + (P_{des} - P_{sta})\, s + \sum_{n=2}^{N} B_n (s^n - s),

:math:`s = t/T` clipped to 1, with :math:`B_n` in metres fitted to the recorded swings by least
squares (:func:`fit_lift_path`).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from motionid.errors import MotionIdError


def lift(coefficients: Sequence[float], s: float) -> float:
    """:math:`\\sum_{n=2}^{N} B_n (s^n - s)` [m] for ``coefficients`` ``B_2..B_N`` [m]: Horner
    on ``(0, B_2, ..., B_N)`` minus ``s`` times their sum, the operations of the controller's
    step (Python and C)."""
    out = 0.0
    for b in reversed((0.0, *coefficients)):
        out = (out + b) * s
    return out - s * sum(coefficients)


def fit_lift_path(paths: Sequence[Any], order: int = 4) -> tuple[tuple[float, ...], float]:
    """Least-squares lift coefficients of many vertical swing paths.

    Parameters
    ----------
    paths : sequence of (time [s], height [m]) pairs
        One per swing, toe off to heel strike.
    order : int
        Polynomial order N (2 to 10; default 4, BENCHMARKS.md "Exoskeleton foot-placement
        controller on real walking").

    Returns
    -------
    coefficients : tuple of float
        ``B_2 .. B_N`` [m].
    rms : float
        Root-mean-square of the fit over all samples [m].
    """
    if isinstance(order, bool) or not isinstance(order, int | np.integer) or not 2 <= order <= 10:
        raise MotionIdError(f"lift-path order must be an integer from 2 to 10, got {order!r}")
    rows, rhs = [], []
    for k, (t, y) in enumerate(paths):
        t, y = np.asarray(t, dtype=float), np.asarray(y, dtype=float)
        if t.ndim != 1 or t.shape != y.shape or t.size < 3 or not t[-1] > t[0]:
            raise MotionIdError(f"lift path {k}: need matching 1-D time and height arrays of at "
                                f"least 3 samples over a positive duration")
        s = (t - t[0]) / (t[-1] - t[0])
        rows.append(np.column_stack([s**n - s for n in range(2, order + 1)]))
        rhs.append(y - (y[0] + (y[-1] - y[0]) * s))
    if not rows:
        raise MotionIdError("lift path: no swings to fit")
    a, b = np.vstack(rows), np.concatenate(rhs)
    if a.shape[0] < a.shape[1]:
        raise MotionIdError(f"lift path: {a.shape[0]} samples for {a.shape[1]} coefficients")
    coef, *_ = np.linalg.lstsq(a, b, rcond=None)
    return tuple(float(v) for v in coef), float(np.sqrt(np.mean((b - a @ coef) ** 2)))
