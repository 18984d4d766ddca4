"""Practical stability of the identified PD and FPD, deterministic and with 2, 3 and 4 episodes.

The source's Fig. 19 (SPEC §4-5): the deterministic PD is unstable and the stochastic PD with
3 episodes practically stable; the FPD is practically stable in about half of the tests
already deterministic, and stays so with episodes. Here each controller is identified on
160-260 s of ``wang2020_p5_t3`` (6 Hz low-pass, 50 nodes/s, midpoint) and then evaluated with
the full default :func:`motionid.standing.practical_stability.evaluate_stability` (11^4 = 14,641
operating points over the fit's data, 40 s simulations on 260-300 s).

Starts, as the episode rows of BENCHMARKS.md "Every standing controller": the deterministic law
from the source's deterministic gains; M episodes from the deterministic optimum's parameters
and the measured states; the 4-episode PD from the 3-episode optimum's parameters and states
(from the deterministic optimum it does not converge in 600 s). The start matters: the
3-episode PD started from the deterministic optimum's *states* as well ends at another local
optimum, unstable at upright (BENCHMARKS.md). Each finished row is written to ``--output`` at
once, and a rerun skips the rows it holds, so a killed run keeps what it finished.

Usage::

    python benchmarks/stability_episodes.py [--laws pd fpd] [--episodes 1 2 3 4] \\
        --output benchmarks/stability_episodes.json
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import sys
import time
from pathlib import Path

import numpy as np

from motionid import identify
from motionid.bundled import bundled_recording
from motionid.plants import SegmentParameters, StandingPlant
from motionid.standing.practical_stability import data_ranges, evaluate_stability

#: Source gains, Tables XIII-XIV (DET): the deterministic start.
SOURCE = {
    "pd": [883.80, 18.33, 222.05, 8.99, 0.0014, -0.0005],
    "fpd": [341.49, 412.23, 68.84, 47.65, -105.74, 364.04, 19.93, 23.44, -0.0005, -0.0052],
}
#: Where an M-episode law starts: the optimum with this many episodes.
FROM = {("pd", 4): 3}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--laws", nargs="+", choices=sorted(SOURCE), default=["pd", "fpd"])
    ap.add_argument("--episodes", nargs="+", type=int, default=[1, 2, 3, 4])
    ap.add_argument("--output", type=Path, default=Path("benchmarks/stability_episodes.json"))
    a = ap.parse_args(argv)
    full = bundled_recording().filtered(6.0)
    rec = full.window(160.0, 260.0)
    plant = StandingPlant(SegmentParameters(**full.meta["segments"]))
    ranges = data_ranges(rec, plant.coordinate_names)
    held = full.window(260.0, 300.0)
    out = json.loads(a.output.read_text()) if a.output.exists() else {"rows": {}}
    results: dict = {}  # identifications of this run, the starts of later rows
    for law in a.laws:
        for m in sorted(a.episodes):
            key = f"{law}_ep{m}"
            if key in out["rows"]:
                print(f"{key}: kept from {a.output}", flush=True)
                continue
            t0 = time.perf_counter()
            res = _optimum(rec, plant, law, m, results)
            t_id = time.perf_counter() - t0
            row = {"law": law, "episodes": m, "status": res.best.status if res.best else "failed",
                   "identify_s": t_id, "iterations": res.best.iterations if res.best else None}
            if res.best is not None:
                rep = evaluate_stability(plant, res.problem.controller, res.best.parameters,
                                         ranges=ranges, held_out=held).to_dict()
                row.update({
                    "fit_rms_deg": float(np.degrees(res.best.rms_total)),
                    "parameters": res.best.parameters,
                    "upright_eigenvalues": rep["upright_eigenvalues"],
                    "eigen_stable_percent": rep["eigen_stable_percent"],
                    "forward_stable_percent": rep["forward_stable_percent"],
                    "stability_s": rep["seconds"], "grid_points": rep["grid_points"]})
            out["rows"][key] = row
            out["load_average"] = os.getloadavg()
            out["peak_rss_mb"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
            a.output.write_text(json.dumps(out, indent=1))
            print(_line(key, row), flush=True)
    return 0


def _optimum(rec, plant, law: str, m: int, cache: dict):
    """The ``m``-episode optimum by this script's protocol (its start identified first if
    this run has not), kept in ``cache``."""
    if (law, m) not in cache:
        if m == 1:
            res = identify(rec, law, plant=plant, starts=0, initial=[SOURCE[law]], workers=1)
        else:
            src = FROM.get((law, m), 1)
            start = _optimum(rec, plant, law, src, cache)
            if src == 1:  # the deterministic optimum's parameters, the measured states
                res = identify(rec, law, plant=plant, episodes=m, workers=1, starts=0,
                               initial=[start.best.parameters])
            else:  # a fewer-episode optimum: its states are feasible for its episodes
                res = identify(rec, law, plant=plant, episodes=m, workers=1, start_from=start)
        cache[(law, m)] = res
    return cache[(law, m)]


def _line(key: str, row: dict) -> str:
    if "eigen_stable_percent" not in row:
        return f"{key}: {row['status']} after {row['identify_s']:.0f} s"
    ev = max(row["upright_eigenvalues"] or [[float("nan"), 0]], key=lambda z: z[0])
    return (f"{key}: fit {row['fit_rms_deg']:.3f} deg, {row['iterations']} it, "
            f"{row['identify_s']:.0f} s; rightmost upright eigenvalue {ev[0]:+.3f}{ev[1]:+.3f}i; "
            f"eigen-stable {row['eigen_stable_percent']:.1f} %, practically stable "
            f"{row['forward_stable_percent']:.1f} % ({row['stability_s']:.0f} s)")


if __name__ == "__main__":
    sys.exit(main())
