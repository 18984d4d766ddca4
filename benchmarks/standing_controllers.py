"""Every standing controller on the bundled recording: fit, held-out validation, time per start.

For PD, FPD, FPDTD, LSCTD, NN, NNTD and the lookup table: identify on ``wang2020_p5_t3``,
160-260 s (100 s, 6 Hz low-pass, 50 nodes/s, midpoint), then simulate the identified closed loop
forward on the held-out 260-300 s from the measured state at 260 s (no noise) and compare with
the data. Also PD and FPD with 2, 3 and 4 episodes (stochastic identification, 0.25 N m noise)
with their upright eigenvalues, against the source's Tables XV-XVI: each from the
deterministic optimum's parameters and the measured states (``--episodes-study``), or chained,
M episodes from the M - 1 episode result's parameters and states (``--episodes-chain``, labels
``<law>_ep<M>_chain``; ``identify(start_from=...)``, whose first M - 1 episodes get the same
noise, so only the new episode's states start infeasible).

Starts: the random starts of :func:`motionid.identify` (seeded, uniform within the bounds) plus
nested starts where a simpler law is a special case (FPD from PD, FPDTD and LSCTD from FPD, the
table from PD, the networks from FPD through ``embed_fpd``) and, for the networks, small random
weights (two for NN, one for NNTD, uniform +-0.3: the +-10 bounds make uniform starts explode);
every network start begins at the FPD optimum's states. Each finished problem is written to
``OUT/<label>.json`` at once and skipped when the script runs again.

Usage::

    python benchmarks/standing_controllers.py --output benchmarks/standing_controllers \\
        --starts 2 [--only pd fpd] [--episodes-study] [--episodes-chain]

Prints per controller: fit RMS [deg], % of the data's RMS explained, held-out RMS [deg],
seconds and iterations per start (median), parameters.
"""

from __future__ import annotations

import argparse
import json
import platform
import resource
import sys
import time
from pathlib import Path

import numpy as np

from motionid.bundled import bundled_recording
from motionid.controllers import FPD, LookupTable, make_controller
from motionid.identify import identify
from motionid.plants import SegmentParameters, StandingPlant
from motionid.standing.batch_simulate import simulate_batch
from motionid.standing.nesting import NESTS_IN, embed

FIT = (160.0, 260.0)
HELD_OUT = (260.0, 300.0)
ORDER = ("pd", "fpd", "fpdtd", "lsctd", "nn", "nntd", "table")


def nested_starts(name: str, done: dict[str, dict], ctrl, rng, small_weights: bool = True) -> list:
    """The simpler identified law embedded (``motionid.standing.nesting``) and, for the networks with
    ``small_weights``, small random weights."""
    inner = next((i for i in NESTS_IN.get(name, ()) if i in done), None)
    nested = [] if inner is None else [embed(ctrl, inner, done[inner]["parameters"],
                                             done[inner].get("controller_config"))]
    if name in ("nn", "nntd") and small_weights:
        nested += [rng.uniform(-0.3, 0.3, ctrl.n_p) for _ in range(2 if name == "nn" else 1)]
    return nested


def held_out_rms(plant, ctrl, params, rec, window=HELD_OUT) -> dict[str, float]:
    """RMS [deg] of simulated minus measured angles on the held-out window (inf if it fell),
    simulated from the measured state at its start (``window``: another one, e.g. the fit's)."""
    held = rec.window(*window)
    dt = 0.01
    n = int(round((window[1] - window[0]) / dt))
    times = held.time[0] + dt * np.arange(n + 1)
    ref = held.angles_at(times, plant.coordinate_names)
    x0 = np.r_[ref[0], held.rates_at(times[:1], plant.coordinate_names)[0]]
    sim = simulate_batch(plant, ctrl, params, x0[None, :], held.interval_acceleration(times), dt,
                         reference=ref)
    data_rms = np.degrees(np.sqrt(np.mean((ref - ref.mean(axis=0)) ** 2, axis=0)))
    err = np.degrees(sim.rms[0])
    return {"ankle": float(err[0]), "hip": float(err[1]),
            "data_ankle": float(data_rms[0]), "data_hip": float(data_rms[1]),
            "fell_at": float(sim.fell_at[0])}


