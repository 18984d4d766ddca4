"""Digital filters of sampled signals (the source's zero-lag Butterworth low-pass)."""

from __future__ import annotations

import numpy as np
from scipy import signal

from motionid.errors import MotionIdError


def lowpass(x: np.ndarray, rate_hz: float, cutoff_hz: float, order: int = 2) -> np.ndarray:
    """Zero-lag Butterworth low-pass filter (forward-backward), along the first axis.

    Parameters
    ----------
    x : ndarray
        Samples, shape ``(n,)`` or ``(n, k)``.
    rate_hz : float
        Sampling rate [Hz].
    cutoff_hz : float
        Cut-off frequency [Hz] of the filter *as designed*; the forward-backward pass squares
        the magnitude response (as in the source's processing).
    order : int
        Order of the designed filter (2 in the source).
    """
    if not 0 < cutoff_hz < rate_hz / 2 * (1 - 1e-6):
        raise MotionIdError(
            f"filter cut-off {cutoff_hz} Hz must be between 0 and half the sampling rate "
            f"({rate_hz / 2:g} Hz)"
        )
    n = np.asarray(x).shape[0]
    if cutoff_hz * n / rate_hz < 1.0:
        raise MotionIdError(
            f"filter cut-off {cutoff_hz:g} Hz is below one cycle per record ({rate_hz / n:.3g} Hz "
            f"for {n} samples at {rate_hz:g} Hz): such a filter flattens the whole record; "
            "give a higher cut-off, or 0 to turn the filter off"
        )
    sos = signal.butter(order, cutoff_hz, btype="low", fs=rate_hz, output="sos")
    padlen = min(3 * (2 * len(sos) + 1), n - 1)
    return signal.sosfiltfilt(sos, np.asarray(x, dtype=float), axis=0, padlen=padlen)


def dual_pass_cutoff(cutoff_hz: float, rate_hz: float, order: int = 2) -> float:
    """Design cut-off [Hz] for :func:`lowpass` whose forward-backward result is -3 dB at
    ``cutoff_hz``.

    :func:`lowpass` designs each pass at its ``cutoff_hz``, so the zero-lag result is -6 dB
    there. Labs that quote the cut-off of the *combined* filter (Winter's correction: the
    GaitAnalysisToolKit's ``leg2d.m`` designs each pass at ``freq / 0.802``) mean a lower
    design cut-off's less smoothing; this converts their number to ours. For a Butterworth of
    order ``n`` each pass must be at ``1/sqrt(2)`` of the amplitude where the combined filter is
    at ``1/2``, so the analog ratio is ``(sqrt(2) - 1) ** (1 / (2 n))`` (0.802 for n = 2),
    applied to the pre-warped frequencies of the digital design.

    Parameters
    ----------
    cutoff_hz : float
        -3 dB frequency of the forward-backward filter [Hz].
    rate_hz : float
        Sampling rate [Hz].
    order : int
        Butterworth order of each pass (default 2).

    Returns
    -------
    float
        The ``cutoff_hz`` to give :func:`lowpass` [Hz].
    """
    if not (isinstance(order, int | np.integer) and order >= 1):
        raise MotionIdError(f"filter order must be a positive whole number, got {order!r}")
    if not 0 < cutoff_hz < rate_hz / 2:
        raise MotionIdError(
            f"filter cut-off {cutoff_hz:g} Hz must be between 0 and half the sampling rate "
            f"({rate_hz / 2:g} Hz)"
        )
    ratio = (np.sqrt(2.0) - 1.0) ** (1.0 / (2 * order))
    warped = np.tan(np.pi * cutoff_hz / rate_hz) / ratio
    return float(rate_hz / np.pi * np.arctan(warped))
