"""Walking identification parts: Winter reference, swing schedule, recording, NLP pieces."""

from __future__ import annotations

import casadi as ca
import numpy as np
import pytest

from motionid.controllers.footplacement import inverse_kinematics, pelvis_relative_state
from motionid.core.solver import SolverOptions
from motionid.errors import MotionIdError
from motionid.io.walking_csv import read_walking_csv
from motionid.plants.gait import GaitPlant
from motionid.walking import reference
from motionid.walking.footplacement_blocks import interval_functions
from motionid.walking.problem import NTAU, NW, NX, WalkingProblem
from motionid.walking.reference import foot_placement_controller
from motionid.walking.schedule import Swing, schedule_nodes, swings_from_stance
from motionid.walking.synthetic import belt_perturbation
from motionid.walking.transcription import transcribe_walking
from motionid.walking_recording import ANGLE_NAMES, WalkingRecording


@pytest.fixture(scope="module")
def plant():
    return GaitPlant()


def test_winter_reference_reproduces_table():
    tab = reference.winter_gait_cycle()
    a = reference.leg_angles(tab["percent"] / 100.0)
    # Fourier series of 8 harmonics: within 0.3 deg (hip), 1.2 deg (knee), 0.8 deg (ankle)
    assert np.max(np.abs(np.degrees(a[:, 0]) - tab["hip"])) < 0.3
    assert np.max(np.abs(np.degrees(a[:, 1]) + tab["knee"])) < 1.2  # knee sign reversed
    assert np.max(np.abs(np.degrees(a[:, 2]) - tab["ankle"])) < 0.8
    assert reference.cycle_duration(1.325) == pytest.approx(1.1396)
    assert reference.cycle_duration(1.2) == pytest.approx(1.1396 * np.sqrt(1.325 / 1.2))
    t = np.array([0.0, 0.5]) * reference.cycle_duration(1.2)
    ang = reference.reference_angles(t, 1.2)
    np.testing.assert_allclose(ang[0, 4:7], ang[1, 1:4], atol=1e-12)  # left lags half a cycle
    with pytest.raises(MotionIdError, match="walking speed"):
        reference.cycle_duration(5.0)


def test_swing_paths_from_reference(plant):
    px, py, y_target = reference.swing_paths(plant)
    assert (px.order, py.order) == (3, 5)
    assert sum(px.coefficients) == pytest.approx(1.0) and sum(py.coefficients) == pytest.approx(1.0)
    assert abs(y_target) < 0.03  # both ankles near the ground at touch-down [m]


def test_swings_and_schedule_known_answer():
    t = np.round(np.arange(0, 2.0001, 0.02), 10)
    st = {"right": ((t < 0.5) | (t >= 1.0)).astype(int), "left": np.ones(t.size, int)}
    sw = swings_from_stance(t, st)
    assert sw == [Swing("right", 0.5, 1.0)]
    sch = schedule_nodes(t, sw)
    k = np.flatnonzero(sch.kind == 1)
    assert k[0] == 25 and k[-1] == 49
    assert sch.swing_time[k[-1]] == pytest.approx(0.48)
    assert sch.swing_duration[k[0]] == pytest.approx(0.5)
    assert np.all(sch.tied_leg[:25] == 0)
    with pytest.raises(MotionIdError, match="no complete swing"):
        schedule_nodes(t[:40], swings_from_stance(t[:40], {k: v[:40] for k, v in st.items()}))


def _recording(n=60, **drop):
    t = np.arange(n) * 0.02
    ang = {a: 0.1 * np.sin(t + i) for i, a in enumerate(ANGLE_NAMES)}
    st = reference.stance_timeline(t, 1.2)
    return t, ang, st


def test_recording_round_trip_and_bad_input(tmp_path):
    t, ang, st = _recording()
    rec = WalkingRecording(t, ang, -1.2 * np.ones(t.size), st)
    back = read_walking_csv(rec.write_csv(tmp_path / "w.csv"))
    np.testing.assert_allclose(back.angle_matrix(), rec.angle_matrix(), atol=1e-8)
    np.testing.assert_array_equal(back.stance["left"], st["left"])
    with pytest.raises(MotionIdError, match="no belt speed"):
        WalkingRecording(t, ang, None, st)
    with pytest.raises(MotionIdError, match="no gait events"):
        WalkingRecording(t, ang, -1.2 * np.ones(t.size), None)
    # gait events from vertical forces instead of stance columns
    grf = {k: 700.0 * v for k, v in st.items()}
    rec2 = WalkingRecording(t, ang, -1.2 * np.ones(t.size), None, grf)
    assert np.mean(rec2.stance["right"] == st["right"]) > 0.95
    p = tmp_path / "nobelt.csv"
    p.write_text("time," + ",".join(ANGLE_NAMES) + ",right_stance,left_stance\n"
                 + "\n".join(",".join(["0.0"] * 10).replace("0.0", str(i * 0.02), 1) for i in range(5)))
    with pytest.raises(MotionIdError, match="no belt speed"):
        read_walking_csv(p)


