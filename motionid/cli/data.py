"""``motionid inspect`` and ``motionid convert``: a first look at lab files, and conversion.

Registered into the main parser by :func:`register`; the work is done by the library
(:mod:`motionid.io`, :mod:`motionid.lab.markers`, :mod:`motionid.lab.inverse_dynamics`).
"""

from __future__ import annotations

import argparse
import re
from pathlib import Path

from motionid.cli.outputs import FIGURE_SUFFIXES, check_output
from motionid.errors import MotionIdError

PLATFORM_MARKERS = ("T1", "T2", "T3", "T4", "T5")
#: Force-plate analog channels as C3D files name them (Fx1, Force.Fz2, Moment.Mx1, COP.Px1 ...).
_FORCE_CHANNEL = re.compile(r"^(Force\.|Moment\.|COP\.)?([FMP][xyz]|[FM][XYZ])\d+$")
_FORCE_UNITS = ("N", "N*m", "Nmm", "N.mm", "Nm", "N.m")


def _read(path: str, frame: str | None = None):
    from motionid.io import read_table

    return read_table(path, frame=frame)


def _groups(table) -> dict[str, list[str]]:
    groups: dict[str, list[str]] = {"markers": table.markers, "force plates": [],
                                    "analog": [], "record module": [], "other": []}
    record = set(table.meta.get("record_channels", ()))
    for c in table.columns:
        if c.endswith((".PosX", ".PosY", ".PosZ")):
            continue
        if c in record:
            groups["record module"].append(c)
            continue
        if (c.startswith(("FP1.", "FP2.", "FP")) and c[:3] in ("FP1", "FP2")) \
                or _FORCE_CHANNEL.match(c) or table.units.get(c) in _FORCE_UNITS:
            groups["force plates"].append(c)
        elif c.endswith(".Anlg") or table.units.get(c) == "V":
            groups["analog"].append(c)
        else:
            groups["other"].append(c)
    return groups


def cmd_inspect(args) -> int:
    import numpy as np

    from motionid.io import detect_format
    from motionid.lab.markers import format_gap_report, gap_report

    if args.plot:
        check_output(args.plot, "--plot", suffixes=FIGURE_SUFFIXES, inputs=(args.file,))
    if Path(args.file).is_dir():
        return _inspect_folder(args.file)
    table = _read(args.file, args.frame)
    fmt = detect_format(args.file)
    dt = np.diff(table.time)
    print(f"{args.file}: {fmt}, axes {table.frame}")
    screen = table.meta.get("screen_axes") or {}
    if table.frame == "unknown" and screen.get("Y_SCREEN"):
        print(f"  the file shows X_SCREEN {screen.get('X_SCREEN')}, Y_SCREEN "
              f"{screen['Y_SCREEN']} ({screen['Y_SCREEN'].lstrip('+-')} probably up): give "
              f"--frame, e.g. zup or 'y forward, z up'")
    if table.meta.get("label_prefix"):
        print(f"  subject prefix {table.meta['label_prefix']!r} removed from the labels")
    if table.meta.get("resampled"):
        r = table.meta["resampled"]
        print(f"  resampled to {r['rate_hz']:g} Hz (steps were {r['steps_before_ms'][0]:.3g}-"
              f"{r['steps_before_ms'][1]:.3g} ms): {r['method']}")
    subject = table.meta.get("subject") or {}
    if subject:
        print("  subject: " + ", ".join(f"{k} {v}" for k, v in subject.items()
                                        if k in ("id", "mass", "height", "gender", "sex", "age")))
    print(f"  {table.time.size} samples, {table.rate_hz:.4g} Hz (steps {dt.min() * 1e3:.3g}-"
          f"{dt.max() * 1e3:.3g} ms), {table.time[0]:g}-{table.time[-1]:g} s "
          f"({table.duration:.4g} s)")
    for name, cols in _groups(table).items():
        if not cols:
            continue
        if name == "markers":
            print(f"  markers ({len(cols)}, m): {', '.join(cols)}")
            continue
        shown = ", ".join(f"{c} [{table.units[c]}]" for c in cols[:args.max_columns])
        more = f", ... ({len(cols) - args.max_columns} more)" if len(cols) > args.max_columns else ""
        print(f"  {name} ({len(cols)}): {shown}{more}")
    for ev, times in table.events.items():
        print(f"  event {ev}: " + ", ".join(f"{x:.3f} s" for x in times))
    report = gap_report(table, args.max_gap) if table.markers else None
    if report:
        print("  gaps (missing samples: exact zeros or NaN):")
        print("    " + format_gap_report(report, args.max_gap).replace("\n", "\n    "))
    if args.plot:
        from motionid.report.quicklook import plot_quicklook

        print(f"wrote {plot_quicklook(table, args.plot, gaps=report)}")
    return 0


