"""Figures of the impedance validation (source Figs. 43-45): the identified stiffness and
damping per joint and phase against the truth in each test condition, and the identified
baseline torques over the gait cycle against the true ones.

The input is the record of
:func:`~motionid.walking.impedance_validation.run_impedance_validation` (``V.json``).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from motionid.report.figure import save_figure, subplots

PHASE_LABELS = {1: ["cycle"], 2: ["stance", "swing"],
                4: ["early\nstance", "late\nstance", "early\nswing", "late\nswing"]}


def _joints_phases(true: dict[str, float]) -> tuple[list[str], int]:
    joints = sorted({n.split("_")[1] for n in true if n.startswith("kp_")},
                    key=["knee", "ankle"].index)
    phases = max(int(n.rsplit("_", 1)[1]) for n in true if n.startswith("kp_"))
    return joints, phases


def plot_impedance_validation(out: dict[str, Any], path: str | Path) -> Path:
    """Gains per joint and phase (true and each condition's mean +-1 SD over instances) and
    baseline torques over the gait cycle [N m] (true and each condition's mean); PNG at
    ``path``."""
    true = out["true"]
    joints, phases = _joints_phases(true)
    conds = sorted(out["conditions"], key=int)
    fig, axes = subplots(len(joints) + 1, 2, figsize=(11, 3.2 * (len(joints) + 1)), squeeze=False)
    width = 0.8 / (len(conds) + 1)
    x = np.arange(phases)
    for r, j in enumerate(joints):
        for c_ax, (kind, unit) in enumerate((("kp", "N m/rad"), ("kd", "N m s/rad"))):
            ax = axes[r, c_ax]
            names = [f"{kind}_{j}_{p}" for p in range(1, phases + 1)]
            ax.bar(x - 0.4 + width / 2, [true[n] for n in names], width, color="k", label="true")
            for i, c in enumerate(conds):
                res = out["conditions"][c]
                mean = [res["identified"].get(n, np.nan) for n in names]
                sd = [res.get("identified_sd", {}).get(n, 0.0) for n in names]
                ax.bar(x - 0.4 + width * (i + 1.5), mean, width, yerr=sd, capsize=2,
                       color=f"C{i}", label=f"condition {c}")
            ax.set_xticks(x, PHASE_LABELS[phases], fontsize=8)
            ax.set_ylabel(f"{j} {'stiffness' if kind == 'kp' else 'damping'}\n[{unit}]", fontsize=8)
    axes[0, 1].legend(fontsize=7, frameon=False)
    for c_ax, j in enumerate(joints[:2]):
        ax = axes[-1, c_ax]
        tb = np.array([v for n, v in out["true_baseline"].items() if n.startswith(f"tb_{j}_")])
        pct = np.linspace(0.0, 100.0, tb.size)
        ax.plot(pct, tb, "k-", lw=2, label="true")
        for i, c in enumerate(conds):
            runs = [r for r in out["conditions"][c]["per_instance"] if "identified_baseline" in r]
            if runs:
                got = np.mean([[r["identified_baseline"][f"tb_{j}_{k}"] for k in range(tb.size)]
                               for r in runs], axis=0)
                ax.plot(pct, got, "-", color=f"C{i}", lw=1, label=f"condition {c}")
        ax.set_xlabel("gait cycle [%] (heel strike to heel strike)")
        ax.set_ylabel(f"{j} baseline torque\n[N m]", fontsize=8)
    axes[-1, 0].legend(fontsize=7, frameon=False)
    if len(joints) < 2:
        axes[-1, 1].set_axis_off()
    fig.suptitle("impedance identification on synthetic walking: true and identified "
                 f"({out['generation'].get('duration', '?')} s at "
                 f"{out['generation'].get('speed', '?')} m/s)")
    return save_figure(fig, path)
