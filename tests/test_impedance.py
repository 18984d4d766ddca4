"""The joint-impedance family: the law, the gait-cycle placement of nodes, bad input, and the
NLP's exact derivatives against finite differences in its 1-, 2- and 4-phase forms."""

from dataclasses import replace

import casadi as ca
import numpy as np
import pytest
from finite_differences import fd_columns

from motionid.bundled import bundled_walk
from motionid.controllers.impedance import TABLE_IX, ImpedanceController
from motionid.errors import MotionIdError
from motionid.walking.gait_cycle import ReferenceCycle, cycle_nodes, event_window
from motionid.walking.impedance_nlp import transcribe_impedance
from motionid.walking.impedance_problem import check_weights, impedance_problem


@pytest.fixture(scope="module")
def walk():
    return bundled_walk()[0]


def test_parameters_are_named_by_joint_and_phase_with_table_ix_bounds():
    law = ImpedanceController(phases=4, knots=10)
    assert law.gain_names[:4] == ("kp_knee_1", "kd_knee_1", "kp_knee_2", "kd_knee_2")
    assert law.baseline_names[0] == "tb_knee_0" and law.baseline_names[-1] == "tb_ankle_10"
    assert law.n_p == 16 + 22
    lo, hi = law.default_bounds()
    assert np.all(lo[:16] == 0)
    assert hi[law.gain_index("ankle", 1, "kp")] == TABLE_IX["ankle"][1][0] == 1500.0
    assert hi[law.gain_index("knee", 3, "kd")] == 6.0
    two = ImpedanceController(phases=2, knots=10)
    lo2, hi2 = two.default_bounds()
    assert hi2[two.gain_index("ankle", 0, "kp")] == 1500.0  # stance: max of phases 1, 2
    assert hi2[two.gain_index("ankle", 1, "kd")] == 5.1  # swing: max of phases 3, 4
    p = law.random_parameters(np.random.default_rng(0), lo, hi)
    assert np.all(p[16:] == 0) and np.all((p[:16] >= lo[:16]) & (p[:16] <= hi[:16]))


@pytest.mark.parametrize("kwargs, match", [
    ({"phases": 3}, "phases must be 1, 2 or 4, got 3"),
    ({"joints": ("hip",)}, r"joints must be distinct names from \('knee', 'ankle'\), got \['hip'\]"),
    ({"knots": 2}, "knots must be an integer 4 to 200, got 2"),
    ({"leg": "middle"}, "leg must be 'left' or 'right', got 'middle'"),
    ({"stance_split": 1.0}, "stance_split must be a fraction 0.05 to 0.95, got 1.0"),
])
def test_a_bad_law_setting_is_refused_by_name(kwargs, match):
    with pytest.raises(MotionIdError, match=match):
        ImpedanceController(**kwargs)


def test_a_node_a_rounding_error_before_an_event_is_in_the_phase_the_event_begins():
    """Node times built as ``t0 + k h`` fall 1e-15 s short of events read from a file (12.22
    against 12.219999999999999 in a 10 s generation): the phase must not depend on it, or the
    generated walk and its identification place that node in different phases."""
    hs, to = np.array([0.5, 1.5, 2.5]), np.array([0.2, 1.1, 2.1, 2.9])
    exact = cycle_nodes(np.array([1.1, 2.1]), hs, to).phase4
    short = cycle_nodes(np.array([1.1, 2.1]) - 1e-15, hs, to).phase4
    assert list(exact) == list(short) == [2, 2]  # early swing from the toe off


def test_nodes_are_placed_in_their_cycle_and_phase():
    t = np.arange(0.0, 3.0, 0.02)
    hs, to = np.array([0.5, 1.5, 2.5]), np.array([0.2, 1.1, 2.1, 2.9])
    cyc = cycle_nodes(t[(t >= 0.2) & (t < 2.9)], hs, to)
    tt = t[(t >= 0.2) & (t < 2.9)]
    assert event_window(hs, to) == pytest.approx((0.2, 2.9), abs=1e-5)
    # complete cycle 0.5-1.5 s: toe off at 1.1 s; splits at 0.8 s (stance) and 1.3 s (swing)
    for time, frac, phase in ((0.6, 0.1, 0), (0.9, 0.4, 1), (1.2, 0.7, 2), (1.4, 0.9, 3),
                              (0.3, 0.8, 2), (0.46, 0.96, 3), (2.6, 0.1, 0), (2.8, 0.3, 1)):
        k = int(np.argmin(abs(tt - time)))
        assert cyc.fraction[k] == pytest.approx(frac, abs=1e-9)
        assert cyc.phase4[k] == phase, time
    assert set(cyc.phase(2)) == {0, 1} and set(cyc.phase(1)) == {0}
    # a window that ends at the last heel strike, with no toe off after it
    end = cycle_nodes(np.array([1.5, 2.0, 2.5]), hs, to[:3])
    np.testing.assert_allclose(end.fraction, [0.0, 0.5, 1.0])
    assert end.phase4.tolist() == [0, 1, 3]


