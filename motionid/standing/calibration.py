"""Calibration of the standard errors on synthetic data: do the predicted standard errors
(:mod:`motionid.core.uncertainty`) match the spread of the identified parameters over noise
realizations?

A known law is simulated once under random platform pulses without process or sensor noise,
sampled at the collocation rate; each realization adds its own white Gaussian noise to the
recorded angles (the perturbation and the true motion are the same for all) and is identified
from the true parameters. Where the Laplace approximation holds, the standard deviation of
each identified parameter over the realizations equals its predicted standard error.
"""

from __future__ import annotations

from dataclasses import replace
from typing import Any

import numpy as np

from motionid.controllers import Controller
from motionid.errors import MotionIdError
from motionid.plants.base import Plant
from motionid.recording import Recording
from motionid.standing.simulate import synthetic_recording


def noisy_realization(recording: Recording, noise: float, realization: int) -> Recording:
    """``recording`` with white Gaussian noise of SD ``noise`` [rad] added to its angles,
    seeded by ``realization``."""
    rng = np.random.default_rng([7919, int(realization)])
    angles = {j: a + rng.normal(0.0, noise, a.shape) for j, a in recording.angles.items()}
    return replace(recording, angles=angles,
                   meta={**recording.meta, "measurement_noise": noise,
                         "realization": int(realization)})


def calibrate(plant: Plant, controller: Controller, true: dict[str, float], *,
              duration: float = 10.0, realizations: int = 20, noise: float = 0.00087,
              nodes_per_second: float = 50.0, seed: int = 10) -> dict[str, Any]:
    """Identify ``realizations`` noisy copies of one simulation of ``controller`` with
    parameters ``true`` and compare the predicted standard errors with the spread.

    Parameters
    ----------
    duration : float
        Length of the simulated recording [s].
    noise : float
        Measurement noise SD [rad] (default 0.05 deg).
    nodes_per_second : float
        Collocation and sampling rate [1/s] (each node sees one noisy sample).
    seed : int
        Seed of the perturbation.

    Returns
    -------
    dict
        ``names``, ``true``, ``estimates`` (realizations x parameters, SI units),
        ``predicted_se`` (median over realizations of each parameter's standard error),
        ``empirical_sd`` (SD over realizations, ``ddof=1``), ``ratio`` (empirical SD /
        predicted SE), ``whitened_sd`` (SD of the deviations from their mean whitened by the
        mean predicted covariance, pooled over parameters: 1 when calibrated), ``residual_sd``
        (median, rad) and ``degrees_of_freedom``.

    Raises
    ------
    MotionIdError
        If a realization's identification fails or yields no standard errors.
    """
    from motionid.standing.identify import identify_standing

    if realizations < 2:
        raise MotionIdError(f"realizations must be >= 2, got {realizations}")
    base = synthetic_recording(plant, controller, true, duration=duration, seed=seed,
                               rate_hz=nodes_per_second, process_noise=0.0, sensor_noise=0.0)
    names = list(controller.parameter_names)
    estimates, ses, covs, sds, dofs = [], [], [], [], []
    for r in range(realizations):
        res = identify_standing(noisy_realization(base, noise, r), controller, plant=plant,
                                starts=0, initial=[true], workers=1,
                                nodes_per_second=nodes_per_second)
        u = res.uncertainty
        if u is None:
            raise MotionIdError(f"calibration realization {r}: no standard errors "
                                f"({res.extras.get('uncertainty')}, status "
                                f"{res.best.status if res.best else 'all starts failed'})")
        estimates.append([res.parameters[n] for n in names])
        ses.append(u.standard_errors)
        covs.append(u.covariance)
        sds.append(np.sqrt(u.residual_variance))
        dofs.append(u.degrees_of_freedom)
    est = np.array(estimates)
    predicted = np.median(np.array(ses), axis=0)
    empirical = est.std(axis=0, ddof=1)
    chol = np.linalg.cholesky(np.mean(covs, axis=0))
    white = np.linalg.solve(chol, (est - est.mean(axis=0)).T)
    return {"names": names, "true": [true[n] for n in names], "estimates": est.tolist(),
            "predicted_se": predicted.tolist(), "empirical_sd": empirical.tolist(),
            "ratio": (empirical / predicted).tolist(),
            "whitened_sd": float(np.sqrt(np.sum(white**2) / ((realizations - 1) * len(names)))),
            "residual_sd": float(np.median(sds)), "degrees_of_freedom": int(np.median(dofs)),
            "realizations": realizations, "duration": duration, "noise": noise}
