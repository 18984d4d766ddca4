"""Eigenvalues at upright against the source's Tables XV-XVI (column DET)."""

import numpy as np

from motionid.controllers import FPD, PD
from motionid.standing.stability import equilibrium, upright_eigenvalues

# Source gains (Tables XIII-XIV, DET) and the eigenvalues printed for them (XV-XVI, DET)
PD_DET = [883.80, 18.33, 222.05, 8.99, 0.0014, -0.0005]
PD_EIG = [-2.344 + 8.717j, -2.344 - 8.717j, -0.987, 0.715]
FPD_DET = [341.49, 412.23, 68.84, 47.65, -105.74, 364.04, 19.93, 23.44, -0.0005, -0.0052]
FPD_EIG = [-2.097 + 8.550j, -2.097 - 8.550j, -1.020, -0.053]


def close(ours, ref, tol):
    ours = sorted(ours, key=lambda z: (round(z.imag, 6), z.real))
    ref = sorted(np.asarray(ref, complex), key=lambda z: (round(z.imag, 6), z.real))
    return np.max(np.abs(np.array(ours) - np.array(ref))) <= tol


def test_pd_det_eigenvalues_match_table_xv_with_one_unstable_real_root(plant):
    ev = upright_eigenvalues(plant, PD(), PD_DET)
    assert close(ev, PD_EIG, 0.02), ev
    assert np.sum(ev.real > 0) == 1 and abs(ev[ev.real > 0][0].imag) < 1e-12


def test_fpd_det_eigenvalues_match_table_xvi(plant):
    ev = upright_eigenvalues(plant, FPD(), FPD_DET)
    assert close(ev, FPD_EIG, 0.02), ev
    assert np.all(ev.real < 0)


def test_equilibrium_balances_gravity_and_controller(plant):
    p = np.array(PD_DET)
    x = equilibrium(plant, PD(), p)
    assert np.all(x[2:] == 0)
    tau = PD().evaluate(x, p)
    grav = np.asarray(plant.bias(x[:2], np.zeros(2), 0.0)).ravel()
    np.testing.assert_allclose(tau, grav, atol=1e-9)
