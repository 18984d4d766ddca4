"""Tables of a study: per problem the best start, agreement and spread; across problems the fit
by controller type and the gains per participant and trial, normalized to a reference person.

Gain normalization (SPEC section 2, source 5.3.2): torques are divided by body mass x height
and angular velocities scaled by sqrt(g / height), then expressed for a 70 kg, 1.75 m person:

* stiffness [N m/rad]:   K_ref = K (m_ref h_ref) / (m h)
* damping [N m s/rad]:   B_ref = B (m_ref h_ref) / (m h) * sqrt(h_ref / h)

Angles [rad], delays [s] and parameters of other units are reported as identified.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from motionid.core.identification import AGREEMENT, agreement
from motionid.core.solution import Solution
from motionid.study.runner import expected_starts
from motionid.study.store import ResultStore

REFERENCE_MASS = 70.0  # kg
REFERENCE_HEIGHT = 1.75  # m
GRAVITY = 9.81  # m/s^2
DEG = 180.0 / math.pi


def normalize(value: float, unit: str, mass: float | None, height: float | None) -> float:
    """A parameter of a person of ``mass`` [kg] and ``height`` [m] expressed for the reference
    person (70 kg, 1.75 m); NaN when mass or height is unknown and the unit needs them."""
    if unit not in ("N m/rad", "N m s/rad"):
        return float(value)
    if not mass or not height:
        return float("nan")
    k = (REFERENCE_MASS * REFERENCE_HEIGHT) / (mass * height)
    if unit == "N m s/rad":
        k *= math.sqrt(REFERENCE_HEIGHT / height)
    return float(value) * k


def _solution(rec: dict) -> Solution:
    obj = rec["objective"]
    return Solution(status=rec["status"], success=bool(rec["success"]), message=rec["message"],
                    iterations=int(rec["iterations"]), seconds=float(rec["seconds"]),
                    objective=float(obj) if obj is not None else float("inf"),
                    parameters=rec["parameters"], initial_parameters=rec.get("initial_parameters", {}),
                    time=np.empty(0), states=np.empty((0, 0, 0)),
                    rms={k: (v if v is not None else float("nan")) for k, v in rec["rms"].items()},
                    seed=int(rec["start"]))


def load(output: str | Path) -> tuple[dict[str, Any], dict[str, list[dict]]]:
    """The plan of a study folder and its valid records, ``{problem_id: [record, ...]}``."""
    store = ResultStore(output)
    plan = store.plan()
    scan = store.scan(expected_starts(plan))
    by_problem: dict[str, list[dict]] = {p["id"]: [] for p in plan["problems"]}
    for (pid, _start), rec in sorted(scan.records.items()):
        by_problem[pid].append(rec)
    return plan, by_problem


def problem_table(plan: dict[str, Any], records: dict[str, list[dict]]) -> pd.DataFrame:
    """One row per problem: labels, start counts, best start, fit, agreement, spread.

    Columns include ``rms_<joint>_deg`` (fit error of the best start [deg]),
    ``data_rms_<joint>_deg`` (the recorded motion's RMS about its mean [deg]),
    ``unexplained_<joint>_percent`` (100 fit RMS / data RMS), ``agreeing_starts`` (within 5 %
    of the best objective), ``max_spread_percent`` (largest std/mean over agreeing starts, %),
    and ``best.<parameter>`` (SI units).
    """
    rows = []
    for p in plan["problems"]:
        lab, recs = p["labels"], records.get(p["id"], [])
        names = tuple(lab["parameter_names"])
        best, n_agree, spread = agreement([_solution(r) for r in recs], names, AGREEMENT)
        row: dict[str, Any] = {
            "problem": p["id"], "recording": lab["recording"], "participant": lab["participant"],
            "trial": lab["trial"], "controller": lab["controller"], "episodes": lab["episodes"],
            "window": "" if lab["window"] is None else f"{lab['window'][0]:g}-{lab['window'][1]:g}",
            "starts": p["starts"], "finished": len(recs),
            "succeeded": sum(1 for r in recs if r["success"]),
            "failed": sum(1 for r in recs if not r["success"]),
            "best_start": best.seed if best else None,
            "objective": best.objective if best else float("nan"),
            "agreeing_starts": n_agree,
            "max_spread_percent": max((abs(s["percent"]) for s in spread.values()
                                       if np.isfinite(s["percent"])), default=float("nan")),
            "solver_seconds": float(sum(r["seconds"] for r in recs)),
        }
        for j, data_rms in lab["motion_rms"].items():
            fit = best.rms.get(j, float("nan")) if best else float("nan")
            row[f"rms_{j}_deg"] = fit * DEG
            row[f"data_rms_{j}_deg"] = data_rms * DEG
            row[f"unexplained_{j}_percent"] = 100 * fit / data_rms if data_rms > 0 else float("nan")
        row["rms_total_deg"] = best.rms_total * DEG if best else float("nan")
        for n in names:
            row[f"best.{n}"] = best.parameters[n] if best else float("nan")
        rows.append(row)
    return pd.DataFrame(rows)


def gains_table(plan: dict[str, Any], records: dict[str, list[dict]]) -> pd.DataFrame:
    """Long table, one row per (problem, parameter): best value, its standard error
    (``standard_error``, NaN where the start's record has none) and spread over the agreeing
    starts, in SI units and normalized to the reference person (``normalized``,
    ``normalized_std``)."""
    rows = []
    for p in plan["problems"]:
        lab, recs = p["labels"], records.get(p["id"], [])
        names = tuple(lab["parameter_names"])
        best, _n, spread = agreement([_solution(r) for r in recs], names, AGREEMENT)
        if best is None:
            continue
        se = next((r.get("standard_errors") or {} for r in recs
                   if int(r["start"]) == best.seed), {})
        for n, unit in zip(names, lab["parameter_units"], strict=True):
            std = spread[n]["std"]
            rows.append({
                "problem": p["id"], "participant": lab["participant"], "trial": lab["trial"],
                "controller": lab["controller"], "episodes": lab["episodes"], "parameter": n,
                "unit": unit, "value": best.parameters[n], "std": std,
                "spread_percent": spread[n]["percent"],
                "standard_error": float("nan") if se.get(n) is None else se[n],
                "normalized": normalize(best.parameters[n], unit, lab["mass"], lab["height"]),
                "normalized_std": abs(normalize(std, unit, lab["mass"], lab["height"])),
                "mass": lab["mass"], "height": lab["height"],
            })
    return pd.DataFrame(rows)


def controller_table(problems: pd.DataFrame) -> pd.DataFrame:
    """Across problems, per controller label: problem count, fit RMS [deg] (mean, std, median),
    unexplained motion [%] per joint (mean), agreeing starts (mean) and failed starts."""
    if problems.empty:
        return pd.DataFrame()
    unexplained = [c for c in problems.columns if c.startswith("unexplained_")]
    agg: dict[str, Any] = {
        "problems": ("problem", "count"), "rms_total_deg_mean": ("rms_total_deg", "mean"),
        "rms_total_deg_std": ("rms_total_deg", "std"),
        "rms_total_deg_median": ("rms_total_deg", "median"),
        "agreeing_starts_mean": ("agreeing_starts", "mean"), "failed_starts": ("failed", "sum"),
    }
    for c in unexplained:
        agg[f"{c}_mean"] = (c, "mean")
    order = list(dict.fromkeys(problems["controller"]))
    out = problems.groupby(["controller", "episodes"], sort=False).agg(**agg).reset_index()
    return out.sort_values(by="controller", key=lambda s: s.map(order.index), kind="stable")


#: Problem columns repeated on every row of the tidy table.
TIDY_PROBLEM_COLUMNS = ("window", "succeeded", "failed", "agreeing_starts", "rms_total_deg")


def tidy_table(problems: pd.DataFrame, gains: pd.DataFrame) -> pd.DataFrame:
    """One row per (problem, parameter), for pandas or R: the gains table's labels, value and
    spread (SI and normalized) with the problem's window, start counts and total fit RMS
    [deg]; ``normalized_unit`` says what ``normalized`` is in (``unit``, for a reference
    person where the unit is a stiffness or damping)."""
    if gains.empty:
        return gains
    cols = ["problem", *TIDY_PROBLEM_COLUMNS]
    out = gains.merge(problems[[c for c in cols if c in problems.columns]], on="problem",
                      how="left")
    out["normalized_unit"] = [f"{u} (for {REFERENCE_MASS:g} kg, {REFERENCE_HEIGHT:g} m)"
                              if u in ("N m/rad", "N m s/rad") else u for u in out["unit"]]
    first = ["problem", "participant", "trial", "controller", "episodes", "window", "parameter",
             "unit", "value", "std", "spread_percent", "normalized", "normalized_std",
             "normalized_unit"]
    return out[[c for c in first if c in out.columns]
               + [c for c in out.columns if c not in first]]