def test_events_that_cannot_place_the_nodes_are_refused_by_name():
    t = np.arange(0.0, 3.0, 0.02)
    with pytest.raises(MotionIdError, match="the left leg has 1 heel strike"):
        cycle_nodes(t, np.array([0.5]), np.array([0.2]))
    with pytest.raises(MotionIdError, match=r"nodes 0.000-2.980 s reach outside"):
        cycle_nodes(t, np.array([0.5, 1.5, 2.5]), np.array([0.2, 1.1, 2.1, 2.9]))
    with pytest.raises(MotionIdError, match=r"cycle 0.500-1.500 s has 0 toe offs"):
        cycle_nodes(t[(t >= 0.5) & (t <= 2.5)], np.array([0.5, 1.5, 2.5]), np.array([2.1]))


def test_a_reference_cycle_rate_is_the_derivative_of_its_angle_time_scaled():
    c = np.linspace(0, 1, 101)
    ref = ReferenceCycle.fit(c, {"knee": -0.6 * np.sin(np.pi * c) ** 2 + 0.1 * np.cos(6 * np.pi * c)})
    x = np.linspace(0.01, 0.99, 30)
    h = 1e-6
    fd = (ref.angle("knee", x + h) - ref.angle("knee", x - h)) / (2 * h) / 1.3
    np.testing.assert_allclose(ref.rate("knee", x, 1.3), fd, rtol=1e-6, atol=1e-8)
    back = ReferenceCycle.from_dict(ref.to_dict())
    np.testing.assert_array_equal(back.angle("knee", x), ref.angle("knee", x))


@pytest.mark.parametrize("weights, match", [
    ({"tracking": -1.0}, "impedance weight tracking must be a non-negative number, got -1.0"),
    ({"smooth": 1.0}, "impedance weight 'smooth' is unknown"),
    ({"torque": float("nan")}, "impedance weight torque must be a non-negative number"),
    ({"tracking": 0.0}, "impedance weight tracking must be positive"),
])
def test_a_bad_weight_is_refused_by_name(weights, match):
    with pytest.raises(MotionIdError, match=match):
        check_weights(weights)


def test_a_phase_without_nodes_and_a_window_without_a_cycle_are_refused(walk):
    pb = impedance_problem(walk, controller=ImpedanceController(knots=10), window=(0.3, 3.0))
    cyc = replace(pb.cycles, phase4=np.where(pb.cycles.phase4 == 2, 3, pb.cycles.phase4))
    with pytest.raises(MotionIdError, match=r"impedance phase\(s\) \[3\] of the left leg have no node"):
        replace(pb, cycles=cyc)
    with pytest.raises(MotionIdError, match=r"window 1.00-1.50 s holds [01] heel strike"):
        impedance_problem(walk, window=(1.0, 1.5))


@pytest.fixture(scope="module", params=[1, 2, 4], ids=["1-phase", "2-phase", "4-phase"])
def nlp(request, walk):
    """The assembled derivatives of a short problem at a random point near the data's
    states (pelvis target, effort and accelerations on, so that every objective term has
    weight)."""
    law = ImpedanceController(phases=request.param, knots=12)
    pb = impedance_problem(walk, controller=law, window=(0.6, 2.4))
    pb = replace(pb, pelvis_target=np.zeros((pb.n_nodes, 2)) + [0.0, 0.9], pelvis_weight=3.0,
                 weights={**pb.weights, "effort": 1e-3, "acceleration": 1e-6})
    tw = transcribe_impedance(pb)
    rng = np.random.default_rng(3)
    lo, hi = tw.z_lower, tw.z_upper
    z = np.asarray(tw.layout.pack(tw.with_start(tw.data_nodes()).start[None],
                                  0.5 * (pb.lower + pb.upper)))
    free = lo < hi
    span = np.where(np.isfinite(hi - lo), hi - lo, 1.0).clip(0, 1)
    z = np.where(free, z + 0.01 * rng.standard_normal(z.size) * span, z)
    n_nodes = tw.layout.n_states_total
    cols = np.r_[rng.choice(n_nodes, 60, replace=False), np.arange(n_nodes, z.size)]
    lam = rng.standard_normal(tw.n_constraints)
    return tw.functions, z, cols, lam


