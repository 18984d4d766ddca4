"""Gait events from vertical GRF (real treadmill walking and a synthetic force with known events)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from motionid.errors import MotionIdError
from motionid.io.text_table import read_numeric_table
from motionid.lab.gait_events import detect_events, gait_cycles, phase_timeline

DATA = Path(__file__).parent / "data"


@pytest.fixture(scope="module")
def grf():
    d = read_numeric_table(DATA / "example_vertical_grf.csv", n_columns=2, delimiter=",")
    return d[:, 0], d[:, 1]


def synthetic(hs: list[float], to: list[float], rate: float = 1000.0, noise: float = 0.0):
    t = np.arange(0.0, 6.0, 1.0 / rate)
    f = np.zeros_like(t)
    for a, b in zip(hs, to, strict=True):
        inside = (t >= a) & (t <= b)
        f[inside] = 800.0 * np.clip(np.sin(np.pi * (t[inside] - a) / (b - a)), 0, 1) ** 0.3
    rng = np.random.default_rng(0)
    return t, f + noise * rng.standard_normal(t.size)


def test_real_treadmill_grf_events_strides_and_stance(grf):
    t, f = grf
    ev = detect_events(t, f)
    # 55.6 s of walking: 46 heel strikes, 47 toe offs (seen)
    assert ev.heel_strikes.size == 46 and ev.toe_offs.size == 47
    strides = ev.stride_times
    assert strides.mean() == pytest.approx(1.20, abs=0.02) and strides.std() < 0.04
    stance = ev.stance_fractions()
    assert np.nanmean(stance) == pytest.approx(0.63, abs=0.03)  # walking: ~60 % stance
    assert np.all((stance > 0.55) & (stance < 0.7))
    # the heel strike is where the force crosses 30 N going up
    i = np.searchsorted(t, ev.heel_strikes[0])
    assert f[i - 1] < 30.0 <= f[i]


def test_cycles_time_normalized_mean_has_two_humps(grf):
    t, f = grf
    ev = detect_events(t, f)
    cyc = gait_cycles(t, {"fz": f}, ev, points=101)
    assert cyc.cycles["fz"].shape == (45, 101)
    mean = cyc.mean("fz")
    assert mean[0] == pytest.approx(30.0, abs=1.0)  # every cycle starts at the threshold
    first = mean[:30].max()
    second = mean[30:63].max()
    valley = mean[np.argmax(mean[:30]):30 + np.argmax(mean[30:63])].min()
    assert 900 < first < 1100 and 900 < second < 1100 and valley < 0.9 * min(first, second)
    assert np.abs(mean[70:95]).max() < 15.0  # swing: no load
    assert cyc.std("fz").shape == (101,)


def test_synthetic_events_found_to_within_a_sample_despite_noise():
    hs = [0.5, 1.7, 2.9, 4.1]
    to = [1.25, 2.45, 3.65, 4.85]
    t, f = synthetic(hs, to, noise=8.0)
    ev = detect_events(t, f, threshold=30.0, hysteresis=20.0)
    np.testing.assert_allclose(ev.heel_strikes, hs, atol=2e-3)
    np.testing.assert_allclose(ev.toe_offs, to, atol=2e-3)
    phase = phase_timeline(t, ev)
    assert phase[np.searchsorted(t, 1.0)] == 1 and phase[np.searchsorted(t, 1.5)] == 0
    assert phase[0] == 0  # before the first heel strike: swing


def test_short_blips_and_dropouts_are_removed():
    hs, to = [0.5, 1.7], [1.25, 2.45]
    t, f = synthetic(hs, to)
    f[(t > 3.0) & (t < 3.05)] = 200.0  # 50 ms blip in swing: not a contact
    f[(t > 0.9) & (t < 0.92)] = 0.0  # 20 ms drop in stance: not a toe off
    ev = detect_events(t, f, min_stance=0.2, min_swing=0.1)
    np.testing.assert_allclose(ev.heel_strikes, hs, atol=2e-3)
    np.testing.assert_allclose(ev.toe_offs, to, atol=2e-3)


def test_bad_force_input():
    t = np.arange(100) / 100.0
    with pytest.raises(MotionIdError, match="no foot contact"):
        detect_events(t, np.zeros(100))
    f = np.full(100, 500.0)
    f[3] = np.nan
    with pytest.raises(MotionIdError, match="t = 0.03 s"):
        detect_events(t, f)
    ev = detect_events(*synthetic([0.5], [1.25]))
    with pytest.raises(MotionIdError, match="no complete gait cycle"):
        gait_cycles(np.arange(10.0), {"x": np.zeros(10)}, ev)
