"""Recovering known impedance gains from synthetic walking in the source's four test
conditions (§8.2.1): (1) the generated data as they are; (2) pink sensor noise on the six leg
angles; (3) the 13 body-segment parameters that are not zero (mass, moment of inertia and
centre-of-mass location of trunk, thigh, shank and foot, left and right alike) each scaled by
a random factor in 90-110 %; (4) the three foot dimensions (heel x, toe x, sole height) scaled
likewise. Conditions 2-4 have ``instances`` realizations; each identification has ``starts``
random gain starts, the best (lowest objective) kept.
"""

from __future__ import annotations

from dataclasses import replace
from typing import Any

import numpy as np

from motionid.core.multistart import ProgressCallback
from motionid.errors import MotionIdError
from motionid.lab.signals import pink_noise
from motionid.plants.gait import GaitPlant
from motionid.walking.gait_cycle import ReferenceCycle
from motionid.walking.impedance_identify import identify_impedance
from motionid.walking.impedance_synthetic import generate_impedance_walking
from motionid.walking_recording import ANGLE_NAMES, WalkingRecording

#: Body-segment parameters of condition 3 (left/right alike; the others are zero).
BODY_PARAMETERS = ("ma", "ia", "ya", "mb", "ib", "yb", "mc", "ic", "yc", "md", "id", "xd", "yd")
#: Foot dimensions of condition 4 (left/right alike).
FOOT_PARAMETERS = ("hx", "tx", "fy")
_MIRROR = {"b": "e", "c": "f", "d": "g"}
CONDITIONS = {1: "exact data and model", 2: "pink sensor noise on the six leg angles",
              3: "body-segment parameters scaled 90-110 %", 4: "foot dimensions scaled 90-110 %"}


def scaled_plant(plant: GaitPlant, names: tuple[str, ...], rng: np.random.Generator,
                 low: float = 0.9, high: float = 1.1) -> tuple[GaitPlant, dict[str, float]]:
    """``plant`` with each named parameter (and its mirror on the other leg) scaled by one
    factor drawn uniformly in ``[low, high]``; the factors by name."""
    pp = plant.parameters
    changes, factors = {}, {}
    for n in names:
        keys = [n + "d", n + "g"] if n in FOOT_PARAMETERS else [n]
        if n[-1] in _MIRROR and n not in FOOT_PARAMETERS:
            keys.append(n[:-1] + _MIRROR[n[-1]])
        f = float(rng.uniform(low, high))
        factors[n] = f
        changes.update({k: pp[k] * f for k in keys})
    return GaitPlant(pp.replace(**changes)), factors


def noisy(recording: WalkingRecording, rms_rad: float, rng: np.random.Generator
          ) -> WalkingRecording:
    """The recording with independent pink noise of RMS ``rms_rad`` on the six leg angles."""
    legs = [a for a in ANGLE_NAMES if a != "trunk"]
    noise = pink_noise(recording.time.size, recording.rate_hz, rms_rad, rng, columns=len(legs))
    angles = dict(recording.angles)
    for i, a in enumerate(legs):
        angles[a] = angles[a] + noise[:, i]
    return replace(recording, angles=angles)


def errors(identified: dict[str, float], true: dict[str, float], gains: tuple[str, ...]
           ) -> tuple[dict[str, float], dict[str, float]]:
    """Absolute errors (SI) and relative errors [%] of the gains."""
    ab = {g: abs(identified[g] - true[g]) for g in gains}
    rel = {g: 100.0 * ab[g] / abs(true[g]) if true[g] != 0 else float("inf") * (ab[g] > 0)
           for g in gains}
    return ab, rel


def baseline_error(identified: dict[str, float], true: dict[str, float], law: Any
                   ) -> dict[str, float]:
    """RMS baseline-torque error per joint, percent of the true baseline's RMS."""
    out = {}
    for j in law.joints:
        names = [f"tb_{j}_{k}" for k in range(law.knots + 1)]
        t = np.array([true[n] for n in names])
        e = np.array([identified[n] for n in names]) - t
        out[j] = float(100.0 * np.sqrt(np.mean(e ** 2)) / np.sqrt(np.mean(t ** 2)))
    return out


def _mean(runs: list[dict], key: str, names: tuple[str, ...]) -> dict[str, float]:
    return {g: float(np.mean([r[key][g] for r in runs])) for g in names} if runs else {}


