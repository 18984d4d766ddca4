"""A result's tables as pandas DataFrames: its parameters and its fit along time.

Units are in a ``unit`` column (parameters) or in ``DataFrame.attrs["units"]``
(``{column: unit}``, trajectories); values are SI (radians, seconds).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np
import pandas as pd

from motionid.core.fit_table import fit_columns


def parameter_table(result: Mapping[str, Any]) -> pd.DataFrame:
    """One row per parameter (index ``parameter``), in the law's order.

    Columns: ``value`` and ``unit``; ``standard_error`` where the result has
    ``standard_errors`` (``{name: value}``, absent otherwise); the spread over the starts that
    agree with the best, ``spread_std`` (same unit) and ``spread_percent``; the bounds
    ``lower`` and ``upper``. Columns whose values the result lacks are left out.
    """
    params = result.get("parameters") or {}
    units = result.get("parameter_units") or {}
    names = list(params) or list(units)
    problem = result.get("problem") or {}
    spread = result.get("spread") or {}
    se = result.get("standard_errors") or {}
    columns: dict[str, list[Any]] = {
        "value": [params.get(n, np.nan) for n in names],
        "unit": [units.get(n, "") for n in names],
    }
    if se:
        columns["standard_error"] = [se.get(n, np.nan) for n in names]
    if spread:
        columns["spread_std"] = [spread.get(n, {}).get("std", np.nan) for n in names]
        columns["spread_percent"] = [spread.get(n, {}).get("percent", np.nan) for n in names]
    for bound in ("lower", "upper"):
        if problem.get(bound):
            columns[bound] = [problem[bound].get(n, np.nan) for n in names]
    df = pd.DataFrame(columns, index=pd.Index(names, name="parameter"))
    return df.astype({c: float for c in df.columns if c != "unit"})


def trajectory_table(result: Mapping[str, Any], label: str = "the result") -> pd.DataFrame:
    """One row per node: ``time`` [s]; per tracked joint the measured and model angle [rad] and
    the model's rate [rad/s]; the law's torques [N m]; the input (platform acceleration
    [m/s^2] or belt velocity [m/s]), as :func:`~motionid.core.fit_table.fit_columns` names
    them. ``attrs["units"]`` maps each column to its unit.

    Raises
    ------
    MotionIdError
        If the result has no trajectory.
    """
    cols = fit_columns(result, label)
    df = pd.DataFrame({name: values for name, (values, _unit) in cols.items()})
    df.attrs["units"] = {name: unit for name, (_values, unit) in cols.items()}
    return df
