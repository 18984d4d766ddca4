"""The time-series base shared by Recording, WalkingRecording and SignalTable."""

from __future__ import annotations

import numpy as np
import pytest

from motionid.errors import MotionIdError
from motionid.recording import Recording
from motionid.signal_table import SignalTable
from motionid.timeseries import TimeSeries, check_time
from motionid.walking import reference
from motionid.walking_recording import ANGLE_NAMES, WalkingRecording

T = np.arange(201) / 100.0  # 0-2 s at 100 Hz


def recording() -> Recording:
    return Recording(time=T, angles={"ankle": 0.1 * np.sin(T), "hip": 0.1 * np.cos(T)},
                     platform_acceleration=T.copy(), platform_velocity=0.5 * T**2)


def walking() -> WalkingRecording:
    ang = {a: 0.1 * np.sin(T + i) for i, a in enumerate(ANGLE_NAMES)}
    return WalkingRecording(T, ang, -1.2 * np.ones(T.size), reference.stance_timeline(T, 1.2),
                            meta={"source": "walk.csv"})


def table() -> SignalTable:
    y = np.sin(T)
    y[50] = np.nan  # a missing marker sample
    return SignalTable(time=T, data={"M.PosX": T.copy(), "M.PosY": y, "F": 2 * T},
                       units={"M.PosX": "m", "M.PosY": "m", "F": "N"}, source="lab.txt")


ALL = [recording, walking, table]


def error_of(fn, *args) -> str:
    with pytest.raises(MotionIdError) as info:
        fn(*args)
    return str(info.value)


@pytest.mark.parametrize("make", ALL)
def test_one_base_gives_duration_rate_and_window(make):
    ts = make()
    assert isinstance(ts, TimeSeries)
    assert ts.duration == pytest.approx(2.0) and ts.rate_hz == pytest.approx(100.0)
    w = ts.window(0.5, 1.0)
    assert type(w) is type(ts) and w.time.size == 51 and w.duration == pytest.approx(0.5)
    assert w.meta["window"] == [0.5, 1.0] and "window" not in ts.meta
    msg = error_of(ts.window, 1.5, 2.5)
    assert f"window 1.5-2.5 s lies outside the {ts.noun}, which spans 0-2 s" in msg
    assert ts.label() in msg
    assert "must be before its end" in error_of(ts.window, 1.0, 1.0)
    assert f"at least {ts.min_samples}" in error_of(ts.window, 1.0, 1.001)


@pytest.mark.parametrize("make", ALL)
def test_resampled_interpolates_every_sample_field(make):
    ts = make()
    times = np.linspace(0.25, 1.75, 7)
    r = ts.resampled(times)
    assert type(r) is type(ts)
    np.testing.assert_array_equal(r.time, times)
    assert r.meta["resampled"] == {"from_hz": pytest.approx(100.0), "samples": 7}
    for name in ts.sample_fields:
        before, after = getattr(ts, name), getattr(r, name)
        if before is None:
            assert after is None
            continue
        pairs = before.items() if isinstance(before, dict) else [("", before)]
        for key, v in pairs:
            got = after[key] if key else after
            expected = ts.held_at(v, times) if name in ts.held_fields else np.interp(times, T, v)
            np.testing.assert_allclose(got, expected, atol=1e-12)
    assert "outside the recorded span" in error_of(ts.resampled, np.linspace(1.0, 3.0, 5))
    assert "strictly increasing" in error_of(ts.resampled, np.array([0.1, 0.3, 0.2]))


def test_stance_is_held_not_interpolated():
    w = walking()
    times = np.linspace(0.0, 2.0, 37)
    r = w.resampled(times)
    assert set(np.unique(r.stance["right"])) <= {0, 1}
    _, _, stance = w.at(times)
    np.testing.assert_array_equal(r.stance["left"], stance["left"])


def test_time_checks_name_the_item_and_the_value():
    msg = error_of(Recording, [0.0, 0.2, 0.1], {"ankle": np.zeros(3)}, np.zeros(3))
    assert msg.startswith("recording: time must be strictly increasing") and "t = 0.1 s" in msg
    msg = error_of(SignalTable, [0.0], {}, {}, "short.txt")
    assert "short.txt has 1 samples; at least 2 are needed" in msg
    msg = error_of(check_time, "f.trc", np.array([0.0, np.nan]), np.array([7, 8]), "Time")
    assert "f.trc, line 8, column 'Time': time nan s" in msg
    t = T.copy()
    t[3] = np.inf
    assert "walk.csv" in error_of(lambda: WalkingRecording(t, *list(vars(walking()).values())[1:]))
    bad = dict(table().data, F=np.full(T.size, np.nan))
    msg = error_of(lambda: SignalTable(time=T, data=bad, units=table().units, source="lab.txt"))
    assert "lab.txt, column 'F'" in msg and "only marker columns may have missing values" in msg
