"""Pre-training a law on the torques a recording implies, and the networks' starts around it."""

import json
from pathlib import Path

import numpy as np
import pytest

from motionid.bundled import bundled_recording
from motionid.cli import main
from motionid.controllers import FPD, LSCTD, NN
from motionid.plants import SegmentParameters, StandingPlant
from motionid.standing.law_torques import law_torques
from motionid.standing.pretrain import fit_law, implied_torques
from motionid.standing.problem import IdentificationProblem

DATA = Path(__file__).parent / "data"


@pytest.fixture(scope="module")
def window():
    full = bundled_recording().filtered(6.0)
    return full.window(160.0, 170.0), StandingPlant(SegmentParameters(**full.meta["segments"]))


def test_the_implied_torques_are_minus_the_sources_inverse_dynamics(window):
    """Sign: the model's joint torque is minus the file's. They differ by about a quarter of the
    torques' spread here (4.6 and 1.1 N m RMS on 160-260 s): the source averages the platform
    input differently (its mean of the node samples explains about a third at the ankle)."""
    rec, plant = window
    pb = IdentificationProblem.from_recording(rec, plant, FPD(), nodes_per_second=50)
    _, tau = implied_torques(pb)
    source = np.loadtxt(DATA / "wang2020_p5_t3_Torques0003_160-170s.txt")[:tau.shape[0]]
    spread = np.std(tau, axis=0)
    minus = np.sqrt(np.mean((tau + source) ** 2, axis=0))
    plus = np.sqrt(np.mean((tau - source) ** 2, axis=0))
    assert np.all(minus < 0.3 * spread) and np.all(plus > 1.5 * spread)


def test_pretraining_recovers_a_network_from_the_torques_it_made(window):
    rec, plant = window
    pb = IdentificationProblem.from_recording(rec, plant, NN(), nodes_per_second=50)
    states, _ = implied_torques(pb)
    net = NN()
    truth = np.random.default_rng(3).uniform(-1.0, 1.0, net.n_p)
    torques = net.evaluate(states, truth)
    start = truth + np.random.default_rng(4).uniform(-0.1, 0.1, net.n_p)
    fit = fit_law(net, states, torques, pb.step, pb.lower, pb.upper, regularization=0.0,
                  start=start)
    assert np.max(np.abs(fit.parameters - truth)) < 1e-4
    assert np.all(fit.rms_torque < 1e-5)


def test_the_fits_jacobian_matches_finite_differences(window):
    from motionid.controllers.delay import lags_needed
    from motionid.standing.pretrain import _law_fit

    rec, plant = window
    pb = IdentificationProblem.from_recording(rec, plant, LSCTD(), nodes_per_second=50)
    states, _ = implied_torques(pb)
    for law in (NN(), LSCTD()):
        lags = lags_needed(law.max_delay(pb.upper), pb.step)
        fit = _law_fit(law, states[:60], lags, pb.step)
        p = np.random.default_rng(6).uniform(-1, 1, law.n_p) * (1 if law.name == "nn" else 50)
        t0, jac = (np.asarray(v) for v in fit(p))
        h = 1e-6
        fd = np.column_stack([(np.asarray(fit(p + h * e)[0]) - t0).T.ravel() / h
                              for e in np.eye(law.n_p)])
        np.testing.assert_allclose(jac, fd, rtol=1e-4, atol=1e-4 * np.abs(jac).max())


def test_pretraining_a_linear_law_needs_no_start(window):
    """LSCTD is linear in its gains: its fit from the linear start reproduces delayed torques."""
    rec, plant = window
    pb = IdentificationProblem.from_recording(rec, plant, LSCTD(), nodes_per_second=50)
    states, _ = implied_torques(pb)
    law = LSCTD()
    truth = np.random.default_rng(5).uniform(pb.lower, pb.upper) * 0.05
    truth[-2:] = 0.01, -0.02
    torques = law_torques(law, states, pb.step, truth)
    fit = fit_law(law, states, torques, pb.step, pb.lower, pb.upper, regularization=0.0)
    assert np.all(fit.rms_torque < 1e-6 * np.std(torques, axis=0))


def test_the_cli_starts_nn_around_the_pretrained_network_by_default(tmp_path):
    out = tmp_path / "nn.json"
    folder = str(bundled_recording().meta["source"])
    code = main(["identify", folder, "--controller", "nn",
                 "--window", "160", "162", "--starts", "2", "--workers", "1",
                 "--max-iter", "3", "--quiet", "--output", str(out)])
    assert code in (0, 1)
    res = json.loads(out.read_text())
    center = res["problem"]["pretrained"]["parameters"]
    starts = res["starts"]
    assert len(starts) == 2
    for s in starts:
        p0 = s["initial_parameters"]
        assert max(abs(p0[k] - center[k]) for k in center) <= 1.0
        assert p0 != center
    lower, upper = res["problem"]["lower"], res["problem"]["upper"]
    assert all(np.isclose(lower[k], center[k] - 5) and np.isclose(upper[k], center[k] + 5)
               for k in center)


def test_the_source_units_of_a_networks_weights():
    """The source's network took raw states and had no hidden scale: a step of one in each of
    its weights is a step of ``source_units`` in each of ours."""
    net, source = NN(), NN(hidden_scale=1.0, input_scale=(1, 1, 1, 1))
    rng = np.random.default_rng(0)
    q = rng.uniform(-1, 1, source.n_p)
    ours = net.embed_network(source, q)  # the same network in our parameterization
    x = rng.normal(0, 0.05, (7, 4))
    np.testing.assert_allclose(net.evaluate(x, ours), source.evaluate(x, q), rtol=1e-9)
    np.testing.assert_allclose(net.evaluate(x, ours + net.source_units()),
                               source.evaluate(x, q + 1.0), rtol=1e-9, atol=1e-9)
