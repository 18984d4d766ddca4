"""D-Flow / Cortex text exports (Motek Medical), as in the standing and perturbed-walking datasets.

Layouts (tab-separated, one header row, documented in GaitAnalysisToolKit ``docs/motek.rst``
and in Wang 2020, section 3.3):

* mocap module (``mocap-NNN.txt``; standing dataset ``MocapNNNN.txt``): ``TimeStamp`` [s, D-Flow
  clock], ``FrameNumber``, markers ``NAME.PosX/PosY/PosZ`` [m], force plates ``FP1``/``FP2``
  ``.ForX/Y/Z`` [N], ``.MomX/Y/Z`` [N*m], ``.CopX/Y/Z`` [m], analog ``ChannelN.Anlg`` [V], Human
  Body Model outputs (``*.Ang`` [deg], ``*.Mom`` [N*m], ``*.Pow`` [W], ``L_*``/``R_*`` [N]).
  Missing markers are written as exact zeros (kept; :mod:`motionid.lab.markers` makes them gaps).
  Axes: X right, Y up, Z backwards (``frame="dflow"``). A file with only ``PosX``/``PosY``
  columns (GaitAnalysisToolKit's ``rawdata.txt``, header prefixed by ``%``) is already sagittal:
  X forwards, Y up (``frame="sagittal"``).
* record module (``record-NNN.txt``; standing dataset ``RecordNNNN.txt``): ``Time`` [s] and
  recorded signals (belt speeds [m/s], sway, accelerometers ...); events appear as comment lines
  ``# EVENT A - COUNT 1`` between rows; an event's time is that of the next row.
* meta data (``meta-NNN.yml``): YAML with ``study``, ``subject`` (``mass`` [kg], ``height`` [m]),
  ``trial`` (``analog-channel-map``, ``event`` names, ``files``).
* processed motion (standing dataset ``MotionNNNN.txt``): ``Time`` [s] and joint columns; angle
  columns (``*Ang*``, ``*angle*``) in degrees, velocity columns in deg/s, moments in N*m, forces
  in N (layout of the published processed files as described in the source; no real file was
  available here).
"""

from __future__ import annotations

import re
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np

from motionid.errors import MotionIdError
from motionid.io.delimited import parse_delimited, read_text
from motionid.signal_table import SignalTable, is_marker_column
from motionid.timeseries import check_time

_UNIT_RULES = (
    (r"\.Pos[XYZ]$", "m"), (r"\.Cop[XYZ]$", "m"), (r"\.For[XYZ]$", "N"),
    (r"\.Mom[XYZ]$", "N*m"), (r"\.Anlg$", "V"), (r"\.Ang$", "deg"), (r"\.Mom$", "N*m"),
    (r"\.Pow$", "W"), (r"\.Rot[XYZ]$", "deg"), (r"^\s?[LR]_", "N"), (r"\.COM\.[XYZ]$", "m"),
    (r"^FrameNumber$", "1"), (r"BeltSpeed$", "m/s"), (r"Acc[XYZ]?$", "m/s^2"),
    (r"Sway(Pos|Position)?$", "m"), (r"Sway(Vel|Velocity)$", "m/s"),
)
_EVENT = re.compile(r"^EVENT\s+([A-Za-z0-9_]+)\s*-\s*COUNT\s+(\d+)\s*$")
_TIME_COLUMNS = ("TimeStamp", "Time")


def dflow_unit(column: str) -> str:
    """Unit of a D-Flow column from its name (``"?"`` when the name does not tell)."""
    for pattern, unit in _UNIT_RULES:
        if re.search(pattern, column):
            return unit
    return "?"


def _time_column(parsed, preferred: tuple[str, ...]) -> str:
    for name in preferred:
        if name in parsed.header:
            return name
    raise MotionIdError(
        f"{parsed.path}, line {parsed.header_line}: no time column ({' or '.join(preferred)}); "
        f"the header starts {parsed.header[:4]}"
    )


