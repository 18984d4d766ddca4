"""The one object that knows where each unknown sits in the NLP's decision vector."""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np


@dataclass(frozen=True)
class Layout:
    """Decision vector ``z = [X_1 / sx, ..., X_M / sx, P / sp]`` (scaled unknowns).

    ``X_e`` is the ``n_x x n_nodes`` state matrix of episode ``e`` (column-major per node),
    ``sx`` the state scale and ``sp`` the parameter scale; nobody else slices ``z``.
    """

    n_x: int
    n_nodes: int
    n_episodes: int
    n_p: int
    state_scale: np.ndarray
    parameter_scale: np.ndarray

    @property
    def n_states_total(self) -> int:
        """Number of state unknowns over all episodes."""
        return self.n_x * self.n_nodes * self.n_episodes

    @property
    def size(self) -> int:
        """Length of ``z``."""
        return self.n_states_total + self.n_p

    # ---- symbolic views ---------------------------------------------------------------------
    def states(self, z: ca.MX, episode: int) -> ca.MX:
        """Physical state matrix ``n_x x n_nodes`` of one episode."""
        block = self.n_x * self.n_nodes
        zs = ca.reshape(z[episode * block:(episode + 1) * block], self.n_x, self.n_nodes)
        return ca.diag(ca.DM(self.state_scale)) @ zs

    def parameters(self, z: ca.MX) -> ca.MX:
        """Physical parameter vector."""
        return z[self.n_states_total:] * ca.DM(self.parameter_scale)

    # ---- numeric packing --------------------------------------------------------------------
    def pack(self, states: np.ndarray, parameters: np.ndarray) -> np.ndarray:
        """``states`` shape ``(n_episodes, n_nodes, n_x)`` and ``parameters`` -> scaled ``z``."""
        s = np.asarray(states, float).reshape(self.n_episodes, self.n_nodes, self.n_x)
        zs = (s / self.state_scale).reshape(-1)
        return np.concatenate([zs, np.asarray(parameters, float) / self.parameter_scale])

    def unpack(self, z: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Scaled ``z`` -> physical states ``(n_episodes, n_nodes, n_x)`` and parameters."""
        z = np.asarray(z, float).ravel()
        s = z[: self.n_states_total].reshape(self.n_episodes, self.n_nodes, self.n_x)
        return s * self.state_scale, z[self.n_states_total:] * self.parameter_scale

    def bounds(self, state_lower: np.ndarray, state_upper: np.ndarray,
               p_lower: np.ndarray, p_upper: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Scaled bounds on ``z`` from per-state and per-parameter physical bounds."""
        lo_s = np.tile(np.asarray(state_lower, float), (self.n_episodes, self.n_nodes, 1))
        hi_s = np.tile(np.asarray(state_upper, float), (self.n_episodes, self.n_nodes, 1))
        return self.pack(lo_s, p_lower), self.pack(hi_s, p_upper)
