"""The gains figure: identified stiffness and damping gains of one or more results.

Stiffness (N m/rad) and damping (N m s/rad) gains are on panels of their own, one column per
result, so the smaller damping gains and their error bars can be read. Error bars are the
parameters' standard errors where a result carries ``standard_errors`` (``{name: value}``), else
the standard deviation over the starts that agree with the best (``spread``); the legend says
which. Reference values are drawn as markers: the source's published values (a result's
``source_det``, the demo's real-data problems) and the known controller of synthetic data.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.figure import Figure

from motionid.report.figure import save_figure

#: Panels: (unit, row title).
GAIN_KINDS = (("N m/rad", "stiffness"), ("N m s/rad", "damping"))
SOURCE_LABEL = "source (Wang 2020, deterministic)"


def error_bars(result: Mapping[str, Any], names: list[str]) -> tuple[np.ndarray, str]:
    """One-sigma error bars of ``names`` and what they are: the standard errors when the result
    has them, else the spread over agreeing starts."""
    se = result.get("standard_errors") or {}
    if se and all(n in se for n in names):
        return np.array([se[n] for n in names], dtype=float), "±1 standard error"
    spread = result.get("spread") or {}
    return (np.array([spread.get(n, {}).get("std", 0.0) for n in names], dtype=float),
            "±1 std over agreeing starts")


def gains_figure(results: Mapping[str, Mapping[str, Any]],
                 truth: Mapping[str, Mapping[str, float]] | None = None,
                 source: Mapping[str, Mapping[str, float]] | None = None,
                 title: str | None = None) -> Figure:
    """Identified gains, one column per result, stiffness above damping.

    Parameters
    ----------
    results : dict
        ``{label: result dict}`` (results whose law has no such gains get an empty panel).
    truth : dict, optional
        ``{label: {parameter: true value}}`` (synthetic data), drawn as black bars.
    source : dict, optional
        ``{label: {parameter: published value}}``; default: each result's ``source_det``.
    title : str, optional
        Figure title.
    """
    labels = list(results)
    source = source if source is not None else {
        k: r["source_det"] for k, r in results.items() if r.get("source_det")}
    heights = []
    for _unit, _kind in GAIN_KINDS:
        heights.append(max(1, max(len(_names(r, _unit)) for r in results.values())))
    fig = Figure(figsize=(3.6 * len(labels) + 0.6, 1.6 + 0.42 * sum(heights) + 1.2),
                 layout="constrained")
    axes = fig.subplots(len(GAIN_KINDS), len(labels), squeeze=False,
                        gridspec_kw={"height_ratios": [h + 1.5 for h in heights]})
    what = set()
    for col, label in enumerate(labels):
        res = results[label]
        for row, (unit, kind) in enumerate(GAIN_KINDS):
            ax = axes[row, col]
            names = _names(res, unit)
            if not names:
                ax.axis("off")
                continue
            vals = np.array([res["parameters"][n] for n in names])
            err, kind_of_err = error_bars(res, names)
            what.add(kind_of_err)
            y = np.arange(len(names))
            ax.barh(y, vals, xerr=err, height=0.6, color="tab:blue" if row == 0 else "tab:orange",
                    error_kw={"capsize": 3, "lw": 1}, label="identified")
            for ref, style in ((truth or {}).get(label), ("k", "|", "true value")), (
                    source.get(label), ("tab:green", "D", SOURCE_LABEL)):
                if ref:
                    rv = np.array([ref.get(n, np.nan) for n in names], dtype=float)
                    ax.plot(rv, y, ls="none", color=style[0], marker=style[1],
                            ms=14 if style[1] == "|" else 5, mew=2, label=style[2])
            ax.set_yticks(y, names, fontsize=8)
            ax.invert_yaxis()
            ax.axvline(0, color="0.5", lw=0.5)
            ax.grid(axis="x", alpha=0.3)
            ax.set_xlabel(f"{kind} [{unit.replace(' ', '·')}]", fontsize=9)
            if row == 0:
                starts = res.get("starts") or []
                ax.set_title(f"{label}\n{res.get('agreeing_starts', '?')}/{len(starts)} starts "
                             "agree", fontsize=10)
    handles: dict[str, Any] = {"identified": None}
    for ax in axes.flat:
        for h, lab in zip(*ax.get_legend_handles_labels(), strict=True):
            if handles.get(lab) is None:
                handles[lab] = h
    handles = {k: h for k, h in handles.items() if h is not None}
    if handles:
        fig.legend(list(handles.values()), list(handles), loc="outside lower center",
                   ncol=len(handles), frameon=False, fontsize=9)
    fig.suptitle(title or f"Identified gains (error bars: {', '.join(sorted(what)) or 'none'})",
                 fontsize=11)
    return fig


def _names(result: Mapping[str, Any], unit: str) -> list[str]:
    units = result.get("parameter_units") or {}
    return [n for n in (result.get("parameters") or {}) if units.get(n) == unit]


def plot_standing_gains(results: Mapping[str, Mapping[str, Any]], path: str | Path,
                        truth: Mapping[str, Mapping[str, float]] | None = None,
                        source: Mapping[str, Mapping[str, float]] | None = None) -> Path:
    """Write :func:`gains_figure` as a PNG to ``path`` and return the path."""
    return save_figure(gains_figure(results, truth, source), path, dpi=120)
