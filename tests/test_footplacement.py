"""Foot-placement controller: capture-point prediction, swing target, IK, PD, pelvis state."""

import casadi as ca
import numpy as np
import pytest

from motionid.controllers.footplacement import (
    FootPlacementController,
    ik_rates,
    ik_residual,
    inverse_kinematics,
    leg_forward_kinematics,
    pelvis_relative_state,
)
from motionid.errors import MotionIdError
from motionid.plants.gait import GaitPlant
from motionid.swing_path import SwingPath

PATH_X = SwingPath((0.1795, 2.4645, -1.6440))
PATH_Y = SwingPath((0.2, 2.5, -1.6, -0.3, 0.2))
THIGH, SHANK, LEG = 0.441, 0.4428, 0.9538


@pytest.fixture(scope="module")
def ctrl():
    return FootPlacementController(PATH_X, PATH_Y, THIGH, SHANK, LEG)


def lip(x0, v0, w, t):
    """Linear inverted pendulum x'' = w^2 x, closed form."""
    return (x0 * np.cosh(w * t) + v0 / w * np.sinh(w * t),
            x0 * w * np.sinh(w * t) + v0 * np.cosh(w * t))


def test_capture_point_gains_predict_the_pendulum_at_touch_down(ctrl):
    """With P1 = P2 = 1 the projected placement is the LIP's capture point at touch-down, and
    it does not change when evaluated later along the same pendulum motion."""
    w = ctrl.omega0
    assert w == pytest.approx(np.sqrt(9.81 / LEG), rel=1e-14)
    x0, v0, swing = -0.12, 0.9, 0.4
    xt, vt = lip(x0, v0, w, swing)
    capture_at_landing = xt + vt / w
    for t in (0.0, 0.1, 0.25, 0.4):
        xs, vs = lip(x0, v0, w, t)
        assert ctrl.landing_placement(xs, vs, swing - t, 1.0, 1.0) == pytest.approx(
            capture_at_landing, rel=1e-12)


def test_placement_gains_scale_position_and_velocity_terms(ctrl):
    w = ctrl.omega0
    assert ctrl.instantaneous_placement(0.1, 0.0, 0.86, 1.12) == pytest.approx(0.086, rel=1e-14)
    assert ctrl.instantaneous_placement(0.0, 1.0, 0.86, 1.12) == pytest.approx(1.12 / w, rel=1e-14)
    assert ctrl.landing_placement(0.1, 0.0, 0.0, 1.0, 0.0) == pytest.approx(0.1, rel=1e-14)


def test_swing_target_starts_at_start_and_lands_on_placement(ctrl):
    start = (-0.45, 0.02)
    x_p, xd_p, T = 0.05, 1.0, 0.42
    x0, y0 = ctrl.swing_target(0.0, T, start, x_p, xd_p, 0.9, 1.1, y_target=0.0)
    assert (x0, y0) == (pytest.approx(start[0], abs=1e-15), pytest.approx(start[1], abs=1e-15))
    x1, y1 = ctrl.swing_target(T, T, start, x_p, xd_p, 0.9, 1.1)
    assert x1 == pytest.approx(ctrl.instantaneous_placement(x_p, xd_p, 0.9, 1.1), rel=1e-14)
    assert y1 == pytest.approx(0.0, abs=1e-15)


def test_inverse_kinematics_round_trip_and_bent_knee():
    rng = np.random.default_rng(0)
    for _ in range(20):
        phi, knee = rng.uniform(-0.6, 0.8), rng.uniform(-1.5, -0.05)
        ax, ay = leg_forward_kinematics(phi, knee, THIGH, SHANK)
        phi2, knee2 = inverse_kinematics(ax, ay, THIGH, SHANK)
        assert (phi2, knee2) == (pytest.approx(phi, abs=1e-12), pytest.approx(knee, abs=1e-12))
        np.testing.assert_allclose(ik_residual(phi2, knee2, ax, ay, THIGH, SHANK), 0, atol=1e-14)
    with pytest.raises(MotionIdError, match="out of reach"):
        inverse_kinematics(0.5, -0.9, THIGH, SHANK)


