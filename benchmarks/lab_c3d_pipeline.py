"""Does one command from a C3D file give the controller that the recording inside it holds?

A PD controller with known gains is simulated (``motionid simulate``); its angles and platform
motion are drawn as Plug-in-Gait markers of a stick figure in a Vicon-like Z-up lab (labels
``P01:LSHO`` ..., hip point = mean of ASIS and PSIS, two platform markers) and written to a C3D
file through ezc3d. Then ``motionid identify`` runs on the recording CSV and on the C3D file
(``--frame zup --platform-markers PLAT1,PLAT2``), same body, starts and settings, and the gains
are compared with the truth. The C3D route differs only by what a lab pipeline does: angles
from markers (exact here) and the platform acceleration from the markers' positions (6 Hz
low-pass and double differentiation instead of the simulator's exact interval means).

    python benchmarks/lab_c3d_pipeline.py [--duration 20] [--starts 2] [--out DIR]
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
SEGMENTS = ROOT / "motionid" / "data" / "wang2020_p5_t3" / "Para_Winter_Subj05.txt"


def cli(*args: str) -> float:
    t0 = time.perf_counter()
    subprocess.run([sys.executable, "-m", "motionid.cli", *args], cwd=ROOT, check=True,
                   stdout=subprocess.DEVNULL)
    return time.perf_counter() - t0


def write_c3d(rec, path: Path) -> None:
    import ezc3d

    t = rec.time
    a, h = rec.angles["ankle"], rec.angles["hip"]
    vel = rec.platform_velocity
    x_p = np.concatenate(([0.0], np.cumsum(0.5 * (vel[1:] + vel[:-1]) * np.diff(t))))
    ank = np.column_stack([x_p, 0.08 + 0 * t])
    hip = ank + 0.85 * np.column_stack([-np.sin(a), np.cos(a)])
    sho = hip + 0.55 * np.column_stack([-np.sin(a + h), np.cos(a + h)])
    pts = {"SHO": sho, "ASI": hip + [0.07, 0.0], "PSI": hip - [0.07, 0.0],
           "KNE": ank + 0.45 * np.column_stack([-np.sin(a), np.cos(a)]), "ANK": ank}
    markers = {}
    for side, lateral in (("L", 0.1), ("R", -0.1)):  # Z up, X forward: right is -Y
        for name, p in pts.items():
            markers[f"{side}{name}"] = np.column_stack([p[:, 0], lateral + 0 * t, p[:, 1]])
    for k, dx in ((1, 0.3), (2, -0.3)):
        markers[f"PLAT{k}"] = np.column_stack([x_p + dx, 0 * t, 0 * t])
    c = ezc3d.c3d()
    names = list(markers)
    c["parameters"]["POINT"]["RATE"]["value"] = [rec.rate_hz]
    c["parameters"]["POINT"]["LABELS"]["value"] = tuple("P01:" + m for m in names)
    c["parameters"]["POINT"]["UNITS"]["value"] = ["mm"]
    data = np.ones((4, len(names), t.size))
    for k, m in enumerate(names):
        data[:3, k, :] = markers[m].T * 1000.0
    c["data"]["points"] = data
    c.write(str(path))


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--duration", type=float, default=20.0)
    ap.add_argument("--starts", type=int, default=2)
    ap.add_argument("--out", type=Path, default=None)
    args = ap.parse_args()
    sys.path.insert(0, str(ROOT))
    from motionid.io import read_recording

    out = args.out or Path(tempfile.mkdtemp())
    out.mkdir(parents=True, exist_ok=True)
    csv = out / "sim.csv"
    cli("simulate", "--duration", str(args.duration), "--seed", "0", "--output", str(csv))
    truth = json.loads(csv.read_text().split("synthetic: ", 1)[1].split("\n", 1)[0])
    write_c3d(read_recording(csv), out / "trial.c3d")
    common = ["--starts", str(args.starts), "--segments", str(SEGMENTS), "--workers", "1"]
    rows = {}
    for label, argv in (("recording CSV", [str(csv)]),
                        ("C3D, --frame zup", [str(out / "trial.c3d"), "--frame", "zup",
                                              "--platform-markers", "PLAT1,PLAT2"])):
        result = out / f"{label.split()[0].lower()}.json"
        seconds = cli("identify", *argv, *common, "--output", str(result))
        r = json.loads(result.read_text())
        rows[label] = (r["parameters"], r["rms_total_deg"], seconds)
    names = list(truth["true_parameters"])
    print(f"{'parameter':<12}{'truth':>10}" + "".join(f"{k:>20}" for k in rows))
    for n in names:
        print(f"{n:<12}{truth['true_parameters'][n]:>10.4g}"
              + "".join(f"{rows[k][0][n]:>20.4g}" for k in rows))
    print(f"{'RMS [deg]':<22}" + "".join(f"{rows[k][1]:>20.3f}" for k in rows))
    print(f"{'wall [s]':<22}" + "".join(f"{rows[k][2]:>20.1f}" for k in rows))


if __name__ == "__main__":
    main()
