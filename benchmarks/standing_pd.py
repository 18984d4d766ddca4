"""motionid vs opty: the same deterministic PD identification of standing balance.

The problem (identical for both tools)
--------------------------------------
* Data: ``wang2020_p5_t3``, window ``[160, 160 + L]`` s, 6 Hz low-pass, collocation nodes at
  50 Hz (h = 0.02 s), implicit midpoint rule. The recording ends at 310 s, so a window that
  would end after 305 s ends at 305 s instead (300 s of data: 5-305 s; see ``window_start``).
* States ``x = [theta_a, theta_h, omega_a, omega_h]``; unknowns ``kp_ankle, kd_ankle, kp_hip,
  kd_hip, ref_ankle, ref_hip`` with motionid's default bounds; state bounds +-1 rad, +-5 rad/s.
* Dynamics ``M(q) v' + bias(q, v, a) = tau``, ``tau = [kp_a (ref_a - theta_a) - kd_a omega_a,
  kp_h (ref_h - theta_h) - kd_h omega_h]``, M and bias from
  :func:`motionid.plants.derive_standing.derive` with the participant's segment values.
* Objective: mean over nodes and both angles of ``(theta - measured)^2``. Both tools hand IPOPT
  this mean in deg^2; the tables report it in rad^2 (motionid's ``Solution.objective``).
* Start: states = ``pb.initial_states`` (measured angles and rates), parameters
  ``[500, 50, 500, 50, 0, 0]``.
* IPOPT: both get motionid's ``SolverOptions().ipopt()`` (tol 1e-8, acceptable_tol 1e-6,
  max_iter 1000, MUMPS, ``mumps_scaling = 0`` when this was written), except that motionid
  gives IPOPT the exact Hessian (CasADi AD) while opty has no Hessian, so IPOPT runs it with
  ``hessian_approximation = limited-memory`` (L-BFGS), as cyipopt would by itself.

Tools compared
--------------
* ``motionid``: ``transcribe(pb, SolverOptions()).solve(P0)``.
* ``opty``: opty posed on exactly motionid's scaled NLP: its unknowns are the states divided by
  motionid's state scales and the parameters divided by the controller scales; kinematic rows
  are divided by the rate scales and dynamic rows by motionid's torque scale. This is the
  like-for-like comparison (same NLP, same start; only Hessian and implementation differ).
* ``opty-SI``: opty posed in SI units (rad, rad/s, N m, N m/rad), as one would first write it.
  With L-BFGS it reaches the 1000-iteration limit at every length measured; its times are
  lower bounds of a time-to-solution.

Known input in opty's midpoint rule
-----------------------------------
motionid evaluates interval k's dynamics with the interval-mean platform acceleration
``u_k = pb.inputs[k, 0]`` (N - 1 values). opty's midpoint rule evaluates them with
``(a_k + a_k+1) / 2`` of a known trajectory given at the N nodes. We therefore hand opty the
node sequence ``c`` that solves ``(c_k + c_k+1) / 2 = u_k`` exactly (``c_k+1 = 2 u_k - c_k``;
the free alternating mode ``(-1)^k alpha`` is chosen to make ``c`` as smooth as possible). The
discretized equations are then the same; the ``check`` step evaluates opty's constraints at
motionid's optimum to prove it, and also reports what the naive choice (padding ``u`` with its
last value) would have cost.

Every measurement runs in a fresh subprocess (``--worker``), so construction times include the
symbolic derivation of the plant and, for opty, code generation and C compilation; library
imports are timed separately and excluded. Peak memory is the worker's ``ru_maxrss``.

Usage (the run recorded in BENCHMARKS.md, ~16 min on 2 cores)::

    python benchmarks/standing_pd.py --lengths 10 30 100 --repeats 3 --opty-repeats 3 \\
        --opty-si-repeats 1 --motionid-only-lengths 300 --cross-start 100 \\
        --output benchmarks/standing_pd.json
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS",
             "VECLIB_MAXIMUM_THREADS", "NUMEXPR_NUM_THREADS", "BLIS_NUM_THREADS"):
    os.environ[_var] = "1"

import argparse  # noqa: E402
import json  # noqa: E402
import platform  # noqa: E402
import re  # noqa: E402
import resource  # noqa: E402
import statistics  # noqa: E402
import subprocess  # noqa: E402
import sys  # noqa: E402
import tempfile  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

RECORDING = Path(__file__).resolve().parents[1] / "motionid" / "data" / "wang2020_p5_t3"
START = 160.0
#: Last usable time of the recording used for windows that do not fit after START [s].
LATEST_END = 305.0
P0 = [500.0, 50.0, 500.0, 50.0, 0.0, 0.0]
PARAMETER_NAMES = ("kp_ankle", "kd_ankle", "kp_hip", "kd_hip", "ref_ankle", "ref_hip")
DEG = 180.0 / 3.141592653589793


def ipopt_options(warm_start: bool = False) -> dict:
    """motionid's default IPOPT options (``SolverOptions().ipopt()``), given to opty as well.

    Only ``hessian_approximation`` differs: opty supplies no Hessian, so it runs with
    ``limited-memory``. ``warm_start`` adds motionid's warm-start settings (for both tools).
    """
    from motionid.core.solver import SolverOptions

    return SolverOptions(warm_start=warm_start).ipopt()


def git_state() -> dict:
    """HEAD and the uncommitted changes under motionid/ (the code being measured)."""
    root = Path(__file__).resolve().parents[1]

    def git(*a):
        try:
            return subprocess.run(["git", *a], cwd=root, capture_output=True, text=True,
                                  timeout=30).stdout.strip()
        except (OSError, subprocess.SubprocessError):
            return ""

    return {"head": git("rev-parse", "HEAD"),
            "motionid_changes": git("status", "--porcelain", "--", "motionid"),
            "motionid_diff_sha1": _sha1(git("diff", "HEAD", "--", "motionid"))}


def _sha1(text: str) -> str:
    import hashlib

    return hashlib.sha1(text.encode()).hexdigest()


def window_start(length: float) -> float:
    """160 s, unless the window would run past LATEST_END (then it ends there)."""
    return START if START + length <= LATEST_END else max(0.0, LATEST_END - length)


def peak_rss_mib() -> float:
    """Peak resident set size of this process [MiB] (Linux reports KiB)."""
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


# ---------------------------------------------------------------------------------------------
# problem pieces shared by the workers
# ---------------------------------------------------------------------------------------------
def load_window(length: float):
    from motionid.io import read_recording

    rec = read_recording(str(RECORDING))
    t0 = window_start(length)
    return rec, rec.window(t0, t0 + length).filtered(6.0)


def motionid_problem(rec, w, controller=None):
    """The identification problem of window ``w`` (controller: PD unless given)."""
    from motionid.controllers import PD
    from motionid.plants import SegmentParameters, StandingPlant
    from motionid.standing.problem import IdentificationProblem

    plant = StandingPlant(SegmentParameters(**rec.meta["segments"]))
    return IdentificationProblem.from_recording(w, plant, controller or PD(),
                                                nodes_per_second=50, scheme="midpoint")


def pd_torque(x, p):
    """The PD law as sympy: ``x = (theta_a, theta_h, omega_a, omega_h)``, ``p`` by name."""
    import sympy as sm

    ta, th, oa, oh = x
    return sm.Matrix([p["kp_ankle"] * (p["ref_ankle"] - ta) - p["kd_ankle"] * oa,
                      p["kp_hip"] * (p["ref_hip"] - th) - p["kd_hip"] * oh])


def midpoint_node_input(u_mean):
    """Node values c (length N) with (c_k + c_k+1)/2 == u_mean[k] for all k (see module doc)."""
    import numpy as np

    u = np.asarray(u_mean, dtype=float)
    n = u.size + 1
    d = np.empty(n)
    d[0] = 0.0
    for k in range(n - 1):
        d[k + 1] = 2.0 * u[k] - d[k]
    s = (-1.0) ** np.arange(n)
    # c = d + alpha s; choose alpha minimizing sum (c_k+1 - c_k)^2
    alpha = float(np.sum(s[:-1] * np.diff(d)) / (2.0 * (n - 1)))
    return d + alpha * s


def build_opty(pb, known_input: str = "midpoint-exact", scaling: str = "none",
               torque_law=pd_torque, warm_start: bool = False):
    """The opty Problem of ``pb`` (see module doc). Returns (problem, helpers dict).

    ``warm_start`` gives IPOPT motionid's warm-start settings (``SolverOptions.warm_start``).

    ``torque_law(x, p)`` is the controller as sympy (default :func:`pd_torque`): ``x`` the four
    physical states, ``p`` a dict of the physical parameters by ``pb.controller``'s names.

    ``scaling="none"`` poses it in SI units (rad, rad/s, N m, N m/rad ...), as an opty user
    would write it. ``scaling="motionid"`` poses exactly motionid's scaled NLP: opty's unknowns
    are the states divided by motionid's state scales and the parameters divided by the
    controller scales, kinematic rows are divided by the rate scales and dynamic rows by
    motionid's torque scale (1 % of the body's gravitational moment).
    """
    import numpy as np
    import sympy as sm
    import sympy.physics.mechanics as me
    from opty import Problem

    from motionid.plants.derive_standing import derive
    from motionid.standing.nlp import state_scale

    d = derive()
    seg = pb.plant.segments.as_array()
    values = dict(zip(d["params"], [*seg, pb.plant.gravity], strict=True))
    if scaling == "none":
        sx = np.ones(4)
        sp = np.ones(pb.controller.n_p)
        row = np.ones(4)
    elif scaling == "motionid":
        sx = state_scale(pb)
        sp = pb.controller.scale()
        segs = pb.plant.segments
        torque = max(segs.total_mass * 9.81 * segs.l_leg / 100.0, 1e-3)
        row = np.r_[sx[2:], torque, torque]
    else:
        raise ValueError(scaling)

    t = me.dynamicsymbols._t
    # opty's unknown trajectories (scaled states when scaling == "motionid")
    states = tuple(me.dynamicsymbols("theta_a theta_h omega_a omega_h"))
    ta, th, oa, oh = (float(s_) * x_ for s_, x_ in zip(sx, states, strict=True))
    a = me.dynamicsymbols("a")
    names = tuple(pb.controller.parameter_names)
    psyms = tuple(sm.Symbol(n) for n in names)
    p_phys = {n: float(s_) * p_ for n, s_, p_ in zip(names, sp, psyms, strict=True)}
    to_dyn = {d["q"][0]: ta, d["q"][1]: th, d["u"][0]: oa, d["u"][1]: oh, d["a"]: a}
    mass = d["mass_matrix"].xreplace(values).xreplace(to_dyn)
    bias = d["bias"].xreplace(values).xreplace(to_dyn)
    tau = torque_law((ta, th, oa, oh), p_phys)
    acc = sm.Matrix([oa.diff(t), oh.diff(t)])
    dyn = mass * acc + bias - tau
    eom = sm.Matrix([(ta.diff(t) - oa) / float(row[0]), (th.diff(t) - oh) / float(row[1]),
                     dyn[0] / float(row[2]), dyn[1] / float(row[3])])

    N = pb.n_nodes
    h = pb.step
    u_mean = pb.inputs[:, 0]
    if known_input == "midpoint-exact":
        a_nodes = midpoint_node_input(u_mean)
    elif known_input == "pad":
        a_nodes = np.r_[u_mean, u_mean[-1]]
    else:
        raise ValueError(known_input)

    meas = pb.measured  # (N, 2): ankle, hip
    c = DEG**2 / meas.size
    s_a, s_h = float(sx[0]), float(sx[1])
    # the networks' weight decay, wd * sum(p^2) [deg^2], as in motionid's objective
    wd = float(getattr(pb.controller, "weight_decay", 0.0))
    sp_free = np.ones(len(names))  # parameter scales in opty's order (filled below)

    def obj(free):
        e_a = s_a * free[:N] - meas[:, 0]
        e_h = s_h * free[N:2 * N] - meas[:, 1]
        pen = wd * float(np.sum((sp_free * free[4 * N:]) ** 2)) if wd else 0.0
        return c * (np.dot(e_a, e_a) + np.dot(e_h, e_h)) + pen

    def obj_grad(free):
        g = np.zeros_like(free)
        g[:N] = 2.0 * c * s_a * (s_a * free[:N] - meas[:, 0])
        g[N:2 * N] = 2.0 * c * s_h * (s_h * free[N:2 * N] - meas[:, 1])
        if wd:
            g[4 * N:] = 2.0 * wd * sp_free**2 * free[4 * N:]
        return g

    bounds = {s_: (float(lo / k), float(hi / k))
              for s_, lo, hi, k in zip(states, pb.state_lower, pb.state_upper, sx, strict=True)}
    named = dict(zip(names, psyms, strict=True))
    for i, name in enumerate(names):
        bounds[named[name]] = (float(pb.lower[i] / sp[i]), float(pb.upper[i] / sp[i]))

    t_problem = time.perf_counter()
    prob = Problem(obj, obj_grad, eom, states, N, h,
                   known_trajectory_map={a: a_nodes},
                   integration_method="midpoint", parallel=False, bounds=bounds,
                   time_symbol=t)
    t_problem = time.perf_counter() - t_problem
    for k, v in ipopt_options(warm_start).items():
        if k != "hessian_approximation":
            prob.add_option(k, v)
    prob.add_option("hessian_approximation", "limited-memory")  # what cyipopt sets anyway
    # cyipopt reports no iteration count: let IPOPT write its summary (no per-iteration lines)
    summary = Path(tempfile.mkdtemp(prefix="opty_ipopt_")) / "ipopt.txt"
    prob.add_option("output_file", str(summary))
    prob.add_option("file_print_level", 3)

    def iterations():
        """IPOPT's 'Number of Iterations' of the last solve (-1 if not found)."""
        found = re.findall(r"Number of Iterations\.+:\s*(\d+)", summary.read_text())
        return int(found[-1]) if found else -1

    order = [sym.name for sym in prob.collocator.unknown_parameters]  # opty sorts by name
    p_scale = dict(zip(names, sp, strict=True))
    sp_free[:] = [p_scale[n] for n in order]

    def pack(x, p_named):
        """free = [theta_a(N), theta_h(N), omega_a(N), omega_h(N), parameters (opty order)]."""
        z = (np.asarray(x) / sx).T.ravel()
        return np.r_[z, [p_named[n] / p_scale[n] for n in order]]

    def unpack(free):
        x = free[:4 * N].reshape(4, N).T * sx
        p = dict(zip(order, free[4 * N:], strict=True))
        return x, {n: float(p[n] * p_scale[n]) for n in names}

    def residuals(free):
        """Constraints in physical units: rows (theta', theta', torque, torque) x intervals."""
        return prob.constraints(free).reshape(4, N - 1) * row[:, None]

    return prob, {"pack": pack, "unpack": unpack, "order": order, "a_nodes": a_nodes,
                  "obj": obj, "residuals": residuals, "iterations": iterations,
                  "problem_constructor_s": t_problem}