def test_belt_perturbation_range():
    t = np.arange(0, 10, 0.02)
    v = belt_perturbation(t, 1.2, seed=3, amplitude=0.15)
    assert np.all(v[t < 1.0] == -1.2)
    assert np.all((-v >= 1.2 * 0.85 - 1e-12) & (-v <= 1.2 * 1.15 + 1e-12))
    assert np.std(v) > 0.02


def test_swing_constraints_vanish_at_closed_form_ik_and_pd_matches(plant):
    """The IK rows are zero when the references are the closed-form IK of the swing target;
    the PD torques equal Kp e + Kd e' by hand."""
    ctrl, y_target = foot_placement_controller(plant)
    t = np.arange(0, 1.0001, 0.02)
    st = {"right": ((t < 0.3) | (t >= 0.8)).astype(int), "left": np.ones(t.size, int)}
    sch = schedule_nodes(t, swings_from_stance(t, st))
    p_true = np.array([0.9, 1.1, 800, 60, 500, 30.0])
    pb = WalkingProblem(plant, ctrl, y_target, sch, -1.2 * np.ones(t.size), np.zeros((t.size, 7)),
                        p_true, p_true)
    f = interval_functions(pb)["swing_right"]
    rng = np.random.default_rng(0)
    q = np.r_[0.0, 0.92, 0.02, 0.1, -0.5, 0.05, -0.1, -0.1, 0.0]
    v = rng.normal(0, 0.3, 9)
    w0 = np.r_[q - 0.01, v, np.zeros(NTAU), 0, 0]
    w_prev = np.r_[q - 0.002, v, np.zeros(NTAU), 0.2, -0.6]
    tau_t, dur = 0.2, 0.5
    # the swing target by hand
    qs = ca.SX.sym("x", 18)
    rel = ca.Function("r", [qs], list(pelvis_relative_state(plant, qs, "left")))
    xp, yp, vxp, _ = (float(z) for z in rel(np.r_[q, v]))
    m0 = np.asarray(plant.landmarks(ca.DM(w0[:9])))
    start = m0[:, 2] - m0[:, 4]
    tx, ty = ctrl.swing_target(tau_t, dur, (start[0], start[1]), xp, vxp, 0.9, 1.1, y_target)
    phi, knee = inverse_kinematics(tx - xp, ty - yp, ctrl.thigh, ctrl.shank)
    w = np.r_[q, v, np.zeros(NTAU), phi, knee]
    x_prev = q - 0.004 * v
    g = np.asarray(f(np.r_[x_prev, v - 0.01], w, w_prev, w0, p_true / ctrl.scale(), -1.2, tau_t,
                     dur)).ravel()
    assert g.size == 20
    np.testing.assert_allclose(g[18:], 0.0, atol=1e-10)
    th, tk = np.asarray(interval_functions(pb)["pd_right"](w, w_prev, p_true / ctrl.scale())).ravel()
    h = pb.h
    hip_ref, hip_ref_prev = phi - q[2], w_prev[NX + NTAU] - w_prev[2]
    assert th == pytest.approx(800 * (hip_ref - q[3]) + 60 * ((hip_ref - hip_ref_prev) / h - v[3]), rel=1e-10)
    assert tk == pytest.approx(500 * (knee - q[4]) + 30 * ((knee - w_prev[NW - 1]) / h - v[4]), rel=1e-10)


def test_ik_references_satisfy_the_swing_ik_rows(plant):
    """``TranscribedWalking.ik_references`` puts the references on the closed-form IK of the
    swing target at every swing node (the start of the open-loop initialization)."""
    from motionid.walking.footplacement_blocks import IK_SCALE
    from motionid.walking.initial import initial_states

    ctrl, y_target = foot_placement_controller(plant)
    t = np.arange(0, 1.0001, 0.02)
    st = {"right": ((t < 0.3) | (t >= 0.7)).astype(int), "left": np.ones(t.size, int)}
    sch = schedule_nodes(t, swings_from_stance(t, st))
    ang = reference.reference_angles(t, 1.2)
    p = np.array([0.9, 1.1, 800, 60, 500, 30.0])
    pb = WalkingProblem(plant, ctrl, y_target, sch, -1.2 * np.ones(t.size), ang, p, p)
    tw = transcribe_walking(pb)
    x = initial_states(plant, t, ang)
    refs = tw.ik_references(x, p)
    f = interval_functions(pb)["target_right"]
    ks = np.flatnonzero(sch.kind == 1)
    assert ks.size > 5
    from motionid.controllers.footplacement import ik_residual
    w = tw.nodes(x, None, refs)
    for k in ks:
        ax, ay = np.asarray(f(w[k], w[sch.swing_start[k]], p / ctrl.scale(), sch.swing_time[k],
                              sch.swing_duration[k])).ravel()
        if np.hypot(ax, ay) < 0.99 * (ctrl.thigh + ctrl.shank):
            np.testing.assert_allclose(ik_residual(refs[k, 0], refs[k, 1], ax, ay, ctrl.thigh, ctrl.shank)
                                       * IK_SCALE, 0.0, atol=1e-10)
    np.testing.assert_allclose(refs[sch.kind == 0], tw.tied_references(x)[sch.kind == 0])



