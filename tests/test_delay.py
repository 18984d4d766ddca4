"""The delay line: exact at samples, accurate between them, C^1 in the delay, clamped at the ends."""

import casadi as ca
import numpy as np
import pytest

from motionid.controllers.delay import DelayLine, keys_kernel, lags_needed, numeric_weights
from motionid.errors import MotionIdError

H = 0.02


def line_of(fun, n=20):
    """Delay line whose sample j is fun(-j H) (a scalar signal of time)."""
    return DelayLine([np.array([fun(-j * H)]) for j in range(n + 1)], H)


def test_exact_at_sample_lags():
    line = line_of(np.sin)
    for j in range(0, 15):
        assert float(line(j * H)[0]) == pytest.approx(np.sin(-j * H), abs=1e-15)


def test_reproduces_quadratics_between_samples():
    def quad(t):
        return 1.0 + 3.0 * t - 40.0 * t**2
    line = line_of(quad)
    for d in np.linspace(H, 0.3, 37):  # away from the clamped first cell
        assert float(line(d)[0]) == pytest.approx(quad(-d), abs=1e-12)


def test_interpolation_error_of_a_smooth_signal_is_third_order():
    errs = []
    for h in (0.04, 0.02, 0.01):
        line = DelayLine([np.array([np.sin(5 * -j * h)]) for j in range(40)], h)
        d = np.linspace(0.05, 0.3, 101)
        errs.append(max(abs(float(line(x)[0]) - np.sin(-5 * x)) for x in d))
    order = np.log2(errs[0] / errs[1]), np.log2(errs[1] / errs[2])
    assert min(order) > 2.7


def test_symbolic_delay_matches_numeric_and_is_c1():
    samples = [ca.DM([np.cos(3 * -j * H)]) for j in range(16)]
    d = ca.SX.sym("d")
    expr = DelayLine(samples, H)(d)
    f = ca.Function("f", [d], [expr, ca.jacobian(expr, d)])
    num = DelayLine([np.array([np.cos(3 * -j * H)]) for j in range(16)], H)
    for x in np.linspace(0.0, 0.25, 53):
        assert float(f(x)[0]) == pytest.approx(float(num(x)[0]), abs=1e-14)
    # derivative continuous across every sample lag (C^1): left and right limits agree
    for j in range(1, 12):
        left, right = float(f(j * H - 1e-9)[1]), float(f(j * H + 1e-9)[1])
        assert left == pytest.approx(right, abs=1e-5)
        assert right == pytest.approx(-3 * np.sin(3 * j * H), rel=0.02)  # d/dd cos(-3 d)


def test_weights_sum_to_one_and_clamp():
    for d in (0.0, 0.005, 0.033, 0.1, 0.199):
        w = numeric_weights(d, H, 10)
        assert w.sum() == pytest.approx(1.0, abs=1e-14)
    assert np.allclose(numeric_weights(0.06, H, 10), np.eye(11)[3])
    # beyond the last sample the line holds the oldest sample
    line = line_of(lambda t: t, n=5)
    assert float(line(0.5)[0]) == pytest.approx(-5 * H)


def test_kernel_values_and_lags_needed():
    assert keys_kernel(0.0) == 1.0 and keys_kernel(1.0) == 0.0 and keys_kernel(2.5) == 0.0
    assert keys_kernel(0.5) == pytest.approx(0.5625)
    assert lags_needed(0.0, H) == 0
    assert lags_needed(0.18, H) == 11
    with pytest.raises(MotionIdError, match="spacing"):
        DelayLine([np.zeros(1)], 0.0)
