"""How far to trust an identification: the figures a reviewer asks for, for any family.

:func:`diagnose` gives, for the best start of an :class:`~motionid.core.identification.
Identification`:

* the variance of the measured angles the model explains, per tracked angle
  (``1 - SSE / SST``; 1 is a perfect fit, 0 no better than the angle's mean, below 0 worse);
* the parameters that ended at or within :data:`NEAR_BOUND` of the width of their bounds of a
  bound (the optimum may lie beyond it);
* how the agreeing starts spread: how many of the successful starts agree and the parameter
  that varies most among them;
* the family's verdict on the closed loop (standing: ``"stable"`` or ``"unstable"`` from the
  upright eigenvalues, :func:`eigenvalue_verdict`), read from the problem's ``result_fields``,
  and where the family gives it (standing) the closed loop along the fitted states
  (``fitted_modes``, :func:`motionid.standing.stability.fitted_modes`);
* ``warnings``: one sentence each for what should stop a reader from taking the numbers as they
  are (a joint explained below :data:`EXPLAINED_WARNING`, a parameter at a bound, agreeing
  starts spread beyond :data:`SPREAD_WARNING`, an unstable closed loop, modes along the fitted
  states faster than the collocation resolves).

A fit with the platform acceleration's sign flipped, for example, drives the body the wrong way:
the optimizer follows the data with the references and lets the hip be, so the hip's explained
variance is far below the ankle's and a warning names it.
"""

from __future__ import annotations

from typing import Any

import numpy as np

#: A parameter within this fraction of its bounds' width of a bound is reported "at the bound".
NEAR_BOUND = 1e-3
#: A tracked angle whose explained variance is below this fraction is warned about.
EXPLAINED_WARNING = 0.5
#: Agreeing starts whose parameters spread more than this [% of the mean] are warned about.
SPREAD_WARNING = 5.0


def variance_explained(problem: Any, solution: Any) -> dict[str, float | None]:
    """``1 - SSE / SST`` of each tracked angle of ``solution`` (pooled over its episodes).

    Parameters
    ----------
    problem
        The family's problem: ``tracked`` names, ``measured`` ``(N, n_tracked)`` [rad] and
        ``tracking_errors(states)`` ``(episodes, N, n_tracked)`` [rad].
    solution : Solution
        A start with its state trajectory.

    Returns
    -------
    dict
        ``{angle: fraction}``; None for an angle that does not vary in the data (a channel
        the recording does not hold, such as the trunk of a walk without it).
    """
    err = np.asarray(problem.tracking_errors(solution.states), dtype=float)
    measured = np.asarray(problem.measured, dtype=float)
    sst = np.sum((measured - measured.mean(axis=0)) ** 2, axis=0)
    sse = np.mean(np.sum(err ** 2, axis=1), axis=0)
    return {name: float(1.0 - sse[i] / sst[i]) if sst[i] > 0 else None
            for i, name in enumerate(problem.tracked)}


def parameters_at_bounds(names: tuple[str, ...], lower: np.ndarray, upper: np.ndarray,
                         values: dict[str, float], tolerance: float = NEAR_BOUND
                         ) -> list[dict[str, Any]]:
    """The parameters at or within ``tolerance`` x (upper - lower) of a bound.

    Returns
    -------
    list of dict
        ``{"parameter", "bound": "lower" | "upper", "value", "limit"}`` (SI units), in
        parameter order; a parameter whose bounds coincide (held fixed) is not listed.
    """
    out = []
    for name, lo, hi in zip(names, np.asarray(lower, float), np.asarray(upper, float),
                            strict=True):
        width = hi - lo
        if not width > 0:
            continue
        v = float(values[name])
        for side, limit in (("lower", lo), ("upper", hi)):
            if abs(v - limit) <= tolerance * width:
                out.append({"parameter": name, "bound": side, "value": v, "limit": float(limit)})
    return out


def eigenvalue_verdict(eigenvalues: list[list[float]] | None) -> str | None:
    """``"stable"`` when every eigenvalue ``[real, imag]`` [1/s] has a negative real part,
    ``"unstable"`` otherwise, None without eigenvalues."""
    if not eigenvalues:
        return None
    return "stable" if max(re for re, _ in eigenvalues) < 0 else "unstable"


