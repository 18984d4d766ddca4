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


def inverse_dynamics_torques(plant: GaitPlant, states: np.ndarray, belt_velocity: np.ndarray,
                             h: float) -> np.ndarray:
    """The six joint torques [N m] that satisfy the joint rows of the backward-Euler dynamics
    at each node for the given states (N x 18) and belt velocity [m/s]; node 0 gets zero.

    The joint torques enter only their own joint's row of the generalized forces, so this is
    the joint rows of the residual with zero torque. The pelvis and trunk rows stay as they
    are: only a trajectory optimization can make them hold."""
    x, xp = ca.SX.sym("x", 2 * NQ), ca.SX.sym("xp", 2 * NQ)
    u = ca.SX.sym("u")
    r = plant.residual(x, (x - xp) / h, ca.DM.zeros(6), u)[NQ + 3:2 * NQ]
    f = ca.Function("id_torques", [x, xp, u], [r]).map(len(states) - 1)
    s = np.asarray(states, dtype=float)
    tau = np.asarray(f(s[1:].T, s[:-1].T, np.asarray(belt_velocity, dtype=float)[1:][None])).T
    return np.vstack([np.zeros((1, 6)), tau])
