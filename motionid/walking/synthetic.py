"""Synthetic perturbed treadmill walking produced by the gait model under a known controller.

The walking is the solution of a tracking trajectory optimization of the closed loop (the same
transcription as the identification, :mod:`motionid.walking.transcription`): unknowns are the
states, the open-loop torques and the IK references per node; the foot-placement law, the swing
path, the IK and the swing hip/knee PD are imposed as constraints with the *true* parameters
fixed; the objective tracks a time-scaled repetition of Winter's average cycle
(:mod:`motionid.walking.reference`) plus an effort term. Stance/swing timing is Winter's
(toe off at 62 % of the cycle), scaled to the speed. The belt-speed perturbation is a random
sequence of speed changes. What comes out satisfies the collocation equations of the
identification model with the true parameters exactly (to IPOPT's tolerance), so it is the
ground truth for testing the identification; Gaussian sensor noise is added to the angles.
"""

from __future__ import annotations

import time as _time
from typing import Any

import numpy as np

from motionid.core.monitors import split_settings
from motionid.errors import MotionIdError
from motionid.plants.gait import NQ, GaitPlant
from motionid.walking import reference
from motionid.walking.initial import initial_states
from motionid.walking.problem import WalkingProblem
from motionid.walking.reference import foot_placement_controller
from motionid.walking.schedule import schedule_nodes, swings_from_stance
from motionid.walking.transcription import DEFAULT_SMOOTHNESS, transcribe_walking
from motionid.walking_recording import ANGLE_NAMES, WalkingRecording

#: The stated true controller of the synthetic recordings (SI units).
TRUE_PARAMETERS = {"p1_position": 0.9, "p2_velocity": 1.1, "kp_hip": 800.0, "kd_hip": 60.0,
                   "kp_knee": 500.0, "kd_knee": 30.0}
NODE_SPACING = 0.02  # [s]
#: Weight of the pelvis tracking [1/m^2] that holds the synthetic walker on the belt at the
#: height of the reference gait (x = 0, lowest foot point 1.5 cm into the belt).
PELVIS_WEIGHT = 10.0


def belt_perturbation(time: np.ndarray, speed: float, seed: int = 0, amplitude: float = 0.15,
                      hold: float = 0.6, ramp: float = 0.25, settle: float = 1.0) -> np.ndarray:
    """Belt velocity [m/s] (negative: walking towards +x) with random speed changes.

    Every ``hold`` seconds after ``settle`` the belt speed moves to a new value drawn uniformly
    from ``speed (1 +- amplitude)``, with a raised-cosine ramp of ``ramp`` seconds.
    """
    t = np.asarray(time, dtype=float)
    rng = np.random.default_rng(seed)
    v = np.full(t.size, float(speed))
    level = float(speed)
    t_change = t[0] + settle
    while t_change < t[-1]:
        new = speed * (1.0 + amplitude * rng.uniform(-1.0, 1.0))
        s = np.clip((t - t_change) / ramp, 0.0, 1.0)
        blend = 0.5 - 0.5 * np.cos(np.pi * s)
        after = t >= t_change
        v[after] = (level + (new - level) * blend)[after]
        level = new
        t_change += hold
    return -v


