"""A standing :class:`~motionid.recording.Recording` from a lab table of markers (C3D, D-Flow,
``.trc``): frame, uniform grid, gaps, marker map, angles and the platform input, each step
recorded in ``recording.meta`` so that a result says how its data were made.

The platform's forward motion comes from (in this order of preference, whichever is given):

* a *channel* of the table (``--platform-channel SwayPosition``: a D-Flow record channel of the
  platform's displacement [m], velocity [m/s] or acceleration [m/s^2] along one lab axis,
  ``platform_axis``); its forward component is ``forward[axis] * channel``, so the frame gives
  the sign; a channel on an axis perpendicular to forward is refused;
* platform *markers* (the treadmill markers ``T1``-``T5``): their mean forward coordinate;
* ``static_platform``: no motion.

Positions are low-passed (zero-lag 2nd-order Butterworth, ``cutoff_hz``) and differentiated.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from motionid.errors import MotionIdError
from motionid.filters import lowpass
from motionid.frames import UNKNOWN, check_frame, parse_frame
from motionid.lab.markers import as_marker_map, fill_gaps, platform_motion, sagittal_angles
from motionid.lab.resampling import is_uniform, uniform
from motionid.plants.anthropometry import SegmentParameters
from motionid.recording import Recording
from motionid.signal_table import SignalTable

PLATFORM_MARKERS = ("T1", "T2", "T3", "T4", "T5")
_AXIS = {"x": 0, "y": 1, "z": 2}


@dataclass(frozen=True)
class LabOptions:
    """How to turn a lab table into a standing recording (all optional).

    Attributes
    ----------
    frame : str, optional
        Lab frame (:mod:`motionid.frames`); default the table's own.
    markers : str, optional
        Marker map: built-in name or YAML file (:mod:`motionid.lab.marker_maps`); default the
        built-in map the labels fit.
    side : {"R", "L", "both"}
        Which leg (default ``"R"``).
    zero_window : (float, float), optional
        Quiet-stance window [s] whose mean angle is subtracted.
    max_gap_frames : int
        Longest marker gap filled (default 200).
    platform_markers : tuple of str
        Platform markers averaged (default T1-T5).
    platform_channel : str, optional
        A channel of the platform's motion along ``platform_axis`` (module docstring).
    platform_axis : {"x", "y", "z"}
        Lab axis of ``platform_channel`` (default ``"x"``, the D-Flow sway axis).
    static_platform : bool
        The platform did not move.
    cutoff_hz : float
        Low-pass cut-off of the platform motion [Hz] (default 6).
    """

    frame: str | None = None
    markers: str | None = None
    side: str = "R"
    zero_window: tuple[float, float] | None = None
    max_gap_frames: int = 200
    platform_markers: tuple[str, ...] = PLATFORM_MARKERS
    platform_channel: str | None = None
    platform_axis: str = "x"
    static_platform: bool = False
    cutoff_hz: float = 6.0


def with_frame(table: SignalTable, frame: str | None) -> SignalTable:
    """``table`` in ``frame`` (given), else as it is; an unknown frame is an error that names
    ``--frame`` and what the file suggests."""
    if frame is not None:
        table = replace(table, frame=check_frame(frame))
    if table.frame == UNKNOWN:
        screen = table.meta.get("screen_axes") or {}
        hint = ""
        if screen.get("Y_SCREEN"):
            hint = (f" (the file shows X_SCREEN {screen.get('X_SCREEN')}, Y_SCREEN "
                    f"{screen.get('Y_SCREEN')}: {screen.get('Y_SCREEN', '').lstrip('+-')} is "
                    f"probably up)")
        raise MotionIdError(
            f"{table.source}: the lab frame is not known{hint}; give --frame (zup, dflow, "
            f"opensim, or 'x forward, z up')"
        )
    return table


def _channel_motion(table: SignalTable, opts: LabOptions) -> tuple[np.ndarray, np.ndarray, str]:
    name = opts.platform_channel
    v = table.channel(name)
    axis = opts.platform_axis.lower()
    if axis not in _AXIS:
        raise MotionIdError(f"--platform-axis must be x, y or z, got {opts.platform_axis!r}")
    frame = parse_frame(table.frame)
    sign = float(frame.forward[_AXIS[axis]])
    if abs(sign) < 0.9:
        raise MotionIdError(
            f"{table.source}: channel {name!r} moves along lab {axis.upper()}, which is not the "
            f"forward direction in {frame.describe()}: the platform moves sideways to this "
            f"person; give the frame the person faced (--frame) or the channel's axis "
            f"(--platform-axis)"
        )
    unit = table.units.get(name, "?")
    low = name.lower()
    kind = ("acceleration" if unit == "m/s^2" or "acc" in low else
            "velocity" if unit == "m/s" or "vel" in low else "position")
    t = table.time
    rate = 1.0 / float(np.median(np.diff(t)))
    forward = sign * v
    if kind == "position":
        x = lowpass(forward, rate, opts.cutoff_hz)
        vel = np.gradient(x, t)
        acc = np.gradient(vel, t)
    elif kind == "velocity":
        vel = lowpass(forward, rate, opts.cutoff_hz)
        acc = np.gradient(vel, t)
    else:
        acc = lowpass(forward, rate, opts.cutoff_hz)
        vel = np.concatenate(([0.0], np.cumsum(0.5 * (acc[1:] + acc[:-1]) * np.diff(t))))
    text = (f"platform acceleration = {'+' if sign > 0 else '-'}d2/dt2 of channel {name!r} "
            f"({kind}, lab {axis.upper()}; {frame.describe()}), {opts.cutoff_hz:g} Hz low-pass")
    return vel, acc, text


def _subject(table: SignalTable) -> dict:
    subject = dict((table.meta.get("trial") or {}).get("subject") or
                   table.meta.get("subject") or {})
    keep = {k: subject[k] for k in ("id", "mass", "height", "gender", "sex", "age")
            if k in subject}
    return keep


@dataclass(frozen=True)
class LabConversion:
    """What :func:`standing_recording` made.

    Attributes
    ----------
    recording : Recording
    notes : list of str
        What was done, one line each (frame, resampling, marker map, platform sign, body).
    angles : dict of str to ndarray
        Every sagittal angle [rad] (``ankle``, ``hip``, ``trunk``, ``knee`` when the map has
        it), on the recording's times.
    """

    recording: Recording
    notes: list[str]
    angles: dict[str, np.ndarray]


def standing_recording(table: SignalTable, opts: LabOptions | None = None) -> LabConversion:
    """The standing recording of a marker table (module docstring).

    Parameters
    ----------
    table : SignalTable
        Markers (and channels) as a reader returned them.
    opts : LabOptions, optional

    Returns
    -------
    LabConversion
        The recording (angles [rad] and platform motion on a uniform grid; ``meta`` holds the
        frame, marker map, resampling, platform sign and, when the table's trial names them,
        the subject's mass and height with the Winter segments from them, which ``identify``
        then uses), the notes and all angles.
    """
    opts = opts or LabOptions()
    table = with_frame(table, opts.frame)
    notes = [parse_frame(table.frame).describe()]
    meta: dict = {"source": table.source, "frame": table.frame}
    if not is_uniform(table.time):
        table = uniform(table)
        r = table.meta["resampled"]
        notes.append(f"resampled to {r['rate_hz']:g} Hz (steps were {r['steps_before_ms'][0]:.3g}"
                     f"-{r['steps_before_ms'][1]:.3g} ms): {r['method']}")
        meta["resampled"] = r
    elif "resampled" in table.meta:  # by the reader (a D-Flow trial's mocap and record files)
        r = table.meta["resampled"]
        notes.append(f"resampled to {r['rate_hz']:g} Hz by the reader (steps were "
                     f"{r['steps_before_ms'][0]:.3g}-{r['steps_before_ms'][1]:.3g} ms): "
                     f"{r['method']}")
        meta["resampled"] = r
    filled, report = fill_gaps(table, opts.max_gap_frames)
    unfilled = [r.marker for r in report if r.unfilled]
    if unfilled:
        notes.append(f"gaps not filled in {unfilled} (limit {opts.max_gap_frames} frames)")
    marker_map = as_marker_map(filled, opts.side, opts.markers)
    first = "R" if opts.side == "both" else opts.side
    labels = marker_map.resolve(filled.markers, first, filled.source)
    notes.append(f"marker map {marker_map.name}: " + ", ".join(
        f"{role} {'+'.join(v)}" for role, v in labels.items()))
    angles = sagittal_angles(filled, side=opts.side, markers=marker_map,
                             zero_window=opts.zero_window)
    present = [m for m in opts.platform_markers if m in filled.markers]
    if opts.platform_channel:
        vel, acc, text = _channel_motion(filled, opts)
    elif present:
        _, vel, acc, used = platform_motion(filled, present, opts.cutoff_hz)
        text = (f"platform motion from markers {', '.join(used)}: acceleration = +d2/dt2 of "
                f"their mean forward coordinate ({parse_frame(filled.frame).describe()}), "
                f"{opts.cutoff_hz:g} Hz low-pass")
    elif opts.static_platform:
        vel = acc = np.zeros_like(filled.time)
        text = "static platform: acceleration 0"
        meta["static_platform"] = True
    else:
        raise MotionIdError(
            f"{table.source}: no platform markers ({', '.join(opts.platform_markers)}) nor a "
            f"platform channel; give --platform-markers, --platform-channel (e.g. a D-Flow "
            f"sway channel), or --static-platform for a platform that did not move"
        )
    notes.append(text)
    meta |= {"markers": {"map": marker_map.name, "side": opts.side, "labels": labels},
             "platform": text, "zero_window": opts.zero_window}
    subject = _subject(table)
    if subject:
        meta["subject"] = subject
        if "mass" in subject and "height" in subject:
            seg = SegmentParameters.from_winter(float(subject["height"]), float(subject["mass"]))
            meta["segments"] = seg.to_dict()
            notes.append(f"body: {subject['mass']:g} kg, {subject['height']:g} m from the trial's "
                         f"meta file (Winter segments)")
    try:
        rec = Recording(time=filled.time, angles={"ankle": angles["ankle"], "hip": angles["hip"]},
                        platform_acceleration=acc, platform_velocity=vel, meta=meta)
    except MotionIdError as exc:
        raise MotionIdError(f"{table.source}: {exc}") from None
    return LabConversion(rec, notes, angles)
