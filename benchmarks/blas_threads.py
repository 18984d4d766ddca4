"""Two starts side by side (``identify(..., workers=2)``) with one BLAS thread each (the
default since ``motionid.core.blas_threads``) and with OpenBLAS's own thread count, interleaved.

Problem: NNTD on the bundled recording, 160 s + ``--length``, the FPD optimum embedded
(``embed_fpd``) and a second start of the same weights plus uniform noise (+-0.05), both from
the FPD optimum's states; IPOPT stopped after ``--iterations`` iterations, so every start
does the same work. Prints the seconds per start of each run and the medians.

Usage::

    python benchmarks/blas_threads.py [--length 100] [--iterations 20] [--repeats 3]
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys

import numpy as np

from motionid import multistart
from motionid.bundled import bundled_recording
from motionid.controllers import FPD, NNTD
from motionid.identify import identify
from motionid.plants import SegmentParameters, StandingPlant


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--length", type=float, default=100.0)
    ap.add_argument("--iterations", type=int, default=20)
    ap.add_argument("--repeats", type=int, default=3)
    a = ap.parse_args(argv)
    full = bundled_recording().filtered(6.0)
    rec = full.window(160.0, 160.0 + a.length)
    plant = StandingPlant(SegmentParameters(**full.meta["segments"]))
    fpd = identify(rec, FPD(), plant=plant, starts=2, workers=1)
    net = NNTD()
    p0 = net.embed_fpd(fpd.best.parameters)
    p1 = np.clip(p0 + np.random.default_rng(1).uniform(-0.05, 0.05, p0.size), -10, 10)
    real = multistart.limit_blas_threads
    print(f"cores {os.cpu_count()}, NNTD {a.length:g} s, {a.iterations} iterations per start",
          flush=True)
    times: dict[str, list[float]] = {"one thread": [], "default": []}
    for r in range(a.repeats):
        for label in times:
            multistart.limit_blas_threads = real if label == "one thread" else (lambda n: [])
            res = identify(rec, net, plant=plant, starts=0, initial=[p0, p1], workers=2,
                           initial_states=fpd.best.states[0],
                           solver_options={"max_iter": a.iterations})
            secs = [s.seconds for s in res.starts]
            times[label] += secs
            print(f"repeat {r + 1} {label:10s}: " + ", ".join(f"{s:.1f}" for s in secs)
                  + " s per start", flush=True)
    multistart.limit_blas_threads = real
    med = {k: statistics.median(v) for k, v in times.items()}
    print(f"median s per start: one thread {med['one thread']:.1f}, default {med['default']:.1f}"
          f" (default / one thread {med['default'] / med['one thread']:.2f})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
