"""Local stability of an identified closed loop: equilibrium and eigenvalues.

The grid-based practical-stability evaluation of the source (SPEC §5) builds on these pieces.
"""

from __future__ import annotations

import casadi as ca
import numpy as np

from motionid.controllers.base import Controller
from motionid.errors import MotionIdError
from motionid.plants.base import Plant


def _closed_loop(plant: Plant, controller: Controller) -> tuple[ca.Function, ca.Function]:
    x = ca.SX.sym("x", plant.n_x)
    p = ca.SX.sym("p", controller.n_p)
    xdot = plant.forward(x, controller.torque(x, p), ca.DM.zeros(len(plant.input_names)))
    return ca.Function("f", [x, p], [xdot]), ca.Function("A", [x, p], [ca.jacobian(xdot, x)])


def equilibrium(plant: Plant, controller: Controller, parameters, guess=None,
                tol: float = 1e-12) -> np.ndarray:
    """Static equilibrium ``x*`` (zero rates, platform at rest) near ``guess`` (default upright).

    Solved by Newton's method on the accelerations; raises :class:`MotionIdError` when it
    does not converge.
    """
    p = controller.check_parameters(parameters)
    f, jac = _closed_loop(plant, controller)
    nq = plant.n_q
    x = np.zeros(plant.n_x) if guess is None else np.asarray(guess, float).copy()
    x[nq:] = 0.0
    for _ in range(50):
        acc = np.asarray(f(x, p)).ravel()[nq:]
        if np.max(np.abs(acc)) < tol:
            return x
        j = np.asarray(jac(x, p))[nq:, :nq]
        x[:nq] -= np.linalg.solve(j, acc)
    raise MotionIdError(f"no static equilibrium found near {guess} for {controller.as_dict(p)}")


def upright_eigenvalues(plant: Plant, controller: Controller, parameters) -> np.ndarray:
    """Eigenvalues [1/s] of the closed loop linearized at its equilibrium near upright,
    sorted by decreasing imaginary part, then by real part (as in the source's Tables XV-XVI).
    """
    p = controller.check_parameters(parameters)
    x_eq = equilibrium(plant, controller, p)
    _, jac = _closed_loop(plant, controller)
    ev = np.linalg.eigvals(np.asarray(jac(x_eq, p)))
    return np.array(sorted(ev, key=lambda z: (-z.imag, z.real)))
