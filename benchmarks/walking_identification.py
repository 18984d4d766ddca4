"""Benchmark: synthetic walking generation and time per start of the walking identification.

Usage::

    python benchmarks/walking_identification.py [--duration 10] [--speed 1.2] [--starts 2]
        [--output benchmarks/walking_identification.json]

Prints and writes: generation time and iterations, per start wall time, IPOPT iterations and
status, the identified parameters and their errors, R^2, and the peak resident memory of the
process (MB).
"""

from __future__ import annotations

import argparse
import json
import resource
import time
from pathlib import Path


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--duration", type=float, default=10.0)
    ap.add_argument("--speed", type=float, default=1.2)
    ap.add_argument("--starts", type=int, default=2)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--output", default="benchmarks/walking_identification.json")
    a = ap.parse_args()

    from motionid.walking.validation import run_validation

    t0 = time.perf_counter()

    def progress(i, n, s):
        print(f"start {i}/{n}: {s.status}, {s.iterations} it, {s.seconds:.1f} s, "
              f"objective {s.objective:.4g}", flush=True)

    out, _, _ = run_validation(a.speed, a.duration, a.starts, a.seed, 0.5, 1500, progress)
    out["total_seconds"] = time.perf_counter() - t0
    out["peak_rss_mb"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    out["per_start"] = [{"seconds": s["seconds"], "iterations": s["iterations"],
                         "status": s["status"]} for s in out["starts"]]
    Path(a.output).write_text(json.dumps(out, indent=1))
    print(json.dumps({k: out[k] for k in ("generation", "per_start", "identified", "errors_percent",
                                          "r2", "peak_rss_mb")}, indent=1))


if __name__ == "__main__":
    main()
