"""Inertial compensation of force plates on a moving platform or treadmill.

A moving force plate measures, besides the load of the person, the inertial forces of its own
top mass. Hnat, van Basten & van den Bogert (2018, "Compensation for inertial and gravity
effects in a moving force platform", J. Biomech. 75:96-101) model this artefact as *linear* in
the platform's measured accelerations (and, for pitching platforms, angular motion): for every
plate channel ``F_k(t) = c_k0 + sum_j c_kj r_j(t)`` with regressors ``r_j`` (accelerometer
signals, angular velocity squared / acceleration ...). The coefficients are fitted by least
squares on an *unloaded* trial (nobody on the plate, same platform motion family) and the
predicted artefact is subtracted from loaded trials.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from motionid.errors import MotionIdError


@dataclass(frozen=True)
class ArtefactModel:
    """Linear artefact model fitted on an unloaded trial.

    Attributes
    ----------
    channels : tuple of str
        Force-plate channels modelled (e.g. ``FP1.ForX``).
    regressors : tuple of str
        Names of the motion signals the artefact is linear in.
    coefficients : ndarray, shape (1 + len(regressors), len(channels))
        Offset row first, then one row per regressor (channel unit per regressor unit).
    variance_removed : dict of str to float
        Per channel, % of the unloaded signal's variance the model explains.
    """

    channels: tuple[str, ...]
    regressors: tuple[str, ...]
    coefficients: np.ndarray
    variance_removed: dict[str, float]

    def predict(self, regressors: np.ndarray) -> np.ndarray:
        """The artefact, shape (n, channels), for regressor samples of shape (n, regressors)."""
        r = _matrix("regressors", regressors, len(self.regressors))
        return np.column_stack([np.ones(r.shape[0]), r]) @ self.coefficients

    def compensate(self, forces: np.ndarray, regressors: np.ndarray,
                   keep_offset: bool = False) -> np.ndarray:
        """Loaded-trial forces with the predicted artefact subtracted, shape (n, channels).

        ``keep_offset`` leaves the fitted constant (the zeroing offset) in place.
        """
        f = _matrix("forces", forces, len(self.channels))
        art = self.predict(regressors)
        if f.shape[0] != art.shape[0]:
            raise MotionIdError(f"forces have {f.shape[0]} samples, regressors {art.shape[0]}")
        if keep_offset:
            art = art - self.coefficients[0]
        return f - art


def _matrix(name: str, x: np.ndarray, width: int) -> np.ndarray:
    a = np.asarray(x, dtype=float)
    if a.ndim == 1:
        a = a[:, None]
    if a.ndim != 2 or a.shape[1] != width:
        raise MotionIdError(f"{name} must have shape (n, {width}), got {a.shape}")
    if not np.isfinite(a).all():
        i = int(np.argwhere(~np.isfinite(a))[0][0])
        raise MotionIdError(f"{name} hold a non-finite value at sample {i}")
    return a


def fit_artefact_model(forces: np.ndarray, regressors: np.ndarray,
                       channels: tuple[str, ...] | list[str],
                       regressor_names: tuple[str, ...] | list[str]) -> ArtefactModel:
    """Fit the linear artefact model on an unloaded trial.

    Parameters
    ----------
    forces : ndarray, shape (n, channels)
        Plate signals of the unloaded trial [N, N*m].
    regressors : ndarray, shape (n, regressors)
        Platform motion signals at the same samples (accelerations [m/s^2] ...).
    channels, regressor_names : sequences of str
        Names, in column order.

    Returns
    -------
    ArtefactModel
    """
    channels, regressor_names = tuple(channels), tuple(regressor_names)
    f = _matrix("forces", forces, len(channels))
    r = _matrix("regressors", regressors, len(regressor_names))
    if f.shape[0] != r.shape[0]:
        raise MotionIdError(f"forces have {f.shape[0]} samples, regressors {r.shape[0]}")
    if f.shape[0] < 3 * (r.shape[1] + 1):
        raise MotionIdError(f"{f.shape[0]} samples are too few to fit {r.shape[1] + 1} "
                            f"coefficients per channel")
    x = np.column_stack([np.ones(r.shape[0]), r])
    if np.linalg.matrix_rank(x) < x.shape[1]:
        raise MotionIdError(
            f"the regressors {list(regressor_names)} are linearly dependent or constant on the "
            f"unloaded trial: the platform must move for the artefact to be identified"
        )
    coef, *_ = np.linalg.lstsq(x, f, rcond=None)
    resid = f - x @ coef
    removed = {}
    for k, ch in enumerate(channels):
        var = np.var(f[:, k])
        removed[ch] = float(100.0 * (1.0 - np.var(resid[:, k]) / var)) if var > 0 else 100.0
    return ArtefactModel(channels, regressor_names, coef, removed)


def artefact_variance_removed(raw: np.ndarray, compensated: np.ndarray,
                              truth: np.ndarray) -> np.ndarray:
    """% of the artefact's variance removed per channel, when the true load is known.

    ``100 * (1 - var(compensated - truth) / var(raw - truth))``.
    """
    raw, comp, tru = (np.atleast_2d(np.asarray(a, dtype=float).T).T for a in
                      (raw, compensated, truth))
    art = np.var(raw - tru, axis=0)
    return 100.0 * (1.0 - np.var(comp - tru, axis=0) / art)
