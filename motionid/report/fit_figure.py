"""The fit figure: measured vs model joint angles over the whole window, with a detail.

Each joint's panel states its RMS error [deg] and the variance it explains [%] over the span
shown (:func:`~motionid.core.fit_table.fit_statistics`); the input (platform acceleration or
belt velocity) is the top panel. The left column shows the whole span; a right column repeats a
shorter stretch of it (shaded on the left) so the traces can be told apart.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.figure import Figure

from motionid.core.fit_table import fit_columns, fit_statistics, tracked_joints
from motionid.errors import MotionIdError
from motionid.report.figure import save_figure

INPUT_LABELS = {"platform_acceleration": "platform\nacceleration [m/s²]",
                "belt_velocity": "belt velocity [m/s]"}


def fit_figure(result: Mapping[str, Any], *, window: tuple[float, float] | None = None,
               detail: float | None = 10.0, title: str | None = None) -> Figure:
    """Measured vs model angles [deg] and the input, over the fit (or ``window``).

    Parameters
    ----------
    result : dict
        A result dictionary with a trajectory (``Identification.to_dict()``, a result file).
    window : (float, float), optional
        Part of the fit to show [s] (default: all of it); the title says which part.
    detail : float, optional
        Length of the detail column [s], centred in the span shown (default 10 s; None or a
        span shorter than twice it: no detail column).
    title : str, optional
        Figure title (default: the law and the span).
    """
    cols = fit_columns(result)
    t = cols["time"][0]
    lo, hi = (float(t[0]), float(t[-1])) if window is None else map(float, window)
    keep = (t >= lo - 1e-9) & (t <= hi + 1e-9)
    if keep.sum() < 2:
        raise MotionIdError(f"window {lo:g}...{hi:g} s holds fewer than two nodes of the fit "
                            f"({t[0]:g}...{t[-1]:g} s)")
    joints = tracked_joints(result)
    inputs = [c for c in INPUT_LABELS if c in cols]
    stats = fit_statistics(result, window=(lo, hi))
    zoom = detail is not None and detail > 0 and hi - lo >= 2 * detail
    rows = len(inputs) + len(joints)
    fig = Figure(figsize=(12 if zoom else 10, 1.3 + 2.0 * rows), layout="constrained")
    axes = fig.subplots(rows, 2 if zoom else 1, sharex="col", sharey="row", squeeze=False,
                        gridspec_kw={"width_ratios": [3, 1]} if zoom else None)
    span = (0.5 * (lo + hi - detail), 0.5 * (lo + hi + detail)) if zoom else None
    for r, c in enumerate(inputs):
        for k, ax in enumerate(axes[r]):
            sel = keep if k == 0 else _within(t, span)
            ax.plot(t[sel], cols[c][0][sel], color="0.35", lw=0.6)
        axes[r, 0].set_ylabel(INPUT_LABELS[c], fontsize=9)
    for r, j in enumerate(joints, start=len(inputs)):
        meas, model = (np.degrees(cols[f"{j}_{s}"][0]) for s in ("measured", "model"))
        for k, ax in enumerate(axes[r]):
            sel = keep if k == 0 else _within(t, span)
            ax.plot(t[sel], meas[sel], color="k", lw=0.7, label="measured")
            ax.plot(t[sel], model[sel], color="tab:red", lw=0.7, label="model")
        s = stats[j]
        axes[r, 0].set_title(f"{j}: RMS error {s['rms_deg']:.3f}°, variance explained "
                             f"{s['variance_explained_percent']:.1f} %", loc="left", fontsize=10)
        axes[r, 0].set_ylabel(f"{j} angle [deg]", fontsize=9)
    for ax in axes.flat:
        ax.grid(alpha=0.25)
        ax.margins(x=0)
    axes[-1, 0].set_xlabel("time [s]")
    if zoom:
        for ax in axes[:, 0]:
            ax.axvspan(*span, color="tab:blue", alpha=0.08, lw=0)
        axes[0, 1].set_title(f"detail: {span[0]:.4g}-{span[1]:.4g} s (shaded)", fontsize=10)
        axes[-1, 1].set_xlabel("time [s]")
    handles, labels = axes[-1, 0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="outside upper right", ncol=2, frameon=False)
    whole = window is None or (lo <= t[0] + 1e-9 and hi >= t[-1] - 1e-9)
    part = f"{lo:.4g}-{hi:.4g} s" + ("" if whole else f" of the fit's {t[0]:.4g}-{t[-1]:.4g} s")
    episodes = (result.get("problem") or {}).get("episodes", 1)
    if episodes and episodes > 1:
        part += f", episode 1 of {episodes}"
    fig.suptitle(title or f"{str(result.get('controller', '')).upper()} fit, {part}: "
                 "measured vs model", x=0.01, ha="left")
    return fig


def _within(t: np.ndarray, span: tuple[float, float]) -> np.ndarray:
    return (t >= span[0]) & (t <= span[1])


def plot_fit(result: Mapping[str, Any], path: str | Path, title: str | None = None,
             window: tuple[float, float] | None = None, detail: float | None = 10.0) -> Path:
    """Write :func:`fit_figure` as a PNG to ``path`` and return the path."""
    return save_figure(fit_figure(result, window=window, detail=detail, title=title), path,
                       dpi=120)