# ---------------------------------------------------------------------------------------------
# workers (one measurement per fresh process)
# ---------------------------------------------------------------------------------------------
def _imports():
    """Import everything both workers use (timed; excluded from construction time)."""
    t0 = time.perf_counter()
    import casadi  # noqa: F401
    import numpy  # noqa: F401
    import opty  # noqa: F401
    import sympy  # noqa: F401

    import motionid.controllers  # noqa: F401
    import motionid.io  # noqa: F401
    import motionid.plants  # noqa: F401
    import motionid.standing.nlp  # noqa: F401
    import motionid.standing.problem  # noqa: F401
    return time.perf_counter() - t0


def worker_motionid(length: float, make_problem=motionid_problem, p0=P0,
                    warm_start: bool = False) -> dict:
    imp = _imports()
    import numpy as np

    from motionid.core.solver import SolverOptions
    from motionid.standing.nlp import transcribe

    rec, w = load_window(length)
    rss_data = peak_rss_mib()
    t0 = time.perf_counter()
    pb = make_problem(rec, w)
    tp = transcribe(pb, SolverOptions(warm_start=warm_start))
    build = time.perf_counter() - t0
    sol = tp.solve(np.array(p0))
    err = tp.problem.tracking_errors(sol.states)[0]
    return {
        "tool": "motionid", "length_s": length, "window_start_s": window_start(length),
        "n_nodes": pb.n_nodes, "n_unknowns": int(tp.layout.size),
        "n_constraints": int(tp.n_constraints),
        "import_s": imp, "build_s": build, "build_s_transcribe_only": tp.build_seconds,
        "solve_s": sol.seconds, "iterations": sol.iterations, "status": sol.status,
        "success": sol.success, "objective_rad2": float(np.mean(err**2)),
        "rms_deg": float(np.sqrt(np.mean(err**2)) * DEG),
        "rms_deg_by_joint": {j: float(np.sqrt(np.mean(err[:, i] ** 2)) * DEG)
                             for i, j in enumerate(pb.tracked)},
        "parameters": {k: float(v) for k, v in sol.parameters.items()},
        "hessian": "exact (CasADi AD)",
        "peak_rss_mib": peak_rss_mib(), "rss_after_imports_and_data_mib": rss_data,
    }


