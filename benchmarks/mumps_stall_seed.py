"""One random start of a standing law on 100 s with IPOPT's detailed log, to see MUMPS stall.

IPOPT at print level 6 writes after every factorization the entries MUMPS needed
("Number of doubles for MUMPS to hold factorization (INFO(9))") and any reallocation
("MUMPS returned INFO(1) = -9 and requires more memory"). When MUMPS delays most pivots the
first grows many times over and one factorization takes minutes. Prints the status,
iterations, seconds, and the smallest and largest INFO(9) of the solve.

Usage::

    python benchmarks/mumps_stall_seed.py --law lsctd --seed 0 --max-wall-time 700 \\
        --options '{"mumps_scaling": 0}' --log lsctd_s0.log
"""

from __future__ import annotations

import argparse
import json
import re
from pathlib import Path

import numpy as np

from motionid.bundled import bundled_recording
from motionid.identify import identify
from motionid.plants import SegmentParameters, StandingPlant


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--law", default="lsctd")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--max-wall-time", type=float, default=700.0)
    ap.add_argument("--options", type=json.loads, default={},
                    help="more solver options as JSON, e.g. '{\"mumps_scaling\": 8}'")
    ap.add_argument("--log", type=Path, required=True, help="IPOPT's log file")
    a = ap.parse_args(argv)

    rec = bundled_recording().window(160.0, 260.0).filtered(6.0)  # as `motionid identify`
    plant = StandingPlant(SegmentParameters(**rec.meta["segments"]))
    so = {"max_wall_time": a.max_wall_time, "print_level": 6, "output_file": str(a.log),
          "file_print_level": 6, **a.options}
    res = identify(rec, a.law, plant=plant, starts=1, seed=a.seed, workers=1, solver_options=so)
    s = res.starts[0]
    sizes = [int(v) for v in re.findall(r"\(INFO\(9\)\) = (\d+)", a.log.read_text())]
    fit = f"{np.degrees(s.rms_total):.3f} deg" if s.success else "-"
    print(f"{a.law} seed {a.seed} {a.options}: {s.status}, {s.iterations} it, {s.seconds:.1f} s, "
          f"fit {fit}; INFO(9) {min(sizes, default=0)}...{max(sizes, default=0)} over "
          f"{len(sizes)} factorizations")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
