"""Tests of motionid.recording.Recording: validation, windows, interval means, filtering."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from motionid.errors import MotionIdError
from motionid.recording import Recording


def make(t, ankle=None, hip=None, acc=None, vel=None, rates=None, meta=None) -> Recording:
    t = np.asarray(t, dtype=float)
    n = t.size
    return Recording(
        time=t,
        angles={"ankle": np.zeros(n) if ankle is None else ankle,
                "hip": np.zeros(n) if hip is None else hip},
        platform_acceleration=np.zeros(n) if acc is None else acc,
        platform_velocity=vel,
        rates=rates,
        meta=meta or {},
    )


def error_of(fn, *args, **kwargs) -> str:
    with pytest.raises(MotionIdError) as info:
        fn(*args, **kwargs)
    return str(info.value)


@pytest.fixture
def rec10():
    """0-10 s at 100 Hz, with velocity and rates."""
    t = np.arange(1001) / 100.0
    return make(t, ankle=0.01 * np.sin(t), hip=0.02 * np.cos(t), acc=np.sin(3 * t),
                vel=np.cos(3 * t), rates={"ankle": 0.01 * np.cos(t), "hip": -0.02 * np.sin(t)},
                meta={"source": "synthetic"})


# ==== validation ===============================================================================
def test_basic_facts(rec10):
    assert rec10.duration == pytest.approx(10.0, abs=1e-12)
    assert rec10.rate_hz == pytest.approx(100.0, rel=1e-9)
    assert rec10.joints == ("ankle", "hip")
    m = rec10.angle_matrix(("hip", "ankle"))
    assert m.shape == (1001, 2)
    np.testing.assert_array_equal(m[:, 0], rec10.angles["hip"])


def test_frozen_and_meta_copied():
    meta = {"a": 1}
    rec = make([0, 1, 2], meta=meta)
    meta["a"] = 2
    assert rec.meta["a"] == 1
    with pytest.raises(dataclasses.FrozenInstanceError):
        rec.time = np.zeros(3)


def test_angle_matrix_unknown_joint(rec10):
    msg = error_of(rec10.angle_matrix, ("knee",))
    assert "knee" in msg and "ankle" in msg


@pytest.mark.parametrize("t, fragment", [
    ([0.0, 0.2, 0.1, 0.3], "sample 2 has t = 0.1 s after t = 0.2 s"),
    ([0.0, 0.1, 0.1, 0.3], "sample 2 has t = 0.1 s after t = 0.1 s"),
])
def test_time_must_increase(t, fragment):
    msg = error_of(make, t)
    assert "strictly increasing" in msg and fragment in msg


def test_too_few_samples():
    assert "2 samples" in error_of(make, [0.0, 1.0])


def test_no_angles():
    msg = error_of(Recording, time=[0, 1, 2], angles={}, platform_acceleration=[0, 0, 0])
    assert "no joint angles" in msg


def test_length_mismatch():
    msg = error_of(make, [0, 1, 2], acc=np.zeros(4))
    assert "'platform_acceleration'" in msg and "4 samples" in msg and "time has 3" in msg


def test_non_finite_value():
    msg = error_of(make, [0, 1, 2, 3], hip=np.array([0, 0, np.nan, 0]))
    assert "'hip_angle'" in msg and "sample 2" in msg


def test_two_dimensional_column():
    msg = error_of(make, [0, 1, 2], ankle=np.zeros((3, 1)))
    assert "'ankle_angle'" in msg and "one-dimensional" in msg


def test_non_numeric_column():
    msg = error_of(make, [0, 1, 2], acc=["a", "b", "c"])
    assert "'platform_acceleration'" in msg and "not numeric" in msg


def test_angles_in_degrees_rejected():
    msg = error_of(make, [0, 1, 2], ankle=np.array([0.0, 30.0, 5.0]))
    assert "'ankle_angle'" in msg and "30" in msg and "radians" in msg


def test_angle_just_below_two_pi_accepted():
    rec = make([0, 1, 2], hip=np.array([0.0, 6.28, -6.28]))
    assert rec.angles["hip"][1] == 6.28


# ==== window ===================================================================================
@pytest.mark.parametrize("t0, t1", [(-1.0, 5.0), (2.0, 11.0), (-3.0, 12.5), (10.5, 11.0)])
def test_window_outside_names_both_ranges(rec10, t0, t1):
    msg = error_of(rec10.window, t0, t1)
    assert f"window {t0}-{t1} s" in msg
    assert "spans 0-10 s" in msg


@pytest.mark.parametrize("t0, t1", [(5.0, 5.0), (6.0, 5.0), (float("nan"), 5.0)])
def test_window_start_not_before_end(rec10, t0, t1):
    msg = error_of(rec10.window, t0, t1)
    assert "must be before its end" in msg and str(t1) in msg


def test_window_contents(rec10):
    w = rec10.window(2.0, 3.5)
    assert w.time[0] == pytest.approx(2.0, abs=1e-12)
    assert w.time[-1] == pytest.approx(3.5, abs=1e-12)
    assert w.time.size == 151
    keep = slice(200, 351)
    np.testing.assert_array_equal(w.time, rec10.time[keep])
    for j in ("ankle", "hip"):
        np.testing.assert_array_equal(w.angles[j], rec10.angles[j][keep])
        np.testing.assert_array_equal(w.rates[j], rec10.rates[j][keep])
    np.testing.assert_array_equal(w.platform_acceleration, rec10.platform_acceleration[keep])
    np.testing.assert_array_equal(w.platform_velocity, rec10.platform_velocity[keep])
    assert w.meta["window"] == [2.0, 3.5]
    assert w.meta["source"] == "synthetic"
    assert "window" not in rec10.meta


def test_window_whole_recording(rec10):
    w = rec10.window(0.0, 10.0)
    assert w.time.size == rec10.time.size


def test_window_too_short_is_error(rec10):
    msg = error_of(rec10.window, 1.0, 1.015)  # two samples: 1.00 and 1.01
    assert "2 samples" in msg


# ==== interval_acceleration ====================================================================
def test_interval_acceleration_of_velocity_ramp_is_constant():
    c = -0.37
    t = np.arange(501) / 100.0
    rec = make(t, acc=np.full(t.size, 99.0), vel=c * t)  # velocity wins over acceleration
    nodes = np.array([0.0, 0.013, 0.5, 0.52, 1.777, 3.0, 4.99, 5.0])
    means = rec.interval_acceleration(nodes)
    assert means.shape == (nodes.size - 1,)
    np.testing.assert_allclose(means, c, rtol=1e-12, atol=0)


def test_interval_acceleration_from_constant_acceleration():
    c = 1.5
    t = np.arange(301) / 100.0
    rec = make(t, acc=np.full(t.size, c))
    means = rec.interval_acceleration(rec.node_times(50.0))
    assert means.size == 150
    np.testing.assert_allclose(means, c, rtol=1e-12, atol=0)


def test_square_pulse_interval_means_integrate_to_velocity_change():
    h100 = 0.01
    t = np.arange(401) * h100  # 0-4 s at 100 Hz
    amp = 2.0
    acc = np.zeros(t.size)
    acc[103:154] = amp  # 51 samples, first edge at an odd sample: between 50 Hz nodes
    rec = make(t, acc=acc)
    nodes = rec.node_times(50.0)
    h = 0.02
    assert nodes.size == 201 and np.allclose(np.diff(nodes), h)
    means = rec.interval_acceleration(nodes)
    expected_dv = amp * 51 * h100  # trapezoidal integral of the sampled pulse
    assert np.sum(means) * h == pytest.approx(expected_dv, rel=1e-12)
    # the mean over any stretch of nodes integrates to the velocity change over it
    vel = np.concatenate(([0.0], np.cumsum(0.5 * (acc[1:] + acc[:-1]) * h100)))
    k0, k1 = 40, 70  # nodes 0.8 s and 1.4 s: inside the pulse's rising edge region and plateau
    assert np.sum(means[k0:k1]) * h == pytest.approx(vel[2 * k1] - vel[2 * k0], rel=1e-12)
    # point samples of the acceleration at the nodes would miss the impulse at the edges
    assert np.sum(acc[::2][:-1]) * h != pytest.approx(expected_dv, rel=1e-3)
    assert np.all(means >= 0) and np.max(means) == pytest.approx(amp, rel=1e-12)


def test_square_pulse_with_recorded_velocity_exact():
    h100 = 0.01
    t = np.arange(401) * h100
    amp, t_on, length = -3.0, 1.035, 0.5  # edges off both grids
    vel = amp * np.clip(t - t_on, 0.0, length)
    acc = np.where((t >= t_on) & (t < t_on + length), amp, 0.0)
    rec = make(t, acc=acc, vel=vel)
    nodes = rec.node_times(50.0)
    means = rec.interval_acceleration(nodes)
    assert np.sum(means) * 0.02 == pytest.approx(amp * length, rel=1e-12)
    # intervals wholly inside the pulse have mean amp, wholly outside mean 0
    inside = (nodes[:-1] >= t_on + 0.01) & (nodes[1:] <= t_on + length - 0.01)
    outside = (nodes[1:] <= t_on - 0.01) | (nodes[:-1] >= t_on + length + 0.01)
    np.testing.assert_allclose(means[inside], amp, rtol=1e-12)
    np.testing.assert_allclose(means[outside], 0.0, atol=1e-12)


# ==== node_times, angles_at, rates_at ==========================================================
def test_node_times(rec10):
    nodes = rec10.node_times(20.0)
    assert nodes.size == 201
    np.testing.assert_allclose(nodes, np.arange(201) / 20.0, rtol=0, atol=1e-12)
    assert "positive" in error_of(rec10.node_times, 0.0)
    assert "need >= 3" in error_of(rec10.node_times, 0.15)


def test_angles_and_rates_at(rec10):
    times = np.array([0.505, 1.0, 7.333])
    a = rec10.angles_at(times, ("ankle", "hip"))
    assert a.shape == (3, 2)
    np.testing.assert_allclose(a[:, 0], 0.01 * np.sin(times), atol=1e-6)
    r = rec10.rates_at(times, ("ankle",))
    np.testing.assert_allclose(r[:, 0], 0.01 * np.cos(times), atol=1e-6)
    no_rates = dataclasses.replace(rec10, rates=None)
    r2 = no_rates.rates_at(times, ("hip",))  # finite differences of 0.02 cos t
    np.testing.assert_allclose(r2[:, 0], -0.02 * np.sin(times), atol=1e-5)


# ==== filtered =================================================================================
def _sine_recording(freq_ankle: float, freq_hip: float, rate: float = 100.0) -> Recording:
    t = np.arange(int(10 * rate) + 1) / rate
    return make(t, ankle=0.1 * np.sin(2 * np.pi * freq_ankle * t),
                hip=0.1 * np.sin(2 * np.pi * freq_hip * t), acc=np.sin(2 * np.pi * 20 * t),
                rates={"ankle": np.sin(2 * np.pi * 20 * t), "hip": np.zeros(t.size)})


def _amplitude(t, x, freq, t0=2.0, t1=8.0):
    """Least-squares amplitude of the sinusoid of ``freq`` in x over [t0, t1]."""
    m = (t >= t0) & (t <= t1)
    basis = np.column_stack([np.sin(2 * np.pi * freq * t[m]), np.cos(2 * np.pi * freq * t[m])])
    coef, *_ = np.linalg.lstsq(basis, x[m], rcond=None)
    return float(np.hypot(*coef))


def test_filter_keeps_low_and_removes_high_frequency():
    rec = _sine_recording(1.0, 20.0)
    f = rec.filtered(6.0)
    assert _amplitude(f.time, f.angles["ankle"], 1.0) == pytest.approx(0.1, rel=0.01)
    assert np.max(np.abs(f.angles["ankle"][200:801])) == pytest.approx(0.1, rel=0.01)
    assert _amplitude(f.time, f.angles["hip"], 20.0) < 0.05 * 0.1
    assert np.max(np.abs(f.angles["hip"][200:801])) < 0.05 * 0.1
    # zero lag: the filtered 1 Hz sine is in phase with the original
    assert np.corrcoef(f.angles["ankle"][200:801], rec.angles["ankle"][200:801])[0, 1] > 0.9999
    # rates are filtered too, the platform acceleration and time are not
    assert np.max(np.abs(f.rates["ankle"][200:801])) < 0.05
    np.testing.assert_array_equal(f.platform_acceleration, rec.platform_acceleration)
    np.testing.assert_array_equal(f.time, rec.time)
    assert f.meta["filter"]["cutoff_hz"] == 6.0 and f.meta["filter"]["order"] == 2
    assert "filter" not in rec.meta


@pytest.mark.parametrize("cutoff", [50.5, 60.0, 0.0, -1.0])
def test_filter_cutoff_outside_range_is_error(cutoff):
    rec = _sine_recording(1.0, 20.0)
    msg = error_of(rec.filtered, cutoff)
    assert f"{cutoff} Hz" in msg and "50 Hz" in msg
