"""Reader for the processed standing-balance excerpt layout (Wang & van den Bogert 2020).

A folder holds, for trial ``NNNN``:

* ``JointsGFNNNN.txt`` (100 Hz) or ``JointsGFLNNNN.txt`` (50 Hz): time [s], ankle angle [deg],
  hip angle [deg], ankle rate [deg/s], hip rate [deg/s];
* ``SwayNNNN.txt`` / ``SwayLNNNN.txt``: time [s], platform position [m], velocity [m/s],
  acceleration [m/s^2];
* ``Para_Winter_SubjXX.txt``: the seven segment parameters (see
  :meth:`motionid.plants.SegmentParameters.from_file`).

Sign convention: the excerpt's platform axis points opposite to the plant's +x, so the reader
returns ``platform_acceleration = -(acceleration column)`` and ``platform_velocity =
-(velocity column)`` (checked: deterministic PD on 160-260 s, 6 Hz filtered, fits with RMS 1.061 deg
with this sign, 1.35 deg with the other). Degrees are converted to radians here.
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np

from motionid.errors import MotionIdError
from motionid.io.text_table import read_numeric_table
from motionid.plants.anthropometry import SegmentParameters
from motionid.recording import Recording


def _one(folder: Path, pattern: str) -> Path | None:
    hits = sorted(folder.glob(pattern))
    if len(hits) > 1:
        names = ", ".join(h.name for h in hits)
        raise MotionIdError(f"{folder}: several files match {pattern!r} ({names}); keep one")
    return hits[0] if hits else None


def trial_number(path: Path) -> str | None:
    """The trial number in a file name (``JointsGF0003.txt`` -> ``"0003"``), or None."""
    m = re.search(r"(\d+)\D*$", path.stem)
    return m.group(1) if m else None


def _same_trial(folder: Path, joints_file: Path, sway_file: Path) -> None:
    a, b = trial_number(joints_file), trial_number(sway_file)
    if a is not None and b is not None and int(a) != int(b):
        raise MotionIdError(
            f"{folder}: {joints_file.name} is trial {a} but {sway_file.name} is trial {b}; the "
            f"angles and the platform motion must come from the same trial (keep one pair)"
        )


def is_excerpt_folder(path: str | Path) -> bool:
    """True when ``path`` is a folder with a ``JointsGF*`` file."""
    p = Path(path)
    return p.is_dir() and any(p.glob("JointsGF*.txt"))


def read_excerpt(folder: str | Path, rate: str = "auto") -> Recording:
    """Read a processed excerpt folder into a :class:`Recording`.

    Parameters
    ----------
    folder : str or Path
        The folder.
    rate : {"auto", "100", "50"}
        Which files to read: ``JointsGF``/``Sway`` (100 Hz) or ``JointsGFL``/``SwayL`` (50 Hz);
        ``auto`` prefers 100 Hz when both exist.
    """
    folder = Path(folder)
    if not folder.is_dir():
        raise MotionIdError(f"{folder}: not a folder")
    high = (_one(folder, "JointsGF[0-9]*.txt"), _one(folder, "Sway[0-9]*.txt"))
    low = (_one(folder, "JointsGFL*.txt"), _one(folder, "SwayL*.txt"))
    if rate not in {"auto", "100", "50"}:
        raise MotionIdError(f"rate must be 'auto', '100' or '50', got {rate!r}")
    if rate == "100" or (rate == "auto" and all(high)):
        joints_file, sway_file = high
    else:
        joints_file, sway_file = low
    if joints_file is None or sway_file is None:
        raise MotionIdError(
            f"{folder}: needs a JointsGF*.txt and a Sway*.txt file of the same rate "
            f"(found {[p.name for p in folder.iterdir()]})"
        )
    _same_trial(folder, joints_file, sway_file)
    joints = read_numeric_table(joints_file, n_columns=5)
    sway = read_numeric_table(sway_file, n_columns=4)
    if joints.shape[0] != sway.shape[0] or not np.allclose(joints[:, 0], sway[:, 0]):
        raise MotionIdError(
            f"{joints_file.name} ({joints.shape[0]} rows) and {sway_file.name} "
            f"({sway.shape[0]} rows) do not share the same time stamps"
        )
    deg = np.pi / 180.0
    rates = {"ankle": joints[:, 3] * deg, "hip": joints[:, 4] * deg}
    para = _one(folder, "Para_Winter_*.txt")
    meta = {
        "source": str(folder),
        "joints_file": joints_file.name,
        "sway_file": sway_file.name,
        "sign_convention": "platform_acceleration = -(Sway acceleration column)",
    }
    if para is not None:
        meta["segments"] = SegmentParameters.from_file(para).to_dict()
    try:
        return Recording(
            time=joints[:, 0],
            angles={"ankle": joints[:, 1] * deg, "hip": joints[:, 2] * deg},
            platform_acceleration=-sway[:, 3],
            platform_velocity=-sway[:, 2],
            rates=rates,
            meta=meta,
        )
    except MotionIdError as exc:
        raise MotionIdError(f"{joints_file} / {sway_file.name}: {exc}") from None
