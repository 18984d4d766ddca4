"""The NLP's exact sparse derivatives against finite differences and against CasADi's own AD."""

import casadi as ca
import numpy as np
import pytest

from motionid.controllers import make_controller
from motionid.problem import IdentificationProblem
from motionid.solver import SolverOptions
from motionid.transcription.nlp import transcribe


def small_problem(recording, plant, controller, scheme, episodes):
    rec = recording.window(170.0, 170.4).filtered(6.0)
    return IdentificationProblem.from_recording(
        rec, plant, controller, scheme=scheme, episodes=episodes, process_noise=0.25
    )


def random_point(tp, rng):
    """Within the bounds; unbounded unknowns (a lifted law's) of order 0.3."""
    lo, hi = tp.z_lower, tp.z_upper
    free = ~(np.isfinite(lo) & np.isfinite(hi))
    z = np.where(free, 0.0, lo) + np.where(free, 0.0, hi - lo) * rng.uniform(0.2, 0.8, lo.size)
    return np.where(free, rng.normal(0.0, 0.3, lo.size), z)


CASES = [("midpoint", 1, "fpd", False), ("backward-euler", 2, "pd", False),
         ("midpoint", 1, "fpdtd", False), ("backward-euler", 2, "lsctd", False),
         ("midpoint", 1, "nn", False), ("midpoint", 1, "nntd", False),
         ("midpoint", 2, "table", False), ("midpoint", 1, "nntd", True),
         ("backward-euler", 2, "nn", True)]


@pytest.fixture(scope="module", params=CASES,
                ids=["-".join(map(str, c[:3])) + ("-lifted" if c[3] else "") for c in CASES])
def case(request, recording, plant):
    scheme, episodes, name, lift = request.param
    ctrl = make_controller(name)
    tp = transcribe(small_problem(recording, plant, ctrl, scheme, episodes),
                    SolverOptions(lift=lift))
    assert (tp.layout.n_lifted > 0) == lift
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


@pytest.mark.parametrize("name, episodes", [("nntd", 1), ("nn", 2)])
def test_lifted_network_is_the_same_nlp_at_a_consistent_point(recording, plant, name, episodes):
    """With the hidden pre-activations as unknowns set to their values (``initial_guess``),
    the lifted NLP has the unlifted one's objective and dynamic residuals, and its extra
    rows vanish; the Hessian has far fewer nonzeros."""
    ctrl = make_controller(name)
    pb = small_problem(recording, plant, ctrl, "midpoint", episodes)
    plain, lifted = (transcribe(pb, SolverOptions(lift=v)) for v in (False, True))
    p = np.random.default_rng(3).uniform(-1.0, 1.0, ctrl.n_p)
    z0, z1 = plain.initial_guess(p), lifted.initial_guess(p)
    n_a, n_x = ctrl.hidden, plant.n_x
    assert lifted.layout.size == plain.layout.size + lifted.layout.n_lifted
    assert lifted.layout.n_lifted % n_a == 0
    k = lifted.layout.n_lifted // n_a  # intervals with dynamics
    assert float(lifted.functions["objective"](z1)) == pytest.approx(
        float(plain.functions["objective"](z0)), rel=1e-14)
    g0 = np.asarray(plain.functions["constraints"](z0)).ravel()
    g1 = np.asarray(lifted.functions["constraints"](z1)).ravel()
    rows = g1[: k * (n_x + n_a)].reshape(k, n_x + n_a)
    np.testing.assert_allclose(rows[:, :n_x], g0[: k * n_x].reshape(k, n_x), rtol=1e-12,
                               atol=1e-12)
    assert np.abs(rows[:, n_x:]).max() < 1e-14
    np.testing.assert_allclose(g1[k * (n_x + n_a):], g0[k * n_x:], atol=1e-14)  # episode ties
    np.testing.assert_allclose(lifted.layout.unpack(z1)[1], p)
    lam0, lam1 = np.ones(g0.size), np.ones(g1.size)
    nnz = [f.functions["hessian"](z, 1.0, lam).nnz() for f, z, lam in
           ((plain, z0, lam0), (lifted, z1, lam1))]
    assert nnz[1] < nnz[0] / 2
