"""motionid vs opty: the same NN-controller identification of standing balance.

The problem is :mod:`standing_pd`'s (same data, window, filter, nodes, midpoint rule, plant,
scaled NLP, known-input handling, IPOPT options, fresh process per measurement), with the PD
law replaced by motionid's ``NN()`` (one hidden layer of 4 units, 30 dimensionless
parameters, bounds +-10, scale 1):

* ``u = x / input_scale`` (``x = [theta_a, theta_h, omega_a, omega_h]``),
* ``tau = TORQUE_SCALE * (W2 f(s (W1 u + b1)) / s + b2)``, ``TORQUE_SCALE = 100`` N m, ``s``
  the hidden scale (``NN().hidden_scale``, 0.1 since 2026-12-14; 1 in the runs before),
* ``f(z) = z + c (z - sqrt(z^2 + 1e-4)) / 2``, ``c = negative_slope - 1 = 0.7``,
* the default weight decay ``1e-4 * sum(p^2)`` [deg^2] in both objectives.

For opty the law is written as a sympy expression (:func:`nn_torque`); the ``check`` step
asserts that it equals ``NN().torque`` to 1e-10 N m at random states and parameters, and
evaluates opty's constraints and objective at motionid's optimum against motionid's own NLP
functions.

* Data: ``motionid.demo.bundled_recording()`` (``wang2020_p5_t3``), window [160, 160 + L] s,
  6 Hz low-pass, 50 nodes/s (the workers read the same folder through :mod:`standing_pd`'s
  ``load_window``; the check step asserts that the data are identical).
* Start: states = measured angles and rates (``pb.initial_states``; with ``--start
  fpd-states`` the FPD optimum's states), NN parameters
  ``numpy.random.default_rng(7).uniform(-0.3, 0.3, 30)`` (or ``embed_fpd``) for both tools.
* IPOPT: motionid's ``SolverOptions().ipopt()`` for both; motionid with its exact Hessian,
  opty with ``hessian_approximation = limited-memory`` (opty supplies no Hessian).
* Measurements: motionid and opty runs are interleaved (motionid, opty, motionid, opty ...)
  per length, each in a fresh process; the 1-minute load average is recorded around each.

Usage (run from the repository root)::

    python benchmarks/standing_nn_opty.py --lengths 10 30 --repeats 3 --opty-repeats 2 \\
        --output benchmarks/standing_nn_opty.json > benchmarks/standing_nn_opty.log
"""

from __future__ import annotations

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

import argparse  # noqa: E402
import json  # noqa: E402
import os  # noqa: E402
import statistics  # noqa: E402
import time  # noqa: E402

from standing_pd import (  # noqa: E402
    answer_as_worker,
    build_opty,
    cross_check,
    git_state,
    ipopt_options,
    load_window,
    motionid_problem,
    peak_rss_mib,
    run_header,
    run_worker,
    summarize,
    window_start,
    worker_motionid,
    worker_opty,
)

SEED = 7
HALF_RANGE = 0.3
START_ENV = "MOTIONID_BENCH_NN_START"  # how the driver tells its workers the start rule
WARM_ENV = "MOTIONID_BENCH_NN_WARM"  # "1": both tools with motionid's warm-start IPOPT settings
FPD_CACHE = Path("/tmp/motionid_bench_nn_fpd")
LABELS = {"motionid": "motionid (exact Hessian)", "opty": "opty (L-BFGS, scaled)"}


def nn_controller():
    from motionid.controllers import NN

    return NN()


def nn_p0(length: float | None = None):
    """The common start of the 30 NN parameters.

    ``--start small`` (default): uniform(-0.3, 0.3), ``default_rng(7)``. ``--start fpd``: the
    network equal to motionid's FPD optimum on the same window (``NN().embed_fpd``; the FPD fit
    is computed once per length, cached in ``FPD_CACHE`` and not part of either tool's time).
    """
    import numpy as np

    if os.environ.get(START_ENV, "small") == "small":
        return np.random.default_rng(SEED).uniform(-HALF_RANGE, HALF_RANGE,
                                                   nn_controller().n_p).tolist()
    cache = FPD_CACHE / f"fpd_{length:g}.json"
    if not cache.exists():
        from motionid.controllers import FPD
        from motionid.identify import identify

        rec, w = load_window(length)
        plant = motionid_problem(rec, w).plant
        res = identify(w, FPD(), plant=plant, starts=2, seed=0, workers=1, nodes_per_second=50,
                       scheme="midpoint")
        cache.parent.mkdir(parents=True, exist_ok=True)
        cache.write_text(json.dumps(res.best.parameters))
    return nn_controller().embed_fpd(json.loads(cache.read_text())).tolist()


