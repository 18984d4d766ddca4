"""Signals: noise generators and platform perturbations (SI units); the low-pass filter is
:func:`motionid.filters.lowpass`."""

from __future__ import annotations

import numpy as np
from scipy import signal

from motionid.errors import MotionIdError

#: Pulse amplitudes [m] and durations [s] of the source's random square-pulse perturbation.
PULSE_AMPLITUDES = (-0.05, -0.025, 0.0, 0.025, 0.05)
PULSE_DURATIONS = (0.25, 0.5, 0.75, 1.0, 1.25, 1.5)


def pink_noise(n: int, rate_hz: float, rms: float, rng: np.random.Generator,
               columns: int | None = None, f_min: float = 0.05) -> np.ndarray:
    """Pink (1/f power) Gaussian noise with a given RMS.

    Parameters
    ----------
    n : int
        Number of samples.
    rate_hz : float
        Sampling rate [Hz].
    rms : float
        Root-mean-square value of each column (same unit as the result).
    rng : numpy.random.Generator
        Seeded generator.
    columns : int, optional
        Number of independent columns; ``None`` returns shape ``(n,)``.
    f_min : float
        Frequencies below ``f_min`` [Hz] get the power of ``f_min`` (no drift).
    """
    k = 1 if columns is None else columns
    freqs = np.fft.rfftfreq(n, d=1.0 / rate_hz)
    shape = 1.0 / np.sqrt(np.maximum(freqs, f_min))
    shape[0] = 0.0
    spec = (rng.standard_normal((freqs.size, k)) + 1j * rng.standard_normal((freqs.size, k)))
    out = np.fft.irfft(spec * shape[:, None], n=n, axis=0)
    out -= out.mean(axis=0)
    out *= rms / np.maximum(out.std(axis=0), 1e-300)
    return out[:, 0] if columns is None else out


def square_pulse_displacement(duration: float, rate_hz: float, rng: np.random.Generator,
                              amplitudes=PULSE_AMPLITUDES, durations=PULSE_DURATIONS
                              ) -> tuple[np.ndarray, np.ndarray]:
    """Commanded platform displacement: random square pulses (source §3.2.3).

    Each pulse holds an amplitude drawn from ``amplitudes`` [m] for a time drawn from
    ``durations`` [s].

    Returns
    -------
    t, displacement : ndarray
        Sample times [s] and commanded displacement [m].
    """
    if duration <= 0 or rate_hz <= 0:
        raise MotionIdError(f"duration ({duration} s) and rate ({rate_hz} Hz) must be positive")
    t = np.arange(int(round(duration * rate_hz)) + 1) / rate_hz
    d = np.zeros_like(t)
    start = 0.0
    while start < duration:
        amp = rng.choice(amplitudes)
        length = rng.choice(durations)
        d[(t >= start) & (t < start + length)] = amp
        start += length
    return t, d


def platform_response(t: np.ndarray, command: np.ndarray, natural_hz: float = 2.0,
                      damping: float = 1.0) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Smooth platform motion following a commanded displacement.

    The platform is a second-order system (natural frequency ``natural_hz`` [Hz], damping ratio
    ``damping``) driven by the command, integrated exactly for a piecewise-constant command.

    Returns
    -------
    position [m], velocity [m/s], acceleration [m/s^2] at the times ``t``.
    """
    w = 2 * np.pi * natural_hz
    a_mat = np.array([[0.0, 1.0], [-w * w, -2 * damping * w]])
    b_vec = np.array([0.0, w * w])
    dt = np.diff(t)
    if not np.allclose(dt, dt[0]):
        raise MotionIdError("platform_response needs uniformly spaced times")
    sys = signal.cont2discrete((a_mat, b_vec[:, None], np.eye(2), np.zeros((2, 1))), dt[0])
    ad, bd = sys[0], sys[1][:, 0]
    s = np.zeros((t.size, 2))
    for i in range(1, t.size):
        s[i] = ad @ s[i - 1] + bd * command[i - 1]
    acc = s @ a_mat[1] + w * w * command
    return s[:, 0], s[:, 1], acc
