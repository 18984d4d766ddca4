"""IPOPT settings: validation, the warm-start preset, and starts from a nested optimum."""

import numpy as np
import pytest

from motionid.bundled import bundled_recording
from motionid.controllers import FPD, NN
from motionid.core.solver import MULTI_EPISODE, QAMD, WARM_START, SolverOptions
from motionid.errors import MotionIdError
from motionid.plants import SegmentParameters, StandingPlant
from motionid.standing.nlp import transcribe
from motionid.standing.problem import IdentificationProblem


def test_warm_start_sets_barrier_and_bound_push_and_extra_still_wins():
    cold = SolverOptions().ipopt()
    assert not set(WARM_START) & set(cold)
    warm = SolverOptions(warm_start=True).ipopt()
    assert {k: warm[k] for k in WARM_START} == WARM_START
    assert SolverOptions(warm_start=True, extra={"mu_init": 1e-3}).ipopt()["mu_init"] == 1e-3
    assert SolverOptions.from_mapping({"warm_start": True}).warm_start is True


def test_mumps_is_unscaled_for_one_episode_and_scaled_with_small_pivots_for_several():
    assert SolverOptions().ipopt()["mumps_scaling"] == 0
    several = SolverOptions().ipopt(episodes=3)
    assert {k: several[k] for k in MULTI_EPISODE} == MULTI_EPISODE
    assert "mumps_pivtol" not in SolverOptions().ipopt()
    assert SolverOptions(mumps_scaling=0).ipopt(episodes=3)["mumps_scaling"] == 0
    assert SolverOptions(mumps_scaling=77).ipopt()["mumps_scaling"] == 77
    assert SolverOptions.from_mapping({"mumps_scaling": 8}).mumps_scaling == 8


def test_mumps_scaling_of_one_episode_follows_the_law_unless_set(small, monkeypatch):
    from motionid.controllers import FPD, LSCTD, PD
    from motionid.core.hints import hints_for

    assert hints_for(PD()).mumps_scaling == 0 and hints_for(PD()).random_start_mumps_scaling is None
    lsctd = hints_for(LSCTD())
    assert lsctd.mumps_scaling == 0 and lsctd.random_start_mumps_scaling == 8
    assert hints_for(FPD()).random_start_mumps_scaling == 8 and hints_for(FPD()).mumps_scaling == 0
    assert SolverOptions().ipopt(1, 8)["mumps_scaling"] == 8
    assert SolverOptions().ipopt(3, 8)["mumps_scaling"] == MULTI_EPISODE["mumps_scaling"]
    assert SolverOptions(mumps_scaling=0).ipopt(1, 8)["mumps_scaling"] == 0
    seen = []
    original = SolverOptions.ipopt
    monkeypatch.setattr(SolverOptions, "ipopt",
                        lambda self, *a: seen.append(a) or original(self, *a))
    pb, _ = small
    assert transcribe(pb).random_solver is None
    assert seen == [(pb.episodes, 0, None, QAMD)]


def test_networks_with_several_episodes_take_their_own_mumps_scaling():
    """Stochastic networks get scaling 8 instead of MULTI_EPISODE's 77 (measured on the 10-episode
    NN); other laws keep 77; a scaling that is set still wins."""
    from motionid.controllers import NN, PD

    rec = bundled_recording().window(160.0, 162.0).filtered(6.0)
    plant = StandingPlant(SegmentParameters(**rec.meta["segments"]))
    for law, expected in ((NN(), 8), (PD(), MULTI_EPISODE["mumps_scaling"])):
        pb = IdentificationProblem.from_recording(rec, plant, law, episodes=2)
        tp = transcribe(pb)
        assert tp.ipopt_options["mumps_scaling"] == expected
        assert tp.ipopt_options["mumps_pivtol"] == MULTI_EPISODE["mumps_pivtol"]
        assert (tp.random_ipopt_options or {}).get("mumps_scaling", expected) == expected
    pb = IdentificationProblem.from_recording(rec, plant, NN(), episodes=2)
    assert transcribe(pb, SolverOptions(mumps_scaling=0)).ipopt_options["mumps_scaling"] == 0
    one = transcribe(IdentificationProblem.from_recording(rec, plant, NN()))
    assert one.ipopt_options["mumps_scaling"] == 0  # one episode: the law's own setting


