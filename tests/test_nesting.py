"""Starting a law at the optimum of a simpler law it contains (motionid.standing.nesting)."""

import json
import sys

import numpy as np
import pytest

from motionid import identify
from motionid.bundled import bundled_recording
from motionid.cli import main
from motionid.controllers import NN, LookupTable, make_controller
from motionid.demo import TRUE_PARAMETERS
from motionid.errors import MotionIdError
from motionid.standing.nesting import NESTS_IN, embed, start_from

# close to quiet stance, within the networks' linear region and the default table's grid
STATES = np.random.default_rng(3).uniform(-1, 1, (200, 4)) * [0.03, 0.05, 0.1, 0.2]
TOLERANCE_NM = {"nn": 0.1, "nntd": 0.1}  # the activation's smoothing (NN.embed_fpd)


@pytest.mark.parametrize("outer, inner", [(o, i) for o, ins in sorted(NESTS_IN.items())
                                          for i in ins if i != "nn"])
def test_embedded_law_gives_the_inner_laws_torques(outer, inner):
    ctrl = make_controller(outer)
    p_in = TRUE_PARAMETERS[inner]
    p_out = embed(ctrl, inner, p_in)
    want = make_controller(inner).evaluate(STATES, p_in)
    got = ctrl.evaluate(STATES, p_out)
    assert np.abs(want).max() > 10.0  # the check is not trivially about zero torques
    np.testing.assert_allclose(got, want, atol=TOLERANCE_NM.get(outer, 1e-6))


def test_nntd_contains_the_nn_exactly_whatever_the_delayed_states():
    nn = NN()
    q = np.random.default_rng(5).uniform(-2, 2, nn.n_p)
    nntd = make_controller("nntd")
    p = embed(nntd, "nn", nn.as_dict(q), nn.to_dict())
    step, lags = 0.02, 9  # 180 ms of history
    hist = np.random.default_rng(6).uniform(-1, 1, (4, lags + 1)) * [[0.05], [0.1], [0.2], [0.4]]
    want = nn.evaluate(hist[:, 0], q)
    got = np.asarray(nntd.history_function(step, lags, p)(hist)).ravel()
    assert np.abs(want).max() > 10.0
    np.testing.assert_allclose(got, want, rtol=1e-12, atol=1e-9)
    with pytest.raises(MotionIdError, match="nn has 8 hidden units, more than 4"):
        NN().embed_network(NN(hidden=8), np.zeros(NN(hidden=8).n_p))
    with pytest.raises(MotionIdError, match="delays \\[0.05\\] of nn are not among"):
        nntd.embed_network(NN(delays=(0.0, 0.05)), np.zeros(NN(delays=(0.0, 0.05)).n_p))


def test_a_network_resumes_from_its_own_result_saved_at_another_hidden_scale():
    old = make_controller("nntd", hidden_scale=1.0)
    q = np.random.default_rng(8).uniform(-2, 2, old.n_p)
    config = {k: v for k, v in old.to_dict().items() if k != "hidden_scale"}  # as saved before
    new = make_controller("nntd")
    p = embed(new, "nntd", old.as_dict(q), config)
    np.testing.assert_allclose(new.evaluate(STATES, p), old.evaluate(STATES, q),
                               rtol=1e-12, atol=1e-9)
    with pytest.raises(MotionIdError, match="has configuration"):
        embed(new, "nntd", old.as_dict(q), {**config, "hidden": 4})


@pytest.mark.parametrize("outer, inner, message", [
    ("nn", "pd", "controller 'nn' cannot start from a 'pd' result; it contains 'fpd'"),
    ("nntd", "pd", "controller 'nntd' cannot start from a 'pd' result; it contains 'fpd' or 'nn'"),
    ("pd", "fpd", "controller 'pd' cannot start from a 'fpd' result; it contains no simpler"),
])
def test_a_law_that_does_not_contain_the_result_is_rejected(outer, inner, message):
    with pytest.raises(MotionIdError, match=message):
        embed(make_controller(outer), inner, TRUE_PARAMETERS[inner])


