"""Sensor streams for the controller from a walking recording (replay and personalisation).

The recording's angles (:mod:`motionid.walking_recording`: model convention, knee extension
positive) become the exoskeleton's sensors (flexion positive): hip flexion = hip, knee flexion
= -knee, trunk as recorded (0 when the data have no trunk sensor). Rates are central
differences of the (optionally low-passed) angles at the recording's own samples; all signals
are then interpolated linearly to the control ticks.
"""

from __future__ import annotations

import numpy as np

from motionid.errors import MotionIdError
from motionid.exo import layout as L
from motionid.filters import lowpass
from motionid.walking_recording import WalkingRecording


def sensor_matrix(recording: WalkingRecording, rate_hz: float = 200.0,
                  lowpass_hz: float | None = 10.0) -> np.ndarray:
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

    Returns
    -------
    ndarray, shape (ticks, 13)
        Columns in :data:`motionid.exo.layout.SENSOR_NAMES` order.
    """
    if recording.grf is None:
        raise MotionIdError(f"{recording.label()}: no vertical ground reaction force columns "
                            f"(right_grf_y, left_grf_y); the controller's phases come from them")
    if not np.isfinite(rate_hz) or rate_hz <= 0:
        raise MotionIdError(f"control rate must be a positive number of Hz, got {rate_hz!r}")
    t = recording.time
    ticks = np.arange(t[0], t[-1] + 1e-9, 1.0 / rate_hz)
    cols: dict[str, np.ndarray] = {}
    signs = {"trunk": 1.0, "hip": 1.0, "knee": -1.0}
    for name in ("trunk", "right_hip", "right_knee", "left_hip", "left_knee"):
        a = signs[name.split("_")[-1]] * recording.angles[name]
        if lowpass_hz is not None:
            a = lowpass(a, recording.rate_hz, lowpass_hz)
        cols[name] = a
        cols[f"{name}_rate"] = np.gradient(a, t)
    for leg in L.LEGS:
        cols[f"{leg}_grf"] = recording.grf[leg]
    out = np.empty((ticks.size, L.N_SENSORS))
    out[:, 0] = ticks
    for j, name in enumerate(L.SENSOR_NAMES[1:], start=1):
        out[:, j] = np.interp(ticks, t, cols[name])
    return out
