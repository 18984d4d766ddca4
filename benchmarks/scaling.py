"""How motionid's PD identification cost grows with the data length.

Prints, per length, the median over repeats of construction time, solve time, iterations and
solve time per iteration per node (the linear-algebra and evaluation cost of one IPOPT iteration),
for each MUMPS ordering asked for (``--orders``; runs alternate between them).

    python benchmarks/scaling.py --lengths 10 30 100 300 --repeats 3 --orders 7 6
"""

from __future__ import annotations

import argparse
import os
import statistics
import time

os.environ.setdefault("OMP_NUM_THREADS", "1")

import numpy as np  # noqa: E402

from motionid.bundled import bundled_recording  # noqa: E402
from motionid.controllers import PD  # noqa: E402
from motionid.core.solver import QAMD, SolverOptions  # noqa: E402
from motionid.plants import SegmentParameters, StandingPlant  # noqa: E402
from motionid.standing.nlp import transcribe  # noqa: E402
from motionid.standing.problem import IdentificationProblem  # noqa: E402

P0 = np.array([500.0, 50.0, 500.0, 50.0, 0.0, 0.0])


def measure(length: float, order: int) -> dict:
    rec = bundled_recording()
    plant = StandingPlant(SegmentParameters(**rec.meta["segments"]))
    t0 = 160.0 if length <= 100 else 5.0
    t = time.perf_counter()
    pb = IdentificationProblem.from_recording(rec.window(t0, t0 + length).filtered(6.0), plant, PD())
    tp = transcribe(pb, SolverOptions(mumps_pivot_order=order))
    build = time.perf_counter() - t
    sol = tp.solve(P0)
    return {"build": build, "solve": sol.seconds, "iterations": sol.iterations,
            "us_per_node_iter": 1e6 * sol.seconds / sol.iterations / pb.n_nodes,
            "rms_deg": float(np.degrees(sol.rms_total)), "nodes": pb.n_nodes}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--lengths", type=float, nargs="+", default=[10, 30, 100, 300])
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--orders", type=int, nargs="+", default=[QAMD],
                    help="MUMPS orderings (IPOPT's mumps_pivot_order) to compare")
    args = ap.parse_args()
    print(f"{'data [s]':>8} {'order':>5} {'nodes':>6} {'build [s]':>9} {'solve [s]':>9} "
          f"{'iter':>5} {'us/node/iter':>12} {'RMS [deg]':>9}")
    for length in args.lengths:
        runs: dict[int, list[dict]] = {o: [] for o in args.orders}
        for _ in range(args.repeats):
            for o in args.orders:
                runs[o].append(measure(length, o))
        for o, rs in runs.items():
            med = {k: statistics.median(r[k] for r in rs) for k in rs[0]}
            print(f"{length:>8.0f} {o:>5} {int(med['nodes']):>6} {med['build']:>9.3f} "
                  f"{med['solve']:>9.3f} {int(med['iterations']):>5} "
                  f"{med['us_per_node_iter']:>12.1f} {med['rms_deg']:>9.4f}", flush=True)


if __name__ == "__main__":
    main()
