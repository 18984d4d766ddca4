"""Assembly of global sparse derivative matrices from per-interval blocks.

Each collocation interval depends only on the unknowns of a few nodes and on the controller
parameters. Its residual, Jacobian nonzeros and Hessian-of-the-Lagrangian nonzeros are evaluated
by small CasADi functions mapped over all intervals; this module scatters those nonzeros into
the NLP's global sparse matrices (summing where blocks overlap), with a constant sparse
0/1 matrix so that the scatter is one sparse product inside the CasADi graph.
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np


@dataclass(frozen=True)
class Scatter:
    """Maps a list of triplet values onto the nonzeros of one sparse matrix."""

    sparsity: ca.Sparsity
    matrix: ca.DM  # (nnz, n_triplets) 0/1

    @classmethod
    def from_triplets(cls, nrow: int, ncol: int, rows: np.ndarray, cols: np.ndarray,
                      factors: np.ndarray | None = None) -> Scatter:
        """Sparsity of the union of ``(rows, cols)`` and the summing scatter matrix; each
        triplet's value is multiplied by its ``factor`` (default 1)."""
        rows = np.asarray(rows, dtype=np.int64)
        cols = np.asarray(cols, dtype=np.int64)
        keys = cols * nrow + rows  # column-major (CSC) order
        unique, inverse = np.unique(keys, return_inverse=True)
        sp = ca.Sparsity.triplet(nrow, ncol, (unique % nrow).tolist(), (unique // nrow).tolist())
        t = rows.size
        w = np.ones(t) if factors is None else np.asarray(factors, dtype=float)
        # one entry per column (triplet j goes to nonzero inverse[j]): its CSC layout directly
        scatter = ca.Sparsity(unique.size, t, list(range(t + 1)), inverse.ravel().tolist())
        return cls(sp, ca.DM(scatter, w.tolist()))

    def assemble(self, values: ca.MX) -> ca.MX:
        """Sparse matrix whose nonzeros are the scattered (summed) ``values``."""
        return ca.MX(self.sparsity, ca.mtimes(self.matrix, values))


def upper_triplets(local_rows: np.ndarray, local_cols: np.ndarray, rows: np.ndarray,
                   cols: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Global upper-triangle positions and factors of local upper-triangle Hessian entries
    ``(local_rows, local_cols)`` whose local unknowns map to the global ``rows``, ``cols``
    (several local unknowns may map to one global one): an entry that lands below the diagonal
    is mirrored, and an off-diagonal local entry that lands on the diagonal counts twice (it
    stands for both of its orders)."""
    rows, cols = np.asarray(rows, dtype=np.int64), np.asarray(cols, dtype=np.int64)
    twice = (np.asarray(local_rows) != np.asarray(local_cols)) & (rows == cols)
    return np.minimum(rows, cols), np.maximum(rows, cols), np.where(twice, 2.0, 1.0)


@dataclass(frozen=True)
class SharedNodeSum:
    """Sums the state-row entries of per-interval Hessian blocks over the intervals that share
    a node, by shifting whole blocks instead of scattering one triplet per entry and interval.

    An interval ``k`` of episode ``e`` sees the nodes ``k - L ... k + 1`` ("slots" ``0 ...
    L + 1``) and the parameters. Its Hessian entry in row (slot ``i``, state ``a``) and column
    (slot ``i + d``, state ``b``) or (parameter ``j``) lands in the global Hessian at row (node
    ``n = k - L + i``, state ``a``): the entry's *key* ``(a, d, b)`` or ``(a, j)`` does not
    depend on ``k``. The interval function returns, for each slot ``i``, a dense column over
    the keys (:meth:`slot_outputs`, zero for keys the slot lacks); mapped over the intervals
    this is a keys x intervals matrix, which shifted by ``i`` columns (dense zero blocks) is the
    slot's share of the keys x nodes matrix ``G``; ``G`` is the sum of the shifted matrices (a
    few dense additions), and its entries at :attr:`valid` are the global entries at
    :attr:`rows`, :attr:`cols`.

    Measured on the NNTD, 100 s of data (``transcribe`` then the Hessian function, 2026-12-13):
    construction 73 s and 9.6 GB peak RSS with one scatter triplet per entry and interval (26.9
    million) against 18 s and 1.8 GB this way, and 1.34 s against 0.89 s per evaluation.
    """

    rows: np.ndarray
    cols: np.ndarray
    slot_keys: tuple[np.ndarray, ...]  # per slot: key row of each of its entries
    slot_entries: tuple[np.ndarray, ...]  # per slot: the entries (indices into the input)
    slots: tuple[int, ...]
    n_keys: int
    n_nodes: int
    n_episodes: int
    per_episode: int
    valid: np.ndarray  # column-major positions of the global entries in G

    @classmethod
    def build(cls, rows_v: np.ndarray, cols_v: np.ndarray, n_x: int, lags: int,
              n_nodes: int, n_episodes: int, n_states_v: int) -> SharedNodeSum:
        """From the entries' ``(row, col)`` in one interval's unknowns ``v`` (upper triangle,
        rows in the state slots ``< n_states_v``, parameters after them)."""
        rows_v = np.asarray(rows_v, dtype=np.int64)
        cols_v = np.asarray(cols_v, dtype=np.int64)
        if np.any(rows_v >= n_states_v) or np.any(cols_v < rows_v):
            raise ValueError("SharedNodeSum takes upper-triangle entries with a state row")
        slot, a = np.divmod(rows_v, n_x)
        is_state = cols_v < n_states_v
        d = np.where(is_state, cols_v // n_x - slot, 0)
        b = np.where(is_state, cols_v % n_x, cols_v - n_states_v)
        keys, key_of = np.unique(np.stack([is_state.astype(np.int64), a, d, b], axis=1),
                                 axis=0, return_inverse=True)
        key_of = key_of.ravel()
        n_keys = keys.shape[0]
        N, M, L = n_nodes, n_episodes, lags
        per_ep = N - 1 - L  # intervals with dynamics in each episode
        slots, slot_entries, slot_keys = [], [], []
        valid = np.zeros((n_keys, N), dtype=bool)
        for i in np.unique(slot):
            t = np.flatnonzero(slot == i)
            t = t[np.argsort(key_of[t])]  # one entry per key within a slot
            slots.append(int(i))
            slot_entries.append(t)
            slot_keys.append(key_of[t])
            valid[np.ix_(key_of[t], np.arange(i, i + per_ep))] = True
        col, u = np.nonzero(np.tile(valid, (1, M)).T)  # column-major order of G
        e, n = np.divmod(col, N)
        base = e * n_x * N
        is_s, ka, kd, kb = (keys[u, c] for c in range(4))
        rows = base + n * n_x + ka
        cols = np.where(is_s == 1, base + (n + kd) * n_x + kb, M * n_x * N + kb)
        return cls(rows, cols, tuple(slot_keys), tuple(slot_entries), tuple(slots), n_keys,
                   N, M, per_ep, col * n_keys + u)

    def slot_outputs(self, entries: list) -> list:
        """Per slot, a dense keys x 1 column of the given per-interval entries (the outputs
        of the interval function, in the order of :attr:`slots`)."""
        out = []
        for k, t in zip(self.slot_keys, self.slot_entries, strict=True):
            sp = ca.Sparsity.triplet(self.n_keys, 1, k.tolist(), [0] * k.size)
            out.append(ca.densify(ca.SX(sp, ca.vertcat(*(entries[j] for j in t)))))
        return out

    def values(self, mapped) -> ca.MX:
        """The global entries (at ``rows``, ``cols``) from the mapped slot outputs (each
        keys x intervals, intervals of episode 0 first; one MX when there is one slot, as a
        one-output CasADi function returns it)."""
        mapped = list(mapped) if isinstance(mapped, tuple | list) else [mapped]
        N, per, nk = self.n_nodes, self.per_episode, self.n_keys
        terms = []
        for i, y in zip(self.slots, mapped, strict=True):
            blocks = ca.horzsplit(y, [per * e for e in range(self.n_episodes + 1)])
            parts = []
            for blk in blocks:
                parts += [ca.DM.zeros(nk, i), blk, ca.DM.zeros(nk, N - per - i)]
            terms.append(ca.horzcat(*parts))
        while len(terms) > 1:  # pairwise sum of the dense shifted matrices
            terms = [terms[j] + terms[j + 1] if j + 1 < len(terms) else terms[j]
                     for j in range(0, len(terms), 2)]
        return ca.vec(terms[0])[self.valid.tolist()]


@dataclass(frozen=True)
class IntervalKind:
    """One kind of per-interval block, mapped over the ``K`` intervals of that kind.

    An interval sees a short vector ``v`` of local unknowns (a few nodes' unknowns, the
    parameters it touches) and a few numbers ``d`` of its own (belt velocity, times). Its
    residual rows, their exact Jacobian nonzeros and the upper-triangle nonzeros of the exact
    Hessian of ``lam_f * objective + lam' residual`` with respect to ``v`` are small SX
    functions mapped over the intervals; :attr:`index` says where each local unknown sits in
    the decision vector ``z`` (several local unknowns may be one global one).

    Attributes
    ----------
    residual, jacobian, hessian : casadi.Function
        Mapped over the intervals: ``(V, D) -> rows x K``, ``(V, D) -> nnz x K`` and
        ``(V, D, LAM, LAM_F) -> nnz_h x K``.
    index : ndarray of int, shape (len(v), K)
    data : ndarray, shape (len(d), K)
    jac_rows, jac_cols, hess_rows, hess_cols : ndarray of int
        Local positions of the Jacobian and Hessian nonzeros.
    """

    residual: ca.Function
    jacobian: ca.Function
    hessian: ca.Function
    index: np.ndarray
    data: np.ndarray
    jac_rows: np.ndarray
    jac_cols: np.ndarray
    hess_rows: np.ndarray
    hess_cols: np.ndarray

    @classmethod
    def build(cls, name: str, v: ca.SX, d: ca.SX, residual: ca.SX, index: np.ndarray,
              data: np.ndarray, objective: ca.SX | None = None) -> IntervalKind:
        """The mapped functions of ``residual`` (and of the interval's ``objective`` terms,
        a scalar SX, where it has any) in the symbols ``v``, ``d``."""
        index = np.asarray(index, dtype=np.int64)
        data = np.asarray(data, dtype=float).reshape(d.numel(), index.shape[1])
        lam, lam_f = ca.SX.sym("lam", residual.numel()), ca.SX.sym("lam_f")
        lagrangian = ca.dot(lam, residual) + (0 if objective is None else lam_f * objective)
        jac = ca.jacobian(residual, v)
        hess = ca.triu(ca.hessian(lagrangian, v)[0])
        jr, jc = (np.asarray(t, dtype=np.int64) for t in jac.sparsity().get_triplet())
        hr, hc = (np.asarray(t, dtype=np.int64) for t in hess.sparsity().get_triplet())
        k, opts = index.shape[1], {"cse": True}
        return cls(
            residual=ca.Function(f"{name}_residual", [v, d], [residual], opts).map(k),
            jacobian=ca.Function(f"{name}_jac", [v, d], [_nonzeros(jac)], opts).map(k),
            hessian=ca.Function(f"{name}_hess", [v, d, lam, lam_f], [_nonzeros(hess)],
                                opts).map(k),
            index=index, data=data, jac_rows=jr, jac_cols=jc, hess_rows=hr, hess_cols=hc)

    @property
    def n_intervals(self) -> int:
        """Intervals of this kind, ``K``."""
        return int(self.index.shape[1])

    @property
    def n_rows(self) -> int:
        """Residual rows of one interval."""
        return int(self.residual.size1_out(0))

    def local(self, z: ca.MX) -> tuple[ca.MX, ca.DM]:
        """The local unknowns of every interval (``len(v) x K``) gathered from ``z``, and the
        intervals' data."""
        V = ca.reshape(z[self.index.ravel(order="F").tolist()], self.index.shape[0],
                       self.n_intervals)
        return V, ca.DM(self.data)

    def jacobian_triplets(self, first_row: int) -> tuple[np.ndarray, np.ndarray]:
        """Global rows and columns of the mapped Jacobian nonzeros (interval after interval),
        the kind's residual rows starting at constraint ``first_row``."""
        k = np.repeat(np.arange(self.n_intervals), self.jac_rows.size)
        rows = first_row + k * self.n_rows + np.tile(self.jac_rows, self.n_intervals)
        return rows, self.index[np.tile(self.jac_cols, self.n_intervals), k]

    def hessian_triplets(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Global upper-triangle rows, columns and factors (:func:`upper_triplets`) of the
        mapped Hessian nonzeros."""
        k = np.repeat(np.arange(self.n_intervals), self.hess_rows.size)
        lr = np.tile(self.hess_rows, self.n_intervals)
        lc = np.tile(self.hess_cols, self.n_intervals)
        return upper_triplets(lr, lc, self.index[lr, k], self.index[lc, k])


def _nonzeros(m: ca.SX) -> ca.SX:
    nz = m.nonzeros()
    return ca.vertcat(*nz) if nz else ca.SX.zeros(0, 1)


@dataclass(frozen=True)
class AssembledBlocks:
    """The constraints and the exact sparse derivatives of an NLP made of interval kinds.

    Attributes
    ----------
    constraints : MX
        The kinds' residual rows, kind after kind, interval after interval.
    jacobian : MX
        Their sparse Jacobian in ``z``.
    hessian : MX
        The upper triangle of the Hessian of ``lam_f * f + lam_g' g`` in ``z``.
    """

    constraints: ca.MX
    jacobian: ca.MX
    hessian: ca.MX


def assemble_blocks(kinds: list[IntervalKind], z: ca.MX, lam_f: ca.MX, lam_g: ca.MX,
                    constant_hessian: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None
                    ) -> AssembledBlocks:
    """Scatter the kinds' residuals, Jacobian and Hessian nonzeros into the NLP's global
    sparse matrices over the decision vector ``z``.

    ``constant_hessian`` holds upper-triangle ``(rows, cols, values)`` of objective terms
    outside the kinds whose Hessian is constant, per unit ``lam_f``.
    """
    n = int(z.numel())
    g, jac_t, jac_v, hess_t, hess_v = [], [], [], [], []
    first = 0
    for kind in kinds:
        V, D = kind.local(z)
        K, m = kind.n_intervals, kind.n_rows
        g.append(ca.vec(kind.residual(V, D)))
        jac_t.append(kind.jacobian_triplets(first))
        jac_v.append(ca.vec(kind.jacobian(V, D)))
        hess_t.append(kind.hessian_triplets())
        lam = ca.reshape(lam_g[first:first + m * K], m, K)
        hess_v.append(ca.vec(kind.hessian(V, D, lam, ca.repmat(lam_f, 1, K))))
        first += m * K
    if constant_hessian is not None:
        r, c, v = (np.asarray(a) for a in constant_hessian)
        hess_t.append((r, c, np.ones(r.size)))
        hess_v.append(lam_f * ca.DM(np.asarray(v, dtype=float)))
    jr, jc = (np.concatenate(t) for t in zip(*jac_t, strict=True))
    hr, hc, hf = (np.concatenate(t) for t in zip(*hess_t, strict=True))
    jac = Scatter.from_triplets(first, n, jr, jc)
    hess = Scatter.from_triplets(n, n, hr, hc, hf)
    return AssembledBlocks(ca.vertcat(*g), jac.assemble(ca.vertcat(*jac_v)),
                           hess.assemble(ca.vertcat(*hess_v)))
