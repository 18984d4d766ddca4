"""Plain CSV tables of time series (any columns), with units in the header.

Layout: optional ``#`` comment lines, a header row, numeric rows separated by commas. The time
column is ``time`` (or ``time_s``, ``Time``, ``TimeStamp``) in seconds. A column's unit is
given by a bracket (``knee_angle [deg]``) or a ``_deg`` suffix (``knee_angle_deg``); degrees
(and deg/s) are converted to radians (rad/s) and millimetres to metres, and the column is then
named without the unit. Giving the same quantity twice in different units
(``knee_angle`` and ``knee_angle_deg``) is an error. Marker columns ``NAME.PosX/Y/Z`` are metres
in the OpenSim frame unless the file says ``# frame: dflow`` or ``# frame: sagittal``.
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np

from motionid.errors import MotionIdError
from motionid.frames import check_frame
from motionid.io.delimited import parse_delimited
from motionid.signal_table import SignalTable
from motionid.timeseries import check_time

_TIME_NAMES = ("time", "time_s", "Time", "TimeStamp")
_CONVERT = {"deg": (np.pi / 180.0, "rad"), "deg/s": (np.pi / 180.0, "rad/s"),
            "mm": (1e-3, "m"), "rad": (1.0, "rad"), "rad/s": (1.0, "rad/s"), "m": (1.0, "m"),
            "s": (1.0, "s")}
_BRACKET = re.compile(r"^(.*?)\s*\[([^\]]*)\]$")


def _name_unit(column: str) -> tuple[str, str]:
    m = _BRACKET.match(column)
    if m:
        return m.group(1).strip(), m.group(2).strip()
    if column.endswith("_deg"):
        return column[:-4], "deg"
    if column.endswith(".PosX") or column.endswith(".PosY") or column.endswith(".PosZ"):
        return column, "m"
    return column, "?"


def read_table_csv(path: str | Path) -> SignalTable:
    """Read a plain CSV table (layout in the module docstring).

    Returns
    -------
    SignalTable
        SI units (degrees and millimetres converted); ``units`` says what each column holds.
    """
    parsed = parse_delimited(path, delimiter=",", comment="#", header_prefix="",
                             allow_missing=True)
    frame = "opensim"
    for _, text in parsed.comments:
        if text.lower().startswith("frame:"):
            frame = text.split(":", 1)[1].strip()
            try:
                frame = check_frame(frame)
            except MotionIdError as exc:
                raise MotionIdError(f"{parsed.path}: '# frame: {frame}': {exc}") from None
    time_col = next((h for h in parsed.header if _name_unit(h)[0] in _TIME_NAMES), None)
    if time_col is None:
        raise MotionIdError(
            f"{parsed.path}, line {parsed.header_line}: no time column (one of "
            f"{', '.join(_TIME_NAMES)}); header {parsed.header[:6]}"
        )
    t = parsed.column(time_col)
    check_time(parsed.path, t, parsed.lines, time_col)
    data: dict[str, np.ndarray] = {}
    units: dict[str, str] = {}
    origin: dict[str, str] = {}
    for j, h in enumerate(parsed.header):
        if h == time_col:
            continue
        name, unit = _name_unit(h)
        if name in data:
            raise MotionIdError(
                f"{parsed.path}, line {parsed.header_line}: columns {origin[name]!r} and {h!r} "
                f"give {name!r} twice (mixed units?)"
            )
        v = parsed.values[:, j]
        bad = np.flatnonzero(np.isnan(v))
        if bad.size and not name.endswith((".PosX", ".PosY", ".PosZ")):
            raise MotionIdError(f"{parsed.path}, line {parsed.lines[bad[0]]}, column {h!r}: "
                                f"missing value")
        scale, si = _CONVERT.get(unit, (1.0, unit))
        data[name], units[name], origin[name] = v * scale, si, h
    return SignalTable(time=t, data=data, units=units, source=str(parsed.path), frame=frame,
                       meta={"format": "csv"})


def write_table_csv(columns: dict[str, np.ndarray], path: str | Path,
                    units: dict[str, str] | None = None, comment: str | None = None) -> Path:
    """Write columns as CSV: ``#`` comment lines (``comment``, then one ``# units:`` line), the
    header and the rows (10 significant digits).

    Parameters
    ----------
    columns : dict of str to ndarray
        Equal-length columns, ``time`` first by convention.
    path : str or Path
    units : dict, optional
        Unit of each column, written in a comment line.
    comment : str, optional
        Free text written as comment lines before the header.
    """
    path = Path(path)
    names = list(columns)
    if not names:
        raise MotionIdError("write_table_csv: no columns")
    arrays = [np.asarray(columns[c], dtype=float) for c in names]
    n = arrays[0].size
    for c, a in zip(names, arrays, strict=True):
        if a.shape != (n,):
            raise MotionIdError(f"write_table_csv: column {c!r} has shape {a.shape}, not ({n},)")
        if "," in c:
            raise MotionIdError(f"write_table_csv: column name {c!r} contains a comma")
    with path.open("w") as fh:
        for line in (comment or "").splitlines():
            fh.write(f"# {line}\n")
        if units:
            fh.write("# units: " + ", ".join(f"{c} [{units.get(c, '?')}]" for c in names) + "\n")
        fh.write(",".join(names) + "\n")
        data = np.column_stack(arrays)
        for row in data:
            fh.write(",".join("" if np.isnan(v) else f"{v:.10g}" for v in row) + "\n")
    return path


def write_signal_table(table: SignalTable, path: str | Path, comment: str | None = None) -> Path:
    """Write a :class:`SignalTable` as CSV that :func:`read_table_csv` reads back."""
    cols = {"time": table.time, **table.data}
    units = {"time": "s", **table.units}
    text = f"frame: {table.frame}" + (f"\n{comment}" if comment else "")
    return write_table_csv(cols, path, units=units, comment=text)
