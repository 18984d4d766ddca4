"""A standing recording from any file that holds one, and to a file by its name.

Read: a processed excerpt folder (:mod:`motionid.io.excerpt`); a ``.mot``/``.sto`` (OpenSim
IK results or :func:`write_recording`'s own); the recording CSV of :mod:`motionid.io.csv`; any
other delimited table of processed angles (:mod:`motionid.io.angle_table`: column map, angle
units, delimiter). Every recording read is checked (:mod:`motionid.io.plausibility`).

Write: ``.csv`` (:func:`motionid.io.csv.write_csv`) or ``.mot``/``.sto`` (OpenSim, angles in
degrees with ``inDegrees=yes``, every column's unit in the header); other names are refused.
"""

from __future__ import annotations

from pathlib import Path

from motionid.errors import MotionIdError
from motionid.io.angle_table import read_angle_table, recording_from_table
from motionid.io.csv import REQUIRED, read_csv, write_csv
from motionid.io.excerpt import is_excerpt_folder, read_excerpt
from motionid.io.plausibility import check_recording
from motionid.recording import Recording

#: Units of the columns :func:`write_recording` writes.
RECORDING_UNITS = {"time": "s", "ankle_angle": "rad", "hip_angle": "rad",
                   "platform_acceleration": "m/s^2", "platform_velocity": "m/s",
                   "ankle_rate": "rad/s", "hip_rate": "rad/s"}
WRITABLE = (".csv", ".mot", ".sto")


def _is_recording_csv(path: Path) -> bool:
    """Whether the first non-comment line is a comma-separated header with the recording's
    column names (the layout :func:`read_csv` reads)."""
    from motionid.io.text_decode import read_text_file

    for line in read_text_file(path, "a recording table").splitlines():
        if not line.strip() or line.lstrip().startswith("#"):
            continue
        if ";" in line or "," not in line:
            return False
        names = {c.strip().removesuffix("_deg") for c in line.split(",")}
        return set(REQUIRED) <= names
    return False


def read_recording(path: str | Path, columns: dict[str, str] | None = None,
                   angle_units: str | None = None, static_platform: bool = False) -> Recording:
    """Read and check a standing recording (sources in the module docstring).

    Parameters
    ----------
    path : str or Path
        File or excerpt folder.
    columns : dict, optional
        Role -> column (:func:`motionid.io.angle_table.parse_column_map`).
    angle_units : {"deg", "rad"}, optional
        Unit of angle columns whose name does not say.
    static_platform : bool
        The table has no platform column: the platform did not move.

    Returns
    -------
    Recording
        Refused or warned about by :func:`~motionid.io.plausibility.check_recording`.
    """
    p = Path(path)
    options = bool(columns) or angle_units is not None or static_platform
    if is_excerpt_folder(p):
        if options:
            raise MotionIdError(f"{p}: an excerpt folder has fixed columns; --columns, "
                                f"--angle-units and --static-platform do not apply")
        return check_recording(read_excerpt(p), str(p))
    if p.is_dir():
        raise MotionIdError(f"{p}: folder has no JointsGF*.txt file (excerpt layout)")
    if not p.is_file():
        raise MotionIdError(f"{p}: {'file does not exist' if p.suffix else 'no such file or folder'}")
    if p.suffix.lower() in (".mot", ".sto"):
        from motionid.io.opensim import read_mot

        rec = recording_from_table(read_mot(p), columns, angle_units, static_platform)
    elif not options and _is_recording_csv(p):
        rec = read_csv(p)
    else:
        rec = read_angle_table(p, columns, angle_units, static_platform)
    return check_recording(rec, str(p))


def check_recording_name(path: str | Path) -> Path:
    """``path`` if a recording can be written under its name (:data:`WRITABLE`), else a
    :class:`MotionIdError` naming it (call before the work that makes the recording)."""
    path = Path(path)
    if path.suffix.lower() not in WRITABLE:
        raise MotionIdError(f"{path}: a recording is written as {', '.join(WRITABLE)}; the name "
                            f"ends in {path.suffix or 'nothing'!r}")
    return path


def write_recording(recording: Recording, path: str | Path, comment: str | None = None) -> Path:
    """Write ``recording`` as ``.csv`` or ``.mot``/``.sto`` (by the name; module docstring)."""
    from motionid.io.opensim import write_mot

    path = check_recording_name(path)
    if path.suffix.lower() == ".csv":
        return write_csv(recording, path, comment=comment)
    cols = {"time": recording.time, "ankle_angle": recording.angles["ankle"],
            "hip_angle": recording.angles["hip"],
            "platform_acceleration": recording.platform_acceleration}
    if recording.platform_velocity is not None:
        cols["platform_velocity"] = recording.platform_velocity
    if recording.rates is not None:
        cols |= {"ankle_rate": recording.rates["ankle"], "hip_rate": recording.rates["hip"]}
    text = ("motionid standing recording: angles counter-clockwise positive, platform "
            "acceleration positive along the plant's +x" + (f"\n{comment}" if comment else ""))
    return write_mot(cols, path, name="recording", comment=text,
                     units={c: RECORDING_UNITS[c] for c in cols})
