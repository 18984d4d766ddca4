"""Recovering known impedance gains from synthetic walking in the source's four test
conditions (§8.2.1): (1) the generated data as they are; (2) pink sensor noise on the six leg
angles; (3) the 13 body-segment parameters that are not zero (mass, moment of inertia and
centre-of-mass location of trunk, thigh, shank and foot, left and right alike) each scaled by
a random factor in 90-110 %; (4) the three foot dimensions (heel x, toe x, sole height) scaled
likewise. Conditions 2-4 have ``instances`` realizations; each identification has ``starts``
random gain starts, the best (lowest objective) kept.

With a ``store`` folder the run is resumable: the generated walk and each finished
identification are saved one file each as they finish (:mod:`motionid.core.saved_parts`),
named by a hash of every setting their numbers depend on, and a later run with the same
settings reads them instead of redoing them; a file left truncated by a killed run is redone.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np

from motionid.controllers.impedance import ImpedanceController
from motionid.core.monitors import MONITOR_FIELDS
from motionid.core.multistart import ProgressCallback
from motionid.core.saved_parts import cached_part, save_part, settings_key
from motionid.errors import MotionIdError
from motionid.lab.signals import pink_noise
from motionid.plants.gait import GaitPlant
from motionid.walking.gait_cycle import ReferenceCycle
from motionid.walking.impedance_identify import identify_impedance
from motionid.walking.impedance_problem import DEFAULT_WEIGHTS, GENERATION_WEIGHTS, check_weights
from motionid.walking.impedance_synthetic import generate_impedance_walking
from motionid.walking_recording import ANGLE_NAMES, WalkingRecording

#: Body-segment parameters of condition 3 (left/right alike; the others are zero).
BODY_PARAMETERS = ("ma", "ia", "ya", "mb", "ib", "yb", "mc", "ic", "yc", "md", "id", "xd", "yd")
#: Foot dimensions of condition 4 (left/right alike).
FOOT_PARAMETERS = ("hx", "tx", "fy")
#: A true gain below this fraction of its upper bound is judged by its absolute error against
#: the bound, not by a relative error (the generation leaves some gains near zero).
NEAR_ZERO = 0.05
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


def errors(identified: dict[str, float], true: dict[str, float], gains: tuple[str, ...],
           upper: dict[str, float] | None = None
           ) -> tuple[dict[str, float], dict[str, float | None]]:
    """Absolute errors (SI) and relative errors [%] of the gains.

    With ``upper`` (each gain's upper bound), a gain whose truth is below
    :data:`NEAR_ZERO` of its bound has no relative error (None): the generation left it near
    zero, and it is judged by its absolute error against the bound (:func:`bound_errors`).
    Without, a zero truth gives 0 % when found exactly and infinity otherwise."""
    ab = {g: abs(identified[g] - true[g]) for g in gains}
    rel: dict[str, float | None] = {}
    for g in gains:
        if upper is not None and abs(true[g]) < NEAR_ZERO * upper[g]:
            rel[g] = None
        elif true[g] != 0:
            rel[g] = 100.0 * ab[g] / abs(true[g])
        else:
            rel[g] = float("inf") if ab[g] > 0 else 0.0
    return ab, rel


def bound_errors(abs_error: dict[str, float], upper: dict[str, float]) -> dict[str, float]:
    """Absolute errors as percent of each gain's upper bound (its Table IX range)."""
    return {g: 100.0 * e / upper[g] for g, e in abs_error.items()}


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


def _stats(runs: list[dict], key: str, names: tuple[str, ...]) -> tuple[dict, dict]:
    """Mean and standard deviation over the instances of ``run[key][name]`` (None where a
    value is None: a relative error of a near-zero truth)."""
    if not runs:
        return {}, {}
    mean, sd = {}, {}
    for g in names:
        got = [r[key][g] for r in runs]
        if any(v is None for v in got):
            mean[g] = sd[g] = None
            continue
        v = np.array(got, dtype=float)
        mean[g], sd[g] = float(np.mean(v)), float(np.std(v, ddof=1)) if v.size > 1 else 0.0
    return mean, sd


def walk_record(rec: WalkingRecording) -> dict[str, Any]:
    """A walking recording as JSON-ready lists (:func:`walk_from_record` reads it back)."""
    return {"time": rec.time.tolist(), "belt_velocity": rec.belt_velocity.tolist(),
            "angles": {k: v.tolist() for k, v in rec.angles.items()},
            "stance": {k: v.tolist() for k, v in rec.stance.items()},
            "grf": None if rec.grf is None else {k: v.tolist() for k, v in rec.grf.items()},
            "meta": rec.meta}


def walk_from_record(d: dict[str, Any]) -> WalkingRecording:
    """Inverse of :func:`walk_record`."""
    arr = {k: np.asarray(v, dtype=float) for k, v in d["angles"].items()}
    grf = None if d["grf"] is None else {k: np.asarray(v, dtype=float) for k, v in d["grf"].items()}
    return WalkingRecording(np.asarray(d["time"], dtype=float), arr,
                            np.asarray(d["belt_velocity"], dtype=float),
                            {k: np.asarray(v) for k, v in d["stance"].items()}, grf, d["meta"])


def generation(settings: dict[str, Any], store: Path | None, log: Callable[[str], None],
               workers: int | None, progress: ProgressCallback | None,
               solver_options: dict | None = None) -> tuple[WalkingRecording, dict[str, Any]]:
    """The generated walk and the generation's summary (``true``, ``nodes``, ``seconds``,
    ``objective``, ``weights``): read from ``store`` when it holds them for ``settings``, else
    generated (and saved there, with the walk as ``generation_<key>.csv`` beside it);
    ``solver_options`` adds the monitors (progress lines) the settings leave out."""
    key = settings_key(settings)
    path = None if store is None else store / f"generation_{key}.json"
    saved = None if path is None else cached_part(path, key, log, required="recording")
    if saved is not None:
        log(f"generation: reusing {path.name}")
        return walk_from_record(saved["recording"]), saved["summary"]
    g = settings
    rec, info = generate_impedance_walking(
        g["speed"], g["duration"], g["seed"], g["generation_starts"], weights=g["weights"],
        workers=workers, solver_options={**(solver_options or {}), **g["solver_options"]},
        progress=progress)
    summary = generation_summary(info)
    if path is not None:
        save_part(path, {"settings": settings, "recording": walk_record(rec),
                         "summary": summary}, key)
        rec.write_csv(path.with_suffix(".csv"))
    return rec, summary


def generation_summary(info: dict[str, Any]) -> dict[str, Any]:
    """What the record keeps of a generation: ``true`` and, where ``info`` is
    :func:`generate_impedance_walking`'s, its nodes, seconds, objective, iterations, weights."""
    gen = info.get("identification")
    if gen is None:
        return {"true": dict(info["true"])}
    return {"true": info["true"], "nodes": gen.problem.n_nodes,
            "seconds": sum(s.seconds for s in gen.starts), "objective": gen.best.objective,
            "iterations": [s.iterations for s in gen.starts], "weights": dict(gen.problem.weights)}


def identify_instance(rec: WalkingRecording, plant: GaitPlant, condition: int, instance: int,
                      true: dict[str, float], settings: dict[str, Any],
                      workers: int | None, progress: ProgressCallback | None) -> dict[str, Any]:
    """One identification of a condition's instance: its data or model changed as the condition
    says, ``settings["starts"]`` starts; the record of :func:`run_impedance_validation`'s
    ``per_instance``."""
    law = ImpedanceController()
    rng = np.random.default_rng([settings["seed"], condition, instance])
    data, model, factors = rec, plant, {}
    if condition == 2:
        data = noisy(rec, np.radians(settings["noise_deg"]), rng)
    elif condition == 3:
        model, factors = scaled_plant(plant, BODY_PARAMETERS, rng)
    elif condition == 4:
        model, factors = scaled_plant(plant, FOOT_PARAMETERS, rng)
    res = identify_impedance(data, law, plant=model, starts=settings["starts"],
                             seed=settings["seed"] + 1 + instance, workers=workers,
                             reference=ReferenceCycle.from_dict(rec.meta["reference_cycle"]),
                             progress=progress,
                             solver_options={**settings.get("monitors", {}),
                                             **settings["solver_options"]},
                             weights=settings["weights"])
    if res.best is None:
        return {"instance": instance, "status": "AllStartsFailed", "factors": factors,
                "start_status": [st.status for st in res.starts]}
    p = res.best.parameters
    ab, rel = errors(p, true, law.gain_names)
    return {"instance": instance, "status": res.best.status, "factors": factors,
            "iterations": [st.iterations for st in res.starts],
            "start_seconds": [st.seconds for st in res.starts],
            "identified": {g: p[g] for g in law.gain_names}, "abs_error": ab,
            "rel_error": rel, "baseline_rms_error_percent": baseline_error(p, true, law),
            "identified_baseline": {n: p[n] for n in law.baseline_names},
            "r2": res.r2[0], "seconds": sum(s.seconds for s in res.starts)}


def condition_summary(condition: int, runs: list[dict], gains: tuple[str, ...],
                      true: dict[str, float] | None = None,
                      upper: dict[str, float] | None = None) -> dict:
    """Means (and standard deviations over the instances) of a condition's identifications;
    with ``true`` and ``upper`` the errors are computed again from the identified gains
    (:func:`errors`, :func:`bound_errors`), so that saved parts agree with this version."""
    ok = [r for r in runs if "identified" in r]
    if true is not None and upper is not None:
        for r in ok:
            r["abs_error"], r["rel_error"] = errors(r["identified"], true, gains, upper)
            r["bound_error"] = bound_errors(r["abs_error"], upper)
    base = [max(r["baseline_rms_error_percent"].values()) for r in ok]
    out: dict[str, Any] = {"description": CONDITIONS[condition], "instances": len(runs),
                           "converged": len(ok)}
    for key in ("identified", "abs_error", "rel_error", "bound_error"):
        if all(key in r for r in ok):
            out[key], out[f"{key}_sd"] = _stats(ok, key, gains)
    out["baseline_rms_error_percent"] = float(np.mean(base)) if base else float("nan")
    out["per_instance"] = runs
    return out


def run_impedance_validation(speed: float = 1.2, duration: float = 10.0, seed: int = 0,
                             starts: int = 10, generation_starts: int = 10,
                             conditions: tuple[int, ...] = (1,), instances: int = 10,
                             noise_deg: float = 0.5, workers: int | None = None,
                             progress: ProgressCallback | None = None,
                             solver_options: dict | None = None,
                             weights: dict[str, float] | str | None = None,
                             identify_weights: dict[str, float] | str | None = None,
                             generated: tuple[WalkingRecording, dict] | None = None,
                             store: str | Path | None = None,
                             log: Callable[[str], None] = print) -> dict[str, Any]:
    """Generate synthetic impedance walking and identify the gains in ``conditions``.

    ``weights`` are the objective weights of the generation (over
    :data:`~motionid.walking.impedance_problem.GENERATION_WEIGHTS`), ``identify_weights``
    those of the identifications (over tracking alone,
    :data:`~motionid.walking.impedance_problem.DEFAULT_WEIGHTS`); either may be a preset's
    name. ``generated`` is a generated walk to use instead: an earlier
:func:`generate_impedance_walking` output, or a recording (with its ``reference_cycle`` in
``meta``) and ``{"true": {name: value}}``;
    ``store`` a folder where the generation and every finished identification are saved at
    once and reused by a later run with the same settings (module docstring); ``log`` gets
    a line per saved or reused part.

    Returns
    -------
    dict
        ``{"true": {name: value}, "conditions": {"1": {"identified", "abs_error",
        "rel_error", "baseline_rms_error_percent", "instances", "per_instance"}, ...},
        "generation": {...}}``; gains named ``kp_<joint>_<phase>``, ``kd_<joint>_<phase>``;
        for conditions with several instances ``identified`` and the errors are means over
        the instances, with their standard deviations in ``identified_sd``, ``abs_error_sd``,
        ``rel_error_sd``.
    """
    bad = [c for c in conditions if c not in CONDITIONS]
    if bad:
        raise MotionIdError(f"impedance validation conditions must be among 1-4, got {bad}")
    if starts < 1 or instances < 1:
        raise MotionIdError(f"starts and instances must be at least 1, got {starts}, {instances}")
    folder = None if store is None else Path(store)
    gen_settings = {"speed": speed, "duration": duration, "seed": seed,
                    "generation_starts": generation_starts,
                    "weights": check_weights(weights, GENERATION_WEIGHTS),
                    "solver_options": _numeric_options(solver_options)}
    if generated is not None:
        rec, summary = generated[0], generation_summary(generated[1])
    else:
        rec, summary = generation(gen_settings, folder, log, workers, progress, solver_options)
    law, plant, true = ImpedanceController(), GaitPlant(), summary["true"]
    upper = dict(zip(law.parameter_names, law.default_bounds()[1], strict=True))
    ident = {"generation": settings_key(gen_settings if generated is None else
                                        {"true": summary["true"]}), "starts": starts, "seed": seed,
             "noise_deg": noise_deg, "weights": check_weights(identify_weights, DEFAULT_WEIGHTS),
             "solver_options": _numeric_options(solver_options)}
    out: dict[str, Any] = {"true": {g: true[g] for g in law.gain_names},
                           "true_baseline": {n: true[n] for n in law.baseline_names},
                           "conditions": {}, "identification_weights": ident["weights"],
                           "generation": {"speed": speed, "duration": duration, "seed": seed,
                                          "starts": generation_starts, **summary}}
    out["generation"].pop("true")
    for c in conditions:
        runs = []
        for i in range(1 if c == 1 else instances):
            key = settings_key({**{k: v for k, v in ident.items()
                                   if k != "noise_deg" or c == 2}, "condition": c, "instance": i})
            path = None if folder is None else folder / f"c{c}_i{i}_{key}.json"
            run = None if path is None else cached_part(path, key, log, required="instance")
            if run is None:
                watch = {k: v for k, v in (solver_options or {}).items()
                         if k not in ident["solver_options"]}
                run = identify_instance(rec, plant, c, i, true, {**ident, "monitors": watch},
                                        workers, progress)
                if path is not None:
                    save_part(path, run, key)
                    log(f"condition {c} instance {i}: {run['status']}, saved {path.name}")
            runs.append(run)
        out["conditions"][str(c)] = condition_summary(c, runs, law.gain_names, true, upper)
    return out


def _numeric_options(options: dict | None) -> dict:
    """The solver options that change the numbers: not the monitors (progress, checkpoints,
    watchdog) nor IPOPT's print level."""
    return {k: v for k, v in (options or {}).items()
            if k not in MONITOR_FIELDS and k != "print_level"}
