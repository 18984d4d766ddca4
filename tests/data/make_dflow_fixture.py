"""Writes the synthetic D-Flow trial in tests/data/dflow/ (run once; the files are committed).

No raw D-Flow mocap export of the standing dataset is available here, so this script writes one
in exactly the documented layout (GaitAnalysisToolKit docs/motek.rst; Wang 2020 section 3.3):
tab-separated, header ``TimeStamp FrameNumber <marker>.PosX/Y/Z ... FP1.ForX ... ChannelN.Anlg``,
6 decimals, D-Flow axes (X right, Y up, Z backwards), missing markers as exact zeros. The person
is a rigid 2-link stick figure standing on a platform that translates forwards and backwards:

* leg angle from vertical  theta_a(t) = 0.03 sin(2 pi 0.5 t)   [rad, counter-clockwise]
* hip (trunk rel. leg)     theta_h(t) = -0.05 sin(2 pi 0.3 t)  [rad]
* platform forward position x_p(t) = 0.02 sin(2 pi 0.4 t)     [m]

Gaps: RLM missing (zeros) in frames 50-54, LACR in frames 120-122.
"""

from pathlib import Path

import numpy as np

HERE = Path(__file__).parent / "dflow"
RATE, N = 100.0, 200
L_LEG, L_TRUNK, SHANK = 0.85, 0.55, 0.45


def truth(t):
    th_a = 0.03 * np.sin(2 * np.pi * 0.5 * t)
    th_h = -0.05 * np.sin(2 * np.pi * 0.3 * t)
    x_p = 0.02 * np.sin(2 * np.pi * 0.4 * t)
    return th_a, th_h, x_p


def main():
    rng = np.random.default_rng(4)
    frames = np.arange(N)
    t = 100.0 + frames / RATE + rng.uniform(-0.001, 0.001, N)
    th_a, th_h, x_p = truth(t - 100.0)
    cols = {"TimeStamp": t, "FrameNumber": frames + 1000.0}
    for side, lat in (("L", -0.1), ("R", 0.1)):
        ank = np.column_stack([x_p + 0.0, 0.08 + 0 * t])  # (forward, up)
        up_leg = np.column_stack([-np.sin(th_a), np.cos(th_a)])
        hip = ank + L_LEG * up_leg
        knee = ank + SHANK * up_leg
        ph = th_a + th_h
        sho = hip + L_TRUNK * np.column_stack([-np.sin(ph), np.cos(ph)])
        heel = np.column_stack([x_p - 0.05, 0.03 + 0 * t])
        toe = np.column_stack([x_p + 0.15, 0.03 + 0 * t])
        for name, p in (("ACR", sho), ("GTRO", hip), ("LEK", knee), ("LM", ank), ("HEE", heel),
                        ("MT5", toe)):
            cols[f"{side}{name}.PosX"] = lat + 0 * t
            cols[f"{side}{name}.PosY"] = p[:, 1]
            cols[f"{side}{name}.PosZ"] = -p[:, 0]  # D-Flow Z points backwards
    for k, (dx, dz) in enumerate(((-0.5, 0.8), (-0.5, 0.0), (-0.5, -0.8), (0.5, -0.8),
                                  (0.5, 0.8)), start=1):
        cols[f"T{k}.PosX"] = dx + 0 * t
        cols[f"T{k}.PosY"] = 0.02 + 0 * t
        cols[f"T{k}.PosZ"] = dz - x_p
    for c in ("RLM.PosX", "RLM.PosY", "RLM.PosZ"):
        cols[c][50:55] = 0.0
    for c in ("LACR.PosX", "LACR.PosY", "LACR.PosZ"):
        cols[c][120:123] = 0.0
    for plate in ("FP1", "FP2"):
        for q, base in (("For", (0.0, 350.0, 0.0)), ("Mom", (0.0, 0.0, 0.0)),
                        ("Cop", (0.0, 0.0, 0.0))):
            for axis, b in zip("XYZ", base, strict=True):
                cols[f"{plate}.{q}{axis}"] = b + rng.normal(0, 1.0, N) * (q == "For")
    for ch in range(1, 5):
        cols[f"Channel{ch}.Anlg"] = rng.normal(0, 0.01, N)
    HERE.mkdir(exist_ok=True)
    with (HERE / "mocap-module-001.txt").open("w") as fh:
        fh.write("\t".join(cols) + "\n")
        for i in range(N):
            fh.write("\t".join(f"{cols[c][i]:.6f}" if c != "FrameNumber" else
                               str(int(cols[c][i])) for c in cols) + "\n")
    # record module: ~300 Hz, belt speeds, sway, two events
    tr = np.arange(t[0], t[-1], 1 / 300.0)
    with (HERE / "record-module-001.txt").open("w") as fh:
        fh.write("Time\tLeftBeltSpeed\tRightBeltSpeed\tSwayPosition\n")
        for i, ti in enumerate(tr):
            if i in (30, 330):
                fh.write(f"#\n# EVENT {'A' if i == 30 else 'B'} - COUNT 1\n#\n")
            fh.write(f"{ti:.6f}\t0.000000\t0.000000\t{0.02 * np.sin(2 * np.pi * 0.4 * (ti - 100)):.6f}\n")
        fh.write("# EVENT A occured 1 time\n# EVENT B occured 1 time\n")
    (HERE / "meta-001.yml").write_text(
        "study:\n    id: 58\n    name: synthetic fixture\nsubject:\n    id: 1\n    mass: 70.0\n"
        "    height: 1.79\ntrial:\n    id: 1\n    stationary-platform: False\n"
        "    analog-channel-map:\n        Channel1.Anlg: F1Y1\n        Channel2.Anlg: F1Y2\n"
        "        Channel3.Anlg: Front_Left_EMG\n        Channel4.Anlg: Front_Left_AccX\n"
        "    event:\n        A: force plate zeroing begins\n        B: walking begins\n"
        "    files:\n        mocap: mocap-module-001.txt\n        record: record-module-001.txt\n"
        "        meta: meta-001.yml\n")


if __name__ == "__main__":
    main()
