"""``motionid study report``: the tables (CSV), figures (PNG) and one HTML page of a study."""

from __future__ import annotations

import time
from pathlib import Path

import pandas as pd

from motionid.study.runner import study_status
from motionid.study.summary import (
    REFERENCE_HEIGHT,
    REFERENCE_MASS,
    controller_table,
    gains_table,
    load,
    problem_table,
)


def write_report(output: str | Path, destination: str | Path | None = None) -> dict[str, Path]:
    """Write ``problems.csv``, ``controllers.csv``, ``gains.csv``, ``fit_rms.png``,
    ``gains_<controller>.png`` and ``report.html`` (self-contained).

    Parameters
    ----------
    output : str or Path
        The study folder (``study run``'s output).
    destination : str or Path, optional
        Where to write (default ``OUT/report``).

    Returns
    -------
    dict
        ``{name: path}`` of the files written.
    """
    from motionid.report.html import write_html
    from motionid.report.study_figures import plot_fit_boxes, plot_study_gains

    output = Path(output)
    dest = Path(destination) if destination is not None else output / "report"
    dest.mkdir(parents=True, exist_ok=True)
    plan, records = load(output)
    status = study_status(output)
    problems = problem_table(plan, records)
    gains = gains_table(plan, records)
    controllers = controller_table(problems)
    files: dict[str, Path] = {}
    for name, df in (("problems", problems), ("controllers", controllers), ("gains", gains)):
        files[f"{name}.csv"] = dest / f"{name}.csv"
        df.to_csv(files[f"{name}.csv"], index=False)
    figures: list[Path] = []
    if problems["rms_total_deg"].notna().any():
        figures.append(plot_fit_boxes(problems, dest / "fit_rms.png"))
    for label in dict.fromkeys(problems["controller"]):
        if gains.empty:
            break
        fig = plot_study_gains(gains, label, dest / f"gains_{label}.png")
        if fig is not None:
            figures.append(fig)
    for f in figures:
        files[f.name] = f
    done = status["done"] + status["failed"]
    note = (f"{len(plan['problems'])} problems, {status['total']} starts: {status['done']} "
            f"succeeded, {status['failed']} failed ({status['crashed']} crashed), "
            f"{status['total'] - done} not yet run. Report written {time.strftime('%Y-%m-%d %H:%M')}.")
    cols = ["problem", "participant", "trial", "controller", "episodes", "window", "succeeded",
            "failed", "best_start", "agreeing_starts", "max_spread_percent", "rms_total_deg"]
    cols += [c for c in problems.columns if c.startswith(("rms_", "unexplained_")) and c not in cols]
    wide = _gain_matrix(gains)
    failures = _failures(records)
    sections = [
        ("Summary", [note, "Fit RMS: error between recorded and model angles of the best start "
                     "(lowest objective); agreeing starts: objective within 5 % of the best; "
                     "spread: std / mean of each parameter over the agreeing starts.", controllers]),
        ("Fit by controller type", [*[f for f in figures if f.name == "fit_rms.png"],
                                    problems[[c for c in cols if c in problems.columns]]]),
        ("Gains per participant and trial",
         [f"Gains normalized to a {REFERENCE_MASS:g} kg, {REFERENCE_HEIGHT:g} m person: torques "
          "divided by body mass x height, angular velocities scaled by sqrt(g / height).",
          *[f for f in figures if f.name.startswith("gains_")], wide]),
    ]
    if not failures.empty:
        sections.append(("Failed starts", [failures]))
    files["report.html"] = write_html(dest / "report.html", f"Study {plan.get('name', '')}", sections)
    return files


def _gain_matrix(gains: pd.DataFrame) -> pd.DataFrame:
    if gains.empty:
        return gains
    g = gains.assign(column=gains["parameter"] + " [" + gains["unit"] + "]")
    return g.pivot_table(index=["controller", "episodes", "participant", "trial"], columns="column",
                         values="normalized", sort=False).reset_index()


def _failures(records: dict[str, list[dict]]) -> pd.DataFrame:
    rows = [{"problem": pid, "start": r["start"], "status": r["status"], "message": r["message"]}
            for pid, recs in records.items() for r in recs if not r["success"]]
    return pd.DataFrame(rows)