def worker_opty(length: float, scaling: str = "none", make_problem=motionid_problem, p0=P0,
                torque_law=pd_torque, tool=None, warm_start: bool = False) -> dict:
    imp = _imports()
    import numpy as np

    rec, w = load_window(length)
    rss_data = peak_rss_mib()
    t0 = time.perf_counter()
    pb = make_problem(rec, w)
    prob, hp = build_opty(pb, scaling=scaling, torque_law=torque_law, warm_start=warm_start)
    build = time.perf_counter() - t0
    start = pb.initial_states if pb.start_states is None else pb.start_states
    x0 = np.clip(start, pb.state_lower, pb.state_upper)
    free0 = hp["pack"](x0, dict(zip(pb.controller.parameter_names, p0, strict=True)))
    t1 = time.perf_counter()
    free, info = prob.solve(free0)
    solve = time.perf_counter() - t1
    x, p = hp["unpack"](free)
    err = x[:, :2] - pb.measured
    status = info["status_msg"].decode() if isinstance(info["status_msg"], bytes) \
        else str(info["status_msg"])
    return {
        "tool": tool or ("opty-si" if scaling == "none" else "opty"), "length_s": length,
        "window_start_s": window_start(length), "scaling": scaling,
        "n_nodes": pb.n_nodes, "n_unknowns": int(prob.num_free),
        "n_constraints": int(prob.num_constraints),
        "import_s": imp, "build_s": build, "solve_s": solve,
        "build_s_opty_problem_constructor": hp["problem_constructor_s"],
        "iterations": hp["iterations"](), "intermediate_calls": len(prob.obj_value),
        "status": status,
        "ipopt_status": int(info["status"]), "success": int(info["status"]) in (0, 1),
        "objective_rad2": float(np.mean(err**2)), "rms_deg": float(np.sqrt(np.mean(err**2)) * DEG),
        "rms_deg_by_joint": {j: float(np.sqrt(np.mean(err[:, i] ** 2)) * DEG)
                             for i, j in enumerate(pb.tracked)},
        "parameters": p, "hessian": "limited-memory (L-BFGS)",
        "max_abs_dynamic_residual_Nm": float(np.max(np.abs(hp["residuals"](free)[2:]))),
        "peak_rss_mib": peak_rss_mib(), "rss_after_imports_and_data_mib": rss_data,
        "peak_rss_children_mib": resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024.0,
    }


