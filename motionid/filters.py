"""Digital filters of sampled signals (the source's zero-lag Butterworth low-pass).

The filter is SciPy's ``sosfiltfilt(butter(order, cutoff, fs=rate, output="sos"))`` with odd
padding, written out in NumPy: ``scipy.signal`` takes about a second to import, more than a
whole standing identification's set-up. Each second-order section runs as a linear state-space
system over blocks of samples (a few matrix products per block instead of one Python step per
sample); ``tests/test_filters.py`` holds it to SciPy's output.
"""

from __future__ import annotations

import numpy as np

from motionid.errors import MotionIdError

#: Samples per block of the sectioned recursion (:func:`_section`).
_BLOCK = 16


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
    sos = butter_sos(order, cutoff_hz, rate_hz)
    padlen = min(3 * (2 * len(sos) + 1), n - 1)
    return sosfiltfilt(sos, np.asarray(x, dtype=float), padlen)


def butter_sos(order: int, cutoff_hz: float, rate_hz: float) -> np.ndarray:
    """Second-order sections ``[b0, b1, b2, 1, a1, a2]`` of the digital Butterworth low-pass
    of ``order`` with its -3 dB point at ``cutoff_hz`` [Hz] for samples at ``rate_hz`` [Hz]
    (bilinear transform of the pre-warped analog prototype, as ``scipy.signal.butter``; the
    gain in the first section, a first-order section first for an odd order)."""
    warped = 4.0 * np.tan(np.pi * cutoff_hz / rate_hz)  # analog cut-off for fs = 2
    m = np.arange(-order + 1, order, 2)
    analog = -np.exp(1j * np.pi * m / (2 * order)) * warped
    poles = (4.0 + analog) / (4.0 - analog)
    gain = float(np.real(warped ** order / np.prod(4.0 - analog)))
    sections = []
    if order % 2:
        real = poles[np.argmin(np.abs(poles.imag))]
        sections.append([1.0, 1.0, 0.0, 1.0, -real.real, 0.0])
    upper = poles[poles.imag > 1e-12 * np.abs(poles)]
    for p in upper[np.argsort(-np.abs(1.0 - np.abs(upper)))]:  # nearest the unit circle last
        sections.append([1.0, 2.0, 1.0, 1.0, -2.0 * p.real, abs(p) ** 2])
    sos = np.array(sections)
    sos[0, :3] *= gain
    return sos


def _state_space(section: np.ndarray):
    """``F, G, H, D`` of one section in transposed direct form II (SciPy's ``zi`` states):
    ``z' = F z + G x``, ``y = H z + D x``."""
    b0, b1, b2, _, a1, a2 = section
    return (np.array([[-a1, 1.0], [-a2, 0.0]]), np.array([b1 - a1 * b0, b2 - a2 * b0]),
            np.array([1.0, 0.0]), b0)


def _section(section: np.ndarray, x: np.ndarray, z0: np.ndarray) -> np.ndarray:
    """One section applied to ``x`` (shape ``(n, k)``) from the states ``z0`` (``(2, k)``), as
    ``scipy.signal.sosfilt`` with ``zi``: the samples in blocks of :data:`_BLOCK`, each block's
    output the impulse response's Toeplitz matrix times its input plus the free response of the
    state it starts from."""
    F, G, H, D = _state_space(section)
    B = _BLOCK
    powers = [np.eye(2)]
    for _ in range(B):
        powers.append(F @ powers[-1])
    free = np.array([H @ P for P in powers[:B]])  # (B, 2): output of the start state
    impulse = np.r_[D, [H @ P @ G for P in powers[:B - 1]]]
    lags = np.arange(B)[:, None] - np.arange(B)[None, :]
    toeplitz = np.where(lags >= 0, impulse[np.clip(lags, 0, None)], 0.0)
    carry = np.array([P @ G for P in powers[B - 1::-1]]).T  # (2, B): input into the end state
    n, k = x.shape
    blocks = -(-n // B)
    xb = np.zeros((blocks * B, k))
    xb[:n] = x
    xb = xb.reshape(blocks, B, k).transpose(1, 0, 2).reshape(B, blocks * k)  # a block a column
    pushed = (carry @ xb).reshape(2, blocks, k)
    starts = np.empty((2, blocks, k))
    z = z0
    for i in range(blocks):
        starts[:, i] = z
        z = powers[B] @ z + pushed[:, i]
    y = toeplitz @ xb + free @ starts.reshape(2, blocks * k)
    return y.reshape(B, blocks, k).transpose(1, 0, 2).reshape(blocks * B, k)[:n]


def _steady_states(sos: np.ndarray) -> np.ndarray:
    """Each section's states for a unit step held for ever, shape ``(sections, 2)``
    (``scipy.signal.sosfilt_zi``)."""
    out = np.empty((len(sos), 2))
    scale = 1.0
    for i, section in enumerate(sos):
        F, G, _, _ = _state_space(section)
        out[i] = scale * np.linalg.solve(np.eye(2) - F, G)
        scale *= section[:3].sum() / section[3:].sum()
    return out


def sosfiltfilt(sos: np.ndarray, x: np.ndarray, padlen: int) -> np.ndarray:
    """Forward-backward filter of ``x`` along its first axis by the sections ``sos``, with
    ``padlen`` samples of odd extension at each end (``scipy.signal.sosfiltfilt(sos, x,
    axis=0, padlen=padlen)``)."""
    x = np.asarray(x, dtype=float)
    flat = x.reshape(x.shape[0], -1)
    if padlen > 0:
        flat = np.concatenate([2 * flat[0] - flat[padlen:0:-1], flat,
                               2 * flat[-1] - flat[-2:-padlen - 2:-1]])
    steady = _steady_states(sos)
    y = flat
    for _ in range(2):  # forward, then backward on the reversed result
        first = y[0].copy()
        for section, zi in zip(sos, steady, strict=True):
            y = _section(section, y, zi[:, None] * first[None, :])
        y = y[::-1]
    if padlen > 0:
        y = y[padlen:-padlen]
    return np.ascontiguousarray(y).reshape(x.shape)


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
