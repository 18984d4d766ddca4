"""Pick the reader for a lab file from its name and first lines, and read it into a SignalTable.

Formats: D-Flow mocap / record exports and trial meta files (:mod:`motionid.io.dflow`),
processed ``Motion*.txt``, C3D (:mod:`motionid.io.c3d`), OpenSim ``.trc`` / ``.mot`` / ``.sto``
(:mod:`motionid.io.opensim`) and plain CSV tables (:mod:`motionid.io.plain`).
"""

from __future__ import annotations

from pathlib import Path

from motionid.errors import MotionIdError
from motionid.frames import check_frame
from motionid.io.text_decode import text_encoding
from motionid.signal_table import SignalTable

FORMATS = ("dflow-mocap", "dflow-record", "dflow-meta", "motion", "c3d", "trc", "mot", "csv")


def detect_format(path: str | Path) -> str:
    """The format of ``path``: one of :data:`FORMATS`."""
    p = Path(path)
    if p.is_dir():
        raise MotionIdError(
            f"{p}: is a folder; give a lab file (or, for 'motionid identify' and "
            f"'motionid inspect', a processed excerpt folder with JointsGF*.txt and Sway*.txt)"
        )
    if not p.is_file():
        raise MotionIdError(f"{p}: file does not exist")
    suffix = p.suffix.lower()
    by_suffix = {".c3d": "c3d", ".trc": "trc", ".mot": "mot", ".sto": "mot", ".yml": "dflow-meta",
                 ".yaml": "dflow-meta", ".csv": "csv"}
    if suffix in by_suffix:
        return by_suffix[suffix]
    with p.open("rb") as fh:
        head = fh.read(4096)
    encoding, skip = text_encoding(head)
    if encoding is None and b"\x00" in head:
        raise MotionIdError(f"{p}: looks like a binary file and its name does not end in .c3d")
    text = head[skip:].decode(encoding or "utf-8", errors="replace")
    lines = [ln.strip() for ln in text.splitlines() if ln.strip()]
    if not lines:
        raise MotionIdError(f"{p}: file is empty")
    first = lines[0].lstrip("%").strip()
    words = first.replace(",", " ").split()
    token = words[0] if words else ""
    if first.startswith("PathFileType"):
        return "trc"
    if any(ln.lower() == "endheader" for ln in lines[:40]):
        return "mot"
    if token == "TimeStamp":
        return "dflow-mocap"
    if token == "Time" and p.name.lower().startswith("motion"):
        return "motion"
    if token == "Time":
        return "dflow-record"
    if "," in first:
        return "csv"
    raise MotionIdError(
        f"{p}, line 1: cannot tell the format (starts {first[:60]!r}); known: D-Flow mocap "
        f"('TimeStamp' column), D-Flow record ('Time' column), .trc, .mot/.sto, .c3d, .csv "
        f"with a header, or a recording (use 'motionid identify' / read_recording)"
    )


def read_table(path: str | Path, fmt: str | None = None, frame: str | None = None) -> SignalTable:
    """Read any supported lab file into a :class:`SignalTable`.

    A D-Flow meta file (``.yml``) reads the whole trial (:func:`motionid.io.dflow.trial_table`:
    mocap and record channels on one uniform grid, events, the subject). ``frame``
    (:mod:`motionid.frames`) replaces the frame the reader assumed.
    """
    from dataclasses import replace

    from motionid.io import c3d, dflow, opensim, plain

    p = Path(path)
    fmt = fmt or detect_format(p)
    if fmt not in FORMATS:
        raise MotionIdError(f"unknown format {fmt!r}; known: {', '.join(FORMATS)}")
    if fmt == "dflow-meta":
        table = dflow.trial_table(*dflow.read_dflow_trial(p))
    else:
        readers = {"dflow-mocap": dflow.read_dflow_mocap, "dflow-record": dflow.read_dflow_record,
                   "motion": dflow.read_motion, "c3d": c3d.read_c3d, "trc": opensim.read_trc,
                   "mot": opensim.read_mot, "csv": plain.read_table_csv}
        table = readers[fmt](p)
    if frame is not None:
        table = replace(table, frame=check_frame(frame))
    return table