def worker_check(length: float) -> dict:
    """Evaluate opty's constraints/objective at motionid's optimum (equivalence of the NLPs)."""
    import numpy as np

    from motionid.core.solver import SolverOptions
    from motionid.standing.nlp import transcribe

    rec, w = load_window(length)
    pb = motionid_problem(rec, w)
    tp = transcribe(pb, SolverOptions())
    sol = tp.solve(np.array(P0))
    x = sol.states[0]
    out = {"tool": "check", "length_s": length, "motionid_objective_rad2": sol.objective}
    for mode in ("midpoint-exact", "pad"):
        prob, hp = build_opty(pb, known_input=mode)
        free = hp["pack"](x, sol.parameters)
        g = hp["residuals"](free)  # physical units; rows: eom order x intervals
        a_nodes = hp["a_nodes"]
        out[mode] = {
            "max_abs_kinematic_residual_rad_s": float(np.max(np.abs(g[:2]))),
            "max_abs_dynamic_residual_Nm": float(np.max(np.abs(g[2:]))),
            "rms_dynamic_residual_Nm": float(np.sqrt(np.mean(g[2:] ** 2))),
            "max_abs_input_mismatch_m_s2": float(np.max(np.abs(
                0.5 * (a_nodes[:-1] + a_nodes[1:]) - pb.inputs[:, 0]))),
            "opty_objective_at_motionid_optimum_rad2": float(hp["obj"](free) / DEG**2),
        }
    seg = pb.plant.segments
    out["body_weight_moment_Nm"] = float(seg.total_mass * 9.81 * seg.l_leg)
    return out