def test_gradient_matches_finite_differences(nlp):
    fns, z, cols, _ = nlp
    grad = np.asarray(fns["gradient"](z)).ravel()[cols]
    fd = fd_columns(lambda v: fns["objective"](v), z, cols).ravel()
    np.testing.assert_allclose(grad, fd, rtol=1e-5, atol=1e-6 * max(1.0, np.abs(grad).max()))


def test_constraint_jacobian_matches_finite_differences(nlp):
    fns, z, cols, _ = nlp
    jac = np.asarray(ca.densify(fns["jacobian"](z)))[:, cols]
    fd = fd_columns(lambda v: fns["constraints"](v), z, cols)
    np.testing.assert_allclose(jac, fd, rtol=1e-5, atol=1e-6 * np.abs(jac).max())


def test_lagrangian_hessian_matches_finite_differences_of_its_gradient(nlp):
    """The assembled upper triangle, mirrored, against differences of the exact gradient of
    ``0.7 f + lam' g`` (itself checked above)."""
    fns, z, cols, lam = nlp
    zs = ca.MX.sym("z", z.size)
    lagrangian_gradient = ca.Function("lag_grad", [zs], [
        0.7 * fns["gradient"](zs) + ca.mtimes(fns["jacobian"](zs).T, ca.DM(lam))])
    upper = np.asarray(ca.densify(fns["hessian"](z, 0.7, lam)))
    assert np.all(np.tril(upper, -1) == 0)
    hess = upper + np.triu(upper, 1).T
    fd = fd_columns(lagrangian_gradient, z, cols)
    np.testing.assert_allclose(hess[:, cols], fd, rtol=1e-4, atol=1e-5 * np.abs(hess).max())


@pytest.mark.slow
def test_condition_one_recovers_the_generated_stance_stiffness_and_baseline():
    """Six seconds (five cycles) at 1.2 m/s, one generation start and one identification start
    (the fitted one), tracking alone: the stance-phase stiffnesses within 10 % and the baseline
    torques within 5 % RMS of the truth (the issue's condition-1 targets; BENCHMARKS.md,
    "Condition 1": two cycles do not determine the gains). A stiffness whose truth is under 5 %
    of its bound (the generation left it near zero) is judged by its absolute error, within
    10 % of that bound."""
    from motionid.controllers.impedance import TABLE_IX
    from motionid.walking.impedance_validation import run_impedance_validation

    out = run_impedance_validation(speed=1.2, duration=6.0, seed=0, starts=1,
                                   generation_starts=1, conditions=(1,), workers=1)
    c1 = out["conditions"]["1"]
    assert c1["converged"] == 1
    for joint in ("knee", "ankle"):
        for phase in (1, 2):
            name, bound = f"kp_{joint}_{phase}", TABLE_IX[joint][phase - 1][0]
            if out["true"][name] < 0.05 * bound:
                assert c1["abs_error"][name] < 0.1 * bound, (name, c1)
            else:
                assert c1["rel_error"][name] < 10.0, (name, c1)
    assert c1["baseline_rms_error_percent"] < 5.0