def test_ik_residual_as_casadi_constraint_has_full_rank():
    th, kn = ca.SX.sym("th"), ca.SX.sym("kn")
    res = ik_residual(th, kn, 0.2, -0.8, THIGH, SHANK)
    jac = ca.Function("j", [th, kn], [ca.jacobian(res, ca.vertcat(th, kn))])
    phi, knee = inverse_kinematics(0.2, -0.8, THIGH, SHANK)
    assert np.linalg.matrix_rank(np.asarray(jac(phi, knee))) == 2
    f = ca.Function("r", [th, kn], [res])
    assert np.abs(np.asarray(f(phi, knee))).max() < 1e-14


def test_ik_rates_are_derivatives_of_ik_along_a_path():
    def ankle(t):
        return 0.1 + 0.3 * t, -0.85 + 0.05 * np.sin(3 * t)

    t, h = 0.3, 1e-6
    a_plus, a_minus = inverse_kinematics(*ankle(t + h), THIGH, SHANK), \
        inverse_kinematics(*ankle(t - h), THIGH, SHANK)
    fd = (np.array(a_plus) - np.array(a_minus)) / (2 * h)
    phi, knee = inverse_kinematics(*ankle(t), THIGH, SHANK)
    rates = ik_rates(phi, knee, 0.3, 0.15 * np.cos(3 * t), THIGH, SHANK)
    np.testing.assert_allclose(rates, fd, rtol=1e-6)


def test_pd_torques_push_towards_reference(ctrl):
    p = np.array([1.0, 1.0, 1600.0, 120.0, 1200.0, 80.0])
    th, tk = ctrl.torques(p, hip=0.1, hip_rate=0.0, knee=-0.5, knee_rate=1.0,
                          hip_ref=0.3, hip_ref_rate=0.0, knee_ref=-0.5, knee_ref_rate=0.0)
    assert th == pytest.approx(1600.0 * 0.2) and tk == pytest.approx(-80.0)


def test_reference_angles_put_the_plant_ankle_on_the_target():
    """The controller's angle conventions are the plant's: hip = thigh angle - trunk."""
    plant = GaitPlant()
    target = (0.25, -0.78)  # ankle relative to hip
    trunk = 0.08
    ctrl = FootPlacementController(PATH_X, PATH_Y, plant.parameters["lb"], plant.parameters["lc"],
                                   plant.parameters.leg_length)
    hip, knee = ctrl.reference_angles(target, trunk)
    q = np.zeros(9)
    q[1], q[2], q[6], q[7] = 1.0, trunk, hip, knee  # left leg swings
    marks = np.asarray(plant.landmarks(q))
    np.testing.assert_allclose(marks[:, 4] - marks[:, 0], target, atol=1e-14)


def test_pelvis_state_relative_to_stance_ankle():
    plant = GaitPlant()
    rng = np.random.default_rng(1)
    q = np.r_[0.3, 0.95, rng.normal(0, 0.2, 7)]
    v = rng.normal(0, 1, 9)
    xp, yp, vxp, vyp = pelvis_relative_state(plant, np.r_[q, v], "right")
    marks = np.asarray(plant.landmarks(q))
    np.testing.assert_allclose([float(xp), float(yp)], marks[:, 0] - marks[:, 2], atol=1e-14)
    h = 1e-6
    fd = (np.asarray(plant.landmarks(q + h * v)) - np.asarray(plant.landmarks(q - h * v))) / (2 * h)
    np.testing.assert_allclose([float(vxp), float(vyp)], fd[:, 0] - fd[:, 2], rtol=1e-7, atol=1e-9)
    with pytest.raises(MotionIdError, match="stance"):
        pelvis_relative_state(plant, np.r_[q, v], "middle")


def test_bad_settings_are_rejected():
    with pytest.raises(MotionIdError, match="thigh must be a positive number, got -0.4"):
        FootPlacementController(PATH_X, PATH_Y, -0.4, SHANK, LEG)
    with pytest.raises(MotionIdError, match="path_y must be a SwingPath"):
        FootPlacementController(PATH_X, (1.0,), THIGH, SHANK, LEG)
    with pytest.raises(MotionIdError, match="leg_length = 0.3 m is shorter"):
        FootPlacementController(PATH_X, PATH_Y, THIGH, SHANK, 0.3)
