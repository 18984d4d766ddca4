"""The options that turn a lab file into a standing recording, shared by ``convert`` and
``identify`` (so that ``motionid identify TRIAL.c3d ...`` runs the same conversion as
``motionid convert TRIAL.c3d --angles-from-markers ...``).

What a path holds decides the route: an excerpt folder, a recording CSV, a table of processed
angles or an OpenSim ``.mot``/``.sto`` is read as a recording (:func:`motionid.io.read_recording`
with ``--columns``/``--angle-units``/``--static-platform``); a marker file (C3D, ``.trc``, a
D-Flow mocap export or trial meta file) goes through
:func:`motionid.lab.standing_recording.standing_recording` with the frame, marker map, side and
platform options.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from motionid.errors import MotionIdError

MARKER_SUFFIXES = (".c3d", ".trc", ".yml", ".yaml")
PLATFORM_MARKERS = ("T1", "T2", "T3", "T4", "T5")


def add_frame_argument(p: argparse.ArgumentParser) -> None:
    """``--frame``: the lab's axes (inspect, convert, identify)."""
    p.add_argument("--frame", metavar="FRAME",
                   help="lab axes: dflow, opensim, sagittal, zup (vicon, qualisys), a text like "
                        "'y forward, z up', or a 3x3 matrix 'fx,fy,fz; ux,uy,uz; rx,ry,rz' "
                        "[the file's own]")


def add_marker_arguments(p: argparse.ArgumentParser) -> None:
    """Options of the marker route (angles from markers) that ``convert`` has not already."""
    p.add_argument("--markers", metavar="MAP",
                   help="marker map: hbm, plug-in-gait, or a YAML file of roles -> labels "
                        "[the built-in map the labels fit]")
    p.add_argument("--platform-channel", metavar="NAME",
                   help="a channel of the platform's motion (e.g. the D-Flow record's "
                        "SwayPosition) instead of platform markers")
    p.add_argument("--platform-axis", choices=("x", "y", "z"), default="x",
                   help="lab axis the --platform-channel moves along [x, D-Flow sway]")


def add_table_arguments(p: argparse.ArgumentParser) -> None:
    """Options of the processed-angles route."""
    p.add_argument("--columns", metavar="ROLE=COLUMN,...",
                   help="which column is which: time=Time,ankle_angle=AnkleAngle,hip_angle=-Hip,"
                        "platform_acceleration=PlatAcc (a '-' flips the sign; roles: time, "
                        "ankle_angle, hip_angle, platform_acceleration, platform_velocity, "
                        "ankle_rate, hip_rate)")
    p.add_argument("--angle-units", choices=("deg", "rad"),
                   help="unit of angle columns whose name does not say [rad]")


def add_identify_arguments(p: argparse.ArgumentParser) -> None:
    """Everything ``identify`` needs to read a lab file itself."""
    g = p.add_argument_group("lab files (C3D, D-Flow, .trc, .mot, processed tables)")
    add_frame_argument(g)
    add_marker_arguments(g)
    add_table_arguments(g)
    g.add_argument("--side", choices=("R", "L", "both"), default="R",
                   help="leg; 'both' averages left and right angles [R]")
    g.add_argument("--zero-window", nargs=2, type=float, metavar=("T0", "T1"),
                   help="subtract the angles' mean over this quiet-stance window [s]")
    g.add_argument("--max-gap", type=int, default=200,
                   help="longest marker gap [frames] filled by PCHIP [200]")
    g.add_argument("--platform-markers", default=",".join(PLATFORM_MARKERS),
                   help="markers on the platform, averaged for its motion [T1,...,T5]")
    g.add_argument("--static-platform", action="store_true",
                   help="the platform did not move (no platform markers or column)")
    g.add_argument("--platform-filter-hz", type=float, default=6.0,
                   help="low-pass cut-off of the platform motion from markers or a channel "
                        "[6 Hz]")


def is_marker_file(path: str | Path) -> bool:
    """Whether ``path`` is read through markers (C3D, .trc, D-Flow mocap export or meta file)
    rather than as a recording."""
    from motionid.io import detect_format

    p = Path(path)
    if p.is_dir():
        return False
    if p.suffix.lower() in MARKER_SUFFIXES:
        return True
    if p.suffix.lower() in (".mot", ".sto", ".csv"):
        return False
    if not p.is_file():
        return False
    try:
        fmt = detect_format(p)
    except MotionIdError:
        return False
    if fmt == "dflow-record":
        raise MotionIdError(f"{p}: a D-Flow record file holds no markers or angles; give the "
                            f"trial's meta file (meta-NNN.yml), which names the mocap and record "
                            f"files")
    return fmt == "dflow-mocap"


def lab_options(args: argparse.Namespace, cutoff_hz: float):
    """The :class:`~motionid.lab.standing_recording.LabOptions` of the command line."""
    from motionid.lab.standing_recording import LabOptions

    markers = getattr(args, "markers", None)
    if markers is None and getattr(args, "shoulder", None):
        markers = {"shoulder": args.shoulder}
    names = tuple(m.strip() for m in args.platform_markers.split(",") if m.strip())
    return LabOptions(frame=args.frame, markers=markers, side=args.side,
                      zero_window=tuple(args.zero_window) if args.zero_window else None,
                      max_gap_frames=args.max_gap, platform_markers=names,
                      platform_channel=getattr(args, "platform_channel", None),
                      platform_axis=getattr(args, "platform_axis", "x"),
                      static_platform=args.static_platform, cutoff_hz=cutoff_hz)


def marker_recording(path: str | Path, args: argparse.Namespace, cutoff_hz: float,
                     command: str):
    """The :class:`~motionid.lab.standing_recording.LabConversion` of a marker file; an error
    says which option is missing and, for ``identify``, that ``convert`` does the same."""
    from motionid.io import read_table
    from motionid.lab.standing_recording import standing_recording

    try:
        table = read_table(path, frame=args.frame)
        return standing_recording(table, lab_options(args, cutoff_hz))
    except MotionIdError as exc:
        if command != "identify":
            raise
        raise MotionIdError(f"{exc} (the same options work on 'motionid convert {path} "
                            f"--angles-from-markers --to recording.csv', to look first)") from None


def recording_options(args: argparse.Namespace) -> dict:
    """``read_recording`` keywords of the processed-angles route."""
    from motionid.io.angle_table import parse_column_map

    return {"columns": parse_column_map(getattr(args, "columns", None)) or None,
            "angle_units": getattr(args, "angle_units", None),
            "static_platform": bool(getattr(args, "static_platform", False))}


def lab_recording(path: str | Path, args: argparse.Namespace):
    """``identify``'s recording: read (module docstring), checked for plausibility, with the
    conversion's notes printed."""
    from motionid.io import read_recording
    from motionid.io.plausibility import check_recording

    if is_marker_file(path):
        if getattr(args, "columns", None) or getattr(args, "angle_units", None):
            raise MotionIdError(f"{path}: --columns and --angle-units are for tables of angles; "
                                f"a marker file takes --frame, --markers, --side")
        made = marker_recording(path, args, args.platform_filter_hz, "identify")
        for line in made.notes:
            print(line)
        return check_recording(made.recording, str(path))
    for flag, value in (("--frame", args.frame), ("--markers", args.markers),
                        ("--platform-channel", args.platform_channel)):
        if value:
            raise MotionIdError(f"{path}: {flag} is for marker files (C3D, .trc, D-Flow); this "
                                f"is read as a recording (angles already computed)")
    return read_recording(path, **recording_options(args))
