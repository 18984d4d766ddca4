"""Figure of the synthetic validation study: bias and spread per parameter vs data length."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import matplotlib
import numpy as np

from motionid.report.figure import save_figure, subplots


def plot_validation(summary: dict[str, Any], path: str | Path) -> Path:
    """Bias and spread [% of true] of every identified parameter against data length [s].

    Parameters
    ----------
    summary : dict
        Output of :func:`motionid.standing.validation.run_standing_validation`.
    path : str or Path
        PNG file to write.
    """
    lengths = np.asarray(summary["lengths"])
    fig, axes = subplots(1, 2, figsize=(13, 5.2))
    cmap = matplotlib.colormaps["tab20"]
    for i, name in enumerate(summary["true"]):
        style = {"color": cmap(i % 20), "marker": "o", "ms": 4, "lw": 1.2,
                 "ls": "--" if name.startswith("kpass") else "-"}
        axes[0].plot(lengths, summary["bias_percent"][name], label=name, **style)
        axes[1].plot(lengths, summary["spread_percent"][name], **style)
    for ax, label, ref in ((axes[0], "bias [% of true]", 2.5), (axes[1], "spread [% of true]", 10)):
        ax.axhline(ref, color="0.5", lw=0.8, ls=":")
        ax.set_xlabel("data length [s]")
        ax.set_ylabel(label)
        ax.set_xticks(lengths)
        ax.grid(alpha=0.3)
    axes[0].axhline(-2.5, color="0.5", lw=0.8, ls=":")
    axes[0].legend(fontsize=7, ncol=2, title="dashed: passive stiffness", title_fontsize=7)
    fig.suptitle(f"FPDTD recovered from synthetic data: {summary['realizations']} sensor-noise "
                 f"realizations, {summary['starts']} starts each (dotted: source's 2.5 % / 10 %)",
                 fontsize=11)
    return save_figure(fig, path)
