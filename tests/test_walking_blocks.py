"""The foot-placement walking NLP assembled from per-interval blocks: its constraints are the
interval functions node by node, its derivatives CasADi's AD and finite differences."""

from __future__ import annotations

from dataclasses import replace

import casadi as ca
import numpy as np
import pytest
from finite_differences import fd_columns

from motionid.bundled import bundled_walk
from motionid.walking.problem import NX, walking_problem
from motionid.walking.transcription import transcribe_walking


@pytest.fixture(scope="module")
def nlp():
    """2 s of the bundled walk (a controlled swing of each kind, double support), every
    objective term weighted, at a random point near the data's states."""
    pb = walking_problem(bundled_walk()[0], window=(0.0, 2.0), smoothness=1e-6, effort=1e-4)
    pb = replace(pb, pelvis_target=np.zeros((pb.n_nodes, 2)) + [0.1, 0.9], pelvis_weight=3.0)
    assert set(pb.schedule.kind[1:]) == {0, 1, 2}
    tw = transcribe_walking(pb)
    rng = np.random.default_rng(5)
    z = tw.layout.pack(tw.data_nodes()[None], 0.5 * (pb.lower + pb.upper))
    z = z + 0.01 * rng.standard_normal(z.size)
    lam = rng.standard_normal(tw.n_constraints)
    cols = np.r_[rng.choice(tw.layout.n_states_total, 50, replace=False),
                 np.arange(tw.layout.n_states_total, z.size)]
    return tw, z, lam, cols


def _node_by_node(tw, z):
    """The constraint rows from the interval functions, one node at a time."""
    pb = tw.problem
    sch, fns, belt = pb.schedule, tw.fns, pb.belt_velocity
    nodes, p = tw.layout.unpack(z)
    w, ps = nodes[0] / tw.layout.state_scale, p / tw.layout.parameter_scale
    ks = np.arange(1, pb.n_nodes)
    rows = []
    for leg, code in (("right", 1), ("left", 2)):
        for k in ks[(sch.kind[ks] == 0) & (sch.tied_leg[ks] == code - 1)]:
            rows.append(fns[f"open_{leg}"](w[k - 1, :NX], w[k], belt[k]))
        for k in ks[sch.kind[ks] == code]:
            rows.append(fns[f"swing_{leg}"](w[k - 1, :NX], w[k], w[k - 1], w[sch.swing_start[k]],
                                            ps, belt[k], sch.swing_time[k],
                                            sch.swing_duration[k]))
    rows.append(fns["tie_right" if sch.tied_leg[0] == 0 else "tie_left"](w[0]))
    return np.concatenate([np.asarray(r).ravel() for r in rows])


def test_constraints_are_the_interval_functions_node_by_node(nlp):
    tw, z, _, _ = nlp
    g = np.asarray(tw.functions["constraints"](z)).ravel()
    assert g.size == tw.n_constraints
    np.testing.assert_allclose(g, _node_by_node(tw, z), rtol=1e-12, atol=1e-12)


def test_gradient_matches_finite_differences(nlp):
    tw, z, _, cols = nlp
    fns = tw.functions
    grad = np.asarray(fns["gradient"](z)).ravel()[cols]
    fd = fd_columns(fns["objective"], z, cols).ravel()
    np.testing.assert_allclose(grad, fd, rtol=1e-5, atol=1e-6 * max(1.0, np.abs(grad).max()))


def test_jacobian_is_casadi_ad_and_matches_finite_differences(nlp):
    tw, z, _, cols = nlp
    fns = tw.functions
    zs = ca.MX.sym("z", z.size)
    ad = ca.Function("jac_ad", [zs], [ca.jacobian(fns["constraints"](zs), zs)])
    jac = np.asarray(ca.densify(fns["jacobian"](z)))
    np.testing.assert_allclose(jac, np.asarray(ca.densify(ad(z))), rtol=1e-12,
                               atol=1e-12 * np.abs(jac).max())
    fd = fd_columns(fns["constraints"], z, cols)
    np.testing.assert_allclose(jac[:, cols], fd, rtol=1e-5, atol=1e-6 * np.abs(jac).max())


def test_lagrangian_hessian_is_casadi_ad_and_matches_finite_differences(nlp):
    """The assembled upper triangle, mirrored, against CasADi's Hessian of ``0.7 f + lam' g``
    and against differences of its exact gradient."""
    tw, z, lam, cols = nlp
    fns = tw.functions
    zs = ca.MX.sym("z", z.size)
    lagrangian = 0.7 * fns["objective"](zs) + ca.dot(ca.DM(lam), fns["constraints"](zs))
    ad = ca.Function("hess_ad", [zs], [ca.hessian(lagrangian, zs)[0]])
    upper = np.asarray(ca.densify(fns["hessian"](z, 0.7, lam)))
    assert np.all(np.tril(upper, -1) == 0)
    hess = upper + np.triu(upper, 1).T
    scale = np.abs(hess).max()
    np.testing.assert_allclose(hess, np.asarray(ca.densify(ad(z))), rtol=1e-10,
                               atol=1e-12 * scale)
    lagrangian_gradient = ca.Function("lag_grad", [zs], [
        0.7 * fns["gradient"](zs) + ca.mtimes(fns["jacobian"](zs).T, ca.DM(lam))])
    fd = fd_columns(lagrangian_gradient, z, cols)
    np.testing.assert_allclose(hess[:, cols], fd, rtol=1e-4, atol=1e-5 * scale)


def test_a_walking_result_has_standard_errors_and_names_the_weakly_determined_gains(nlp):
    """The family's hook into the engine's Laplace approximation: every gain named, finite
    and positive where the fit leaves residuals, and each gain whose standard error exceeds a
    quarter of its value listed as weakly determined (issue 32)."""
    from types import SimpleNamespace

    from motionid.core.uncertainty import WEAK, format_uncertainty

    tw = nlp[0]
    pb = tw.problem
    nodes = tw.data_nodes()
    rng = np.random.default_rng(1)
    states = nodes[:, :NX].copy()
    states[:, 2:9] += 0.01 * rng.standard_normal((pb.n_nodes, 7))
    p = 0.5 * (pb.lower + pb.upper)
    sol = SimpleNamespace(states=states[None],
                          extras={"open_loop_torques": nodes[:, NX:NX + 6],
                                  "references": tw.tied_references(states)},
                          parameters=dict(zip(pb.controller.parameter_names, p, strict=True)))
    u = tw.uncertainty(sol)
    rec = u.record()
    assert list(rec["standard_errors"]) == list(pb.controller.parameter_names)
    free = {n: v for n, v in rec["standard_errors"].items() if v is not None}
    assert free and all(np.isfinite(v) and v > 0 for v in free.values())
    weak = {n for n, v in free.items() if v > WEAK * abs(p[pb.controller.parameter_names.index(n)])}
    assert set(rec["uncertainty"]["weakly_determined"]) == weak
    if weak:
        assert any(line.startswith("weakly determined") for line in format_uncertainty(rec))