def nn_torque(x, p):
    """motionid's ``NN().torque`` as sympy: ``x`` the four states, ``p`` parameters by name."""
    import sympy as sm

    from motionid.controllers.linear import JOINTS
    from motionid.controllers.neural import SMOOTHING, STATE_LABELS, TORQUE_SCALE

    ctrl = nn_controller()
    assert ctrl.delays == (0.0,)
    c = ctrl.negative_slope - 1.0
    u = [xi / s for xi, s in zip(x, ctrl.input_scale, strict=True)]
    hidden = []
    for h in range(ctrl.hidden):
        z = sum((p[f"w1_{h}_{lab}_d0"] * ui for lab, ui in zip(STATE_LABELS, u, strict=True)),
                sm.S.Zero) + p[f"b1_{h}"]
        z = ctrl.hidden_scale * z
        hidden.append((z + c * (z - sm.sqrt(z**2 + SMOOTHING)) / 2) / ctrl.hidden_scale)
    return sm.Matrix([TORQUE_SCALE * (sum((p[f"w2_{o}_{h}"] * hidden[h]
                                           for h in range(ctrl.hidden)), sm.S.Zero)
                                      + p[f"b2_{o}"]) for o in JOINTS])


def nn_problem(rec, w):
    """The NN problem of window ``w``; with ``--start fpd-states`` every start (both tools)
    begins at the FPD optimum's states (cached, computed before any timed run)."""
    from dataclasses import replace

    pb = motionid_problem(rec, w, nn_controller())
    if os.environ.get(START_ENV) != "fpd-states":
        return pb
    return replace(pb, start_states=fpd_states(rec, w))


def fpd_states(rec, w):
    """States of the FPD optimum on window ``w`` (from the cached FPD parameters)."""
    import numpy as np

    from motionid.controllers import FPD
    from motionid.standing.nlp import transcribe

    t0, t1 = float(w.time[0]), float(w.time[-1])
    cache = FPD_CACHE / f"fpd_states_{t0:.3f}_{t1:.3f}.npy"
    if not cache.exists():
        params = json.loads((FPD_CACHE / f"fpd_{t1 - t0:g}.json").read_text())
        sol = transcribe(motionid_problem(rec, w, FPD())).solve(FPD().check_parameters(params))
        assert sol.success, sol.status
        np.save(cache, sol.states[0])
    return np.load(cache)


# ---------------------------------------------------------------------------------------------
# workers (fresh process each)
# ---------------------------------------------------------------------------------------------
def warm() -> bool:
    """Whether this run gives both tools the warm-start IPOPT settings (``--warm-start``)."""
    return os.environ.get(WARM_ENV) == "1"


def w_motionid(length: float) -> dict:
    return worker_motionid(length, make_problem=nn_problem, p0=nn_p0(length), warm_start=warm())


def w_opty(length: float) -> dict:
    return worker_opty(length, scaling="motionid", make_problem=nn_problem, p0=nn_p0(length),
                       torque_law=nn_torque, tool="opty", warm_start=warm())