def cross_check(tp, prob, hp, p0, length: float, restarted: str = "motionid_from_opty_optimum"
                ) -> dict:
    """Both tools from the parameter guess ``p0``, then each restarted from the other's end
    point (``tp``: motionid's transcribed problem; ``prob``, ``hp``: opty's and its helpers)."""
    import numpy as np

    pb = tp.problem
    names = pb.controller.parameter_names

    def m_entry(sol):
        return {"objective_rad2": sol.objective, "iterations": sol.iterations,
                "status": sol.status, "seconds": sol.seconds, "parameters": dict(sol.parameters)}

    def o_solve(free0):
        t0 = time.perf_counter()
        free, info = prob.solve(free0)
        x, p = hp["unpack"](free)
        return x, {"objective_rad2": float(np.mean((x[:, :2] - pb.measured) ** 2)),
                   "iterations": hp["iterations"](), "ipopt_status": int(info["status"]),
                   "seconds": time.perf_counter() - t0, "parameters": p}

    sol_m = tp.solve(np.array(p0))
    x_o, o = o_solve(hp["pack"](np.clip(pb.initial_states, pb.state_lower, pb.state_upper),
                                dict(zip(names, p0, strict=True))))
    p_o = np.array([o["parameters"][n] for n in names])
    sol_m_from_o = tp.solve(p_o, states=x_o[None])
    _, o_from_m = o_solve(hp["pack"](sol_m.states[0], sol_m.parameters))
    return {"tool": "cross", "length_s": length,
            "motionid_from_P0": m_entry(sol_m), "opty_from_P0": o,
            restarted: m_entry(sol_m_from_o), "opty_from_motionid_optimum": o_from_m}


