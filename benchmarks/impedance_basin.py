"""Where condition 1's gain errors come from: the identification's objective at the generation's
truth, the optimum reached from the truth's states and gains at two IPOPT tolerances, and the
optimum reached from the open-loop initialization's states, and from the validation's starts
for exact angles ("the starts' states": the data's angles, the initialization's pelvis and
torques, ``identify_impedance(data_angles=True)``), at the true and at the fitted gains.

    python benchmarks/impedance_basin.py --duration 10 --seed 0 --torque 1e-13 --cache gen.pkl
"""

from __future__ import annotations

import argparse
import pickle
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

from motionid.controllers.impedance import ImpedanceController
from motionid.plants.gait import NQ, GaitPlant
from motionid.walking.gait_cycle import ReferenceCycle
from motionid.walking.identify import walking_solver_options
from motionid.walking.impedance_nlp import _rows, transcribe_impedance
from motionid.walking.impedance_problem import impedance_problem
from motionid.walking.impedance_synthetic import generate_impedance_walking
from motionid.walking.problem import NX

LAW = ImpedanceController()


def generated(duration: float, seed: int, cache: str | None) -> tuple:
    if cache and Path(cache).exists():
        return pickle.loads(Path(cache).read_bytes())
    t0 = time.perf_counter()
    rec, info = generate_impedance_walking(1.2, duration, seed, 1, workers=1)
    info = {k: v for k, v in info.items() if k != "identification"}
    print(f"generation: {time.perf_counter() - t0:.0f} s", flush=True)
    if cache:
        Path(cache).write_bytes(pickle.dumps((rec, info)))
    return rec, info


def report(label: str, sol, true: dict, truth_states: np.ndarray, problem) -> None:
    p = sol.parameters
    miss = np.degrees(np.linalg.norm(sol.states[0][:, 2:NQ] - problem.measured, axis=1))
    k = int(np.argmax(miss))
    tb = np.array([true[n] for n in LAW.baseline_names])
    base = np.array([p[n] for n in LAW.baseline_names])
    err = np.degrees(np.sqrt(np.mean((sol.states[0][:, 2:NQ] - truth_states[:, 2:NQ]) ** 2)))
    print(f"{label}: {sol.status}, {sol.iterations} iterations, {sol.seconds:.0f} s, objective "
          f"{sol.objective:.4e}; angles {err:.4f} deg RMS from the truth's; baseline "
          f"{100 * np.sqrt(np.mean((base - tb) ** 2)) / np.sqrt(np.mean(tb ** 2)):.2f} % RMS; "
          f"largest misfit {miss[k]:.3f} deg at {problem.time[k]:.2f} s (phase "
          f"{problem.cycles.phase(LAW.phases)[k] + 1}), median {np.median(miss):.4f} deg")
    print("    Kp (true): " + ", ".join(f"{n} {p[n]:.2f} ({true[n]:.2f})"
                                        for n in LAW.gain_names if n.startswith("kp")), flush=True)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--duration", type=float, default=10.0)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--torque", type=float, default=1e-13, help="torque smoothing weight")
    ap.add_argument("--cache", default=None, help="pickle of the generated walk (reused)")
    args = ap.parse_args()
    rec, info = generated(args.duration, args.seed, args.cache)
    for leg in ("right", "left"):
        on = np.flatnonzero(np.diff(rec.stance[leg]) == 1) + 1
        print(f"{leg} heel strikes [s]: " + " ".join(f"{t:.2f}" for t in rec.time[on]))
    true = info["true"]
    p_true = np.array([true[n] for n in LAW.parameter_names])
    pb = impedance_problem(rec, GaitPlant(), LAW,
                           reference=ReferenceCycle.from_dict(rec.meta["reference_cycle"]),
                           weights={"torque": args.torque})
    idx = np.searchsorted(np.round(rec.time, 9), np.round(pb.time, 9))
    truth = np.column_stack([info["states"][idx], info["torques"][idx]])
    truth[:, [NX + r for r in _rows(pb)]] = 0.0
    truth[0, NX:] = 0.0
    for tol in (1e-6, 1e-10):
        solver, _ = walking_solver_options({"tol": tol, "max_iter": 3000})
        tw = transcribe_impedance(pb, solver)
        z = tw.layout.pack(truth[None], p_true)
        if tol == 1e-6:
            g = np.abs(np.asarray(tw.functions["constraints"](z))).max()
            print(f"truth: objective {float(tw.functions['objective'](z)):.4e}, largest "
                  f"constraint violation {g:.1e}")
        tw = replace(tw, baseline_start=p_true[LAW.n_gains:])
        report(f"from the truth, tol {tol:g}", tw.solve(p_true, 0, states=truth), true,
               truth[:, :NX], pb)
    ready = tw.prepare(data_angles=True)  # the data's angles, the initialization's rest
    own = ready.with_start(np.column_stack([ready.open_loop.states[0],
                                            ready.open_loop.extras["torques"]]))
    for where, t in (("the initialization's states", own), ("the starts' states", ready)):
        for label, p0 in (("true gains", p_true), ("fitted gains", ready.law_start)):
            report(f"from {where}, {label}, tol 1e-10", t.solve(p0, 0), true, truth[:, :NX], pb)


if __name__ == "__main__":
    main()
