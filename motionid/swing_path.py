r"""Normalized swing-path polynomials fitted to many measured swing paths (SPEC §8, source D.2).

The swing ankle moves, per axis, along

.. math::

    f(t) = P_\mathrm{sta} + (P_\mathrm{des} - P_\mathrm{sta}) \sum_{n=1}^{N} A_n\, s^n,
    \qquad s = t / T \in [0, 1],

with the end-point constraint :math:`\sum_n A_n = 1`, so that every path starts at its start
and ends exactly at its target (SPEC §9 writes the same constraint by eliminating
:math:`A_N`). The coefficients are shared by all paths of a person and speed; they are fitted to
measured paths by minimizing the source's objective (eq. 6 of appendix D.2)

.. math::

    \sum_i \int_0^{T_i} \big(f^i_\mathrm{data}(t) - f^i(A, t)\big)^2\, dt,

which is a linear least-squares problem with one linear equality constraint: it is solved
exactly (the constraint is eliminated), not iteratively. Paths with a larger span
:math:`P_\mathrm{des} - P_\mathrm{sta}` weigh more, because the error is measured in metres; a
path whose span is zero carries no information about the shape.

The order :math:`N` is chosen by a fit criterion over a range of orders (the source compared 1 to
6 and chose 5). Default ``"cv"``: k-fold cross-validation over whole paths, taking the simplest
order whose held-out error exceeds the lowest by no more than one paired standard error (over
paths). ``"bic"`` (Bayesian information criterion) is offered too, but it assumes independent
errors, and anchoring every path at its own measured, noisy end points makes the errors within a
path correlated: it then sometimes picks one order too many.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from motionid.errors import MotionIdError

CRITERIA = ("bic", "cv")


@dataclass(frozen=True)
class SwingPath:
    """A normalized swing-path polynomial :math:`\\sum_{n=1}^N A_n s^n` with ``sum(A) = 1``.

    Attributes
    ----------
    coefficients : tuple of float
        ``A_1 ... A_N`` (dimensionless).
    """

    coefficients: tuple[float, ...]

    def __post_init__(self) -> None:
        a = np.asarray(self.coefficients, dtype=float)
        if a.ndim != 1 or a.size < 1 or not np.all(np.isfinite(a)):
            raise MotionIdError(f"swing-path coefficients must be a non-empty list of finite "
                                f"numbers, got {self.coefficients!r}")
        if abs(a.sum() - 1.0) > 1e-9:
            raise MotionIdError(f"swing-path coefficients must sum to 1 (end-point constraint), "
                                f"they sum to {a.sum()!r}")
        object.__setattr__(self, "coefficients", tuple(float(v) for v in a))

    @property
    def order(self) -> int:
        """Polynomial order N."""
        return len(self.coefficients)

    def shape(self, s: Any) -> Any:
        """Normalized path :math:`\\sum A_n s^n` (0 at s = 0, 1 at s = 1); NumPy or CasADi."""
        out = 0.0
        for a in reversed(self.coefficients):  # Horner: s (A_1 + s (A_2 + ...))
            out = (out + a) * s
        return out

    def shape_derivative(self, s: Any) -> Any:
        """:math:`d/ds \\sum A_n s^n`."""
        out = 0.0
        for n in range(self.order, 0, -1):
            out = out * s + n * self.coefficients[n - 1]
        return out

    def position(self, start: Any, target: Any, t: Any, duration: Any) -> Any:
        """Swing position [m] at time ``t`` [s] of a swing of ``duration`` [s]."""
        return start + (target - start) * self.shape(t / duration)

    def velocity(self, start: Any, target: Any, t: Any, duration: Any) -> Any:
        """Swing velocity [m/s] at time ``t`` [s]."""
        return (target - start) * self.shape_derivative(t / duration) / duration

    def to_dict(self) -> dict:
        """``{"coefficients": [...]}``."""
        return {"coefficients": list(self.coefficients)}


@dataclass(frozen=True)
class SwingPathFit:
    """Result of :func:`fit_swing_path`.

    Attributes
    ----------
    path : SwingPath
        The fitted polynomial of the chosen order.
    order : int
        The chosen order.
    criterion : str
        ``"cv"`` or ``"bic"`` (or ``"fixed"`` when one order was requested).
    scores : dict of int to float
        The criterion per order tried (lower is better; BIC dimensionless, CV RMS in metres).
    rms : dict of int to float
        Root-mean-square fit error per order over all samples [m].
    paths : dict of int to SwingPath
        The fitted polynomial of every order tried.
    n_paths, n_samples : int
        Paths and samples used.
    """

    path: SwingPath
    order: int
    criterion: str
    scores: dict[int, float] = field(default_factory=dict)
    rms: dict[int, float] = field(default_factory=dict)
    paths: dict[int, SwingPath] = field(default_factory=dict)
    n_paths: int = 0
    n_samples: int = 0


@dataclass(frozen=True)
class _Prepared:
    s: list[np.ndarray]       # normalized time per path
    rel: list[np.ndarray]     # f - f(0) per path [m]
    span: np.ndarray          # f(end) - f(0) per path [m]
    w: list[np.ndarray]       # trapezoid weights in time [s]


def _prepare(paths: Sequence[Any]) -> _Prepared:
    if isinstance(paths, np.ndarray) and paths.ndim == 2:
        paths = list(paths)
    if not isinstance(paths, Sequence) or len(paths) == 0:
        raise MotionIdError("swing paths: expected a non-empty sequence of paths")
    ss, rels, spans, ws = [], [], [], []
    for i, item in enumerate(paths):
        if isinstance(item, tuple) and len(item) == 2:
            t, f = (np.asarray(v, dtype=float) for v in item)
        else:
            f = np.asarray(item, dtype=float)
            t = np.linspace(0.0, 1.0, f.size) if f.ndim == 1 else np.empty(0)
        if f.ndim != 1 or t.shape != f.shape:
            raise MotionIdError(f"swing path {i}: time and position must be 1-D arrays of the "
                                f"same length, got shapes {t.shape} and {f.shape}")
        if f.size < 3:
            raise MotionIdError(f"swing path {i}: needs at least 3 samples, got {f.size}")
        if not (np.all(np.isfinite(t)) and np.all(np.isfinite(f))):
            raise MotionIdError(f"swing path {i}: contains non-finite values")
        dt = np.diff(t)
        if np.any(dt <= 0):
            k = int(np.argmax(dt <= 0))
            raise MotionIdError(f"swing path {i}: time must increase, but t[{k + 1}] = {t[k + 1]} "
                                f"<= t[{k}] = {t[k]}")
        duration = t[-1] - t[0]
        w = np.zeros(f.size)
        w[:-1] += dt / 2
        w[1:] += dt / 2
        ss.append((t - t[0]) / duration)
        rels.append(f - f[0])
        spans.append(f[-1] - f[0])
        ws.append(w)
    span = np.asarray(spans)
    if np.all(np.abs(span) < 1e-12):
        raise MotionIdError("swing paths: every path ends where it starts (span 0); the normalized "
                            "shape cannot be fitted")
    return _Prepared(ss, rels, span, ws)


def _design(prep: _Prepared, order: int, idx: Sequence[int]) -> tuple[np.ndarray, np.ndarray,
                                                                      np.ndarray]:
    """Rows (weighted) of  rel - span s^N = sum_{n<N} A_n span (s^n - s^N)."""
    xs, ys, ws = [], [], []
    for i in idx:
        s, d = prep.s[i], prep.span[i]
        sn = s**order
        cols = [d * (s**n - sn) for n in range(1, order)]
        xs.append(np.column_stack(cols) if cols else np.zeros((s.size, 0)))
        ys.append(prep.rel[i] - d * sn)
        ws.append(prep.w[i])
    return np.vstack(xs), np.concatenate(ys), np.concatenate(ws)


def _solve(prep: _Prepared, order: int, idx: Sequence[int]) -> SwingPath:
    x, y, w = _design(prep, order, idx)
    if order == 1:
        return SwingPath((1.0,))
    sw = np.sqrt(w)
    free, *_ = np.linalg.lstsq(x * sw[:, None], y * sw, rcond=None)
    return SwingPath((*free, 1.0 - float(free.sum())))


def _residuals(prep: _Prepared, path: SwingPath, idx: Sequence[int]) -> np.ndarray:
    return np.concatenate([prep.rel[i] - prep.span[i] * path.shape(prep.s[i]) for i in idx])


def fit_swing_path(paths: Sequence[Any], order: int | None = None,
                   orders: Sequence[int] = (1, 2, 3, 4, 5, 6), criterion: str = "cv",
                   folds: int = 5, seed: int = 0) -> SwingPathFit:
    """Fit one normalized polynomial to many swing paths of one axis.

    Parameters
    ----------
    paths : sequence
        Each path is a ``(time [s], position [m])`` pair of 1-D arrays (increasing time), or a
        1-D position array taken as uniformly sampled over the swing. Start and end of each
        path are its first and last sample.
    order : int, optional
        Fit only this order (no selection).
    orders : sequence of int
        Orders to compare when ``order`` is None (1 to 10).
    criterion : {"cv", "bic"}
        ``"cv"``: RMS error on held-out paths, ``folds``-fold over whole paths; the simplest
        order within one paired standard error of the lowest wins. ``"bic"``:
        n ln(RSS/n) + k ln(n) with n samples and k = N - 1 free coefficients; the lowest wins.
    folds, seed : int
        Cross-validation folds and the seed of their random assignment.

    Returns
    -------
    SwingPathFit
    """
    prep = _prepare(paths)
    n_paths = len(prep.s)
    n_samples = sum(s.size for s in prep.s)
    candidates = [order] if order is not None else list(orders)
    for n in candidates:
        if isinstance(n, bool) or not isinstance(n, int | np.integer) or not 1 <= n <= 10:
            raise MotionIdError(f"swing-path order must be an integer from 1 to 10, got {n!r}")
    if not candidates:
        raise MotionIdError("swing-path orders: give at least one order")
    if criterion not in CRITERIA:
        raise MotionIdError(f"swing-path criterion must be one of {CRITERIA}, got {criterion!r}")
    every = range(n_paths)
    fitted = {int(n): _solve(prep, int(n), every) for n in candidates}
    rms = {n: float(np.sqrt(np.mean(_residuals(prep, p, every) ** 2))) for n, p in fitted.items()}
    if order is not None:
        return SwingPathFit(fitted[int(order)], int(order), "fixed", {}, rms, fitted,
                            n_paths, n_samples)
    scores: dict[int, float] = {}
    if criterion == "bic":
        for n, p in fitted.items():
            rss = float(np.sum(_residuals(prep, p, every) ** 2))
            scores[n] = n_samples * np.log(max(rss, 1e-300) / n_samples) + (n - 1) * np.log(n_samples)
        best = min(scores, key=lambda n: (scores[n], n))
    else:
        if not 2 <= folds <= n_paths:
            raise MotionIdError(f"cross-validation folds must be from 2 to the number of paths "
                                f"({n_paths}), got {folds}")
        fold_of = np.random.default_rng(seed).permutation(n_paths) % folds
        per_path = {}  # held-out mean squared error of every path [m^2]
        for n in fitted:
            mse = np.empty(n_paths)
            for k in range(folds):
                train = np.flatnonzero(fold_of != k)
                trained = _solve(prep, n, train)
                for i in np.flatnonzero(fold_of == k):
                    mse[i] = np.mean(_residuals(prep, trained, [i]) ** 2)
            per_path[n] = mse
            scores[n] = float(np.sqrt(mse.mean()))
        lowest = min(scores, key=lambda n: (scores[n], n))
        best = lowest
        for n in sorted(fitted):  # the simplest order not worse than the lowest by 1 paired SE
            diff = per_path[n] - per_path[lowest]
            if diff.mean() <= diff.std(ddof=1) / np.sqrt(n_paths) or n == lowest:
                best = n
                break
    return SwingPathFit(fitted[best], best, criterion, scores, rms, fitted, n_paths, n_samples)
