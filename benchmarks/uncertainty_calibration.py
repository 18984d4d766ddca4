"""Do the predicted standard errors match the spread over noise realizations?

One simulation of the known PD and FPD (the demo's true parameters, the bundled participant's
body) under random platform pulses, no process or sensor noise, sampled at 50 Hz; each
realization adds white noise of 0.05 deg to the angles and is identified from the true
parameters (:func:`motionid.standing.calibration.calibrate`). Prints, per parameter, the
median predicted standard error, the SD over the realizations and their ratio, then the
pooled whitened SD (1 when calibrated) and the seconds of one uncertainty computation on the
bundled recording's 100 s (160-260 s).

    python benchmarks/uncertainty_calibration.py [--realizations 50] [--duration 10]
"""

from __future__ import annotations

import argparse
import os
import time

os.environ.setdefault("OMP_NUM_THREADS", "1")

import numpy as np  # noqa: E402

from motionid.bundled import bundled_recording  # noqa: E402
from motionid.controllers import make_controller  # noqa: E402
from motionid.demo import TRUE_PARAMETERS  # noqa: E402
from motionid.plants import SegmentParameters, StandingPlant  # noqa: E402
from motionid.standing.calibration import calibrate  # noqa: E402


def table(name: str, c: dict) -> str:
    rows = [f"\n{name.upper()}: {c['realizations']} realizations of {c['duration']:g} s, "
            f"noise {np.degrees(c['noise']):.3g} deg; residual SD "
            f"{np.degrees(c['residual_sd']):.4f} deg, {c['degrees_of_freedom']} degrees of "
            f"freedom; whitened SD {c['whitened_sd']:.3f}",
            "| parameter | true | mean identified | predicted SE | SD over realizations | "
            "SD / SE |", "|---|---:|---:|---:|---:|---:|"]
    mean = np.mean(c["estimates"], axis=0)
    for n, t, m, se, sd, r in zip(c["names"], c["true"], mean, c["predicted_se"],
                                  c["empirical_sd"], c["ratio"], strict=True):
        rows.append(f"| {n} | {t:.4g} | {m:.4g} | {se:.3g} | {sd:.3g} | {r:.2f} |")
    return "\n".join(rows)


def timing(plant, name: str, repeats: int = 3) -> str:
    """Seconds of one uncertainty computation at the optimum of 100 s of the recording."""
    from motionid.core.multistart import start_parameters
    from motionid.standing.nlp import transcribe
    from motionid.standing.problem import IdentificationProblem

    rec = bundled_recording().window(160.0, 260.0).filtered(6.0)
    pb = IdentificationProblem.from_recording(rec, plant, make_controller(name))
    tp = transcribe(pb)
    sol = tp.solve(start_parameters(pb, 0, 0), seed=0)
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        u = tp.uncertainty(sol)
        times.append(time.perf_counter() - t0)
    return (f"{name.upper()} on 100 s: {tp.layout.size} unknowns, {tp.n_constraints} "
            f"constraints; uncertainty {np.median(times):.2f} s (median of {repeats}; solve "
            f"{sol.seconds:.2f} s, {sol.iterations} iterations); stationarity "
            f"{u.stationarity:.1e}")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--realizations", type=int, default=50)
    ap.add_argument("--duration", type=float, default=10.0)
    args = ap.parse_args()
    plant = StandingPlant(SegmentParameters(**bundled_recording().meta["segments"]))
    for name in ("pd", "fpd"):
        t0 = time.perf_counter()
        c = calibrate(plant, make_controller(name), TRUE_PARAMETERS[name],
                      duration=args.duration, realizations=args.realizations)
        print(table(name, c))
        print(f"({time.perf_counter() - t0:.0f} s)", flush=True)
    for name in ("pd", "fpd"):
        print(timing(plant, name), flush=True)


if __name__ == "__main__":
    main()
