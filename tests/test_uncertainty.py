"""Parameter uncertainty at the optimum: the reduced Hessian against a brute-force profile,
held parameters, flat directions, the result file and the calibration on synthetic data."""

import json
from pathlib import Path

import numpy as np
import pytest

import motionid
from motionid.controllers import PD, make_controller
from motionid.core.solver import SolverOptions
from motionid.core.uncertainty import flat_directions
from motionid.demo import TRUE_PARAMETERS
from motionid.standing.calibration import calibrate
from motionid.standing.nlp import transcribe
from motionid.standing.problem import IdentificationProblem

DEG = 180.0 / np.pi


@pytest.fixture(scope="module")
def tiny(recording, plant):
    """PD on 3 s of the bundled recording, solved tightly from a fixed guess."""
    pb = IdentificationProblem.from_recording(recording.window(170.0, 173.0).filtered(6.0),
                                              plant, PD())
    tp = transcribe(pb, SolverOptions(tol=1e-12))
    sol = tp.solve(np.array([900.0, 20.0, 200.0, 8.0, 0.0, 0.0]), seed=-1)
    assert sol.success
    return pb, tp, sol


def test_covariance_matches_brute_force_profile_hessian(tiny):
    """The reduced Hessian is the curvature of the profile objective F(p) = min over the
    states with the parameters held: F's central second differences, each point solved anew
    by IPOPT, give the same standard errors and correlations."""
    pb, tp, sol = tiny
    u = tp.uncertainty(sol)
    lay = tp.layout
    n0 = lay.n_states_total
    z = lay.pack(sol.states, list(sol.parameters.values()))

    def profile(dp):
        lo, hi = lay.fix_parameters(tp.z_lower, tp.z_upper, (z[n0:] + dp) * lay.parameter_scale)
        run = tp.run_ipopt(np.r_[z[:n0], z[n0:] + dp], -1, lo, hi)
        assert run.success, run.status
        return run.objective

    n, h = lay.n_p, 1e-3
    e = np.eye(n) * h
    f0 = profile(np.zeros(n))
    hess = np.zeros((n, n))
    for i in range(n):
        hess[i, i] = (profile(e[i]) - 2 * f0 + profile(-e[i])) / h**2
        for j in range(i):
            hess[i, j] = hess[j, i] = (profile(e[i] + e[j]) - profile(e[i] - e[j])
                                       - profile(e[j] - e[i]) + profile(-e[i] - e[j])) / (4 * h**2)
    err = pb.tracking_errors(sol.states)
    weight = DEG**2 / err.size
    cov = (2 * weight * u.residual_variance * np.linalg.inv(hess)
           * np.outer(lay.parameter_scale, lay.parameter_scale))
    se = np.sqrt(np.diag(cov))
    np.testing.assert_allclose(u.standard_errors, se, rtol=0.02)
    np.testing.assert_allclose(u.correlation, cov / np.outer(se, se), atol=0.02)
    assert u.degrees_of_freedom == err.size - (4 + 6)  # initial state and parameters fitted
    assert u.residual_variance == pytest.approx(np.sum(err**2) / u.degrees_of_freedom)
    assert u.stationarity < 1e-6 and not u.flat_directions and not u.held


def test_parameter_held_at_its_bound_has_no_standard_error(recording, plant):
    """A parameter whose bounds coincide is held: no standard error (None in the file), the
    others computed with it fixed."""
    from motionid import identify

    w = recording.window(170.0, 174.0).filtered(6.0)
    res = identify(w, "pd", plant=plant, starts=0, workers=1,
                   initial=[[900.0, 20.0, 200.0, 8.0, 0.0, 0.0]],
                   bounds={"ref_ankle": (0.0, 0.0)})
    u = res.uncertainty
    assert u.held == ("ref_ankle",)
    assert np.isnan(u.standard_errors[4]) and np.all(np.isfinite(np.delete(u.standard_errors, 4)))
    d = json.loads(json.dumps(res.to_dict(trajectories=False)))
    assert d["standard_errors"]["ref_ankle"] is None
    assert d["uncertainty"]["held_at_bounds"] == ["ref_ankle"]
    assert d["uncertainty"]["degrees_of_freedom"] == 2 * res.problem.n_nodes - (4 + 5)


def test_flat_directions_are_named_by_their_dominant_parameters():
    """Two parameters that enter only through their sum, and one the objective never sees."""
    names = ["a", "b", "c", "d"]
    hess = np.array([[4.0, 4.0, 0.0, 0.0], [4.0, 4.0 + 1e-6, 0.0, 0.0],
                     [0.0, 0.0, 0.0, 0.0], [0.0, 0.0, 0.0, 9.0]])
    flat = flat_directions(hess, names)
    assert flat[0] == {"eigenvalue": 0.0, "collinearity_index": None, "parameters": {"c": 1.0}}
    assert len(flat) == 2 and flat[1]["eigenvalue"] < 1e-6
    assert set(flat[1]["parameters"]) == {"a", "b"}
    assert flat[1]["parameters"]["a"] == pytest.approx(-flat[1]["parameters"]["b"], abs=1e-3)
    assert flat_directions(np.diag([1.0, 2.0, 3.0, 4.0]), names) == []


