"""NN on the bundled recording from random starts around the pre-trained network (issue 27).

``motionid.identify(rec, NN(...), starts=N)``, the default path of ``motionid identify
--controller nn``: the network is first fitted to the torques the measured states imply
(:mod:`motionid.standing.pretrain`); each random start is that fit plus a uniform
perturbation of ``+-spread`` per weight, from the measured states, with the bounds ``+-band``
around the fit (``--band 0``: the law's own bounds); spread and band replace the law's solver
hints for the run. Prints the pre-training and, per start, its status, iterations, seconds and
fit RMS, and writes them as JSON.

Formulations (``--option name=value``, the :class:`~motionid.controllers.neural.NN` options):
e.g. the source's is ``--option hidden_scale=1 input_scale=1,1,1,1 weight_decay=0`` (slope
0.3 is the default).

Usage::

    python benchmarks/standing_nn_pretrained.py --length 20 --starts 4 \\
        [--option negative_slope=0.3 ...] [--spread 1] [--band 5] --output OUT.json
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

from standing_controllers import held_out_rms  # noqa: E402

from motionid.bundled import bundled_recording
from motionid.controllers import NN
from motionid.core.hints import HINTS
from motionid.core.monitors import Monitors
from motionid.core.solver import SolverOptions
from motionid.identify import identify
from motionid.plants import SegmentParameters, StandingPlant


class SourceUnitsNN(NN):
    """NN whose random starts around the pre-trained network are +-spread of the source's
    units (:meth:`~motionid.controllers.neural.NeuralNetwork.source_units`)."""

    def perturbation_scale(self) -> np.ndarray:
        return self.source_units()


def parse_option(text: str) -> tuple[str, object]:
    """``name=value``: a float, or a comma-separated list of floats."""
    name, _, value = text.partition("=")
    parts = [float(v) for v in value.split(",")]
    return name, parts if "," in value else parts[0]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--start", type=float, default=160.0, help="window start [s] (160)")
    ap.add_argument("--length", type=float, default=100.0, help="window length [s] (100)")
    ap.add_argument("--starts", type=int, default=10)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--spread", type=float, default=1.0)
    ap.add_argument("--band", type=float, default=5.0, help="bounds around the fit (0: the law's)")
    ap.add_argument("--source-units", action="store_true",
                    help="spread and band in the source's units of each weight (NN.source_units)")
    ap.add_argument("--option", nargs="*", default=[], help="NN options name=value")
    ap.add_argument("--max-iter", type=int, default=1000, help="[1000, the default]")
    ap.add_argument("--max-wall-time", type=float, default=900.0, help="per start [900 s]")
    ap.add_argument("--tol", type=float, default=1e-8, help="IPOPT tol [1e-8, the default]")
    ap.add_argument("--workers", type=int, default=1)
    ap.add_argument("--mumps-scaling", type=int, default=None,
                    help="MUMPS scaling of every start (default: the law's hints)")
    ap.add_argument("--progress-every", type=float, default=None,
                    help="an iteration line every this many seconds [s] (none)")
    ap.add_argument("--episodes", type=int, default=1, help="stochastic episodes [1]")
    ap.add_argument("--output", type=Path)
    a = ap.parse_args(argv)

    options = dict(parse_option(o) for o in a.option)
    if "hidden" in options:
        options["hidden"] = int(options["hidden"])
    net = (SourceUnitsNN if a.source_units else NN)(**options)
    full = bundled_recording().filtered(6.0)
    rec = full.window(a.start, a.start + a.length)
    plant = StandingPlant(SegmentParameters(**full.meta["segments"]))
    HINTS["nn"] = replace(HINTS["nn"], pretrained_spread=a.spread,
                          pretrained_band=a.band or None)
    solver = SolverOptions(tol=a.tol, max_iter=a.max_iter, max_wall_time=a.max_wall_time,
                           mumps_scaling=a.mumps_scaling)
    t0 = time.perf_counter()

    def show(done, total, s):
        rms = f"{np.degrees(s.rms_total):.3f}" if s.success else "-"
        print(f"start {s.seed}: {s.status}, {s.iterations} it, {s.seconds:.1f} s, fit {rms} deg",
              flush=True)

    res = identify(rec, net, plant=plant, starts=a.starts, seed=a.seed, workers=a.workers,
                   episodes=a.episodes, solver_options=solver, progress=show,
                   monitors=Monitors(progress_every=a.progress_every))
    pre = res.to_dict(trajectories=False)["problem"]["pretrained"]
    print(f"pretrained: torque RMS {pre['rms_torque']} N m, {pre['iterations']} it, "
          f"{pre['seconds']} s")
    sols = res.starts
    rows = [{"seed": s.seed, "status": s.status, "success": s.success,
             "iterations": s.iterations, "seconds": s.seconds,
             "rms_deg": float(np.degrees(s.rms_total)) if s.success else None,
             "parameters": s.parameters} for s in sols]
    for r in rows:  # forward from the window's first measured state, under its platform motion
        if r["success"]:
            sim = held_out_rms(plant, net, r["parameters"], full, (a.start, a.start + a.length))
            r["simulated_fell_at"], r["simulated_rms_deg"] = sim["fell_at"], [sim["ankle"],
                                                                               sim["hip"]]
            print(f"start {r['seed']}: simulated {a.length:g} s: fell at {sim['fell_at']} s, "
                  f"RMS {sim['ankle']:.2f} / {sim['hip']:.2f} deg")
    ok = [r for r in rows if r["success"]]
    out = {"window": [a.start, a.start + a.length], "options": options, "spread": a.spread,
           "band": a.band, "source_units": a.source_units, "tol": a.tol,
           "mumps_scaling": a.mumps_scaling, "controller": net.to_dict(),
           "episodes": a.episodes, "pretrained": {k: v for k, v in pre.items()
                                                   if k != "parameters"},
           "starts": rows, "converged": len(ok),
           "best_rms_deg": min((r["rms_deg"] for r in ok), default=None),
           "wall_s": time.perf_counter() - t0}
    print(json.dumps({k: v for k, v in out.items() if k != "starts"}))
    if a.output:
        a.output.write_text(json.dumps(out, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