def run_impedance_validation(speed: float = 1.2, duration: float = 10.0, seed: int = 0,
                             starts: int = 10, generation_starts: int = 10,
                             conditions: tuple[int, ...] = (1,), instances: int = 10,
                             noise_deg: float = 0.5, workers: int | None = None,
                             progress: ProgressCallback | None = None,
                             solver_options: dict | None = None,
                             weights: dict[str, float] | None = None,
                             identify_weights: dict[str, float] | None = None,
                             generated: tuple[WalkingRecording, dict] | None = None
                             ) -> dict[str, Any]:
    """Generate synthetic impedance walking and identify the gains in ``conditions``.

    ``weights`` are the objective weights of the generation (default the source's Table
    VIII), ``identify_weights`` those of the identifications (default the same: the source's
    setting); ``generated`` is an earlier :func:`generate_impedance_walking` output to reuse.

    Returns
    -------
    dict
        ``{"true": {name: value}, "conditions": {"1": {"identified", "abs_error",
        "rel_error", "baseline_rms_error_percent", "instances", "per_instance"}, ...},
        "generation": {...}}``; gains named ``kp_<joint>_<phase>``, ``kd_<joint>_<phase>``;
        for conditions with several instances ``identified`` and the errors are means over
        the instances.
    """
    bad = [c for c in conditions if c not in CONDITIONS]
    if bad:
        raise MotionIdError(f"impedance validation conditions must be among 1-4, got {bad}")
    if starts < 1 or instances < 1:
        raise MotionIdError(f"starts and instances must be at least 1, got {starts}, {instances}")
    rec, info = generated or generate_impedance_walking(
        speed, duration, seed, generation_starts, weights=weights, workers=workers,
        solver_options=solver_options, progress=progress)
    gen = info["identification"]
    law = gen.problem.controller
    true = info["true"]
    ref = ReferenceCycle.from_dict(rec.meta["reference_cycle"])
    plant = gen.problem.plant
    out: dict[str, Any] = {"true": {g: true[g] for g in law.gain_names},
                           "true_baseline": {n: true[n] for n in law.baseline_names},
                           "conditions": {},
                           "generation": {"speed": speed, "duration": duration, "seed": seed,
                                          "starts": generation_starts,
                                          "nodes": gen.problem.n_nodes,
                                          "seconds": sum(s.seconds for s in gen.starts),
                                          "objective": gen.best.objective,
                                          "weights": dict(gen.problem.weights)}}
    for c in conditions:
        runs = []
        for i in range(1 if c == 1 else instances):
            rng = np.random.default_rng([seed, c, i])
            data, model, factors = rec, plant, {}
            if c == 2:
                data = noisy(rec, np.radians(noise_deg), rng)
            elif c == 3:
                model, factors = scaled_plant(plant, BODY_PARAMETERS, rng)
            elif c == 4:
                model, factors = scaled_plant(plant, FOOT_PARAMETERS, rng)
            res = identify_impedance(data, law, plant=model, starts=starts, seed=seed + 1 + i,
                                     workers=workers, reference=ref, progress=progress,
                                     solver_options=solver_options,
                                     weights=identify_weights or gen.problem.weights)
            if res.best is None:
                runs.append({"instance": i, "status": "AllStartsFailed", "factors": factors})
                continue
            p = res.best.parameters
            ab, rel = errors(p, true, law.gain_names)
            runs.append({"instance": i, "status": res.best.status, "factors": factors,
                         "iterations": [st.iterations for st in res.starts],
                         "start_seconds": [st.seconds for st in res.starts],
                         "identified": {g: p[g] for g in law.gain_names}, "abs_error": ab,
                         "rel_error": rel, "baseline_rms_error_percent": baseline_error(p, true, law),
                         "r2": res.r2[0], "seconds": sum(s.seconds for s in res.starts)})
        ok = [r for r in runs if "identified" in r]
        base = [max(r["baseline_rms_error_percent"].values()) for r in ok]
        out["conditions"][str(c)] = {
            "description": CONDITIONS[c], "instances": len(runs), "converged": len(ok),
            **{key: _mean(ok, key, law.gain_names)
               for key in ("identified", "abs_error", "rel_error")},
            "baseline_rms_error_percent": float(np.mean(base)) if base else float("nan"),
            "per_instance": runs}
    return out