def test_lsctd_random_starts_get_their_own_scaled_solver_and_given_guesses_the_plain_one():
    from motionid.controllers import LSCTD

    rec = bundled_recording().window(160.0, 163.0).filtered(6.0)
    plant = StandingPlant(SegmentParameters(**rec.meta["segments"]))
    pb = IdentificationProblem.from_recording(rec, plant, LSCTD(), nodes_per_second=50)
    tp = transcribe(pb)
    assert tp.random_solver is not None
    called = []

    def fake(name):
        def solver(**kw):
            called.append(name)
            raise RuntimeError("stop")
        return solver

    tp.solver, tp.random_solver = fake("given"), fake("random")
    p0 = LSCTD().check_parameters(np.zeros(34))
    assert tp.solve(p0, seed=-1).status == "Exception"
    tp.solve(p0, seed=3)
    assert called == ["given", "random"]
    assert transcribe(pb, SolverOptions(mumps_scaling=8)).random_solver is None  # one setting


@pytest.mark.parametrize("kwargs, message", [
    ({"mumps_scaling": 9}, "mumps_scaling must be one of .* or None, got 9"),
    ({"warm_start": "yes"}, "warm_start must be True or False, got 'yes'"),
    ({"skip_unperturbed": 1}, "skip_unperturbed must be True, False or None, got 1"),
    ({"hessian": "newton"}, "hessian must be 'exact' or 'limited-memory', got 'newton'"),
    ({"max_iter": 0}, "max_iter must be a positive integer, got 0"),
    ({"max_iter": True}, "max_iter must be a positive integer, got True"),
    ({"max_wall_time": True}, "max_wall_time must be positive, got True"),
    ({"mumps_pivot_order": 1}, "mumps_pivot_order must be one of .*, got 1"),
    ({"mumps_pivot_order": "6"}, "mumps_pivot_order must be one of .*, got '6'"),
])
def test_bad_solver_options_name_the_setting(kwargs, message):
    with pytest.raises(MotionIdError, match=message):
        SolverOptions(**kwargs)


@pytest.mark.parametrize("kwargs, message", [
    ({"progress_every": 0}, "progress_every must be a positive number of seconds or None, got 0"),
    ({"progress_every": "1"}, "progress_every must be a positive number .* got '1'"),
    ({"progress_every": True}, "progress_every must be a positive number .* got True"),
])
def test_bad_monitor_settings_name_the_setting(kwargs, message):
    from motionid.core.monitors import Monitors, split_settings

    with pytest.raises(MotionIdError, match=message):
        Monitors(**kwargs)
    with pytest.raises(MotionIdError, match=message):  # in one mapping with the IPOPT options
        split_settings({"tol": 1e-6, **kwargs})


def test_one_mapping_splits_into_ipopt_options_and_monitors():
    from motionid.core.monitors import Monitors, split_settings

    solver, monitors = split_settings({"tol": 1e-6, "stall_seconds": 30.0, "mu_init": 0.1,
                                       "checkpoint": "c.json"}, defaults={"max_iter": 5})
    assert (solver.tol, solver.max_iter, solver.extra) == (1e-6, 5, {"mu_init": 0.1})
    assert monitors == Monitors(stall_seconds=30.0, checkpoint="c.json")
    assert not hasattr(solver, "stall_seconds")
    with pytest.raises(MotionIdError, match=r"monitor settings \['checkpoint'\] given both"):
        split_settings({"checkpoint": "c.json"}, Monitors())


