"""EMG envelopes, gait-cycle averages and point-wise comparison of two conditions (SPEC section 9).

Processing as in the source's evaluation of the exoskeleton controller: high-pass 25 Hz (removes
motion artefact), full-wave rectification, low-pass 6 Hz (linear envelope), all zero-lag
Butterworth filters of order 2; then averaging over gait cycles (time-normalized, see
:mod:`motionid.lab.gait_events`) and, for two conditions, either a point-wise Welch t-test
(:func:`compare_conditions`, no correction for the many points) or statistical parametric mapping
with random field theory (:func:`compare_emg`, :mod:`motionid.lab.spm`, as the source's
Figs. 38-39 mark significant stretches of the cycle).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import signal, stats

from motionid.errors import MotionIdError
from motionid.filters import lowpass
from motionid.lab.gait_events import GaitCycles, GaitEvents, gait_cycles
from motionid.lab.spm import SPMResult, spm_ttest


def envelope(x: np.ndarray, rate_hz: float, highpass_hz: float = 25.0, lowpass_hz: float = 6.0,
             order: int = 2) -> np.ndarray:
    """Linear envelope of raw EMG: zero-lag high-pass, full-wave rectification, zero-lag low-pass.

    Parameters
    ----------
    x : ndarray, shape (n,) or (n, k)
        Raw EMG [V or mV].
    rate_hz : float
        Sampling rate [Hz] (1000 Hz in the standing dataset).
    highpass_hz, lowpass_hz : float
        Cut-offs [Hz] (defaults 25 and 6).
    order : int
        Butterworth order of each filter.

    Returns
    -------
    ndarray
        The envelope, same shape and unit as ``x``.
    """
    x = np.asarray(x, dtype=float)
    if x.shape[0] < 30:
        raise MotionIdError(f"EMG needs at least 30 samples, got {x.shape[0]}")
    if not np.isfinite(x).all():
        raise MotionIdError("EMG holds non-finite values")
    if not 0 < highpass_hz < rate_hz / 2:
        raise MotionIdError(f"high-pass cut-off {highpass_hz} Hz must be between 0 and half the "
                            f"sampling rate ({rate_hz / 2:g} Hz)")
    sos = signal.butter(order, highpass_hz, btype="high", fs=rate_hz, output="sos")
    hp = signal.sosfiltfilt(sos, x, axis=0)
    return lowpass(np.abs(hp), rate_hz, lowpass_hz, order)


@dataclass(frozen=True)
class Comparison:
    """Point-wise comparison of two conditions over the gait cycle.

    Attributes
    ----------
    mean_a, mean_b : ndarray, shape (p,)
        Cycle means of each condition.
    difference : ndarray
        ``mean_b - mean_a``.
    p_values : ndarray
        Welch t-test p-value at each point.
    significant : ndarray of bool
        ``p_values < alpha`` (after the chosen correction).
    alpha : float
    correction : str
    """

    mean_a: np.ndarray
    mean_b: np.ndarray
    difference: np.ndarray
    p_values: np.ndarray
    significant: np.ndarray
    alpha: float
    correction: str


def compare_conditions(cycles_a: np.ndarray, cycles_b: np.ndarray, alpha: float = 0.05,
                       correction: str = "none") -> Comparison:
    """Point-wise Welch t-test between the cycles of two conditions.

    Parameters
    ----------
    cycles_a, cycles_b : ndarray, shape (cycles, p)
        Time-normalized cycles (e.g. :attr:`motionid.lab.gait_events.GaitCycles.cycles`).
    alpha : float
        Significance level.
    correction : {"none", "bonferroni"}
        Multiple-comparison correction over the ``p`` points.

    Returns
    -------
    Comparison
    """
    a = np.asarray(cycles_a, dtype=float)
    b = np.asarray(cycles_b, dtype=float)
    if a.ndim != 2 or b.ndim != 2 or a.shape[1] != b.shape[1]:
        raise MotionIdError(f"cycles must be (cycles, points) arrays with the same points, got "
                            f"{a.shape} and {b.shape}")
    if a.shape[0] < 2 or b.shape[0] < 2:
        raise MotionIdError(f"each condition needs at least 2 cycles, got {a.shape[0]} and "
                            f"{b.shape[0]}")
    if not 0 < alpha < 1:
        raise MotionIdError(f"alpha must be between 0 and 1, got {alpha}")
    if correction not in ("none", "bonferroni"):
        raise MotionIdError(f"correction must be 'none' or 'bonferroni', got {correction!r}")
    _, p = stats.ttest_ind(a, b, axis=0, equal_var=False)
    p = np.nan_to_num(p, nan=1.0)
    level = alpha / a.shape[1] if correction == "bonferroni" else alpha
    return Comparison(mean_a=a.mean(axis=0), mean_b=b.mean(axis=0),
                      difference=b.mean(axis=0) - a.mean(axis=0), p_values=p,
                      significant=p < level, alpha=alpha, correction=correction)


@dataclass(frozen=True)
class MuscleComparison:
    """One muscle, two conditions, over the normalized gait cycle.

    Attributes
    ----------
    percent : ndarray, shape (p,)
        0-100 % of the cycle (heel strike to heel strike).
    mean_a, sd_a, mean_b, sd_b : ndarray
        Envelope mean and standard deviation over cycles per condition.
    cycles_a, cycles_b : int
    spm : motionid.lab.spm.SPMResult
        SPM{t} of a against b.
    """

    percent: np.ndarray
    mean_a: np.ndarray
    sd_a: np.ndarray
    mean_b: np.ndarray
    sd_b: np.ndarray
    cycles_a: int
    cycles_b: int
    spm: SPMResult


def envelope_cycles(time: np.ndarray, emg: dict[str, np.ndarray], heel_strikes: np.ndarray,
                    points: int = 101, highpass_hz: float = 25.0, lowpass_hz: float = 6.0
                    ) -> GaitCycles:
    """Envelopes of raw EMG channels (:func:`envelope`) cut into gait cycles between successive
    heel strikes [s] and resampled to ``points`` samples (0-100 %)."""
    t = np.asarray(time, dtype=float)
    if t.ndim != 1 or t.size < 30 or not np.all(np.diff(t) > 0):
        raise MotionIdError("EMG time must be increasing, with at least 30 samples")
    rate = float(1.0 / np.median(np.diff(t)))
    env = {name: envelope(np.asarray(x, dtype=float), rate, highpass_hz, lowpass_hz)
           for name, x in emg.items()}
    hs = np.sort(np.asarray(heel_strikes, dtype=float))
    events = GaitEvents(hs, np.empty(0), 0.0, 0.0)
    return gait_cycles(t, env, events, points=points)


def compare_emg(a: GaitCycles, b: GaitCycles, paired: bool = False, alpha: float = 0.05
                ) -> dict[str, MuscleComparison]:
    """Mean +- SD per condition and SPM{t} per muscle (the muscles both conditions have)."""
    common = [m for m in a.cycles if m in b.cycles]
    if not common:
        raise MotionIdError(f"EMG conditions share no muscle: {sorted(a.cycles)} and "
                            f"{sorted(b.cycles)}")
    out = {}
    for m in common:
        ca, cb = a.cycles[m], b.cycles[m]
        if paired and ca.shape[0] != cb.shape[0]:
            n = min(ca.shape[0], cb.shape[0])
            ca, cb = ca[:n], cb[:n]
        out[m] = MuscleComparison(a.percent, ca.mean(axis=0), ca.std(axis=0, ddof=1),
                                  cb.mean(axis=0), cb.std(axis=0, ddof=1), ca.shape[0],
                                  cb.shape[0], spm_ttest(ca, cb, paired=paired, alpha=alpha))
    return out
