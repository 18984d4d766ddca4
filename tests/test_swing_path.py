"""Swing-path polynomials: recovery of known coefficients, exact end points, order selection."""

import casadi as ca
import numpy as np
import pytest

from motionid.errors import MotionIdError
from motionid.swing_path import SwingPath, fit_swing_path

# Third-order x path of the source's participant (appendix E.1, eq. 7); sums to 1.
SOURCE_X = (0.1795, 2.4645, -1.6440)
# A fifth-order shape with a clearly non-zero top coefficient; sums to 1.
FIFTH = (0.2, 2.5, -1.6, -0.3, 0.2)
NOISE = 0.002  # m, marker-like noise on every sample, end points included


def synthetic_paths(coefficients, n_paths=200, seed=0):
    """Swing paths of random duration, start and target, 100 Hz, noisy, arbitrary time origin."""
    rng = np.random.default_rng(seed)
    true = SwingPath(tuple(coefficients))
    paths = []
    for _ in range(n_paths):
        duration = rng.uniform(0.35, 0.45)
        t = np.linspace(0.0, duration, int(round(duration / 0.01)) + 1)
        start, target = rng.uniform(-0.4, -0.2), rng.uniform(0.2, 0.4)
        f = true.position(start, target, t, duration) + rng.normal(0.0, NOISE, t.size)
        paths.append((t + rng.uniform(0.0, 100.0), f))
    return paths


def max_shape_error(path, coefficients):
    s = np.linspace(0.0, 1.0, 201)
    return np.abs(path.shape(s) - SwingPath(tuple(coefficients)).shape(s)).max()


def test_recovers_source_third_order_coefficients():
    fit = fit_swing_path(synthetic_paths(SOURCE_X), order=3)
    # 20 seeds gave coefficient standard deviations of 0.002, 0.005, 0.004: allow 5 sigma
    np.testing.assert_allclose(fit.path.coefficients, SOURCE_X, atol=0.025)
    assert max_shape_error(fit.path, SOURCE_X) < 0.005
    # residual RMS is the noise level (end-point noise adds a little)
    assert NOISE < fit.rms[3] < 1.4 * NOISE


def test_recovers_fifth_order_shape():
    fit = fit_swing_path(synthetic_paths(FIFTH, seed=3), order=5)
    # single coefficients of high order are correlated (std up to 0.09); the shape is sharp
    np.testing.assert_allclose(fit.path.coefficients, FIFTH, atol=0.45)
    assert max_shape_error(fit.path, FIFTH) < 0.005


def test_noise_free_paths_give_exact_coefficients():
    rng = np.random.default_rng(1)
    true = SwingPath(FIFTH)
    paths = []
    for _ in range(5):
        t = np.sort(rng.uniform(0, 0.4, 30))
        t = np.r_[0.0, t, 0.4]
        paths.append((t, true.position(0.1, 0.6, t, 0.4)))
    fit = fit_swing_path(paths, order=5)
    np.testing.assert_allclose(fit.path.coefficients, FIFTH, atol=1e-9)


@pytest.mark.parametrize("order", [3, 5])
def test_end_point_constraints_hold_exactly(order):
    truth = SOURCE_X if order == 3 else FIFTH
    paths = synthetic_paths(truth, n_paths=50, seed=2)
    fit = fit_swing_path(paths, order=order)
    assert abs(sum(fit.path.coefficients) - 1.0) < 1e-12
    for t, f in paths[:10]:
        duration = t[-1] - t[0]
        assert fit.path.position(f[0], f[-1], 0.0, duration) == pytest.approx(f[0], abs=1e-14)
        assert fit.path.position(f[0], f[-1], duration, duration) == pytest.approx(f[-1], abs=1e-12)


@pytest.mark.parametrize("truth", [SOURCE_X, FIFTH], ids=["third", "fifth"])
def test_cross_validation_picks_the_true_order(truth):
    # a statistical property: over 8 independent data sets at least 7 must pick the true order
    # (measured: 39 of 40 over 20 seeds for both truths)
    chosen = [fit_swing_path(synthetic_paths(truth, seed=seed)).order for seed in range(8)]
    assert sum(c == len(truth) for c in chosen) >= 7, chosen


def test_fit_improves_with_order_and_low_orders_fail():
    fit = fit_swing_path(synthetic_paths(FIFTH, seed=4))
    rms = [fit.rms[n] for n in range(1, 7)]
    assert all(a >= b - 1e-12 for a, b in zip(rms, rms[1:], strict=False))
    assert rms[0] > 5 * NOISE  # a straight line cannot follow the shape
    assert fit.criterion == "cv" and set(fit.scores) == set(range(1, 7))


def test_bic_criterion_runs_and_reports_scores():
    fit = fit_swing_path(synthetic_paths(FIFTH, seed=5), criterion="bic")
    assert fit.order in (5, 6)
    assert fit.scores[5] < fit.scores[3]


def test_velocity_is_derivative_of_position_and_casadi_works():
    path = SwingPath(FIFTH)
    t = np.linspace(0.0, 0.4, 9)
    h = 1e-6
    fd = (path.position(0.1, 0.5, t + h, 0.4) - path.position(0.1, 0.5, t - h, 0.4)) / (2 * h)
    np.testing.assert_allclose(path.velocity(0.1, 0.5, t, 0.4), fd, rtol=1e-7, atol=1e-9)
    s = ca.SX.sym("s")
    f = ca.Function("f", [s], [path.shape(s)])
    assert float(f(0.3)) == pytest.approx(path.shape(0.3), rel=1e-14)


def test_uniformly_sampled_arrays_are_accepted():
    s = np.linspace(0, 1, 41)
    true = SwingPath(SOURCE_X)
    fit = fit_swing_path([0.2 + 0.5 * true.shape(s), -0.1 + 0.3 * true.shape(s)], order=3)
    np.testing.assert_allclose(fit.path.coefficients, SOURCE_X, atol=1e-10)


@pytest.mark.parametrize("paths, message", [
    ([], "non-empty"),
    ([(np.array([0.0, 0.1]), np.array([0.0, 1.0]))], "at least 3 samples"),
    ([(np.array([0.0, 0.2, 0.1]), np.array([0.0, 0.5, 1.0]))], "time must increase"),
    ([(np.array([0.0, 0.1, 0.2]), np.array([0.0, np.nan, 1.0]))], "non-finite"),
    ([(np.array([0.0, 0.1, 0.2]), np.array([0.3, 0.5, 0.3]))], "span 0"),
])
def test_bad_paths_are_rejected(paths, message):
    with pytest.raises(MotionIdError, match=message):
        fit_swing_path(paths, order=3)


def test_bad_options_and_coefficients_are_rejected():
    paths = synthetic_paths(SOURCE_X, n_paths=6)
    with pytest.raises(MotionIdError, match="order must be an integer from 1 to 10, got 0"):
        fit_swing_path(paths, order=0)
    with pytest.raises(MotionIdError, match="criterion"):
        fit_swing_path(paths, criterion="aic")
    with pytest.raises(MotionIdError, match="folds"):
        fit_swing_path(paths, folds=10)
    with pytest.raises(MotionIdError, match="sum to 1"):
        SwingPath((0.5, 0.4))
