"""Joint angles processed elsewhere (spreadsheets, lab software, OpenSim IK) as a Recording.

A processed table names its columns its own way (``Time, AnkleAngle, HipAngle, PlatformAcc``;
``ankle_angle_r`` in an OpenSim IK ``.mot``) and may be a European spreadsheet export (``;``
between cells, ``,`` as the decimal mark). The recording's *roles* are :data:`ROLES`; a column
map (``--columns time=Time,ankle_angle=-AnkleAngle``) says which column plays which role, a
leading ``-`` flipping its sign. Without a map a column plays a role when its name, lowercased
and stripped of everything but letters and digits and of a unit, equals the role's
(``AnkleAngle``, ``ankle angle [deg]`` and ``ANKLE_ANGLE_deg`` all play ``ankle_angle``).

Units of angles and rates: the column's own (``[deg]``, ``_deg``; radians in a ``.mot`` after
its ``inDegrees``), else ``angle_units`` (``"deg"`` or ``"rad"``), else radians; a unit in the
name that contradicts ``angle_units`` is an error. What was used is stored in
``recording.meta["columns"]``.
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np

from motionid.errors import MotionIdError
from motionid.recording import Recording
from motionid.signal_table import SignalTable

#: What a column can stand for in a standing recording, and the unit it is stored in.
ROLES = {"time": "s", "ankle_angle": "rad", "hip_angle": "rad",
         "platform_acceleration": "m/s^2", "platform_velocity": "m/s", "ankle_rate": "rad/s",
         "hip_rate": "rad/s"}
REQUIRED_ROLES = ("time", "ankle_angle", "hip_angle", "platform_acceleration")
ANGLE_UNITS = ("deg", "rad")
_UNIT_IN_NAME = re.compile(r"^(.*?)\s*[\[(]\s*([^\])]+?)\s*[\])]$")


def parse_column_map(text: str | None) -> dict[str, str]:
    """``"time=Time,ankle_angle=-AnkleAngle"`` as ``{"time": "Time", "ankle_angle":
    "-AnkleAngle"}``; every key must be one of :data:`ROLES`."""
    out: dict[str, str] = {}
    for item in (text or "").split(","):
        item = item.strip()
        if not item:
            continue
        if "=" not in item:
            raise MotionIdError(f"--columns: {item!r} is not ROLE=COLUMN (roles: "
                                f"{', '.join(ROLES)})")
        role, column = (s.strip() for s in item.split("=", 1))
        if role not in ROLES:
            raise MotionIdError(f"--columns: unknown role {role!r}; roles: {', '.join(ROLES)}")
        if role in out:
            raise MotionIdError(f"--columns: role {role!r} given twice")
        if not column.lstrip("-"):
            raise MotionIdError(f"--columns: role {role!r} has no column name")
        out[role] = column
    return out


def _name_and_unit(column: str) -> tuple[str, str | None]:
    m = _UNIT_IN_NAME.match(column)
    if m:
        return m.group(1), m.group(2).replace("°", "deg").strip()
    for suffix, unit in (("_deg_s", "deg/s"), ("_degs", "deg/s"), ("_deg", "deg"),
                         ("_rad_s", "rad/s"), ("_rad", "rad")):
        if column.lower().endswith(suffix):
            return column[: -len(suffix)], unit
    return column, None


def _key(name: str) -> str:
    return re.sub(r"[^a-z0-9]", "", name.lower())


def _find(where: str, role: str, mapping: dict[str, str], columns: dict) -> tuple[str, float] | None:
    if role in mapping:
        name = mapping[role]
        sign = -1.0 if name.startswith("-") else 1.0
        name = name[1:].strip() if sign < 0 else name
        if name not in columns:
            raise MotionIdError(
                f"{where}: --columns {role}={mapping[role]}: no column {name!r}; the columns are "
                f"{list(columns)[:16]}"
            )
        return name, sign
    hits = [c for c in columns if _key(_name_and_unit(c)[0]) == _key(role)]
    if len(hits) > 1:
        raise MotionIdError(f"{where}: columns {hits} could all be {role!r}; name one with "
                            f"--columns {role}=COLUMN")
    return (hits[0], 1.0) if hits else None


def _angle_scale(where: str, column: str, stored_unit: str | None, name_unit: str | None,
                 angle_units: str | None, rate: bool) -> float:
    unit = name_unit or stored_unit
    if unit in (None, "?"):
        unit = (angle_units or "rad") + ("/s" if rate else "")
    elif angle_units is not None and unit.split("/")[0] != angle_units:
        raise MotionIdError(f"{where}, column {column!r}: holds {unit}, but --angle-units is "
                            f"{angle_units!r}")
    scales = {"deg": np.pi / 180.0, "rad": 1.0, "deg/s": np.pi / 180.0, "rad/s": 1.0}
    if unit not in scales:
        raise MotionIdError(f"{where}, column {column!r}: unit {unit!r} is not an angle"
                            f"{' rate' if rate else ''} unit (deg or rad)")
    return scales[unit]


def recording_from_columns(where: str, time: np.ndarray, columns: dict[str, np.ndarray],
                           units: dict[str, str] | None = None,
                           mapping: dict[str, str] | None = None, angle_units: str | None = None,
                           static_platform: bool = False, meta: dict | None = None) -> Recording:
    """A :class:`Recording` from named columns (roles and units in the module docstring).

    Parameters
    ----------
    where : str
        The source, for messages.
    time : ndarray
        Sample times [s].
    columns : dict of str to ndarray
        The other columns by name.
    units : dict, optional
        Units the reader already knows (``"rad"`` for a ``.mot`` angle ...).
    mapping : dict, optional
        Role -> column name (``-`` first: negated), see :func:`parse_column_map`.
    angle_units : {"deg", "rad"}, optional
        Unit of angle columns whose name and reader do not say.
    static_platform : bool
        No platform column: the platform did not move (acceleration 0).
    meta : dict, optional
        Added to the recording's metadata.
    """
    mapping = dict(mapping or {})
    units = units or {}
    if angle_units is not None and angle_units not in ANGLE_UNITS:
        raise MotionIdError(f"--angle-units must be one of {ANGLE_UNITS}, got {angle_units!r}")
    if "time" in mapping and mapping["time"].lstrip("-") in columns:
        time = columns[mapping["time"].lstrip("-")]
    found: dict[str, tuple[str, float]] = {}
    for role in ROLES:
        if role == "time" and "time" not in mapping:
            continue
        hit = _find(where, role, mapping, columns)
        if hit is not None:
            found[role] = hit
    missing = [r for r in REQUIRED_ROLES if r != "time" and r not in found
               and not (r == "platform_acceleration" and static_platform)]
    if missing:
        hint = ", ".join(f"{r}=COLUMN" for r in missing)
        raise MotionIdError(
            f"{where}: no column for {missing}; the columns are {list(columns)[:16]}; name them "
            f"with --columns {hint}"
            + (" (or --static-platform for a platform that did not move)"
               if "platform_acceleration" in missing else "")
        )
    values: dict[str, np.ndarray] = {}
    used: dict[str, str] = {}
    for role, (name, sign) in found.items():
        v = sign * np.asarray(columns[name], dtype=float)
        if role.endswith(("_angle", "_rate")):
            v = v * _angle_scale(where, name, units.get(name), _name_and_unit(name)[1],
                                 angle_units, rate=role.endswith("_rate"))
        values[role] = v
        used[role] = ("-" if sign < 0 else "") + name
    if "platform_acceleration" not in values:
        values["platform_acceleration"] = np.zeros_like(np.asarray(time, dtype=float))
        used["platform_acceleration"] = "(static platform: 0)"
    if ("ankle_rate" in values) != ("hip_rate" in values):
        values.pop("ankle_rate", None)
        values.pop("hip_rate", None)
    rates = ({"ankle": values["ankle_rate"], "hip": values["hip_rate"]}
             if "ankle_rate" in values else None)
    try:
        return Recording(
            time=np.asarray(time, dtype=float),
            angles={"ankle": values["ankle_angle"], "hip": values["hip_angle"]},
            platform_acceleration=values["platform_acceleration"],
            platform_velocity=values.get("platform_velocity"), rates=rates,
            meta={"source": where, "columns": used, **(meta or {}),
                  **({"static_platform": True} if static_platform else {})})
    except MotionIdError as exc:
        raise MotionIdError(f"{where}: {exc}") from None


def recording_from_table(table: SignalTable, mapping: dict[str, str] | None = None,
                         angle_units: str | None = None,
                         static_platform: bool = False) -> Recording:
    """A :class:`Recording` from a :class:`SignalTable` of processed angles (``.mot`` IK
    results, a lab CSV): :func:`recording_from_columns` on its columns and units."""
    return recording_from_columns(table.source or "table", table.time, table.data, table.units,
                                  mapping, angle_units, static_platform,
                                  meta={"format": table.meta.get("format", "?")})


def read_angle_table(path: str | Path, mapping: dict[str, str] | None = None,
                     angle_units: str | None = None, static_platform: bool = False) -> Recording:
    """Read a delimited table of processed angles (tabs, commas, semicolons with decimal
    commas, or spaces; ``#`` comments; a ``%`` before the header allowed) as a Recording.

    Raises
    ------
    MotionIdError
        Naming the file, the delimiter it found, and the missing role or bad cell.
    """
    from motionid.io.delimited import DELIMITER_NAMES, parse_delimited

    parsed = parse_delimited(path, delimiter="auto", comment="#", header_prefix="%")
    columns = {h: parsed.values[:, j] for j, h in enumerate(parsed.header)}
    where = str(parsed.path)
    time_key = (mapping or {}).get("time")
    if time_key is None:
        hits = [h for h in parsed.header if _key(_name_and_unit(h)[0]) in ("time", "times",
                                                                            "timestamp", "t")]
        if not hits:
            raise MotionIdError(
                f"{where}, line {parsed.header_line}: no time column in {parsed.header[:12]} "
                f"(cells separated by {DELIMITER_NAMES.get(parsed.delimiter)}); name it with "
                f"--columns time=COLUMN"
            )
        time_key = hits[0]
    if time_key not in columns:
        raise MotionIdError(f"{where}: --columns time={time_key}: no such column; the columns "
                            f"are {parsed.header[:16]}")
    from motionid.timeseries import check_time

    check_time(parsed.path, columns[time_key], parsed.lines, time_key)
    others = {h: v for h, v in columns.items() if h != time_key}
    mapping = {k: v for k, v in (mapping or {}).items() if k != "time"}
    return recording_from_columns(where, columns[time_key], others, None, mapping, angle_units,
                                  static_platform,
                                  meta={"delimiter": DELIMITER_NAMES.get(parsed.delimiter)})
