"""Index layout of the controller's sensor and command vectors (shared by Python and C).

Sensors (one flat vector per 200 Hz tick, SI units, flexion positive):
``time`` [s], ``trunk`` angle (counter-clockwise, x forward, y up, i.e. backward lean
positive; 0 without a trunk sensor) [rad] and its rate [rad/s], then per leg (right, left)
``hip`` flexion [rad], its rate [rad/s], ``knee`` flexion [rad], its rate [rad/s] and the
vertical ground reaction force ``grf`` [N].

Commands (per leg, right block first): hip and knee torque [N m] (flexion positive), phase
(1 stance, 0 swing), active (1 when the swing leg is driven), fault bits
(:mod:`motionid.exo.safety`), hip and knee reference [rad], landing target x and y of the
swing ankle relative to the stance ankle [m], Newton iterations of the inverse kinematics.
"""

from __future__ import annotations

LEGS = ("right", "left")

SENSOR_NAMES = ("time", "trunk", "trunk_rate",
                "right_hip", "right_hip_rate", "right_knee", "right_knee_rate", "right_grf",
                "left_hip", "left_hip_rate", "left_knee", "left_knee_rate", "left_grf")
N_SENSORS = len(SENSOR_NAMES)
S_TIME, S_TRUNK, S_TRUNK_RATE = 0, 1, 2
#: Offset of each leg's block in the sensor vector; inside it: hip, hip rate, knee, knee rate, grf.
S_LEG = (3, 8)
S_HIP, S_HIP_RATE, S_KNEE, S_KNEE_RATE, S_GRF = 0, 1, 2, 3, 4

COMMAND_FIELDS = ("hip_torque", "knee_torque", "phase", "active", "fault", "hip_ref", "knee_ref",
                  "target_x", "target_y", "ik_iterations")
C_LEG = (0, len(COMMAND_FIELDS))
N_COMMANDS = 2 * len(COMMAND_FIELDS)
(C_HIP_TORQUE, C_KNEE_TORQUE, C_PHASE, C_ACTIVE, C_FAULT, C_HIP_REF, C_KNEE_REF, C_TARGET_X,
 C_TARGET_Y, C_IK_ITER) = range(len(COMMAND_FIELDS))
COMMAND_NAMES = tuple(f"{leg}_{f}" for leg in LEGS for f in COMMAND_FIELDS)
