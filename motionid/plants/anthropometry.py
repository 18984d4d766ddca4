"""Body-segment parameters of the two-link standing model.

Segment masses, centre-of-mass positions and radii of gyration come from Winter's table
(D. A. Winter, *Biomechanics and Motor Control of Human Movement*, 4th ed., Table 4.1, Dempster's
data), bundled as ``motionid/data/BSP_DempsterWinter.txt`` (from GitHub BMClab/BMC, CC-BY-4.0).
Segment lengths as fractions of body height are Winter's Fig. 4.1: lateral malleolus 0.039 H,
greater trochanter 0.530 H, glenohumeral joint 0.818 H.

The standing model lumps both legs (``Total leg``, GTR-MMAL, x2) into the lower link and the
head-arms-trunk (``HAT``, GTR-SJC) into the upper link.
"""

from __future__ import annotations

import json
import math
from dataclasses import asdict, dataclass, fields
from functools import lru_cache
from importlib import resources
from pathlib import Path

import numpy as np

from motionid.errors import MotionIdError

#: Heights of landmarks as fractions of body height (Winter, Fig. 4.1).
ANKLE_HEIGHT = 0.039
HIP_HEIGHT = 0.530
SHOULDER_HEIGHT = 0.818


@dataclass(frozen=True)
class SegmentParameters:
    """Parameters of the two-link standing model, SI units.

    Attributes
    ----------
    l_leg : float
        Leg length, ankle to hip [m].
    d_leg : float
        Leg centre of mass measured from the ankle [m].
    d_trunk : float
        Trunk (HAT) centre of mass measured from the hip [m].
    m_leg, m_trunk : float
        Masses of both legs together and of head-arms-trunk [kg].
    i_leg, i_trunk : float
        Central moments of inertia about the sagittal axis [kg m^2].
    """

    l_leg: float
    d_leg: float
    d_trunk: float
    m_leg: float
    m_trunk: float
    i_leg: float
    i_trunk: float

    def __post_init__(self) -> None:
        for f in fields(self):
            v = getattr(self, f.name)
            if isinstance(v, bool) or not isinstance(v, int | float | np.floating) \
                    or not math.isfinite(v) or v <= 0:
                raise MotionIdError(
                    f"segment parameter {f.name} must be a positive finite number, got {v!r}"
                )
        if self.l_leg > 3.0 or self.d_trunk > 3.0:
            raise MotionIdError(
                f"segment lengths must be in metres: l_leg = {self.l_leg}, d_trunk = {self.d_trunk}"
            )
        if self.m_leg + self.m_trunk > 300.0:
            raise MotionIdError(
                f"segment masses must be in kilograms: m_leg = {self.m_leg}, "
                f"m_trunk = {self.m_trunk}"
            )
        if self.d_leg >= self.l_leg:
            raise MotionIdError(
                f"segment parameter d_leg = {self.d_leg} m must be smaller than "
                f"l_leg = {self.l_leg} m (the leg's centre of mass lies between ankle and hip)"
            )

    @property
    def total_mass(self) -> float:
        """Total body mass of the model [kg]."""
        return self.m_leg + self.m_trunk

    def as_array(self) -> np.ndarray:
        """The seven numbers in the order of ``Para_Winter_*.txt``."""
        return np.array([getattr(self, f.name) for f in fields(self)], dtype=float)

    def to_dict(self) -> dict[str, float]:
        """Plain dictionary (JSON-ready)."""
        return asdict(self)

    @classmethod
    def names(cls) -> tuple[str, ...]:
        """Field names in file order."""
        return tuple(f.name for f in fields(cls))

    @classmethod
    def from_winter(cls, height: float, mass: float) -> SegmentParameters:
        """Scale Winter's table to a person.

        Parameters
        ----------
        height : float
            Body height [m], 1.0 to 2.5.
        mass : float
            Body mass [kg], 20 to 250.
        """
        if not (isinstance(height, int | float | np.floating) and 1.0 <= height <= 2.5):
            raise MotionIdError(f"height must be in metres, between 1.0 and 2.5; got {height!r}")
        if not (isinstance(mass, int | float | np.floating) and 20.0 <= mass <= 250.0):
            raise MotionIdError(f"mass must be in kilograms, between 20 and 250; got {mass!r}")
        table = winter_segment_table()
        leg, hat = table["Total leg"], table["HAT"]
        l_leg = (HIP_HEIGHT - ANKLE_HEIGHT) * height
        l_hat = (SHOULDER_HEIGHT - HIP_HEIGHT) * height
        m_leg = 2.0 * leg["mass"] * mass
        m_trunk = hat["mass"] * mass
        return cls(
            l_leg=l_leg,
            d_leg=(1.0 - leg["cm_prox"]) * l_leg,  # table measures from the hip (proximal)
            d_trunk=hat["cm_prox"] * l_hat,
            m_leg=m_leg,
            m_trunk=m_trunk,
            i_leg=m_leg * (leg["rg_cm"] * l_leg) ** 2,
            i_trunk=m_trunk * (hat["rg_cm"] * l_hat) ** 2,
        )

    @classmethod
    def from_file(cls, path: str | Path) -> SegmentParameters:
        """Read a one-row file of 7 numbers (``Para_Winter_*.txt``) or a YAML/JSON mapping.

        The mapping has the keys ``l_leg, d_leg, d_trunk, m_leg, m_trunk, i_leg, i_trunk``.
        """
        path = Path(path)
        if not path.is_file():
            raise MotionIdError(f"segment file {path} does not exist")
        text = path.read_text(errors="replace")
        if path.suffix.lower() in {".yml", ".yaml", ".json"}:
            try:
                if path.suffix.lower() == ".json":
                    data = json.loads(text)
                else:
                    import yaml

                    data = yaml.safe_load(text)
            except Exception as exc:  # noqa: BLE001 - any parse failure is the user's file
                raise MotionIdError(f"segment file {path}: cannot parse: {exc}") from None
            if not isinstance(data, dict):
                raise MotionIdError(f"segment file {path}: expected a mapping of {cls.names()}")
            missing = [n for n in cls.names() if n not in data]
            extra = [k for k in data if k not in cls.names()]
            if missing or extra:
                raise MotionIdError(
                    f"segment file {path}: missing keys {missing}, unknown keys {extra}"
                )
            values = {}
            for n in cls.names():
                v = data[n]
                if isinstance(v, bool) or not isinstance(v, int | float):
                    raise MotionIdError(f"segment file {path}: {n} = {v!r} is not a number")
                values[n] = float(v)
            try:
                return cls(**values)
            except MotionIdError as exc:
                raise MotionIdError(f"segment file {path}: {exc}") from None
        tokens = text.split()
        if len(tokens) != 7:
            raise MotionIdError(
                f"segment file {path}: expected one row of 7 numbers "
                f"({', '.join(cls.names())}), found {len(tokens)} values"
            )
        try:
            values = [float(t) for t in tokens]
        except ValueError:
            bad = next(t for t in tokens if not _is_float(t))
            raise MotionIdError(f"segment file {path}: {bad!r} is not a number") from None
        try:
            return cls(*values)
        except MotionIdError as exc:
            raise MotionIdError(f"segment file {path}: {exc}") from None


def _is_float(token: str) -> bool:
    try:
        float(token)
    except ValueError:
        return False
    return True


@lru_cache(maxsize=1)
def winter_segment_table() -> dict[str, dict[str, float]]:
    """Winter's segment table: per segment ``mass`` (fraction of body mass), ``cm_prox``
    (centre of mass from the proximal end, fraction of length) and ``rg_cm`` (radius of
    gyration about the centre of mass, fraction of length)."""
    text = resources.files("motionid").joinpath("data/BSP_DempsterWinter.txt").read_text()
    rows = [line.split("\t") for line in text.strip().splitlines()[1:]]
    return {
        r[0]: {"mass": float(r[2]), "cm_prox": float(r[3]), "rg_cm": float(r[5])} for r in rows
    }
