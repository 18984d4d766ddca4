"""Parameters of the planar 7-link gait model: loading, validation and scaling to a person.

The reference set is ``motionid/data/models/gait2d_example_constants.yml`` (GitHub
csu-hmc/gait2d, Apache-2.0): Winter's body-segment parameters for a 75 kg, 1.8 m person, heel
and toe contact points, joint ranges for the passive limit torques, and the contact constants.
Its keys are the symbols of :mod:`motionid.plants.derive_gait` (``ma`` trunk mass, ``lb`` right
thigh length, ``hxd`` right heel x, ...) plus ``qmin*``/``qmax*`` (joint ranges, rad, for the
joints b...g) and ``kc`` [N/m^3], ``cc`` [s/m], ``mu`` [-], ``vs`` [m/s]. Muscle entries of that
file are ignored. Optional keys, with the defaults below when absent:

==================  =========  ===============================================================
key                 default    meaning
==================  =========  ===============================================================
contact_smoothing   0.002      sigma of the smooth penetration d = (sqrt(y^2+sigma^2) - y)/2 [m]
contact_exponent    3.0        n in F_y = kc d^n (1 + cc d'); 3 matches kc's unit N/m^3
limit_stiffness     5000.0     k of the passive limit torque -k (pos(q-qmax)^2 - pos(qmin-q)^2)
                               [N m/rad^2] (gait2d's value)
limit_smoothing     0.01       epsilon of the smooth positive part pos(z) [rad]
joint_damping       0.0        linear passive joint damping [N m s/rad] (gait2d uses 1.0)
==================  =========  ===============================================================

Scaling (:meth:`GaitParameters.scaled`) follows Winter's proportional model: masses scale with
body mass, each segment's lengths with its own length ratio, moments of inertia with mass ratio
times length ratio squared. Contact, friction and joint-range constants are not scaled.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from importlib import resources
from pathlib import Path
from types import MappingProxyType
from typing import Any

import numpy as np

from motionid.errors import MotionIdError
from motionid.plants.derive_gait import PARAMETER_SYMBOLS

REFERENCE_MASS = 75.0  # kg, of the bundled constants
REFERENCE_HEIGHT = 1.8  # m

_SEGMENT_NAMES = {"a": "trunk", "b": "right thigh", "c": "right shank", "d": "right foot",
                  "e": "left thigh", "f": "left shank", "g": "left foot"}
JOINTS = {"b": "right_hip", "c": "right_knee", "d": "right_ankle",
          "e": "left_hip", "f": "left_knee", "g": "left_ankle"}

LIMIT_SYMBOLS: tuple[str, ...] = tuple(f"q{m}{s}" for s in JOINTS for m in ("min", "max"))
CONTACT_SYMBOLS: tuple[str, ...] = ("kc", "cc", "mu", "vs")
OPTIONAL_DEFAULTS: dict[str, float] = {
    "contact_smoothing": 0.002,
    "contact_exponent": 3.0,
    "limit_stiffness": 5000.0,
    "limit_smoothing": 0.01,
    "joint_damping": 0.0,
}
REQUIRED: tuple[str, ...] = PARAMETER_SYMBOLS + LIMIT_SYMBOLS + CONTACT_SYMBOLS
ALL_KEYS: tuple[str, ...] = REQUIRED + tuple(OPTIONAL_DEFAULTS)

_MUSCLE_MARKERS = ("F_M_max_", "l_M_opt_", "l_T_slack_", "_origin_", "_insert_", "_middle_")


def describe(key: str) -> str:
    """Human-readable meaning and unit of a parameter key (used in error messages)."""
    if key in OPTIONAL_DEFAULTS or key in ("g",):
        return {"g": "gravity [m/s^2]"}.get(key, key.replace("_", " "))
    if key in CONTACT_SYMBOLS:
        return {"kc": "contact stiffness [N/m^3]", "cc": "contact damping [s/m]",
                "mu": "friction coefficient [-]", "vs": "friction velocity constant [m/s]"}[key]
    if key.startswith("qmin") or key.startswith("qmax"):
        return f"{'lower' if key[1:4] == 'min' else 'upper'} range of {JOINTS[key[4]]} [rad]"
    label = key[-1]
    seg = _SEGMENT_NAMES.get(label, "?")
    kind = {"m": "mass [kg]", "i": "moment of inertia [kg m^2]", "x": "centre-of-mass x [m]",
            "y": "centre-of-mass y [m]", "l": "length [m]", "hx": "heel x [m]",
            "tx": "toe x [m]", "fy": "heel/toe y [m]"}[key[:-1]]
    return f"{seg} {kind}"


def _number(key: str, value: Any, where: str) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float | np.floating | np.integer):
        raise MotionIdError(f"{where}gait parameter {key} ({describe(key)}) must be a number, "
                            f"got {value!r}")
    v = float(value)
    if not math.isfinite(v):
        raise MotionIdError(f"{where}gait parameter {key} ({describe(key)}) must be finite, got {v}")
    return v


class GaitParameters(Mapping):
    """Validated, immutable parameter set of the gait model (a read-only mapping key -> float).

    Parameters
    ----------
    values : mapping
        All keys of :data:`REQUIRED`; optional keys of :data:`OPTIONAL_DEFAULTS`. Unknown keys
        are rejected.
    where : str, optional
        Prefix for error messages (e.g. the file name).

    Raises
    ------
    MotionIdError
        A key is missing or unknown, or a value is not a finite number, is negative where it
        must be positive, or the geometry is impossible; the message names key and value.
    """

    __slots__ = ("_values",)

    def __init__(self, values: Mapping[str, Any], where: str = "") -> None:
        if not isinstance(values, Mapping):
            raise MotionIdError(f"{where}gait parameters must be a mapping, got "
                                f"{type(values).__name__}")
        missing = [k for k in REQUIRED if k not in values]
        if missing:
            k = missing[0]
            raise MotionIdError(f"{where}gait parameter {k} ({describe(k)}) is missing"
                                + (f" (also missing: {', '.join(missing[1:])})" if missing[1:] else ""))
        unknown = sorted(k for k in values if k not in ALL_KEYS)
        if unknown:
            raise MotionIdError(f"{where}unknown gait parameter(s) {', '.join(map(repr, unknown))}")
        full = {k: _number(k, values[k], where) for k in REQUIRED}
        for k, default in OPTIONAL_DEFAULTS.items():
            full[k] = _number(k, values.get(k, default), where)
        _validate(full, where)
        object.__setattr__(self, "_values", MappingProxyType(full))

    def __setattr__(self, name: str, value: Any) -> None:
        raise AttributeError("GaitParameters is immutable; use replace() or scaled()")

    def __reduce__(self):
        return (GaitParameters, (dict(self._values),))

    # ---- mapping protocol ------------------------------------------------------------------
    def __getitem__(self, key: str) -> float:
        return self._values[key]

    def __iter__(self):
        return iter(self._values)

    def __len__(self) -> int:
        return len(self._values)

    def __repr__(self) -> str:
        return (f"GaitParameters(total_mass={self.total_mass:.3f} kg, "
                f"thigh={self['lb']:.4f} m, shank={self['lc']:.4f} m)")

    def __eq__(self, other: object) -> bool:
        return isinstance(other, GaitParameters) and dict(self._values) == dict(other._values)

    __hash__ = None  # type: ignore[assignment]

    # ---- derived quantities ----------------------------------------------------------------
    @property
    def total_mass(self) -> float:
        """Sum of the seven segment masses [kg]."""
        return sum(self[f"m{s}"] for s in "abcdefg")

    @property
    def leg_length(self) -> float:
        """Right hip-to-sole height with straight joints: thigh + shank + ankle height [m]."""
        return self["lb"] + self["lc"] - self["fyd"]

    def symbol_values(self) -> np.ndarray:
        """Values in the order of :data:`~motionid.plants.derive_gait.PARAMETER_SYMBOLS`."""
        return np.array([self[k] for k in PARAMETER_SYMBOLS], dtype=float)

    def to_dict(self) -> dict[str, float]:
        """Plain dictionary (JSON-ready), all keys."""
        return dict(self._values)

    def replace(self, **changes: float) -> GaitParameters:
        """A copy with some values changed (validated again)."""
        unknown = sorted(set(changes) - set(ALL_KEYS))
        if unknown:
            raise MotionIdError(f"unknown gait parameter(s) {', '.join(map(repr, unknown))}")
        return GaitParameters({**self._values, **changes})

    # ---- constructors ----------------------------------------------------------------------
    @classmethod
    def from_yaml(cls, path: str | Path) -> GaitParameters:
        """Read a gait2d-style constants file; muscle entries are ignored.

        Parameters
        ----------
        path : str or Path
            YAML mapping of parameter keys to numbers (SI units).
        """
        path = Path(path)
        if not path.is_file():
            raise MotionIdError(f"gait parameter file {path} does not exist")
        return cls._from_text(path.read_text(errors="replace"), f"{path}: ")

    @classmethod
    def default(cls) -> GaitParameters:
        """The bundled reference set (Winter, 75 kg, 1.8 m)."""
        text = resources.files("motionid").joinpath(
            "data/models/gait2d_example_constants.yml").read_text()
        return cls._from_text(text, "gait2d_example_constants.yml: ")

    @classmethod
    def _from_text(cls, text: str, where: str) -> GaitParameters:
        import yaml

        try:
            data = yaml.safe_load(text)
        except yaml.YAMLError as exc:
            raise MotionIdError(f"{where}cannot parse YAML: {exc}") from None
        if not isinstance(data, dict):
            raise MotionIdError(f"{where}expected a mapping of gait parameters")
        data = {str(k): v for k, v in data.items()
                if not any(m in str(k) for m in _MUSCLE_MARKERS)}
        return cls(data, where)

    @classmethod
    def from_winter(cls, mass: float, height: float) -> GaitParameters:
        """Winter's proportions for a person of ``mass`` [kg] and ``height`` [m]."""
        return cls.default().scaled(mass=mass, height=height)

    def scaled(self, mass: float, height: float, *, trunk: float | None = None,
               thigh: float | None = None, shank: float | None = None,
               foot: float | None = None, leg_length: float | None = None,
               reference_height: float = REFERENCE_HEIGHT) -> GaitParameters:
        """Scale this set, taken as a person of its own total mass and ``reference_height``.

        Parameters
        ----------
        mass : float
            Body mass [kg], 20 to 250.
        height : float
            Body height [m], 1.0 to 2.5; scales every segment not given explicitly.
        trunk, thigh, shank, foot : float, optional
            Measured segment lengths [m]: trunk = hip to shoulder, thigh = hip to knee,
            shank = knee to ankle, foot = heel to toe. Both sides get the same values.
        leg_length : float, optional
            Hip-to-floor height with straight leg [m]. With ``thigh`` and ``shank`` it must
            equal ``thigh + shank + ankle height`` within 2 cm (the leg must close); alone it
            sets thigh and shank in the reference proportions.
        reference_height : float, optional
            Body height [m] of the person this set describes (1.8 for the bundled set).

        Returns
        -------
        GaitParameters
        """
        if not (isinstance(mass, int | float | np.floating) and 20.0 <= mass <= 250.0):
            raise MotionIdError(f"mass must be in kilograms, between 20 and 250; got {mass!r}")
        if not (isinstance(height, int | float | np.floating) and 1.0 <= height <= 2.5):
            raise MotionIdError(f"height must be in metres, between 1.0 and 2.5; got {height!r}")
        h = height / float(reference_height)
        ref_trunk = self["ya"] / 0.626  # Winter's HAT centre of mass at 0.626 of its length
        ref_foot = self["txd"] - self["hxd"]
        given = {"trunk": trunk, "thigh": thigh, "shank": shank, "foot": foot,
                 "leg_length": leg_length}
        for name, v in given.items():
            if v is not None and not (isinstance(v, int | float | np.floating) and 0.0 < v < 3.0
                                      and math.isfinite(v)):
                raise MotionIdError(f"segment length {name} must be a positive length in metres "
                                    f"(below 3 m); got {v!r}")
        ratio = {"a": (trunk / ref_trunk) if trunk else h,
                 "d": (foot / ref_foot) if foot else h}
        r_thigh = thigh / self["lb"] if thigh else None
        r_shank = shank / self["lc"] if shank else None
        if leg_length is not None:
            ankle_height = -self["fyd"] * ratio["d"]
            if thigh and shank:
                closed = thigh + shank + ankle_height
                if abs(closed - leg_length) > 0.02:
                    raise MotionIdError(
                        f"segment lengths do not close the leg: thigh {thigh} m + shank {shank} m "
                        f"+ ankle height {ankle_height:.4f} m = {closed:.4f} m, but leg_length = "
                        f"{leg_length} m (tolerance 0.02 m)")
            else:
                rest = leg_length - ankle_height - (thigh or 0.0) - (shank or 0.0)
                free = (0.0 if thigh else self["lb"]) + (0.0 if shank else self["lc"])
                if rest <= 0.0:
                    raise MotionIdError(
                        f"segment lengths do not close the leg: leg_length = {leg_length} m is not "
                        f"longer than the given segments and ankle height {ankle_height:.4f} m")
                r_free = rest / free
                r_thigh = r_thigh or r_free
                r_shank = r_shank or r_free
        ratio["b"] = ratio["e"] = r_thigh or h
        ratio["c"] = ratio["f"] = r_shank or h
        ratio["g"] = ratio["d"]
        k = mass / self.total_mass
        out = dict(self._values)
        for s, r in ratio.items():
            out[f"m{s}"] = self[f"m{s}"] * k
            out[f"i{s}"] = self[f"i{s}"] * k * r**2
            for key in (f"x{s}", f"y{s}", f"l{s}", f"hx{s}", f"tx{s}", f"fy{s}"):
                if key in out:
                    out[key] = self[key] * r
        return GaitParameters(out)