def worker_cross(length: float) -> dict:
    """Solve both from P0, then restart each tool from the other tool's optimum."""
    from motionid.core.solver import SolverOptions
    from motionid.standing.nlp import transcribe

    rec, w = load_window(length)
    pb = motionid_problem(rec, w)
    prob, hp = build_opty(pb, scaling="motionid")
    return cross_check(transcribe(pb, SolverOptions()), prob, hp, P0, length)


WORKERS = {"motionid": worker_motionid, "opty": lambda L: worker_opty(L, scaling="motionid"),
           "opty-si": lambda L: worker_opty(L, scaling="none"), "check": worker_check,
           "cross": worker_cross}
LABELS = {"motionid": "motionid", "opty": "opty", "opty-si": "opty-SI"}


def run_worker(tool: str, length: float, script: str | Path = __file__) -> dict:
    """Run ``script --worker TOOL LENGTH`` in a fresh process; its last stdout line is JSON."""
    cmd = [sys.executable, str(Path(script).resolve()), "--worker", tool, str(length)]
    proc = subprocess.run(cmd, capture_output=True, text=True, env=os.environ.copy())
    if proc.returncode != 0:
        raise RuntimeError(f"worker {tool} {length} failed:\n{proc.stderr[-4000:]}")
    return json.loads(proc.stdout.strip().splitlines()[-1])


# ---------------------------------------------------------------------------------------------
# driver
# ---------------------------------------------------------------------------------------------
def summarize(runs: list[dict]) -> dict:
    med = statistics.median
    tts = [r["build_s"] + r["solve_s"] for r in runs]
    return {
        "tool": runs[0]["tool"], "length_s": runs[0]["length_s"], "repeats": len(runs),
        "window_start_s": runs[0]["window_start_s"],
        "n_nodes": runs[0]["n_nodes"], "n_unknowns": runs[0]["n_unknowns"],
        "build_s": med([r["build_s"] for r in runs]),
        "solve_s": med([r["solve_s"] for r in runs]),
        "time_to_solution_s": med(tts),
        "build_s_range": [min(r["build_s"] for r in runs), max(r["build_s"] for r in runs)],
        "solve_s_range": [min(r["solve_s"] for r in runs), max(r["solve_s"] for r in runs)],
        "iterations": med([r["iterations"] for r in runs]),
        "objective_rad2": med([r["objective_rad2"] for r in runs]),
        "rms_deg": med([r["rms_deg"] for r in runs]),
        "peak_rss_mib": med([r["peak_rss_mib"] for r in runs]),
        "delta_rss_mib": med([r["peak_rss_mib"] - r["rss_after_imports_and_data_mib"]
                              for r in runs]),
        "import_s": med([r["import_s"] for r in runs]),
        "build_s_opty_problem_constructor": (
            med([r["build_s_opty_problem_constructor"] for r in runs])
            if "build_s_opty_problem_constructor" in runs[0] else None),
        "converged": all(r["success"] for r in runs),
        "status": sorted({r["status"] for r in runs}),
        "parameters": runs[-1]["parameters"],
    }


