"""Figures of the exoskeleton controller's replay and of the EMG comparison (SPEC §9)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from motionid.exo import layout as L
from motionid.report.figure import save_figure, subplots

DEG = 180.0 / np.pi


def plot_replay(replay: Any, sim: Any, path: str | Path, seconds: float = 4.0) -> Path:
    """Replay figure: phases and one leg's swing commands over ``seconds``, predicted against
    measured placement, and the swing-leg simulation's landing error per stride.

    Parameters
    ----------
    replay : motionid.exo.replay.Replay
    sim : motionid.exo.swing_sim.SwingSimulation
    path : str or Path
        PNG to write.
    seconds : float
        Length of the time panels [s] (4).
    """
    fig, ax = subplots(2, 2, figsize=(12, 7.5))
    s, c = replay.sensors, replay.commands
    t = s[:, 0]
    m = t <= t[0] + seconds
    a = ax[0, 0]
    for i, (leg, col) in enumerate((("right", "C0"), ("left", "C3"))):
        o = L.C_LEG[i]
        a.plot(t[m], c[m, o + L.C_PHASE] * 0.8 + 2 * i, color=col, label=f"{leg} stance (1)")
        a.fill_between(t[m], 2 * i, 2 * i + 0.8 * c[m, o + L.C_ACTIVE], color=col, alpha=0.2,
                       step="post", label=f"{leg} driven")
    a.set_xlabel("time [s]")
    a.set_yticks([])
    a.set_title("phases from the vertical force, and driven swings")
    a.legend(fontsize=7, loc="upper right")
    a = ax[0, 1]
    o = L.C_LEG[0]
    sm = sim.sensors
    a.plot(t[m], sm[m, L.S_LEG[0] + L.S_HIP] * DEG, "C0", label="hip (simulated swing)")
    a.plot(t[m], c[m, o + L.C_HIP_REF] * DEG, "C0--", label="hip reference")
    a.plot(t[m], sm[m, L.S_LEG[0] + L.S_KNEE] * DEG, "C1", label="knee (simulated swing)")
    a.plot(t[m], c[m, o + L.C_KNEE_REF] * DEG, "C1--", label="knee reference")
    a2 = a.twinx()
    a2.plot(t[m], sim.commands[m, o + L.C_HIP_TORQUE], "C2", lw=0.8, label="hip torque")
    a2.plot(t[m], sim.commands[m, o + L.C_KNEE_TORQUE], "C4", lw=0.8, label="knee torque")
    a2.set_ylabel("torque [N m]")
    a.set_xlabel("time [s]")
    a.set_ylabel("right leg flexion [deg]")
    a.set_title("swing-leg simulation, right leg")
    a.legend(fontsize=7, loc="upper left")
    a2.legend(fontsize=7, loc="upper right")
    a = ax[1, 0]
    p = replay.placement
    meas, pred = np.asarray(p["measured"]), np.asarray(p["predicted"])
    a.plot(meas, pred, "o", ms=4)
    lo, hi = min(meas.min(), pred.min()), max(meas.max(), pred.max())
    a.plot([lo, hi], [lo, hi], "k:", lw=1)
    a.set_xlabel("measured landing, swing ankle ahead of stance ankle [m]")
    a.set_ylabel("controller's target at heel strike [m]")
    a.set_title(f"foot placement: R² {p['r2']:.2f}, bias {p['bias_m'] * 100:.1f} cm, "
                f"RMS {p['rms_m'] * 100:.1f} cm")
    a = ax[1, 1]
    e = sim.landing_error * 100
    a.bar(np.arange(e.size), e, color=["C0" if v <= 2 else "C3" for v in e])
    a.axhline(2.0, color="k", ls=":", lw=1)
    a.set_xlabel("stride (swing-leg simulation)")
    a.set_ylabel("landing error [cm]")
    a.set_title(f"landing error: median {np.median(e):.1f} cm, {np.sum(e <= 2)}/{e.size} "
                f"within 2 cm")
    return save_figure(fig, path)


def plot_emg_comparison(results: dict[str, Any], path: str | Path,
                        labels: tuple[str, str] = ("A", "B")) -> Path:
    """Per muscle: mean +- SD envelope of both conditions over the gait cycle, the stretches where
    SPM finds a significant difference marked by a thick line on the x axis (as in the source's
    Figs. 38-39), and the SPM{t} curve with its critical threshold below.

    Parameters
    ----------
    results : dict of str to motionid.lab.emg.MuscleComparison
    path : str or Path
        PNG to write.
    labels : (str, str)
        Names of the two conditions.
    """
    n = len(results)
    fig, ax = subplots(2, n, figsize=(3.6 * n, 5.5), squeeze=False,
                       gridspec_kw={"height_ratios": [2.2, 1]})
    for j, (name, r) in enumerate(results.items()):
        a = ax[0, j]
        for mean, sd, col, lab in ((r.mean_a, r.sd_a, "C3", labels[0]),
                                   (r.mean_b, r.sd_b, "C0", labels[1])):
            a.plot(r.percent, mean, color=col, label=f"{lab} ({r.cycles_a if col == 'C3' else r.cycles_b})")
            a.fill_between(r.percent, mean - sd, mean + sd, color=col, alpha=0.2)
        sig = r.spm.significant()
        y0 = a.get_ylim()[0]
        a.plot(np.where(sig, r.percent, np.nan), np.full(r.percent.size, y0), color="gold", lw=5,
               solid_capstyle="butt", label="p < 0.05 (SPM)")
        a.set_title(name)
        a.set_xlabel("gait cycle [%]")
        if j == 0:
            a.set_ylabel("EMG envelope")
        a.legend(fontsize=7)
        b = ax[1, j]
        b.plot(r.percent, r.spm.t, "k", lw=1)
        for u in (r.spm.threshold, -r.spm.threshold):
            b.axhline(u, color="C3", ls="--", lw=0.8)
        b.set_xlabel("gait cycle [%]")
        b.set_ylabel("SPM{t}")
    return save_figure(fig, path)