def _inspect_folder(folder: str) -> int:
    """A processed excerpt folder: the recording it holds (files, span, rate, ranges)."""
    import numpy as np

    from motionid.io import is_excerpt_folder, read_recording

    if not is_excerpt_folder(folder):
        names = sorted(p.name for p in Path(folder).iterdir())[:12]
        raise MotionIdError(f"{folder}: is a folder without JointsGF*.txt (the excerpt layout); "
                            f"give a lab file instead (the folder holds {names})")
    rec = read_recording(folder)
    dt = np.diff(rec.time)
    print(f"{folder}: excerpt folder, {rec.meta['joints_file']} + {rec.meta['sway_file']}")
    print(f"  {rec.time.size} samples, {rec.rate_hz:.4g} Hz (steps {dt.min() * 1e3:.3g}-"
          f"{dt.max() * 1e3:.3g} ms), {rec.time[0]:g}-{rec.time[-1]:g} s ({rec.duration:.4g} s)")
    for j, v in rec.angles.items():
        print(f"  {j}_angle [rad]: {v.min():.4g} to {v.max():.4g} "
              f"({np.degrees(v.min()):.3g} to {np.degrees(v.max()):.3g} deg)")
    a = rec.platform_acceleration
    print(f"  platform_acceleration [m/s^2]: {a.min():.4g} to {a.max():.4g} "
          f"({rec.meta.get('sign_convention', 'as recorded')})")
    if "segments" in rec.meta:
        print("  segments: " + ", ".join(f"{k} {v:.4g}" for k, v in rec.meta["segments"].items()))
    return 0


def cmd_convert(args) -> int:
    from motionid.io import write_mot, write_signal_table, write_table_csv, write_trc

    check_output(args.to, "--to", suffixes=(".csv", ".mot", ".trc"), inputs=(args.file,))
    out = Path(args.to)
    suffix = out.suffix.lower()
    if suffix not in (".csv", ".mot", ".trc"):
        raise MotionIdError(f"--to {args.to}: the output must end in .csv, .mot or .trc")
    if args.columns or args.angle_units:
        return _convert_angle_table(args, out)
    table = _read(args.file, args.frame)
    if args.window is not None:
        table = table.window(*args.window)
    if args.inverse_dynamics and args.angles_from_markers:
        raise MotionIdError("give --inverse-dynamics or --angles-from-markers, not both")
    if args.inverse_dynamics:
        return _convert_inverse_dynamics(table, args, out, write_table_csv, write_mot)
    if args.angles_from_markers:
        return _convert_angles(table, args, out)
    if suffix == ".trc":
        print(f"wrote {write_trc(table, out)}")
    elif suffix == ".mot":
        print(f"wrote {write_mot({'time': table.time, **table.data}, out, units=table.units)}")
    else:
        print(f"wrote {write_signal_table(table, out, comment=f'converted from {args.file}')}")
    return 0


def _convert_inverse_dynamics(table, args, out, write_table_csv, write_mot) -> int:
    from motionid.lab.inverse_dynamics import SIGN_CONVENTION, inverse_dynamics_from_table

    if args.mass is None:
        raise MotionIdError("--inverse-dynamics needs --mass KG (body mass)")
    if out.suffix.lower() == ".trc":
        raise MotionIdError("--inverse-dynamics writes .csv or .mot, not .trc")
    side = "R" if args.side == "both" else args.side
    res = inverse_dynamics_from_table(table, args.mass, side=side, plate=args.plate,
                                      cutoff_hz=args.filter_hz, max_gap_frames=args.max_gap)
    cols = res.columns()
    units = {"time": "s"}
    for j in ("hip", "knee", "ankle"):
        units |= {f"{j}_angle": "rad", f"{j}_velocity": "rad/s", f"{j}_moment": "N*m/kg"}
    comment = (f"motionid inverse dynamics of {args.file}, {side} leg, body mass "
               f"{args.mass:g} kg, {args.filter_hz:g} Hz 2nd-order zero-lag low-pass\n"
               f"sign convention: {SIGN_CONVENTION}")
    if out.suffix.lower() == ".mot":
        path = write_mot(cols, out, name="inverse_dynamics", comment=comment, units=units)
    else:
        path = write_table_csv(cols, out, units=units, comment=comment)
    peak = float(res.moments["ankle"].max())
    print(f"peak ankle plantarflexion moment {peak:.3f} N*m/kg")
    print(f"wrote {path}")
    return 0


