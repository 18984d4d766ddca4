"""MUMPS orderings on the gait families' synthetic generations: seconds and iterations of the
foot-placement and the impedance generation with each ordering, one after the other in one
process.

    python benchmarks/gait_orderings.py --family walking --duration 3 --orders 7 6
"""

from __future__ import annotations

import argparse
import time

from motionid.walking.impedance_synthetic import generate_impedance_walking
from motionid.walking.synthetic import generate_walking


def run(family: str, duration: float, seed: int, order: int, limit: float) -> str:
    options = {"mumps_pivot_order": order, "max_wall_time": limit}
    t0 = time.perf_counter()
    try:
        if family == "walking":
            _, info = generate_walking(speed=1.2, duration=duration, seed=seed,
                                       solver_options=options)
            detail = f"{info['status']}, {info['iterations']} iterations"
        else:
            _, info = generate_impedance_walking(1.2, duration, seed, 1, workers=1,
                                                 solver_options=options)
            gen = info["identification"].best
            detail = f"{gen.status}, {gen.iterations} iterations"
    except Exception as exc:  # a generation that fails is a result here
        detail = f"failed: {exc}"
    return f"{family} {duration:g} s, ordering {order}: {time.perf_counter() - t0:.0f} s, {detail}"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--family", choices=["walking", "impedance"], default="walking")
    ap.add_argument("--duration", type=float, default=3.0)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--orders", type=int, nargs="+", default=[7, 6])
    ap.add_argument("--limit", type=float, default=1800.0, help="wall-time limit per solve [s]")
    args = ap.parse_args()
    for order in args.orders:
        print(run(args.family, args.duration, args.seed, order, args.limit), flush=True)


if __name__ == "__main__":
    main()
