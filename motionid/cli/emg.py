"""``motionid emg compare``: EMG of two conditions over the gait cycle with SPM (SPEC §9).

Each condition's raw EMG (25 Hz high-pass, full-wave rectification, 6 Hz low-pass) is cut at
its heel strikes into gait cycles (0-100 %), averaged (mean +- SD), and the two conditions are
compared per muscle by statistical parametric mapping (two-sample or paired t-test, random
field theory, p < alpha).
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from motionid.errors import MotionIdError


def cmd_compare(args: argparse.Namespace) -> int:
    import numpy as np

    from motionid.io.emg_csv import read_emg_csv, read_heel_strikes
    from motionid.lab.emg import compare_emg, envelope_cycles

    if len(args.events) != 2:
        raise MotionIdError(f"--events needs two files (one per condition), got {len(args.events)}")
    cycles = []
    for emg_path, ev_path in zip((args.a, args.b), args.events, strict=True):
        t, emg = read_emg_csv(emg_path)
        if args.muscles:
            missing = [m for m in args.muscles if m not in emg]
            if missing:
                raise MotionIdError(f"{emg_path}: no column {missing[0]} (--muscles)")
            emg = {m: emg[m] for m in args.muscles}
        cycles.append(envelope_cycles(t, emg, read_heel_strikes(ev_path, args.leg),
                                      highpass_hz=args.highpass, lowpass_hz=args.lowpass))
    res = compare_emg(cycles[0], cycles[1], paired=args.paired, alpha=args.alpha)
    out = {"a": str(args.a), "b": str(args.b), "alpha": args.alpha, "paired": args.paired,
           "muscles": {}}
    for m, r in res.items():
        out["muscles"][m] = {"cycles_a": r.cycles_a, "cycles_b": r.cycles_b,
                             "percent": r.percent.tolist(), "mean_a": r.mean_a.tolist(),
                             "sd_a": r.sd_a.tolist(), "mean_b": r.mean_b.tolist(),
                             "sd_b": r.sd_b.tolist(), "spm": r.spm.to_dict(r.percent)}
        sig = [c for c in r.spm.clusters if c.p < args.alpha]
        where = ", ".join(f"{np.interp(c.start, np.arange(r.percent.size), r.percent):.0f}-"
                          f"{np.interp(c.end, np.arange(r.percent.size), r.percent):.0f} % "
                          f"(p {c.p:.3g}, {'a > b' if c.sign > 0 else 'a < b'})" for c in sig)
        print(f"{m}: {r.cycles_a} vs {r.cycles_b} cycles; t* {r.spm.threshold:.2f}; "
              f"significant: {where or 'none'}")
    path = Path(args.output)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(out, indent=1))
    print(f"wrote {path}")
    if args.plot:
        from motionid.report.exo_figures import plot_emg_comparison

        print(f"wrote {plot_emg_comparison(res, args.plot, (Path(args.a).stem, Path(args.b).stem))}")
    return 0


def register(sub: argparse._SubParsersAction) -> None:
    """Add ``emg compare``."""
    e = sub.add_parser("emg", help="EMG envelopes over the gait cycle and their comparison")
    es = e.add_subparsers(dest="emg_command", required=True)
    c = es.add_parser("compare", help="two conditions per muscle by SPM",
                      description="Envelopes, gait-cycle normalization, mean +- SD and SPM{t} "
                      "per muscle of two conditions.")
    c.add_argument("a", help="EMG CSV of condition A (time, one raw column per muscle)")
    c.add_argument("b", help="EMG CSV of condition B")
    c.add_argument("--events", nargs=2, required=True, metavar=("EA", "EB"),
                   help="heel strikes of A and B (column heel_strike, or rhs/lhs)")
    c.add_argument("--leg", choices=("right", "left"), default="right",
                   help="whose heel strikes start the cycles, for rhs/lhs files [right]")
    c.add_argument("--muscles", nargs="+", help="columns to compare [all shared]")
    c.add_argument("--paired", action="store_true", help="paired t-test (equal cycle counts)")
    c.add_argument("--alpha", type=float, default=0.05, help="significance level [0.05]")
    c.add_argument("--highpass", type=float, default=25.0, help="high-pass cut-off [Hz] [25]")
    c.add_argument("--lowpass", type=float, default=6.0, help="low-pass cut-off [Hz] [6]")
    c.add_argument("--output", required=True, help="result JSON to write")
    c.add_argument("--plot", help="figure PNG to write")
    c.set_defaults(func=cmd_compare)
