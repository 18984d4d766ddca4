"""EMG envelope (25 Hz high-pass, rectification, 6 Hz low-pass), cycle averages, comparisons."""

from __future__ import annotations

import numpy as np
import pytest

from motionid.errors import MotionIdError
from motionid.lab.emg import compare_conditions, envelope
from motionid.lab.gait_events import GaitEvents, gait_cycles

RATE = 1000.0


def burst_emg(seconds: float, seed: int, gain=lambda phase: 1.0):
    """Gaussian carrier (EMG-like) modulated by 1 + sin burst, 1 s cycles; plus motion artefact."""
    rng = np.random.default_rng(seed)
    t = np.arange(0, seconds, 1 / RATE)
    phase = t % 1.0
    amp = 0.2 + np.exp(-((phase - 0.3) / 0.08) ** 2) * gain(phase)
    raw = amp * rng.standard_normal(t.size) + 0.5 * np.sin(2 * np.pi * 2 * t)  # 2 Hz artefact
    return t, raw, amp


def test_envelope_tracks_the_amplitude_and_removes_motion_artefact():
    t, raw, amp = burst_emg(10.0, 0)
    env = envelope(raw, RATE)
    # rectified Gaussian noise has mean sqrt(2/pi) times its standard deviation
    expected = np.sqrt(2 / np.pi) * amp
    inner = slice(1000, -1000)
    assert np.corrcoef(env[inner], expected[inner])[0, 1] > 0.95
    peak = env[inner].max() / expected[inner].max()
    assert 0.8 < peak < 1.1  # the 6 Hz low-pass smooths the 80 ms burst a little
    # without the high-pass the 2 Hz artefact (0.5 V) would dominate the envelope
    assert np.abs(env[inner] - expected[inner]).mean() < 0.05


def test_cycle_average_and_pointwise_comparison_find_the_changed_phase():
    hs = np.arange(0.0, 20.0, 1.0)
    ev = GaitEvents(heel_strikes=hs, toe_offs=hs + 0.6, threshold=30.0, hysteresis=20.0)
    t, raw_a, _ = burst_emg(20.0, 1)
    _, raw_b, _ = burst_emg(20.0, 2, gain=lambda p: 1.0 + 1.0 * ((p > 0.2) & (p < 0.4)))
    ca = gait_cycles(t, {"emg": envelope(raw_a, RATE)}, ev, points=101)
    cb = gait_cycles(t, {"emg": envelope(raw_b, RATE)}, ev, points=101)
    cmp = compare_conditions(ca.cycles["emg"], cb.cycles["emg"], alpha=0.05,
                             correction="bonferroni")
    assert cmp.significant[25:36].all()  # burst doubled between 20 and 40 % of the cycle
    assert not cmp.significant[55:100].any()  # identical elsewhere
    assert cmp.difference[30] > 0.3


def test_bad_emg_input():
    with pytest.raises(MotionIdError, match="at least 30 samples"):
        envelope(np.zeros(10), RATE)
    with pytest.raises(MotionIdError, match="high-pass"):
        envelope(np.zeros(100), 40.0)
    with pytest.raises(MotionIdError, match="at least 2 cycles"):
        compare_conditions(np.zeros((1, 5)), np.zeros((3, 5)))
