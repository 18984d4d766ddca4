"""The NLP's exact sparse derivatives against finite differences and against CasADi's own AD."""

import casadi as ca
import numpy as np
import pytest

from motionid.controllers import make_controller
from motionid.standing.nlp import transcribe
from motionid.standing.problem import IdentificationProblem


def small_problem(recording, plant, controller, scheme, episodes):
    rec = recording.window(170.0, 170.4).filtered(6.0)
    return IdentificationProblem.from_recording(
        rec, plant, controller, scheme=scheme, episodes=episodes, process_noise=0.25
    )


def random_point(tp, rng):
    lo, hi = tp.z_lower, tp.z_upper
    return lo + (hi - lo) * rng.uniform(0.2, 0.8, lo.size)


CASES = [("midpoint", 1, "fpd"), ("backward-euler", 2, "pd"), ("midpoint", 1, "fpdtd"),
         ("backward-euler", 2, "lsctd"), ("midpoint", 1, "nn"), ("midpoint", 1, "nntd"),
         ("midpoint", 2, "table")]


@pytest.fixture(scope="module", params=CASES, ids=["-".join(map(str, c)) for c in CASES])
def case(request, recording, plant):
    scheme, episodes, name = request.param
    ctrl = make_controller(name)
    tp = transcribe(small_problem(recording, plant, ctrl, scheme, episodes))
    return tp, np.random.default_rng(7)


def central_jacobian(fun, z, eps=1e-6):
    cols = []
    for i in range(z.size):
        dz = np.zeros_like(z)
        dz[i] = eps
        cols.append((fun(z + dz) - fun(z - dz)) / (2 * eps))
    return np.column_stack(cols)


def test_gradient_matches_finite_differences(case):
    tp, rng = case
    z = random_point(tp, rng)
    f = tp.functions["objective"]
    grad = np.asarray(tp.functions["gradient"](z)).ravel()
    fd = central_jacobian(lambda x: np.atleast_1d(float(f(x))), z).ravel()
    np.testing.assert_allclose(grad, fd, rtol=1e-5, atol=1e-6 * np.abs(grad).max())


def test_constraint_jacobian_matches_finite_differences(case):
    tp, rng = case
    z = random_point(tp, rng)
    g = tp.functions["constraints"]
    jac = np.asarray(ca.densify(tp.functions["jacobian"](z)))
    fd = central_jacobian(lambda x: np.asarray(g(x)).ravel(), z)
    scale = np.abs(jac).max()
    np.testing.assert_allclose(jac, fd, rtol=1e-5, atol=1e-6 * scale)


def test_jacobian_sparsity_holds_every_nonzero(case):
    tp, rng = case
    z = random_point(tp, rng)
    g = tp.functions["constraints"]
    sp = tp.functions["jacobian"].sparsity_out(0)
    mask = np.zeros(sp.shape, dtype=bool)
    r, c = sp.get_triplet()
    mask[r, c] = True
    fd = central_jacobian(lambda x: np.asarray(g(x)).ravel(), z)
    assert np.abs(fd[~mask]).max() < 1e-6


def test_hessian_of_lagrangian_matches_finite_differences_and_casadi_ad(case):
    tp, rng = case
    z = random_point(tp, rng)
    m = tp.n_constraints
    lam_g = rng.normal(size=m)
    lam_f = 0.7
    hess = np.asarray(ca.densify(tp.functions["hessian"](z, lam_f, lam_g)))
    assert np.allclose(np.tril(hess, -1), 0.0)  # upper triangle, as IPOPT takes it
    full = np.triu(hess) + np.triu(hess, 1).T

    grad_f, jac = tp.functions["gradient"], tp.functions["jacobian"]

    def grad_lagrangian(x):
        return lam_f * np.asarray(grad_f(x)).ravel() + np.asarray(
            ca.densify(jac(x))).T @ lam_g

    fd = central_jacobian(grad_lagrangian, z, eps=1e-5)
    scale = np.abs(full).max()
    np.testing.assert_allclose(full, fd, rtol=1e-4, atol=1e-6 * scale)

    # independent path: CasADi's automatic Hessian of the whole Lagrangian expression
    zs = ca.MX.sym("z", z.size)
    lf, lg = ca.MX.sym("lf"), ca.MX.sym("lg", m)
    lag = lf * tp.functions["objective"](zs) + ca.dot(lg, tp.functions["constraints"](zs))
    h_ad = ca.Function("h", [zs, lf, lg], [ca.hessian(lag, zs)[0]])
    np.testing.assert_allclose(full, np.asarray(ca.densify(h_ad(z, lam_f, lam_g))),
                               rtol=1e-9, atol=1e-9 * scale)
