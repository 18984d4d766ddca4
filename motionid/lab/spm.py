r"""Statistical parametric mapping of 1-D curves: t-tests over the gait cycle with random field
theory (as ``spm1d`` does, Pataky 2012; SPM12's ``spm_P_RF`` for one dimension).

For curves of two conditions (``J`` cycles x ``Q`` nodes) the t statistic is computed at every
node (two-sample with pooled variance, or paired on the differences). Its smoothness is the
full width at half maximum estimated from the residuals' gradients,

.. math:: \mathrm{FWHM} = 1 \Big/ \operatorname{mean}_q \sqrt{\frac{\sum_j (\partial_q r_{jq})^2}
          {4 \ln 2 \sum_j r_{jq}^2}},

giving ``R = (Q - 1)/FWHM`` resels. The expected Euler characteristic of the excursion set
above ``u`` is :math:`E(u) = \rho_0(u) + R \rho_1(u)`, :math:`\rho_0 = P(T_\nu > u)`,
:math:`\rho_1 = \sqrt{4\ln 2}/(2\pi)\,(1 + u^2/\nu)^{-(\nu-1)/2}`, and the critical threshold
solves :math:`1 - e^{-E(u^*)} = \alpha` (:math:`\alpha/2` two-tailed). A cluster of ``k``
resels above ``u*`` has :math:`p = 1 - \exp(-E(u^*) e^{-\beta k^2})`,
:math:`\beta = (\Gamma(3/2)/E_k)^2`, :math:`E_k = \rho_0/\rho_1` (doubled two-tailed); its
ends are interpolated where the curve crosses ``u*``. Validated against ``spm1d``'s own example
data (``tests/test_spm.py``), which agrees with ``spm1d.stats.ttest2(..., equal_var=True)`` and
``ttest_paired`` to 1e-8.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from scipy import optimize, special, stats

from motionid.errors import MotionIdError

SQRT_4LN2 = math.sqrt(4.0 * math.log(2.0))


@dataclass(frozen=True)
class Cluster:
    """A supra-threshold cluster: ends [nodes, interpolated], extent [nodes] and [resels], sign
    of the t statistic (+1: a > b), p value."""

    start: float
    end: float
    extent: float
    resels: float
    sign: int
    p: float


@dataclass(frozen=True)
class SPMResult:
    """Result of :func:`spm_ttest`.

    Attributes
    ----------
    t : ndarray, shape (Q,)
        The t statistic per node (a minus b).
    df : float
    fwhm : float
        Estimated smoothness [nodes].
    resels : float
        ``(Q - 1) / fwhm``.
    threshold : float
        Critical |t| at ``alpha``.
    alpha : float
    two_tailed : bool
    clusters : list of Cluster
    test : str
        ``"two-sample"`` or ``"paired"``.
    """

    t: np.ndarray
    df: float
    fwhm: float
    resels: float
    threshold: float
    alpha: float
    two_tailed: bool
    test: str
    clusters: list[Cluster] = field(default_factory=list)

    def significant(self) -> np.ndarray:
        """Mask of the nodes inside a significant cluster (``p < alpha``)."""
        q = np.arange(self.t.size)
        out = np.zeros(self.t.size, dtype=bool)
        for c in self.clusters:
            if c.p < self.alpha:
                out |= (q >= math.floor(c.start)) & (q <= math.ceil(c.end))
        return out

    def to_dict(self, percent: np.ndarray | None = None) -> dict:
        """JSON-ready summary; cluster ends also in ``percent`` of the cycle when given."""
        def pc(x: float) -> float | None:
            return None if percent is None else float(np.interp(x, np.arange(percent.size), percent))
        return {"test": self.test, "df": self.df, "fwhm_nodes": self.fwhm, "resels": self.resels,
                "threshold": self.threshold, "alpha": self.alpha, "two_tailed": self.two_tailed,
                "clusters": [{"start_node": c.start, "end_node": c.end, "start_percent": pc(c.start),
                              "end_percent": pc(c.end), "extent_nodes": c.extent,
                              "extent_resels": c.resels, "sign": c.sign, "p": c.p,
                              "significant": c.p < self.alpha} for c in self.clusters]}


def estimate_fwhm(residuals: np.ndarray) -> float:
    """Smoothness [nodes] of residual curves (J x Q), from their gradients along the nodes."""
    r = np.asarray(residuals, dtype=float)
    ssq = (r**2).sum(axis=0)
    dx = np.gradient(r, axis=1)
    v = (dx**2).sum(axis=0) / (ssq + np.finfo(float).eps)
    v = v[np.isfinite(v)]
    return float(1.0 / np.mean(np.sqrt(v / (4.0 * math.log(2.0)))))


def _ec(u: float, df: float, resels: float) -> tuple[float, float, float]:
    r0 = float(stats.t.sf(u, df))
    r1 = SQRT_4LN2 / (2 * math.pi) * (1 + u * u / df) ** (-(df - 1) / 2)
    return r0 + resels * r1, r0, r1


def critical_threshold(alpha: float, df: float, resels: float) -> float:
    """``u`` with ``1 - exp(-E(u)) = alpha`` (one tail)."""
    return float(optimize.brentq(lambda u: 1 - math.exp(-_ec(u, df, resels)[0]) - alpha, 0.0, 100.0,
                                 xtol=1e-14, rtol=1e-14))


def cluster_p(resels_k: float, u: float, df: float, resels: float) -> float:
    """One-tailed p of a cluster of ``resels_k`` resels above ``u``."""
    em, r0, r1 = _ec(u, df, resels)
    ek = r0 / r1
    beta = (special.gamma(1.5) / ek) ** 2
    return 1.0 - math.exp(-em * math.exp(-beta * resels_k**2))


def _clusters(z: np.ndarray, u: float) -> list[tuple[float, float]]:
    """Interpolated ends [nodes] of the runs of ``z > u``."""
    above = z > u
    out = []
    q = 0
    while q < z.size:
        if not above[q]:
            q += 1
            continue
        a = q
        while q + 1 < z.size and above[q + 1]:
            q += 1
        b = q
        start = a - (z[a] - u) / (z[a] - z[a - 1]) if a > 0 else float(a)
        end = b + (z[b] - u) / (z[b] - z[b + 1]) if b + 1 < z.size else float(b)
        out.append((float(start), float(end)))
        q += 1
    return out


def spm_ttest(a: np.ndarray, b: np.ndarray, paired: bool = False, alpha: float = 0.05,
              two_tailed: bool = True) -> SPMResult:
    """SPM{t} of condition ``a`` against ``b`` with random-field-theory inference.

    Parameters
    ----------
    a, b : ndarray, shape (J_a, Q) and (J_b, Q)
        Curves (e.g. EMG envelopes per gait cycle, 0-100 %).
    paired : bool
        Paired test on ``a - b`` (equal numbers of curves) instead of two-sample (pooled
        variance).
    alpha : float
        Significance level (0.05).
    two_tailed : bool
        Both signs of difference (default True).

    Returns
    -------
    SPMResult
    """
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    if a.ndim != 2 or b.ndim != 2 or a.shape[1] != b.shape[1]:
        raise MotionIdError(f"SPM: curves must be (cycles, nodes) arrays with the same nodes, got "
                            f"{a.shape} and {b.shape}")
    if a.shape[1] < 5:
        raise MotionIdError(f"SPM: need at least 5 nodes per curve, got {a.shape[1]}")
    if not (np.isfinite(a).all() and np.isfinite(b).all()):
        raise MotionIdError("SPM: curves hold non-finite values")
    if not 0 < alpha < 1:
        raise MotionIdError(f"SPM: alpha must be between 0 and 1, got {alpha}")
    if paired:
        if a.shape[0] != b.shape[0]:
            raise MotionIdError(f"SPM paired test: the conditions need equal numbers of cycles, got "
                                f"{a.shape[0]} and {b.shape[0]}")
        d = a - b
        n = d.shape[0]
        if n < 2:
            raise MotionIdError("SPM paired test: needs at least 2 pairs")
        res = d - d.mean(axis=0)
        df = n - 1
        with np.errstate(divide="ignore", invalid="ignore"):
            t = d.mean(axis=0) / (d.std(axis=0, ddof=1) / math.sqrt(n))
    else:
        na, nb = a.shape[0], b.shape[0]
        if na < 2 or nb < 2:
            raise MotionIdError(f"SPM: each condition needs at least 2 cycles, got {na} and {nb}")
        res = np.vstack([a - a.mean(axis=0), b - b.mean(axis=0)])
        df = na + nb - 2
        sp = np.sqrt((res**2).sum(axis=0) / df)
        with np.errstate(divide="ignore", invalid="ignore"):
            t = (a.mean(axis=0) - b.mean(axis=0)) / (sp * math.sqrt(1 / na + 1 / nb))
    if not np.isfinite(t).all():
        raise MotionIdError("SPM: zero variance at some node (identical curves?)")
    fwhm = estimate_fwhm(res)
    resels = (t.size - 1) / fwhm
    tail = alpha / 2 if two_tailed else alpha
    u = critical_threshold(tail, df, resels)
    clusters = []
    for sign in ((1, -1) if two_tailed else (1,)):
        for s, e in _clusters(sign * t, u):
            p = cluster_p((e - s) / fwhm, u, df, resels)
            clusters.append(Cluster(s, e, e - s, (e - s) / fwhm, sign,
                                    min(1.0, 2 * p) if two_tailed else p))
    clusters.sort(key=lambda c: c.start)
    return SPMResult(t, float(df), fwhm, resels, u, alpha, two_tailed,
                     "paired" if paired else "two-sample", clusters)