def test_nn_started_from_the_fpd_optimum_fits_at_least_as_well_with_either_setting():
    """The network that equals the FPD optimum, started with that optimum's states, must end at
    a fit no worse than FPD's (it contains the FPD law), with and without the warm-start
    settings (210 and 96 iterations when measured)."""
    full = bundled_recording().filtered(6.0)
    rec = full.window(160.0, 170.0)
    plant = StandingPlant(SegmentParameters(**full.meta["segments"]))
    pf = IdentificationProblem.from_recording(rec, plant, FPD(), nodes_per_second=50)
    sf = transcribe(pf).solve(np.array([800, 40, 20, 5, 60, 200, 3, 8, 0, 0], float))
    assert sf.success
    net = NN()
    pn = IdentificationProblem.from_recording(rec, plant, net, nodes_per_second=50)
    start = net.embed_fpd(sf.parameters)
    for warm in (False, True):
        s = transcribe(pn, SolverOptions(warm_start=warm)).solve(start, states=sf.states)
        assert s.success and s.objective <= sf.objective, (warm, s.status, s.objective)


def test_stochastic_pd_from_the_unstable_deterministic_optimum_converges():
    """Two episodes sharing their initial state, started at the deterministic PD optimum
    (an unstable closed loop on this window): with MUMPS unscaled this made 2 iterations in
    73 s before a 40 s wall-time limit; with the ``MULTI_EPISODE`` settings 15 iterations in
    2.6 s. The wall-time limit here only keeps a regression from hanging the suite."""
    from motionid import identify

    full = bundled_recording().filtered(6.0)
    rec = full.window(160.0, 190.0)
    plant = StandingPlant(SegmentParameters(**full.meta["segments"]))
    # near the 100 s PD optimum; the 30 s optimum from here has an eigenvalue at +0.87 1/s.
    # (From another start the same optimum, equal to 1e-9, solved fine unscaled: the
    # unscaled factorization is on a knife's edge.)
    start = {"kp_ankle": 884.2, "kd_ankle": 18.74, "kp_hip": 222.2, "kd_hip": 9.06,
             "ref_ankle": 0.0014, "ref_hip": -0.0005}
    det = identify(rec, "pd", plant=plant, starts=0, initial=[start], workers=1)
    assert det.best.success
    res = identify(rec, "pd", plant=plant, starts=0, initial=[det.best.parameters], episodes=2,
                   workers=1, initial_states=np.concatenate([det.best.states] * 2),
                   solver_options={"max_wall_time": 120.0})
    s = res.starts[0]
    assert s.success, s.status
    assert s.iterations < 100
    assert np.asarray(s.states).shape[0] == 2


def test_progress_lines_during_a_solve_and_the_same_result_without_them(capsys):
    """``progress_every`` prints one line per iteration when every iteration is due (its
    counter starts at 0 for each solve); the solve itself is unchanged, and without the option
    nothing is printed."""
    full = bundled_recording().filtered(6.0)
    rec = full.window(160.0, 165.0)
    plant = StandingPlant(SegmentParameters(**full.meta["segments"]))
    pb = IdentificationProblem.from_recording(rec, plant, FPD(), nodes_per_second=50)
    p0 = np.array([800, 40, 20, 5, 60, 200, 3, 8, 0, 0], float)
    quiet = transcribe(pb).solve(p0)
    assert capsys.readouterr().err == ""
    from motionid.core.monitors import Monitors

    tp = transcribe(pb).monitored(Monitors(progress_every=1e-9))
    for seed in (4, 5):
        loud = tp.solve(p0, seed=seed)
        lines = capsys.readouterr().err.splitlines()
        assert loud.success and loud.iterations == quiet.iterations
        assert loud.objective == quiet.objective
        assert len(lines) == loud.iterations + 1  # iteration 0 is the start
        assert lines[0].startswith(f"  [fpd] seed {seed}: iteration 0, objective ")
        assert lines[-1].startswith(f"  [fpd] seed {seed}: iteration {loud.iterations}, ")
        assert "deg², constraint violation " in lines[-1]
        assert float(lines[-1].split("violation ")[1].split(",")[0]) < 1e-6


