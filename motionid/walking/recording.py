"""The walking recording: seven joint angles, belt speed and gait events, with a CSV form.

CSV layout (one header line, comma separated, SI units, ``#`` lines are comments):
``time, belt_velocity, trunk, right_hip, right_knee, right_ankle, left_hip, left_knee,
left_ankle`` [s, m/s, rad] and the gait events either as ``right_stance, left_stance`` (1 in
stance, 0 in swing) or as vertical ground reaction forces ``right_grf_y, left_grf_y`` [N], from
which heel strikes and toe offs are detected (:func:`motionid.gait_events.detect_events`).
Angles may be given in degrees with a ``_deg`` suffix. ``belt_velocity`` is the belt surface
velocity along +x (about ``-speed`` when walking forward); ``belt_speed`` (positive) is accepted
instead.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, ClassVar

import numpy as np

from motionid.errors import MotionIdError
from motionid.lab.gait_events import detect_events, phase_timeline
from motionid.timeseries import TimeSeries
from motionid.walking.reference import ANGLE_NAMES

LEGS = ("right", "left")


@dataclass(frozen=True)
class WalkingRecording(TimeSeries):
    """Measured walking on a treadmill with belt-speed perturbations.

    A :class:`~motionid.timeseries.TimeSeries` (``time`` [s], window, duration, rate,
    resampling): stance is resampled by holding, not interpolated.

    Parameters
    ----------
    angles : dict of str to ndarray
        The seven angles of :data:`~motionid.walking.reference.ANGLE_NAMES` [rad].
    belt_velocity : ndarray, shape (n,)
        Belt surface velocity along +x [m/s].
    stance : dict of str to ndarray
        ``"right"``, ``"left"``: 1 in stance, 0 in swing (from gait events).
    grf : dict of str to ndarray, optional
        Vertical ground reaction force per foot [N].
    meta : dict
        Free-form metadata (truth of a synthetic recording, source file ...).
    """

    angles: dict[str, np.ndarray]
    belt_velocity: np.ndarray | None
    stance: dict[str, np.ndarray] | None
    grf: dict[str, np.ndarray] | None = None
    meta: dict[str, Any] = field(default_factory=dict)

    noun: ClassVar[str] = "walking recording"
    sample_fields: ClassVar[tuple[str, ...]] = ("angles", "belt_velocity", "stance", "grf")
    held_fields: ClassVar[tuple[str, ...]] = ("stance",)

    def __post_init__(self) -> None:
        super().__post_init__()
        src = self.label()
        if self.belt_velocity is None:
            raise MotionIdError(f"{src}: no belt speed (column belt_velocity or belt_speed); the "
                                f"belt-speed perturbation is the input of the walking model")
        missing = [a for a in ANGLE_NAMES if a not in self.angles]
        if missing:
            raise MotionIdError(f"{src}: missing angle column(s) {missing}")
        grf = None if self.grf is None else {k: self.column(f"{k}_grf_y", self.grf[k])
                                             for k in LEGS}
        stance = self.stance
        if stance is None and grf is not None:
            stance = {leg: phase_timeline(self.time, detect_events(self.time, grf[leg]))
                      for leg in LEGS}
        if stance is None:
            raise MotionIdError(f"{src}: no gait events (columns right_stance/left_stance or "
                                f"right_grf_y/left_grf_y); stance and swing timing come from them")
        object.__setattr__(self, "angles", {k: self.column(k, self.angles[k]) for k in ANGLE_NAMES})
        object.__setattr__(self, "belt_velocity", self.column("belt_velocity", self.belt_velocity))
        object.__setattr__(self, "stance", {k: self.column(f"{k}_stance", stance[k]).astype(int)
                                            for k in LEGS})
        object.__setattr__(self, "grf", grf)
        object.__setattr__(self, "meta", dict(self.meta))

    def label(self) -> str:
        return self.meta.get("source", self.noun)

    def angle_matrix(self) -> np.ndarray:
        """The seven angles as an (n, 7) array [rad]."""
        return np.column_stack([self.angles[a] for a in ANGLE_NAMES])

    def at(self, times: np.ndarray) -> tuple[np.ndarray, np.ndarray, dict[str, np.ndarray]]:
        """Angles (N, 7) [rad], belt velocity (N,) [m/s] and stance at ``times``.

        Angles and belt velocity are interpolated linearly; stance is that of the first sample
        at or after each time (:meth:`~motionid.timeseries.TimeSeries.held_at`).
        """
        return (self.values_at(self.angle_matrix(), times),
                self.values_at(self.belt_velocity, times),
                {k: self.held_at(v, times) for k, v in self.stance.items()})

    def write_csv(self, path: str | Path) -> Path:
        """Write the CSV layout of this module (angles in rad)."""
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        cols = {"time": self.time, "belt_velocity": self.belt_velocity,
                **{a: self.angles[a] for a in ANGLE_NAMES},
                **{f"{k}_stance": self.stance[k] for k in LEGS}}
        if self.grf is not None:
            cols.update({f"{k}_grf_y": self.grf[k] for k in LEGS})
        data = np.column_stack(list(cols.values()))
        np.savetxt(path, data, delimiter=",", header=",".join(cols), comments="", fmt="%.9g")
        return path


def read_walking_csv(path: str | Path) -> WalkingRecording:
    """Read a walking recording (layout in the module docstring).

    Raises
    ------
    MotionIdError
        For a missing file, a missing column (angles, belt speed, gait events) or bad values.
    """
    path = Path(path)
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
    col = {h: data[:, i] for i, h in enumerate(header)}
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
