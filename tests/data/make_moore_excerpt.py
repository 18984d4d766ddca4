"""Write tests/data/moore2013_s15_walking.csv from the Moore et al. (2015) excerpt.

Run once by hand (the tests never do), from the copy of the data set's files in
``benchmarks/data/moore2013_subject15`` (or another folder holding them):
``python tests/data/make_moore_excerpt.py benchmarks/data/moore2013_subject15``.
The output is in the walking-CSV layout of :mod:`motionid.walking_recording` (model
convention: hip flexion positive, knee extension positive, so knee = -flexion; no trunk
sensor, trunk = 0), with stance from the file's own gait events and the vertical GRF, plus the
marker columns the tests compare against: ``right_foot_x, left_foot_x, com_x, com_y`` [m].
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pandas as pd

from motionid.lab.gait_events import GaitEvents, phase_timeline

START, STOP = 5.0, 25.0  # s; the belt reaches its speed at about 3 s


def main(folder: str) -> None:
    d = pd.read_csv(Path(folder) / "UnpertPre_data.csv")
    e = pd.read_csv(Path(folder) / "UnpertPre__event.csv")
    d = d[(d.time >= START - 1e-9) & (d.time <= STOP + 1e-9)]
    t = d.time.to_numpy()
    cols = {"time": t, "belt_velocity": -0.5 * (d.LeftBeltSpeed + d.RightBeltSpeed).to_numpy(),
            "trunk": np.zeros(t.size)}
    for side, pre in (("right", "Right"), ("left", "Left")):
        cols[f"{side}_hip"] = d[f"{pre}HipFlexionAngle"].to_numpy()
        cols[f"{side}_knee"] = -d[f"{pre}KneeFlexionAngle"].to_numpy()
        cols[f"{side}_ankle"] = -(d[f"{pre}AnklePlantarFlexionAngle"].to_numpy() + 1.73)
    for side, s in (("right", "r"), ("left", "l")):
        ev = GaitEvents(np.sort(e[f"{s}hs"].dropna().to_numpy()),
                        np.sort(e[f"{s}to"].dropna().to_numpy()), 0.0, 0.0)
        cols[f"{side}_stance"] = phase_timeline(t, ev)
    for side, pre in (("right", "Right"), ("left", "Left")):
        cols[f"{side}_grf_y"] = d[f"{pre}GRF_y"].to_numpy()
    for side, pre in (("right", "Right"), ("left", "Left")):
        cols[f"{side}_foot_x"] = d[f"{pre}Foot_x"].to_numpy()
    cols["com_x"] = d.COM_x.to_numpy()
    cols["com_y"] = d.COM_y.to_numpy()
    out = Path(__file__).with_name("moore2013_s15_walking.csv")
    header = ("# Moore, Hnat & van den Bogert 2015 (PeerJ 3:e918, CC0), subject 15, UnpertPre 5-25 s,"
              " via VU-HMS/Tutorial-stabilizing-walking (MIT); see tests/data/README.md\n")
    with out.open("w") as fh:
        fh.write(header)
        fh.write(",".join(cols) + "\n")
        np.savetxt(fh, np.column_stack(list(cols.values())), delimiter=",", fmt="%.9g")
    ev_out = Path(__file__).with_name("moore2013_s15_events.csv")
    keep = {c: e[c][(e[c] >= START) & (e[c] <= STOP)].to_numpy() for c in e.columns}
    n = max(v.size for v in keep.values())
    pd.DataFrame({c: np.pad(v, (0, n - v.size), constant_values=np.nan) for c, v in keep.items()}
                 ).to_csv(ev_out, index=False, float_format="%.6f")
    print(out, ev_out)


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else str(Path(__file__).resolve().parents[2]
                                                   / "benchmarks" / "data" / "moore2013_subject15"))
