"""The impedance validation's conditions with the starts at the data's angles
(``identify_impedance(data_angles=True)``) or at the open-loop initialization's own
(``--own-angles``), on one generated walk (cached as in
``benchmarks/impedance_basin.py``): gains against the truth, baseline error, iterations and
seconds per start.

    python benchmarks/impedance_start_angles.py --cache gen.pkl --conditions 1 2 --instances 2
"""

from __future__ import annotations

import argparse
import json
import time

from impedance_basin import generated

from motionid.walking import impedance_validation
from motionid.walking.impedance_validation import run_impedance_validation


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--duration", type=float, default=10.0)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--cache", default=None, help="pickle of the generated walk (reused)")
    ap.add_argument("--conditions", type=int, nargs="+", default=[1, 2])
    ap.add_argument("--instances", type=int, default=2)
    ap.add_argument("--own-angles", action="store_true",
                    help="start at the initialization's angles (before the change)")
    ap.add_argument("--output", default="impedance_start_angles")
    args = ap.parse_args()
    if not args.own_angles:
        identify = impedance_validation.identify_impedance
        impedance_validation.identify_impedance = (
            lambda *a, **kw: identify(*a, **kw, data_angles=True))
    rec, info = generated(args.duration, args.seed, args.cache)
    t0 = time.perf_counter()
    res = run_impedance_validation(starts=1, conditions=tuple(args.conditions),
                                   instances=args.instances, workers=1, generated=(rec, info),
                                   solver_options={"progress_every": 120},
                                   store=args.output + ".parts")
    res["seconds"] = time.perf_counter() - t0
    with open(args.output + ".json", "w") as f:
        json.dump(res, f, indent=1, default=float)
    for c, r in res["conditions"].items():
        print(f"condition {c}:")
        for g in sorted(r["rel_error"]):
            if g.startswith("kp"):
                print(f"  {g} true {res['true'][g]:.2f} found {r['identified'][g]:.2f} "
                      f"({r['rel_error'][g]} %, {r['bound_error'][g]:.2f} % of its bound)")
        print(f"  baseline {r['baseline_rms_error_percent']:.2f} % RMS; per instance: iterations "
              f"{[x.get('iterations') for x in r['per_instance']]}, seconds "
              f"{[x.get('start_seconds') for x in r['per_instance']]}")


if __name__ == "__main__":
    main()
