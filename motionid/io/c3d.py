"""C3D files (binary motion-capture standard, https://www.c3d.org) through the ``ezc3d`` package.

``ezc3d`` is optional (``pip install "motionid[c3d]"``); without it :func:`read_c3d` raises a
:class:`MotionIdError` that names the package. Markers come back in metres (``POINT:UNITS`` mm,
cm or m) in the file's own laboratory frame, with missing samples (negative residual or NaN)
as NaN. Analog channels are averaged over each video frame so that every column shares the
marker time base; their unit is ``ANALOG:UNITS``.

The frame (:mod:`motionid.frames`) is the one given, else the one a file written by
:func:`write_c3d` records (``MOTIONID:FRAME``), else ``"unknown"``; ``POINT:X_SCREEN`` /
``Y_SCREEN`` (how the lab software displays the axes) go into ``meta["screen_axes"]`` as a hint.
A subject prefix shared by every label (Vicon Nexus writes ``P01:LASI``) is removed and kept in
``meta["label_prefix"]``.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from motionid.errors import MotionIdError
from motionid.frames import UNKNOWN, check_frame
from motionid.signal_table import SignalTable

_UNITS = {"mm": 1e-3, "cm": 1e-2, "m": 1.0}


def _ezc3d():
    try:
        import ezc3d
    except ImportError:
        raise MotionIdError(
            "reading C3D files needs the optional package 'ezc3d' "
            "(pip install ezc3d, or pip install \"motionid[c3d]\")"
        ) from None
    return ezc3d


def _text(params: dict, group: str, name: str) -> str | None:
    try:
        value = params[group][name]["value"]
    except KeyError:
        return None
    return str(value[0]).strip() if len(value) else None


def strip_prefix(labels: list[str]) -> tuple[list[str], str]:
    """Labels without the subject prefix they all share (``"P01:"``), and the prefix."""
    if not labels or not all(":" in lbl for lbl in labels):
        return labels, ""
    prefix = labels[0].split(":", 1)[0] + ":"
    if not all(lbl.startswith(prefix) for lbl in labels):
        return labels, ""
    return [lbl[len(prefix):] for lbl in labels], prefix


def read_c3d(path: str | Path, frame: str | None = None) -> SignalTable:
    """Read markers and analog channels of a C3D file.

    Parameters
    ----------
    path : str or Path
        The ``.c3d`` file.
    frame : str, optional
        Axis convention of the lab (:mod:`motionid.frames`), e.g. ``"zup"`` or
        ``"y forward, z up"``; default: the file's ``MOTIONID:FRAME``, else ``"unknown"``.

    Returns
    -------
    SignalTable
    """
    path = Path(path)
    if not path.is_file():
        raise MotionIdError(f"{path}: file does not exist")
    if frame is not None:
        frame = check_frame(frame)
    ezc3d = _ezc3d()
    head = path.read_bytes()[:512]
    if len(head) < 512 or head[1] != 0x50:
        raise MotionIdError(f"{path}: not a C3D file (byte 2 of the header is not 0x50)")
    try:
        c = ezc3d.c3d(str(path))
    except Exception as exc:  # noqa: BLE001 - ezc3d raises plain RuntimeErrors for bad files
        raise MotionIdError(f"{path}: cannot read as C3D: {exc}") from None
    params = c["parameters"]
    rate = float(params["POINT"]["RATE"]["value"][0])
    if not rate > 0:
        raise MotionIdError(f"{path}: POINT:RATE is {rate}")
    labels, prefix = strip_prefix([str(s).strip() for s in params["POINT"]["LABELS"]["value"]])
    if frame is None:
        recorded = _text(params, "MOTIONID", "FRAME")
        frame = check_frame(recorded) if recorded else UNKNOWN
    unit = str(params["POINT"].get("UNITS", {"value": ["mm"]})["value"][0]).strip()
    if unit not in _UNITS:
        raise MotionIdError(f"{path}: POINT:UNITS {unit!r} is not one of {list(_UNITS)}")
    points = np.asarray(c["data"]["points"], dtype=float)  # (4, n_markers, n_frames)
    n = points.shape[2]
    first = int(c["header"]["points"]["first_frame"])
    time = (first + np.arange(n)) / rate
    data: dict[str, np.ndarray] = {}
    units: dict[str, str] = {}
    residuals = c["data"]["meta_points"]["residuals"] if "meta_points" in c["data"] else None
    dup = sorted({lbl for lbl in labels if labels.count(lbl) > 1})
    if dup:
        raise MotionIdError(f"{path}: marker label(s) {dup} appear twice in POINT:LABELS")
    for k, name in enumerate(labels):
        xyz = points[:3, k, :].T * _UNITS[unit]
        if residuals is not None:
            xyz[np.asarray(residuals)[0, k, :] < 0] = np.nan
        for a, axis in enumerate("XYZ"):
            data[f"{name}.Pos{axis}"] = xyz[:, a]
            units[f"{name}.Pos{axis}"] = "m"
    analogs = np.asarray(c["data"]["analogs"], dtype=float)
    if analogs.size:
        a_labels = strip_prefix([str(s).strip() for s in params["ANALOG"]["LABELS"]["value"]])[0]
        a_units = [str(s).strip() for s in params["ANALOG"].get(
            "UNITS", {"value": ["V"] * len(a_labels)})["value"]]
        per = analogs.shape[2] // n
        for k, name in enumerate(a_labels):
            if name in data:
                raise MotionIdError(f"{path}: analog label {name!r} repeats a column name")
            data[name] = analogs[0, k, : per * n].reshape(n, per).mean(axis=1)
            units[name] = a_units[k] if k < len(a_units) and a_units[k] else "V"
    meta = {"format": "c3d", "point_rate_hz": rate, "label_prefix": prefix,
            "screen_axes": {k: _text(params, "POINT", k) for k in ("X_SCREEN", "Y_SCREEN")}}
    return SignalTable(time=time, data=data, units=units, source=str(path), frame=frame,
                       meta=meta)


def write_c3d(table: SignalTable, path: str | Path) -> Path:
    """Write the markers of ``table`` to a C3D file in millimetres, with its frame in the
    parameter ``MOTIONID:FRAME`` so that :func:`read_c3d` reads it back (for tests and
    exchange)."""
    ezc3d = _ezc3d()
    path = Path(path)
    c = ezc3d.c3d()
    names = table.markers
    c["parameters"]["POINT"]["RATE"]["value"] = [table.rate_hz]
    c["parameters"]["POINT"]["LABELS"]["value"] = tuple(names)
    c["parameters"]["POINT"]["UNITS"]["value"] = ["mm"]
    pts = np.ones((4, len(names), table.time.size))
    for k, m in enumerate(names):
        pts[:3, k, :] = np.nan_to_num(table.marker(m).T * 1000.0, nan=0.0)
    c["data"]["points"] = pts
    c.add_parameter("MOTIONID", "FRAME", [table.frame], "lab axes (motionid.frames)")
    c.write(str(path))
    return path