def w_check(length: float) -> dict:
    """Law identity, data identity, and opty's NLP evaluated at motionid's optimum."""
    import casadi as ca
    import numpy as np
    import sympy as sm

    from motionid.bundled import bundled_recording
    from motionid.core.solver import SolverOptions
    from motionid.standing.nlp import transcribe

    ctrl = nn_controller()
    names = ctrl.parameter_names
    # 1. the sympy law equals NN().torque
    xs = sm.symbols("x0:4")
    ps = tuple(sm.Symbol(n) for n in names)
    f_sym = sm.lambdify([xs, ps], nn_torque(xs, dict(zip(names, ps, strict=True))), "numpy")
    xc, pc = ca.SX.sym("x", 4), ca.SX.sym("p", ctrl.n_p)
    f_ca = ca.Function("nn", [xc, pc], [ctrl.torque(xc, pc)])
    rng = np.random.default_rng(12345)
    n_samples, worst, worst_rel, biggest = 2000, 0.0, 0.0, 0.0
    for i in range(n_samples):
        # states around quiet stance and beyond; half the parameters large (up to the bound)
        x = rng.uniform(-1, 1, 4) * np.array([0.2, 0.3, 1.0, 2.0])
        p = rng.uniform(-1, 1, ctrl.n_p) * (10.0 if i % 2 else 1.0)
        t_sym = np.asarray(f_sym(x, p), dtype=float).ravel()
        t_ca = np.asarray(f_ca(x, p)).ravel()
        d = float(np.max(np.abs(t_sym - t_ca)))
        worst = max(worst, d)
        worst_rel = max(worst_rel, d / max(float(np.max(np.abs(t_ca))), 1.0))
        biggest = max(biggest, float(np.max(np.abs(t_ca))))
    assert worst_rel <= 1e-10, f"sympy NN law differs from NN().torque by {worst} N m"
    # 2. the data the workers use are motionid.demo.bundled_recording()'s
    rec, w = load_window(length)
    t0 = window_start(length)
    wb = bundled_recording().window(t0, t0 + length).filtered(6.0)
    pb = nn_problem(rec, w)
    pb_b = nn_problem(bundled_recording(), wb)
    same_data = bool(np.array_equal(pb.measured, pb_b.measured)
                     and np.array_equal(pb.inputs, pb_b.inputs)
                     and np.array_equal(pb.initial_states, pb_b.initial_states))
    assert same_data, "load_window differs from motionid.demo.bundled_recording()"
    # 3. opty's NLP at motionid's optimum, against motionid's own functions
    tp = transcribe(pb, SolverOptions())
    sol = tp.solve(np.array(nn_p0(length)))
    prob, hp = build_opty(pb, scaling="motionid", torque_law=nn_torque)
    p_arr = np.array([sol.parameters[n] for n in names])
    z = tp.layout.pack(sol.states, p_arr)
    free = hp["pack"](sol.states[0], sol.parameters)
    N = pb.n_nodes
    g_m = np.asarray(tp.functions["constraints"](z)).ravel().reshape(N - 1, 4).T  # scaled rows
    g_o = prob.constraints(free).reshape(4, N - 1)  # scaled rows (same row scales)
    g_phys = hp["residuals"](free)
    f_m = float(tp.functions["objective"](z))
    f_o = float(hp["obj"](free))
    return {
        "tool": "check", "length_s": length,
        "law": {"samples": n_samples, "max_abs_torque_difference_Nm": worst,
                "max_rel_torque_difference": worst_rel, "largest_torque_Nm": biggest,
                "tolerance": 1e-10},
        "data_identical_to_bundled_recording": same_data,
        "motionid_status": sol.status, "motionid_objective_rad2": sol.objective,
        "max_abs_scaled_constraint_difference_opty_minus_motionid": float(
            np.max(np.abs(g_o - g_m))),
        "max_abs_scaled_constraint_motionid": float(np.max(np.abs(g_m))),
        "max_abs_kinematic_residual_rad_s": float(np.max(np.abs(g_phys[:2]))),
        "max_abs_dynamic_residual_Nm": float(np.max(np.abs(g_phys[2:]))),
        "objective_ipopt_deg2": {"motionid": f_m, "opty": f_o,
                                 "relative_difference": abs(f_o - f_m) / abs(f_m)},
    }


def w_cross(length: float) -> dict:
    """Both tools from the common start, then each restarted from the other's end point."""
    from motionid.core.solver import SolverOptions
    from motionid.standing.nlp import transcribe

    rec, w = load_window(length)
    pb = nn_problem(rec, w)
    prob, hp = build_opty(pb, scaling="motionid", torque_law=nn_torque)
    return cross_check(transcribe(pb, SolverOptions()), prob, hp, nn_p0(length), length,
                       restarted="motionid_from_opty_end_point")


WORKERS = {"motionid": w_motionid, "opty": w_opty, "check": w_check, "cross": w_cross}


# ---------------------------------------------------------------------------------------------
# driver
# ---------------------------------------------------------------------------------------------
def _load() -> float:
    return os.getloadavg()[0]


def compare(sm_: dict, so: dict) -> dict:
    """Same optimum? Objective and parameter differences of opty's result vs motionid's."""
    pm, po = sm_["parameters"], so["parameters"]
    diffs = {n: abs(po[n] - pm[n]) for n in pm}
    worst = max(diffs, key=diffs.get)
    return {"objective_relative_difference": so["objective_rad2"] / sm_["objective_rad2"] - 1.0,
            "max_abs_parameter_difference": diffs[worst], "worst_parameter": worst,
            "max_abs_parameter": max(abs(v) for v in pm.values())}


