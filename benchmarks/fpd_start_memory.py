"""Peak memory of FPD random starts on the demo's 100 s, by MUMPS scaling (issue 28, target 5).

Each start runs in a fresh process (its peak RSS is its own), with the demo's solver limits
(300 iterations, 120 s); printed per seed: status, iterations, seconds, fit RMS and the peak
RSS. Command: ``python benchmarks/fpd_start_memory.py --seeds 1 2 4 6 9 --scaling 0 8``.
"""

from __future__ import annotations

import argparse
import json
import resource
import subprocess
import sys


def one(seed: int, scaling: int) -> dict:
    """One FPD random start ``seed`` (the demo's seeds) with MUMPS scaling ``scaling``."""
    import numpy as np

    from motionid.bundled import bundled_recording
    from motionid.controllers import FPD
    from motionid.core.multistart import start_parameters
    from motionid.core.solver import SolverOptions
    from motionid.plants import SegmentParameters, StandingPlant
    from motionid.standing.nlp import transcribe
    from motionid.standing.problem import IdentificationProblem

    rec = bundled_recording()
    plant = StandingPlant(SegmentParameters(**rec.meta["segments"]))
    pb = IdentificationProblem.from_recording(rec.window(160.0, 260.0).filtered(6.0), plant,
                                              FPD())
    tp = transcribe(pb, SolverOptions(max_iter=300, max_wall_time=120.0, mumps_scaling=scaling))
    built = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss // 1024
    sol = tp.solve(start_parameters(pb, 0, seed), seed=seed)
    return {"seed": seed, "scaling": scaling, "status": sol.status, "iterations": sol.iterations,
            "seconds": round(sol.seconds, 1),
            "rms_deg": round(float(np.degrees(sol.rms_total)), 4) if sol.success else None,
            "rss_built_mb": built,
            "peak_rss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss // 1024}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--seeds", type=int, nargs="+", default=[1, 2, 4, 6, 9])
    ap.add_argument("--scaling", type=int, nargs="+", default=[0, 8])
    ap.add_argument("--one", type=int, nargs=2, metavar=("SEED", "SCALING"), help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.one:
        print(json.dumps(one(*args.one)))
        return
    print(f"{'seed':>5}{'scaling':>8}  {'status':<28}{'it':>5}{'s':>7}{'RMS deg':>9}"
          f"{'RSS built':>11}{'peak RSS':>10}")
    for scaling in args.scaling:
        for seed in args.seeds:
            done = subprocess.run([sys.executable, __file__, "--one", str(seed), str(scaling)],
                                  capture_output=True, text=True, check=True)
            r = json.loads(done.stdout.splitlines()[-1])
            rms = "" if r["rms_deg"] is None else f"{r['rms_deg']:.4f}"
            print(f"{seed:>5}{scaling:>8}  {r['status']:<28}{r['iterations']:>5}"
                  f"{r['seconds']:>7.1f}{rms:>9}{r['rss_built_mb']:>9} MB{r['peak_rss_mb']:>7} MB",
                  flush=True)


if __name__ == "__main__":
    main()
