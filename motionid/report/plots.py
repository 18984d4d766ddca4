"""Figures a person looks at: measured vs model angles, identified gains with their spread.

Angles are shown in degrees (labelled); everything else stays SI.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

DEG = 180.0 / np.pi


def plot_fit(result: dict[str, Any], path: str | Path, title: str | None = None,
             seconds: float | None = 20.0) -> Path:
    """Measured vs identified-model joint angles over time, and the platform input.

    Parameters
    ----------
    result : dict
        An identification result (``Identification.to_dict()`` or its JSON) with a trajectory.
    path : str or Path
        PNG file to write.
    title : str, optional
        Figure title.
    seconds : float, optional
        Show only the first ``seconds`` of the window (None: all).
    """
    traj = result["trajectory"]
    t = np.asarray(traj["time"])
    end = t[-1] if seconds is None else t[0] + seconds
    keep = t <= end
    tracked = result["problem"]["tracked"]
    fig, axes = plt.subplots(len(tracked) + 1, 1, figsize=(10, 2.4 * (len(tracked) + 1)),
                             sharex=True, constrained_layout=True)
    acc = np.asarray(traj["platform_acceleration_interval_mean"])
    tm = 0.5 * (t[1:] + t[:-1])
    axes[0].plot(tm[tm <= end], acc[tm <= end], color="0.3", lw=0.8)
    axes[0].set_ylabel("platform\nacceleration [m/s²]")
    for ax, j in zip(axes[1:], tracked, strict=True):
        meas = np.asarray(traj[f"measured_{j}"]) * DEG
        model = np.asarray(traj[j]) * DEG
        ax.plot(t[keep], meas[keep], color="k", lw=1.0, label="measured")
        ax.plot(t[keep], model[keep], color="tab:red", lw=1.0, ls="--", label="model")
        rms = result["rms_deg"][j]
        ax.set_ylabel(f"{j} angle [deg]")
        ax.text(0.01, 0.95, f"RMS error {rms:.3f}°", transform=ax.transAxes, va="top")
        ax.legend(loc="upper right", frameon=False)
    axes[-1].set_xlabel("time [s]")
    fig.suptitle(title or f"{result['controller'].upper()} controller: measured vs model")
    path = Path(path)
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def plot_standing_gains(results: dict[str, dict[str, Any]], path: str | Path,
                        truth: dict[str, dict[str, float]] | None = None) -> Path:
    """Identified gains with the spread over agreeing starts (error bars: one std).

    Parameters
    ----------
    results : dict
        ``{label: result dict}``; every parameter whose name starts with ``kp`` or ``kd`` is shown.
    path : str or Path
        PNG file to write.
    truth : dict, optional
        ``{label: {parameter: true value}}`` drawn as markers for synthetic data.
    """
    labels = list(results)
    fig, axes = plt.subplots(1, len(labels), figsize=(4.2 * len(labels), 3.8),
                             constrained_layout=True, squeeze=False)
    for ax, label in zip(axes[0], labels, strict=True):
        res = results[label]
        names = [n for n in res["parameters"] if n.startswith(("kp", "kd"))]
        vals = np.array([res["parameters"][n] for n in names])
        err = np.array([res["spread"].get(n, {}).get("std", 0.0) for n in names])
        y = np.arange(len(names))
        ax.barh(y, vals, xerr=err, color=["tab:blue" if n.startswith("kp") else "tab:orange"
                                          for n in names], capsize=3)
        if truth and label in truth:
            tv = [truth[label].get(n, np.nan) for n in names]
            ax.plot(tv, y, "k|", ms=14, mew=2, label="true value")
            ax.legend(loc="lower right", frameon=False)
        ax.set_yticks(y, names)
        ax.invert_yaxis()
        ax.axvline(0, color="0.5", lw=0.5)
        ax.set_xlabel("gain [N·m/rad (kp), N·m·s/rad (kd)]")
        ax.set_title(f"{label}\n{res['agreeing_starts']}/{len(res['starts'])} starts agree",
                     fontsize=10)
    path = Path(path)
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path
