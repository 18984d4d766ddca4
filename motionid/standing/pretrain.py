"""A law pre-trained on the torques a recording implies: a start for the identification.

The torques the recording implies are the plant's inverse dynamics along the measured states,
taken as the collocation takes them: on interval ``k`` the state ``x_e = (1 - w) x_k +
w x_{k+1}`` (``w`` the scheme's weight, 1/2 for the midpoint rule), ``x' = (x_{k+1} - x_k) / h``
and the interval's mean platform acceleration, ``tau_k = M(q_e) v' + bias(q_e, v_e, a_k)`` (the
dynamic rows of :meth:`~motionid.plants.base.Plant.residual` with zero torque). A law that
reproduced them exactly would make the measured states a feasible point of the identification
NLP, with the tracking error zero.

Pre-training fits the law's parameters to these torques by regularized least squares,

``min_p  mean_k,j ((tau_j(x_k; p) - tau_kj) / sigma_j)^2 + regularization * sum((p / s)^2)``

(``sigma_j`` the torques' standard deviation per joint, ``s`` the law's parameter scale), with
the law evaluated as the NLP does (delayed states through the same delay line along the
interval states). For a law linear in its parameters this is linear least squares; for the
networks it is a small nonlinear one, started from the best linear law embedded
(:meth:`~motionid.controllers.neural.NeuralNetwork.embed_fpd`). A Levenberg-Marquardt loop on
the law's torques and their exact Jacobian (CasADi) solves it in seconds (5-8 s for the NN on
100 s of the bundled recording, at a load of 4-7 on 2 cores).

The source (Wang's chapter IV code) pre-trained its NN the same way on its inverse-dynamics
torques and started every random start there, perturbed uniformly by +-1 per weight.
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np

from motionid.controllers.base import Controller
from motionid.controllers.delay import DelayLine, lags_needed
from motionid.errors import MotionIdError
from motionid.standing.problem import IdentificationProblem

#: Default weight of the squared scaled parameters, relative to the mean squared normalized
#: torque error.
REGULARIZATION = 1e-4


@dataclass(frozen=True)
class PretrainedLaw:
    """The outcome of :func:`pretrain`.

    Attributes
    ----------
    parameters : ndarray, shape (n_p,)
        The fitted parameters (SI units), within the problem's bounds.
    rms_torque : ndarray, shape (n_tau,)
        RMS difference between the law's and the implied torques per joint [N m].
    torque_std : ndarray, shape (n_tau,)
        Standard deviation of the implied torques per joint [N m].
    iterations : int
        IPOPT iterations.
    seconds : float
        Wall time of the fit [s].
    """

    parameters: np.ndarray
    rms_torque: np.ndarray
    torque_std: np.ndarray
    iterations: int
    seconds: float


def implied_torques(problem: IdentificationProblem, states: np.ndarray | None = None
                    ) -> tuple[np.ndarray, np.ndarray]:
    """The states the law sees on each interval and the torques the plant needs there.

    Parameters
    ----------
    problem : IdentificationProblem
        The identification problem (its scheme, node spacing, inputs and plant).
    states : ndarray, shape (N, n_x), optional
        Node states [SI]; default the measured ones (``problem.initial_states``).

    Returns
    -------
    evaluated : ndarray, shape (N - 1, n_x)
        The state of each interval (``x_e`` of the module docstring).
    torques : ndarray, shape (N - 1, n_tau)
        The implied joint torques [N m].
    """
    x = np.asarray(problem.initial_states if states is None else states, dtype=float)
    plant = problem.plant
    w = problem.scheme.weight_next
    xe = (1 - w) * x[:-1] + w * x[1:]
    xdot = (x[1:] - x[:-1]) / problem.step
    xs, xd = ca.SX.sym("x", plant.n_x), ca.SX.sym("xd", plant.n_x)
    u = ca.SX.sym("u", problem.inputs.shape[1])
    rows = plant.residual(xs, xd, ca.SX.zeros(plant.n_tau), u)[plant.n_q:]
    f = ca.Function("implied", [xs, xd, u], [rows]).map(xe.shape[0])
    tau = np.asarray(f(xe.T, xdot.T, problem.inputs.T)).T
    return xe, tau


def _law_fit(controller: Controller, xe: np.ndarray, lags: int, step: float) -> ca.Function:
    """The law's torques on the intervals from ``lags`` on and their Jacobian in the
    parameters, ``(tau, dtau/dp) = f(p)``, shapes ``(n_tau, K)`` and ``(n_tau K, n_p)`` with
    the rows interval after interval."""
    nx = controller.n_x
    hist = ca.SX.sym("h", nx, lags + 1)  # column j: the interval state j intervals ago
    p = ca.SX.sym("p", controller.n_p)
    line = DelayLine([hist[:, j] for j in range(lags + 1)], step)
    tau = controller.torque(hist[:, 0], p, line)
    k = np.arange(lags, xe.shape[0])
    back = k[:, None] - np.arange(lags + 1)[None, :]  # (K, L+1)
    H = ca.DM(xe[back].reshape(-1, nx).T)  # interval after interval, each its L + 1 columns
    one = ca.Function("law", [hist, p], [tau, ca.jacobian(tau, p).T]).map(k.size)
    P = ca.MX.sym("P", controller.n_p)
    t, jt = one(H, ca.repmat(P, 1, k.size))
    return ca.Function("law_fit", [P], [t, jt.T])


def _levenberg_marquardt(residual, p0: np.ndarray, lower: np.ndarray, upper: np.ndarray,
                         max_iter: int) -> tuple[np.ndarray, int]:
    """Minimize ``|r(p)|^2`` within bounds (steps projected onto them); ``residual(p)``
    returns ``(r, dr/dp)``. Ends when a step lowers the sum by less than 1e-12 of it."""
    p = np.clip(p0, lower, upper)
    r, J = residual(p)
    cost, mu = r @ r, 1e-3
    for it in range(1, max_iter + 1):
        g, A = J.T @ r, J.T @ J
        while True:
            step = np.linalg.solve(A + mu * np.diag(np.diag(A) + 1e-12), -g)
            q = np.clip(p + step, lower, upper)
            r_new, J_new = residual(q)
            new = r_new @ r_new
            if new <= cost:
                break
            mu *= 10.0
            if mu > 1e12:
                return p, it
        done = cost - new <= 1e-12 * cost
        p, r, J, cost, mu = q, r_new, J_new, new, max(mu / 3.0, 1e-9)
        if done:
            return p, it
    return p, max_iter


def _linear_start(controller: Controller, xe: np.ndarray, tau: np.ndarray,
                  lower: np.ndarray, upper: np.ndarray) -> np.ndarray:
    """The best linear state feedback ``tau = A x + c``, embedded as an FPD law where the law
    contains FPD; else zeros, clipped into the bounds (for a law linear in its parameters any
    start serves)."""
    from motionid.controllers import FPD
    from motionid.standing.nesting import NESTS_IN, embed

    if "fpd" not in NESTS_IN.get(controller.name, ()):
        return np.clip(np.zeros(controller.n_p), lower, upper)
    X = np.column_stack([xe, np.ones(len(xe))])
    coef, *_ = np.linalg.lstsq(X, tau, rcond=None)
    A, c = coef[:4].T, coef[4]
    k = -A  # FPD: tau = k @ [ref - theta, -theta']
    ref = np.linalg.solve(k[:, :2], c)
    return embed(controller, "fpd", FPD().as_dict(np.r_[k.ravel(), ref]))


def fit_law(controller: Controller, states: np.ndarray, torques: np.ndarray, step: float,
            lower: np.ndarray, upper: np.ndarray, regularization: float = REGULARIZATION,
            start: np.ndarray | None = None, max_iter: int = 500) -> PretrainedLaw:
    """Fit a law's parameters to torques along a trajectory by regularized least squares.

    Parameters
    ----------
    controller : Controller
        The law.
    states : ndarray, shape (K, n_x)
        The state the law sees at each of ``K`` equally spaced instants (SI units); delayed
        states are read from the earlier rows, as the NLP does.
    torques : ndarray, shape (K, n_tau)
        The torques to fit [N m]; the first rows that a delay needs as history are not fitted.
    step : float
        Spacing of the instants [s].
    lower, upper : ndarray, shape (n_p,)
        Bounds (SI units).
    regularization : float
        Weight of ``sum((p / scale)^2)`` (dimensionless, >= 0).
    start : ndarray, optional
        Parameters to start from (SI); default the best linear law, embedded (see the module
        docstring).
    max_iter : int
        Levenberg-Marquardt iteration limit.

    Raises
    ------
    MotionIdError
        For a negative regularization or mismatched shapes.
    """
    import time

    if not (np.isfinite(regularization) and regularization >= 0):
        raise MotionIdError(f"pretrain: regularization must be >= 0, got {regularization!r}")
    xe, tau = np.asarray(states, dtype=float), np.asarray(torques, dtype=float)
    if xe.shape[1:] != (controller.n_x,) or tau.shape != (xe.shape[0], controller.n_tau):
        raise MotionIdError(f"pretrain: states {xe.shape} and torques {tau.shape} must be "
                            f"(K, {controller.n_x}) and (K, {controller.n_tau})")
    t0 = time.perf_counter()
    lags = lags_needed(controller.max_delay(upper), step)
    fit = _law_fit(controller, xe, lags, step)
    target = tau[lags:]
    sigma = np.maximum(np.std(target, axis=0), 1e-6)
    scale = controller.scale()
    weight = np.broadcast_to(1.0 / (sigma * np.sqrt(target.size)), target.shape)
    root = np.sqrt(regularization)

    def residual(v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        t, jt = fit(v * scale)
        err = ((np.asarray(t).T - target) * weight).ravel()
        jac = np.asarray(jt) * weight.ravel()[:, None] * scale[None, :]
        return np.r_[err, root * v], np.vstack([jac, root * np.eye(v.size)])

    p0 = (_linear_start(controller, xe, tau, lower, upper) if start is None
          else controller.check_parameters(start))
    v, iterations = _levenberg_marquardt(residual, p0 / scale, lower / scale, upper / scale,
                                         max_iter)
    p = v * scale
    t, _ = fit(p)
    return PretrainedLaw(parameters=p,
                         rms_torque=np.sqrt(np.mean((np.asarray(t).T - target) ** 2, axis=0)),
                         torque_std=sigma, iterations=iterations,
                         seconds=time.perf_counter() - t0)


def pretrain(problem: IdentificationProblem, regularization: float = REGULARIZATION,
             max_iter: int = 500) -> PretrainedLaw:
    """``problem.controller`` fitted (:func:`fit_law`, within the problem's bounds) to the
    torques the measured states imply (:func:`implied_torques`)."""
    xe, tau = implied_torques(problem)
    return fit_law(problem.controller, xe, tau, problem.step, problem.lower, problem.upper,
                   regularization, max_iter=max_iter)


def around_pretrained(problem: IdentificationProblem, spread: float, band: float | None = None,
                      user_bounds: tuple[str, ...] = (),
                      regularization: float = REGULARIZATION
                      ) -> tuple[IdentificationProblem, tuple[np.ndarray, np.ndarray], PretrainedLaw]:
    """The problem and the random starts' centre and spread for starts around the pre-trained
    law.

    Parameters
    ----------
    problem : IdentificationProblem
        The identification problem.
    spread : float
        Random starts are uniform within ``+-spread * unit`` of the pre-trained parameters
        (``unit`` the law's :meth:`~motionid.controllers.base.Law.perturbation_scale`: for the
        networks the source's units of each weight).
    band : float, optional
        With a value, the bounds become ``+-band * unit`` around the pre-trained parameters,
        except for the parameters named in ``user_bounds`` (bounds the caller gave).
    regularization : float
        See :func:`pretrain`.

    Returns
    -------
    problem : IdentificationProblem
        With the new bounds and the pre-training recorded in ``meta["pretrained"]``.
    around : (ndarray, ndarray)
        Centre and half-width of the random starts (SI units), for
        :func:`~motionid.core.multistart.start_guesses`.
    fit : PretrainedLaw
    """
    from dataclasses import replace

    ctrl = problem.controller
    fit = pretrain(problem, regularization)
    scale = ctrl.perturbation_scale()
    lower, upper = problem.lower.copy(), problem.upper.copy()
    if band is not None:
        free = np.array([n not in user_bounds for n in ctrl.parameter_names])
        lower[free] = (fit.parameters - band * scale)[free]
        upper[free] = (fit.parameters + band * scale)[free]
    record = {"parameters": ctrl.as_dict(fit.parameters),
              "rms_torque": dict(zip(problem.plant.torque_names, fit.rms_torque.tolist(),
                                     strict=True)),
              "spread": float(spread), "band": None if band is None else float(band),
              "regularization": float(regularization), "iterations": fit.iterations,
              "seconds": round(fit.seconds, 3)}
    out = replace(problem, lower=lower, upper=upper,
                  meta={**problem.meta, "pretrained": record})
    return out, (fit.parameters, spread * scale), fit
