"""``motionid study report``: the tables (CSV), figures (PNG) and one HTML page of a study.

The page has a summary, the methods (settings and software), the fit by law (box plots and a
table per problem), measured vs model traces of each problem's best start, and the gains
normalized to a reference person, a table per law; headers are words with units
(:mod:`motionid.study.headers`) and no table is wider than the page.
"""

from __future__ import annotations

import time
from pathlib import Path
from typing import Any

import pandas as pd

from motionid.study.headers import with_headers
from motionid.study.methods import methods_table
from motionid.study.runner import study_status
from motionid.study.summary import (
    REFERENCE_HEIGHT,
    REFERENCE_MASS,
    controller_table,
    gains_table,
    load,
    problem_table,
    tidy_table,
)

#: Parameters of one law shown as columns (one row per problem); more: one row per parameter.
WIDE_GAINS = 12
#: Problems per table when parameters are rows.
PROBLEMS_PER_TABLE = 8
MAIN_COLUMNS = ["problem", "participant", "trial", "controller", "episodes", "window",
                "succeeded", "failed", "best_start", "agreeing_starts", "max_spread_percent",
                "rms_total_deg"]


def write_report(output: str | Path, destination: str | Path | None = None) -> dict[str, Path]:
    """Write ``problems.csv``, ``controllers.csv``, ``gains.csv``, ``tidy.csv`` (one row per
    problem and parameter), ``fit_rms.png``, ``gains_<law>.png``, ``fits_<law>_<k>.png`` and
    ``report.html`` (self-contained).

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
    for name, df in (("problems", problems), ("controllers", controllers), ("gains", gains),
                     ("tidy", tidy_table(problems, gains))):
        files[f"{name}.csv"] = dest / f"{name}.csv"
        df.to_csv(files[f"{name}.csv"], index=False)
    boxes = (plot_fit_boxes(problems, dest / "fit_rms.png")
             if problems["rms_total_deg"].notna().any() else None)
    gain_figures = []
    for label in dict.fromkeys(problems["controller"]):
        fig = None if gains.empty else plot_study_gains(gains, label, dest / f"gains_{label}.png")
        if fig is not None:
            gain_figures.append(fig)
    fit_figures = _fit_figures(problems, records, dest)
    for f in [boxes, *gain_figures, *fit_figures]:
        if f is not None:
            files[f.name] = f
    done = status["done"] + status["failed"]
    note = (f"{len(plan['problems'])} problems, {status['total']} starts: {status['done']} "
            f"succeeded, {status['failed']} failed ({status['crashed']} crashed), "
            f"{status['total'] - done} not yet run. Report written {time.strftime('%Y-%m-%d %H:%M')}.")
    joint_cols = ["problem"] + [c for c in problems.columns
                                if c.startswith(("rms_", "data_rms_", "unexplained_"))
                                and c != "rms_total_deg"]
    sections = [
        ("Summary", [note, "Fit RMS: error between recorded and model angles of the best start "
                     "(lowest objective); unexplained motion: fit RMS / RMS of the recorded "
                     "motion about its mean; agreeing starts: objective within 5 % of the best; "
                     "spread: SD / mean of a parameter over the agreeing starts.",
                     with_headers(controllers)]),
        ("Methods", [methods_table(plan)]),
        ("Fit by law", [*([boxes] if boxes else []),
                        ("Per problem", with_headers(problems[[c for c in MAIN_COLUMNS
                                                               if c in problems.columns]])),
                        ("Per problem and joint", with_headers(problems[joint_cols]))]),
        ("Measured vs model", [*fit_figures] if fit_figures else [
            "No traces: the records hold no fit (written by an older motionid, or no start "
            "succeeded)."]),
        ("Gains, normalized",
         [f"Gains normalized to a {REFERENCE_MASS:g} kg, {REFERENCE_HEIGHT:g} m person: torques "
          "divided by body mass x height, angular velocities scaled by sqrt(g / height); "
          "columns marked 'normalized'. Delays [s] and reference angles [rad] are as "
          "identified. The SI values are in gains.csv and tidy.csv.",
          *gain_figures, *_gain_tables(tidy_table(problems, gains))]),
    ]
    failures = _failures(records)
    if not failures.empty:
        sections.append(("Failed starts", [with_headers(failures)]))
    files["report.html"] = write_html(dest / "report.html", f"Study {plan.get('name', '')}", sections)
    return files


def _fit_figures(problems: pd.DataFrame, records: dict[str, list[dict]], dest: Path) -> list[Path]:
    """Measured vs model traces of each problem's best start, a figure per law and per
    :data:`~motionid.report.study_figures.FITS_PER_FIGURE` problems."""
    from motionid.report.study_figures import FITS_PER_FIGURE, plot_study_fits

    out = []
    for label in dict.fromkeys(problems["controller"]):
        entries = []
        for _, row in problems[problems["controller"] == label].iterrows():
            best = next((r for r in records.get(row["problem"], [])
                         if r["start"] == row["best_start"] and r.get("fit")), None)
            if best is not None:
                entries.append({"label": _short(row), "fit": best["fit"]})
        for k in range(0, len(entries), FITS_PER_FIGURE):
            chunk = entries[k:k + FITS_PER_FIGURE]
            out.append(plot_study_fits(
                chunk, dest / f"fits_{label}_{k // FITS_PER_FIGURE + 1}.png",
                title=f"{label}: measured vs model, best start of each problem"))
    return out


def _short(row: pd.Series) -> str:
    window = f", {row['window']} s" if row["window"] else ""
    episodes = f", {row['episodes']} episodes" if row["episodes"] != 1 else ""
    return f"participant {row['participant']}, trial {row['trial']}{window}{episodes}"


def _gain_tables(gains: pd.DataFrame) -> list[tuple[str, pd.DataFrame]]:
    """A table per law of the tidy table ``gains``: a row per problem with a column per
    parameter, or (more than :data:`WIDE_GAINS` parameters) a row per parameter with a column
    per problem."""
    if gains.empty:
        return []
    g = gains.assign(column=[f"{_breakable(p)} [{u}, normalized]" if u in ("N m/rad", "N m s/rad")
                             else f"{_breakable(p)} [{u}]"
                             for p, u in zip(gains["parameter"], gains["unit"], strict=True)])
    out: list[tuple[str, pd.DataFrame]] = []
    for label, sub in g.groupby("controller", sort=False):
        index = ["episodes", "participant", "trial", "window"]
        wide = sub.pivot_table(index=index, columns="column", values="normalized", sort=False)
        wide.columns.name = None
        if wide.shape[1] <= WIDE_GAINS:
            out.append((f"{label}", with_headers(wide.reset_index())))
            continue
        tall = wide.T
        tall.columns = [f"participant {p}, trial {t}" + (f", {w} s" if w else "")
                        + (f", {e} ep." if e != 1 else "") for e, p, t, w in tall.columns]
        tall = tall.rename_axis("Parameter").reset_index()
        for k in range(0, tall.shape[1] - 1, PROBLEMS_PER_TABLE):
            part = tall.iloc[:, [0, *range(1 + k, min(1 + k + PROBLEMS_PER_TABLE, tall.shape[1]))]]
            out.append((f"{label} ({k // PROBLEMS_PER_TABLE + 1})", part))
    return out


def _breakable(name: str) -> str:
    """A parameter name that may wrap after its underscores (a zero-width space follows each)."""
    return name.replace("_", "_\u200b")


def _failures(records: dict[str, list[dict]]) -> pd.DataFrame:
    rows: list[dict[str, Any]] = [
        {"problem": pid, "start": r["start"], "status": r["status"], "message": r["message"]}
        for pid, recs in records.items() for r in recs if not r["success"]]
    return pd.DataFrame(rows)
