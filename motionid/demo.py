"""``motionid demo``: PD and FPD identified on the bundled real recording and on synthetic data.

Importable: :func:`run_demo` is what the command runs and what the tests call.
"""

from __future__ import annotations

import json
import sys
import time
from pathlib import Path

from motionid.bundled import bundled_recording
from motionid.controllers import FPD, make_controller
from motionid.core.identification import Identification
from motionid.identify import identify
from motionid.plants import SegmentParameters, StandingPlant
from motionid.progress import start_printer
from motionid.recording import Recording
from motionid.standing.simulate import synthetic_recording

#: Known controllers of the synthetic recordings: close to the source's 3-episode (stable)
#: identifications of participant 5 (Tables XIII-XIV, STO3), in SI units.
TRUE_PARAMETERS: dict[str, dict[str, float]] = {
    "pd": {"kp_ankle": 970.0, "kd_ankle": 30.0, "kp_hip": 237.0, "kd_hip": 10.6,
           "ref_ankle": 0.0007, "ref_hip": -0.0015},
    "fpd": {"kp_ankle_ankle": 450.0, "kp_ankle_hip": 320.0, "kd_ankle_ankle": 55.0,
            "kd_ankle_hip": 50.0, "kp_hip_ankle": -75.0, "kp_hip_hip": 335.0,
            "kd_hip_ankle": 16.0, "kd_hip_hip": 24.5, "ref_ankle": 0.0, "ref_hip": -0.0046},
}

#: Noise of the demo's synthetic recordings: torque noise std [N m] (held 10 ms) and white noise
#: std [rad] on the recorded angles (0.05 deg). Stronger process noise biases the weakly
#: identifiable damping gains of a deterministic fit (about 5 % at 0.25 N m).
SYNTHETIC_NOISE = {"process_noise": 0.05, "measurement_noise": 0.00087}

#: Source values for the real recording (deterministic identification, Tables XIII-XIV, DET).
SOURCE_DET = {
    "pd": {"rms_deg": 1.064, "eigenvalues": "-2.344+-8.717i, -0.987, 0.715",
           "kp_ankle": 883.80, "kd_ankle": 18.33, "kp_hip": 222.05,
           "kd_hip": 8.99},
    "fpd": {"rms_deg": 0.955, "eigenvalues": "-2.097+-8.550i, -1.020, -0.053",
            "kp_ankle_ankle": 341.49, "kp_ankle_hip": 412.23,
            "kd_ankle_ankle": 68.84, "kd_ankle_hip": 47.65, "kp_hip_ankle": -105.74,
            "kp_hip_hip": 364.04, "kd_hip_ankle": 19.93, "kd_hip_hip": 23.44},
}


