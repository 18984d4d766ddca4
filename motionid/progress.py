"""Progress lines for long multi-start runs (to stderr): done/failed counts, status, ETA."""

from __future__ import annotations

import math
import sys
import time
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from motionid.core.solution import Solution


def start_printer(label: str):
    """A ``progress(done, total, solution)`` callback for :func:`motionid.identify` that prints
    one line per finished start with ok/failed counts, status, iterations, fit and ETA (for
    a start that ended unconverged with an iterate, e.g. at the wall-time limit, that
    iterate's fit)."""
    start = time.perf_counter()
    counts = {"ok": 0, "failed": 0}

    def show(done: int, total: int, sol: Solution) -> None:
        counts["ok" if sol.success else "failed"] += 1
        elapsed = time.perf_counter() - start
        eta = elapsed / done * (total - done)
        rms = f"RMS {math.degrees(sol.rms_total):.3f} deg" if sol.success else sol.message
        last = list(sol.rms.values())
        if not sol.success and last and all(map(math.isfinite, last)):  # e.g. a wall-time limit
            whole = math.sqrt(sum(v * v for v in last) / len(last))
            rms += f" (last iterate RMS {math.degrees(whole):.3f} deg)"
        print(f"  [{label}] start {done}/{total} (ok {counts['ok']}, failed {counts['failed']}) "
              f"seed {sol.seed}: {sol.status}, {sol.iterations} it, {sol.seconds:.1f} s, {rms}; "
              f"ETA {eta:.0f} s", file=sys.stderr, flush=True)

    return show
