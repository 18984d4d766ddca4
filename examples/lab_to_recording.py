"""From a lab file to a Recording: markers -> joint angles and platform motion -> identification input.

A D-Flow trial (mocap export with marker and force-plate columns, time stamps that jitter by
about 1 ms) is read into a :class:`~motionid.io.SignalTable`; marker gaps are filled; the
sagittal ankle and hip angles come from the leg and trunk markers, the platform motion from the
five treadmill markers T1-T5. The :class:`~motionid.Recording` they make is resampled onto a
uniform time grid, cut to a window and low-passed: ready for :func:`motionid.identify`.

The default file is the synthetic D-Flow trial of the tests (``tests/data/dflow``, a stick
figure with known angles: ``tests/data/make_dflow_fixture.py``); give your own with
``main(path=...)`` or ``python examples/lab_to_recording.py FILE``.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

import motionid
from motionid.io import read_table, write_csv
from motionid.lab.markers import fill_gaps, platform_motion, sagittal_angles

DEFAULT_FILE = Path(__file__).resolve().parents[1] / "tests/data/dflow/mocap-module-001.txt"
PLATFORM_MARKERS = ("T1", "T2", "T3", "T4", "T5")


def main(path: str | Path = DEFAULT_FILE, window: tuple[float, float] | None = (100.2, 101.8),
         rate_hz: float = 100.0, cutoff_hz: float = 6.0, side: str = "both",
         output: str | Path | None = None) -> motionid.Recording:
    """The recording of the lab file ``path``; print what it holds and return it.

    Parameters
    ----------
    path : path
        Any lab file :func:`motionid.io.read_table` reads (D-Flow, C3D, TRC, CSV table).
    window : (float, float), optional
        Time window [s] to keep (default 100.2-101.8 s of the default file; None: all).
    rate_hz : float
        Rate of the uniform time grid the recording is resampled onto [Hz].
    cutoff_hz : float
        Low-pass cutoff for the platform motion and the angles [Hz].
    side : {"R", "L", "both"}
        Leg markers to use; ``"both"`` averages left and right.
    output : path, optional
        Also write the recording as CSV (what :func:`motionid.read_recording` reads).
    """
    table = read_table(path)
    filled, report = fill_gaps(table)
    unfilled = [r.marker for r in report if r.unfilled]
    if unfilled:
        print(f"note: gaps too long to fill in {unfilled}")
    angles = sagittal_angles(filled, side=side)
    _, velocity, acceleration, used = platform_motion(filled, PLATFORM_MARKERS, cutoff_hz)
    recording = motionid.Recording(
        time=filled.time, angles={"ankle": angles["ankle"], "hip": angles["hip"]},
        platform_acceleration=acceleration, platform_velocity=velocity,
        meta={"source": str(path), "platform_markers": used})
    t0, t1 = recording.time[0], recording.time[-1]
    grid = np.arange(np.ceil(t0 * rate_hz), np.floor(t1 * rate_hz) + 1) / rate_hz
    recording = recording.resampled(grid)
    if window is not None:
        recording = recording.window(*window)
    recording = recording.filtered(cutoff_hz)
    print(f"{path}: {table.time.size} samples of {len(table.markers)} markers at about "
          f"{table.rate_hz:.4g} Hz")
    print(f"recording: {recording.time[0]:g}-{recording.time[-1]:g} s ({recording.duration:g} s) "
          f"at {recording.rate_hz:g} Hz, joints {', '.join(recording.joints)}, platform from "
          f"{', '.join(used)}")
    for joint in recording.joints:
        a = np.degrees(recording.angles[joint])
        print(f"  {joint} angle {a.min():.2f} to {a.max():.2f} deg")
    if output is not None:
        print(f"wrote {write_csv(recording, Path(output))}")
    return recording


if __name__ == "__main__":
    main(*sys.argv[1:2])
