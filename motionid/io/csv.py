"""Plain CSV recordings.

Layout: a header row with ``time`` [s], ``ankle_angle`` and ``hip_angle`` [rad],
``platform_acceleration`` [m/s^2] (plant convention: positive along +x), optionally
``platform_velocity`` [m/s], ``ankle_rate`` and ``hip_rate`` [rad/s]. Lines starting with ``#``
are comments. Columns named with a ``_deg`` suffix (``ankle_angle_deg``) are accepted and
converted to radians.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from motionid.errors import MotionIdError
from motionid.recording import Recording

REQUIRED = ("time", "ankle_angle", "hip_angle", "platform_acceleration")
OPTIONAL = ("platform_velocity", "ankle_rate", "hip_rate")


def read_csv(path: str | Path) -> Recording:
    """Read a recording CSV (layout in the module docstring)."""
    path = Path(path)
    if not path.is_file():
        raise MotionIdError(f"{path}: file does not exist")
    if b"\x00" in path.read_bytes()[:4096]:
        raise MotionIdError(f"{path}: looks like a binary file, expected CSV text")
    try:
        df = pd.read_csv(path, comment="#", skipinitialspace=True)
    except pd.errors.EmptyDataError:
        raise MotionIdError(f"{path}: file is empty") from None
    except (pd.errors.ParserError, UnicodeDecodeError) as exc:
        raise MotionIdError(f"{path}: cannot parse as CSV: {exc}") from None
    cols = [str(c).strip() for c in df.columns]
    dup = sorted({c for c in cols if cols.count(c) > 1 or c.endswith(".1")})
    if dup:
        raise MotionIdError(f"{path}: duplicated column(s) {dup}")
    df.columns = cols
    deg = np.pi / 180.0
    for name in ("ankle_angle", "hip_angle", "ankle_rate", "hip_rate"):
        if f"{name}_deg" in df.columns:
            if name in df.columns:
                raise MotionIdError(f"{path}: both {name!r} and {name + '_deg'!r} are given")
            df[name] = df.pop(f"{name}_deg") * deg
    missing = [c for c in REQUIRED if c not in df.columns]
    if missing:
        raise MotionIdError(
            f"{path}: missing column(s) {missing}; found {list(df.columns)} "
            f"(required: {list(REQUIRED)})"
        )
    if len(df) == 0:
        raise MotionIdError(f"{path}: no data rows")
    for c in [c for c in (*REQUIRED, *OPTIONAL) if c in df.columns]:
        values = pd.to_numeric(df[c], errors="coerce")
        bad = np.flatnonzero(values.isna().to_numpy())
        if bad.size:
            row = bad[0]
            raise MotionIdError(
                f"{path}, data row {row + 1}, column {c!r}: {df[c].iloc[row]!r} is not a number"
            )
        df[c] = values.astype(float)
    rates = None
    if "ankle_rate" in df.columns and "hip_rate" in df.columns:
        rates = {"ankle": df["ankle_rate"].to_numpy(), "hip": df["hip_rate"].to_numpy()}
    try:
        return Recording(
            time=df["time"].to_numpy(),
            angles={"ankle": df["ankle_angle"].to_numpy(), "hip": df["hip_angle"].to_numpy()},
            platform_acceleration=df["platform_acceleration"].to_numpy(),
            platform_velocity=(
                df["platform_velocity"].to_numpy() if "platform_velocity" in df.columns else None
            ),
            rates=rates,
            meta={"source": str(path)},
        )
    except MotionIdError as exc:
        raise MotionIdError(f"{path}: {exc}") from None


def write_csv(recording: Recording, path: str | Path, comment: str | None = None) -> Path:
    """Write a recording in the CSV layout that :func:`read_csv` reads."""
    path = Path(path)
    cols = {"time": recording.time}
    for j in ("ankle", "hip"):
        cols[f"{j}_angle"] = recording.angles[j]
    cols["platform_acceleration"] = recording.platform_acceleration
    if recording.platform_velocity is not None:
        cols["platform_velocity"] = recording.platform_velocity
    if recording.rates is not None:
        for j in ("ankle", "hip"):
            cols[f"{j}_rate"] = recording.rates[j]
    with path.open("w") as fh:
        fh.write("# motionid recording: SI units (s, rad, rad/s, m/s, m/s^2); angles positive\n")
        fh.write("# counter-clockwise, platform acceleration positive along the plant's +x\n")
        if comment:
            for line in comment.splitlines():
                fh.write(f"# {line}\n")
        pd.DataFrame(cols).to_csv(fh, index=False, float_format="%.10g")
    return path
