"""Winter's average gait cycle as a time-scaled, periodic reference; swing-path shapes from it.

Winter's normal-cadence table (``motionid/data/models/Winter_normal.csv``: hip, knee, ankle in
degrees at 0, 2, ..., 100 % of the cycle from right heel strike; cycle 1.1396 s at 1.325 m/s) is
turned into a smooth periodic function by a Fourier series (8 harmonics; it reproduces the
table to about 0.3 degrees). Conventions are converted to the gait plant's: hip flexion
positive (as Winter), knee *extension* positive (Winter's knee flexion with the sign reversed),
ankle dorsiflexion positive (as Winter); the left leg lags by half a cycle; the trunk reference is
upright (0 rad, Winter gives no trunk angle).

Other speeds: the cycle duration is scaled as ``T(v) = 1.1396 s * sqrt(1.325 / v)``, the
angles are kept (a modelling choice of the synthetic generator, not a claim about people).
"""

from __future__ import annotations

from functools import lru_cache
from importlib import resources
from typing import Any

import casadi as ca
import numpy as np

from motionid.controllers.footplacement import FootPlacementController
from motionid.errors import MotionIdError
from motionid.swing_path import SwingPath, fit_swing_path

WINTER_CYCLE = 1.1396  # [s]
WINTER_SPEED = 1.325  # [m/s]
#: Toe off of Winter's cycle (vertical force below 0.4 N/kg, i.e. 30 N at 75 kg).
STANCE_FRACTION = 0.62

HARMONICS = 8


@lru_cache(maxsize=1)
def winter_gait_cycle() -> dict[str, np.ndarray]:
    """Winter's table: ``percent`` and ``hip``, ``knee``, ``ankle`` [deg, Winter's signs]."""
    text = resources.files("motionid").joinpath("data/models/Winter_normal.csv").read_text(
        encoding="utf-8-sig")
    rows = []
    for line in text.splitlines():
        cells = line.split(",")
        if len(cells) < 7 or not cells[0].strip().isdigit():
            continue
        rows.append([float(cells[1]), float(cells[4]), float(cells[5]), float(cells[6])])
    if len(rows) < 20:
        raise MotionIdError(f"Winter_normal.csv: expected 51 data rows, found {len(rows)}")
    a = np.array(rows)
    return {"percent": a[:, 0], "hip": a[:, 1], "knee": a[:, 2], "ankle": a[:, 3]}


@lru_cache(maxsize=1)
def _fourier() -> dict[str, np.ndarray]:
    tab = winter_gait_cycle()
    keep = tab["percent"] < 100.0  # 100 % repeats 0 %
    phase = 2 * np.pi * tab["percent"][keep] / 100.0
    basis = _basis(phase)
    out = {}
    for name, sign in (("hip", 1.0), ("knee", -1.0), ("ankle", 1.0)):
        y = sign * np.radians(tab[name][keep])
        out[name] = np.linalg.lstsq(basis, y, rcond=None)[0]
    return out


def _basis(phase: np.ndarray) -> np.ndarray:
    cols = [np.ones_like(phase)]
    for n in range(1, HARMONICS + 1):
        cols += [np.cos(n * phase), np.sin(n * phase)]
    return np.column_stack(cols)


def cycle_duration(speed: float) -> float:
    """Gait-cycle duration [s] at walking speed ``speed`` [m/s] (Winter's, scaled)."""
    if not np.isfinite(speed) or not 0.3 <= speed <= 2.5:
        raise MotionIdError(f"walking speed must be 0.3 to 2.5 m/s, got {speed!r}")
    return WINTER_CYCLE * float(np.sqrt(WINTER_SPEED / speed))


def leg_angles(phase: np.ndarray) -> np.ndarray:
    """Hip, knee, ankle [rad] (plant conventions) of one leg at cycle phase 0-1, shape (n, 3)."""
    b = _basis(2 * np.pi * np.asarray(phase, dtype=float))
    f = _fourier()
    return np.column_stack([b @ f["hip"], b @ f["knee"], b @ f["ankle"]])


def reference_angles(time: np.ndarray, speed: float, offset: float = 0.0) -> np.ndarray:
    """The seven tracked angles (:data:`motionid.walking_recording.ANGLE_NAMES`) [rad] at
    ``time`` [s], shape (n, 7).

    The right heel strikes at ``offset`` [s] and every cycle duration after it.
    """
    t = np.asarray(time, dtype=float)
    phase = (t - offset) / cycle_duration(speed)
    right = leg_angles(phase % 1.0)
    left = leg_angles((phase - 0.5) % 1.0)
    return np.column_stack([np.zeros_like(t), right, left])


def stance_timeline(time: np.ndarray, speed: float, offset: float = 0.0) -> dict[str, np.ndarray]:
    """Stance (1) / swing (0) of each foot at ``time`` [s] for the reference gait."""
    phase = (np.asarray(time, dtype=float) - offset) / cycle_duration(speed)
    return {"right": ((phase % 1.0) < STANCE_FRACTION).astype(int),
            "left": (((phase - 0.5) % 1.0) < STANCE_FRACTION).astype(int)}


def _pose(angles: np.ndarray) -> np.ndarray:
    """Generalized coordinates with the pelvis at the origin, shape (n, 9)."""
    return np.column_stack([np.zeros(len(angles)), np.zeros(len(angles)), angles])


def swing_paths(plant, samples: int = 41) -> tuple[SwingPath, SwingPath, float]:
    """Swing-path shapes of the reference gait, in stance-ankle coordinates.

    The right ankle's path relative to the left ankle from right toe off to right heel strike is
    fitted with a 3rd-order normalized polynomial in x and a 5th-order one in y (the orders of
    the source's appendix E.1).

    Returns
    -------
    path_x, path_y : SwingPath
    y_target : float
        Height of the swing ankle relative to the stance ankle at touch-down [m].
    """
    phase = np.linspace(STANCE_FRACTION, 1.0, samples)
    ang = np.column_stack([np.zeros(samples), leg_angles(phase), leg_angles(phase - 0.5)])
    q = _pose(ang)
    marks = [np.asarray(plant.landmarks(ca.DM(qi))) for qi in q]
    rel = np.array([m[:, 2] - m[:, 4] for m in marks])  # right ankle - left ankle
    fx = fit_swing_path([rel[:, 0]], order=3).path
    fy = fit_swing_path([rel[:, 1]], order=5).path
    return fx, fy, float(rel[-1, 1])


def foot_placement_controller(plant: Any) -> tuple[FootPlacementController, float]:
    """Foot-placement controller of ``plant`` with swing paths from the reference gait.

    Returns the controller and the touch-down height of the swing ankle relative to the stance
    ankle [m].
    """
    px, py, y_target = swing_paths(plant)
    pp = plant.parameters
    return FootPlacementController(px, py, pp["lb"], pp["lc"], pp.leg_length, pp["g"]), y_target
