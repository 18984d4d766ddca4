"""Planar forward kinematics of one leg (hip and knee flexion positive), pure floats.

The absolute thigh angle is ``phi = trunk + hip`` (counter-clockwise from straight down, x
forward, y up); the shank's is ``phi - knee``. The ankle relative to the hip is

    x = l_t sin(phi) + l_s sin(phi - knee),    y = -l_t cos(phi) - l_s cos(phi - knee),

the source's eq. 7.3 with the knee angle in flexion. The pelvis (hip joint) relative to the
stance ankle is minus the stance ankle relative to the hip.
"""

from __future__ import annotations

import math


def ankle_from_hip(trunk: float, hip: float, knee: float, thigh: float, shank: float
                   ) -> tuple[float, float]:
    """Ankle position relative to the hip joint ``(x, y)`` [m]; angles [rad], lengths [m]."""
    phi = trunk + hip
    a = phi - knee
    return (thigh * math.sin(phi) + shank * math.sin(a),
            -thigh * math.cos(phi) - shank * math.cos(a))


def ankle_velocity(trunk: float, hip: float, knee: float, trunk_rate: float, hip_rate: float,
                   knee_rate: float, thigh: float, shank: float) -> tuple[float, float]:
    """Ankle velocity relative to the hip joint ``(vx, vy)`` [m/s]; rates [rad/s]."""
    phi = trunk + hip
    a = phi - knee
    wt = trunk_rate + hip_rate          # thigh angular velocity
    ws = wt - knee_rate                 # shank angular velocity
    return (thigh * math.cos(phi) * wt + shank * math.cos(a) * ws,
            thigh * math.sin(phi) * wt + shank * math.sin(a) * ws)


def pelvis_state(trunk: float, hip: float, knee: float, trunk_rate: float, hip_rate: float,
                 knee_rate: float, thigh: float, shank: float) -> tuple[float, float, float, float]:
    """Hip joint relative to the stance ankle ``(x_p, y_p, x_p', y_p')`` [m, m/s] from the stance
    leg's angles and rates (the foot flat on the ground, the shank pivoting at the ankle)."""
    x, y = ankle_from_hip(trunk, hip, knee, thigh, shank)
    vx, vy = ankle_velocity(trunk, hip, knee, trunk_rate, hip_rate, knee_rate, thigh, shank)
    return -x, -y, -vx, -vy
