"""The first guess of a walking trajectory from measured angles alone."""

from __future__ import annotations

import casadi as ca
import numpy as np

from motionid.plants.gait import NQ, GaitPlant


def initial_states(plant: GaitPlant, time: np.ndarray, angles: np.ndarray, sink: float = 0.015
                   ) -> np.ndarray:
    """States (N x 18) from angles alone: pelvis at x = 0, height so that the lowest contact
    point is ``sink`` [m] below the belt; rates by finite differences."""
    qs = ca.SX.sym("q", NQ)
    cf = ca.Function("contact_y", [qs], [plant.contact_points(qs)[1, :]])
    q = np.zeros((len(time), NQ))
    q[:, 2:] = angles
    for k in range(len(time)):
        q[k, 1] = -float(np.min(np.asarray(cf(q[k])))) - sink
    v = np.gradient(q, np.asarray(time, dtype=float), axis=0)
    return np.c_[q, v]

