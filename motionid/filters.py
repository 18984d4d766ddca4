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
    sos = signal.butter(order, cutoff_hz, btype="low", fs=rate_hz, output="sos")
    n = np.asarray(x).shape[0]
    padlen = min(3 * (2 * len(sos) + 1), n - 1)
    return signal.sosfiltfilt(sos, np.asarray(x, dtype=float), axis=0, padlen=padlen)
