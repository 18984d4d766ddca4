"""How well the data determine a law's parameters: standard errors, correlations and flat
directions from the curvature of the NLP at its optimum (Laplace / Fisher approximation).

At an optimum ``z*`` of ``min f(z) s.t. g(z) = 0`` the parameters' covariance is the inverse of
the *reduced* Hessian of the Lagrangian ``L = f + lam' g``: its curvature in the parameters
with the states eliminated through the linearized constraints (the states follow the
parameters along the dynamics; the unknowns the constraints leave free, such as the initial
state, are optimized out). With ``S`` the free states and ``P`` the free parameters,

    H_red = H_PP - B' K_SS^-1 B,   K_SS = [[H_SS, A_S'], [A_S, 0]],   B = [[H_SP], [A_P]],

which is the inverse of the parameter block of the inverse KKT matrix. One sparse LU of
``K_SS`` (SciPy's SuperLU in a bandwidth-reducing order) and one solve per parameter give
it; 100 s of PD at 50 nodes/s (40 000 rows) takes about half a second. Unknowns at an active
bound are held (removed; a parameter held at its bound gets no standard error), unknowns that
enter nothing are left out, and ``K_SS`` is regularized (:data:`REGULARIZATION`).

The tracking term of the objective is ``objective_weight * SSE`` with ``SSE`` the sum of the
``n`` squared residuals. For Gaussian residuals of variance ``s2`` the negative log
likelihood is ``SSE / (2 s2)``, so the covariance in the scaled unknowns is
``2 * objective_weight * s2 * H_red^-1``, with ``s2 = SSE / dof`` and
``dof = n - (free states + free parameters - constraints)`` (the parameters and every unknown
the constraints leave free, e.g. the initial states, are fitted). A penalty in the objective acts as
a prior. The family supplies the weight, the residuals and the derivatives (exact, CasADi); any
family's transcribed NLP can call :func:`parameter_uncertainty`.

Flat directions are the eigenvectors of the reduced Hessian normalized to unit diagonal (the
parameters' correlation structure, free of units) whose eigenvalue is below :data:`FLAT`:
combinations of parameters the data barely determine (collinearity index ``1/sqrt(eigenvalue)``
above about 30), named by their dominant parameters.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Any

import casadi as ca
import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from scipy.sparse.csgraph import reverse_cuthill_mckee

from motionid.core.diagnostics import NEAR_BOUND
from motionid.errors import MotionIdError

#: A normalized reduced-Hessian eigenvalue below this marks a flat direction.
FLAT = 1e-3
#: An unknown within this fraction of its bounds' width (or of 1 where unbounded) of a bound
#: is held at it: what the diagnostics call "at its bound".
AT_BOUND = NEAR_BOUND
#: Curvatures of the reduced Hessian below this fraction of the largest (flat directions, or
#: negative within rounding) are raised to it: the parameters along them get large, finite
#: standard errors instead of infinite ones from a curvature whose sign is noise.
FLOOR = 1e-8
#: Regularization of the states' KKT block, relative to its largest Hessian entry: the
#: directions no residual sees (history rates of a delayed law that only one joint's delay
#: line reaches, in a combination that cancels) make it singular; they stay out of the
#: parameters' curvature unless a parameter couples into them, which then shows as flat.
REGULARIZATION = 1e-10
#: Components of a flat direction's unit eigenvector at least this large name it.
DOMINANT = 0.3
#: Flat directions and strong correlations a summary lists (the result file has all).
SHOWN = 5
#: Residuals whose lag-1 autocorrelation exceeds this are warned about in the summary.
CORRELATED = 0.5
#: A parameter whose standard error exceeds this fraction of its value is weakly determined.
WEAK = 0.25


@dataclass(frozen=True)
class Uncertainty:
    """Standard errors, correlation and flat directions of a law's parameters.

    Attributes
    ----------
    names : tuple of str
        Parameter names, in the law's order.
    standard_errors : ndarray
        One-sigma standard error of each parameter (SI units of the parameter); NaN for a
        parameter held at a bound; large along a flat direction (:data:`FLOOR`).
    covariance : ndarray, shape (n_p, n_p)
        Covariance (SI units); zero rows and columns for held parameters.
    correlation : ndarray, shape (n_p, n_p)
        Correlation matrix (NaN for held parameters).
    residual_variance : float
        Variance of one residual estimated from the fit, ``SSE / dof`` (the residuals' unit
        squared, e.g. rad^2).
    degrees_of_freedom : int
        ``n_residuals`` minus the fitted unknowns.
    n_residuals : int
        Residuals in the tracking term.
    fitted : int
        Unknowns the fit determines (free unknowns minus constraints).
    held : tuple of str
        Parameters held at a bound.
    flat_directions : list of dict
        ``{"eigenvalue", "collinearity_index", "parameters": {name: component}}`` per flat
        direction (normalized eigenvalue, dominant components of the unit eigenvector).
    residual_autocorrelation : float
        Lag-1 autocorrelation of the residuals in time (pooled over the series): the standard
        errors assume independent residuals, and understate the uncertainty where it is
        large (filtered data, model error).
    negative_curvature : int
        Directions of the reduced Hessian with negative curvature beyond :data:`FLOOR`: the
        point is a saddle in the parameters, or the solver stopped short of the optimum.
    stationarity : float
        Largest ``|grad f + A' lam|`` over the free unknowns relative to ``max(1, |grad f|)``
        with least-squares multipliers: near zero at a KKT point.
    seconds : float
        Wall time of the computation [s].
    """

    names: tuple[str, ...]
    standard_errors: np.ndarray
    covariance: np.ndarray = field(repr=False)
    correlation: np.ndarray = field(repr=False)
    residual_variance: float
    degrees_of_freedom: int
    n_residuals: int
    fitted: int
    held: tuple[str, ...] = ()
    flat_directions: list[dict[str, Any]] = field(default_factory=list)
    stationarity: float = float("nan")
    residual_autocorrelation: float = float("nan")
    negative_curvature: int = 0
    seconds: float = 0.0
    values: np.ndarray = field(default_factory=lambda: np.zeros(0), repr=False)

    @property
    def weakly_determined(self) -> list[str]:
        """Parameters whose standard error exceeds :data:`WEAK` of their value (held ones
        have none and are not listed)."""
        if self.values.size != len(self.names):
            return []
        return [n for n, se, v in zip(self.names, self.standard_errors, self.values, strict=True)
                if np.isfinite(se) and se > WEAK * abs(v)]

    def record(self) -> dict[str, Any]:
        """The result file's entries: ``standard_errors`` ``{name: value or None}``,
        ``correlation`` ``{"names", "matrix"}`` and ``uncertainty`` (method, residual
        variance, degrees of freedom, held parameters, flat directions)."""
        return {
            "standard_errors": {n: _num(v) for n, v in zip(self.names, self.standard_errors,
                                                           strict=True)},
            "correlation": {"names": list(self.names),
                            "matrix": [[_num(v) for v in row] for row in self.correlation]},
            "uncertainty": {
                "method": "Laplace: inverse reduced Hessian of the Lagrangian at the optimum, "
                          "scaled by the residual variance",
                "residual_variance": self.residual_variance,
                "residual_sd": float(np.sqrt(self.residual_variance)),
                "degrees_of_freedom": self.degrees_of_freedom,
                "n_residuals": self.n_residuals, "fitted_unknowns": self.fitted,
                "held_at_bounds": list(self.held), "flat_directions": self.flat_directions,
                "weakly_determined": self.weakly_determined, "weak_threshold": WEAK,
                "residual_autocorrelation": _num(self.residual_autocorrelation),
                "negative_curvature": self.negative_curvature,
                "stationarity": _num(self.stationarity), "seconds": round(self.seconds, 3),
            },
        }


def lag_one_autocorrelation(residuals: np.ndarray) -> float:
    """``sum(e_t e_t+1) / sum(e_t^2)`` along the second-last axis of ``residuals`` (time; the
    only axis of a vector), pooled over the other axes; NaN for residuals all zero."""
    e = np.asarray(residuals, dtype=float)
    e = e[:, None] if e.ndim == 1 else np.moveaxis(e, -2, 0)
    den = float(np.sum(e**2))
    return float(np.sum(e[1:] * e[:-1]) / den) if den > 0 else float("nan")


def _num(v: float) -> float | None:
    return float(v) if np.isfinite(v) else None


def _sparse(m: ca.DM) -> sp.csc_matrix:
    """A CasADi matrix as a SciPy CSC matrix (its sparsity kept)."""
    m = ca.DM(m)
    sps = m.sparsity()
    return sp.csc_matrix((np.asarray(m.nonzeros(), dtype=float), sps.row(), sps.colind()),
                         shape=m.shape)


def _derivatives(functions: dict[str, ca.Function], z: np.ndarray):
    """Gradient, constraint Jacobian (sparse) and a function of the multipliers giving the
    full symmetric Hessian of the Lagrangian (sparse), from the NLP's functions; where a
    family did not assemble ``gradient``, ``jacobian`` or ``hessian``, CasADi derives them."""
    f, g = functions["objective"], functions["constraints"]
    grad = functions.get("gradient") or f.factory("grad_f", ["i0"], ["grad:o0:i0"])
    jac = functions.get("jacobian") or g.factory("jac_g", ["i0"], ["jac:o0:i0"])
    hess = functions.get("hessian")
    if hess is None:
        zs, lf, lg = ca.MX.sym("z", z.size), ca.MX.sym("lam_f"), ca.MX.sym("lam_g", g.size1_out(0))
        lag = lf * f(zs) + ca.dot(lg, g(zs))
        hess = ca.Function("hess_l", [zs, lf, lg], [ca.triu(ca.hessian(lag, zs)[0])])
    gradient = np.asarray(grad(z)).ravel()
    jacobian = _sparse(jac(z))

    def hessian(lam: np.ndarray) -> sp.csc_matrix:
        upper = sp.triu(_sparse(hess(z, 1.0, lam)))
        return (upper + sp.triu(upper, 1).T).tocsc()

    return gradient, jacobian, hessian


def _free(z: np.ndarray, lower: np.ndarray, upper: np.ndarray) -> np.ndarray:
    """Unknowns not at a bound (see :data:`AT_BOUND`)."""
    width = np.where(np.isfinite(upper - lower), upper - lower, 1.0)
    tol = AT_BOUND * np.maximum(width, 1e-300)
    return (z - lower > tol) & (upper - z > tol)


def _entering(jacobian: sp.spmatrix, hessian: sp.spmatrix) -> np.ndarray:
    """Unknowns that enter the constraints or the Lagrangian's curvature at this point (a
    nonzero in their column). The others are left out: the earliest history nodes of a law
    whose delays are shorter than their bound reach no delay line, and their rates are
    undetermined."""
    used = np.asarray(abs(jacobian).sum(axis=0)).ravel() > 0
    return used | (np.asarray(abs(hessian).sum(axis=0)).ravel() > 0)


class _Factor:
    """A sparse LU of a square matrix whose graph is a chain (collocation in time): a
    reverse Cuthill-McKee ordering makes it banded, and SuperLU in that order (row pivoting
    only) keeps the fill in the band. With SuperLU's own column ordering the KKT block of
    100 s of PD (40 000 rows) filled to 77 million entries, 1.4 GB and 17 s."""

    def __init__(self, matrix: sp.spmatrix, what: str) -> None:
        m = sp.csr_matrix(matrix)
        self.order = reverse_cuthill_mckee(m, symmetric_mode=False)
        try:
            self.lu = spla.splu(sp.csc_matrix(m[self.order][:, self.order]),
                                permc_spec="NATURAL")
        except RuntimeError as exc:  # SuperLU: "Factor is exactly singular"
            raise MotionIdError(f"parameter uncertainty: the {what} is singular ({exc})") from exc

    def solve(self, rhs: np.ndarray) -> np.ndarray:
        """``matrix^-1 rhs`` (a vector or columns)."""
        out = np.empty(np.shape(rhs))
        out[self.order] = self.lu.solve(np.asarray(rhs, dtype=float)[self.order])
        return out


def _multipliers(gradient: np.ndarray, jacobian: sp.csc_matrix, states: np.ndarray,
                 free: np.ndarray) -> tuple[np.ndarray, float]:
    """Multipliers ``lam`` with ``grad f + A' lam = 0`` on the free ``states`` (least
    squares), and the stationarity over all ``free`` unknowns (parameters included)."""
    a_s = jacobian[:, states]
    n, m = states.size, jacobian.shape[0]
    aug = sp.bmat([[sp.identity(n), a_s.T], [a_s, None]], format="csc")
    sol = _Factor(aug, "constraint Jacobian in the states (rank-deficient)").solve(
        np.r_[-gradient[states], np.zeros(m)])
    lam = sol[n:]
    resid = (gradient + jacobian.T @ lam)[free]
    return lam, float(np.max(np.abs(resid), initial=0.0)
                      / max(1.0, np.max(np.abs(gradient[free]), initial=0.0)))


def reduced_hessian(hessian: sp.csc_matrix, jacobian: sp.csc_matrix, states: np.ndarray,
                    parameters: np.ndarray) -> np.ndarray:
    """``H_PP - B' K_SS^-1 B`` (module docstring) over the unknowns ``states`` and
    ``parameters`` (index arrays into the columns of ``jacobian``; the rest are held), with
    ``K_SS`` regularized by :data:`REGULARIZATION`."""
    h = hessian.tocsr()
    a = jacobian.tocsc()
    a_s, a_p = a[:, states], a[:, parameters]
    h_ss = h[states][:, states]
    delta = REGULARIZATION * max(1.0, float(abs(h_ss).max()) if h_ss.nnz else 1.0)
    k_ss = sp.bmat([[h_ss + delta * sp.identity(states.size), a_s.T],
                    [a_s, -delta * sp.identity(a.shape[0])]], format="csc")
    b = sp.vstack([h[states][:, parameters], a_p]).toarray()
    x = _Factor(k_ss, "Hessian of the states with the constraints").solve(b)
    h_pp = h[parameters][:, parameters].toarray()
    red = h_pp - b.T @ x
    return 0.5 * (red + red.T)


def flat_directions(hessian: np.ndarray, names: list[str]) -> list[dict[str, Any]]:
    """The flat directions of a (reduced) Hessian over the parameters ``names`` (module
    docstring), flattest first."""
    d = np.sqrt(np.clip(np.diag(hessian), 0.0, None))
    out = []
    for i in np.flatnonzero(d == 0):  # a parameter the objective does not see at all
        out.append({"eigenvalue": 0.0, "collinearity_index": None, "parameters": {names[i]: 1.0}})
    seen = d > 0
    if seen.any():
        s = np.flatnonzero(seen)
        norm = hessian[np.ix_(s, s)] / np.outer(d[s], d[s])
        w, v = np.linalg.eigh(norm)
        for k in np.flatnonzero(w < FLAT):
            vec = v[:, k] * np.sign(v[np.argmax(np.abs(v[:, k])), k])
            order = np.argsort(-np.abs(vec))
            dominant = {names[s[j]]: round(float(vec[j]), 3) for j in order
                        if abs(vec[j]) >= DOMINANT}
            out.append({"eigenvalue": float(w[k]),
                        "collinearity_index": float(1 / np.sqrt(w[k])) if w[k] > 0 else None,
                        "parameters": dominant})
    return out


def _inverse(hessian: np.ndarray) -> tuple[np.ndarray, int]:
    """Inverse of a symmetric matrix through its eigenvalues, each raised to at least
    :data:`FLOOR` times the largest, and the count of eigenvalues below minus that floor
    (negative curvature beyond rounding: a saddle, or an optimum not reached)."""
    w, v = np.linalg.eigh(hessian)
    floor = FLOOR * max(np.max(np.abs(w), initial=0.0), 1e-300)
    cov = (v / np.maximum(w, floor)) @ v.T
    return 0.5 * (cov + cov.T), int(np.sum(w < -floor))


def parameter_uncertainty(functions: dict[str, ca.Function], z: np.ndarray,
                          lower: np.ndarray, upper: np.ndarray, parameter_index: np.ndarray,
                          parameter_scale: np.ndarray, names: tuple[str, ...], *,
                          residuals: np.ndarray, objective_weight: float) -> Uncertainty:
    """Standard errors, correlation and flat directions of the parameters at an optimum.

    Parameters
    ----------
    functions : dict of casadi.Function
        The NLP over the scaled unknowns ``z``: ``objective`` and ``constraints`` (all
        equalities ``g(z) = 0``), and where assembled ``gradient``, ``jacobian`` and
        ``hessian`` (upper triangle of the Hessian of ``lam_f f + lam_g' g``), as in
        :class:`~motionid.core.transcribed.TranscribedNLP`.
    z : ndarray
        The optimum (scaled unknowns).
    lower, upper : ndarray
        Bounds on ``z``.
    parameter_index : ndarray of int
        Where the law's parameters sit in ``z``.
    parameter_scale : ndarray
        Physical value of one scaled unit of each parameter (SI units).
    names : tuple of str
        The parameters' names.
    residuals : ndarray, shape (..., samples, channels)
        The tracking residuals at the optimum (e.g. rad), time along the second-last axis;
        ``SSE`` is the sum of their squares.
    objective_weight : float
        The objective's tracking term divided by ``SSE``.

    Returns
    -------
    Uncertainty

    Raises
    ------
    MotionIdError
        Where the constraint Jacobian or the states' KKT block is singular, or fewer residuals
        than fitted unknowns.
    """
    t0 = time.perf_counter()
    z = np.asarray(z, dtype=float).ravel()
    pidx = np.asarray(parameter_index, dtype=int)
    free = _free(z, np.asarray(lower, float), np.asarray(upper, float))
    gradient, jacobian, hessian = _derivatives(functions, z)
    is_p = np.zeros(z.size, bool)
    is_p[pidx] = True
    states = np.flatnonzero(free & ~is_p)
    p_free = np.flatnonzero(free[pidx])
    lam, stationarity = _multipliers(gradient, jacobian, states, free)
    h = hessian(lam)
    states = states[_entering(jacobian, h)[states]]
    fitted = states.size + p_free.size - jacobian.shape[0]
    res = np.asarray(residuals, dtype=float)
    dof = res.size - fitted
    if dof <= 0:
        raise MotionIdError(f"parameter uncertainty: {res.size} residuals for {fitted} "
                            "fitted unknowns leave no degrees of freedom")
    red = reduced_hessian(h, jacobian, states, pidx[p_free])
    s2 = float(np.sum(res**2)) / dof
    scale = np.asarray(parameter_scale, float)[p_free]
    inverse, negative = _inverse(red)
    cov_free = 2.0 * objective_weight * s2 * inverse * np.outer(scale, scale)
    n = pidx.size
    cov = np.zeros((n, n))
    cov[np.ix_(p_free, p_free)] = cov_free
    se = np.full(n, np.nan)
    se[p_free] = np.sqrt(np.diag(cov_free))
    with np.errstate(divide="ignore", invalid="ignore"):
        corr = cov / np.outer(se, se)
    np.fill_diagonal(corr, np.where(np.isfinite(se), 1.0, np.nan))
    held = tuple(names[i] for i in range(n) if not free[pidx[i]])
    flat = flat_directions(red, [names[i] for i in p_free])
    values = np.asarray(z, dtype=float)[parameter_index] * np.asarray(parameter_scale, dtype=float)
    return Uncertainty(tuple(names), se, cov, corr, s2, dof, res.size, fitted, held, flat,
                       stationarity, lag_one_autocorrelation(res), negative,
                       time.perf_counter() - t0, values)


def format_uncertainty(record: dict[str, Any]) -> list[str]:
    """Summary lines of a result's ``uncertainty``: residual SD and degrees of freedom, a
    warning for correlated residuals, held parameters, the flattest directions and the
    largest correlations (|r| >= 0.9), at most :data:`SHOWN` of each."""
    u = record.get("uncertainty") or {}
    if not u:
        return []
    if "error" in u:
        return [f"no standard errors: {u['error']}"]
    lines = [f"standard errors: Laplace approximation, residual SD {u['residual_sd']:.3g} "
             f"with {u['degrees_of_freedom']} degrees of freedom"]
    r = u.get("residual_autocorrelation")
    if r is not None and r > CORRELATED:
        lines.append(f"warning: the residuals are correlated in time (lag-1 autocorrelation "
                     f"{r:.3f}); the standard errors assume independent residuals and are too "
                     "small (for AR(1) residuals and slowly varying states by up to about "
                     f"{np.sqrt((1 + r) / (1 - r)):.0f}x)")
    if u.get("negative_curvature"):
        lines.append(f"warning: the reduced Hessian has {u['negative_curvature']} direction(s) "
                     "of negative curvature: not a minimum in the parameters (or not converged)")
    if u.get("held_at_bounds"):
        lines.append("held at a bound (no standard error): " + ", ".join(u["held_at_bounds"]))
    if u.get("weakly_determined"):
        weak = u["weakly_determined"]
        lines.append(f"weakly determined (standard error > {100 * u.get('weak_threshold', WEAK):.0f} "
                     f"% of the value): " + ", ".join(weak[:3 * SHOWN])
                     + (f" and {len(weak) - 3 * SHOWN} more" if len(weak) > 3 * SHOWN else ""))
    flat = u.get("flat_directions", [])
    for d in flat[:SHOWN]:
        combo = " ".join(f"{c:+.2f} {n}" for n, c in d["parameters"].items())
        lines.append(f"flat direction (normalized curvature {d['eigenvalue']:.1e}): {combo}")
    if len(flat) > SHOWN:
        lines.append(f"... and {len(flat) - SHOWN} more flat directions (in the result file)")
    corr = record.get("correlation") or {}
    names, matrix = corr.get("names", []), corr.get("matrix", [])
    strong = [(abs(matrix[i][j]), names[i], names[j], matrix[i][j])
              for i in range(len(names)) for j in range(i + 1, len(names))
              if matrix[i][j] is not None and abs(matrix[i][j]) >= 0.9]
    for _, a, b, r in sorted(strong, reverse=True)[:SHOWN]:
        lines.append(f"correlation {a} / {b}: {r:+.3f}")
    return lines
