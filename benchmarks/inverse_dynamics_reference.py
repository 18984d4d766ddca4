"""motionid's 2-D inverse dynamics of ``rawdata.txt`` against GaitAnalysisToolKit's
``refresults.mat``: correlation and RMS difference of the hip, knee and ankle moments.

Both files and the settings the reference was made with (``leg2d_refresults_settings.json``:
a 4 Hz combined cut-off, and thigh and shank with the foot's mass fraction and radius of
gyration, a 2013 bug of the toolkit) are in ``tests/data``. Each row changes one thing, so the
table shows which one the hip's disagreement comes from. Right leg (the reference has no
other); all 301 samples, and without the first and last 0.3 s (``--edge``) where the two
filters start up differently. Deterministic: one run is the result.

Usage::

    python benchmarks/inverse_dynamics_reference.py [--edge 30]
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np
import scipy.io

from motionid.filters import dual_pass_cutoff
from motionid.io import read_dflow_mocap
from motionid.lab.inverse_dynamics import JOINTS, inverse_dynamics_from_table

DATA = Path(__file__).resolve().parent.parent / "tests" / "data"


def agreement(moments: dict[str, np.ndarray], ref: np.ndarray, rows: slice
              ) -> dict[str, tuple[float, float]]:
    """Per joint: (Pearson r, RMS difference [N m/kg]) of ``moments`` with the reference's."""
    out = {}
    for k, j in enumerate(JOINTS):
        ours, theirs = moments[j][rows], ref[rows, 6 + k]
        out[j] = (float(np.corrcoef(ours, theirs)[0, 1]),
                  float(np.sqrt(np.mean((ours - theirs) ** 2))))
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--edge", type=int, default=30, help="samples left out at each end")
    a = ap.parse_args(argv)
    table = read_dflow_mocap(DATA / "rawdata.txt")
    ref = scipy.io.loadmat(DATA / "refresults.mat")["refresults"]
    cfg = json.loads((DATA / "leg2d_refresults_settings.json").read_text())
    rate = 1.0 / float(np.median(np.diff(table.time)))
    f_ref = cfg["combined_cutoff_hz"]
    rows = [
        ("motionid defaults: Winter, 6 Hz each pass", None, 6.0),
        ("Winter, 6 Hz combined (leg2d test.m)", None, dual_pass_cutoff(6.0, rate)),
        (f"Winter, {f_ref:g} Hz combined", None, dual_pass_cutoff(f_ref, rate)),
        ("reference segments, 6 Hz each pass", cfg["segments"], 6.0),
        (f"reference segments, {f_ref:g} Hz combined (its settings)", cfg["segments"],
         dual_pass_cutoff(f_ref, rate)),
    ]
    inner = slice(a.edge, -a.edge) if a.edge > 0 else slice(None)
    print(f"rawdata.txt vs refresults.mat, {cfg['leg']} leg, {cfg['body_mass_kg']:g} kg; "
          f"moment r / RMS [N m/kg], all {table.time.size} samples | without {a.edge} at "
          f"each end")
    head = " | ".join(f"{j} all" for j in JOINTS) + " | " + " | ".join(f"{j} inner" for j in JOINTS)
    print(f"| settings | design cut-off [Hz] | {head} |")
    print("|:--|--:|" + "--:|" * (2 * len(JOINTS)))
    for label, segments, cutoff in rows:
        res = inverse_dynamics_from_table(table, cfg["body_mass_kg"], side=cfg["leg"],
                                          cutoff_hz=cutoff, segments=segments)
        cells = []
        for part in (slice(None), inner):
            ag = agreement(res.moments, ref, part)
            cells += [f"{ag[j][0]:.4f} / {ag[j][1]:.4f}" for j in JOINTS]
        print(f"| {label} | {cutoff:.2f} | " + " | ".join(cells) + " |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
