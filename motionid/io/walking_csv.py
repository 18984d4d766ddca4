"""The walking CSV reader (layout in :mod:`motionid.walking_recording`)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from motionid.errors import MotionIdError
from motionid.walking_recording import ANGLE_NAMES, LEGS, WalkingRecording


def _table(path: Path) -> dict[str, np.ndarray]:
    if not path.is_file():
        raise MotionIdError(f"walking recording {path} does not exist")
    lines = [ln for ln in path.read_text(errors="replace").splitlines()
             if ln.strip() and not ln.startswith("#")]
    if len(lines) < 4:
        raise MotionIdError(f"{path}: needs a header and at least 3 data lines")
    header = [h.strip() for h in lines[0].split(",")]
    try:
        data = np.array([[float(c) for c in ln.split(",")] for ln in lines[1:]])
    except ValueError as exc:
        raise MotionIdError(f"{path}: non-numeric value ({exc})") from None
    if data.shape[1] != len(header):
        raise MotionIdError(f"{path}: {data.shape[1]} values per line, {len(header)} header names")
    return {h: data[:, i] for i, h in enumerate(header)}


def read_extra_columns(path: str | Path, names: tuple[str, ...]) -> dict[str, np.ndarray] | None:
    """Columns ``names`` of a walking CSV beyond its layout (e.g. marker positions ``com_x``,
    ``right_foot_x`` [m]); None when any of them is absent."""
    col = _table(Path(path))
    if not all(n in col for n in names):
        return None
    return {n: col[n] for n in names}


def read_walking_csv(path: str | Path) -> WalkingRecording:
    """Read a walking recording (layout in the module docstring).

    Raises
    ------
    MotionIdError
        For a missing file, a missing column (angles, belt speed, gait events) or bad values.
    """
    path = Path(path)
    col = _table(path)
    if "time" not in col:
        raise MotionIdError(f"{path}: no time column")
    angles = {}
    for a in ANGLE_NAMES:
        if a in col:
            angles[a] = col[a]
        elif f"{a}_deg" in col:
            angles[a] = np.radians(col[f"{a}_deg"])
    belt = col.get("belt_velocity")
    if belt is None and "belt_speed" in col:
        belt = -col["belt_speed"]
    stance = None
    if all(f"{k}_stance" in col for k in LEGS):
        stance = {k: col[f"{k}_stance"] for k in LEGS}
    grf = {k: col[f"{k}_grf_y"] for k in LEGS} if all(f"{k}_grf_y" in col for k in LEGS) else None
    return WalkingRecording(col["time"], angles, belt, stance, grf, meta={"source": str(path)})
