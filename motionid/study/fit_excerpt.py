"""The fit of a study start kept in its record, so the report can draw measured vs model
traces without the recording or a new solve.

A successful start's record gets ``fit``: ``{"time": [...], "measured": {joint: [...]},
"model": {joint: [...]}}`` [s, rad], the node values of the first episode thinned to at most
:data:`MAX_POINTS` per joint (every k-th node; 100 s at 50 nodes/s keeps every 6th, 8 per
second, for a figure), angles to 5 significant digits and times to the microsecond.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from motionid.core.fit_table import fit_columns, tracked_joints

#: Most points per joint kept in a record (at most about 20 kB of JSON per joint and start).
MAX_POINTS = 1000


def fit_excerpt(problem: Any, solution: Any, max_points: int = MAX_POINTS) -> dict[str, Any]:
    """The ``fit`` entry of a successful start's record (see the module docstring).

    Parameters
    ----------
    problem : IdentificationProblem or WalkingProblem
        The start's problem.
    solution : Solution
        The start's solution (with its states).
    max_points : int
        Most nodes kept (default :data:`MAX_POINTS`).
    """
    result = problem.result_record(solution, trajectories=True)
    result.setdefault("problem", {})
    cols = fit_columns(result)
    t = cols["time"][0]
    every = max(1, int(np.ceil(t.size / max_points)))

    def thin(v: np.ndarray) -> list[float]:
        return [float(f"{x:.5g}") for x in v[::every]]

    joints = tracked_joints(result)
    return {"time": [round(float(x), 6) for x in t[::every]],
            "measured": {j: thin(cols[f"{j}_measured"][0]) for j in joints},
            "model": {j: thin(cols[f"{j}_model"][0]) for j in joints}}
