"""The fit of a result as named columns with units: what tables, exports and figures read.

From a result dictionary's ``trajectory`` (standing or walking, current layout) at the node
times, SI units:

* ``time`` [s];
* per tracked joint ``j``: ``j_measured`` and ``j_model`` [rad], ``j_model_rate`` [rad/s];
* per joint torque of the identified law: ``j_torque`` [N m] (absent in results written
  before the law's torques were recorded);
* the exogenous input: standing, ``platform_acceleration`` [m/s^2] (the interval means of
  the fit, placed at the interval midpoints and interpolated onto the nodes, the end
  intervals' values held); walking, ``belt_velocity`` [m/s].

Also the fit statistics per joint: RMS error and variance explained.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from motionid.errors import MotionIdError


def fit_columns(result: Mapping[str, Any], label: str = "the result"
                ) -> dict[str, tuple[np.ndarray, str]]:
    """``{column: (values, unit)}`` in the order of the module docstring.

    Raises
    ------
    MotionIdError
        If the result has no trajectory (saved without trajectories, or a study's start
        record).
    """
    traj = result.get("trajectory")
    if not traj:
        raise MotionIdError(f"{label} has no trajectory (saved without trajectories or a "
                            "study start record); save it with motionid identify --output or "
                            "Identification.save")
    t = np.asarray(traj["time"], dtype=float)
    tracked = list((result.get("problem") or {}).get("tracked")
                   or [k[len("measured_"):] for k in traj if k.startswith("measured_")])
    cols: dict[str, tuple[np.ndarray, str]] = {"time": (t, "s")}
    for j in tracked:
        cols[f"{j}_measured"] = (np.asarray(traj[f"measured_{j}"], dtype=float), "rad")
        cols[f"{j}_model"] = (np.asarray(traj[j], dtype=float), "rad")
        if f"{j}_rate" in traj:
            cols[f"{j}_model_rate"] = (np.asarray(traj[f"{j}_rate"], dtype=float), "rad/s")
    for key in traj:
        if key.startswith("torque_"):
            cols[f"{key[len('torque_'):]}_torque"] = (np.asarray(traj[key], dtype=float), "N m")
    if "platform_acceleration_interval_mean" in traj:
        acc = np.asarray(traj["platform_acceleration_interval_mean"], dtype=float)
        mid = 0.5 * (t[1:] + t[:-1])
        cols["platform_acceleration"] = (np.interp(t, mid, acc), "m/s^2")
    if "belt_velocity" in traj:
        cols["belt_velocity"] = (np.asarray(traj["belt_velocity"], dtype=float), "m/s")
    return cols


def tracked_joints(result: Mapping[str, Any]) -> list[str]:
    """The joints whose measured angles the result's trajectory holds, in order."""
    return [c[:-len("_measured")] for c in fit_columns(result) if c.endswith("_measured")]


def fit_statistics(result: Mapping[str, Any], label: str = "the result",
                   window: tuple[float, float] | None = None) -> dict[str, dict[str, float]]:
    """Per tracked joint, over the trajectory (or the part in ``window`` [s]):
    ``rms_deg`` (RMS of model minus measured [deg]) and ``variance_explained_percent``
    (``100 R^2 = 100 (1 - SSE / SST)``, the squared errors over the squared deviations of the
    measured angle about its mean, as the walking family's R^2; NaN for a constant angle)."""
    cols = fit_columns(result, label)
    t = cols["time"][0]
    keep = np.ones(t.size, bool) if window is None else (t >= window[0]) & (t <= window[1])
    out = {}
    for j in tracked_joints(result):
        meas, model = cols[f"{j}_measured"][0][keep], cols[f"{j}_model"][0][keep]
        sse = float(np.sum((model - meas) ** 2))
        sst = float(np.sum((meas - meas.mean()) ** 2))
        out[j] = {"rms_deg": float(np.degrees(np.sqrt(sse / meas.size))),
                  "variance_explained_percent": 100 * (1 - sse / sst) if sst > 0 else float("nan")}
    return out
