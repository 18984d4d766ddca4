"""Benchmark: time per start (and of the shared open-loop initialization) of the walking
identification, on the bundled synthetic walk or on freshly generated walking.

Usage::

    python benchmarks/walking_identification.py --bundled [--window 0 10] [--starts 1]
        [--output benchmarks/walking_identification_bundled.json]
    python benchmarks/walking_identification.py [--duration 10] [--speed 1.2] [--starts 2]
        [--output benchmarks/walking_identification.json]

``--bundled`` identifies the bundled 10 s walk at 0.8 m/s (``motionid/data/
synthetic_walking_0.8``, seed 0) without generating it; otherwise the walk is generated
first (its time and iterations are reported). Prints and writes: per start wall time, IPOPT
iterations, seconds per iteration and status, the same for the open-loop initialization, the
identified parameters and their errors, R^2, and the peak resident memory of the process (MB).
Progress lines (iteration, objective, constraint violation) go to stderr every
``--progress-every`` seconds.
"""

from __future__ import annotations

import argparse
import json
import resource
import time
from pathlib import Path


def _timing(iterations: int, seconds: float, status: str, objective: float) -> dict:
    return {"iterations": iterations, "seconds": seconds, "status": status,
            "seconds_per_iteration": seconds / max(iterations, 1), "objective": objective}


def bundled(window: tuple[float, float], starts: int, seed: int, max_iter: int,
            progress_every: float, progress) -> dict:
    """Identification of the bundled walk: timings, parameters, errors against the truth."""
    from motionid.bundled import bundled_walk
    from motionid.walking.identify import identify_walking

    rec, true = bundled_walk()
    t0 = time.perf_counter()
    res = identify_walking(rec, starts=starts, seed=seed, window=window, workers=1,
                           solver_options={"max_iter": max_iter,
                                           "progress_every": progress_every},
                           progress=progress)
    d = res.to_dict()
    init = res.extras.get("open_loop_initialization")
    ident = d["parameters"] or {}
    return {"window": list(window), "true": true, "identified": ident,
            "errors_percent": {k: 100 * (ident[k] - v) / v for k, v in true.items()
                               if k in ident},
            "r2": d["r2"], "starts": d["starts"], "identification_seconds":
            time.perf_counter() - t0,
            "initialization": None if init is None else _timing(
                init.iterations, init.seconds, init.status, init.objective)}


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--bundled", action="store_true", help="the bundled walk, no generation")
    ap.add_argument("--window", type=float, nargs=2, default=[0.0, 10.0],
                    help="window of the bundled walk [s]")
    ap.add_argument("--duration", type=float, default=10.0)
    ap.add_argument("--speed", type=float, default=1.2)
    ap.add_argument("--starts", type=int, default=2)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--max-iter", type=int, default=1500)
    ap.add_argument("--progress-every", type=float, default=30.0)
    ap.add_argument("--output", default="benchmarks/walking_identification.json")
    a = ap.parse_args()

    t0 = time.perf_counter()

    def progress(i, n, s):
        print(f"start {i}/{n}: {s.status}, {s.iterations} it, {s.seconds:.1f} s, "
              f"objective {s.objective:.4g}", flush=True)

    if a.bundled:
        out = bundled(tuple(a.window), a.starts, a.seed, a.max_iter, a.progress_every, progress)
    else:
        from motionid.walking.validation import run_validation

        out, _, _ = run_validation(a.speed, a.duration, a.starts, a.seed, 0.5, a.max_iter,
                                   progress, progress_every=a.progress_every)
    out["total_seconds"] = time.perf_counter() - t0
    out["peak_rss_mb"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    out["per_start"] = [_timing(s["iterations"], s["seconds"], s["status"], s["objective"])
                        for s in out["starts"]]
    Path(a.output).write_text(json.dumps(out, indent=1))
    keys = ("generation", "initialization", "per_start", "identified", "errors_percent", "r2",
            "total_seconds", "peak_rss_mb")
    print(json.dumps({k: out[k] for k in keys if k in out}, indent=1))


if __name__ == "__main__":
    main()
