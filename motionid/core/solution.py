"""The result of one optimization: status and values by name, never raw slices."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


@dataclass(frozen=True)
class Solution:
    """One start of an identification problem, of any family.

    Attributes
    ----------
    status : str
        IPOPT's return status (``"Solve_Succeeded"``, ``"Maximum_Iterations_Exceeded"``, ...),
        or one of motionid's own (:class:`~motionid.core.status.Status`: ``"Exception"`` when
        the run raised, ``"Timeout"``, ``"WorkerDied"``, ``"Stalled"``).
    success : bool
        True when IPOPT reports success (optimal or acceptable point).
    message : str
        Human-readable note (exception text for failed runs).
    iterations : int
        IPOPT iterations.
    seconds : float
        Wall time of the solve [s] (construction excluded).
    objective : float
        What the starts are compared by (infinite for a start that did not succeed):
        standing, the mean squared tracking error [rad^2] over nodes, tracked angles and
        episodes; walking, the NLP's objective (tracking plus regularization).
    parameters : dict of str to float
        Identified controller parameters (SI units) by name.
    initial_parameters : dict of str to float
        The start's parameter guess.
    time : ndarray, shape (N,)
        Node times [s].
    states : ndarray, shape (episodes, N, n_x)
        Optimal state trajectories (SI units).
    state_names : tuple of str
        Names of the state columns.
    rms : dict of str to float
        RMS tracking error per tracked joint [rad] over all episodes.
    seed : int
        Seed of the start.
    extras : dict of str to ndarray
        Trajectories a family has beside the states, by name (walking: ``"torques"``, the
        applied joint torques (N, 6) [N m], and ``"references"``, the swing leg's IK
        reference angles (N, 2) [rad]).
    """

    status: str
    success: bool
    message: str
    iterations: int
    seconds: float
    objective: float
    parameters: dict[str, float]
    initial_parameters: dict[str, float]
    time: np.ndarray = field(repr=False)
    states: np.ndarray = field(repr=False)
    state_names: tuple[str, ...] = ()
    rms: dict[str, float] = field(default_factory=dict)
    seed: int = 0
    extras: dict[str, np.ndarray] = field(default_factory=dict, repr=False)

    @property
    def rms_total(self) -> float:
        """RMS tracking error over all tracked joints [rad] (the root of the mean of the
        squared per-joint RMS); NaN for a start that did not succeed."""
        if not (self.success and self.rms):
            return float("nan")
        return float(np.sqrt(np.mean(np.square(list(self.rms.values())))))

    def trajectory(self, name: str, episode: int = 0) -> np.ndarray:
        """State trajectory by name, e.g. ``"ankle"`` or ``"hip_rate"``."""
        return self.states[episode, :, self.state_names.index(name)]

    def summary(self) -> dict:
        """JSON-ready record of the start (no trajectories)."""
        return {
            "seed": self.seed, "status": self.status, "success": self.success,
            "message": self.message, "objective": _num(self.objective),
            "iterations": self.iterations, "seconds": round(self.seconds, 4),
            "parameters": self.parameters, "initial_parameters": self.initial_parameters,
            "rms": {k: _num(v) for k, v in self.rms.items()},
        }


def rms_by_name(errors: np.ndarray, names: tuple[str, ...]) -> dict[str, float]:
    """RMS of each tracked angle's error [rad] over episodes and nodes, by name, from errors of
    shape ``(episodes, N, len(names))``."""
    return {j: float(np.sqrt(np.mean(errors[:, :, i] ** 2))) for i, j in enumerate(names)}


def _num(v: float) -> float | None:
    return float(v) if np.isfinite(v) else None
