"""The walking recording: seven joint angles, belt speed and gait events.

Its CSV form is read by :func:`motionid.io.walking_csv.read_walking_csv` and written by
:meth:`WalkingRecording.write_csv`. CSV layout (one header line, comma separated, SI units,
``#`` lines are comments):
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

LEGS = ("right", "left")
#: The tracked angles of walking, in the order of the gait model's coordinates.
ANGLE_NAMES = ("trunk", "right_hip", "right_knee", "right_ankle",
               "left_hip", "left_knee", "left_ankle")


@dataclass(frozen=True)
class WalkingRecording(TimeSeries):
    """Measured walking on a treadmill with belt-speed perturbations.

    A :class:`~motionid.timeseries.TimeSeries` (``time`` [s], window, duration, rate,
    resampling): stance is resampled by holding, not interpolated.

    Parameters
    ----------
    angles : dict of str to ndarray
        The seven angles of :data:`ANGLE_NAMES` [rad].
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