def run_demo(output: Path, starts: int = 10, workers: int | None = None,
             quick: bool = False, quiet: bool = False, solver_log: bool = False) -> dict:
    """Run the demo and write ``results.json`` and figures into ``output``.

    Parameters
    ----------
    output : Path
        Folder for ``results.json``, ``fit_real_pd.png``, ``fit_real_fpd.png``, ``gains.png``.
    starts : int
        Random starts per problem.
    workers : int, optional
        Worker processes (default: one per core).
    quick : bool
        30 s of real data and at most 4 starts (for a fast look).
    quiet : bool
        No progress lines (default False).
    solver_log : bool
        IPOPT's iteration log (``print_level`` 5; default False).
    """
    from motionid.report import plot_fit, plot_standing_gains

    output.mkdir(parents=True, exist_ok=True)
    if quick:
        starts = min(starts, 4)
    real = bundled_recording()
    plant = StandingPlant(SegmentParameters(**real.meta["segments"]))
    t1 = 190.0 if quick else 260.0
    real = real.window(160.0, t1).filtered(6.0)
    solver = {"max_iter": 300, "max_wall_time": 120.0, **({"print_level": 5} if solver_log else {})}
    results: dict[str, dict] = {}
    timings: dict[str, float] = {}

    def run(label: str, rec: Recording, name: str, initial=None) -> Identification:
        extra = " + the PD optimum as a nested start" if initial else ""
        if not quiet:
            print(f"{label}: {name.upper()} on {rec.duration:g} s, {starts} random starts{extra}",
                  file=sys.stderr)
        t = time.perf_counter()
        res = identify(rec, name, plant=plant, starts=starts, workers=workers,
                       solver_options=solver, initial=initial,
                       progress=None if quiet else start_printer(f"{label} {name}"))
        timings[f"{label}_{name}"] = time.perf_counter() - t
        return res

    pd_best = None
    for name in ("pd", "fpd"):
        nested = [FPD.embed_pd(pd_best)] if name == "fpd" and pd_best else None
        res = run("real", real, name, nested)
        if name == "pd" and res.best is not None:
            pd_best = res.best.parameters
        d = res.to_dict()
        d["source_det"] = SOURCE_DET[name]
        d["wall_seconds"] = timings[f"real_{name}"]
        results[f"real_{name}"] = d
        if res.best is not None:
            plot_fit(d, output / f"fit_real_{name}.png",
                     title=f"{name.upper()} on participant 5, trial 3 (160-{t1:g} s)")

    for k, name in enumerate(("pd", "fpd")):
        ctrl = make_controller(name)
        syn = synthetic_recording(plant, ctrl, TRUE_PARAMETERS[name], duration=30.0, seed=10 + k,
                                  process_noise=SYNTHETIC_NOISE["process_noise"], sensor_noise=0.0,
                                  measurement_noise=SYNTHETIC_NOISE["measurement_noise"])
        res = run("synthetic", syn, name)
        d = res.to_dict()
        d["true_parameters"] = TRUE_PARAMETERS[name]
        d["wall_seconds"] = timings[f"synthetic_{name}"]
        if res.best is not None:
            d["error_percent"] = {
                n: 100 * (res.best.parameters[n] - v) / abs(v)
                for n, v in TRUE_PARAMETERS[name].items() if n.startswith("k")
            }
            plot_fit(d, output / f"fit_synthetic_{name}.png",
                     title=f"{name.upper()} on 30 s of synthetic data (known controller)")
        results[f"synthetic_{name}"] = d

    plot_standing_gains(results, output / "gains.png",
                        truth={f"synthetic_{n}": TRUE_PARAMETERS[n] for n in ("pd", "fpd")})
    (output / "results.json").write_text(json.dumps(results, indent=1))
    _print_summary(results)
    print(f"\nwrote {output / 'results.json'} and figures in {output}/")
    return results


def _print_summary(results: dict[str, dict]) -> None:
    print(f"\n{'problem':<16}{'ctrl':<5}{'status':<22}{'RMS deg':>8}{'agree':>7}{'time s':>8}"
          "  key gains [N m/rad, N m s/rad]")
    for label, r in results.items():
        p = r["parameters"] or {}
        keys = [n for n in p if n.startswith("k")][:4]
        gains = ", ".join(f"{n}={p[n]:.1f}" for n in keys)
        rms = r["rms_total_deg"]
        print(f"{label:<16}{r['controller']:<5}{r['status']:<22}"
              f"{(rms if rms is not None else float('nan')):>8.3f}"
              f"{r['agreeing_starts']:>4}/{len(r['starts']):<2}{r['wall_seconds']:>8.1f}  {gains}")
        if r.get("upright_eigenvalues"):
            ev = ", ".join(f"{re:.3f}{im:+.3f}i" if abs(im) > 1e-9 else f"{re:.3f}"
                           for re, im in r["upright_eigenvalues"])
            print(f"{'':<21}eigenvalues at upright [1/s]: {ev}")
        if "source_det" in r:
            src = r["source_det"]
            print(f"{'':<21}source (DET, 160-260 s): RMS {src['rms_deg']:.3f} deg, "
                  + ", ".join(f"{n}={src[n]}" for n in keys)
                  + f"; eigenvalues {src['eigenvalues']}")
        if "error_percent" in r:
            worst = max(abs(v) for v in r["error_percent"].values())
            print(f"{'':<21}largest gain error vs the known controller: {worst:.2f} %")