def _table(parsed, time_col: str, frame: str, events=None, meta=None) -> SignalTable:
    t = parsed.column(time_col)
    check_time(parsed.path, t, parsed.lines, time_col)
    data = {h: parsed.values[:, j] for j, h in enumerate(parsed.header) if h != time_col}
    for name, v in data.items():
        bad = np.flatnonzero(np.isnan(v))
        if bad.size and not is_marker_column(name):
            raise MotionIdError(
                f"{parsed.path}, line {parsed.lines[bad[0]]}, column {name!r}: missing value "
                f"(only marker columns may have missing samples)"
            )
    units = {h: dflow_unit(h) for h in data}
    return SignalTable(time=t, data=data, units=units, source=str(parsed.path), frame=frame,
                       events=events or {}, meta=meta or {})


def read_dflow_mocap(path: str | Path) -> SignalTable:
    """Read a D-Flow mocap-module export (``mocap-NNN.txt``, ``MocapNNNN.txt``, ``rawdata.txt``).

    Parameters
    ----------
    path : str or Path
        The tab-separated file.

    Returns
    -------
    SignalTable
        Time from ``TimeStamp`` [s]; every other column with its unit. Marker zeros are kept.
    """
    parsed = parse_delimited(path, delimiter="auto", comment="#", header_prefix="%",
                             allow_missing=True)
    time_col = _time_column(parsed, _TIME_COLUMNS)
    has_z = any(h.endswith(".PosZ") for h in parsed.header)
    frame = "dflow" if has_z else "sagittal"
    check_time(parsed.path, parsed.column(time_col), parsed.lines, time_col)
    if "FrameNumber" in parsed.header:
        frames = parsed.column("FrameNumber")
        bad = np.flatnonzero(np.diff(frames) <= 0)
        if bad.size:
            i = bad[0] + 1
            raise MotionIdError(
                f"{parsed.path}, line {parsed.lines[i]}, column 'FrameNumber': frame "
                f"{frames[i]:g} after frame {frames[i - 1]:g}"
            )
    return _table(parsed, time_col, frame, meta={"format": "dflow-mocap"})


def read_dflow_record(path: str | Path) -> SignalTable:
    """Read a D-Flow record-module export, with its events.

    Parameters
    ----------
    path : str or Path
        The tab-separated file (``Time`` column first, ``# EVENT X - COUNT n`` comment lines).

    Returns
    -------
    SignalTable
        ``events`` maps each event letter to the list of its times [s] (one per occurrence).
    """
    parsed = parse_delimited(path, delimiter="auto", comment="#", header_prefix="")
    time_col = _time_column(parsed, ("Time", "TimeStamp"))
    t = parsed.column(time_col)
    events: dict[str, list[float]] = {}
    for row, text in parsed.comments:
        m = _EVENT.match(text)
        if not m:
            continue
        if row >= t.size:
            raise MotionIdError(
                f"{parsed.path}: event {m.group(1)} (count {m.group(2)}) comes after the last row"
            )
        events.setdefault(m.group(1), []).append(float(t[row]))
    return _table(parsed, time_col, "dflow", events=events, meta={"format": "dflow-record"})


def read_dflow_meta(path: str | Path) -> dict[str, Any]:
    """Read a D-Flow trial meta-data YAML file (``meta-NNN.yml``).

    Checks ``subject.mass`` [kg] and ``subject.height`` [m] when present (numbers in a human
    range) and that ``trial.analog-channel-map`` maps names to names.
    """
    import yaml

    path = Path(path)
    text = read_text(path, "YAML text")
    try:
        meta = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        raise MotionIdError(f"{path}: not valid YAML: {exc}".replace("\n", " ")) from None
    if not isinstance(meta, dict):
        raise MotionIdError(f"{path}: expected a mapping (study, subject, trial), got "
                            f"{type(meta).__name__}")
    subject = meta.get("subject") or {}
    for key, lo, hi, unit in (("mass", 10.0, 300.0, "kg"), ("height", 0.5, 2.6, "m")):
        if key in subject:
            v = subject[key]
            if isinstance(v, bool) or not isinstance(v, int | float) or not lo <= v <= hi:
                raise MotionIdError(
                    f"{path}: subject {key} = {v!r} is not a {key} in {unit} ({lo:g}-{hi:g})"
                )
    cmap = (meta.get("trial") or {}).get("analog-channel-map") or {}
    if not isinstance(cmap, dict) or not all(isinstance(v, str) for v in cmap.values()):
        raise MotionIdError(f"{path}: trial.analog-channel-map must map channel names to names")
    return meta