def generate_walking(speed: float = 1.2, duration: float = 10.0, seed: int = 0,
                     noise_deg: float = 0.5, parameters: dict[str, float] | None = None,
                     effort: float = 1e-3, amplitude: float = 0.15,
                     solver_options: dict[str, Any] | None = None, plant: GaitPlant | None = None,
                     smoothness: float = DEFAULT_SMOOTHNESS, pelvis_weight: float = PELVIS_WEIGHT
                     ) -> tuple[WalkingRecording, dict[str, Any]]:
    """Synthetic perturbed walking by the model under a known foot-placement controller.

    Parameters
    ----------
    speed : float
        Mean belt speed [m/s].
    duration : float
        Length [s].
    seed : int
        Seed of the belt perturbation and the sensor noise.
    noise_deg : float
        Standard deviation of the Gaussian angle noise [deg].
    parameters : dict, optional
        True controller (default :data:`TRUE_PARAMETERS`).
    effort : float
        Weight of the open-loop torque term of the tracking optimization.
    smoothness : float
        Weight of the squared accelerations (:class:`WalkingProblem`).
    pelvis_weight : float
        Weight of the pelvis tracking (:data:`PELVIS_WEIGHT`).
    amplitude : float
        Relative amplitude of the belt-speed changes.
    solver_options : dict, optional
        :class:`~motionid.core.solver.SolverOptions` fields, ``progress_every`` or raw IPOPT
        options (over ``tol`` 1e-7, ``acceptable_tol`` 1e-5, ``max_iter`` 3000).
    plant : GaitPlant, optional

    Returns
    -------
    recording : WalkingRecording
        Sampled at the nodes (50 Hz), noisy angles, belt velocity, stance timeline, vertical GRF.
    info : dict
        ``true`` parameters, IPOPT ``status``, ``iterations``, ``seconds``, the noise-free
        ``states`` (N x 18) and ``torques`` (N x 6), RMS deviation from Winter [deg].
    """
    if not np.isfinite(duration) or duration < 1.5:
        raise MotionIdError(f"synthetic walking duration must be at least 1.5 s, got {duration!r}")
    plant = plant or GaitPlant()
    true = dict(TRUE_PARAMETERS if parameters is None else parameters)
    ctrl, y_target = foot_placement_controller(plant)
    p = np.array([true[n] for n in ctrl.parameter_names], dtype=float)
    t = np.round(np.arange(0.0, duration + 1e-9, NODE_SPACING), 10)
    offset = 0.1
    target = reference.reference_angles(t, speed, offset)
    stance = reference.stance_timeline(t, speed, offset)
    sch = schedule_nodes(t, swings_from_stance(t, stance))
    belt = belt_perturbation(t, speed, seed, amplitude)
    x0 = initial_states(plant, t, target)
    pb = WalkingProblem(plant, ctrl, y_target, sch, belt, target, p, p, effort=effort,
                        smoothness=smoothness, pelvis_target=x0[:, 0:2],
                        pelvis_weight=pelvis_weight)
    so, monitors = split_settings(solver_options, defaults={"tol": 1e-7, "acceptable_tol": 1e-5,
                                                            "max_iter": 3000})
    tw = transcribe_walking(pb, so, fixed_parameters=True,
                            label="synthetic walking").monitored(monitors)
    t0 = _time.perf_counter()
    sol = tw.solve(p, seed=seed, states=tw.nodes(x0))
    seconds = _time.perf_counter() - t0
    if not sol.success:
        raise MotionIdError(f"synthetic walking at {speed} m/s, {duration} s: the tracking "
                            f"optimization did not converge (IPOPT: {sol.status})")
    states, torques = sol.states[0], sol.extras["torques"]
    rng = np.random.default_rng([seed, 1])
    angles = states[:, 2:NQ] + np.radians(noise_deg) * rng.standard_normal((t.size, NQ - 2))
    grf = {"right": [], "left": []}
    for k in range(t.size):
        g = plant.ground_reaction_forces(states[k], belt[k])
        for leg in grf:
            grf[leg].append(g[leg]["fy"])
    rec = WalkingRecording(
        t, dict(zip(ANGLE_NAMES, angles.T, strict=True)), belt, stance,
        {k: np.asarray(v) for k, v in grf.items()},
        {"source": f"synthetic walking {speed} m/s seed {seed}", "true": true,
         "noise_deg": noise_deg})
    info = {"true": true, "status": sol.status, "iterations": sol.iterations,
            "seconds": seconds, "build_seconds": tw.build_seconds, "nodes": int(t.size),
            "states": states, "torques": torques, "references": sol.extras["references"],
            "rms_from_winter_deg": float(np.degrees(np.sqrt(np.mean((states[:, 2:NQ] - target) ** 2)))),
            "speed": speed, "duration": duration, "seed": seed, "noise_deg": noise_deg}
    return rec, info