def test_result_file_and_summary_carry_standard_errors(tmp_path, capsys):
    """``motionid identify`` writes standard_errors and correlation and prints them."""
    from motionid.cli import main
    from motionid.results import load_result

    folder = Path(motionid.__file__).parent / "data" / "wang2020_p5_t3"
    out = tmp_path / "pd.json"
    code = main(["identify", str(folder), "--controller", "pd", "--window", "160", "170",
                 "--starts", "2", "--workers", "1", "--filter-hz", "6", "--quiet",
                 "--output", str(out)])
    assert code == 0
    d = json.loads(out.read_text())
    names = list(d["parameters"])
    assert list(d["standard_errors"]) == names and d["correlation"]["names"] == names
    corr = np.array(d["correlation"]["matrix"], dtype=float)
    np.testing.assert_allclose(corr, corr.T, atol=1e-12)
    np.testing.assert_allclose(np.diag(corr), 1.0)
    assert np.all(np.abs(corr) <= 1 + 1e-9) and all(v > 0 for v in d["standard_errors"].values())
    text = capsys.readouterr().out
    assert "std error" in text and "Laplace approximation, residual SD" in text
    res = load_result(out)
    np.testing.assert_allclose(res.to_dataframe()["standard_error"],
                               list(d["standard_errors"].values()))
    assert list(res.correlation.columns) == names
    np.testing.assert_allclose(res.correlation.to_numpy(), corr)


@pytest.mark.parametrize("name", ["pd", "fpd"])
def test_standard_errors_match_the_spread_over_noise_realizations(plant, name):
    """10 realizations of 10 s: the deviations whitened by the predicted covariance have unit
    SD within a factor 1.5 (pooled over the parameters), each parameter's SD within a factor 2
    of its standard error (the SD of 10 draws is itself uncertain by about 24 %)."""
    c = calibrate(plant, make_controller(name), TRUE_PARAMETERS[name], duration=10.0,
                  realizations=10)
    assert 1 / 1.5 < c["whitened_sd"] < 1.5, c
    assert all(1 / 2 < r < 2 for r in c["ratio"]), c["ratio"]
    assert c["residual_sd"] == pytest.approx(0.00087, rel=0.1)


@pytest.mark.slow
@pytest.mark.parametrize("name", ["pd", "fpd"])
def test_standard_errors_match_the_spread_per_parameter(plant, name):
    """50 realizations of 10 s (as in BENCHMARKS.md): every parameter's SD over the
    realizations within a factor 1.5 of its predicted standard error."""
    c = calibrate(plant, make_controller(name), TRUE_PARAMETERS[name], duration=10.0,
                  realizations=50)
    assert all(1 / 1.5 < r < 1.5 for r in c["ratio"]), dict(zip(c["names"], c["ratio"],
                                                                strict=True))


def test_lag_one_autocorrelation_of_white_and_smooth_residuals():
    """Near 0 for white noise, near the coefficient for AR(1) residuals, time on axis -2."""
    from motionid.core.uncertainty import lag_one_autocorrelation

    rng = np.random.default_rng(0)
    white = rng.normal(size=(2, 5000, 2))
    assert abs(lag_one_autocorrelation(white)) < 0.03
    ar = np.zeros((5000, 2))
    for t in range(1, 5000):
        ar[t] = 0.9 * ar[t - 1] + white[0, t]
    assert lag_one_autocorrelation(ar) == pytest.approx(0.9, abs=0.03)
    assert lag_one_autocorrelation(ar[:, 0]) == pytest.approx(0.9, abs=0.03)


def test_derivatives_derived_by_casadi_give_the_assembled_result(tiny):
    """A family that hands only its objective and constraints (CasADi derives gradient,
    Jacobian and Hessian of the Lagrangian) gets the same uncertainty as the standing NLP's
    assembled derivatives."""
    from motionid.core.uncertainty import parameter_uncertainty

    pb, tp, sol = tiny
    lay = tp.layout
    z = lay.pack(sol.states, list(sol.parameters.values()))
    err = pb.tracking_errors(sol.states)
    bare = {k: tp.functions[k] for k in ("objective", "constraints")}
    u = parameter_uncertainty(bare, z, tp.z_lower, tp.z_upper,
                              lay.n_states_total + np.arange(lay.n_p), lay.parameter_scale,
                              tuple(sol.parameters), residuals=err,
                              objective_weight=DEG**2 / err.size)
    ref = tp.uncertainty(sol)
    np.testing.assert_allclose(u.covariance, ref.covariance, rtol=1e-6, atol=0)


def test_a_delayed_law_gets_finite_standard_errors(plant):
    """FPDTD with a delay bound beyond its delays: the earliest history nodes' rates enter
    only through one joint's delay line and in part not at all; they leave the states' KKT
    block singular unless left out and regularized. Every parameter not at a bound (on 6 s
    the weakly determined passive hip stiffness may be), the delays included, gets a finite
    standard error, and the delays are recovered within a few of them."""
    from motionid import identify
    from motionid.standing.validation import TRUE_FPDTD, true_bounds, validation_recording

    rec = validation_recording(plant, 0, duration=12.0).window(5.0, 11.0)
    res = identify(rec, make_controller("fpdtd", max_delay=0.2), plant=plant, starts=0,
                   initial=[TRUE_FPDTD], workers=1, bounds=true_bounds(TRUE_FPDTD))
    u = res.uncertainty
    assert u is not None, res.extras.get("uncertainty")
    assert set(u.held) <= {"kpass_ankle", "kpass_hip"}
    free = [i for i, n in enumerate(u.names) if n not in u.held]
    assert np.all(np.isfinite(u.standard_errors[free])) and np.all(u.standard_errors[free] > 0)
    for name in ("delay_ankle", "delay_hip"):
        i = u.names.index(name)
        assert abs(res.parameters[name] - TRUE_FPDTD[name]) < 5 * u.standard_errors[i]