def _convert_angle_table(args, out: Path) -> int:
    """A table of processed angles (``--columns``/``--angle-units``) -> recording file."""
    from motionid.cli.lab_input import recording_options
    from motionid.io import read_recording, write_recording

    rec = read_recording(args.file, **recording_options(args))
    if args.window is not None:
        rec = rec.window(*args.window)
    used = ", ".join(f"{k}={v}" for k, v in rec.meta.get("columns", {}).items())
    print(f"wrote {write_recording(rec, out, comment=f'from {args.file}: {used}')}")
    return 0


def _convert_angles(table, args, out) -> int:
    from motionid.cli.lab_input import lab_options
    from motionid.io import write_recording, write_table_csv
    from motionid.lab.standing_recording import standing_recording

    if out.suffix.lower() == ".trc":
        raise MotionIdError("--angles-from-markers writes a recording (.csv or .mot), not .trc")
    made = standing_recording(table, lab_options(args, args.filter_hz))
    for line in made.notes:
        print(line)
    rec = made.recording
    comment = (f"angles from markers of {args.file} (side {args.side}; ankle = leg from "
               f"vertical, hip = trunk relative to leg, counter-clockwise positive)\n"
               + "\n".join(made.notes))
    print(f"wrote {write_recording(rec, out, comment=comment)}")
    extra = {k: v for k, v in made.angles.items() if k not in ("ankle", "hip")}
    if extra and args.all_angles:
        side_path = out.with_name(out.stem + "_angles.csv")
        cols = {"time": rec.time, **{f"{k}_angle": v for k, v in made.angles.items()}}
        write_table_csv(cols, side_path, units={c: "rad" for c in cols} | {"time": "s"})
        print(f"wrote {side_path}")
    return 0


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``inspect`` and ``convert`` subcommands to the main parser."""
    from motionid.cli.lab_input import add_frame_argument, add_marker_arguments, add_table_arguments

    p = sub.add_parser("inspect", help="channels, rate, duration, units and gaps of a lab file")
    p.add_argument("file", help="D-Flow mocap/record .txt, meta .yml, .c3d, .trc, .mot/.sto, .csv")
    p.add_argument("--plot", metavar="PNG", help="also write a quick-look figure")
    p.add_argument("--max-gap", type=int, default=200,
                   help="longest gap [frames] that would be filled [200]")
    p.add_argument("--max-columns", type=int, default=12, help="columns listed per group [12]")
    add_frame_argument(p)
    p.set_defaults(func=cmd_inspect)

    c = sub.add_parser("convert", help="convert a lab file: table, angles, inverse dynamics",
                       description="Convert a lab file to CSV/.mot/.trc; with "
                       "--angles-from-markers write a motionid recording CSV; with "
                       "--inverse-dynamics --mass write hip/knee/ankle angles [rad], velocities "
                       "[rad/s] and moments [N*m/kg] (hip flexion, knee flexion, ankle "
                       "plantarflexion positive).")
    c.add_argument("file", help="input lab file")
    c.add_argument("--to", required=True, help="output file (.csv, .mot or .trc)")
    c.add_argument("--window", nargs=2, type=float, metavar=("T0", "T1"),
                   help="keep only T0 <= t <= T1 [s]")
    c.add_argument("--angles-from-markers", action="store_true",
                   help="sagittal ankle/hip angles from markers -> recording CSV")
    c.add_argument("--inverse-dynamics", action="store_true",
                   help="2-D inverse dynamics of one leg from markers + force plate")
    c.add_argument("--mass", type=float, help="body mass [kg] (inverse dynamics)")
    c.add_argument("--side", choices=("R", "L", "both"), default="R",
                   help="leg; 'both' averages left and right angles [R]")
    c.add_argument("--plate", help="force plate prefix [FP2 for R, FP1 for L]")
    c.add_argument("--shoulder", help="shoulder marker pattern, {s} = side [{s}ACR]")
    c.add_argument("--zero-window", nargs=2, type=float, metavar=("T0", "T1"),
                   help="subtract the angles' mean over this quiet-stance window [s]")
    c.add_argument("--max-gap", type=int, default=200,
                   help="longest marker gap [frames] filled by PCHIP [200]")
    c.add_argument("--filter-hz", type=float, default=6.0,
                   help="low-pass cut-off for inverse dynamics / platform motion [6 Hz]")
    c.add_argument("--platform-markers", default=",".join(PLATFORM_MARKERS),
                   help="markers on the platform, averaged for its motion [T1,...,T5]")
    c.add_argument("--static-platform", action="store_true",
                   help="no platform markers: write zero platform motion")
    c.add_argument("--all-angles", action="store_true",
                   help="with --angles-from-markers, also write knee and trunk angles")
    add_frame_argument(c)
    add_marker_arguments(c)
    add_table_arguments(c)
    c.set_defaults(func=cmd_convert)
