"""Synthetic validation of the standing identification (source §5.2.1-5.3.1, SPEC §6).

The known controller is an FPDTD (Goodworth & Peterka 2018 structure): passive stiffness on the
present angles plus a full PD on states delayed by 100 ms (ankle) and 80 ms (hip). The gains were
picked among random stable candidates for the bundled participant's body (participant 5) as the
one with the most damped rightmost eigenvalue at upright (-0.57 /s with the delays).
"""

from __future__ import annotations

#: True parameters of the validation study [N m/rad, N m s/rad, s, rad].
TRUE_FPDTD: dict[str, float] = {
    "kpass_ankle": 380.0, "kpass_hip": 75.0,
    "kp_ankle_ankle": 700.0, "kp_ankle_hip": 145.0, "kd_ankle_ankle": 120.0, "kd_ankle_hip": 55.0,
    "kp_hip_ankle": -30.0, "kp_hip_hip": 170.0, "kd_hip_ankle": 28.0, "kd_hip_hip": 40.0,
    "delay_ankle": 0.10, "delay_hip": 0.08, "ref_ankle": 0.005, "ref_hip": -0.004,
}
