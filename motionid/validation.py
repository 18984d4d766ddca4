"""Synthetic validation of the standing identification (source §5.2.1-5.3.1, SPEC §6).

The known controller is an FPDTD (Goodworth & Peterka 2018 structure): passive stiffness on the
present angles plus a full PD on states delayed by 100 ms (ankle) and 80 ms (hip). Its gains are
those of the demo's FPD with 60 % of each own-joint stiffness made passive and doubled damping,
which keeps the delayed loop stable with the bundled participant's body (participant 5).
"""

from __future__ import annotations

#: True parameters of the validation study [N m/rad, N m s/rad, s, rad].
TRUE_FPDTD: dict[str, float] = {
    "kpass_ankle": 270.0, "kpass_hip": 201.0,
    "kp_ankle_ankle": 180.0, "kp_ankle_hip": 320.0, "kd_ankle_ankle": 110.0, "kd_ankle_hip": 100.0,
    "kp_hip_ankle": -75.0, "kp_hip_hip": 134.0, "kd_hip_ankle": 32.0, "kd_hip_hip": 49.0,
    "delay_ankle": 0.10, "delay_hip": 0.08, "ref_ankle": 0.005, "ref_hip": -0.0046,
}
