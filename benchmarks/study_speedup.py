"""Benchmark: a 12-problem x 4-start study on 1 vs 2 local workers, and Dask vs local processes.

Problems: six 20 s windows of the bundled recording (participant 5, trial 3) x PD and FPD,
4 random starts each (48 starts). Each configuration runs into a fresh output folder; the Dask
LocalCluster (2 worker processes, 1 thread each) is started before its clock starts.

    python benchmarks/study_speedup.py [--windows 6] [--starts 4]

Prints wall times, the 2-worker speed-up, and the Dask executor's overhead per start
(extra wall time x workers / starts: worker-seconds per start).
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import tempfile
import time
from pathlib import Path

from motionid.study import parse_study, run_study
from motionid.study.executors import DaskExecutor, LocalExecutor

DATA = Path(__file__).resolve().parents[1] / "motionid" / "data" / "wang2020_p5_t3"


def study(output: Path, windows: int, starts: int):
    wins = [[160.0 + 20 * k, 180.0 + 20 * k] for k in range(windows)]
    return parse_study({
        "name": "speed-up benchmark", "output": str(output), "starts": starts, "seed": 0,
        "solver": {"max_iter": 300, "max_wall_time": 120.0},
        "recordings": [{"id": "p5", "path": str(DATA), "mass": 70.56, "height": 1.79,
                        "windows": wins}],
        "controllers": [{"name": "pd"}, {"name": "fpd"}],
    }, base=output.parent)


def timed(spec, executor) -> tuple[float, dict]:
    t = time.perf_counter()
    run = run_study(spec, executor=executor, progress=False)
    wall = time.perf_counter() - t
    assert run.ran == run.total and run.done + run.failed == run.total
    recs = [json.loads(p.read_text()) for p in spec.output.glob("starts/*/start-*.json")]
    solver = sum(r["seconds"] for r in recs)
    return wall, {"starts": run.total, "succeeded": run.done, "solver_seconds": solver,
                  "params": {(r["problem_id"], r["start"]): r["parameters"] for r in recs}}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--windows", type=int, default=6, help="20 s windows (x PD, FPD) [6]")
    ap.add_argument("--starts", type=int, default=4, help="starts per problem [4]")
    ap.add_argument("--no-dask", action="store_true", help="skip the Dask comparison")
    args = ap.parse_args()
    root = Path(tempfile.mkdtemp(prefix="motionid-bench-"))
    print(f"machine: {platform.processor() or platform.machine()}, {os.cpu_count()} cores; "
          f"{2 * args.windows} problems x {args.starts} starts")
    one, r1 = timed(study(root / "w1", args.windows, args.starts), LocalExecutor(1))
    print(f"local, 1 worker : {one:7.1f} s wall, {r1['solver_seconds']:.1f} s in IPOPT, "
          f"{r1['succeeded']}/{r1['starts']} succeeded")
    two, r2 = timed(study(root / "w2", args.windows, args.starts), LocalExecutor(2))
    print(f"local, 2 workers: {two:7.1f} s wall, {r2['solver_seconds']:.1f} s in IPOPT; "
          f"speed-up {one / two:.2f}x (target >= 1.7x)")
    same = r1["params"] == r2["params"]
    print(f"same parameters from 1 and 2 workers: {same}")
    if args.no_dask:
        return
    import dask
    from distributed import Client, LocalCluster

    with dask.config.set({"distributed.worker.daemon": False}):
        cluster = LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                               dashboard_address=":0")
    client = Client(cluster)
    client.run(lambda: __import__("motionid.study.worker"))  # imports done before the clock
    try:
        dsk, r3 = timed(study(root / "dask", args.windows, args.starts), DaskExecutor(client))
    finally:
        client.close()
        cluster.close()
    n = r3["starts"]
    print(f"dask, 2 workers : {dsk:7.1f} s wall, {r3['solver_seconds']:.1f} s in IPOPT; "
          f"overhead vs local processes {(dsk - two) / n * 1000:+.0f} ms wall per start, "
          f"{(dsk - two) * 2 / n * 1000:+.0f} ms worker time per start")
    print(f"same parameters from Dask and local: {r3['params'] == r2['params']}")


if __name__ == "__main__":
    main()
