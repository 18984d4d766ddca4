"""Evaluation time of a walking NLP's exact derivatives: assembled from per-interval blocks
(what the solver uses) against CasADi's own AD of the same objective and constraint graph
(what the first versions used), on windows of the bundled walk; the impedance family
(windows from 0.5 s) or the foot-placement family (from 0 s).

    python benchmarks/assembled_derivatives.py --windows 3 6 --repeat 5
    python benchmarks/assembled_derivatives.py --windows 3.1 --init   # also the initialization
    python benchmarks/assembled_derivatives.py --family foot-placement --windows 2 4 --repeat 5
"""

from __future__ import annotations

import argparse
import time

import casadi as ca
import numpy as np

from motionid.bundled import bundled_walk


def median_seconds(fn, args, repeat: int) -> float:
    times = []
    for _ in range(repeat):
        t = time.perf_counter()
        fn(*args)
        times.append(time.perf_counter() - t)
    return float(np.median(times))


def transcribed(family: str, rec, length: float):
    """The family's NLP on ``length`` seconds of ``rec`` and a point to evaluate it at."""
    if family == "impedance":
        from motionid.controllers.impedance import ImpedanceController
        from motionid.walking.impedance_nlp import transcribe_impedance
        from motionid.walking.impedance_problem import impedance_problem

        pb = impedance_problem(rec, controller=ImpedanceController(), window=(0.5, 0.5 + length))
        tw = transcribe_impedance(pb)
    else:
        from motionid.walking.problem import walking_problem
        from motionid.walking.transcription import transcribe_walking

        pb = walking_problem(rec, window=(0.0, length))
        tw = transcribe_walking(pb)
    return pb, tw, tw.layout.pack(tw.data_nodes()[None], 0.5 * (pb.lower + pb.upper))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--family", choices=("impedance", "foot-placement"), default="impedance")
    ap.add_argument("--windows", type=float, nargs="+", default=[3.0, 6.0],
                    help="window lengths [s]")
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--init", action="store_true",
                    help="also run the open-loop initialization and print its iterations, seconds")
    args = ap.parse_args()
    rec, _ = bundled_walk()
    print("| window [s] | nodes | unknowns | build [s] | Jacobian assembled / AD [s] | "
          "Hessian assembled / AD [s] | AD derivation [s] |")
    print("|--:|--:|--:|--:|--:|--:|--:|")
    for length in args.windows:
        t = time.perf_counter()
        pb, tw, z = transcribed(args.family, rec, length)
        build = time.perf_counter() - t
        fns = tw.functions
        lam = np.ones(tw.n_constraints)
        t = time.perf_counter()
        zs, ls = ca.MX.sym("z", z.size), ca.MX.sym("l", lam.size)
        f, g = fns["objective"](zs), fns["constraints"](zs)
        jac_ad = ca.Function("jac_ad", [zs], [ca.jacobian(g, zs)])
        hess_ad = ca.Function("hess_ad", [zs, ls], [ca.triu(ca.hessian(f + ca.dot(ls, g), zs)[0])])
        derive = time.perf_counter() - t
        ja = median_seconds(fns["jacobian"], [z], args.repeat)
        jd = median_seconds(jac_ad, [z], args.repeat)
        ha = median_seconds(fns["hessian"], [z, 1.0, lam], args.repeat)
        hd = median_seconds(hess_ad, [z, lam], args.repeat)
        print(f"| {length:g} | {pb.n_nodes} | {tw.layout.size} | {build:.1f} | {ja:.3f} / {jd:.3f} "
              f"| {ha:.3f} / {hd:.3f} | {derive:.1f} |", flush=True)
        if args.init:
            t = time.perf_counter()
            init = tw.prepare().open_loop
            print(f"initialization: {init.status}, {init.iterations} iterations, "
                  f"{time.perf_counter() - t:.0f} s", flush=True)


if __name__ == "__main__":
    main()
