"""Synthetic validation of the standing identification (source §5.2.1-5.3.1, SPEC §6).

The known controller is an FPDTD (Goodworth & Peterka 2018 structure): passive stiffness on the
present angles plus a full PD on states delayed by 100 ms (ankle) and 80 ms (hip). The gains were
picked among random stable candidates for the bundled participant's body (participant 5) as the
one with the most damped rightmost eigenvalue at upright (-0.57 /s with the delays).
"""

from __future__ import annotations

import json
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from motionid.controllers import make_controller
from motionid.core.provenance import provenance
from motionid.core.saved_parts import cached_part, save_part, settings_key
from motionid.errors import MotionIdError
from motionid.plants.base import Plant
from motionid.recording import Recording
from motionid.standing.simulate import synthetic_recording

#: True parameters of the validation study [N m/rad, N m s/rad, s, rad].
TRUE_FPDTD: dict[str, float] = {
    "kpass_ankle": 380.0, "kpass_hip": 75.0,
    "kp_ankle_ankle": 700.0, "kp_ankle_hip": 145.0, "kd_ankle_ankle": 120.0, "kd_ankle_hip": 55.0,
    "kp_hip_ankle": -30.0, "kp_hip_hip": 170.0, "kd_hip_ankle": 28.0, "kd_hip_hip": 40.0,
    "delay_ankle": 0.10, "delay_hip": 0.08, "ref_ankle": 0.005, "ref_hip": -0.004,
}


#: RMS [rad] of the pink noise in each joint's angle feedback (0.006 deg).
SENSOR_NOISE = 0.0001

#: Data lengths of the source's study [s].
LENGTHS = (10.0, 30.0, 50.0, 70.0, 90.0)
#: Start of every identification window in the simulated record [s] (skips the initial transient).
WINDOW_START = 5.0


def true_bounds(true: dict[str, float]) -> dict[str, tuple[float, float]]:
    """Bounds 0 ... 2x the true value (source §5.2.2), ordered for negative values."""
    return {k: (min(0.0, 2 * v), max(0.0, 2 * v)) for k, v in true.items()}


def validation_recording(plant: Plant, realization: int, *, duration: float = 100.0,
                         sensor_noise: float = SENSOR_NOISE, seed: int = 0) -> Recording:
    """One synthetic trial: the true FPDTD under random platform pulses (the same perturbation
    for every realization), pink sensor noise of realization ``realization``, 100 Hz."""
    rec = synthetic_recording(plant, make_controller("fpdtd"), TRUE_FPDTD, duration=duration,
                              seed=seed, rate_hz=100.0, process_noise=0.0,
                              sensor_noise=sensor_noise, noise_seed=1000 + realization)
    rec.meta["realization"] = realization
    return rec


def run_standing_validation(output: str | Path, plant: Plant, *, realizations: int = 10,
                            lengths: Sequence[float] = LENGTHS, starts: int = 10,
                            workers: int | None = None, nodes_per_second: float = 100.0,
                            sensor_noise: float = SENSOR_NOISE, seed: int = 0,
                            solver_options: dict | None = None,
                            log: Callable[[str], None] = print,
                            progress: Callable[[str], Callable] | None = None) -> dict[str, Any]:
    """The synthetic validation study of SPEC §6, resumable.

    For every noise realization and data length, the FPDTD is identified from the first
    ``length`` seconds after :data:`WINDOW_START` with bounds 0...2x true and ``starts`` random
    starts; each finished problem is saved at once as ``problems/r<k>_L<length>_<key>.json``,
    ``key`` a hash of every setting it depends on (:func:`problem_settings`), and skipped when
    the study is run again with the same settings (a truncated file is redone). Bias (mean
    error over realizations) and spread (standard deviation over realizations), both in % of
    the true value, are tabulated per parameter and length in ``validation.json`` and ``validation.md``.

    ``progress``, given a problem's label (``"r3 50 s"``), returns the per-start callback of
    :func:`motionid.identify` for that problem (e.g. :func:`motionid.progress.start_printer`),
    so a problem of ten long starts is not silent until its end.

    Returns
    -------
    dict
        ``true``, ``lengths``, ``bias_percent`` and ``spread_percent`` ``{param: [per length]}``,
        ``identified`` ``{length: [per realization {param: value}]}``,
        ``agreeing_random_starts`` ``{length: [per realization]}``, ``seconds`` (this call),
        ``problem_seconds`` (the problems' wall times, also those finished in earlier calls)
        and settings.
    """
    from motionid.standing.identify import identify_standing as identify

    out = Path(output)
    (out / "problems").mkdir(parents=True, exist_ok=True)
    lengths = [float(v) for v in lengths]
    if not lengths or min(lengths) <= 0 or WINDOW_START + max(lengths) > 100.0:
        raise MotionIdError(f"lengths must be within (0, {100 - WINDOW_START:g}] s, got {lengths}")
    if realizations < 1:
        raise MotionIdError(f"realizations must be >= 1, got {realizations}")
    ctrl = make_controller("fpdtd", max_delay=2 * max(TRUE_FPDTD["delay_ankle"],
                                                       TRUE_FPDTD["delay_hip"]))
    bounds = true_bounds(TRUE_FPDTD)
    identified: dict[str, list[dict[str, float] | None]] = {f"{v:g}": [] for v in lengths}
    agreeing: dict[str, list[int]] = {f"{v:g}": [] for v in lengths}
    problem_seconds = 0.0
    t_all = time.perf_counter()
    for r in range(realizations):
        rec = None
        for length in lengths:
            settings = problem_settings(plant, r, length, starts=starts, seed=seed,
                                        nodes_per_second=nodes_per_second,
                                        sensor_noise=sensor_noise, solver_options=solver_options)
            key = settings_key(settings)
            path = out / "problems" / f"r{r}_L{length:g}_{key}.json"
            d = cached_part(path, key, log)
            if d is None:
                if rec is None:
                    rec = validation_recording(plant, r, sensor_noise=sensor_noise, seed=seed)
                t0 = time.perf_counter()
                res = identify(rec.window(WINDOW_START, WINDOW_START + length), ctrl,
                               plant=plant, starts=starts, seed=seed + r, workers=workers,
                               bounds=bounds, nodes_per_second=nodes_per_second,
                               solver_options=solver_options,
                               progress=progress(f"r{r} {length:g} s") if progress else None)
                d = res.to_dict(trajectories=False)
                d["true_parameters"] = TRUE_FPDTD
                d["wall_seconds"] = time.perf_counter() - t0
                d["settings"] = settings
                save_part(path, d, key)
                log(f"realization {r}, {length:g} s: {d['status']}, "
                    f"{d['agreeing_random_starts']}/{starts} starts agree, "
                    f"{d['wall_seconds']:.0f} s")
            identified[f"{length:g}"].append(d["parameters"])
            agreeing[f"{length:g}"].append(int(d.get("agreeing_random_starts", 0)))
            problem_seconds += float(d.get("wall_seconds", 0.0))
    summary = summarize(identified, lengths)
    summary.update({"realizations": realizations, "starts": starts,
                    "nodes_per_second": nodes_per_second, "sensor_noise_rad": sensor_noise,
                    "window_start": WINDOW_START, "seconds": time.perf_counter() - t_all,
                    "problem_seconds": problem_seconds, "agreeing_random_starts": agreeing,
                    "provenance": provenance(seed, solver_options)})
    (out / "validation.json").write_text(json.dumps(summary, indent=1))
    (out / "validation.md").write_text(markdown_table(summary))
    return summary


