"""Foot-placement gains of one real walk three ways (issue 30, item 3): the exoskeleton's
personalisation (a kinematic fit of the law to the heel-strike states), the walking
identification (closed-loop direct collocation of the 9-DOF gait model, scaled to the walker),
and the peer regression of foot placement on the centre of mass at mid-swing.

Data: the bundled 20 s of real treadmill walking (tests/data/moore2013_s15_walking.csv: Moore
et al. 2015, subject 15, 0.8 m/s, 79.4 kg, 1.832 m), the same window for all three.

    python benchmarks/exo_vs_identification.py --window 6 16 --starts 2 \
        --output benchmarks/exo_vs_identification.json
"""

from __future__ import annotations

import argparse
import json
import platform
import time
from pathlib import Path

import numpy as np

from motionid.cli.options import walking_printer
from motionid.exo.personalise import MARKER_COLUMNS, personalise
from motionid.identify import identify
from motionid.io.walking_csv import read_extra_columns, read_walking_csv
from motionid.plants.gait import GaitPlant
from motionid.plants.gait_parameters import GaitParameters

DATA = Path(__file__).resolve().parent.parent / "tests" / "data"
WALK = DATA / "moore2013_s15_walking.csv"
MASS, HEIGHT = 79.4, 1.832


def personalised(rec, markers: dict, gp: GaitParameters, window: tuple[float, float]) -> dict:
    """P1, P2 of the exoskeleton's personalisation and of the peer regression on ``window``."""
    keep = (rec.time >= window[0]) & (rec.time <= window[1])
    # the raw pelvis velocity, as the walking identification's law sees the pelvis state
    cfg = personalise(rec.window(*window), gp["lb"], gp["lc"], gp.leg_length,
                      markers={k: v[keep] for k, v in markers.items()}, velocity_filter=0.0)
    m = cfg.meta["personalisation"]
    peer = m["peer_regression"]
    return {"personalisation": {"p1": cfg.p1, "p2": cfg.p2, "swings": m["swings"],
                                "placement_r2": m["placement_r2_heel_strike"],
                                "swing_duration_s": cfg.swing_duration},
            "peer_regression": {"p1": peer["p1_equivalent"], "p2": peer["p2_equivalent"],
                                "swings": peer["swings"], "r2": peer["r2"],
                                "state": peer["state"]}}


def identified(rec, gp: GaitParameters, window: tuple[float, float], starts: int,
               workers: int) -> dict:
    """P1, P2 (with standard errors) and the swing gains of the walking identification."""
    t0 = time.perf_counter()
    res = identify(rec, "foot-placement", plant=GaitPlant(gp), window=window, starts=starts,
                   workers=workers, seed=0, solver_options={"progress_every": 60},
                   progress=walking_printer("foot-placement"))
    d = res.to_dict(trajectories=False)
    se = d.get("standard_errors") or {}
    p = d["parameters"] or {}
    return {"status": d["status"], "r2": d["r2"], "parameters": p, "standard_errors": se,
            "weakly_determined": (d.get("uncertainty") or {}).get("weakly_determined"),
            "p1": p.get("p1_position"), "p2": p.get("p2_velocity"),
            "initialization": {k: (d.get("open_loop_initialization") or {}).get(k)
                               for k in ("status", "iterations", "seconds")},
            "starts": [{"status": s["status"], "iterations": s["iterations"],
                        "seconds": s["seconds"], "objective": s["objective"]}
                       for s in d["starts"]],
            "seconds": time.perf_counter() - t0}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--window", nargs=2, type=float, default=[6.0, 16.0], metavar=("T0", "T1"))
    ap.add_argument("--starts", type=int, default=2)
    ap.add_argument("--workers", type=int, default=1)
    ap.add_argument("--output", default="benchmarks/exo_vs_identification.json")
    args = ap.parse_args()
    window = (args.window[0], args.window[1])
    gp = GaitParameters.from_winter(MASS, HEIGHT)
    rec = read_walking_csv(WALK)
    out = {"date": time.strftime("%Y-%m-%d"), "machine": platform.processor() or platform.machine(),
           "window_s": list(window), **personalised(rec, read_extra_columns(WALK, MARKER_COLUMNS),
                                                     gp, window)}
    print(f"personalisation: P1 {out['personalisation']['p1']:.3f}, P2 "
          f"{out['personalisation']['p2']:.3f} ({out['personalisation']['swings']} swings)")
    print(f"peer regression: P1 {out['peer_regression']['p1']:.3f}, P2 "
          f"{out['peer_regression']['p2']:.3f} (R^2 {out['peer_regression']['r2']:.2f})")
    out["identification"] = identified(rec, gp, window, args.starts, args.workers)
    ident = out["identification"]
    for name in ("p1_position", "p2_velocity", "kp_hip", "kd_hip", "kp_knee", "kd_knee"):
        v, s = ident["parameters"].get(name, np.nan), ident["standard_errors"].get(name)
        print(f"identification: {name} {v:.4g}" + ("" if s is None else f" ± {s:.2g}"))
    init = ident["initialization"]
    print(f"identification: open-loop initialization {init['status']}, {init['iterations']} it, "
          f"{init['seconds'] or float('nan'):.0f} s")
    print(f"identification: R^2 {ident['r2']}, {ident['seconds']:.0f} s, starts "
          + ", ".join(f"{s['status']} {s['iterations']} it {s['seconds']:.0f} s"
                      for s in ident["starts"]))
    Path(args.output).write_text(json.dumps(out, indent=1, default=float))
    print(f"wrote {args.output}")


if __name__ == "__main__":
    main()
