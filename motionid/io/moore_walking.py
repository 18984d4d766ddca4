"""Processed treadmill walking of the Moore, Hnat & van den Bogert (2015) data set, as the
VU-HMS tutorial repository ships it (``*_data.csv`` and ``*__event.csv``), read as a
:class:`~motionid.walking_recording.WalkingRecording`.

Conversion to the gait model's conventions (SI units; hip flexion, knee extension and ankle
dorsiflexion positive): hip = ``HipFlexionAngle``; knee = ``-KneeFlexionAngle``; ankle =
``-(AnklePlantarFlexionAngle - ANKLE_OFFSET)`` (the files' ankle angle carries an offset of
about -1.73 rad); the trunk, which the files do not hold, is taken upright (0 rad) and said so
in the metadata; belt velocity = minus the mean of the two belt speeds; stance from the event
file (heel strike to toe off of each foot), vertical GRF from ``*GRF_y``.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from motionid.errors import MotionIdError
from motionid.walking_recording import LEGS, WalkingRecording

#: Offset of the files' ankle plantarflexion angle [rad] (data set README).
ANKLE_OFFSET = -1.73
#: Columns that mark the layout.
SIGNATURE = ("LeftKneeFlexionAngle", "LeftBeltSpeed")
_SIDE = {"right": "Right", "left": "Left"}


def is_moore_walking(path: str | Path) -> bool:
    """Whether ``path`` is a CSV of this layout (by its header)."""
    try:
        with open(path, encoding="utf-8") as fh:
            header = fh.readline()
    except (OSError, UnicodeDecodeError):
        return False
    return all(c in header.split(",") for c in SIGNATURE)


def events_path(data_path: str | Path) -> Path:
    """The event file next to ``X_data.csv``: ``X__event.csv``."""
    p = Path(data_path)
    return p.with_name(p.name.replace("_data.csv", "__event.csv"))


def stance_from_events(time: np.ndarray, heel_strikes: np.ndarray, toe_offs: np.ndarray
                       ) -> np.ndarray:
    """Stance (1) from each heel strike to the next toe off, swing (0) otherwise; -1 before
    the first event."""
    t = np.asarray(time, dtype=float)
    ev = sorted([(float(x), 1) for x in heel_strikes if np.isfinite(x)]
                + [(float(x), 0) for x in toe_offs if np.isfinite(x)])
    out = np.full(t.size, -1, dtype=int)
    for when, state in ev:
        out[t >= when] = state
    return out


def read_moore_walking(path: str | Path, events: str | Path | None = None,
                       mass: float | None = None) -> WalkingRecording:
    """Read a data file of this layout and its event file.

    Parameters
    ----------
    path : path
        ``X_data.csv``.
    events : path, optional
        Default :func:`events_path`.
    mass : float, optional
        Body mass [kg] for the metadata.

    Raises
    ------
    MotionIdError
        Naming the file and the column, for a missing file or column, or events that leave
        no complete stride.
    """
    path = Path(path)
    ev_path = Path(events) if events is not None else events_path(path)
    for p in (path, ev_path):
        if not p.is_file():
            raise MotionIdError(f"{p}: file does not exist (a Moore et al. walking recording "
                                f"needs its data and event files)")
    data = np.genfromtxt(path, delimiter=",", names=True)
    ev = np.genfromtxt(ev_path, delimiter=",", names=True)
    need = ["time", "LeftBeltSpeed", "RightBeltSpeed"] + [
        f"{_SIDE[leg]}{j}" for leg in LEGS for j in
        ("HipFlexionAngle", "KneeFlexionAngle", "AnklePlantarFlexionAngle", "GRF_y")]
    missing = [c for c in need if c not in (data.dtype.names or ())]
    if missing:
        raise MotionIdError(f"{path}: missing column(s) {missing}")
    ev_missing = [c for c in ("lhs", "lto", "rhs", "rto") if c not in (ev.dtype.names or ())]
    if ev_missing:
        raise MotionIdError(f"{ev_path}: missing event column(s) {ev_missing}")
    t = data["time"]
    angles = {"trunk": np.zeros(t.size)}
    stance, grf = {}, {}
    for leg in LEGS:
        s = _SIDE[leg]
        angles[f"{leg}_hip"] = data[f"{s}HipFlexionAngle"]
        angles[f"{leg}_knee"] = -data[f"{s}KneeFlexionAngle"]
        angles[f"{leg}_ankle"] = -(data[f"{s}AnklePlantarFlexionAngle"] - ANKLE_OFFSET)
        tl = stance_from_events(t, ev[f"{leg[0]}hs"], ev[f"{leg[0]}to"])
        stance[leg] = tl
        grf[leg] = data[f"{s}GRF_y"]
    first = max(int(np.argmax(stance[leg] >= 0)) for leg in LEGS)
    if any(np.all(stance[leg] < 0) for leg in LEGS) or first >= t.size - 2:
        raise MotionIdError(f"{ev_path}: the events leave no samples with both feet's phase known")
    keep = slice(first, None)
    belt = -0.5 * (data["LeftBeltSpeed"] + data["RightBeltSpeed"])
    meta = {"source": str(path), "trunk": "not in the file; taken upright (0 rad)",
            "mass_kg": mass, "format": "Moore et al. 2015 (VU-HMS tutorial)"}
    return WalkingRecording(t[keep], {k: v[keep] for k, v in angles.items()}, belt[keep],
                            {k: v[keep] for k, v in stance.items()},
                            {k: v[keep] for k, v in grf.items()}, meta)
