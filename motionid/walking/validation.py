"""Walking validation: synthetic walking made by a known controller, then its identification.

:func:`run_validation` generates perturbed walking of the gait model under known foot-placement
gains (:func:`motionid.walking.synthetic.generate_walking`) and identifies the gains from it
(:func:`motionid.walking.identify.identify_walking`); ``motionid validate walking`` and
``benchmarks/walking_identification.py`` run it.
"""

from __future__ import annotations

import time


def run_validation(speed: float = 1.2, duration: float = 10.0, starts: int = 10, seed: int = 0,
                   noise_deg: float = 0.5, max_iter: int = 1500, progress=None,
                   progress_every: float | None = None) -> tuple[dict, dict, object]:
    """Synthetic walking with a known controller, then its identification (items 3-4).

    ``speed`` is the belt speed [m/s], ``duration`` the length of the walk [s], ``noise_deg`` the
    standard deviation of the angle noise [deg], ``seed`` seeds the perturbation, the noise and
    the random starts, ``max_iter`` is the IPOPT iteration limit of each start and ``progress``
    an optional ``progress(done, total, solution)`` callback; with ``progress_every`` [s] the
    generation, the open-loop initialization and every start print a progress line (iteration,
    objective, constraint violation) to stderr at most that often.

    Returns the validation record (``true``, ``identified``, ``errors_percent``, ``r2``,
    ``r2_per_angle``, ``starts``, timings), the full identification result dict and the
    generator's info.
    """
    from motionid.walking.identify import identify_walking
    from motionid.walking.synthetic import generate_walking

    rec, info = generate_walking(speed=speed, duration=duration, seed=seed, noise_deg=noise_deg,
                                 solver_options={"progress_every": progress_every})
    t0 = time.perf_counter()
    res = identify_walking(rec, starts=starts, seed=seed,
                           solver_options={"max_iter": max_iter, "progress_every": progress_every},
                           progress=progress)
    seconds = time.perf_counter() - t0
    d = res.to_dict()
    true = info["true"]
    ident = d["parameters"] or {}
    out = {
        "speed": speed, "duration": duration, "seed": seed, "noise_deg": noise_deg,
        "true": true, "identified": ident,
        "errors_percent": {k: 100 * (ident[k] - v) / v for k, v in true.items() if k in ident},
        "r2": d["r2"], "r2_per_angle": d["r2_per_angle"],
        "agreeing_starts": d["agreeing_starts"], "spread": d["spread"], "starts": d["starts"],
        "standard_errors": d.get("standard_errors"),
        "weakly_determined": (d.get("uncertainty") or {}).get("weakly_determined"),
        "generation": {"status": info["status"], "iterations": info["iterations"],
                       "seconds": info["seconds"], "nodes": info["nodes"],
                       "rms_from_winter_deg": info["rms_from_winter_deg"]},
        "identification_seconds": seconds,
    }
    return out, d, info
