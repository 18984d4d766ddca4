"""NN and NNTD on the bundled recording, started from the FPD optimum (weights and states).

The FPD optimum is re-solved on the window (from ``--fpd-json`` parameters, or from two random
starts), the network is set to the FPD law (``embed_fpd``) and IPOPT starts from the FPD
solution's states, so the start is feasible and already fits as well as FPD. Reports the fit,
the held-out forward simulation (260-300 s, as ``standing_controllers.py``), iterations,
seconds and peak memory, and writes them as JSON.

Usage::

    python benchmarks/standing_networks.py --network nn --length 100 \\
        [--fpd-json OUT/fpd.json] [--weight-decay 1e-4] [--warm-start] --output nn_100.json
"""

from __future__ import annotations

import argparse
import json
import resource
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

from standing_controllers import held_out_rms  # noqa: E402

from motionid.bundled import bundled_recording  # noqa: E402
from motionid.controllers import FPD, NN, NNTD  # noqa: E402
from motionid.core.solver import SolverOptions  # noqa: E402
from motionid.identify import identify  # noqa: E402
from motionid.plants import SegmentParameters, StandingPlant  # noqa: E402
from motionid.standing.nesting import embed  # noqa: E402
from motionid.standing.nlp import transcribe  # noqa: E402
from motionid.standing.problem import IdentificationProblem  # noqa: E402


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--network", choices=("nn", "nntd"), default="nn")
    ap.add_argument("--length", type=float, default=100.0, help="window from 160 s [s] (100)")
    ap.add_argument("--fpd-json", type=Path, help="FPD result JSON whose parameters start FPD")
    ap.add_argument("--weight-decay", type=float, default=1e-4)
    ap.add_argument("--max-wall-time", type=float, default=1800.0)
    ap.add_argument("--max-iter", type=int, default=1000)
    ap.add_argument("--ipopt-log", type=Path,
                    help="IPOPT's iteration log (print level 5) of the network solve, to follow it")
    ap.add_argument("--warm-start", action="store_true",
                    help="IPOPT's warm-start settings for the network (SolverOptions.warm_start)")
    ap.add_argument("--output", type=Path)
    a = ap.parse_args(argv)

    full = bundled_recording().filtered(6.0)
    rec = full.window(160.0, 160.0 + a.length)
    plant = StandingPlant(SegmentParameters(**full.meta["segments"]))
    if a.fpd_json:
        fpd0 = json.loads(a.fpd_json.read_text())["parameters"]
    else:
        fpd0 = identify(rec, FPD(), plant=plant, starts=2, workers=1).best.parameters
    pf = IdentificationProblem.from_recording(rec, plant, FPD(), nodes_per_second=50,
                                              scheme="midpoint")
    sf = transcribe(pf, SolverOptions()).solve(FPD().check_parameters(fpd0))
    print(f"FPD: {sf.status}, {sf.iterations} it, {sf.seconds:.1f} s, "
          f"{np.degrees(sf.rms_total):.3f} deg", flush=True)
    net = (NN if a.network == "nn" else NNTD)(weight_decay=a.weight_decay)
    pn = IdentificationProblem.from_recording(rec, plant, net, nodes_per_second=50,
                                              scheme="midpoint")
    t0 = time.perf_counter()
    log = {"output_file": str(a.ipopt_log), "file_print_level": 5} if a.ipopt_log else {}
    tn = transcribe(pn, SolverOptions(max_iter=a.max_iter, max_wall_time=a.max_wall_time,
                                      warm_start=a.warm_start, extra=log))
    build = time.perf_counter() - t0
    sn = tn.solve(embed(net, "fpd", sf.parameters), states=sf.states)
    out = {"network": a.network, "length_s": a.length, "weight_decay": a.weight_decay,
           "warm_start": a.warm_start,
           "status": sn.status, "iterations": sn.iterations, "solve_s": sn.seconds,
           "build_s": build, "fpd_rms_deg": float(np.degrees(sf.rms_total)),
           "rms_deg": float(np.degrees(sn.rms_total)) if sn.success else None,
           "peak_rss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024}
    out["parameters"] = sn.parameters  # the last iterate's if the solve did not converge
    if sn.success:
        out["held_out"] = held_out_rms(plant, net, sn.parameters, full)
    print(json.dumps({k: v for k, v in out.items() if k != "parameters"}, indent=1))
    if a.output:
        a.output.write_text(json.dumps(out, indent=1))
    return 0 if sn.success else 1


if __name__ == "__main__":
    sys.exit(main())
