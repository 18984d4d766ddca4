"""Assembly of global sparse derivative matrices from per-interval blocks.

Each collocation interval depends only on the states at its two nodes and on the controller
parameters. Its residual, Jacobian nonzeros and Hessian-of-the-Lagrangian nonzeros are evaluated
by small CasADi functions mapped over all intervals; this module scatters those nonzeros into
the NLP's global sparse matrices (summing where blocks overlap), with a constant sparse
0/1 matrix so that the scatter is one sparse product inside the CasADi graph.
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np
from scipy import sparse


@dataclass(frozen=True)
class Scatter:
    """Maps a list of triplet values onto the nonzeros of one sparse matrix."""

    sparsity: ca.Sparsity
    matrix: ca.DM  # (nnz, n_triplets) 0/1

    @classmethod
    def from_triplets(cls, nrow: int, ncol: int, rows: np.ndarray, cols: np.ndarray) -> Scatter:
        """Sparsity of the union of ``(rows, cols)`` and the summing scatter matrix."""
        rows = np.asarray(rows, dtype=np.int64)
        cols = np.asarray(cols, dtype=np.int64)
        keys = cols * nrow + rows  # column-major (CSC) order
        unique, inverse = np.unique(keys, return_inverse=True)
        sp = ca.Sparsity.triplet(nrow, ncol, (unique % nrow).tolist(), (unique // nrow).tolist())
        t = rows.size
        a = sparse.csc_matrix((np.ones(t), (inverse, np.arange(t))), shape=(unique.size, t))
        return cls(sp, _dm_from_scipy(a))

    def assemble(self, values: ca.MX) -> ca.MX:
        """Sparse matrix whose nonzeros are the scattered (summed) ``values``."""
        return ca.MX(self.sparsity, ca.mtimes(self.matrix, values))


def _dm_from_scipy(a: sparse.csc_matrix) -> ca.DM:
    a = a.tocsc()
    a.sort_indices()
    sp = ca.Sparsity(a.shape[0], a.shape[1], a.indptr.tolist(), a.indices.tolist())
    return ca.DM(sp, a.data.tolist())
