"""Figures of a study (the source's chapter V): fit RMS by controller type as box plots (like its
Fig. 25), normalized gains per participant and trial (like its Figs. 26-28), and measured vs
model traces of each problem's best start.

Inputs are the tables of :mod:`motionid.study.summary`; angles are shown in degrees.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
from matplotlib.figure import Figure

from motionid.report.figure import save_figure, subplots

#: Units whose parameters the gain figures show (gains and delays).
GAIN_UNITS = {"N m/rad": "N m/rad", "N m s/rad": "N m s/rad", "s": "s"}
MAX_GAIN_PANELS = 16
#: Units of the parameters that are normalized to the reference person (the rest as identified).
NORMALIZED_UNITS = ("N m/rad", "N m s/rad")


def plot_fit_boxes(problems: pd.DataFrame, path: str | Path, title: str | None = None) -> Path:
    """Box plots per tracked joint: the recorded motion's RMS, then the fit RMS of each
    controller type across problems (best start of each) [deg].

    Parameters
    ----------
    problems : DataFrame
        :func:`motionid.study.summary.problem_table`.
    path : str or Path
        PNG file to write.
    title : str, optional
        Figure title.
    """
    joints = [c[len("data_rms_"):-len("_deg")] for c in problems.columns if c.startswith("data_rms_")]
    labels = list(dict.fromkeys(problems["controller"]))
    width = max(4.0, 1.1 * (len(labels) + 1)) * len(joints)
    fig, axes = subplots(1, len(joints), figsize=(width, 4.0), squeeze=False)
    rng = np.random.default_rng(0)  # jitter of the points only
    for ax, j in zip(axes[0], joints, strict=True):
        data = problems.drop_duplicates(["recording", "window"])[f"data_rms_{j}_deg"].to_numpy()
        groups = [data] + [problems.loc[problems["controller"] == lab, f"rms_{j}_deg"].dropna().to_numpy()
                           for lab in labels]
        names = ["data"] + labels
        keep = [i for i, g in enumerate(groups) if g.size]
        ax.boxplot([groups[i] for i in keep], tick_labels=[names[i] for i in keep], widths=0.6,
                   medianprops={"color": "tab:red"})
        for pos, i in enumerate(keep, start=1):
            g = groups[i]
            ax.plot(pos + rng.uniform(-0.12, 0.12, g.size), g, "o", ms=3, color="0.35", alpha=0.7)
        ax.set_ylabel(f"{j} RMS [deg]")
        ax.set_title(f"{j}: recorded motion and fit error")
        ax.set_ylim(bottom=0)
        ax.grid(axis="y", alpha=0.3)
    fig.suptitle(title or "Fit RMS by controller type (best start of each problem)")
    return save_figure(fig, path)


def plot_study_gains(gains: pd.DataFrame, controller: str, path: str | Path,
                     title: str | None = None) -> Path | None:
    """Normalized gains (and delays) of one controller per participant, one marker per trial;
    error bars: std over the starts that agree with the best. None if nothing to show.

    Parameters
    ----------
    gains : DataFrame
        :func:`motionid.study.summary.gains_table`.
    controller : str
        Controller label.
    path : str or Path
        PNG file to write.
    title : str, optional
        Figure title.
    """
    g = gains[(gains["controller"] == controller) & gains["unit"].isin(list(GAIN_UNITS))]
    params = list(dict.fromkeys(g["parameter"]))
    if not params or len(params) > MAX_GAIN_PANELS:
        return None
    episodes = sorted(g["episodes"].unique())
    participants = sorted(g["participant"].unique(), key=_natural)
    trials = sorted(g["trial"].unique(), key=_natural)
    ncol = min(4, len(params))
    nrow = -(-len(params) // ncol)
    fig, axes = subplots(nrow, ncol, figsize=(3.3 * ncol, 2.7 * nrow),
                             squeeze=False)
    markers = "osD^v<>p*h"
    x = np.arange(len(participants))
    series = [(t, e) for e in episodes for t in trials]
    width = 0.6 / max(1, len(series))
    for ax, name in zip(axes.flat, params, strict=False):
        sub = g[g["parameter"] == name]
        unit = sub["unit"].iloc[0]
        for k, (t, e) in enumerate(series):
            s = sub[(sub["trial"] == t) & (sub["episodes"] == e)]
            pos = [participants.index(p) for p in s["participant"]]
            label = f"trial {t}" + (f", {e} episodes" if len(episodes) > 1 else "")
            ax.errorbar(np.asarray(pos) + (k - (len(series) - 1) / 2) * width, s["normalized"],
                        yerr=s["normalized_std"], fmt=markers[k % len(markers)], ms=4, capsize=2,
                        label=label)
        ax.axhline(0.0, color="0.7", lw=0.6)
        ax.set_xticks(x, participants)
        ax.set_title(name, fontsize=9)
        ax.set_ylabel(f"normalized [{unit}]" if unit in NORMALIZED_UNITS else f"[{unit}]",
                      fontsize=8)
        ax.set_xlabel("participant", fontsize=8)
    for ax in list(axes.flat)[len(params):]:
        ax.axis("off")
    handles, labels = axes.flat[0].get_legend_handles_labels()
    if handles:
        fig.legend(handles, labels, loc="outside lower center", ncol=min(6, len(labels)), frameon=False)
    fig.suptitle(title or f"Identified {controller.upper()} gains, normalized to 70 kg and 1.75 m")
    return save_figure(fig, path)


def _natural(s: str):
    """Sort "2" before "10"."""
    return (0, int(s), "") if str(s).isdigit() else (1, 0, str(s))


#: Problems per figure of measured vs model traces.
FITS_PER_FIGURE = 8


def study_fits_figure(entries: list[dict], title: str | None = None) -> Figure:
    """Measured vs model angles [deg] of the best start of each problem: one row per problem,
    one column per tracked joint, each panel titled with its RMS error.

    Parameters
    ----------
    entries : list of dict
        ``{"label": str, "fit": record's fit (time [s], measured and model [rad] by joint)}``.
    title : str, optional
        Figure title.
    """
    joints = list(entries[0]["fit"]["measured"])
    fig = Figure(figsize=(12, 0.9 + 1.7 * len(entries)), layout="constrained")
    axes = fig.subplots(len(entries), len(joints), squeeze=False)
    for row, entry in zip(axes, entries, strict=True):
        fit = entry["fit"]
        t = np.asarray(fit["time"])
        for ax, j in zip(row, joints, strict=True):
            meas = np.degrees(np.asarray(fit["measured"][j]))
            model = np.degrees(np.asarray(fit["model"][j]))
            ax.plot(t, meas, color="k", lw=0.6, label="measured")
            ax.plot(t, model, color="tab:red", lw=0.6, label="model")
            rms = float(np.sqrt(np.mean((model - meas) ** 2)))
            ax.set_title(f"{entry['label']}: {j}, RMS {rms:.2f}°", fontsize=8, loc="left")
            ax.tick_params(labelsize=7)
            ax.margins(x=0)
            ax.grid(alpha=0.25)
        row[0].set_ylabel("angle [deg]", fontsize=8)
    for ax in axes[-1]:
        ax.set_xlabel("time [s]", fontsize=8)
    handles, labels = axes[0, 0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="outside upper right", ncol=2, frameon=False, fontsize=8)
    fig.suptitle(title or "Measured vs model, best start of each problem", fontsize=11,
                 x=0.01, ha="left")
    return fig


def plot_study_fits(entries: list[dict], path: str | Path, title: str | None = None) -> Path:
    """Write :func:`study_fits_figure` as a PNG to ``path`` and return the path."""
    return save_figure(study_fits_figure(entries, title), path)