def test_missing_parameter_and_lsctd_without_a_present_state_delay_are_named():
    fpd = dict(TRUE_PARAMETERS["fpd"])
    del fpd["kd_hip_hip"]
    with pytest.raises(MotionIdError, match="lacks parameter\\(s\\) kd_hip_hip"):
        embed(make_controller("nn"), "fpd", fpd)
    with pytest.raises(MotionIdError, match="first delay of 0 s, got delays \\[0.06, 0.12\\]"):
        embed(make_controller("lsctd", delays=(0.06, 0.12)), "fpd", TRUE_PARAMETERS["fpd"])


def _result(t0=160.0, t1=170.0, trajectory=True):
    t = np.linspace(t0, t1, 11)
    d = {"controller": "fpd", "parameters": TRUE_PARAMETERS["fpd"], "status": "Solve_Succeeded"}
    if trajectory:
        d["trajectory"] = {"time": t.tolist(), "ankle": (0.01 * t).tolist(),
                           "hip": np.zeros_like(t).tolist(), "ankle_rate": np.ones_like(t).tolist(),
                           "hip_rate": np.zeros_like(t).tolist()}
    return d


def test_states_are_interpolated_onto_the_new_nodes_and_a_short_result_is_rejected(tmp_path):
    names = ("ankle", "hip", "ankle_rate", "hip_rate")
    nodes = np.linspace(161.0, 169.0, 7)
    p, x = start_from(_result(), make_controller("nn"), nodes, names)
    np.testing.assert_allclose(x[:, 0], 0.01 * nodes)
    assert x.shape == (7, 4) and p.shape == (30,)
    with pytest.raises(MotionIdError, match="covers 160...170 s, the window to identify is "
                                            "161...175 s"):
        start_from(_result(), make_controller("nn"), np.linspace(161.0, 175.0, 7), names)
    path = tmp_path / "fpd.json"
    path.write_text(json.dumps(_result(trajectory=False)))
    with pytest.raises(MotionIdError, match=f"{path} has no state trajectory"):
        start_from(path, make_controller("nn"), nodes, names)
    with pytest.raises(MotionIdError, match="nope.json: no such result file"):
        start_from(tmp_path / "nope.json", make_controller("nn"), nodes, names)


def test_lsctd_from_fpd_begins_at_the_measured_states_but_resumes_its_own():
    names = ("ankle", "hip", "ankle_rate", "hip_rate")
    nodes = np.linspace(161.0, 169.0, 7)
    lsctd = make_controller("lsctd")
    p, x = start_from(_result(trajectory=False), lsctd, nodes, names)  # no states needed
    assert x is None and p.shape == (34,)
    own = _result()
    own.update(controller="lsctd", parameters=lsctd.as_dict(p))
    assert start_from(own, lsctd, nodes, names)[1].shape == (7, 4)
    rec = bundled_recording().window(160.0, 166.0).filtered(6.0)
    seen = []
    with pytest.MonkeyPatch.context() as mp:
        ident = sys.modules["motionid.standing.identify"]
        mp.setattr(ident, "run_starts", lambda problem, *a, **k: seen.append(problem) or [])
        identify(rec, "lsctd", start_from=_result(160.0, 166.0), workers=1)
        identify(rec, "nn", start_from=_result(160.0, 166.0), workers=1)
    assert seen[0].start_states is None  # LSCTD: the measured states
    np.testing.assert_allclose(seen[1].start_states[:, 2], 1.0)  # NN: the FPD result's


def test_nn_from_an_identified_fpd_fits_at_least_as_well():
    rec = bundled_recording().window(160.0, 170.0).filtered(6.0)
    fpd = identify(rec, "fpd", starts=0, initial=[TRUE_PARAMETERS["fpd"]], workers=1)
    nn = identify(rec, "nn", start_from=fpd, workers=1)
    assert len(nn.starts) == 1 and nn.starts[0].seed == -1  # only the nested start
    assert nn.best is not None and nn.best.objective <= fpd.best.objective


