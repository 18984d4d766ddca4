"""Sensor streams for the controller from a walking recording (replay and personalisation).

The recording's angles (:mod:`motionid.walking_recording`: model convention, knee extension
positive) become the exoskeleton's sensors (flexion positive): hip flexion = hip, knee flexion
= -knee, trunk as recorded (0 when the data have no trunk sensor). Motion-capture time stamps
step irregularly (D-Flow: 8-12 ms, and a lost frame leaves a 40 ms hole followed by samples
0.5 ms apart), so the angles are first interpolated in time onto a uniform grid at the
recording's median rate and the (optional) low-pass is taken there; a cubic spline through the
filtered angles gives the angles and their rates at the control ticks, the forces are
interpolated linearly. (Filtering the samples as if they were uniform turns such a hole into a
step and its rate into a spike: 78 rad/s at the knee and 9.5 rad/s at the stance hip of the
bundled walk. Linear interpolation of 100 Hz angles and rates to 200 Hz ticks puts a kink in
every other tick, which the controller's differenced references turned into a command that
flipped sign at 78 % of the ticks, 21 % with the spline.)

A device would get no sensor packet while the recording has no sample: with ``max_gap``, every
tick inside a hole between recorded samples longer than ``max_gap`` carries NaN in all sensors
but the time (:func:`gap_ticks`), so the controller's checks see the lost data.
"""

from __future__ import annotations

import numpy as np

from motionid.errors import MotionIdError
from motionid.exo import layout as L
from motionid.filters import lowpass
from motionid.walking_recording import WalkingRecording


def gap_ticks(time: np.ndarray, ticks: np.ndarray, max_gap: float) -> np.ndarray:
    """Which ``ticks`` [s] lie strictly inside a step of the sample ``time`` [s] longer than
    ``max_gap`` [s] (boolean, one per tick)."""
    j = np.clip(np.searchsorted(time, ticks, side="right") - 1, 0, time.size - 2)
    step = time[j + 1] - time[j]
    return (step > max_gap) & (ticks > time[j] + 1e-9) & (ticks < time[j + 1] - 1e-9)


def sensor_matrix(recording: WalkingRecording, rate_hz: float = 200.0,
                  lowpass_hz: float | None = 10.0, max_gap: float | None = None) -> np.ndarray:
    """Sensors at every control tick of the recording.

    Parameters
    ----------
    recording : WalkingRecording
        Must hold the vertical ground reaction forces (``right_grf_y``, ``left_grf_y``).
    rate_hz : float
        Control rate [Hz] (default 200).
    lowpass_hz : float or None
        Zero-lag low-pass of the angles before differentiating [Hz] (default 10); None keeps
        the angles as recorded.
    max_gap : float or None
        Ticks inside a hole of the recording longer than this [s] get NaN sensors (the
        controller's ``stale_after`` for a replay); None (default) interpolates across holes.

    Returns
    -------
    ndarray, shape (ticks, 13)
        Columns in :data:`motionid.exo.layout.SENSOR_NAMES` order.
    """
    from scipy.interpolate import CubicSpline

    if recording.grf is None:
        raise MotionIdError(f"{recording.label()}: no vertical ground reaction force columns "
                            f"(right_grf_y, left_grf_y); the controller's phases come from them")
    if not np.isfinite(rate_hz) or rate_hz <= 0:
        raise MotionIdError(f"control rate must be a positive number of Hz, got {rate_hz!r}")
    if max_gap is not None and not max_gap > 0:
        raise MotionIdError(f"sensor max_gap must be a positive number of seconds, got {max_gap!r}")
    t = recording.time
    rate = recording.rate_hz
    grid = t[0] + np.arange(int(np.floor((t[-1] - t[0]) * rate + 1e-9)) + 1) / rate
    ticks = np.arange(t[0], t[-1] + 1e-9, 1.0 / rate_hz)
    cols: dict[str, np.ndarray] = {}
    signs = {"trunk": 1.0, "hip": 1.0, "knee": -1.0}
    for name in ("trunk", "right_hip", "right_knee", "left_hip", "left_knee"):
        a = np.interp(grid, t, signs[name.split("_")[-1]] * recording.angles[name])
        if lowpass_hz is not None:
            a = lowpass(a, rate, lowpass_hz)
        spline = CubicSpline(grid, a)
        at = np.clip(ticks, grid[0], grid[-1])
        cols[name] = spline(at)
        cols[f"{name}_rate"] = spline(at, 1)
    out = np.empty((ticks.size, L.N_SENSORS))
    out[:, 0] = ticks
    for j, name in enumerate(L.SENSOR_NAMES[1:], start=1):
        if name.endswith("_grf"):
            out[:, j] = np.interp(ticks, t, recording.grf[name[:-4]])
        else:
            out[:, j] = cols[name]
    if max_gap is not None:
        out[gap_ticks(t, ticks, max_gap), 1:] = np.nan
    return out
