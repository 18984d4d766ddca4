"""Time per start with and without ``SolverOptions.skip_unperturbed`` (or with two values of
another solver option, ``--option``), per standing law.

Each law is started at the optimum of the simpler law it contains (``motionid.standing.nesting``: FPD
and the table from PD, FPDTD, LSCTD and the networks from FPD), on ``wang2020_p5_t3`` from
160 s (6 Hz low-pass, 50 nodes/s, midpoint), and solved ``--repeats`` times with each setting,
the two settings alternating, so that a drift in the machine's load reaches both alike. The
inner laws are identified first (two random starts each). Prints per law and setting the
median seconds and iterations, the fit and the ratio of the medians, and writes them as JSON.

Usage::

    python benchmarks/skip_unperturbed.py --laws pd fpd fpdtd lsctd nn table --length 100 \\
        --repeats 3 --output benchmarks/skip_unperturbed.json
    python benchmarks/skip_unperturbed.py --option mumps_scaling --values 0 8 --laws fpd lsctd

The other settings stay at their defaults (``skip_unperturbed`` by law when ``--option`` is
another one). "off" in the table is the first value, "on" the second.
"""

from __future__ import annotations

import argparse
import json
import platform
import sys
import time
from pathlib import Path

import numpy as np

from motionid.bundled import bundled_recording
from motionid.controllers import LookupTable, make_controller
from motionid.identify import identify
from motionid.plants import SegmentParameters, StandingPlant
from motionid.standing.nesting import NESTS_IN

LAWS = ("pd", "fpd", "fpdtd", "lsctd", "nn", "nntd", "table")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--laws", nargs="+", choices=LAWS, default=list(LAWS))
    ap.add_argument("--length", type=float, default=100.0, help="window from 160 s [s] (100)")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--max-wall-time", type=float, default=1800.0)
    ap.add_argument("--max-iter", type=int, default=1000,
                    help="iteration limit; a low one compares the cost of the same iterations "
                         "(they are the same with either setting until the regularization "
                         "would have dropped to zero)")
    ap.add_argument("--option", default="skip_unperturbed",
                    help="the SolverOptions field (or IPOPT option) compared [skip_unperturbed]")
    ap.add_argument("--values", nargs=2, type=json.loads, default=[False, True],
                    help="its two values, as JSON [false true]")
    ap.add_argument("--output", type=Path)
    a = ap.parse_args(argv)
    first, second = a.values

    full = bundled_recording().filtered(6.0)
    rec = full.window(160.0, 160.0 + a.length)
    plant = StandingPlant(SegmentParameters(**full.meta["segments"]))
    common = {"plant": plant, "nodes_per_second": 50, "scheme": "midpoint", "workers": 1}
    inner = {}
    for name in ("pd", "fpd"):
        start = {} if name == "pd" else {"start_from": inner["pd"]}
        inner[name] = identify(rec, name, starts=2, **start, **common)
        print(f"inner {name}: {np.degrees(inner[name].best.rms_total):.3f} deg", flush=True)
    rows = []
    for law in a.laws:
        ctrl = LookupTable.for_data(rec) if law == "table" else make_controller(law)
        src = "pd" if law == "pd" else NESTS_IN[law][0]
        for r in range(a.repeats):
            for skip in ((False, True) if r % 2 == 0 else (True, False)):
                opts = {a.option: second if skip else first, "max_wall_time": a.max_wall_time,
                        "max_iter": a.max_iter}
                res = identify(rec, ctrl, starts=0, start_from=inner[src], solver_options=opts,
                               **common)
                s = res.starts[0]
                rows.append({"law": law, "skip_unperturbed": skip, a.option: opts[a.option],
                             "repeat": r,
                             "status": s.status, "iterations": s.iterations,
                             "seconds": s.seconds,
                             "seconds_per_iteration": s.seconds / max(s.iterations, 1),
                             "rms_deg": float(np.degrees(s.rms_total)) if s.success else None})
                print(f"{law:6s} {a.option}={opts[a.option]!s:5s} repeat {r}: {s.status}, {s.iterations} it, "
                      f"{s.seconds:.1f} s, fit {rows[-1]['rms_deg']}", flush=True)
    print(f"\n{a.option}: off = {first}, on = {second}\n"
          "| law | off: s (median), it | on: s (median), it | fit off / on [deg] | "
          "s per iteration off / on | time ratio off / on |\n|---|---|---|---|---|---|")
    summary = []
    for law in a.laws:
        med = {}
        for skip in (False, True):
            rs = [x for x in rows if x["law"] == law and x["skip_unperturbed"] == skip]
            med[skip] = (float(np.median([x["seconds"] for x in rs])),
                         float(np.median([x["iterations"] for x in rs])),
                         sorted({x["rms_deg"] for x in rs if x["rms_deg"] is not None}),
                         float(np.median([x["seconds_per_iteration"] for x in rs])))
        summary.append({"law": law, "off": med[False], "on": med[True],
                        "ratio": med[False][0] / med[True][0]})
        fits = " / ".join(", ".join(f"{v:.3f}" for v in med[k][2]) or "—" for k in (False, True))
        print(f"| {law} | {med[False][0]:.1f} s, {med[False][1]:.0f} | {med[True][0]:.1f} s, "
              f"{med[True][1]:.0f} | {fits} | {med[False][3]:.3g} / {med[True][3]:.3g} | "
              f"{summary[-1]['ratio']:.2f} |")
    if a.output:
        a.output.write_text(json.dumps({
            "machine": platform.processor() or platform.machine(), "python": sys.version,
            "date": time.strftime("%Y-%m-%d %H:%M"), "length_s": a.length,
            "option": a.option, "values": [first, second], "runs": rows,
            "summary": summary}, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
