"""SharedNodeSum against the plain scatter of one triplet per entry and interval."""

import casadi as ca
import numpy as np
import pytest

from motionid.core.assembly import SharedNodeSum


def naive(rows_v, cols_v, y, n_x, lags, n_nodes, n_episodes, n_states_v):
    """Dense global matrix: every entry of every interval added at its global position."""
    n_states = n_episodes * n_nodes * n_x
    n_p = int(max(cols_v.max() - n_states_v + 1, 0))
    out = np.zeros((n_states + n_p, n_states + n_p))
    per = n_nodes - 1 - lags

    def glob(i, e, k):
        if i < n_states_v:
            slot, c = divmod(i, n_x)
            return e * n_nodes * n_x + (k + slot) * n_x + c
        return n_states + i - n_states_v

    for q in range(n_episodes * per):
        e, k = divmod(q, per)  # k = interval - lags within the episode
        for t, (r, c) in enumerate(zip(rows_v, cols_v, strict=True)):
            out[glob(r, e, k), glob(c, e, k)] += y[t, q]
    return out


@pytest.mark.parametrize("lags,episodes", [(0, 1), (3, 1), (2, 2)])
def test_shared_node_sum_equals_the_triplet_scatter(lags, episodes):
    rng = np.random.default_rng(lags + 10 * episodes)
    n_x, n_nodes, n_p = 2, 9, 3
    n_sv = (lags + 2) * n_x
    nv = n_sv + n_p
    pairs = [(r, c) for r in range(n_sv) for c in range(r, nv) if rng.uniform() < 0.6]
    rows_v = np.array([p[0] for p in pairs])
    cols_v = np.array([p[1] for p in pairs])
    ns = SharedNodeSum.build(rows_v, cols_v, n_x, lags, n_nodes, episodes, n_sv)

    # the interval function: its entries are inputs here, one column per interval
    ent = ca.SX.sym("e", rows_v.size)
    f = ca.Function("f", [ent], ns.slot_outputs([ent[i] for i in range(rows_v.size)]))
    n_int = episodes * (n_nodes - 1 - lags)
    Y = ca.MX.sym("Y", rows_v.size, n_int)
    g = ca.Function("g", [Y], [ns.values(f.map(n_int)(Y))])
    y = rng.normal(size=(rows_v.size, n_int))
    vals = np.asarray(g(y)).ravel()

    ours = np.zeros_like(naive(rows_v, cols_v, y, n_x, lags, n_nodes, episodes, n_sv))
    np.add.at(ours, (ns.rows, ns.cols), vals)
    ref = naive(rows_v, cols_v, y, n_x, lags, n_nodes, episodes, n_sv)
    np.testing.assert_allclose(ours, ref, rtol=1e-12, atol=1e-12)
    # each global entry appears once, and only where some interval puts something
    assert len(set(zip(ns.rows.tolist(), ns.cols.tolist(), strict=True))) == ns.rows.size
    assert np.all(ns.rows <= ns.cols)


def test_shared_node_sum_rejects_a_parameter_row_or_a_lower_entry():
    with pytest.raises(ValueError, match="upper-triangle entries with a state row"):
        SharedNodeSum.build(np.array([5]), np.array([5]), 2, 0, 5, 1, 4)
    with pytest.raises(ValueError, match="upper-triangle entries with a state row"):
        SharedNodeSum.build(np.array([2]), np.array([1]), 2, 0, 5, 1, 4)
