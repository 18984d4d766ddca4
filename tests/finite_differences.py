"""Central finite differences of a function of a vector, column by column (for the tests of
assembled derivatives)."""

from __future__ import annotations

import numpy as np


def fd_columns(fun, z: np.ndarray, cols, eps: float = 1e-6) -> np.ndarray:
    """Columns ``cols`` of the Jacobian of ``fun`` (any vector- or matrix-valued function,
    flattened) at ``z`` by central differences of step ``eps``."""
    out = []
    for i in cols:
        dz = np.zeros_like(z)
        dz[i] = eps
        out.append((np.asarray(fun(z + dz)).ravel() - np.asarray(fun(z - dz)).ravel()) / (2 * eps))
    return np.column_stack(out)
