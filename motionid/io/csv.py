"""Plain CSV recordings.

Layout: a header row with ``time`` [s], ``ankle_angle`` and ``hip_angle`` [rad],
``platform_acceleration`` [m/s^2] (plant convention: positive along +x), optionally
``platform_velocity`` [m/s], ``ankle_rate`` and ``hip_rate`` [rad/s]. Lines starting with ``#``
are comments. Columns named with a ``_deg`` suffix (``ankle_angle_deg``) are accepted and
converted to radians.

pandas (about half a second to import) is imported by the functions that read and write.
"""

from __future__ import annotations

import io
import warnings
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from motionid.errors import MotionIdError
from motionid.io.text_table import is_number
from motionid.recording import Recording

if TYPE_CHECKING:
    import pandas as pd

REQUIRED = ("time", "ankle_angle", "hip_angle", "platform_acceleration")
OPTIONAL = ("platform_velocity", "ankle_rate", "hip_rate")


def read_csv(path: str | Path) -> Recording:
    """Read a recording CSV (layout in the module docstring)."""
    import pandas as pd

    from motionid.io.text_decode import read_text_file

    path = Path(path)
    text = read_text_file(path, "CSV text")
    header = _header(path, text)  # raises for rows whose field count differs from the header
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", pd.errors.ParserWarning)
            # only an empty cell is missing: 'nan', 'NA' ... stay text, so that messages quote them
            df = pd.read_csv(io.StringIO(text), comment="#", skipinitialspace=True,
                             index_col=False, keep_default_na=False, na_values=[""])
    except pd.errors.EmptyDataError:
        raise MotionIdError(f"{path}: file is empty") from None
    except pd.errors.ParserError as exc:
        raise MotionIdError(f"{path}: cannot parse as CSV: {exc}") from None
    dup = sorted({c for c in header if header.count(c) > 1})
    if dup:
        raise MotionIdError(f"{path}: duplicated column(s) {dup}")
    df.columns = [str(c).strip() for c in df.columns]
    deg = np.pi / 180.0
    for name in ("ankle_angle", "hip_angle", "ankle_rate", "hip_rate"):
        if f"{name}_deg" in df.columns:
            if name in df.columns:
                raise MotionIdError(f"{path}: both {name!r} and {name + '_deg'!r} are given")
            df[name] = _numeric(path, df, f"{name}_deg") * deg
            df.pop(f"{name}_deg")
    missing = [c for c in REQUIRED if c not in df.columns]
    if missing:
        raise MotionIdError(
            f"{path}: missing column(s) {missing}; found {list(df.columns)} "
            f"(required: {list(REQUIRED)})"
        )
    if len(df) == 0:
        raise MotionIdError(f"{path}: no data rows")
    for c in [c for c in (*REQUIRED, *OPTIONAL) if c in df.columns]:
        df[c] = _numeric(path, df, c)
    if ("ankle_rate" in df.columns) != ("hip_rate" in df.columns):
        raise MotionIdError(f"{path}: give both 'ankle_rate' and 'hip_rate' or neither")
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


def _header(path: Path, text: str) -> list[str]:
    """Column names of the first non-comment line; every data line must have as many fields."""
    header: list[str] | None = None
    for lineno, line in enumerate(text.splitlines(), start=1):
        if not line.strip() or line.lstrip().startswith("#"):
            continue
        fields = line.split(",")
        if header is None:
            header = [c.strip() for c in fields]
        elif len(fields) != len(header) and '"' not in line:
            raise MotionIdError(
                f"{path}, line {lineno}: {len(fields)} fields, the header has {len(header)}"
            )
    return header or []


def _numeric(path: Path, df: pd.DataFrame, column: str) -> pd.Series:
    """Column as floats; the first non-numeric or missing cell is an error naming row and value."""
    import pandas as pd

    raw = df[column]
    if raw.dtype == bool:
        raise MotionIdError(f"{path}, column {column!r}: holds true/false values, not numbers")
    values = pd.to_numeric(raw, errors="coerce")
    bad = np.flatnonzero(values.isna().to_numpy())
    if bad.size:
        row = bad[0]
        cell = raw.iloc[row]
        if pd.isna(cell):
            what = "an empty cell is not a number"
        elif is_number(str(cell)):
            what = f"{str(cell)!r} is not a number (a missing value; this column may have none)"
        else:
            what = f"{str(cell)!r} is not a number"
        raise MotionIdError(f"{path}, data row {row + 1}, column {column!r}: {what}")
    return values.astype(float)


def write_csv(recording: Recording, path: str | Path, comment: str | None = None) -> Path:
    """Write a recording in the CSV layout that :func:`read_csv` reads."""
    import pandas as pd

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
