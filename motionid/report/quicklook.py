"""Quick-look figure of a lab file: markers (with their gaps), forces and other channels."""

from __future__ import annotations

from pathlib import Path

from motionid.report.figure import save_figure, subplots


def plot_quicklook(table, path: str | Path, gaps=None, max_lines: int = 12) -> Path:
    """One figure: marker heights [m] with gaps shaded, forces [N], other channels.

    Parameters
    ----------
    table : motionid.io.SignalTable
        The data.
    path : str or Path
        PNG to write.
    gaps : list of motionid.lab.markers.MarkerGaps, optional
        Gap report; gaps are shaded on the marker panel.
    max_lines : int
        Most curves per panel.
    """
    t = table.time
    panels = []
    markers = table.markers[:max_lines]
    if markers:
        panels.append(("markers: vertical [m]", [
            (m, table.data.get(f"{m}.PosY", table.marker(m)[:, -1])) for m in markers]))
    forces = [c for c in table.columns if table.units.get(c) == "N"][:max_lines]
    if forces:
        panels.append(("forces [N]", [(c, table.data[c]) for c in forces]))
    rest = [c for c in table.columns if not c.endswith((".PosX", ".PosY", ".PosZ"))
            and c not in forces and c != "FrameNumber"][:max_lines]
    if rest:
        panels.append(("other channels", [(f"{c} [{table.units.get(c, '?')}]", table.data[c])
                                          for c in rest]))
    if not panels:
        panels.append(("(no channels)", []))
    fig, axes = subplots(len(panels), 1, figsize=(10, 2.6 * len(panels)), sharex=True,
                         squeeze=False)
    for ax, (title, curves) in zip(axes[:, 0], panels, strict=True):
        for label, y in curves:
            ax.plot(t, y, lw=0.8, label=label)
        ax.set_ylabel(title)
        if curves:
            ax.legend(fontsize=6, ncol=4, loc="upper right")
    if gaps and markers:
        ax = axes[0, 0]
        for rep in gaps:
            for start, n in rep.gaps:
                ax.axvspan(t[start], t[min(start + n, t.size - 1)], color="red", alpha=0.15)
    axes[-1, 0].set_xlabel("time [s]")
    fig.suptitle(f"{Path(table.source).name}: {t.size} samples, {table.rate_hz:.4g} Hz, "
                 f"{table.duration:.3g} s")
    return save_figure(fig, path)