def _validate(v: dict[str, float], where: str) -> None:
    def bad(key: str, rule: str) -> MotionIdError:
        return MotionIdError(f"{where}gait parameter {key} ({describe(key)}) {rule}, got {v[key]}")

    for s in "abcdefg":
        for key in (f"m{s}", f"i{s}"):
            if v[key] <= 0:
                raise bad(key, "must be positive")
    for s in "bcef":
        if v[f"l{s}"] <= 0:
            raise bad(f"l{s}", "must be positive")
        if v[f"l{s}"] > 3.0:
            raise bad(f"l{s}", "must be in metres (below 3 m)")
        # centre of mass between the proximal (y = 0) and distal (y = -l) joint
        if not (-v[f"l{s}"] <= v[f"y{s}"] <= 0.0):
            raise MotionIdError(
                f"{where}gait parameter y{s} ({describe('y' + s)}) = {v['y' + s]} must lie between "
                f"-l{s} = {-v['l' + s]} and 0 (the centre of mass is on the segment)")
    if v["ya"] <= 0:
        raise bad("ya", "must be positive (the trunk's centre of mass is above the hip)")
    for s in "dg":
        if v[f"fy{s}"] >= 0:
            raise bad(f"fy{s}", "must be negative (the sole is below the ankle)")
        if v[f"hx{s}"] >= v[f"tx{s}"]:
            raise MotionIdError(f"{where}gait parameter hx{s} (heel x) = {v['hx' + s]} must be "
                                f"behind tx{s} (toe x) = {v['tx' + s]}")
    if v["ma"] + sum(v[f"m{s}"] for s in "bcdefg") > 300.0:
        raise MotionIdError(f"{where}segment masses must be in kilograms; their sum is "
                            f"{sum(v[f'm{s}'] for s in 'abcdefg')}")
    for s in JOINTS:
        if v[f"qmin{s}"] >= v[f"qmax{s}"]:
            raise MotionIdError(f"{where}gait parameter qmin{s} = {v['qmin' + s]} must be below "
                                f"qmax{s} = {v['qmax' + s]} ({JOINTS[s]} range [rad])")
    for key in ("g", "kc", "vs", "contact_smoothing", "limit_smoothing"):
        if v[key] <= 0:
            raise bad(key, "must be positive")
    for key in ("cc", "mu", "limit_stiffness", "joint_damping"):
        if v[key] < 0:
            raise bad(key, "must not be negative")
    if v["contact_exponent"] <= 1.0:
        raise bad("contact_exponent", "must be greater than 1")
