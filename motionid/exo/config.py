"""Settings of the exoskeleton controller (SPEC §9): gains, geometry, swing paths, safety limits.

All values SI (m, s, rad, N, N m), flexion positive. The JSON form (:meth:`ExoConfig.to_dict`,
:func:`load_config`) is what ``motionid exo personalise`` writes and ``replay``/``codegen`` read.
"""

from __future__ import annotations

import json
import math
from dataclasses import asdict, dataclass, field, fields
from pathlib import Path
from typing import Any

from motionid.errors import MotionIdError
from motionid.exo.feedforward import MODEL_FIELDS
from motionid.swing_path import SwingPath

#: Ranges (low, high) among the settings; each must hold low < high.
RANGE_FIELDS = ("hip_sensor_range", "knee_sensor_range", "trunk_sensor_range", "grf_sensor_range",
                "hip_ref_range", "knee_ref_range", "step_range")


@dataclass(frozen=True)
class ExoConfig:
    """Everything the 200 Hz step needs.

    Parameters
    ----------
    p1, p2 : float
        Foot-placement gains on pelvis position and velocity (source eq. 7.1; 1.4 and 1.2 for
        the source's two participants). Default 1.0 (capture point).
    path_x, path_y : tuple of float
        Swing-path coefficients ``A_1..A_N`` (sum 1, SPEC §9) of the horizontal and vertical
        swing-ankle motion relative to the stance ankle. Defaults: the source's participant two
        (appendix E.3, eqs. 9-10) with the last coefficient set so the sum is 1. ``path_y`` is
        used only with ``vertical_path="span"``.
    vertical_path : {"span", "lift"}
        ``"span"``: the source's eq. 7.2, the vertical path scaled by landing height minus the
        height at toe off (default); ``"lift"``: a straight line between them plus a lift in
        metres, ``lift_right`` / ``lift_left`` (:mod:`motionid.exo.lift_path`), what
        ``motionid exo personalise`` writes.
    lift_right, lift_left : tuple of float
        Lift coefficients ``B_2..B_N`` [m] of each leg's swing (``vertical_path="lift"``).
    thigh, shank : float
        Segment lengths [m] (default Winter's proportions of a 1.8 m person).
    leg_length : float
        Pendulum length of ``omega0 = sqrt(g / leg_length)`` [m].
    gravity : float
        [m/s^2] (9.81).
    swing_duration : float
        Planned swing duration ``T`` of the path [s] (0.6 s in the source).
    landing_height : float or (float, float)
        Swing-ankle height at landing relative to the stance ankle [m], one value or (right,
        left) (0); stored as the pair.
    kp_hip, kd_hip, kp_knee, kd_knee : float
        PD tracking gains in swing [N m/rad, N m s/rad] (source: 1600, 120, 1200, 80); zero in
        stance.
    rate_hz : float
        Control rate [Hz] (200).
    grf_threshold, grf_hysteresis : float
        Stance ends below ``grf_threshold`` and starts above threshold + hysteresis [N]
        (30, 20).
    min_stance, min_swing : float
        Shortest phase before a switch is accepted [s] (0.2, 0.1).
    max_stance, max_swing : float
        A longer phase is a fault [s] (3.0, 1.2).
    stale_after : float
        A sensor packet whose time is not later than the last one, or later by more than this,
        is stale [s] (0.02 = 4 ticks at 200 Hz).
    hip_sensor_range, knee_sensor_range, trunk_sensor_range : (float, float)
        Plausible measured angles [rad]; outside is a sensor fault.
    rate_sensor_max : float
        Largest plausible measured joint rate [rad/s] (25).
    grf_sensor_range : (float, float)
        Plausible vertical force [N].
    hip_ref_range, knee_ref_range : (float, float)
        Commanded angles are clamped to these [rad].
    ref_rate_max : float
        Commanded joint rates are clamped to +- this [rad/s] (12).
    hip_torque_max, knee_torque_max : float
        Commanded torques are clamped to +- these [N m] (100, 100).
    swing_leg_model : tuple of float
        Empty (default: PD alone) or the swing leg's masses, centres of mass and inertias in
        :data:`motionid.exo.feedforward.MODEL_FIELDS` order [kg, m, kg m^2]: the PD is then
        complemented by the leg's inverse dynamics along the references
        (:mod:`motionid.exo.feedforward`). ``motionid exo personalise`` sets it from the body
        model and the device's parts.
    ref_accel_max : float
        The reference accelerations of the feedforward are clamped to +- this [rad/s^2] (1000).
    step_range : (float, float)
        The landing target is clamped to this range of x relative to the stance ankle [m].
    target_rate_max : float
        The landing target moves at most this fast during a swing [m/s] (4; in walking it
        moves up to about 2.5 m/s near heel strike).
    velocity_filter : float
        Time constant of the first-order low-pass of the pelvis velocity estimate, started at
        each swing's first tick [s] (default 0: none, the source's; ``motionid exo
        personalise`` sets 0.1 and fits P1, P2 to the filtered velocity). The estimate from the
        stance leg's joint rates (which takes the stance foot flat and the pelvis upright)
        wobbles in early stance, at about 6 Hz in the strides inspected, and eq. 7.1 amplifies
        it up to ``exp(omega0 T)`` early in swing (BENCHMARKS.md, "Exoskeleton foot-placement
        controller on real walking").
    reach_fraction : float
        The swing-ankle target is pulled towards the hip to less than this fraction of
        ``thigh + shank`` (0.999, a knee of about 5 degrees), so the IK is asked only reachable
        points.
    reach_soft_fraction : float
        Beyond this fraction of ``thigh + shank`` (0.98, a knee of about 23 degrees) the target's
        distance from the hip is compressed smoothly towards ``reach_fraction``
        (``r0 + (r1 - r0) tanh((d - r0) / (r1 - r0))``): a hard clip sent the knee's reference
        to its limit at the rate cap, and the shank, too fast to brake at the torque limit, hit
        the extension stop in 9 of 13 long steps of the bundled walk.
    ik_max_iter : int
        Newton iterations per attempt (8); ``ik_tol`` the residual that ends them [m] (1e-10).
    """

    p1: float = 1.0
    p2: float = 1.0
    path_x: tuple[float, ...] = (0.3836, 1.6011, 1.0 - 0.3836 - 1.6011)
    path_y: tuple[float, ...] = (-4.8123, -19.2268, 107.6261, -138.1750,
                                 1.0 + 4.8123 + 19.2268 - 107.6261 + 138.1750)
    vertical_path: str = "span"
    lift_right: tuple[float, ...] = ()
    lift_left: tuple[float, ...] = ()
    thigh: float = 0.441
    shank: float = 0.4428
    leg_length: float = 0.9538
    gravity: float = 9.81
    swing_duration: float = 0.6
    landing_height: tuple[float, float] = (0.0, 0.0)
    kp_hip: float = 1600.0
    kd_hip: float = 120.0
    kp_knee: float = 1200.0
    kd_knee: float = 80.0
    rate_hz: float = 200.0
    grf_threshold: float = 30.0
    grf_hysteresis: float = 20.0
    min_stance: float = 0.2
    min_swing: float = 0.1
    max_stance: float = 3.0
    max_swing: float = 1.2
    stale_after: float = 0.02
    hip_sensor_range: tuple[float, float] = (-1.0, 2.2)
    knee_sensor_range: tuple[float, float] = (-0.4, 2.6)
    trunk_sensor_range: tuple[float, float] = (-1.0, 1.0)
    rate_sensor_max: float = 25.0
    grf_sensor_range: tuple[float, float] = (-300.0, 5000.0)
    hip_ref_range: tuple[float, float] = (-0.6, 1.3)
    knee_ref_range: tuple[float, float] = (0.0, 1.8)
    ref_rate_max: float = 12.0
    hip_torque_max: float = 100.0
    knee_torque_max: float = 100.0
    swing_leg_model: tuple[float, ...] = ()
    ref_accel_max: float = 1000.0
    step_range: tuple[float, float] = (-0.3, 0.9)
    reach_fraction: float = 0.999
    reach_soft_fraction: float = 0.98
    target_rate_max: float = 4.0
    velocity_filter: float = 0.0
    ik_max_iter: int = 8
    ik_tol: float = 1e-10
    meta: dict[str, Any] = field(default_factory=dict, compare=False)

    def __post_init__(self) -> None:
        for f in fields(self):
            v = getattr(self, f.name)
            if f.name == "meta":
                if not isinstance(v, dict):
                    raise MotionIdError(f"exo setting meta must be a mapping, got {v!r}")
            elif f.name in ("path_x", "path_y"):
                object.__setattr__(self, f.name, SwingPath(tuple(v)).coefficients)
            elif f.name == "vertical_path":
                if v not in ("span", "lift"):
                    raise MotionIdError(f"exo setting vertical_path must be 'span' or 'lift', got {v!r}")
            elif f.name in ("lift_right", "lift_left"):
                if (not isinstance(v, list | tuple) or len(v) > 9
                        or not all(_finite(x) for x in v)):
                    raise MotionIdError(f"exo setting {f.name} must be a list of at most 9 finite "
                                        f"numbers (B_2..B_N, m), got {v!r}")
                object.__setattr__(self, f.name, tuple(float(x) for x in v))
            elif f.name == "landing_height":
                pair = (v, v) if _finite(v) else v
                if (not isinstance(pair, list | tuple) or len(pair) != 2
                        or not all(_finite(x) for x in pair)):
                    raise MotionIdError(f"exo setting landing_height must be a finite number or "
                                        f"[right, left], got {v!r}")
                object.__setattr__(self, f.name, (float(pair[0]), float(pair[1])))
            elif f.name == "swing_leg_model":
                if (not isinstance(v, list | tuple) or len(v) not in (0, len(MODEL_FIELDS))
                        or not all(_finite(x) and x >= 0 for x in v)
                        or (len(v) and not (v[0] > 0 and v[3] > 0))):
                    raise MotionIdError(f"exo setting swing_leg_model must be empty or "
                                        f"{len(MODEL_FIELDS)} non-negative numbers "
                                        f"{list(MODEL_FIELDS)} with positive masses, got {v!r}")
                object.__setattr__(self, f.name, tuple(float(x) for x in v))
            elif f.name in RANGE_FIELDS:
                if (not isinstance(v, list | tuple) or len(v) != 2
                        or not all(_finite(x) for x in v) or not v[0] < v[1]):
                    raise MotionIdError(f"exo setting {f.name} must be [low, high] with low < high, "
                                        f"got {v!r}")
                object.__setattr__(self, f.name, (float(v[0]), float(v[1])))
            elif f.name == "ik_max_iter":
                if isinstance(v, bool) or not isinstance(v, int) or not 1 <= v <= 50:
                    raise MotionIdError(f"exo setting ik_max_iter must be an integer from 1 to 50, "
                                        f"got {v!r}")
            elif f.name in ("p1", "p2"):
                if not _finite(v):
                    raise MotionIdError(f"exo setting {f.name} must be a finite number, got {v!r}")
                object.__setattr__(self, f.name, float(v))
            else:
                if not _finite(v) or v < 0 or (v == 0 and not f.name.startswith("k")
                                               and f.name not in ("grf_hysteresis",
                                                                  "velocity_filter")):
                    raise MotionIdError(f"exo setting {f.name} must be a positive number, got {v!r}")
                object.__setattr__(self, f.name, float(v))
        if self.leg_length < max(self.thigh, self.shank):
            raise MotionIdError(f"exo setting leg_length = {self.leg_length} m is shorter than a "
                                f"segment (thigh {self.thigh} m, shank {self.shank} m)")
        if self.reach_fraction >= 1.0:
            raise MotionIdError(f"exo setting reach_fraction must be below 1, got {self.reach_fraction}")
        if self.reach_soft_fraction >= self.reach_fraction:
            raise MotionIdError(f"exo setting reach_soft_fraction = {self.reach_soft_fraction} must be "
                                f"below reach_fraction = {self.reach_fraction}")
        if self.vertical_path == "lift" and not (self.lift_right and self.lift_left):
            raise MotionIdError("exo setting vertical_path = 'lift' needs lift_right and lift_left "
                                "(B_2..B_N, m) for both legs")
        if self.stale_after < 1.0 / self.rate_hz:
            raise MotionIdError(f"exo setting stale_after = {self.stale_after} s is shorter than one "
                                f"tick (1/rate_hz = {1.0 / self.rate_hz:g} s)")

    @property
    def omega0(self) -> float:
        """``sqrt(g / leg_length)`` [1/s]."""
        return math.sqrt(self.gravity / self.leg_length)

    @property
    def lift_horner(self) -> tuple[tuple[tuple[float, ...], float], ...]:
        """Per leg (right, left), the lift as the step evaluates it: the coefficients
        ``(0, B_2, ..., B_N)`` for Horner's rule in ``s`` and ``B_2 + ... + B_N``
        (:func:`motionid.exo.lift_path.lift`); the C settings hold the same numbers."""
        return tuple(((0.0, *b), sum(b)) for b in (self.lift_right, self.lift_left))

    @property
    def period(self) -> float:
        """Control period ``1 / rate_hz`` [s]."""
        return 1.0 / self.rate_hz

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dictionary (ranges and coefficients as lists)."""
        out = asdict(self)
        for k, v in out.items():
            if isinstance(v, tuple):
                out[k] = list(v)
        return out

    def replace(self, **changes: Any) -> ExoConfig:
        """A copy with some settings changed (validated again)."""
        d = self.to_dict()
        unknown = sorted(set(changes) - set(d))
        if unknown:
            raise MotionIdError(f"unknown exo setting(s) {unknown}")
        d.update(changes)
        return ExoConfig(**d)

    @classmethod
    def from_dict(cls, d: dict[str, Any], where: str = "exo settings") -> ExoConfig:
        """Build from :meth:`to_dict`'s form; unknown keys are an error naming ``where``."""
        if not isinstance(d, dict):
            raise MotionIdError(f"{where}: expected a JSON object, got {type(d).__name__}")
        known = {f.name for f in fields(cls)}
        unknown = sorted(set(d) - known)
        if unknown:
            raise MotionIdError(f"{where}: unknown setting(s) {unknown}")
        return cls(**d)


def _finite(v: Any) -> bool:
    return not isinstance(v, bool) and isinstance(v, int | float) and math.isfinite(v)


def load_config(path: str | Path) -> ExoConfig:
    """Read an :class:`ExoConfig` from a JSON file (``motionid exo personalise`` output)."""
    path = Path(path)
    if not path.is_file():
        raise MotionIdError(f"exo controller file {path} does not exist")
    try:
        d = json.loads(path.read_text())
    except json.JSONDecodeError as exc:
        raise MotionIdError(f"{path}: not JSON ({exc})") from None
    return ExoConfig.from_dict(d, str(path))


def save_config(config: ExoConfig, path: str | Path) -> Path:
    """Write ``config`` as JSON to ``path``."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(config.to_dict(), indent=1))
    return path
