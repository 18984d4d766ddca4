"""The swing leg's inertia: the wearer's thigh and shank plus the exoskeleton's parts and motors.

:class:`LegInertia` is the two-link leg of the swing-leg simulation
(:mod:`motionid.exo.swing_sim`) and of the controller's feedforward
(:attr:`motionid.exo.config.ExoConfig.swing_leg_model`, :meth:`LegInertia.model`).
"""

from __future__ import annotations

from dataclasses import dataclass

from motionid.plants.gait_parameters import GaitParameters


@dataclass(frozen=True)
class LegInertia:
    """Two-link swing leg: masses [kg], hip/knee to centre-of-mass distances [m], inertias about
    the centres of mass [kg m^2], thigh length [m]; ``j_hip``, ``j_knee``: the motors' inertia
    reflected through their transmissions onto the joint angles [kg m^2]."""

    m1: float
    c1: float
    i1: float
    m2: float
    c2: float
    i2: float
    l1: float
    j_hip: float = 0.0
    j_knee: float = 0.0

    @classmethod
    def from_parameters(cls, p: GaitParameters, thigh: float, shank: float,
                        device: DeviceInertia | None = None) -> LegInertia:
        """Right thigh; right shank with the foot as a point mass (plus its inertia) at the
        ankle; the controller's segment lengths; the device's segments and motors added."""
        d = device or DeviceInertia()
        parts1 = [(p["mb"], -p["yb"], p["ib"]), (d.thigh_mass, d.thigh_com, 0.0)]
        parts2 = [(p["mc"], -p["yc"], p["ic"]), (p["md"], shank, p["id"]),
                  (d.shank_mass, d.shank_com, 0.0)]
        m1, c1, i1 = _combine(parts1)
        m2, c2, i2 = _combine(parts2)
        return cls(m1, c1, i1, m2, c2, i2, thigh, d.motor_hip, d.motor_knee)

    def model(self) -> tuple[float, ...]:
        """The 8 numbers of :attr:`motionid.exo.config.ExoConfig.swing_leg_model`."""
        return (self.m1, self.c1, self.i1, self.m2, self.c2, self.i2, self.j_hip, self.j_knee)


@dataclass(frozen=True)
class DeviceInertia:
    """The exoskeleton's own swing-leg parts (assumed values of an Indego-like device, not
    measured): thigh and shank shells [kg] with their centres of mass from the hip and knee
    [m] (as point masses), and each motor's rotor inertia times the transmission ratio squared
    [kg m^2] (defaults 2.0 kg at 0.2 m, 1.0 kg at 0.15 m, 0.15 kg m^2 at hip and knee)."""

    thigh_mass: float = 2.0
    thigh_com: float = 0.2
    shank_mass: float = 1.0
    shank_com: float = 0.15
    motor_hip: float = 0.15
    motor_knee: float = 0.15


def _combine(parts: list[tuple[float, float, float]]) -> tuple[float, float, float]:
    """Mass, centre-of-mass distance and inertia about it of point/rigid parts on one axis."""
    m = sum(p[0] for p in parts)
    c = sum(p[0] * p[1] for p in parts) / m
    i = sum(p[2] + p[0] * (p[1] - c) ** 2 for p in parts)
    return m, c, i