@pytest.mark.parametrize("phases", [1, 4])
def test_the_law_fit_recovers_a_law_from_the_torques_it_made(walk, phases):
    """Torques made by a known law on the data's states: the bounded least-squares fit of the
    first start gives back its gains and baseline (with the default ridge the baseline's
    smoothing pulls the gains a little where a phase's deviations vary slowly; without it the
    fit is exact)."""
    from motionid.walking.impedance_problem import TORQUE_INDEX
    from motionid.walking.impedance_start import _joint_indices, law_columns, law_fit
    from motionid.walking.problem import NX

    law = ImpedanceController(phases=phases, knots=12)
    pb = impedance_problem(walk, controller=law, window=(0.6, 6.0))
    nodes = transcribe_impedance(pb).data_nodes()
    rng = np.random.default_rng(7)
    true = np.zeros(law.n_p)
    true[:law.n_gains] = rng.uniform(0.1, 0.6, law.n_gains) * pb.upper[:law.n_gains]
    for i, j in enumerate(law.joints):
        true[law.baseline_slice(j)] = 20.0 * np.sin(np.linspace(0, 2 * np.pi, 13) + i)
        a, _ = law_columns(pb, nodes, j)
        nodes[1:, NX + TORQUE_INDEX[("left", j)]] = a @ true[_joint_indices(pb, j)]
    exact, rms = law_fit(pb, nodes, ridge=0.0)
    np.testing.assert_allclose(exact, true, rtol=1e-6, atol=1e-6)
    assert max(rms.values()) < 1e-6
    fitted, rms = law_fit(pb, nodes)
    np.testing.assert_allclose(fitted[:law.n_gains], true[:law.n_gains], rtol=0.05, atol=0.2)
    np.testing.assert_allclose(fitted[law.n_gains:], true[law.n_gains:], atol=1.0)
    assert max(rms.values()) < 1.0


def test_an_impedance_result_has_standard_errors_for_its_free_parameters(walk):
    """The family's hook into the engine's Laplace approximation: every parameter named,
    those held at a bound without a standard error, the free ones finite and positive when
    the fit leaves residuals."""
    from types import SimpleNamespace

    from motionid.walking.problem import NX

    law = ImpedanceController(joints=("ankle",), phases=1, knots=10)
    pb = impedance_problem(walk, controller=law, window=(0.6, 2.4))
    tw = transcribe_impedance(pb).with_start(transcribe_impedance(pb).data_nodes())
    nodes = tw.start.copy()
    nodes[:, 2:9] += 0.01 * np.random.default_rng(0).standard_normal((pb.n_nodes, 7))
    p = np.clip(tw.law_start, pb.lower + 1.0, pb.upper)  # gains off their bounds
    sol = SimpleNamespace(states=nodes[None, :, :NX], extras={"open_loop_torques": nodes[:, NX:]},
                          parameters=dict(zip(law.parameter_names, p, strict=True)))
    rec = tw.uncertainty(sol).record()
    se = rec["standard_errors"]
    assert list(se) == list(law.parameter_names)
    free = [v for v in se.values() if v is not None]
    assert len(free) >= law.n_p - 2 and all(np.isfinite(free)) and min(free) > 0
    assert rec["uncertainty"]["degrees_of_freedom"] > 0


def test_a_failed_impedance_initialization_stage_is_said(walk):
    from motionid.core.solver import SolverOptions
    from motionid.errors import MotionIdWarning

    pb = impedance_problem(walk, controller=ImpedanceController(phases=1, knots=12),
                           window=(0.6, 2.4))
    tw = transcribe_impedance(pb, SolverOptions(max_iter=1))  # 4 for the initialization
    with pytest.warns(MotionIdWarning, match="initialization ended Maximum_Iterations_Exceeded "
                      r"\(4 iterations.*the data's states"):
        ready = tw.prepare()
    assert not ready.open_loop.success


def test_the_starts_begin_at_the_datas_angles_with_the_initializations_pelvis_and_torques(walk):
    """After the initialization the starts' tracked angles are the data's and their rates the
    backward differences the collocation imposes; the pelvis, the torques and node 0's rates
    stay the initialization's."""
    from motionid.plants.gait import NQ
    from motionid.walking.problem import NX

    pb = impedance_problem(walk, controller=ImpedanceController(phases=1, knots=10),
                           window=(0.6, 2.4))
    tw = transcribe_impedance(pb)
    init = tw.data_nodes()
    init[:, 2:NQ] += 0.01
    init[:, NX:] = 3.0
    ready = tw.with_start(init)
    out = ready.with_data_angles().start
    np.testing.assert_array_equal(out[:, 2:NQ], pb.measured)
    np.testing.assert_allclose(out[1:, NQ + 2:NX], np.diff(pb.measured, axis=0) / pb.h)
    np.testing.assert_array_equal(out[:, :2], ready.start[:, :2])
    np.testing.assert_array_equal(out[:, NQ:NQ + 2], ready.start[:, NQ:NQ + 2])
    np.testing.assert_array_equal(out[:, NX:], ready.start[:, NX:])
    np.testing.assert_array_equal(out[0, NQ:NX], ready.start[0, NQ:NX])