def print_table(summaries: list[dict], ratios: dict) -> None:
    head = (f"{'data [s]':>8} {'tool':>9} {'build [s]':>10} {'solve [s]':>10} {'iter':>6} "
            f"{'objective [rad^2]':>18} {'RMS [deg]':>10} {'peak RSS [MiB]':>15} "
            f"{'dRSS [MiB]':>11} {'opty/motionid':>14}")
    print(head)
    print("-" * len(head))
    for s in summaries:
        ratio = ratios.get((s["length_s"], s["tool"]))
        if ratio is None:
            rtxt = f"{'':>14}"
        else:
            rtxt = f"{ratio:14.1f}" if s["converged"] else f"{'>' + format(ratio, '.1f'):>14}"
        mark = "" if s["converged"] else "*"
        print(f"{s['length_s']:8g} {LABELS[s['tool']] + mark:>9} {s['build_s']:10.3f} "
              f"{s['solve_s']:10.3f} {s['iterations']:6g} {s['objective_rad2']:18.10e} "
              f"{s['rms_deg']:10.6f} {s['peak_rss_mib']:15.1f} {s['delta_rss_mib']:11.1f} {rtxt}")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--lengths", type=float, nargs="+", default=[10.0, 30.0, 100.0],
                    help="data lengths [s] solved by motionid and opty (default 10 30 100)")
    ap.add_argument("--motionid-only-lengths", type=float, nargs="*", default=[],
                    help="extra data lengths [s] solved by motionid only (e.g. 300)")
    ap.add_argument("--repeats", type=int, default=3,
                    help="motionid measurements per length (default 3)")
    ap.add_argument("--opty-repeats", type=int, default=1,
                    help="opty measurements per length, problem scaled as motionid's (default 1)")
    ap.add_argument("--opty-si-repeats", type=int, default=1,
                    help="opty measurements per length, problem in SI units (default 1; "
                         "0 skips this variant, which is slow)")
    ap.add_argument("--no-check", action="store_true",
                    help="skip evaluating opty's constraints at motionid's optimum")
    ap.add_argument("--cross-start", type=float, nargs="*", default=[], metavar="LENGTH",
                    help="data lengths [s] at which each tool is restarted from the other's "
                         "optimum (checks that a differing optimum is a genuine local one)")
    ap.add_argument("--output", type=Path, help="write all runs and medians as JSON")
    ap.add_argument("--worker", nargs=2, metavar=("TOOL", "LENGTH"), help=argparse.SUPPRESS)
    args = ap.parse_args(argv)

    if args.worker:
        return answer_as_worker(args.worker, WORKERS)

    started = time.time()
    code_before = git_state()
    order = {"motionid": 0, "opty": 1, "opty-si": 2}
    plan = [(L, "motionid", args.repeats) for L in args.lengths + args.motionid_only_lengths]
    plan += [(L, "opty", args.opty_repeats) for L in args.lengths if args.opty_repeats > 0]
    plan += [(L, "opty-si", args.opty_si_repeats) for L in args.lengths
             if args.opty_si_repeats > 0]
    plan.sort(key=lambda item: (item[0], order[item[1]]))
    runs, summaries, checks, ratios, cross = [], [], [], {}, []
    for L, tool, reps in plan:
        these = []
        for i in range(reps):
            r = run_worker(tool, L)
            print(f"# {LABELS[tool]:8s} {L:6g} s  run {i + 1}/{reps}: build {r['build_s']:.3f} s, "
                  f"solve {r['solve_s']:.3f} s, {r['iterations']} it, {r['status']}",
                  flush=True)
            these.append(r)
        runs += these
        summaries.append(summarize(these))
    by = {(s["length_s"], s["tool"]): s for s in summaries}
    for (L, tool), s in by.items():
        if tool != "motionid":
            ratios[(L, tool)] = s["time_to_solution_s"] / by[(L, "motionid")]["time_to_solution_s"]
    if not args.no_check:
        for L in args.lengths:
            checks.append(run_worker("check", L))
            print(f"# check    {L:6g} s  done", flush=True)
    for L in args.cross_start:
        cross.append(run_worker("cross", L))
        print(f"# cross    {L:6g} s  done", flush=True)

    print()
    print_table(summaries, ratios)
    print("\nbuild = construction (problem from the windowed data, symbolic derivation, code "
          "generation/compilation), fresh process; solve = IPOPT wall time.")
    print("opty/motionid = ratio of median time-to-solution (build + solve); '>' and '*': "
          "did not converge (a lower bound).")
    print("motionid: exact Hessian, scaled NLP.  opty: limited-memory Hessian (opty gives none), "
          "same scaled NLP.  opty-SI: limited-memory, unscaled SI units.")
    print("dRSS = peak RSS minus RSS after imports and data loading.\n")
    print("Identified parameters (last run):")
    for L in args.lengths + list(args.motionid_only_lengths):
        for tool in ("motionid", "opty", "opty-si"):
            s = by.get((L, tool))
            if s is None:
                continue
            p = s["parameters"]
            print(f"  {L:6g} s {LABELS[tool]:>8}: "
                  + ", ".join(f"{n}={p[n]:.6g}" for n in PARAMETER_NAMES))
        for tool in ("opty", "opty-si"):
            if (L, tool) not in by:
                continue
            pm, po = by[(L, "motionid")]["parameters"], by[(L, tool)]["parameters"]
            rel = max(abs(po[n] - pm[n]) / max(abs(pm[n]), 1e-12) for n in PARAMETER_NAMES[:4])
            dref = max(abs(po[n] - pm[n]) for n in PARAMETER_NAMES[4:])
            dobj = by[(L, tool)]["objective_rad2"] / by[(L, "motionid")]["objective_rad2"] - 1.0
            print(f"  {L:6g} s {LABELS[tool]:>8} vs motionid: max rel. gain difference {rel:.2e}, "
                  f"max ref difference {dref:.2e} rad, objective ratio - 1 = {dobj:.2e}")
    if checks:
        print("\nopty's discretized constraints evaluated at motionid's optimum "
              "(SI units; exact = node input solving (c_k + c_k+1)/2 = u_k, pad = u padded):")
        for c in checks:
            for mode in ("midpoint-exact", "pad"):
                m = c[mode]
                print(f"  {c['length_s']:6g} s {mode:>15}: max|kin| "
                      f"{m['max_abs_kinematic_residual_rad_s']:.1e} rad/s, max|dyn| "
                      f"{m['max_abs_dynamic_residual_Nm']:.1e} N m (rms "
                      f"{m['rms_dynamic_residual_Nm']:.1e}; body moment "
                      f"{c['body_weight_moment_Nm']:.0f} N m), input mismatch "
                      f"{m['max_abs_input_mismatch_m_s2']:.1e} m/s^2, objective "
                      f"{m['opty_objective_at_motionid_optimum_rad2']:.10e} rad^2")
    if cross:
        print("\nCross-starts (opty = scaled variant):")
        for c in cross:
            for key in ("motionid_from_P0", "opty_from_P0", "motionid_from_opty_optimum",
                        "opty_from_motionid_optimum"):
                e = c[key]
                p = e["parameters"]
                print(f"  {c['length_s']:6g} s {key:>27}: objective {e['objective_rad2']:.10e} "
                      f"rad^2, {e['iterations']:4d} it, "
                      + ", ".join(f"{n}={p[n]:.6g}" for n in PARAMETER_NAMES))
    code_after = git_state()
    if code_after != code_before:
        print("\nWARNING: motionid's code changed during the run (git HEAD or working tree); "
              "the measurements may mix versions.")
    if args.output:
        doc = {
            **run_header("benchmarks/standing_pd.py", started),
            "settings": {"P0": P0, "ipopt_motionid": ipopt_options(),
                         "ipopt_opty": {**ipopt_options(),
                                        "hessian_approximation": "limited-memory"},
                         "threads": 1},
            "code": {"before": code_before, "after": code_after,
                     "unchanged": code_before == code_after},
            "summaries": summaries,
            "ratios_time_to_solution_over_motionid": [
                {"length_s": L, "tool": t, "ratio": r} for (L, t), r in ratios.items()],
            "checks": checks, "cross_starts": cross, "runs": runs,
        }
        args.output.parent.mkdir(parents=True, exist_ok=True)
        args.output.write_text(json.dumps(doc, indent=2))
        print(f"\nwrote {args.output}")
    return 0


def answer_as_worker(worker: list[str], workers: dict) -> int:
    """In a worker process (``--worker TOOL LENGTH``): run that tool's measurement and print
    it as one JSON line for the driver."""
    tool, length = worker
    print(json.dumps(workers[tool](float(length))))
    return 0


def run_header(script: str, started: float, **machine) -> dict:
    """The common head of a result file: script, command, start [unix s] and elapsed time
    [s], the machine (and ``machine`` extras) and the casadi and opty versions."""
    import casadi
    import opty

    return {"benchmark": script, "command": " ".join(["python", *sys.argv]),
            "started_unix": started, "elapsed_s": time.time() - started,
            "machine": {"platform": platform.platform(), "python": platform.python_version(),
                        "cpu": _cpu_model(), "cpus": os.cpu_count(), **machine},
            "versions": {"casadi": casadi.__version__, "opty": opty.__version__}}


def _cpu_model() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor()


if __name__ == "__main__":
    sys.exit(main())