def start_spread(spread: dict[str, dict[str, float]], agreeing: int, successful: int,
                 total: int) -> dict[str, Any]:
    """The agreement of the starts: counts and the parameter that spreads most [% of mean]."""
    finite = {n: s["percent"] for n, s in spread.items() if np.isfinite(s.get("percent", np.nan))}
    worst = max(finite, key=finite.get) if finite else None
    return {"agreeing": agreeing, "successful": successful, "starts": total,
            "largest_percent": finite.get(worst) if worst else None, "parameter": worst}


def diagnose(identification: Any) -> dict[str, Any]:
    """The trust figures of an identification's best start (see the module docstring).

    Parameters
    ----------
    identification : Identification
        Its ``problem`` (``controller``, ``lower``, ``upper`` and what
        :func:`variance_explained` reads), ``starts``, ``best``, ``agreeing_starts``,
        ``spread`` and ``family_fields`` (standing: ``upright_verdict``).

    Returns
    -------
    dict
        ``variance_explained``, ``at_bounds``, ``starts`` (:func:`start_spread`),
        ``closed_loop`` (the family's verdict or None), ``fitted_modes`` (the family's, or
        None) and ``warnings`` (list of str);
        ``{"warnings": ["every start failed"], ...}`` without a successful start.
    """
    ident = identification
    pb, best = ident.problem, ident.best
    ok = sum(1 for s in ident.starts if s.success)
    spread = start_spread(ident.spread, ident.agreeing_starts, ok, len(ident.starts))
    if best is None:
        return {"variance_explained": None, "at_bounds": [], "starts": spread,
                "closed_loop": None, "warnings": ["every start failed: there is no result"]}
    explained = variance_explained(pb, best)
    names = tuple(pb.controller.parameter_names)  # bounds may go on past the law's parameters
    at = parameters_at_bounds(names, np.asarray(pb.lower)[:len(names)],
                              np.asarray(pb.upper)[:len(names)], best.parameters)
    verdict = ident.family_fields.get("upright_verdict")
    warnings = [f"the model explains {100 * v:.0f} % of the {name} angle's variance (below "
                f"{100 * EXPLAINED_WARNING:.0f} %): check the window, the platform's sign and "
                "the law" for name, v in explained.items()
                if v is not None and v < EXPLAINED_WARNING]
    warnings += [f"{a['parameter']} = {a['value']:.4g} is at its {a['bound']} bound "
                 f"{a['limit']:.4g}: the optimum may lie beyond it" for a in at]
    if spread["agreeing"] > 1 and (spread["largest_percent"] or 0) > SPREAD_WARNING:
        warnings.append(f"the agreeing starts spread {spread['largest_percent']:.1f} % in "
                        f"{spread['parameter']}: the data determine it poorly")
    if ident.agreeing_starts < 2 and len(ident.starts) > 1:
        warnings.append(f"only {ident.agreeing_starts} of {len(ident.starts)} starts reached "
                        "the best objective: it may not be the global optimum")
    if verdict == "unstable":
        warnings.append("the identified closed loop is unstable at upright")
    modes = ident.family_fields.get("fitted_modes")
    if modes and modes["beyond_resolution_fraction"] > 0:
        warnings.append(
            f"along the fitted states the closed loop has modes up to {modes['max_real']:+.0f} /s "
            f"(beyond 1/h = {modes['resolved_rate']:.0f} /s at "
            f"{100 * modes['beyond_resolution_fraction']:.1f} % of the intervals), faster than "
            "the collocation resolves: the fit may rest on the discretization; simulate the "
            "law forward or use more nodes per second")
    return {"variance_explained": explained, "at_bounds": at, "starts": spread,
            "closed_loop": verdict, "fitted_modes": modes, "warnings": warnings}


def format_diagnostics(d: dict[str, Any]) -> list[str]:
    """Lines for a summary: explained variance, the closed-loop verdict, then the warnings."""
    lines = []
    if d.get("variance_explained"):
        lines.append("variance explained: " + ", ".join(
            f"{k} {100 * v:.1f} %" if v is not None else f"{k} (constant in the data)"
            for k, v in d["variance_explained"].items()))
    if d.get("closed_loop"):
        lines.append(f"closed loop at upright: {d['closed_loop']}")
    if d.get("fitted_modes"):
        m = d["fitted_modes"]
        lines.append(f"closed loop along the fitted states: unstable at "
                     f"{100 * m['unstable_fraction']:.0f} % of the intervals, largest real part "
                     f"{m['max_real']:+.2f} /s")
    lines += [f"warning: {w}" for w in d.get("warnings", [])]
    return lines