def chain_source(name: str, episodes: int, out: Path, done: dict, rec, plant):
    """What the chained ``episodes``-episode job starts from: the ``episodes - 1`` chain result
    (its JSON keeps the trajectories) or, for 2 episodes, the deterministic optimum re-solved
    from its parameters (a few iterations) for its states."""
    if episodes > 2:
        return out / f"{name}_ep{episodes - 1}_chain.json"
    if name not in done:
        raise SystemExit(f"--episodes-chain needs the deterministic {name} (add it to --only)")
    return identify(rec, make_controller(name), plant=plant, starts=0,
                    initial=[done[name]["parameters"]], workers=1)


def run_one(label, name, episodes, rec, full, plant, starts, done, out, workers, rng, options=None,
            small_weights=True, chain=False):
    path = out / f"{label}.json"
    if path.exists():
        return json.loads(path.read_text())
    # the table's grid spans the data (a wider grid leaves the visited cells weakly determined)
    ctrl = LookupTable.for_data(rec) if name == "table" else make_controller(name, **(options or {}))
    init = nested_starts(name, done, ctrl, rng, small_weights) if episodes == 1 else (
        [done[name]["parameters"]] if name in done else [])
    extra = {}
    if chain:
        init, starts = [], 0
        extra["start_from"] = chain_source(name, episodes, out, done, rec, plant)
    if name in ("nn", "nntd") and episodes == 1 and "fpd" in done:
        # the nested start begins at the FPD optimum's states, so it is feasible from the start
        fpd = identify(rec, FPD(), plant=plant, starts=0, initial=[done["fpd"]["parameters"]],
                       workers=1)
        extra["initial_states"] = fpd.best.states[0]
    t0 = time.perf_counter()
    res = identify(rec, ctrl, plant=plant, starts=starts, seed=0, workers=workers,
                   episodes=episodes, initial=init, **extra,
                   solver_options={"max_iter": 1000, "max_wall_time": 1500.0},
                   progress=lambda d, t, s: print(f"  {label} {d}/{t}: {s.status} "
                                                  f"{s.iterations} it {s.seconds:.0f} s",
                                                  flush=True))
    d = res.to_dict(trajectories=chain)  # a chain's next job starts from its states
    d["wall_seconds"] = time.perf_counter() - t0
    d["label"], d["episodes"] = label, episodes
    ok = [s for s in d["starts"] if s["success"]]
    d["median_seconds_per_start"] = float(np.median([s["seconds"] for s in d["starts"]]))
    d["median_iterations"] = float(np.median([s["iterations"] for s in d["starts"]])) if ok else None
    meas = np.column_stack([rec.angles[j] for j in plant.coordinate_names])
    data_rms = np.degrees(np.sqrt(np.mean((meas - meas.mean(axis=0)) ** 2)))
    d["data_rms_deg"] = float(data_rms)
    if res.best is not None:
        d["explained_percent"] = float(100 * (1 - d["rms_total_deg"] / data_rms))
        d["held_out"] = held_out_rms(plant, ctrl, res.best.parameters, full)
    d["peak_rss_mb"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    path.write_text(json.dumps(d, indent=1))
    return d


def markdown(out: Path) -> str:
    """Table of every finished problem in ``out``."""
    rows = ["| problem | P | fit RMS [deg] | explained | held-out ankle / hip RMS [deg] | "
            "s per start (median) | iterations | starts ok / run | rightmost upright eigenvalue |",
            "|---|---|---|---|---|---|---|---|---|"]
    labels = [*ORDER, "nn_wb2", "nntd_wb2", "nn_nested", "nntd_nested",
              *(f"{n}_ep{m}{c}" for n in ("pd", "fpd") for c in ("", "_chain")
                for m in (2, 3, 4))]
    for label in labels:
        path = out / f"{label}.json"
        if not path.exists():
            continue
        d = json.loads(path.read_text())
        if d["parameters"] is None:
            statuses = ", ".join(sorted({s["status"] for s in d["starts"]}))
            rows.append(f"| {label} | — | failed: {statuses} | | | "
                        f"{d['median_seconds_per_start']:.0f} | | 0 / {len(d['starts'])} | |")
            continue
        ho = d.get("held_out") or {}
        held = ("fell" if not np.isfinite(ho.get("ankle", np.inf)) else
                f"{ho['ankle']:.2f} / {ho['hip']:.2f}")
        ev = d.get("upright_eigenvalues") or []
        right = max(ev, key=lambda z: z[0]) if ev else None
        eig = "n/a" if right is None else f"{right[0]:+.3f}{right[1]:+.3f}i"
        ok = sum(1 for s in d["starts"] if s["success"])
        rows.append(f"| {label} | {len(d['parameters'] or {})} | {d['rms_total_deg']:.3f} | "
                    f"{d.get('explained_percent', float('nan')):.0f} % | {held} | "
                    f"{d['median_seconds_per_start']:.0f} | {d['median_iterations']} | "
                    f"{ok} / {len(d['starts'])} | {eig} |")
    return "\n".join(rows)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--output", default="benchmarks/standing_controllers")
    ap.add_argument("--starts", type=int, default=2, help="random starts per controller [2]")
    ap.add_argument("--only", nargs="+", choices=ORDER, default=list(ORDER))
    ap.add_argument("--episodes-study", action="store_true",
                    help="also PD and FPD with 2, 3, 4 episodes, each from the deterministic "
                         "optimum")
    ap.add_argument("--episodes-chain", action="store_true",
                    help="also PD and FPD with 2, 3, 4 episodes, each from the result with one "
                         "episode fewer (its parameters and states)")
    ap.add_argument("--workers", type=int, default=1)
    ap.add_argument("--table", action="store_true", help="only print the table of finished problems")
    ap.add_argument("--nn-weight-bound", type=float, default=None,
                    help="weight bound of NN and NNTD (default: the controllers' 10); the label "
                         "gets a _wb<value> suffix")
    ap.add_argument("--nested-only", action="store_true",
                    help="networks: only the start nested from FPD (no small random weights); "
                         "the label gets a _nested suffix")
    args = ap.parse_args(argv)
    out = Path(args.output)
    if args.table:
        print(markdown(out))
        return 0
    out.mkdir(parents=True, exist_ok=True)
    full = bundled_recording().filtered(6.0)
    rec = full.window(*FIT)
    plant = StandingPlant(SegmentParameters(**full.meta["segments"]))
    rng = np.random.default_rng(7)
    done: dict[str, dict] = {}
    nn_opts = {} if args.nn_weight_bound is None else {"weight_bound": args.nn_weight_bound}
    suffix = "" if args.nn_weight_bound is None else f"_wb{args.nn_weight_bound:g}"
    suffix += "_nested" if args.nested_only else ""
    jobs = [(n + (suffix if n in ("nn", "nntd") else ""), n, 1) for n in ORDER if n in args.only]
    if args.episodes_study:
        jobs += [(f"{n}_ep{m}", n, m) for n in ("pd", "fpd") for m in (2, 3, 4)]
    if args.episodes_chain:
        jobs += [(f"{n}_ep{m}_chain", n, m) for n in ("pd", "fpd") if n in args.only
                 for m in (2, 3, 4)]
    print(f"machine: {platform.processor() or platform.machine()}, python {sys.version.split()[0]}")
    for label, name, m in jobs:
        print(f"{label}: identifying on {FIT[0]:.0f}-{FIT[1]:.0f} s ...", flush=True)
        d = run_one(label, name, m, rec, full, plant, args.starts, done, out, args.workers, rng,
                    nn_opts if name in ("nn", "nntd") else None, not args.nested_only,
                    chain=label.endswith("_chain"))
        if m == 1:
            done[name] = d
        ho = d.get("held_out") or {}
        print(f"{label}: fit {d['rms_total_deg'] or float('nan'):.3f} deg "
              f"({d.get('explained_percent', float('nan')):.0f} % of {d['data_rms_deg']:.3f} deg "
              f"explained); held-out ankle {ho.get('ankle', float('nan')):.3f} / hip "
              f"{ho.get('hip', float('nan')):.3f} deg; {d['median_seconds_per_start']:.1f} s and "
              f"{d['median_iterations']} iterations per start (median of {len(d['starts'])}); "
              f"{d['agreeing_starts']} agree; eigenvalues {d.get('upright_eigenvalues')}",
              flush=True)
    print(markdown(out))
    return 0


if __name__ == "__main__":
    sys.exit(main())
