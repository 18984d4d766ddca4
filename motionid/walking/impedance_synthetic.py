"""Synthetic perturbed walking with joint-impedance control (source §8.2.1).

The gait model walks under random belt-speed changes; the controlled joints follow the
impedance law, whose gains and baseline torques are optimized in the generation (ten stable
seconds under perturbation cannot be had with gains set beforehand, as the source says),
every other joint an open-loop torque. The motion tracks Winter's average cycle, time-scaled
to the speed (:mod:`motionid.walking.reference`), which is also the law's reference motion.
The generation is the impedance NLP itself (the source's five terms, with the impedance
torque priced: :data:`~motionid.walking.impedance_problem.GENERATION_WEIGHTS`), solved from
``starts`` random gain starts; the best start is the truth.
"""

from __future__ import annotations

import math
from dataclasses import replace
from typing import Any

import numpy as np

from motionid.controllers.impedance import ImpedanceController
from motionid.core.multistart import ProgressCallback
from motionid.errors import MotionIdError
from motionid.plants.gait import NQ, GaitPlant
from motionid.walking import reference
from motionid.walking.gait_cycle import ReferenceCycle
from motionid.walking.impedance_identify import identify_impedance
from motionid.walking.impedance_problem import GENERATION_WEIGHTS, check_weights, impedance_problem
from motionid.walking.initial import initial_states
from motionid.walking.synthetic import NODE_SPACING, PELVIS_WEIGHT, belt_perturbation
from motionid.walking_recording import ANGLE_NAMES, LEGS, WalkingRecording

#: Solver settings of the generation (tighter than the identification's).
GENERATION_SOLVER = {"tol": 1e-7, "acceptable_tol": 1e-5, "max_iter": 3000}
#: Swing before the first heel strike that the generated walk begins with [s].
LEAD_IN = 0.1


def winter_reference_cycle(joints: tuple[str, ...] = ("knee", "ankle")) -> ReferenceCycle:
    """Winter's average cycle of ``joints`` (plant conventions [rad]) from heel strike."""
    c = np.linspace(0.0, 1.0, 101)
    ang = reference.leg_angles(c)
    cols = {"hip": ang[:, 0], "knee": ang[:, 1], "ankle": ang[:, 2]}
    return ReferenceCycle.fit(c, {j: cols[j] for j in joints})


def generate_impedance_walking(
    speed: float = 1.2, duration: float = 10.0, seed: int = 0, starts: int = 10,
    controller: ImpedanceController | None = None,
    weights: dict[str, float] | str | None = None,
    amplitude: float = 0.15, plant: GaitPlant | None = None, workers: int | None = None,
    solver_options: dict[str, Any] | None = None, progress: ProgressCallback | None = None,
) -> tuple[WalkingRecording, dict[str, Any]]:
    """Synthetic walking under a joint-impedance law whose gains are optimized in the
    generation.

    Parameters
    ----------
    speed : float
        Mean belt speed [m/s] (the source's 1.2).
    duration : float
        At least this many seconds of whole gait cycles of the controlled leg [s].
    seed : int
        Seed of the belt perturbation and of the generation's starts.
    starts : int
        Random gain starts of the generation; the best (lowest objective) is kept.
    controller : ImpedanceController, optional
        Default four-phase knee and ankle of the left leg.
    weights : dict or str, optional
        Objective weights over
        :data:`~motionid.walking.impedance_problem.GENERATION_WEIGHTS` (Table VIII with the
        impedance torque priced, so that the gains lie inside their bounds), or a preset's
        name.
    amplitude : float
        Relative amplitude of the belt-speed changes.
    workers, solver_options, progress
        As :func:`~motionid.walking.impedance_identify.identify_impedance`; solver options go
        over :data:`GENERATION_SOLVER`.

    Returns
    -------
    recording : WalkingRecording
        Noise-free angles at the nodes (50 Hz), belt velocity, stance, vertical GRF; ``meta``
        holds the ``true`` gains and baseline samples and the ``reference_cycle``.
    info : dict
        The generation's Identification (``identification``), ``true`` parameters, the
        states (N x 18) and applied torques (N x 6) [N m].

    Raises
    ------
    MotionIdError
        For a duration under one cycle, or when no start of the generation converged.
    """
    ctrl = controller or ImpedanceController()
    plant = plant or GaitPlant()
    period = reference.cycle_duration(speed)
    if not np.isfinite(duration) or duration < period:
        raise MotionIdError(f"synthetic impedance walking: duration must be at least one gait "
                            f"cycle ({period:.2f} s at {speed} m/s), got {duration!r}")
    offset = 0.1
    cycles = math.ceil(duration / period - 1e-9)
    t = np.round(np.arange(0.0, offset + (cycles + 2.5) * period, NODE_SPACING), 10)
    target = reference.reference_angles(t, speed, offset)
    stance = reference.stance_timeline(t, speed, offset)
    belt = belt_perturbation(t, speed, seed, amplitude)
    ref = winter_reference_cycle(ctrl.joints)
    rec = WalkingRecording(t, dict(zip(ANGLE_NAMES, target.T, strict=True)), belt, stance,
                           meta={"source": f"Winter's cycle at {speed} m/s"})
    hs = t[np.flatnonzero(np.diff(stance[ctrl.leg]) == 1) + 1]
    # from late in the swing before a heel strike, so that the generated recording holds it
    pb = impedance_problem(rec, plant, ctrl, reference=ref,
                           window=(hs[1] - LEAD_IN, hs[1 + cycles]),
                           weights=check_weights(weights, GENERATION_WEIGHTS))
    x0 = initial_states(plant, pb.time, pb.measured)
    pb = replace(pb, pelvis_target=x0[:, 0:2], pelvis_weight=PELVIS_WEIGHT)
    result = identify_impedance(rec, ctrl, plant=plant, starts=starts, seed=seed,
                                workers=workers, problem=pb, progress=progress,
                                fitted_start=False,
                                solver_options={**GENERATION_SOLVER, **(solver_options or {})})
    best = result.best
    if best is None:
        raise MotionIdError(f"synthetic impedance walking at {speed} m/s: none of {starts} "
                            f"generation starts converged")
    states, torques = best.states[0], best.extras["torques"]
    grf = {leg: np.array([plant.ground_reaction_forces(states[k], belt_k)[leg]["fy"]
                          for k, belt_k in enumerate(pb.belt_velocity)]) for leg in LEGS}
    true = dict(best.parameters)
    out = WalkingRecording(
        pb.time, dict(zip(ANGLE_NAMES, states[:, 2:NQ].T, strict=True)), pb.belt_velocity,
        {leg: pb.stance[leg] for leg in LEGS}, grf,
        {"source": f"synthetic impedance walking {speed} m/s seed {seed}", "true": true,
         "reference_cycle": ref.to_dict()})
    info = {"identification": result, "true": true, "states": states, "torques": torques,
            "speed": speed, "seed": seed, "cycles": cycles}
    return out, info