def _open_loop_walk(plant, seconds: float, options: SolverOptions | None = None):
    """Open-loop tracking NLP of ``seconds`` of Winter's gait at 1.2 m/s, its parameters and
    its start (per-node unknowns)."""
    from dataclasses import replace

    from motionid.walking.initial import initial_states

    ctrl, y_target = foot_placement_controller(plant)
    t = np.arange(0, seconds + 1e-4, 0.02)
    st = {"right": ((t < 0.3) | (t >= 0.7)).astype(int), "left": np.ones(t.size, int)}
    sch = schedule_nodes(t, swings_from_stance(t, st))
    ang = reference.reference_angles(t, 1.2)
    p = np.array([0.9, 1.1, 800, 60, 500, 30.0])
    pb = WalkingProblem(plant, ctrl, y_target, replace(sch, kind=np.zeros_like(sch.kind)),
                        -1.2 * np.ones(t.size), ang, p, p, effort=1e-3)
    tw = transcribe_walking(pb, options, fixed_parameters=True)
    return tw, p, tw.nodes(initial_states(plant, t, ang))


def _ipopt_rows(text: str) -> list[list[str]]:
    return [line.split() for line in text.splitlines()
            if line[:4].strip().isdigit() and len(line.split()) >= 10]


def test_probe_unknown_regularizes_every_walking_iteration(plant, tmp_path):
    """With the probe (``skip_unperturbed``) the walking NLP has one more unknown, IPOPT finds
    the Hessian structurally degenerate and regularizes every later iteration (lg(rg) never
    "-"), where without it some iterations go unregularized; the returned iterate has the NLP's
    own size."""
    runs = {}
    for probe in (False, True):
        log = tmp_path / f"ipopt_{probe}.log"
        # MUMPS's own scaling (77), as IPOPT's defaults: with motionid's 0 this 1 s open-loop
        # problem reaches restoration by iteration 24
        options = SolverOptions(max_iter=25, skip_unperturbed=probe, mumps_scaling=77,
                                extra={"output_file": str(log), "file_print_level": 5})
        tw, p, nodes = _open_loop_walk(plant, 1.0, options)
        assert tw.solver.size1_in("x0") == tw.n_unknowns + int(probe)
        sol = tw.solve(p, states=nodes)
        assert sol.iterations == 25 and np.all(np.isfinite(sol.states))
        assert sol.states.shape == (1, tw.problem.n_nodes, NX)
        assert sol.extras["torques"].shape == (tw.problem.n_nodes, NTAU)
        runs[probe] = [r[6] != "-" for r in _ipopt_rows(log.read_text())[4:]]
    assert all(runs[True]), runs[True]
    assert not all(runs[False]), runs[False]


def test_an_ipopt_option_the_walking_solve_refuses_is_raised_by_name(plant):
    with pytest.raises(MotionIdError, match="No such IPOPT option: bogus_opt"):
        _open_loop_walk(plant, 1.0, SolverOptions(extra={"bogus_opt": 1}))


def test_identification_starts_are_mumps_scaled_and_the_solves_with_gains_held_are_not(plant):
    """The law's MUMPS scaling (8) for the identification's NLP; none for the NLPs with the
    parameters held (open-loop initialization, synthetic generation); a set scaling wins."""
    held, _, _ = _open_loop_walk(plant, 1.0)
    assert held.ipopt_options["mumps_scaling"] == 0
    assert transcribe_walking(held.problem).ipopt_options["mumps_scaling"] == 8
    unscaled = transcribe_walking(held.problem, SolverOptions(mumps_scaling=0))
    assert unscaled.ipopt_options["mumps_scaling"] == 0
    assert held.ipopt_options["mumps_pivot_order"] == 6  # QAMD; the impedance law's is 7
