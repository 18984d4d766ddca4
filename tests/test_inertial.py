"""Inertial compensation of a moving force plate (Hnat, van Basten & van den Bogert 2018).

Synthetic ground truth: a platform moving with random pulses; the plate's artefact is a known
linear function of its (noisy) accelerometer signals; the loaded trial adds a known body load.
"""

from __future__ import annotations

import numpy as np
import pytest

from motionid.errors import MotionIdError
from motionid.filters import lowpass
from motionid.lab.inertial import artefact_variance_removed, fit_artefact_model

CHANNELS = ("FP1.ForX", "FP1.ForY", "FP1.MomZ")
REGRESSORS = ("acc_x", "acc_y", "pitch_acc")
#: true artefact: offset row, then per regressor (N or N m per m/s^2 or rad/s^2)
TRUE = np.array([[2.0, -5.0, 0.3],
                 [-48.0, 3.0, 1.5],   # 48 kg of plate top moving in x
                 [1.0, -47.0, -0.2],
                 [0.5, 8.0, -12.0]])


def motion(seed: int, n: int = 6000, rate: float = 100.0) -> np.ndarray:
    rng = np.random.default_rng(seed)
    return np.column_stack([lowpass(rng.standard_normal(n) * 3.0, rate, 5.0) for _ in range(3)])


def artefact(r: np.ndarray) -> np.ndarray:
    return np.column_stack([np.ones(len(r)), r]) @ TRUE


def test_unloaded_fit_recovers_coefficients_and_compensates_a_loaded_trial():
    rng = np.random.default_rng(7)
    r_un = motion(1)
    f_un = artefact(r_un) + rng.normal(0, 0.5, (len(r_un), 3))  # sensor noise 0.5 N
    model = fit_artefact_model(f_un, r_un, CHANNELS, REGRESSORS)
    np.testing.assert_allclose(model.coefficients, TRUE, atol=0.05)
    assert min(model.variance_removed.values()) > 99.0

    r_lo = motion(2)
    t = np.arange(len(r_lo)) / 100.0
    body = np.column_stack([20 * np.sin(2 * np.pi * 0.3 * t), 700 + 30 * np.sin(t),
                            5 * np.cos(0.7 * t)])
    raw = body + artefact(r_lo) + rng.normal(0, 0.5, body.shape)
    comp = model.compensate(raw, r_lo)
    removed = artefact_variance_removed(raw, comp, body)
    assert np.all(removed > 99.0)  # seen: 99.9 % of the artefact variance in each channel
    assert np.abs(comp - body).std(axis=0).max() < 1.0  # what is left: the 0.5 N noise


def test_keep_offset_leaves_the_zeroing_constant():
    r = motion(3, n=600)
    model = fit_artefact_model(artefact(r), r, CHANNELS, REGRESSORS)
    comp = model.compensate(artefact(r), r, keep_offset=True)
    np.testing.assert_allclose(comp, np.tile(TRUE[0], (len(r), 1)), atol=1e-8)


def test_a_platform_that_does_not_move_cannot_be_fitted():
    r = np.zeros((500, 3))
    with pytest.raises(MotionIdError, match="platform must move"):
        fit_artefact_model(np.ones((500, 3)), r, CHANNELS, REGRESSORS)
    with pytest.raises(MotionIdError, match=r"shape \(n, 3\)"):
        fit_artefact_model(np.ones((500, 2)), motion(1, 500), CHANNELS, REGRESSORS)
