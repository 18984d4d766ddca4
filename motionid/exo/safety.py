"""Fault bits, sensor checks and command limits of the exoskeleton controller.

A fault switches a leg to passive (zero torque) and is kept, as bits in the leg's ``fault``
command, until that leg has completed one full stance (heel strike to toe off) with valid
sensors; then the bits clear at the toe off. Limits on commanded angles, rates and torques are
saturations, not faults.
"""

from __future__ import annotations

import math

SENSOR_NAN = 1          #: a sensor of this leg (or the packet time or trunk) is NaN or infinite
SENSOR_STALE = 2        #: the packet time did not advance, or jumped by more than stale_after
SENSOR_RANGE = 4        #: a sensor of this leg (or the trunk) is outside its plausible range
IK_FAILED = 8           #: Newton's method (and its fallback) did not converge
SWING_TOO_LONG = 16     #: swing lasted longer than max_swing
STANCE_TOO_LONG = 32    #: stance lasted longer than max_stance
STANCE_LEG_SENSOR = 64  #: the stance leg's sensors failed while this leg swung (estimate lost)

FAULTS = {SENSOR_NAN: "sensor NaN", SENSOR_STALE: "sensor stale", SENSOR_RANGE: "sensor out of range",
          IK_FAILED: "IK did not converge", SWING_TOO_LONG: "swing too long",
          STANCE_TOO_LONG: "stance too long", STANCE_LEG_SENSOR: "stance-leg sensor failed"}


def describe(bits: int) -> list[str]:
    """Names of the faults set in ``bits``."""
    return [name for bit, name in FAULTS.items() if int(bits) & bit]


def check_value(v: float, low: float, high: float) -> int:
    """0 when ``low <= v <= high``; :data:`SENSOR_NAN` or :data:`SENSOR_RANGE` otherwise."""
    if not math.isfinite(v):
        return SENSOR_NAN
    if v < low or v > high:
        return SENSOR_RANGE
    return 0


def clamp(v: float, low: float, high: float) -> float:
    """``v`` limited to ``[low, high]``."""
    return low if v < low else high if v > high else v