def problem_settings(plant: Plant, realization: int, length: float, **settings: Any
                     ) -> dict[str, Any]:
    """Everything a validation problem's numbers depend on: the body, the realization, the data
    length [s], the truth, the window start [s] and the ``settings`` (starts, seed, nodes per
    second, sensor noise [rad], solver options); :func:`settings_key` of it names the cache
    file, so a run with other settings never reuses another run's numbers."""
    return {"plant": plant.to_dict(), "realization": realization, "length": float(length),
            "true": TRUE_FPDTD, "window_start": WINDOW_START, **settings}


def summarize(identified: dict[str, list], lengths: Sequence[float]) -> dict[str, Any]:
    """Bias and spread [% of true] per parameter and data length over the realizations."""
    bias: dict[str, list[float]] = {k: [] for k in TRUE_FPDTD}
    spread: dict[str, list[float]] = {k: [] for k in TRUE_FPDTD}
    failed: list[int] = []
    for length in lengths:
        ok = [p for p in identified[f"{length:g}"] if p is not None]
        failed.append(len(identified[f"{length:g}"]) - len(ok))
        for k, v in TRUE_FPDTD.items():
            vals = np.array([p[k] for p in ok]) if ok else np.array([np.nan])
            bias[k].append(float(100 * (np.mean(vals) - v) / abs(v)))
            spread[k].append(float(100 * np.std(vals, ddof=1) / abs(v)) if vals.size > 1 else 0.0)
    return {"true": TRUE_FPDTD, "lengths": list(lengths), "bias_percent": bias,
            "spread_percent": spread, "failed_problems": failed, "identified": identified}


def markdown_table(summary: dict[str, Any]) -> str:
    """Bias / spread table (% of the true value) per parameter and data length."""
    lengths = summary["lengths"]
    head = "| parameter | true | " + " | ".join(f"{v:g} s bias / spread %" for v in lengths) + " |"
    rows = [head, "|" + "---|" * (len(lengths) + 2)]
    for k, v in summary["true"].items():
        cells = [f"{b:+.1f} / {s:.1f}" for b, s in zip(summary["bias_percent"][k],
                                                      summary["spread_percent"][k], strict=True)]
        rows.append(f"| {k} | {v:g} | " + " | ".join(cells) + " |")
    note = (f"\n{summary['realizations']} noise realizations, {summary['starts']} random starts "
            f"each, bounds 0...2x true, {summary['nodes_per_second']:g} nodes/s, pink sensor "
            f"noise {summary['sensor_noise_rad']:g} rad RMS.\n")
    agree = [n for v in summary.get("agreeing_random_starts", {}).values() for n in v]
    if agree:
        note += (f"Random starts within 5 % of the best objective: at least {min(agree)} of "
                 f"{summary['starts']} in every problem ({sum(agree)} of "
                 f"{summary['starts'] * len(agree)} in all); {summary['problem_seconds']:.0f} s "
                 f"of wall time over the {len(agree)} problems.\n")
    return "\n".join(rows) + "\n" + note
