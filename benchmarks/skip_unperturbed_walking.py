"""The walking identification with and without ``SolverOptions.skip_unperturbed``.

The acceptance problem of the walking identification (``tests/data/synthetic_walking_0.8.csv``:
10 s of synthetic walking at 0.8 m/s with 0.5 deg noise, one random start, seed 0, at most
1500 iterations a stage) solved with each setting in turn. Prints and writes per setting the
seconds and iterations of the open-loop stage and of the start (both of its stages), IPOPT's
status, the objective, R^2 and the errors of the identified parameters from the truth.

Usage::

    python benchmarks/skip_unperturbed_walking.py --settings on off \\
        --output benchmarks/skip_unperturbed_walking.json
"""

from __future__ import annotations

import argparse
import json
import platform
import time
from pathlib import Path

from motionid.io.walking_csv import read_walking_csv
from motionid.walking.identify import identify_walking

DATA = Path(__file__).resolve().parents[1] / "tests" / "data"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--settings", nargs="+", choices=("on", "off"), default=["on", "off"])
    ap.add_argument("--duration", type=float, default=None, help="window from the start [s] (all)")
    ap.add_argument("--max-iter", type=int, default=1500)
    ap.add_argument("--output", type=Path)
    a = ap.parse_args(argv)

    rec = read_walking_csv(DATA / "synthetic_walking_0.8.csv")
    true = json.loads((DATA / "synthetic_walking_0.8_truth.json").read_text())["true"]
    window = None if a.duration is None else (float(rec.time[0]), float(rec.time[0]) + a.duration)
    rows = []
    for setting in a.settings:
        t0 = time.perf_counter()
        res = identify_walking(rec, starts=1, seed=0, window=window,
                               solver_options={"max_iter": a.max_iter,
                                               "skip_unperturbed": setting == "on"})
        total = time.perf_counter() - t0
        ol, st = res.open_loop, res.starts[0]
        errors = {k: 100.0 * (v / true[k] - 1.0) for k, v in st.parameters.items()}
        row = {"setting": setting, "total_seconds": total,
               "open_loop": {"status": ol.status, "iterations": ol.iterations,
                             "seconds": ol.seconds, "objective": ol.objective},
               "start": {"status": st.status, "iterations": st.iterations, "seconds": st.seconds,
                         "objective": st.objective},
               "r2": res.r2[0], "parameters": st.parameters, "errors_percent": errors}
        rows.append(row)
        print(f"{setting:>3}: open loop {ol.status} {ol.iterations} it {ol.seconds:.1f} s; "
              f"start {st.status} {st.iterations} it {st.seconds:.1f} s, objective "
              f"{st.objective:.4e}, R2 {res.r2[0]:.4f}; errors % "
              + ", ".join(f"{k} {v:+.1f}" for k, v in errors.items()), flush=True)
    if a.output:
        a.output.write_text(json.dumps({"date": time.strftime("%Y-%m-%d %H:%M"),
                                        "machine": platform.platform(), "rows": rows}, indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
