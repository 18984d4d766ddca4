"""The one object that knows where each unknown sits in the NLP's decision vector."""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np


@dataclass(frozen=True)
class Layout:
    """Decision vector ``z = [X_1 / sx, ..., X_M / sx, P / sp]`` (scaled unknowns).

    ``X_e`` is the ``n_w x n_nodes`` matrix of the per-node unknowns of episode ``e``
    (column-major per node): the ``n_x`` states and, for families that have them, ``n_extra``
    further unknowns per node (walking's open-loop torques and reference angles). ``sx`` is
    their scale (length ``n_w``) and ``sp`` the parameter scale; nobody else slices ``z``.
    """

    n_x: int
    n_nodes: int
    n_episodes: int
    n_p: int
    state_scale: np.ndarray
    parameter_scale: np.ndarray
    n_extra: int = 0

    def __post_init__(self) -> None:
        if np.shape(self.state_scale) != (self.n_w,):
            raise ValueError(f"Layout: state_scale needs {self.n_w} entries (n_x + n_extra), "
                             f"got shape {np.shape(self.state_scale)}")

    @property
    def n_w(self) -> int:
        """Unknowns per node: states, then the family's extra unknowns."""
        return self.n_x + self.n_extra

    @property
    def n_states_total(self) -> int:
        """Number of per-node unknowns over all nodes and episodes."""
        return self.n_w * self.n_nodes * self.n_episodes

    @property
    def size(self) -> int:
        """Length of ``z``."""
        return self.n_states_total + self.n_p

    # ---- symbolic views ---------------------------------------------------------------------
    def scaled_nodes(self, z: ca.MX, episode: int = 0) -> ca.MX:
        """Scaled ``n_w x n_nodes`` matrix of the per-node unknowns of one episode."""
        block = self.n_w * self.n_nodes
        return ca.reshape(z[episode * block:(episode + 1) * block], self.n_w, self.n_nodes)

    def states(self, z: ca.MX, episode: int) -> ca.MX:
        """Physical ``n_w x n_nodes`` matrix of the per-node unknowns of one episode."""
        return ca.diag(ca.DM(self.state_scale)) @ self.scaled_nodes(z, episode)

    def scaled_parameters(self, z: ca.MX) -> ca.MX:
        """Scaled parameter vector (``P / sp``)."""
        return z[self.n_states_total:]

    def parameters(self, z: ca.MX) -> ca.MX:
        """Physical parameter vector."""
        return self.scaled_parameters(z) * ca.DM(self.parameter_scale)

    # ---- numeric packing --------------------------------------------------------------------
    def pack(self, states: np.ndarray, parameters: np.ndarray) -> np.ndarray:
        """``states`` shape ``(n_episodes, n_nodes, n_w)`` and ``parameters`` -> scaled ``z``."""
        s = np.asarray(states, float).reshape(self.n_episodes, self.n_nodes, self.n_w)
        zs = (s / self.state_scale).reshape(-1)
        return np.concatenate([zs, np.asarray(parameters, float) / self.parameter_scale])

    def unpack(self, z: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Scaled ``z`` -> physical per-node unknowns ``(n_episodes, n_nodes, n_w)`` and
        parameters."""
        z = np.asarray(z, float).ravel()
        s = z[: self.n_states_total].reshape(self.n_episodes, self.n_nodes, self.n_w)
        return s * self.state_scale, z[self.n_states_total:] * self.parameter_scale

    def bounds(self, state_lower: np.ndarray, state_upper: np.ndarray,
               p_lower: np.ndarray, p_upper: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Scaled bounds on ``z`` from per-node-unknown (length ``n_w``, or shaped like the
        unknowns) and per-parameter physical bounds."""
        shape = (self.n_episodes, self.n_nodes, self.n_w)
        lo_s = np.broadcast_to(np.asarray(state_lower, float), shape)
        hi_s = np.broadcast_to(np.asarray(state_upper, float), shape)
        return self.pack(lo_s, p_lower), self.pack(hi_s, p_upper)

    def fix_parameters(self, lower: np.ndarray, upper: np.ndarray, parameters: np.ndarray
                       ) -> tuple[np.ndarray, np.ndarray]:
        """Copies of the scaled bounds ``lower``, ``upper`` on ``z`` with the parameters held
        at ``parameters`` (physical)."""
        lo, hi = np.array(lower, dtype=float), np.array(upper, dtype=float)
        lo[self.n_states_total:] = hi[self.n_states_total:] = (
            np.asarray(parameters, dtype=float) / self.parameter_scale)
        return lo, hi
