"""Local stability of an identified closed loop: equilibrium and eigenvalues, also on a grid.

Without feedback delays the closed loop ``x' = f(x)`` is linearized exactly, ``A = df/dx``.
With delays the linearization is a delay-differential equation
``x'(t) = sum_j B_j x(t - j h)`` (the delay line distributes each delay over the samples
``j h``); it is discretized with step ``h`` (delayed terms sampled at mid-step and held over
the step, exact matrix exponential for the present-state part) into a companion matrix whose
eigenvalues ``mu`` give ``s = log(mu) / h``. This is the standard finite-dimensional
approximation of the rightmost spectrum of a delay system (Breda, Maset & Vermiglio 2005);
its error shrinks with ``h``. How fast depends on the law: for the validation FPDTD 10 ms is
within 0.01 1/s of 2.5 ms, but for an LSCTD whose gain matrices cancel between delays (the 20 s
optimum on the bundled recording at 50 nodes/s, gains at +-5000 N m/rad) the rightmost
eigenvalue is +9.17 (real) at 10 ms and 3.33 +- 4.22i at 0.625 ms, and a simulated free response
grows as 3.35 +- 4.27i. So the upright spectrum halves the step until it settles
(:func:`upright_spectrum`).
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np

from motionid.controllers.base import Controller
from motionid.controllers.delay import DelayLine, lags_needed
from motionid.errors import MotionIdError
from motionid.plants.base import Plant

#: Step [s] of the discretization of delayed loops for eigenvalues.
EIGEN_STEP = 0.01
#: Finest step [s] that :func:`upright_spectrum` tries (halving from ``EIGEN_STEP``).
EIGEN_STEP_FLOOR = 0.000625
#: Two steps agree when the rightmost eigenvalues' real parts differ by at most
#: ``max(atol, 5 % of it)`` and their imaginary parts by ``atol + 5 %`` [1/s].
EIGEN_ATOL = 0.02


def _closed_loop(plant: Plant, controller: Controller) -> tuple[ca.Function, ca.Function]:
    """``f(x, p)`` and ``df/dx`` with every delayed state equal to the present one."""
    x = ca.SX.sym("x", plant.n_x)
    p = ca.SX.sym("p", controller.n_p)
    tau = controller.torque(x, p, DelayLine([x], 1.0))
    xdot = plant.forward(x, tau, ca.DM.zeros(len(plant.input_names)))
    return ca.Function("f", [x, p], [xdot]), ca.Function("A", [x, p], [ca.jacobian(xdot, x)])


def equilibrium(plant: Plant, controller: Controller, parameters, guess=None,
                tol: float = 1e-12) -> np.ndarray:
    """Static equilibrium ``x*`` (zero rates, platform at rest) near ``guess`` (default upright).

    Delays do not move an equilibrium. Solved by Newton's method on the accelerations; raises
    :class:`MotionIdError` when it does not converge.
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


def lag_jacobians(plant: Plant, controller: Controller, parameters, step: float = EIGEN_STEP
                  ) -> tuple[ca.Function, int]:
    """``J(x) = [B_0, B_1, ... B_L]`` (``n_x x n_x (L + 1)``): the closed loop's sensitivity to
    the state ``j step`` seconds ago, all lags held at ``x``; and ``L`` (0 without delays)."""
    p = controller.check_parameters(parameters)
    L = lags_needed(controller.max_delay(p), step)
    nx = plant.n_x
    X = ca.SX.sym("X", nx, L + 1)
    line = DelayLine([X[:, j] for j in range(L + 1)], step)
    # delayed terms are held over each step of the discretization: sample them at mid-step
    shift = 0.5 * step if L > 0 else 0.0
    tau = controller.torque(X[:, 0], ca.DM(p), lambda d: line(d - shift))
    xdot = plant.forward(X[:, 0], tau, ca.DM.zeros(len(plant.input_names)))
    J = ca.jacobian(xdot, ca.vec(X))
    x = ca.SX.sym("x", nx)
    J_at = ca.substitute(J, ca.vec(X), ca.repmat(x, L + 1, 1))
    return ca.Function("lag_jacobians", [x], [J_at]), L