def test_cli_start_from_and_a_table_from_pd(tmp_path, capsys):
    folder = str(bundled_recording().meta["source"])
    pd_json = tmp_path / "pd.json"
    assert main(["identify", folder, "--controller", "pd", "--window", "160", "175",
                 "--starts", "1", "--workers", "1", "--output", str(pd_json)]) == 0
    out = tmp_path / "table.json"
    assert main(["identify", folder, "--controller", "table", "--window", "160", "175",
                 "--start-from", str(pd_json), "--workers", "1", "--output", str(out)]) == 0
    pd, table = (json.loads(p.read_text()) for p in (pd_json, out))
    assert [s["seed"] for s in table["starts"]] == [-1]
    assert table["objective"] <= pd["objective"] * (1 + 1e-6)
    capsys.readouterr()
    assert main(["identify", folder, "--controller", "nn", "--window", "160", "175",
                 "--start-from", str(pd_json), "--output", str(tmp_path / "nn.json")]) == 2
    assert "controller 'nn' cannot start from a 'pd' result; it contains 'fpd'" in \
        capsys.readouterr().err


def test_table_grid_spans_the_states_used_above():
    """The table equals PD inside its grid only: the states of the first test lie inside it."""
    for i, name in enumerate(("ankle", "hip", "ankle_rate", "hip_rate")):
        lo, hi = LookupTable().ranges[name]
        assert lo <= STATES[:, i].min() and STATES[:, i].max() <= hi


def test_a_law_starts_from_its_own_result_and_a_different_configuration_is_named():
    pd = make_controller("pd")
    np.testing.assert_allclose(embed(pd, "pd", TRUE_PARAMETERS["pd"]),
                               pd.check_parameters(TRUE_PARAMETERS["pd"]))
    small = NN(hidden=2)
    with pytest.raises(MotionIdError, match="the 'nn' result has configuration .*'hidden': 2"):
        embed(NN(), "nn", small.as_dict(np.zeros(small.n_p)), small.to_dict())


def test_more_episodes_take_the_results_episodes_and_repeat_its_last():
    names = ("ankle", "hip", "ankle_rate", "hip_rate")
    d = _result()
    d["trajectory"]["other_episodes"] = [{k: (np.asarray(d["trajectory"][k]) + 1.0).tolist()
                                          for k in names}]
    t = np.asarray(d["trajectory"]["time"])
    x = start_from(d, make_controller("fpd"), t, names, episodes=3)[1]
    assert x.shape == (3, t.size, 4)
    np.testing.assert_allclose(x[1], x[0] + 1.0)
    np.testing.assert_allclose(x[2], x[1])
    assert start_from(d, make_controller("fpd"), t, names)[1].shape == (t.size, 4)


def test_fpd_episodes_grow_one_at_a_time_from_the_fewer_episode_optimum():
    """Each result keeps all its episodes' states, and the next problem starts from them: the
    same seed gives the first episodes the same noise, so the start is feasible but for the
    new episode (this is how the 4-episode PD on 100 s of the bundled recording converged)."""
    full = bundled_recording().filtered(6.0)
    rec = full.window(160.0, 180.0)
    det = identify(rec, "fpd", starts=0, initial=[TRUE_PARAMETERS["fpd"]], workers=1)
    two = identify(rec, "fpd", episodes=2, start_from=det, workers=1)
    assert two.best.success
    traj = two.to_dict()["trajectory"]
    assert len(traj["other_episodes"]) == 1
    np.testing.assert_allclose(traj["other_episodes"][0]["ankle"], two.best.states[1, :, 0])
    three = identify(rec, "fpd", episodes=3, start_from=two, workers=1)
    assert three.best.success and len(three.starts) == 1
    # the start's first two episodes are the 2-episode optimum's
    np.testing.assert_allclose(np.asarray(three.problem.start_states)[:2], two.best.states)


def test_random_starts_of_a_network_warn_and_name_the_law_to_start_from(recording, plant):
    from motionid.errors import MotionIdWarning

    rec = recording.window(160.0, 161.0)
    # the suite turns MotionIdWarning into an error, so the warning stops the call before
    # anything is solved
    with pytest.raises(MotionIdWarning, match=r"nntd: .* these 3 may all fail; draw them around "
                       r"the pre-trained law .* or start from the FPD optimum"):
        identify(rec, make_controller("nntd"), plant=plant, starts=3, pretrain=False)
    from motionid.core.hints import hints_for

    assert hints_for(make_controller("fpd")).random_starts_converge
    assert not hints_for(NN()).random_starts_converge
