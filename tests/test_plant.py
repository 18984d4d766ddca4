"""Equations of motion of the standing plant: energy conservation and the printed terms."""

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from motionid.plants import SegmentParameters, StandingPlant

SEG = SegmentParameters(0.8435298, 0.466472, 0.3290546, 22.69867, 48.42852, 1.716471, 3.29194)
G = 9.81


@pytest.fixture(scope="module")
def plant():
    return StandingPlant(SEG)


def printed_terms(q, a):
    """M, gravity and base terms as printed in SPEC §2 (independent of the derivation)."""
    ta, th = q
    s = SEG
    m11 = s.i_leg + s.i_trunk + s.m_leg * s.d_leg**2 + s.m_trunk * (
        s.d_trunk**2 + 2 * s.d_trunk * s.l_leg * np.cos(th) + s.l_leg**2)
    m12 = s.i_trunk + s.m_trunk * s.d_trunk * (s.d_trunk + s.l_leg * np.cos(th))
    m22 = s.i_trunk + s.m_trunk * s.d_trunk**2
    grav = np.array([
        -G * (s.m_leg * s.d_leg + s.m_trunk * s.l_leg) * np.sin(ta)
        - G * s.m_trunk * s.d_trunk * np.sin(ta + th),
        -G * s.m_trunk * s.d_trunk * np.sin(ta + th),
    ])
    b = np.array([
        (s.m_leg * s.d_leg + s.m_trunk * s.l_leg) * np.cos(ta) + s.m_trunk * s.d_trunk * np.cos(ta + th),
        s.m_trunk * s.d_trunk * np.cos(ta + th),
    ])
    return np.array([[m11, m12], [m12, m22]]), grav, b


@pytest.mark.parametrize("q", [(0.0, 0.0), (0.1, -0.3), (-0.4, 0.8), (1.0, 2.0)])
def test_mass_matrix_gravity_and_base_terms_match_spec(plant, q):
    m_ref, g_ref, b_ref = printed_terms(q, 0.0)
    np.testing.assert_allclose(np.asarray(plant.mass_matrix(np.array(q))), m_ref, rtol=1e-12)
    zero_v = np.zeros(2)
    np.testing.assert_allclose(np.asarray(plant.bias(np.array(q), zero_v, 0.0)).ravel(), g_ref,
                               rtol=1e-12, atol=1e-12)
    # base term enters as -b a with a positive along +x
    a = 1.7
    diff = np.asarray(plant.bias(np.array(q), zero_v, a)).ravel() - g_ref
    np.testing.assert_allclose(diff, -b_ref * a, rtol=1e-12, atol=1e-12)


def test_coriolis_matches_double_pendulum_form(plant):
    """c = m_T d_T l_L sin(th) [-(2 wa wh + wh^2), wa^2] for the relative hip angle."""
    q = np.array([0.2, 0.5])
    v = np.array([0.7, -1.3])
    c = np.asarray(plant.bias(q, v, 0.0)).ravel() - np.asarray(plant.bias(q, 0 * v, 0.0)).ravel()
    k = SEG.m_trunk * SEG.d_trunk * SEG.l_leg * np.sin(q[1])
    np.testing.assert_allclose(c, [-k * (2 * v[0] * v[1] + v[1] ** 2), k * v[0] ** 2], rtol=1e-12)


def test_energy_is_conserved_without_torque_and_perturbation(plant):
    import casadi as ca

    x = ca.SX.sym("x", 4)
    f = ca.Function("f", [x], [plant.forward(x, ca.DM.zeros(2), ca.DM([0.0]))])
    sol = solve_ivp(lambda t, y: np.asarray(f(y)).ravel(), (0, 3.0), [0.3, -0.5, 0.2, 1.0],
                    rtol=1e-11, atol=1e-11, dense_output=True)
    energies = [plant.energy(sol.sol(t)) for t in np.linspace(0, 3.0, 61)]
    swing = np.ptp([sol.sol(t)[0] for t in np.linspace(0, 3.0, 61)])
    assert swing > 0.5  # it really moved
    assert np.ptp(energies) < 1e-7 * abs(energies[0]) + 1e-7


def test_energy_changes_when_platform_accelerates(plant):
    """Sanity of the test above: with a base acceleration the energy is not conserved."""
    import casadi as ca

    x = ca.SX.sym("x", 4)
    f = ca.Function("f", [x], [plant.forward(x, ca.DM.zeros(2), ca.DM([2.0]))])
    sol = solve_ivp(lambda t, y: np.asarray(f(y)).ravel(), (0, 1.0), [0.1, 0.0, 0.0, 0.0],
                    rtol=1e-10, atol=1e-10)
    assert abs(plant.energy(sol.y[:, -1]) - plant.energy(sol.y[:, 0])) > 1.0


def test_forward_backward_accelerating_platform_tips_body_backwards(plant):
    """Platform accelerating towards +x pushes the feet forward: the body leans back (towards
    -x), which is a positive (counter-clockwise) ankle rotation in this convention."""
    import casadi as ca

    acc = np.asarray(plant.forward(ca.DM.zeros(4), ca.DM.zeros(2), ca.DM([1.0]))).ravel()
    assert acc[2] > 0