def eigenvalues_at(plant: Plant, controller: Controller, parameters, states: np.ndarray,
                   step: float = EIGEN_STEP) -> np.ndarray:
    """Eigenvalues [1/s] of the closed loop linearized at each of ``states`` (shape (B, n_x)).

    Returns an array of shape ``(B, n_x)`` without delays (exact), ``(B, n_x (L + 1))`` with
    delays (discretized with ``step``; see the module docstring).
    """
    states = np.array(states, float, ndmin=2)
    B, nx = states.shape
    J, L = lag_jacobians(plant, controller, parameters, step)
    Js = np.asarray(J.map(B)(states.T)).reshape(nx, B, nx * (L + 1))
    Js = np.transpose(Js, (1, 0, 2))  # (B, nx, nx (L + 1)); column block j: lag j
    if L == 0:
        return np.linalg.eigvals(Js)
    B0 = Js[:, :, :nx]
    aug = np.zeros((B, 2 * nx, 2 * nx))
    aug[:, :nx, :nx] = B0 * step
    aug[:, :nx, nx:] = np.eye(nx) * step
    from scipy.linalg import expm  # only laws with delays need scipy.linalg (0.2-0.5 s to import)

    E = expm(aug)
    phi, gamma = E[:, :nx, :nx], E[:, :nx, nx:]
    n = nx * (L + 1)
    T = np.zeros((B, n, n))
    T[:, :nx, :nx] = phi
    T[:, :nx, nx:] = gamma @ Js[:, :, nx:]
    T[:, nx:, :-nx] = np.eye(n - nx)
    mu = np.linalg.eigvals(T).astype(complex)
    with np.errstate(divide="ignore", invalid="ignore"):
        return (np.log(np.abs(mu)) + 1j * np.angle(mu)) / step


#: At most this many fitted states (evenly spaced) are linearized by :func:`fitted_modes`:
#: a law without delays (0.05 s for 5000 NN states), and one with delays (whose discretized
#: spectra cost about 0.7 ms a state for FPDTD).
FITTED_MODE_POINTS = 5000
FITTED_MODE_POINTS_DELAYED = 500


def fitted_modes(plant: Plant, controller: Controller, parameters, states: np.ndarray,
                 step: float) -> dict[str, float] | None:
    """The closed loop linearized along a fitted trajectory, against what the collocation
    resolves.

    A mode with real part beyond ``1 / step`` is one the collocation cannot follow: the
    midpoint rule's step ``(1 + h lambda / 2) / (1 - h lambda / 2)`` is 10 % off ``exp(h
    lambda)`` at ``h lambda = 1`` and unbounded at 2, so a fit through such modes rests on the
    discretization, not on the law's continuous dynamics (BENCHMARKS.md, "The source's
    published networks in motionid": the deterministic networks reach +66 and +101 /s at 50
    nodes/s and fall within 2 s when simulated).

    Parameters
    ----------
    states : ndarray, shape (N, n_x)
        The fitted states at the nodes [rad, rad/s]; linearized at the interval midpoints
        (at most :data:`FITTED_MODE_POINTS`, or :data:`FITTED_MODE_POINTS_DELAYED` for a law
        with delays, evenly spaced).
    step : float
        Node spacing ``h`` [s].

    Returns
    -------
    dict or None
        ``unstable_fraction`` (intervals with an eigenvalue in the right half plane),
        ``max_real`` [1/s], ``resolved_rate`` (``1 / step``) [1/s] and
        ``beyond_resolution_fraction`` (intervals with a real part above it); None where the
        linearization fails.
    """
    x = np.asarray(states, float)
    mid = (x[1:] + x[:-1]) / 2
    try:
        delayed = controller.max_delay(controller.check_parameters(parameters)) > 0
        most = FITTED_MODE_POINTS_DELAYED if delayed else FITTED_MODE_POINTS
        if mid.shape[0] > most:
            mid = mid[np.linspace(0, mid.shape[0] - 1, most).round().astype(int)]
        right = eigenvalues_at(plant, controller, parameters, mid).real.max(axis=1)
    except (MotionIdError, np.linalg.LinAlgError):
        return None
    if not np.all(np.isfinite(right)):
        return None
    rate = 1.0 / step
    return {"unstable_fraction": float(np.mean(right > 0)), "max_real": float(right.max()),
            "resolved_rate": rate, "beyond_resolution_fraction": float(np.mean(right > rate))}