def read_dflow_trial(meta_path: str | Path) -> tuple[SignalTable, SignalTable | None, dict]:
    """Read the files of one perturbed-walking trial named in its meta file.

    The meta file's ``trial.files`` gives ``mocap`` and ``record`` file names relative to its
    folder. Analog channels are renamed by ``trial.analog-channel-map``; the record file's event
    letters are renamed by ``trial.event``.

    Returns
    -------
    mocap : SignalTable
    record : SignalTable or None
    meta : dict
    """
    meta_path = Path(meta_path)
    meta = read_dflow_meta(meta_path)
    trial = meta.get("trial") or {}
    files = trial.get("files") or {}
    if "mocap" not in files:
        raise MotionIdError(f"{meta_path}: trial.files has no 'mocap' entry")
    mocap = read_dflow_mocap(meta_path.parent / str(files["mocap"]))
    cmap = trial.get("analog-channel-map") or {}
    renamed = {cmap.get(k, k): v for k, v in mocap.data.items()}
    if len(renamed) != len(mocap.data):
        raise MotionIdError(f"{meta_path}: analog-channel-map gives two columns the same name")
    units = {cmap.get(k, k): u for k, u in mocap.units.items()}
    mocap = replace(mocap, data=renamed, units=units, meta={**mocap.meta, "trial": meta})
    record = None
    if "record" in files:
        record = read_dflow_record(meta_path.parent / str(files["record"]))
        names = trial.get("event") or {}
        record = replace(record, events={str(names.get(k, k)): v
                                         for k, v in record.events.items()})
    return mocap, record, meta


def read_motion(path: str | Path) -> SignalTable:
    """Read a processed standing-dataset ``MotionNNNN.txt`` (joint trajectories).

    Angle columns are converted from degrees to radians (and velocity columns from deg/s to
    rad/s); the unit of each column says what it holds.
    """
    parsed = parse_delimited(path, delimiter="auto", comment="#", header_prefix="%")
    time_col = _time_column(parsed, ("Time", "TimeStamp", "time"))
    t = parsed.column(time_col)
    check_time(parsed.path, t, parsed.lines, time_col)
    data, units = {}, {}
    deg = np.pi / 180.0
    for j, h in enumerate(parsed.header):
        if h == time_col:
            continue
        low = h.lower()
        v = parsed.values[:, j]
        if "vel" in low or "rate" in low:
            data[h], units[h] = v * deg, "rad/s"
        elif "ang" in low:
            data[h], units[h] = v * deg, "rad"
        elif "mom" in low or "torque" in low:
            data[h], units[h] = v, "N*m"
        elif "for" in low:
            data[h], units[h] = v, "N"
        else:
            data[h], units[h] = v, "?"
    return SignalTable(time=t, data=data, units=units, source=str(parsed.path), frame="sagittal",
                       meta={"format": "motion"})


def trial_table(mocap: SignalTable, record: SignalTable | None, meta: dict) -> SignalTable:
    """One table of a D-Flow trial: the mocap columns and the record module's channels (belt
    speeds, sway ...) on one uniform time grid at the mocap's nominal rate, over the span both
    files cover (:func:`motionid.lab.resampling.uniform`: linear interpolation, marker gaps kept
    as gaps; the method is in ``meta["resampled"]``). A record channel whose name the mocap
    file also has is called ``record.NAME``. The record's events and the meta file's
    ``subject`` (mass, height, sex, age) are kept.
    """
    from motionid.lab.resampling import uniform

    subject = meta.get("subject") or {}
    if record is None:
        table = uniform(mocap)
        return replace(table, meta={**table.meta, "subject": subject})
    t0 = max(float(mocap.time[0]), float(record.time[0]))
    t1 = min(float(mocap.time[-1]), float(record.time[-1]))
    if not t1 > t0:
        raise MotionIdError(
            f"{record.source}: the record file ({record.time[0]:g}-{record.time[-1]:g} s) and "
            f"the mocap file ({mocap.time[0]:g}-{mocap.time[-1]:g} s) do not overlap in time"
        )
    extra = {}
    for name, v in record.data.items():
        key = f"record.{name}" if name in mocap.data else name
        extra[key] = (record.time, v, record.units[name])
    table = uniform(mocap, span=(t0, t1), extra=extra)
    return replace(table, events=record.events,
                   meta={**table.meta, "subject": subject, "record_channels": list(extra)})
