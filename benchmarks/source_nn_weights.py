"""The source's published NN optima in motionid's NN: do they fit, stay up, and are they stable?

The source (Wang's chapter IV code, repository Huawei-ClevelandStateUniv/Dissertation_Work,
commit 2cefebe) published the weights of its best NN per number of episodes
(``Chapter4/stability_check/NN14/Analysis/Eps*/Best_Con.txt``; fit RMS in ``Best_RMS.txt``)
and the pre-trained network its random starts were drawn around
(``Chapter4/experimental_data/Weights_Subj05T03_NN14.txt``). Its network is motionid's
:class:`~motionid.controllers.neural.NeuralNetwork` with raw states as inputs
(``input_scale=(1, 1, 1, 1)``), hidden scale 1, the softplus bend with slope 0.3 below zero
(``activation="softplus"``), no weight decay, and the output in units of 100 N m with the
opposite sign (the source subtracts its output in the equations of motion, motionid adds it).

For each published network: the closed loop linearized at every point of the
source's 11^4 grid over the data's range (fraction with every eigenvalue in the left half
plane), a forward simulation over the fit window and the held-out 260-300 s, and the
collocation with the weights held (states free, the source-compatible formulation, as its
code: unfiltered 50 Hz angles, node-mean platform acceleration) on windows of ``--length`` s.

    python benchmarks/source_nn_weights.py --starts-at 160 190 220 250 --length 10
    python benchmarks/source_nn_weights.py --only --starts-at 160 190 220 250 --results NN.json
    python benchmarks/source_nn_weights.py --only --starts-at --recipe-seeds 0 1
    python benchmarks/source_nn_weights.py --only --starts-at --results NN.json --each-start
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

from standing_controllers import held_out_rms  # noqa: E402

from motionid.bundled import bundled_recording  # noqa: E402
from motionid.controllers import controller_from_dict  # noqa: E402
from motionid.controllers.neural import NeuralNetwork  # noqa: E402
from motionid.core.result_file import read_result  # noqa: E402
from motionid.identify import identify  # noqa: E402
from motionid.standing.identify import standing_plant  # noqa: E402
from motionid.standing.practical_stability import data_ranges  # noqa: E402
from motionid.standing.stability import eigenvalues_at, fitted_modes, operating_grid  # noqa: E402

#: The source's weights in its own order and sign: 4 hidden rows of (ankle, hip, ankle rate,
#: hip rate, 1), then 2 output rows of (4 hidden, 1); output in 100 N m. Best_Con.txt of Eps0
#: (deterministic), Eps6, Eps8, Eps10, and the pre-trained network.
SOURCE_WEIGHTS = {
    "det": [-6.65449221388, -0.993427973678, 2.87986595035, -0.936409308278, -0.489552672889,
            2.09282194752, -2.99631205394, -2.54705275124, -0.844242940712, -0.369984139195,
            -4.5602877169, -1.83988172308, 1.05263240804, -0.443335913504, -0.369640664175,
            4.39158210216, -4.01329757237, -2.95857435877, -1.07248282469, 0.185805440767,
            1.14552768154, -3.42023194073, -4.51150808663, 0.868045509745, -0.880062570271,
            2.03145849674, 6.50550257384, -5.36821566951, -1.71307949444, 0.739185744896],
    "ep6": [-1.15459095033, -2.61680503598, -0.00221514337138, -0.165918821195, 1.00916927208,
            0.985438312642, 7.00368544408, 0.416194561399, 0.519250464836, 0.136356058622,
            0.0835106408439, -2.96125270731, 0.29238936734, -0.075121801861, -0.151619953662,
            -2.82326968958, 2.00911423879, -0.820422140798, 0.11044239058, 1.41837648611,
            1.807403624, 1.14600024948, -5.27252589357, -1.63608127254, 0.0856251944234,
            3.11474787678, 1.2723609509, -5.368215991, -0.573297299362, -2.76505717126],
    "ep8": [-2.60407841105, -4.34720651431, -1.12298992656, -0.375111525926, -0.220235133164,
            0.483942657698, 7.00368583703, 1.03493330466, 0.557141354808, 0.122147438741,
            3.73697701932, 2.15705398745, 0.81167426015, 0.255591182553, -0.479086687378,
            0.694361072114, 4.71895017982, 0.919207409675, 0.408747428214, 0.854516432384,
            -5.05159872582, 1.81103347321, 1.73443761181, -3.44444125426, 2.6201212441,
            -4.7282308011, 1.76413071202, -3.00814113725, -2.63583367642, 1.2728182959],
    "ep10": [-1.81094169079, 4.80352803543, 0.35665014861, 0.167420373616, -0.00264200311717,
             -3.80020016658, -1.11958530522, -0.0842808112572, -0.0983292212528, 0.77325054958,
             -0.866880824484, 0.734399525182, 0.495953690757, 0.0831642040796, 0.0537638007277,
             -3.5305761237, -5.26171848896, -2.0150954357, -0.546904053864, -0.366855889918,
             -0.409675566338, -1.79961164404, 0.703847895073, -0.212321829066, 1.34728786651,
             0.657870775025, 1.33303771697, -3.88349897065, -2.76751848496, -1.13763859774],
    "pretrained": [-1.78194880486, -0.196471631527, -0.188275426626, -0.168745711446,
                   0.0572201125324, 0.929858028889, 2.00368666649, -0.0762396156788,
                   0.11430644989, 0.286051005125, 0.439711421728, 0.141298875213,
                   0.187404438853, -0.208249077201, -0.166970431805, -0.608416676521,
                   -0.261719971895, 0.0117098651826, 0.787262320518, -0.224330380559,
                   -2.07005476952, 1.57976531982, -0.272530764341, -0.327176988125,
                   -0.337621510029, 0.271768838167, 1.50551426411, -0.368216902018,
                   -0.147402793169, -0.454607784748],
}
#: The source's fit RMS of each [deg] (Best_RMS.txt); the pre-trained network was not fitted.
SOURCE_RMS = {"det": 0.38377, "ep6": 0.38951, "ep8": 0.32891, "ep10": 0.32865}
#: The source's network in motionid's parameterization.
SOURCE_NN = NeuralNetwork(hidden_scale=1.0, input_scale=(1.0, 1.0, 1.0, 1.0), weight_decay=0.0,
                          negative_slope=0.3, activation="softplus", weight_bound=50.0)


def motionid_parameters(weights: list[float]) -> dict[str, float]:
    """The source's 30 weights as :data:`SOURCE_NN`'s parameters (output rows negated)."""
    w = np.asarray(weights, float)
    hidden, out = w[:20].reshape(4, 5), w[20:].reshape(2, 5)
    p = np.concatenate([hidden[:, :4].ravel(), hidden[:, 4], -out[:, :4].ravel(), -out[:, 4]])
    return dict(zip(SOURCE_NN.parameter_names, p.tolist(), strict=True))


def stable_fraction(plant, ctrl, params: dict[str, float], rec) -> tuple[float, float]:
    """Fraction of the 11^4 grid over the data's range (160-300 s, as the source's check)
    where the linearized closed loop has every eigenvalue in the left half plane, and the
    largest real part over the grid [1/s]."""
    grid = operating_grid(data_ranges(rec.window(160.0, 300.0), plant.coordinate_names))
    right = eigenvalues_at(plant, ctrl, params, grid).real.max(axis=1)
    return float(np.mean(right < 0)), float(right.max())


def along_data(plant, ctrl, params: dict[str, float], rec) -> dict[str, float] | None:
    """:func:`~motionid.standing.stability.fitted_modes` at the measured states of 160-260 s
    at 50 nodes/s (1/h = 50 /s, half the midpoint rule's singular rate)."""
    w = rec.window(160.0, 260.0)
    t = w.node_times(50.0)
    x = np.column_stack([w.angles_at(t, plant.coordinate_names),
                         w.rates_at(t, plant.coordinate_names)])
    return fitted_modes(plant, ctrl, params, x, 1.0 / 50.0)


def held_collocation(rec, ctrl, params: dict[str, float], start: float, length: float,
                     cutoff: float | None = None, compatible: bool = True) -> dict:
    """Collocation with every parameter held (states free) on ``start .. start + length``, the
    angles of 160-260 s low-passed at ``cutoff`` [Hz] (None: as recorded) and the platform
    input source-compatible or motionid's."""
    bounds = {k: (float(v), float(v)) for k, v in params.items()}
    fit = rec.window(160.0, 260.0)  # filtered as the fit's data, then cut
    win = (fit.filtered(cutoff) if cutoff else fit).window(start, start + length)
    t0 = time.perf_counter()
    r = identify(win, ctrl, starts=0, workers=1,
                 source_compatible=compatible, pretrain=False, initial=[params], bounds=bounds,
                 solver_options={"max_iter": 3000, "tol": 1e-6, "max_wall_time": 600})
    s = r.starts[0]
    return {"start": start, "status": s.status, "iterations": s.iterations,
            "seconds": time.perf_counter() - t0,
            "rms_deg": float(np.degrees(s.rms_total)) if s.success else None}


def source_recipe(rec, seed: int) -> dict:
    """One start as the source's code drew it, on 160-260 s in the source-compatible
    formulation: its pre-trained network plus uniform +-1 per weight, bounds +-5 around the
    pre-trained network (the output rows negated with it, so the box is the source's)."""
    pre = motionid_parameters(SOURCE_WEIGHTS["pretrained"])
    rng = np.random.default_rng(seed)
    start = {k: v + rng.uniform(-1.0, 1.0) for k, v in pre.items()}
    t0 = time.perf_counter()
    r = identify(rec.window(160.0, 260.0), SOURCE_NN, starts=0, workers=1,
                 source_compatible=True, pretrain=False, initial=[start],
                 bounds={k: (v - 5.0, v + 5.0) for k, v in pre.items()},
                 solver_options={"max_iter": 3000, "tol": 1e-6, "max_wall_time": 1500})
    s = r.starts[0]
    at_bound = sum(abs(abs(s.parameters[k] - v) - 5.0) < 1e-3 for k, v in pre.items())
    return {"seed": seed, "status": s.status, "iterations": s.iterations,
            "seconds": time.perf_counter() - t0, "at_bound": int(at_bound),
            "rms_deg": float(np.degrees(s.rms_total)) if s.success else None,
            "parameters": s.parameters}


def _forward_text(sim: dict) -> str:
    if np.isfinite(sim["fell_at"]):
        return f"falls after {sim['fell_at']:.2f} s"
    return f"up, RMS {sim['ankle']:.2f} / {sim['hip']:.2f} deg"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--starts-at", type=float, nargs="*", default=[160.0, 190.0, 220.0, 250.0],
                    help="window starts of the held-weight collocation [s]")
    ap.add_argument("--length", type=float, default=10.0, help="window length [s] (10)")
    ap.add_argument("--only", nargs="*", default=list(SOURCE_WEIGHTS))
    ap.add_argument("--recipe-seeds", type=int, nargs="*", default=[],
                    help="also identify from the source's own starts (seeds) on 160-260 s")
    ap.add_argument("--results", nargs="*", default=[],
                    help="motionid result JSON files of NN identifications to set beside them")
    ap.add_argument("--each-start", action="store_true",
                    help="with --results: every successful start, not only the best")
    ap.add_argument("--output", default=None)
    args = ap.parse_args()
    rec = bundled_recording()
    plant = standing_plant(rec, None)
    out = {}
    # (name, law, parameters, fit, the formulation it was fitted in: cutoff, compatible)
    nets = [(name, SOURCE_NN, motionid_parameters(SOURCE_WEIGHTS[name]), SOURCE_RMS.get(name),
             None, True) for name in args.only]
    for path in args.results:
        res, _ = read_result(Path(path))
        cutoff = ((res.get("recording") or {}).get("filter") or {}).get("cutoff_hz")
        compatible = (res.get("problem") or {}).get("platform_input") == "nodes"
        ctrl = controller_from_dict(res["controller_config"])
        if not args.each_start:
            nets.append((Path(path).name, ctrl, res["parameters"], res.get("rms_total_deg"),
                         cutoff, compatible))
            continue
        for st in res.get("starts", []):
            if st.get("success"):
                per_joint = np.asarray(list((st.get("rms") or {}).values()), float)  # [rad]
                total = float(np.degrees(np.sqrt(np.mean(per_joint ** 2))))
                nets.append((f"{Path(path).name} seed {st['seed']}", ctrl, st["parameters"],
                             total, cutoff, compatible))
    for name, ctrl, params, rms, cutoff, compatible in nets:
        frac, right = stable_fraction(plant, ctrl, params, rec)
        data = along_data(plant, ctrl, params, rec)
        fit = held_out_rms(plant, ctrl, params, rec, (160.0, 260.0))
        held = held_out_rms(plant, ctrl, params, rec, (260.0, 300.0))
        windows = ([held_collocation(rec, ctrl, params, s, args.length, cutoff, compatible)
                    for s in args.starts_at])
        out[name] = {"fit_rms_deg": rms, "stable_fraction": frac, "largest_real_part": right,
                     "along_data": data, "forward_fit_window": fit, "forward_held_out": held,
                     "held_collocation": windows}
        fw, hw = _forward_text(fit), _forward_text(held)
        cols = "; ".join(f"{w['start']:g} s: {w['rms_deg']:.3f} deg ({w['iterations']} it)"
                         if w["rms_deg"] is not None else f"{w['start']:g} s: {w['status']}"
                         for w in windows)
        print(f"{name}: fit {rms}; stable at {frac:.1%} of the grid (largest real part "
              f"{right:+.2f} /s); along the data unstable at {data['unstable_fraction']:.0%} of "
              f"the intervals, largest real part {data['max_real']:+.1f} /s, beyond 1/h = 50 /s "
              f"at {data['beyond_resolution_fraction']:.1%}; "
              f"forward 160-260 s {fw}; 260-300 s {hw}"
              f"; held, {args.length:g} s windows: {cols}", flush=True)
    out["source_recipe"] = []
    for seed in args.recipe_seeds:
        r = source_recipe(rec, seed)
        out["source_recipe"].append(r)
        print(f"source recipe, seed {seed}: {r['status']}, {r['iterations']} iterations, "
              f"{r['seconds']:.0f} s, fit {r['rms_deg']} deg, {r['at_bound']} weights at the "
              f"+-5 box", flush=True)
    if args.output:
        Path(args.output).write_text(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()