def upright_eigenvalues(plant: Plant, controller: Controller, parameters,
                        step: float | None = None, keep: int = 8) -> np.ndarray:
    """Eigenvalues [1/s] of the closed loop linearized at its equilibrium near upright,
    sorted by decreasing imaginary part, then by real part (as in the source's Tables XV-XVI).

    With delays only the ``keep`` rightmost of the discretized spectrum are returned, with the
    discretization ``step`` [s], or by default the settled one of :func:`upright_spectrum`.
    """
    if step is None:
        return upright_spectrum(plant, controller, parameters, keep).eigenvalues
    p = controller.check_parameters(parameters)
    x_eq = equilibrium(plant, controller, p)
    ev = eigenvalues_at(plant, controller, p, x_eq[None, :], step)[0]
    if ev.size > plant.n_x:
        ev = ev[np.isfinite(ev)]
        ev = ev[np.argsort(-ev.real)][:keep]
    return np.array(sorted(ev, key=lambda z: (-z.imag, z.real)))


@dataclass(frozen=True)
class UprightSpectrum:
    """The upright eigenvalues [1/s] and the discretization they settled at.

    ``step`` is the step [s] of ``eigenvalues`` (``None`` without delays: exact);
    ``converged`` is False when even the finest step still moved the rightmost eigenvalue.
    """

    eigenvalues: np.ndarray
    step: float | None
    converged: bool

    @property
    def rightmost(self) -> complex:
        """The eigenvalue with the largest real part."""
        return rightmost_eigenvalue(self.eigenvalues)


def rightmost_eigenvalue(ev: np.ndarray) -> complex:
    """The eigenvalue [1/s] with the largest real part."""
    return complex(ev[np.argmax(ev.real)])


def spectra_agree(a: complex, b: complex) -> bool:
    """Whether two rightmost eigenvalues [1/s] agree within the tolerance of
    :func:`upright_spectrum` (real parts within ``max(EIGEN_ATOL, 5 %)``, imaginary parts
    within ``EIGEN_ATOL + 5 %`` of the second)."""
    return (abs(a.real - b.real) <= max(EIGEN_ATOL, 0.05 * abs(b.real))
            and abs(abs(a.imag) - abs(b.imag)) <= EIGEN_ATOL + 0.05 * abs(b.imag))


def upright_spectrum(plant: Plant, controller: Controller, parameters, keep: int = 8,
                     start: float = EIGEN_STEP, floor: float = EIGEN_STEP_FLOOR
                     ) -> UprightSpectrum:
    """Upright eigenvalues of a delayed loop with the step halved from ``start`` [s] until the
    rightmost eigenvalue of two successive steps agrees (:func:`spectra_agree`), at most down
    to ``floor`` [s]; without delays the exact eigenvalues."""
    p = controller.check_parameters(parameters)
    if controller.max_delay(p) <= 0:
        return UprightSpectrum(upright_eigenvalues(plant, controller, p, start, keep), None, True)
    step = start
    prev = upright_eigenvalues(plant, controller, p, step, keep)
    while step / 2 >= floor * (1 - 1e-9):
        step /= 2
        ev = upright_eigenvalues(plant, controller, p, step, keep)
        settled = spectra_agree(rightmost_eigenvalue(prev), rightmost_eigenvalue(ev))
        prev = ev
        if settled:
            return UprightSpectrum(ev, step, True)
    return UprightSpectrum(prev, step, False)


def operating_grid(ranges: np.ndarray, points: int = 11) -> np.ndarray:
    """All combinations of ``points`` values per state spanning ``ranges`` (shape (n_x, 2)):
    shape ``(points ** n_x, n_x)``; 11 values of 4 states give the source's 14,641 points."""
    ranges = np.asarray(ranges, float)
    if not isinstance(points, int | np.integer) or points < 2:
        raise MotionIdError(f"grid points per state must be an integer >= 2, got {points!r}")
    if ranges.ndim != 2 or ranges.shape[1] != 2 or np.any(ranges[:, 0] > ranges[:, 1]):
        raise MotionIdError(f"ranges must be (low, high) per state, got {ranges.tolist()}")
    axes = [np.linspace(lo, hi, points) for lo, hi in ranges]
    return np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, ranges.shape[0])