def markdown(summaries, ratios, comparisons) -> str:
    lines = ["| data [s] | nodes | tool | runs | build [s] | solve [s] | build + solve [s] | "
             "iterations | status | objective [rad²] | peak RSS [MiB] | ΔRSS [MiB] | "
             "opty/motionid solve | opty/motionid build + solve |",
             "|---:|---:|:--|---:|---:|---:|---:|---:|:--|---:|---:|---:|---:|---:|"]
    for s in summaries:
        r = ratios.get(s["length_s"])
        rs = f"**{r['solve']:.1f}**" if r and s["tool"] == "opty" else "—"
        rt = f"**{r['time_to_solution']:.1f}**" if r and s["tool"] == "opty" else "—"
        lines.append(
            f"| {s['length_s']:g} | {s['n_nodes']} | {LABELS[s['tool']]} | {s['repeats']} | "
            f"{s['build_s']:.3g} | {s['solve_s']:.3g} | {s['time_to_solution_s']:.3g} | "
            f"{s['iterations']:g} | {', '.join(s['status'])} | {s['objective_rad2']:.6e} | "
            f"{s['peak_rss_mib']:.1f} | {s['delta_rss_mib']:.1f} | {rs} | {rt} |")
    lines += ["", "| data [s] | objective opty/motionid − 1 | max abs parameter difference | "
              "(parameter) | largest abs parameter | same optimum |",
              "|---:|---:|---:|:--|---:|:--|"]
    for L, c in comparisons.items():
        lines.append(f"| {L:g} | {c['objective_relative_difference']:.2e} | "
                     f"{c['max_abs_parameter_difference']:.2e} | {c['worst_parameter']} | "
                     f"{c['max_abs_parameter']:.3g} | {'yes' if c['same_optimum'] else 'NO'} |")
    return "\n".join(lines)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--lengths", type=float, nargs="+", default=[10.0, 30.0],
                    help="data lengths [s] (default 10 30)")
    ap.add_argument("--repeats", type=int, default=3, help="motionid runs per length (3)")
    ap.add_argument("--opty-repeats", type=int, default=1, help="opty runs per length (1)")
    ap.add_argument("--budget-s", type=float, default=None,
                    help="no repeat beyond the first (either tool) is started once the run "
                         "has taken this many seconds")
    ap.add_argument("--check-lengths", type=float, nargs="*", default=None,
                    help="lengths [s] of the check step (default: the shortest length; none "
                         "to skip it)")
    ap.add_argument("--cross-start", type=float, nargs="*", default=[], metavar="LENGTH",
                    help="lengths [s] at which each tool is restarted from the other's end "
                         "point (after the measurements)")
    ap.add_argument("--output", type=Path, help="write all runs and medians as JSON")
    ap.add_argument("--start", choices=("small", "fpd", "fpd-states"), default="small",
                    help="NN start: small random weights (default) or the network equal to "
                         "motionid's FPD optimum on the window (embed_fpd), with the measured "
                         "states (fpd) or the FPD optimum's states (fpd-states)")
    ap.add_argument("--warm-start", action="store_true",
                    help="both tools with motionid's warm-start IPOPT settings "
                         "(SolverOptions.warm_start: mu_init 1e-5, bound_push/frac 1e-8)")
    ap.add_argument("--worker", nargs=2, metavar=("TOOL", "LENGTH"), help=argparse.SUPPRESS)
    args = ap.parse_args(argv)

    os.environ[START_ENV] = os.environ.get(START_ENV, args.start) if args.worker else args.start
    if not args.worker:
        os.environ[WARM_ENV] = "1" if args.warm_start else "0"
    if args.worker:
        return answer_as_worker(args.worker, WORKERS)

    started = time.time()
    code_before = git_state()
    if args.start != "small":  # the FPD fits, once per length, before any timed run
        for L in args.lengths:
            nn_p0(L)
            nn_problem(*load_window(L))
    runs, summaries, checks, ratios, comparisons, loads = [], [], [], {}, {}, []
    check_lengths = [min(args.lengths)] if args.check_lengths is None else args.check_lengths
    if check_lengths:
        for L in check_lengths:
            c = run_worker("check", L, __file__)
            checks.append(c)
            print(f"# check {L:6g} s: law max|dtau| {c['law']['max_abs_torque_difference_Nm']:.1e}"
                  f" N m; opty-motionid constraints {c['max_abs_scaled_constraint_difference_opty_minus_motionid']:.1e}"  # noqa: E501
                  f" (scaled); objective rel. diff {c['objective_ipopt_deg2']['relative_difference']:.1e}",  # noqa: E501
                  flush=True)
    for L in args.lengths:
        done = {"motionid": [], "opty": []}
        for i in range(max(args.repeats, args.opty_repeats)):
            for tool, reps in (("motionid", args.repeats), ("opty", args.opty_repeats)):
                if i >= reps:
                    continue
                if (i > 0 and args.budget_s is not None
                        and time.time() - started > args.budget_s):
                    print(f"# {tool} {L:g} s: budget reached, no run {i + 1}", flush=True)
                    continue
                load0 = _load()
                r = run_worker(tool, L, __file__)
                r["loadavg_1min_before"], r["loadavg_1min_after"] = load0, _load()
                loads.append(r["loadavg_1min_after"])
                print(f"# {tool:8s} {L:6g} s run {i + 1}: build {r['build_s']:.3f} s, solve "
                      f"{r['solve_s']:.3f} s, {r['iterations']} it, {r['status']}, objective "
                      f"{r['objective_rad2']:.10e}, load {load0:.1f}", flush=True)
                done[tool].append(r)
        runs += done["motionid"] + done["opty"]
        sm_, so = summarize(done["motionid"]), summarize(done["opty"])
        summaries += [sm_, so]
        ratios[L] = {"solve": so["solve_s"] / sm_["solve_s"],
                     "time_to_solution": so["time_to_solution_s"] / sm_["time_to_solution_s"]}
        c = compare(sm_, so)
        c["same_optimum"] = bool(abs(c["objective_relative_difference"]) < 1e-6
                                 and c["max_abs_parameter_difference"] < 1e-3)
        c["all_runs_same_objective_rel_spread"] = {
            t: (max(r["objective_rad2"] for r in done[t])
                / min(r["objective_rad2"] for r in done[t]) - 1.0) for t in done}
        comparisons[L] = c
    cross = []
    for L in args.cross_start:
        cross.append(run_worker("cross", L, __file__))
        print(f"# cross {L:6g} s done", flush=True)
    table = markdown(summaries, ratios, comparisons)
    print()
    print(table)
    print("\nMedians over the runs. build = construction in a fresh process (problem from the "
          "windowed data, sympy derivation, CasADi functions / opty code generation and C "
          "compilation); solve = IPOPT wall time. Same optimum: |objective rel. diff| < 1e-6 "
          "and max |parameter difference| < 1e-3 (parameters are dimensionless, bound 10).")
    print("\nIdentified NN parameters (last run):")
    for s in summaries:
        print(f"  {s['length_s']:6g} s {s['tool']:>8}: "
              + ", ".join(f"{v:.6g}" for v in s["parameters"].values()))
    for c in cross:
        print(f"\nCross-starts at {c['length_s']:g} s (objective [rad^2], iterations, status):")
        for key in ("motionid_from_P0", "opty_from_P0", "motionid_from_opty_end_point",
                    "opty_from_motionid_optimum"):
            e = c[key]
            print(f"  {key:>29}: {e['objective_rad2']:.10e}, {e['iterations']} it, "
                  f"{e.get('status', e.get('ipopt_status'))}, {e['seconds']:.1f} s")
    code_after = git_state()
    if code_after != code_before:
        print("\nWARNING: motionid's code changed during the run.")
    if args.output:
        doc = {
            **run_header("benchmarks/standing_nn_opty.py", started,
                         loadavg_at_end=list(os.getloadavg()),
                         loadavg_1min_after_runs={"median": statistics.median(loads),
                                                  "min": min(loads), "max": max(loads)}),
            "settings": {"controller": nn_controller().to_dict(), "start": args.start,
                         "P0": {L: nn_p0(L) for L in args.lengths},
                         "P0_rule": (f"numpy.random.default_rng({SEED}).uniform(-{HALF_RANGE}, "
                                     f"{HALF_RANGE}, 30)" if args.start == "small" else
                                     "NN().embed_fpd(motionid FPD optimum on the window)"),
                         "ipopt_motionid": ipopt_options(warm()),
                         "ipopt_opty": {**ipopt_options(warm()),
                                        "hessian_approximation": "limited-memory"},
                         "repeats": args.repeats, "opty_repeats_requested": args.opty_repeats,
                         "budget_s": args.budget_s, "check_lengths": check_lengths,
                         "threads": 1},
            "code": {"before": code_before, "after": code_after,
                     "unchanged": code_before == code_after},
            "summaries": summaries,
            "ratios_opty_over_motionid": [{"length_s": L, **r} for L, r in ratios.items()],
            "same_optimum": [{"length_s": L, **c} for L, c in comparisons.items()],
            "checks": checks, "cross_starts": cross, "markdown_table": table, "runs": runs,
            "peak_rss_note": "ru_maxrss of the worker; "
                             f"{peak_rss_mib():.0f} MiB is this driver's own",
        }
        args.output.parent.mkdir(parents=True, exist_ok=True)
        args.output.write_text(json.dumps(doc, indent=2))
        print(f"\nwrote {args.output}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
