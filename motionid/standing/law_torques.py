"""The identified law's joint torques along a state trajectory (what a result file stores).

The law is evaluated at every node with the node states as its history: a delayed state
``x(t - d)`` is read from the nodes ``t, t - h, ... t - L h`` by the same cubic-convolution
delay line the optimizer uses (:class:`~motionid.controllers.delay.DelayLine`); before the
first node the first node's state is held. Process noise of a stochastic identification is not
part of the law and not included.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from motionid.controllers.base import Controller
from motionid.controllers.delay import lags_needed


def law_torques(controller: Controller, states: np.ndarray, step: float, parameters: Any
                ) -> np.ndarray:
    """Torques [N m] of ``controller`` with ``parameters`` at each node of ``states``.

    Parameters
    ----------
    controller : Controller
        The identified law.
    states : ndarray, shape (N, n_x)
        State trajectory at the nodes (SI units).
    step : float
        Node spacing [s].
    parameters : dict or array
        The law's parameters (SI units).

    Returns
    -------
    ndarray, shape (N, n_tau)
    """
    p = controller.check_parameters(parameters)
    states = np.asarray(states, dtype=float)
    n = states.shape[0]
    lags = lags_needed(controller.max_delay(p), step)
    f = controller.history_function(step, lags, p)
    back = np.clip(np.arange(n)[:, None] - np.arange(lags + 1)[None, :], 0, None)  # (N, L+1)
    history = states[back].transpose(2, 0, 1).reshape(states.shape[1], n * (lags + 1))
    return np.asarray(f.map(n)(history)).T
