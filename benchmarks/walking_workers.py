"""Walking starts side by side: wall time of a walking identification with 1 and 2 workers.

The question: do walking starts now run in worker processes like standing ones, and what do
two workers buy on this machine? Problem: the bundled 0.8 m/s synthetic walk, a window of
``--window`` seconds, states from the data (``init="data"``, one stage), ``--starts`` random
starts of ``--max-iter`` iterations each (so every start does the same work), identified with
``--workers`` 1 and 2 in turn, ``--repeats`` times; prints the median wall time and the
per-start seconds and iterations.

    python benchmarks/walking_workers.py --window 0 2.5 --starts 2 --max-iter 20 --repeats 3
"""

from __future__ import annotations

import argparse
import os
import statistics
import time

import motionid
from motionid.bundled import bundled_walk


def run(workers: int, window: tuple[float, float], starts: int, max_iter: int) -> dict:
    """One identification; its wall time [s] and per-start seconds and iterations."""
    rec, _ = bundled_walk()
    t0 = time.perf_counter()
    res = motionid.identify(rec, starts=starts, workers=workers, window=window, init="data",
                            two_stage=False, solver_options={"max_iter": max_iter})
    return {"wall_s": time.perf_counter() - t0,
            "start_s": [round(s.seconds, 1) for s in res.starts],
            "iterations": [s.iterations for s in res.starts]}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--window", nargs=2, type=float, default=(0.0, 2.5))
    ap.add_argument("--starts", type=int, default=2)
    ap.add_argument("--max-iter", type=int, default=20)
    ap.add_argument("--repeats", type=int, default=3)
    a = ap.parse_args()
    print(f"{os.cpu_count()} cores; window {a.window} s, {a.starts} starts x {a.max_iter} "
          f"iterations, {a.repeats} repeats")
    rows = {w: [] for w in (1, 2)}
    for _ in range(a.repeats):
        for w in rows:  # interleaved, so that load drifts hit both alike
            r = run(w, tuple(a.window), a.starts, a.max_iter)
            rows[w].append(r)
            print(f"  workers {w}: {r['wall_s']:.1f} s wall; starts {r['start_s']} s, "
                  f"{r['iterations']} iterations", flush=True)
    med = {w: statistics.median(r["wall_s"] for r in rs) for w, rs in rows.items()}
    print("| workers | median wall time [s] | per-start time [s] (median) |")
    print("|---|---|---|")
    for w, rs in rows.items():
        per = statistics.median(s for r in rs for s in r["start_s"])
        print(f"| {w} | {med[w]:.1f} | {per:.1f} |")
    print(f"speed-up of 2 workers: {med[1] / med[2]:.2f}x")


if __name__ == "__main__":
    main()
