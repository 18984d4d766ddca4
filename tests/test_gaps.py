"""Gap filling (PCHIP), gap reports, and sagittal joint angles from markers."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

from motionid.errors import MotionIdError
from motionid.io import SignalTable, read_dflow_mocap
from motionid.lab.markers import (
    fill_gaps,
    format_gap_report,
    gap_report,
    missing_mask,
    platform_motion,
    runs,
    sagittal_angles,
    segment_angle,
)

DATA = Path(__file__).parent / "data"
sys.path.insert(0, str(DATA))
from make_dflow_fixture import truth  # noqa: E402


def one_marker(x, y, z, t=None) -> SignalTable:
    t = np.arange(len(x)) / 100.0 if t is None else t
    cols = {"M.PosX": np.asarray(x, float), "M.PosY": np.asarray(y, float),
            "M.PosZ": np.asarray(z, float)}
    return SignalTable(time=t, data=cols, units={c: "m" for c in cols}, frame="dflow")


def test_zeros_and_nan_are_gaps_and_pchip_recovers_a_smooth_path():
    t = np.arange(300) / 100.0
    x, y, z = 0.3 + 0.1 * np.sin(2 * t), 1.0 + 0.05 * np.cos(3 * t), 0.2 + 0.02 * t
    xg, yg, zg = x.copy(), y.copy(), z.copy()
    xg[100:108] = yg[100:108] = zg[100:108] = 0.0  # D-Flow: exact zeros
    yg[200:203] = np.nan  # another format: NaN in one coordinate
    table = one_marker(xg, yg, zg, t)
    filled, report = fill_gaps(table, max_gap_frames=20)
    (r,) = report
    assert r.gaps == [(100, 8), (200, 3)] and r.unfilled == []
    assert r.missing_frames == 11 and r.missing_percent == pytest.approx(100 * 11 / 300)
    assert r.longest_gap_frames == 8
    err = np.abs(filled.marker("M") - np.column_stack([x, y, z])).max()
    assert err < 5e-4  # PCHIP over an 8-frame gap of a 10 cm sine: 0.33 mm seen


def test_long_and_edge_gaps_are_reported_not_bridged():
    n = 400
    x = np.linspace(0.1, 0.5, n)
    xg = x.copy()
    xg[:3] = np.nan  # start: nothing to interpolate from
    xg[100:160] = np.nan  # 60 frames, over a limit of 50
    xg[300:305] = np.nan  # short: filled
    filled, (r,) = fill_gaps(one_marker(xg, x + 1, x), max_gap_frames=50)
    assert r.unfilled == [(0, 3), (100, 60)]
    out = filled.marker("M")[:, 0]
    assert np.isnan(out[:3]).all() and np.isnan(out[100:160]).all()
    np.testing.assert_allclose(out[300:305], x[300:305], atol=1e-12)
    text = format_gap_report([r], 50)
    assert "0+3, 100+60" in text and "longer than 50 frames" in text
    # without a limit the 60-frame gap is filled; the edge gap still is not
    _, (r2,) = fill_gaps(one_marker(xg, x + 1, x), max_gap_frames=None)
    assert r2.unfilled == [(0, 3)]


def test_a_single_exact_zero_coordinate_is_not_a_gap():
    x = np.array([0.0, 0.1, 0.2, 0.3])
    assert missing_mask(np.column_stack([x, x + 1, x + 2])).tolist() == [False] * 4
    assert runs(np.array([1, 1, 0, 1, 0, 0, 1], bool)) == [(0, 2), (3, 1), (6, 1)]


def test_gap_limit_must_be_a_positive_whole_number():
    with pytest.raises(MotionIdError, match="max_gap_frames"):
        fill_gaps(one_marker([1, 2, 3], [1, 2, 3], [1, 2, 3]), max_gap_frames=0)


def test_gap_report_of_rawdata_like_table_iv():
    report = {r.marker: r for r in gap_report(read_dflow_mocap(DATA / "rawdata.txt"))}
    # real file: RLM misses 5 of 301 frames (1.66 %) in 2 gaps, the longest 4 frames
    assert report["RLM"].missing_frames == 5 and report["RLM"].longest_gap_frames == 4
    assert report["RLM"].missing_percent == pytest.approx(1.661, abs=1e-3)
    assert report["RLEK"].longest_gap_frames == 3 and report["RHEE"].missing_frames == 0


def test_segment_angle_convention():
    # proximal point straight above: 0; behind (-x): positive (counter-clockwise)
    dist = np.zeros((2, 2))
    prox = np.array([[0.0, 1.0], [-np.sin(0.2), np.cos(0.2)]])
    np.testing.assert_allclose(segment_angle(prox, dist), [0.0, 0.2])


def test_angles_from_the_dflow_fixture_match_the_stick_figure():
    table = read_dflow_mocap(DATA / "dflow" / "mocap-module-001.txt")
    filled, report = fill_gaps(table)
    assert {r.marker: r.gaps for r in report if r.gaps} == {"LACR": [(120, 3)],
                                                             "RLM": [(50, 5)]}
    th_a, th_h, _ = truth(table.time - 100.0)
    for side in ("R", "L", "both"):
        ang = sagittal_angles(filled, side=side)
        np.testing.assert_allclose(ang["ankle"], th_a, atol=3e-5)
        np.testing.assert_allclose(ang["hip"], th_h, atol=3e-5)
        np.testing.assert_allclose(ang["trunk"], th_a + th_h, atol=3e-5)
        np.testing.assert_allclose(ang["knee"], 0.0, atol=1e-4)  # straight leg
    zeroed = sagittal_angles(filled, side="both", zero_window=(100.0, 100.5))
    keep = (table.time >= 100.0) & (table.time <= 100.5)
    assert abs(zeroed["ankle"][keep].mean()) < 1e-12
    np.testing.assert_allclose(zeroed["ankle"] - th_a, -th_a[keep].mean(), atol=3e-5)


def test_angles_refuse_unfilled_gaps():
    table = read_dflow_mocap(DATA / "dflow" / "mocap-module-001.txt")
    filled, _ = fill_gaps(table, max_gap_frames=2)  # RLM's 5-frame gap stays
    with pytest.raises(MotionIdError, match="'RLM' is missing at t = 100.5"):
        sagittal_angles(filled, side="R")
    with pytest.raises(MotionIdError, match="side must be"):
        sagittal_angles(filled, side="X")


def test_platform_motion_from_treadmill_markers():
    table = read_dflow_mocap(DATA / "dflow" / "mocap-module-001.txt")
    x, v, a, used = platform_motion(table, ["T1", "T2", "T3", "T4", "T5"])
    assert used == ["T1", "T2", "T3", "T4", "T5"]
    _, _, xp = truth(table.time - 100.0)
    w = 2 * np.pi * 0.4
    inner = slice(30, -30)  # away from the filter's end effects
    np.testing.assert_allclose(x[inner], xp[inner], atol=2e-5)
    np.testing.assert_allclose(a[inner], -w * w * xp[inner], atol=1e-3)  # peak 0.126 m/s^2
    with pytest.raises(MotionIdError, match="none of the platform markers"):
        platform_motion(table, ["P1"])
