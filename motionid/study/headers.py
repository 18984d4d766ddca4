"""Column headers of a study's report tables as a reader wants them: words and units.

The CSV files keep the machine names (``rms_total_deg``); the HTML page shows
:func:`readable` names (``Fit RMS, all joints [deg]``).
"""

from __future__ import annotations

import re

import pandas as pd

FIXED = {
    "problem": "Problem", "participant": "Participant", "trial": "Trial", "controller": "Law",
    "episodes": "Episodes", "window": "Window [s]", "starts": "Starts", "finished": "Finished",
    "succeeded": "Starts succeeded", "failed": "Starts failed", "best_start": "Best start",
    "objective": "Objective", "agreeing_starts": "Agreeing starts",
    "max_spread_percent": "Largest spread over agreeing starts [%]",
    "solver_seconds": "Solver time [s]", "rms_total_deg": "Fit RMS, all joints [deg]",
    "problems": "Problems", "rms_total_deg_mean": "Fit RMS, mean [deg]",
    "rms_total_deg_std": "Fit RMS, SD [deg]", "rms_total_deg_median": "Fit RMS, median [deg]",
    "agreeing_starts_mean": "Agreeing starts, mean", "failed_starts": "Failed starts",
    "start": "Start", "status": "Status", "message": "Message",
}
PATTERNS = (
    (r"^data_rms_(.+)_deg$", r"\1 motion RMS [deg]"),
    (r"^rms_(.+)_deg$", r"\1 fit RMS [deg]"),
    (r"^unexplained_(.+)_percent_mean$", r"\1 unexplained motion, mean [%]"),
    (r"^unexplained_(.+)_percent$", r"\1 unexplained motion [%]"),
)


def readable(name: str) -> str:
    """The header of a column named ``name`` (unchanged when it has none)."""
    if name in FIXED:
        return FIXED[name]
    for pattern, repl in PATTERNS:
        if re.match(pattern, name):
            return re.sub(pattern, repl, name).replace("_", " ")
    return name


def with_headers(df: pd.DataFrame) -> pd.DataFrame:
    """``df`` with :func:`readable` column names."""
    return df.rename(columns=readable)
