"""Forward simulation of plant + controller, and synthetic recordings with known controllers."""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np

from motionid.controllers.base import Controller
from motionid.controllers.delay import DelayLine, lags_needed
from motionid.errors import MotionIdError
from motionid.lab.signals import pink_noise, platform_response, square_pulse_displacement
from motionid.plants.base import Plant
from motionid.recording import Recording


@dataclass(frozen=True)
class Perturbation:
    """Platform motion sampled uniformly: time [s], position [m], velocity [m/s],
    acceleration [m/s^2] (plant convention, positive along +x)."""

    time: np.ndarray
    position: np.ndarray
    velocity: np.ndarray
    acceleration: np.ndarray

    def interval_acceleration(self) -> np.ndarray:
        """Mean acceleration over each sample interval [m/s^2], from the velocity."""
        return np.diff(self.velocity) / np.diff(self.time)

    @classmethod
    def random_pulses(cls, duration: float, seed: int, rate_hz: float = 1000.0,
                      natural_hz: float = 0.8) -> Perturbation:
        """Random square pulses of displacement (source §3.2.3) followed by a platform with
        second-order dynamics (natural frequency ``natural_hz`` [Hz], critically damped). The
        default 0.8 Hz gives peak accelerations of about 1.3 m/s^2 for a 5 cm step and peak
        velocities near 0.2 m/s, as in the bundled recording."""
        rng = np.random.default_rng(seed)
        t, cmd = square_pulse_displacement(duration, rate_hz, rng)
        pos, vel, acc = platform_response(t, cmd, natural_hz=natural_hz)
        return cls(t, pos, vel, acc)


def _rk4_step(plant: Plant, controller: Controller, dt: float, p: np.ndarray) -> ca.Function:
    """One RK4 step ``(x, H, a, w, s, s_next) -> (x', H')`` for fixed parameters ``p``.

    ``H`` holds the sensed states (true state plus sensor noise) at lags ``0, dt, 2 dt ...``;
    a stage at ``t + c dt`` asks the delay line for lag ``d - c dt`` so that delays are exact
    to the interpolation error, not to half a step.
    """
    L = lags_needed(controller.max_delay(p), dt) if controller.max_delay(p) > 0 else 0
    x = ca.SX.sym("x", plant.n_x)
    H = ca.SX.sym("H", plant.n_x, L + 1)
    a = ca.SX.sym("a")  # mean acceleration over the step
    tau_noise = ca.SX.sym("w", plant.n_tau)
    sensor = ca.SX.sym("s", plant.n_x)
    sensor_next = ca.SX.sym("s1", plant.n_x)
    line = DelayLine([H[:, j] for j in range(L + 1)], dt)
    pv = ca.DM(p)

    def f(xx, c):
        tau = controller.torque(xx + sensor, pv, lambda d: line(d - c * dt)) + tau_noise
        return plant.forward(xx, tau, ca.vertcat(a))

    k1 = f(x, 0.0)
    k2 = f(x + dt / 2 * k1, 0.5)
    k3 = f(x + dt / 2 * k2, 0.5)
    k4 = f(x + dt * k3, 1.0)
    x_next = x + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    H_next = ca.horzcat(x_next + sensor_next, H[:, :L]) if L > 0 else x_next + sensor_next
    acc = ca.vertcat(x, ca.vec(H))
    acc_next = ca.vertcat(x_next, ca.vec(H_next))
    return ca.Function("rk4", [acc, a, tau_noise, sensor, sensor_next], [acc_next])


#: Steps per compiled chunk of a long simulation (bounds the memory of delay histories).
CHUNK = 2000


#: Longest synthetic recording [s]: one hour at the 1 kHz integration step (3.6 M steps).
MAX_DURATION = 3600.0


def _check_noise(**stds: float) -> None:
    """Refuse a noise level that is not a number >= 0, by its name."""
    for name, v in stds.items():
        if isinstance(v, bool) or not isinstance(v, int | float) or not v >= 0:
            raise MotionIdError(f"{name.replace('_', ' ')} must be a number >= 0, got {v!r}")