def test_the_probe_makes_ipopt_start_every_factorization_regularized(small):
    """With ``skip_unperturbed`` the solver has one more unknown, which never moves; IPOPT
    then regularizes every factorization after the first iteration (the PD's Hessian needs
    none: without the probe no iteration is regularized) and ends at the same optimum."""
    pb, _ = small
    start = np.array([800, 200, 100, 30, 0, 0.0])
    runs = {}
    for skip in (False, True):
        tp = transcribe(pb, SolverOptions(skip_unperturbed=skip))
        assert tp.n_probe == int(skip)
        assert tp.solver.size1_in(0) == tp.layout.size + tp.n_probe
        runs[skip] = tp.solve(start), np.asarray(tp.solver.stats()["iterations"]["regularization_size"])
    (off, rg_off), (on, rg_on) = runs[False], runs[True]
    assert off.success and on.success
    assert np.all(rg_off == 0) and np.all(rg_on[1:] > 0)
    assert on.objective == pytest.approx(off.objective, rel=1e-9)
    np.testing.assert_allclose(list(on.parameters.values()), list(off.parameters.values()),
                               rtol=1e-6)
    # a limited-memory Hessian is positive definite: no probe
    assert transcribe(pb, SolverOptions(skip_unperturbed=True, hessian="limited-memory")).n_probe == 0


def test_by_default_only_laws_with_an_indefinite_hessian_get_the_probe(small, recording, plant):
    pb, tp = small
    from motionid.core.hints import hints_for

    assert tp.n_probe == 0 and not hints_for(pb.controller).indefinite_hessian
    nn = IdentificationProblem.from_recording(recording.window(170.0, 172.0).filtered(6.0),
                                              plant, NN())
    assert transcribe(nn).n_probe == 1
    assert transcribe(nn, SolverOptions(skip_unperturbed=False)).n_probe == 0


@pytest.mark.parametrize(("skip", "hessian", "law", "want"), [
    (None, "exact", False, False), (None, "exact", True, True), (True, "exact", False, True),
    (False, "exact", True, False), (True, "limited-memory", True, False)])
def test_probe_follows_the_law_unless_set_and_never_with_lbfgs(skip, hessian, law, want):
    assert SolverOptions(skip_unperturbed=skip, hessian=hessian).probe(law) is want


def test_walking_law_gets_the_probe_only_when_asked():
    """Measured on the gait NLP (benchmarks chronicle, "One factorization fewer per iteration")."""
    from motionid.core.hints import HINTS

    law = HINTS["foot-placement"].indefinite_hessian
    assert not SolverOptions().probe(law)
    assert SolverOptions(skip_unperturbed=True).probe(law)


@pytest.mark.parametrize(("extra", "message"), [
    ({"bogus_opt": 3}, r"No such IPOPT option: bogus_opt\).*'bogus_opt': 3"),
    ({"mumps_pivtol": "x"}, r"type mismatch\).*'mumps_pivtol': 'x'")])
def test_an_option_ipopt_refuses_is_named_not_a_casadi_traceback(small, extra, message):
    pb, _ = small
    with pytest.raises(MotionIdError, match=message):
        transcribe(pb, SolverOptions.from_mapping(extra))


def test_mumps_ordering_is_the_laws_unless_chosen(small):
    """QAMD (6) by default, the automatic choice (7) for the impedance law, unless set."""
    from motionid.controllers.impedance import ImpedanceController
    from motionid.core.hints import hints_for

    pb, _ = small
    assert SolverOptions().ipopt()["mumps_pivot_order"] == 6
    assert SolverOptions().ipopt(pivot_order=7)["mumps_pivot_order"] == 7
    assert hints_for(ImpedanceController()).mumps_pivot_order == 7
    assert transcribe(pb, SolverOptions()).ipopt_options["mumps_pivot_order"] == 6
    chosen = SolverOptions.from_mapping({"mumps_pivot_order": 7})
    assert chosen.ipopt(pivot_order=6)["mumps_pivot_order"] == 7
    assert transcribe(pb, chosen).ipopt_options["mumps_pivot_order"] == 7
