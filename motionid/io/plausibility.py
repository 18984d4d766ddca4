"""Plausibility of a standing recording on reading: what no reader can see in one cell.

A file can parse cleanly and still be wrong as a whole: degrees in a radian column, a gap of
seconds in the time stamps (the identification would follow a straight line across it), a
velocity column that is constant (the platform input is computed from it) or of the wrong sign,
joint rates in deg/s. :func:`check_recording` refuses what cannot be right and warns about what
is suspicious, naming the source, the column and the value.
"""

from __future__ import annotations

import warnings

import numpy as np

from motionid.errors import MotionIdError, MotionIdWarning
from motionid.recording import Recording

#: A standing joint angle beyond this [rad] (90 deg) cannot be right: degrees read as radians.
MAX_ANGLE_RAD = np.pi / 2
#: Beyond this [rad] (about 29 deg) a standing joint angle is suspicious (warned).
WARN_ANGLE_RAD = 0.5
#: A time step longer than this many median steps, and than :data:`MIN_GAP_S`, is a gap.
GAP_STEPS = 5.0
#: Shortest time-stamp gap reported [s].
MIN_GAP_S = 0.05
#: Ratio of a recorded joint rate to the derivative of its angle that means deg/s in rad/s.
RATE_DEGREE_RATIO = 20.0


def _warn(message: str) -> None:
    warnings.warn(message, MotionIdWarning, stacklevel=3)


def _where(rec: Recording, source: str | None) -> str:
    return source or str(rec.meta.get("source", "recording"))


def check_recording(rec: Recording, source: str | None = None) -> Recording:
    """Refuse or warn about a recording that reads but cannot be (quite) right.

    Parameters
    ----------
    rec : Recording
        The recording as read.
    source : str, optional
        What to call it in messages (default ``rec.meta["source"]``).

    Returns
    -------
    Recording
        ``rec`` unchanged.

    Raises
    ------
    MotionIdError
        An angle beyond 90 deg (:data:`MAX_ANGLE_RAD`), a joint rate about 57 times the
        derivative of its angle (deg/s in a rad/s column), or a constant platform velocity while
        the acceleration varies (the velocity is what the identification uses).

    Warns
    -----
    MotionIdWarning
        An angle beyond :data:`WARN_ANGLE_RAD`, a constant angle or rate, a gap in the time
        stamps, a platform that does not move, or a velocity whose derivative runs against the
        acceleration.
    """
    where = _where(rec, source)
    _check_angles(rec, where)
    _check_time_gaps(rec, where)
    _check_rates(rec, where)
    _check_platform(rec, where)
    return rec


def _check_angles(rec: Recording, where: str) -> None:
    for joint, v in rec.angles.items():
        i = int(np.argmax(np.abs(v)))
        peak = float(abs(v[i]))
        column = f"{joint}_angle"
        if peak > MAX_ANGLE_RAD:
            raise MotionIdError(
                f"{where}, column {column!r}: {v[i]:.4g} rad ({np.degrees(v[i]):.4g} deg) at "
                f"t = {rec.time[i]:g} s is not a standing joint angle (more than 90 deg): "
                f"degrees in a radian column? (name it {column}_deg, or give --angle-units deg)"
            )
        if peak > WARN_ANGLE_RAD:
            _warn(f"{where}, column {column!r}: reaches {v[i]:.3g} rad "
                  f"({np.degrees(v[i]):.3g} deg) at t = {rec.time[i]:g} s; unusual for "
                  f"standing (check the units and the zero)")
        if np.ptp(v) == 0.0:
            _warn(f"{where}, column {column!r}: constant ({v[0]:g} rad) over the whole "
                  f"recording; nothing to fit")


def _check_time_gaps(rec: Recording, where: str) -> None:
    steps = np.diff(rec.time)
    median = float(np.median(steps))
    limit = max(GAP_STEPS * median, MIN_GAP_S)
    gaps = np.flatnonzero(steps > limit)
    if gaps.size:
        i = int(gaps[np.argmax(steps[gaps])])
        _warn(
            f"{where}, column 'time': {gaps.size} gap(s) in the time stamps, the longest "
            f"{steps[i]:.4g} s from t = {rec.time[i]:g} s to {rec.time[i + 1]:g} s (median step "
            f"{median * 1e3:.3g} ms); the fit would follow a straight line across it: choose a "
            f"--window without it"
        )


def _check_rates(rec: Recording, where: str) -> None:
    if rec.rates is None:
        return
    for joint, r in rec.rates.items():
        column = f"{joint}_rate"
        if np.ptp(r) == 0.0:
            _warn(f"{where}, column {column!r}: constant ({r[0]:g} rad/s) over the whole "
                  f"recording (used as the initial guess only)")
            continue
        if joint not in rec.angles:
            continue
        derivative = np.gradient(rec.angles[joint], rec.time)
        scale = float(np.sqrt(np.mean(derivative ** 2)))
        size = float(np.sqrt(np.mean(r ** 2)))
        if scale > 0 and size / scale > RATE_DEGREE_RATIO:
            raise MotionIdError(
                f"{where}, column {column!r}: RMS {size:.4g} rad/s, {size / scale:.3g} times the "
                f"derivative of {joint}_angle ({scale:.3g} rad/s): deg/s in a rad/s column? "
                f"(name it {column}_deg)"
            )


def _check_platform(rec: Recording, where: str) -> None:
    acc, vel = rec.platform_acceleration, rec.platform_velocity
    acc_moves = np.ptp(acc) > 0.0
    if vel is not None and np.ptp(vel) == 0.0 and acc_moves:
        raise MotionIdError(
            f"{where}, column 'platform_velocity': constant ({vel[0]:g} m/s) while "
            f"'platform_acceleration' varies ({acc.min():.3g} to {acc.max():.3g} m/s^2); the "
            f"identification takes the platform input from the velocity, so fix the column or "
            f"leave it out"
        )
    if not acc_moves and (vel is None or np.ptp(vel) == 0.0):
        if rec.meta.get("static_platform"):
            return  # said so (--static-platform)
        _warn(f"{where}, column 'platform_acceleration': constant ({acc[0]:g} m/s^2): the "
              f"platform does not move, so the controller is identified from sway alone")
        return
    if vel is not None and acc_moves:
        derivative = np.gradient(vel, rec.time)
        if np.std(derivative) > 0:
            r = float(np.corrcoef(derivative, acc)[0, 1])
            if r < -0.5:
                _warn(f"{where}, columns 'platform_velocity' and 'platform_acceleration': the "
                      f"velocity's derivative runs against the acceleration (correlation "
                      f"{r:.2f}); one of them has the wrong sign")
