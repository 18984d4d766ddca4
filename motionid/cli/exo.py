"""``motionid exo personalise|replay|codegen``: the exoskeleton foot-placement controller (SPEC §9).

``personalise`` fits P1, P2, the swing paths, swing duration and landing height to a walking
recording; ``replay`` runs a recording through the controller (timing, placement, swing-leg
simulation, step time); ``codegen`` writes the C step with the wearer's settings.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from motionid.errors import MotionIdError


def _body(args, config=None):
    from motionid.plants.gait_parameters import GaitParameters

    if (args.mass is None) != (args.height is None):
        raise MotionIdError("give both --mass KG and --height M")
    if args.mass is not None:
        return GaitParameters.from_winter(args.mass, args.height), (args.mass, args.height)
    body = (config.meta.get("personalisation", {}).get("body") if config is not None else None)
    if body:
        return GaitParameters.from_winter(body["mass_kg"], body["height_m"]), (
            body["mass_kg"], body["height_m"])
    return GaitParameters.default(), None


def _read_walk(path: str, mass: float | None):
    """The walk, its marker columns for the peer regression (or None) and its gait events (or
    None): the walking CSV layout, or a Moore et al. (2015) ``X_data.csv`` with its
    ``X__event.csv``."""
    import numpy as np

    from motionid.exo.personalise import MARKER_COLUMNS
    from motionid.io.emg_csv import read_gait_events
    from motionid.io.moore_walking import events_path, is_moore_walking, read_moore_walking
    from motionid.io.walking_csv import read_extra_columns, read_walking_csv

    if not is_moore_walking(path):
        return read_walking_csv(path), read_extra_columns(path, MARKER_COLUMNS), None
    rec = read_moore_walking(path, mass=mass)
    data = np.genfromtxt(path, delimiter=",", names=True)
    markers = None
    cols = {"com_x": "COM_x", "right_foot_x": "RightFoot_x", "left_foot_x": "LeftFoot_x"}
    if all(c in (data.dtype.names or ()) for c in cols.values()):
        first = int(np.argmin(np.abs(data["time"] - rec.time[0])))
        markers = {k: data[v][first:first + rec.time.size] for k, v in cols.items()}
    return rec, markers, read_gait_events(events_path(path))


def _order(text: str) -> int | None:
    if text == "cv":
        return None
    try:
        n = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"order must be an integer or 'cv', got {text!r}") from None
    return n


def cmd_personalise(args: argparse.Namespace) -> int:
    from motionid.exo.config import save_config
    from motionid.exo.personalise import personalise

    rec, markers, _ = _read_walk(args.walk, args.mass)
    gp, body = _body(args)
    cfg = personalise(rec, gp["lb"], gp["lc"], gp.leg_length, orders=tuple(args.orders),
                      markers=markers, window=args.window, tied=args.tied,
                      lift_order=None if args.vertical_path == "span" else args.lift_order,
                      velocity_filter=args.velocity_filter,
                      body=None if args.no_feedforward else gp)
    meta = dict(cfg.meta)
    meta["personalisation"] = dict(meta["personalisation"])
    if body is not None:
        meta["personalisation"]["body"] = {"mass_kg": body[0], "height_m": body[1]}
    cfg = cfg.replace(meta=meta)
    path = save_config(cfg, args.output)
    m = cfg.meta["personalisation"]
    print(f"P1 {cfg.p1:.3f}  P2 {cfg.p2:.3f}  swing {cfg.swing_duration:.3f} s  "
          f"landing height right {cfg.landing_height[0]:+.3f} m, left {cfg.landing_height[1]:+.3f} m"
          f"  ({m['swings']} swings)")
    print(f"vertical path: {cfg.vertical_path}; feedforward: "
          f"{'swing-leg inverse dynamics' if cfg.swing_leg_model else 'none (PD alone)'}; "
          f"pelvis velocity filter {cfg.velocity_filter:g} s")
    print(f"heel-strike placement R^2 {m['placement_r2_heel_strike']:.3f}; peer regression on the "
          f"{m['peer_regression']['state']} R^2 {m['peer_regression']['r2']:.3f}")
    print(f"wrote {path}")
    return 0


def cmd_replay(args: argparse.Namespace) -> int:
    from motionid.exo.config import load_config
    from motionid.exo.replay import replay
    from motionid.exo.swing_sim import simulate_swings
    from motionid.io.emg_csv import read_gait_events

    cfg = load_config(args.controller)
    rec, _, events = _read_walk(args.walk, args.mass)
    if args.events:
        events = read_gait_events(args.events)
    gp, _ = _body(args, cfg)
    r = replay(rec, cfg, events)
    sim = simulate_swings(r.sensors, cfg, gp)
    out = {**r.summary(), **sim.summary(), "placement": r.placement,
           "controller": str(args.controller), "walk": str(args.walk)}
    path = Path(args.output)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(out, indent=1))
    e = sim.landing_error
    print(f"stance/swing timing: median error {out['stance_timing_median_error_s'] * 1000:.1f} ms "
          f"over {out['matched_events']} events")
    print(f"placement at heel strike: R^2 {r.placement['r2']:.3f}, bias "
          f"{r.placement['bias_m'] * 100:+.1f} cm, RMS {r.placement['rms_m'] * 100:.1f} cm")
    med = sim.summary()["foot_landing_error_median_m"]
    print(f"swing-leg simulation: landing error median {med * 100:.1f} cm, max "
          f"{e.max() * 100:.1f} cm, {int((e <= 0.02).sum())}/{e.size} strides within 2 cm")
    print(f"Python step: median {out['step_seconds_python'] * 1e6:.1f} us; faults {len(r.log)}")
    print(f"wrote {path}")
    if args.plot:
        from motionid.report.exo_figures import plot_replay

        print(f"wrote {plot_replay(r, sim, args.plot)}")
    return 0


def cmd_codegen(args: argparse.Namespace) -> int:
    from motionid.exo.codegen import compile_shared, write_c
    from motionid.exo.config import load_config

    cfg = load_config(args.controller)
    for f in write_c(cfg, args.output):
        print(f"wrote {f}")
    if args.compile:
        print(f"wrote {compile_shared(args.output)}")
    return 0


def register(sub: argparse._SubParsersAction) -> None:
    """Add ``exo`` with ``personalise``, ``replay`` and ``codegen``."""
    e = sub.add_parser("exo", help="the exoskeleton foot-placement controller (real-time step)")
    es = e.add_subparsers(dest="exo_command", required=True)
    p = es.add_parser("personalise", help="fit the controller to a wearer's walking",
                      description="Fits P1, P2, the swing-path polynomials, the swing duration "
                      "and the landing height to a walking CSV (motionid walking layout).")
    p.add_argument("walk", help="walking CSV (angles, stance or GRF; optional com_x, *_foot_x), "
                   "or a Moore et al. X_data.csv beside its X__event.csv")
    p.add_argument("--output", required=True, help="controller JSON to write")
    p.add_argument("--mass", type=float, help="body mass [kg] (with --height; default 75)")
    p.add_argument("--height", type=float, help="body height [m] (default 1.8)")
    p.add_argument("--orders", type=_order, nargs=2, default=[3, 5], metavar=("X", "Y"),
                   help="swing-path orders, an integer or 'cv' each [3 5]")
    p.add_argument("--window", type=float, default=0.0,
                   help="fraction of each swing before heel strike in the gain fit [0]")
    p.add_argument("--tied", action="store_true",
                   help="one gain P1 = P2, as the source set its wearers' gains")
    p.add_argument("--vertical-path", choices=("lift", "span"), default="lift",
                   help="'lift': per leg, a line to the leg's landing height plus a lift in metres; "
                   "'span': the source's eq. 7.2 with the Y order [lift]")
    p.add_argument("--lift-order", type=int, default=4, help="order of the lift polynomial [4]")
    p.add_argument("--no-feedforward", action="store_true",
                   help="PD alone, without the swing leg's inverse dynamics")
    p.add_argument("--velocity-filter", type=float, default=0.1, metavar="S",
                   help="time constant of the pelvis velocity's low-pass, the gains fitted to "
                   "the filtered velocity [0.1 s; 0: none]. The source's controller: "
                   "--vertical-path span --no-feedforward --velocity-filter 0")
    p.set_defaults(func=cmd_personalise)
    r = es.add_parser("replay", help="run a walking recording through the controller",
                      description="Sensors from the data at the control rate: stance/swing timing "
                      "against the gait events, predicted against measured foot placement, a "
                      "swing-leg simulation driven by the controller, and the step time.")
    r.add_argument("walk", help="walking CSV with vertical forces right_grf_y, left_grf_y, or a "
                   "Moore et al. X_data.csv beside its X__event.csv")
    r.add_argument("--controller", required=True, help="controller JSON (exo personalise)")
    r.add_argument("--output", required=True, help="result JSON to write")
    r.add_argument("--plot", help="figure PNG to write")
    r.add_argument("--events", help="gait events CSV (lhs, lto, rhs, rto) [a Moore file's own, "
                   "else the walk's stance]")
    r.add_argument("--mass", type=float, help="body mass [kg] for the swing-leg inertia")
    r.add_argument("--height", type=float, help="body height [m]")
    r.set_defaults(func=cmd_replay)
    c = es.add_parser("codegen", help="write the C step with a wearer's settings")
    c.add_argument("controller", help="controller JSON")
    c.add_argument("--output", required=True, help="folder for exo_step.c/.h and exo_config.c")
    c.add_argument("--compile", action="store_true", help="also build libexo.so with cc")
    c.set_defaults(func=cmd_codegen)
