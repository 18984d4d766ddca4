"""OpenSim text formats: marker trajectories (``.trc``) and motion/storage (``.mot``, ``.sto``).

``.trc`` (tab-separated)::

    PathFileType  4  (X/Y/Z)  walk.trc
    DataRate  CameraRate  NumFrames  NumMarkers  Units  OrigDataRate  OrigDataStartFrame  OrigNumFrames
    100  100  3  2  mm  100  1  3
    Frame#  Time  RHEE            RMT5
                  X1   Y1   Z1    X2   Y2   Z2
    <blank line>
    1  0.00  ...

Missing markers are empty cells (or NaN). Units ``mm`` or ``m``; coordinates are returned in
metres in the OpenSim frame (X forwards, Y up, Z right: ``frame="opensim"``).

``.mot`` / ``.sto``: a header block (``name``, ``version=1``, ``nRows=``, ``nColumns=``,
``inDegrees=yes|no``) ended by ``endheader``, then a tab-separated table whose first column is
``time``. Angles (columns ending ``_angle``, or any rotational coordinate when ``inDegrees=yes``
and the column is not a force, moment, position or linear quantity) are returned in radians.
Linear quantities (columns ending ``_acceleration`` [m/s^2] or ``_linear_velocity`` [m/s]) are
never converted.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from motionid.errors import MotionIdError
from motionid.io.delimited import parse_delimited, read_text
from motionid.signal_table import SignalTable, is_marker_column
from motionid.timeseries import check_time

_TRC_UNITS = {"mm": 1e-3, "m": 1.0, "cm": 1e-2}


def read_trc(path: str | Path) -> SignalTable:
    """Read an OpenSim ``.trc`` marker file (layout in the module docstring).

    Returns
    -------
    SignalTable
        Columns ``NAME.PosX/Y/Z`` [m], ``frame="opensim"``; missing cells are NaN.
    """
    path = Path(path)
    lines = read_text(path, "a .trc marker file").splitlines()
    if len(lines) < 6 or not lines[0].startswith("PathFileType"):
        raise MotionIdError(f"{path}, line 1: not a .trc file (expected 'PathFileType ...')")
    keys = lines[1].split("\t")
    vals = lines[2].split("\t")
    if len(keys) != len(vals):
        raise MotionIdError(f"{path}, line 3: {len(vals)} values for {len(keys)} header keys")
    info = {k.strip(): v.strip() for k, v in zip(keys, vals, strict=True)}
    units = info.get("Units", "")
    if units not in _TRC_UNITS:
        raise MotionIdError(f"{path}, line 3: Units {units!r}; expected one of {list(_TRC_UNITS)}")
    try:
        n_markers = int(info["NumMarkers"])
    except (KeyError, ValueError):
        raise MotionIdError(f"{path}, line 3: NumMarkers {info.get('NumMarkers')!r} is not a "
                            f"whole number") from None
    names = [n.strip() for n in lines[3].split("\t")[2:] if n.strip()]
    if [c.strip() for c in lines[3].split("\t")[:2]] != ["Frame#", "Time"]:
        raise MotionIdError(f"{path}, line 4: expected 'Frame#<tab>Time<tab>marker names'")
    if len(names) != n_markers:
        raise MotionIdError(f"{path}, line 4: {len(names)} marker names, NumMarkers is {n_markers}")
    dup = sorted({n for n in names if names.count(n) > 1})
    if dup:
        raise MotionIdError(f"{path}, line 4: marker name(s) {dup} appear twice")
    header = ["Frame#", "Time"] + [f"{n}.Pos{a}" for n in names for a in "XYZ"]
    labels = [c for c in lines[4].split("\t") if c.strip()]
    if len(labels) != 3 * n_markers:
        raise MotionIdError(
            f"{path}, line 5: {len(labels)} coordinate labels for {n_markers} markers (need "
            f"{3 * n_markers})"
        )
    return _trc_rows(path, lines, header, units)


def _trc_rows(path: Path, lines: list[str], header: list[str], units: str) -> SignalTable:
    rows, linenos = [], []
    for lineno, line in enumerate(lines[5:], start=6):
        if not line.strip():
            continue
        fields = [f.strip() for f in line.rstrip("\r\n").split("\t")]
        while len(fields) > len(header) and fields[-1] == "":
            fields.pop()
        if len(fields) < len(header):
            fields += [""] * (len(header) - len(fields))  # trailing missing markers
        if len(fields) != len(header):
            raise MotionIdError(f"{path}, line {lineno}: {len(fields)} fields, expected "
                                f"{len(header)}")
        row = []
        for j, tok in enumerate(fields):
            if tok == "" or tok.lower() == "nan":
                if j < 2:
                    raise MotionIdError(f"{path}, line {lineno}, column {header[j]!r}: empty")
                row.append(np.nan)
                continue
            try:
                row.append(float(tok))
            except ValueError:
                raise MotionIdError(f"{path}, line {lineno}, column {header[j]!r}: {tok[:40]!r} "
                                    f"is not a number") from None
        rows.append(row)
        linenos.append(lineno)
    if not rows:
        raise MotionIdError(f"{path}: no data rows")
    values = np.array(rows)
    if np.isinf(values).any():
        i, j = np.argwhere(np.isinf(values))[0]
        raise MotionIdError(f"{path}, line {linenos[i]}, column {header[j]!r}: not finite")
    t = values[:, 1]
    check_time(path, t, np.asarray(linenos), "Time")
    scale = _TRC_UNITS[units]
    data = {h: values[:, j] * scale for j, h in enumerate(header) if j >= 2}
    return SignalTable(time=t, data=data, units={h: "m" for h in data}, source=str(path),
                       frame="opensim", meta={"format": "trc", "original_units": units})


def write_trc(table: SignalTable, path: str | Path) -> Path:
    """Write the markers of ``table`` as a ``.trc`` file in millimetres (OpenSim frame)."""
    path = Path(path)
    names = table.markers
    if not names:
        raise MotionIdError(f"{table.source}: no markers to write")
    rate = table.rate_hz
    n = table.time.size
    with path.open("w") as fh:
        fh.write(f"PathFileType\t4\t(X/Y/Z)\t{path.name}\n")
        fh.write("DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\tOrigDataRate\t"
                 "OrigDataStartFrame\tOrigNumFrames\n")
        fh.write(f"{rate:g}\t{rate:g}\t{n}\t{len(names)}\tmm\t{rate:g}\t1\t{n}\n")
        fh.write("Frame#\tTime\t" + "\t".join(f"{m}\t\t" for m in names).rstrip("\t") + "\n")
        fh.write("\t\t" + "\t".join(f"X{i}\tY{i}\tZ{i}" for i in range(1, len(names) + 1))
                 + "\n\n")
        for i in range(n):
            cells = [str(i + 1), f"{table.time[i]:.6f}"]
            for m in names:
                xyz = table.marker(m)[i]
                if xyz.size == 2:
                    xyz = np.array([xyz[0], xyz[1], 0.0])
                cells += ["" if np.isnan(v) else f"{1000.0 * v:.5f}" for v in xyz]
            fh.write("\t".join(cells) + "\n")
    return path


def read_mot(path: str | Path) -> SignalTable:
    """Read an OpenSim ``.mot`` or ``.sto`` file (layout in the module docstring).

    Units: a ``motionid_units=`` header line (written by :func:`write_mot`) gives every column's
    unit; without it the unit follows from the name (:func:`mot_unit`: markers ``*.PosX`` and
    ``*_tx`` in m, forces in N, moments in N*m, anything else a rotational coordinate). Angles
    (rad) and angular velocities (rad/s) are converted from degrees when ``inDegrees=yes``.
    Empty and ``NaN`` cells are allowed in marker columns only.
    """
    path = Path(path)
    lines = read_text(path, "a .mot/.sto file").splitlines()
    end = next((i for i, line in enumerate(lines) if line.strip().lower() == "endheader"), None)
    if end is None:
        raise MotionIdError(f"{path}: no 'endheader' line (not an OpenSim .mot/.sto file)")
    settings = {}
    for line in lines[:end]:
        if "=" in line:
            k, v = line.split("=", 1)
            settings[k.strip()] = v.strip()
    in_degrees = settings.get("inDegrees", "no").lower() == "yes"
    parsed = parse_delimited(path, delimiter="auto", comment="#", header_prefix="",
                             skip_lines=end + 1, allow_missing=True)
    if parsed.header[0].lower() != "time":
        raise MotionIdError(f"{path}, line {parsed.header_line}: the first column must be "
                            f"'time', found {parsed.header[0]!r}")
    if "nRows" in settings and settings["nRows"].isdigit() and \
            int(settings["nRows"]) != parsed.values.shape[0]:
        raise MotionIdError(f"{path}: header says nRows={settings['nRows']}, the file has "
                            f"{parsed.values.shape[0]} rows (truncated?)")
    t = parsed.values[:, 0]
    check_time(path, t, parsed.lines, parsed.header[0])
    given = _recorded_units(path, settings, parsed.header)
    data, units = {}, {}
    for j, h in enumerate(parsed.header[1:], start=1):
        v = parsed.values[:, j]
        bad = np.flatnonzero(np.isnan(v))
        if bad.size and not is_marker_column(h):
            raise MotionIdError(f"{path}, line {parsed.lines[bad[0]]}, column {h!r}: missing "
                                f"value (only marker columns may have missing samples)")
        unit = given[h] if given else mot_unit(h)
        if in_degrees and unit in ("rad", "rad/s"):
            v = np.deg2rad(v)
        data[h], units[h] = v, unit
    return SignalTable(time=t, data=data, units=units, source=str(path), frame="opensim",
                       meta={"format": "mot", "header": settings})


def _recorded_units(path: Path, settings: dict, header: list[str]) -> dict[str, str] | None:
    text = settings.get("motionid_units")
    if text is None:
        return None
    units = [u.strip() for u in text.split(",")]
    if len(units) != len(header):
        raise MotionIdError(f"{path}: motionid_units names {len(units)} units for "
                            f"{len(header)} columns")
    return dict(zip(header, units, strict=True))


def mot_unit(name: str) -> str:
    """Unit of a ``.mot``/``.sto`` column from its name, as stored in motionid (SI).

    Marker coordinates (``NAME.PosX``), OpenSim translations (``pelvis_tx``), centres of
    pressure and ``*_px`` points are m; forces (``*_vx``, ``*force*``, ``*.ForX``) N; moments
    and torques N*m; ``*_acceleration`` m/s^2, ``*_linear_velocity`` m/s; ``*_speed``, ``*_rate``/
    ``*_velocity``/``*_u`` rad/s; analog ``*.Anlg`` V; anything
    else is a rotational coordinate (OpenSim IK: ``hip_flexion_r``, ``ankle_angle_r`` ...), rad.
    """
    from motionid.io.dflow import dflow_unit

    known = dflow_unit(name)
    if known in ("m", "N", "N*m", "V", "W", "1", "m/s", "m/s^2"):
        return known
    return {"moment": "N*m", "force": "N", "position": "m", "speed": "rad/s",
            "acceleration": "m/s^2", "linear velocity": "m/s"}.get(_mot_kind(name), "rad")


def _mot_kind(name: str) -> str:
    low = name.lower()
    if low.endswith(("_moment", "_torque")) or "moment" in low or "torque" in low:
        return "moment"
    if low.endswith(("_force", "_vx", "_vy", "_vz")) or "force" in low:
        return "force"
    if low.endswith(("_px", "_py", "_pz", "_tx", "_ty", "_tz", "_position")):
        return "position"
    if low.endswith("_acceleration"):
        return "acceleration"
    if low.endswith("_linear_velocity"):
        return "linear velocity"
    if low.endswith(("_speed", "_velocity", "_u", "_rate")):
        return "speed"
    return "angle"


def write_mot(columns: dict[str, np.ndarray], path: str | Path, name: str = "motionid",
              comment: str | None = None, units: dict[str, str] | None = None) -> Path:
    """Write columns (``time`` first, SI units) as an OpenSim ``.mot`` that OpenSim reads.

    Parameters
    ----------
    columns : dict of str to ndarray
        Equal-length columns including ``time`` [s].
    path : str or Path
    name : str
        The file's name line.
    comment : str, optional
        Written as ``#`` lines in the header.
    units : dict, optional
        Unit of each column (default: :func:`mot_unit` of its name). Only angles (``rad``) and
        angular velocities (``rad/s``) are written in degrees (deg/s); ``inDegrees=yes`` when
        the file holds any, every other column is written as it is. The units go into a
        ``motionid_units=`` header line, so that :func:`read_mot` reads the file back equal.
        Missing values (NaN) are written ``NaN`` (OpenSim's TimeSeriesTable reads them; the
        legacy ``Storage`` reader does not).
    """
    path = Path(path)
    if "time" not in columns:
        raise MotionIdError("write_mot: columns must include 'time'")
    names = ["time"] + [c for c in columns if c != "time"]
    n = len(columns["time"])
    given = {"time": "s", **(units or {})}
    col_units = [given.get(c) or mot_unit(c) for c in names]
    for c, u in zip(names, col_units, strict=True):
        if "," in u or "\t" in c:
            raise MotionIdError(f"write_mot: column {c!r} or its unit {u!r} holds a comma or tab")
    out = []
    for c, u in zip(names, col_units, strict=True):
        v = np.asarray(columns[c], dtype=float)
        if v.shape != (n,):
            raise MotionIdError(f"write_mot: column {c!r} has shape {v.shape}, time has ({n},)")
        out.append(np.rad2deg(v) if u in ("rad", "rad/s") else v)
    in_degrees = "yes" if any(u in ("rad", "rad/s", "deg", "deg/s") for u in col_units) else "no"
    with path.open("w") as fh:
        fh.write(f"{name}\nversion=1\nnRows={n}\nnColumns={len(names)}\n"
                 f"inDegrees={in_degrees}\nmotionid_units={','.join(col_units)}\n")
        if comment:
            for line in comment.splitlines():
                fh.write(f"# {line}\n")
        fh.write("endheader\n")
        fh.write("\t".join(names) + "\n")
        for i in range(n):
            fh.write("\t".join("NaN" if np.isnan(col[i]) else f"{col[i]:.12g}" for col in out)
                     + "\n")
    return path
