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
from typing import Any

import numpy as np

from motionid.errors import MotionIdError
from motionid.lab.gait_events import detect_events, phase_timeline
from motionid.walking.reference import ANGLE_NAMES

LEGS = ("right", "left")


@dataclass(frozen=True)
class WalkingRecording:
    """Measured walking on a treadmill with belt-speed perturbations.

    Parameters
    ----------
    time : ndarray, shape (n,)
        Sample times [s], strictly increasing.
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

    time: np.ndarray
    angles: dict[str, np.ndarray]
    belt_velocity: np.ndarray | None
    stance: dict[str, np.ndarray] | None
    grf: dict[str, np.ndarray] | None = None
    meta: dict[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        src = self.meta.get("source", "recording")
        t = np.asarray(self.time, dtype=float)
        if t.ndim != 1 or t.size < 3 or not np.all(np.diff(t) > 0):
            raise MotionIdError(f"{src}: time must be 1-D, strictly increasing, 3+ samples")
        if self.belt_velocity is None:
            raise MotionIdError(f"{src}: no belt speed (column belt_velocity or belt_speed); the "
                                f"belt-speed perturbation is the input of the walking model")
        missing = [a for a in ANGLE_NAMES if a not in self.angles]
        if missing:
            raise MotionIdError(f"{src}: missing angle column(s) {missing}")
        stance = self.stance
        if stance is None and self.grf is not None:
            stance = {}
            for leg in LEGS:
                ev = detect_events(t, self.grf[leg])
                stance[leg] = phase_timeline(t, ev)
        if stance is None:
            raise MotionIdError(f"{src}: no gait events (columns right_stance/left_stance or "
                                f"right_grf_y/left_grf_y); stance and swing timing come from them")
        for name, arr in [*self.angles.items(), ("belt_velocity", self.belt_velocity),
                          *[(f"{k}_stance", v) for k, v in stance.items()]]:
            a = np.asarray(arr, dtype=float)
            if a.shape != t.shape or not np.all(np.isfinite(a)):
                raise MotionIdError(f"{src}: column {name} must have {t.size} finite values")
        object.__setattr__(self, "time", t)
        object.__setattr__(self, "angles", {k: np.asarray(self.angles[k], dtype=float)
                                            for k in ANGLE_NAMES})
        object.__setattr__(self, "belt_velocity", np.asarray(self.belt_velocity, dtype=float))
        object.__setattr__(self, "stance", {k: np.asarray(stance[k]).astype(int) for k in LEGS})

    def angle_matrix(self) -> np.ndarray:
        """The seven angles as an (n, 7) array [rad]."""
        return np.column_stack([self.angles[a] for a in ANGLE_NAMES])

    def window(self, t0: float, t1: float) -> WalkingRecording:
        """The samples with ``t0 <= t <= t1`` [s]."""
        keep = (self.time >= t0 - 1e-9) & (self.time <= t1 + 1e-9)
        if keep.sum() < 3:
            raise MotionIdError(f"window {t0}-{t1} s holds {keep.sum()} samples of a recording "
                                f"spanning {self.time[0]:.3f}-{self.time[-1]:.3f} s")
        return WalkingRecording(self.time[keep], {k: v[keep] for k, v in self.angles.items()},
                                self.belt_velocity[keep], {k: v[keep] for k, v in self.stance.items()},
                                None if self.grf is None else {k: v[keep] for k, v in self.grf.items()},
                                self.meta)

    def at(self, times: np.ndarray) -> tuple[np.ndarray, np.ndarray, dict[str, np.ndarray]]:
        """Angles (N, 7) [rad], belt velocity (N,) [m/s] and stance (nearest sample) at ``times``."""
        tt = np.asarray(times, dtype=float)
        ang = np.column_stack([np.interp(tt, self.time, self.angles[a]) for a in ANGLE_NAMES])
        belt = np.interp(tt, self.time, self.belt_velocity)
        idx = np.clip(np.searchsorted(self.time, tt - 1e-9), 0, self.time.size - 1)
        return ang, belt, {k: v[idx] for k, v in self.stance.items()}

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
    return WalkingRecording(col["time"], angles, belt, stance, grf, {"source": str(path)})
