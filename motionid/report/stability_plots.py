"""Figure of a practical-stability evaluation: stable shares over the grid, example runs."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from motionid.report.figure import save_figure

DEG = 180.0 / np.pi


def plot_stability(report, path: str | Path, title: str | None = None) -> Path:
    """Eigenvalue- and simulation-stable shares over the (ankle, hip) angle grid, and example
    forward simulations from grid points against the held-out data.

    Parameters
    ----------
    report : StabilityReport
        Output of :func:`motionid.standing.practical_stability.evaluate_stability`.
    path : str or Path
        PNG file to write.
    """
    grid, n_x = report.grid, report.grid.shape[1]
    k = int(round(grid.shape[0] ** (1 / n_x)))
    shape = (k,) * n_x
    eig = report.eigen_stable.reshape(shape).mean(axis=tuple(range(2, n_x))) * 100
    fwd = report.forward_stable.reshape(shape).mean(axis=tuple(range(2, n_x))) * 100
    qa = np.linspace(*report.ranges[0], k) * DEG
    qh = np.linspace(*report.ranges[1], k) * DEG
    fig = Figure(figsize=(13, 7.5), layout="constrained")
    gs = fig.add_gridspec(2, 3)
    d = report.to_dict()
    for col, (share, label, pct) in enumerate([
            (eig, "eigenvalues in the left half plane", d["eigen_stable_percent"]),
            (fwd, "practically stable in simulation", d["forward_stable_percent"])]):
        ax = fig.add_subplot(gs[0, col])
        im = ax.pcolormesh(qh, qa, share, vmin=0, vmax=100, cmap="viridis", shading="nearest")
        ax.set_xlabel("hip angle at start [deg]")
        ax.set_ylabel("ankle angle at start [deg]")
        ax.set_title(f"{label}\n{pct:.1f} % of {d['grid_points']} points", fontsize=10)
        fig.colorbar(im, ax=ax, label="% of start rates")
    ax = fig.add_subplot(gs[0, 2])
    finite = np.isfinite(report.max_real)
    ax.hist(report.max_real[finite], bins=60, color="0.4")
    ax.axvline(0, color="tab:red", lw=1)
    ax.set_xlabel("largest real part of the eigenvalues [1/s]")
    ax.set_ylabel("grid points")
    ex = report.examples
    ax = fig.add_subplot(gs[1, :])
    ax.plot(ex["reference_time"], ex["reference"][:, 0] * DEG, color="k", lw=1.2,
            label=f"held-out data ({ex['joints'][0]})")
    for i in range(ex["states"].shape[1]):
        ax.plot(ex["time"], ex["states"][:, i, 0] * DEG, lw=0.8, alpha=0.8,
                label="simulations from grid points" if i == 0 else None)
    ax.set_xlabel("time [s]")
    ax.set_ylabel(f"{ex['joints'][0]} angle [deg]")
    ax.legend(loc="upper right", fontsize=8)
    fig.suptitle(title or "Practical stability", fontsize=12)
    return save_figure(fig, path)