def simulate(plant: Plant, controller: Controller, parameters, perturbation: Perturbation,
             x0: np.ndarray | None = None, *, process_noise: float = 0.0,
             sensor_noise: float = 0.0, noise_rate_hz: float = 100.0, seed: int = 0
             ) -> np.ndarray:
    """Simulate the closed loop with fixed-step RK4 on the perturbation's time grid.

    Within each step the platform acceleration is its mean over the step (the change of
    platform velocity divided by the step), the same input the collocation equations see; a
    piecewise-linear interpolation of sampled accelerations would misplace the impulse of every
    acceleration jump at pulse edges and make the data inconsistent with the recorded velocity.

    Parameters
    ----------
    plant, controller, parameters
        The closed loop; ``parameters`` as an array or ``{name: value}``.
    perturbation : Perturbation
        Platform motion; its (uniform) sampling sets the integration step.
    x0 : ndarray, optional
        Initial state (zeros by default).
    process_noise : float
        Standard deviation [N m] of Gaussian torque noise, held for ``1 / noise_rate_hz`` s.
    sensor_noise : float
        RMS [rad] of pink noise added to each joint angle that the controller feeds back.
    noise_rate_hz : float
        Rate at which the process noise changes [Hz].
    seed : int
        Seed of both noises.

    Returns
    -------
    ndarray, shape (n_samples, n_x)
        States at the perturbation's sample times.
    """
    p = controller.check_parameters(parameters)
    _check_noise(process_noise=process_noise, sensor_noise=sensor_noise)
    t = perturbation.time
    dt = float(t[1] - t[0])
    n = t.size
    rng = np.random.default_rng(seed)
    hold = max(1, int(round(1.0 / (noise_rate_hz * dt))))
    w = np.zeros((n - 1, plant.n_tau))
    if process_noise > 0:
        draws = rng.normal(0.0, process_noise, size=((n - 2) // hold + 1, plant.n_tau))
        w = np.repeat(draws, hold, axis=0)[: n - 1]
    s = np.zeros((n - 1, plant.n_x))
    if sensor_noise > 0:
        s[:, : plant.n_q] = pink_noise(n - 1, 1.0 / dt, sensor_noise, rng, columns=plant.n_q)
    s_all = np.vstack([s, s[-1:]])  # sensor noise at every sample (held over the last step)
    a = perturbation.interval_acceleration()
    x_init = np.zeros(plant.n_x) if x0 is None else np.asarray(x0, float)
    step = _rk4_step(plant, controller, dt, p)
    n_hist = (step.size1_in(0) - plant.n_x) // plant.n_x
    acc = np.r_[x_init, np.tile(x_init + s_all[0], n_hist)]
    out = [x_init[None, :]]
    chunks = {}
    for k0 in range(0, n - 1, CHUNK):
        k1 = min(k0 + CHUNK, n - 1)
        m = k1 - k0
        if m not in chunks:
            chunks[m] = step.mapaccum("simulate", m)
        traj = np.asarray(chunks[m](acc, a[None, k0:k1], w[k0:k1].T, s_all[k0:k1].T,
                                    s_all[k0 + 1:k1 + 1].T))
        acc = traj[:, -1]
        out.append(traj[: plant.n_x].T)
        if not np.all(np.isfinite(acc)):
            break
    out = np.vstack(out)
    if out.shape[0] < n:
        out = np.vstack([out, np.full((n - out.shape[0], plant.n_x), np.nan)])
    if not np.all(np.isfinite(out)) or np.max(np.abs(out[:, : plant.n_q])) > np.pi / 2:
        raise MotionIdError(
            "simulation diverged (the closed loop fell over): check that the controller "
            f"{controller.as_dict(p)} stabilizes the plant"
        )
    return out


def synthetic_recording(plant: Plant, controller: Controller, parameters, *,
                        duration: float = 30.0, seed: int = 0, rate_hz: float = 100.0,
                        process_noise: float = 0.25, sensor_noise: float = 0.0005,
                        measurement_noise: float = 0.0, noise_seed: int | None = None
                        ) -> Recording:
    """A recording made by simulating a known controller under random platform pulses.

    The closed loop is integrated at 1 kHz; the recording keeps every ``1000 / rate_hz``-th
    sample with the platform velocity (so interval means of acceleration are exact).

    Parameters
    ----------
    duration : float
        Length [s].
    seed : int
        Seed of the perturbation and of all noises.
    rate_hz : float
        Sampling rate of the recording [Hz].
    process_noise : float
        Torque noise standard deviation [N m].
    sensor_noise : float
        Pink noise RMS [rad] in the controller's angle feedback.
    measurement_noise : float
        Gaussian noise standard deviation [rad] added to the recorded angles.
    noise_seed : int, optional
        Seed of the process and sensor noise alone (default ``seed + 1``), so that noise
        realizations can vary under one perturbation.
    """
    fine = 1000.0
    _check_noise(measurement_noise=measurement_noise)
    if isinstance(duration, int | float) and duration > MAX_DURATION:
        raise MotionIdError(f"duration must be at most {MAX_DURATION:g} s (integrated at 1 kHz), "
                            f"got {duration:g} s")
    if not float(fine / rate_hz).is_integer():
        raise MotionIdError(f"rate_hz must divide 1000 Hz, got {rate_hz}")
    pert = Perturbation.random_pulses(duration, seed, rate_hz=fine)
    x = simulate(plant, controller, parameters, pert, process_noise=process_noise,
                 sensor_noise=sensor_noise, seed=seed + 1 if noise_seed is None else noise_seed)
    k = int(fine / rate_hz)
    sel = slice(None, None, k)
    rng = np.random.default_rng(seed + 2)
    angles = x[sel, : plant.n_q] + rng.normal(0.0, measurement_noise, (x[sel].shape[0], plant.n_q))
    names = plant.coordinate_names
    return Recording(
        time=pert.time[sel],
        angles={j: angles[:, i] for i, j in enumerate(names)},
        platform_acceleration=pert.acceleration[sel],
        platform_velocity=pert.velocity[sel],
        rates={j: x[sel, plant.n_q + i] for i, j in enumerate(names)},
        meta={"synthetic": True, "controller": controller.to_dict(),
              "true_parameters": controller.as_dict(parameters), "seed": seed,
              "process_noise": process_noise, "sensor_noise": sensor_noise,
              "measurement_noise": measurement_noise, "plant": plant.to_dict()},
    )
