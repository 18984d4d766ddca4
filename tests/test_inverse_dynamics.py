"""2-D inverse dynamics: a static posture with an analytic answer, and real gait (rawdata.txt).

``refresults.mat`` is GaitAnalysisToolKit's own output for ``rawdata.txt`` (right leg only). It
was made by a 2013 leg2d.m that gave thigh and shank the foot's mass fraction and radius of
gyration, with a 4 Hz combined cut-off (``data/leg2d_refresults_settings.json`` says how this
was found). Given those settings, our independent implementation matches it; at Winter's
segment parameters the hip, and only the hip, cannot.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
import scipy.io

from motionid.errors import MotionIdError
from motionid.filters import dual_pass_cutoff, lowpass
from motionid.io import read_dflow_mocap
from motionid.lab.inverse_dynamics import (
    SIGN_CONVENTION,
    inverse_dynamics_2d,
    inverse_dynamics_from_table,
    segment_parameters,
)

DATA = Path(__file__).parent / "data"
MASS = 67.2  # kg, rawdata.txt (subject 7 of the HBM paper)


@pytest.fixture(scope="module")
def gait():
    table = read_dflow_mocap(DATA / "rawdata.txt")
    return table, inverse_dynamics_from_table(table, MASS)


def static_markers(n: int) -> dict[str, np.ndarray]:
    pts = {"shoulder": (0.0, 1.4), "hip": (0.0, 0.9), "knee": (0.0, 0.5), "ankle": (0.0, 0.08),
           "heel": (-0.05, 0.03), "toe": (0.15, 0.03)}
    return {k: np.tile(v, (n, 1)) for k, v in pts.items()}


def test_static_posture_matches_hand_calculation():
    n, mass = 200, 70.0
    t = np.arange(n) / 100.0
    fy, x_cop = 5.0 * mass, 0.05  # half the body weight-ish, centre of pressure 5 cm ahead
    grf = np.tile([0.0, fy, x_cop * fy], (n, 1))  # Mz about the origin = x_cop * Fy
    res = inverse_dynamics_2d(t, static_markers(n), grf, mass)
    m_foot, g = 0.0145, 9.81  # Winter's foot mass fraction; COM 5 cm ahead of the ankle
    ankle = x_cop * fy / mass - 0.05 * m_foot * g  # = 0.24289 N m/kg, plantarflexor
    np.testing.assert_allclose(res.moments["ankle"], ankle, atol=1e-9)
    np.testing.assert_allclose(res.moments["knee"], ankle, atol=1e-9)  # flexor (GRF ahead)
    np.testing.assert_allclose(res.moments["hip"], -ankle, atol=1e-9)  # extensor
    for j in ("hip", "knee", "ankle"):
        np.testing.assert_allclose(res.angles[j], 0.0, atol=1e-12)
        np.testing.assert_allclose(res.velocities[j], 0.0, atol=1e-12)
    np.testing.assert_allclose(res.forces["ankle"][:, 1], m_foot * g - fy / mass, atol=1e-9)


def test_rawdata_peak_ankle_moment_is_late_stance_plantarflexion(gait):
    table, res = gait
    fy = table.channel("FP2.ForY")
    m = res.moments["ankle"]
    peak = m.max()
    assert 1.3 <= peak <= 1.9  # seen: 1.805 N m/kg (refresults: 1.793)
    # the peak lies in the second half of a stance phase (vertical force > 30 N)
    i = int(np.argmax(m))
    on = fy > 30.0
    start = i - np.argmax(~on[:i][::-1])
    end = i + np.argmax(~on[i:])
    assert on[i] and (i - start) / (end - start) > 0.5
    # in swing the ankle moment is near zero
    assert np.abs(m[fy < 5.0]).max() < 0.1


def test_rawdata_gait_angles_and_moments_have_human_size(gait):
    _, res = gait
    knee = np.rad2deg(res.angles["knee"])
    assert 60 < knee.max() < 70  # peak swing knee flexion, seen 65.1 deg
    assert 0 < knee.min() < 10
    hip = np.rad2deg(res.angles["hip"])
    assert 20 < hip.max() < 26 and -8 < hip.min() < 0  # flexion 22.9, extension -5.2 deg
    assert -0.7 < res.moments["knee"].min() < -0.5  # knee extensor in early stance, -0.62


@pytest.fixture(scope="module")
def reference():
    """refresults.mat (301 x 15) and the settings it was computed with."""
    ref = scipy.io.loadmat(DATA / "refresults.mat")["refresults"]
    settings = json.loads((DATA / "leg2d_refresults_settings.json").read_text())
    return ref, settings


def _agreement(res, ref, rows=slice(None)):
    """Per joint: (correlation, RMS difference [N m/kg]) of our moments with the reference's."""
    out = {}
    for k, j in enumerate(("hip", "knee", "ankle")):
        ours, theirs = res.moments[j][rows], ref[rows, 6 + k]
        out[j] = (np.corrcoef(ours, theirs)[0, 1], np.sqrt(np.mean((ours - theirs) ** 2)))
    return out


def _with_reference_settings(table, settings, segments="all"):
    seg = settings["segments"] if segments == "all" else segments
    rate = 1.0 / np.median(np.diff(table.time))
    return inverse_dynamics_from_table(
        table, settings["body_mass_kg"], side=settings["leg"], segments=seg,
        cutoff_hz=dual_pass_cutoff(settings["combined_cutoff_hz"], rate))


def test_rawdata_matches_gaitanalysistoolkit_reference_with_its_settings(gait, reference):
    table, _ = gait
    ref, settings = reference
    res = _with_reference_settings(table, settings)
    # every sample (issue 26: |r| >= 0.98, RMS <= 0.08 N m/kg for hip, knee and ankle)
    # seen: hip 0.9897 / 0.0251, knee 0.9980 / 0.0145, ankle 1.0000 / 0.0048
    for j, (r, rms) in _agreement(res, ref).items():
        assert r >= 0.98 and rms <= 0.08, (j, r, rms)
        assert r >= {"hip": 0.985, "knee": 0.995, "ankle": 0.9995}[j], (j, r)
        assert rms <= {"hip": 0.035, "knee": 0.02, "ankle": 0.008}[j], (j, rms)
    # away from the first and last 0.3 s, where the two filters start up differently
    # seen: hip 0.9988 / 0.0083, knee 0.9997 / 0.0056, ankle 1.0000 / 0.0008
    for j, (r, rms) in _agreement(res, ref, slice(30, -30)).items():
        assert r >= 0.998 and rms <= {"hip": 0.012, "knee": 0.008, "ankle": 0.002}[j], (j, r, rms)
    inner = slice(30, -30)
    for k, j in enumerate(("hip", "knee", "ankle")):
        offset = np.pi / 2 if j == "ankle" else 0.0  # our ankle is zero at a right angle
        d_ang = res.angles[j][inner] - (ref[inner, k] + offset)
        assert np.sqrt(np.mean(d_ang ** 2)) < 5e-4  # rad; seen 0.9e-4 to 2.2e-4
        assert np.corrcoef(res.velocities[j], ref[:, 3 + k])[0, 1] > 0.999


def test_hip_disagreement_with_reference_comes_from_its_thigh_and_shank(gait, reference):
    table, res6 = gait
    ref, settings = reference
    # our documented defaults (Winter's segments, 6 Hz): the hip is off (issue 26: r = 0.94)
    default = _agreement(res6, ref)
    assert default["hip"][0] < 0.95 and default["ankle"][0] > 0.999
    # the reference's filter alone does not mend the hip ...
    winter = _with_reference_settings(table, settings, segments=None)
    assert _agreement(winter, ref)["hip"][0] < 0.95
    # ... its thigh and shank parameters do; the ankle depends on the foot alone
    theirs = _with_reference_settings(table, settings)
    assert _agreement(theirs, ref)["hip"][0] > 0.985
    np.testing.assert_allclose(winter.moments["ankle"], theirs.moments["ankle"], atol=1e-12)
    assert np.max(np.abs(winter.moments["hip"] - theirs.moments["hip"])) > 0.1
    for j in ("hip", "knee", "ankle"):
        np.testing.assert_array_equal(winter.angles[j], theirs.angles[j])


def test_segment_parameters_default_to_winter_and_check_what_is_given():
    p = segment_parameters()
    assert p["thigh"] == {"mass": 0.1, "cm_prox": 0.433, "rg_cm": 0.323}
    assert p["shank"] == {"mass": 0.0465, "cm_prox": 0.433, "rg_cm": 0.302}
    assert p["foot"] == {"mass": 0.0145, "cm_prox": 0.5, "rg_cm": 0.475}
    thigh = {"mass": 0.2, "cm_prox": 0.4, "rg_cm": 0.3}
    q = segment_parameters({"thigh": thigh})
    assert q["thigh"] == thigh and q["foot"] == p["foot"]
    with pytest.raises(MotionIdError, match="unknown segment 'trunk'"):
        segment_parameters({"trunk": thigh})
    with pytest.raises(MotionIdError, match=r"segments\['foot'\] must give exactly"):
        segment_parameters({"foot": {"mass": 0.0145}})
    with pytest.raises(MotionIdError, match=r"segments\['thigh'\]\['mass'\] .* got 10.0"):
        segment_parameters({"thigh": {**thigh, "mass": 10.0}})
    with pytest.raises(MotionIdError, match=r"\['rg_cm'\] .* got 'x'"):
        segment_parameters({"thigh": {**thigh, "rg_cm": "x"}})


def test_segment_parameters_change_the_static_moment_as_hand_calculated():
    n, mass, fy, x_cop = 200, 70.0, 350.0, 0.05
    t = np.arange(n) / 100.0
    grf = np.tile([0.0, fy, x_cop * fy], (n, 1))
    foot = {"mass": 0.03, "cm_prox": 0.5, "rg_cm": 0.475}  # twice Winter's foot
    res = inverse_dynamics_2d(t, static_markers(n), grf, mass, segments={"foot": foot})
    np.testing.assert_allclose(res.moments["ankle"], x_cop * fy / mass - 0.05 * 0.03 * 9.81,
                               atol=1e-9)


def test_dual_pass_cutoff_puts_the_zero_lag_filter_at_minus_3_db():
    rate = 100.0
    assert dual_pass_cutoff(6.0, rate) == pytest.approx(7.4309, abs=1e-4)  # ~ 6 / 0.802
    t = np.arange(4000) / rate
    for f, order in ((4.0, 2), (6.0, 2), (6.0, 4)):
        x = np.sin(2 * np.pi * f * t)
        y = lowpass(x, rate, dual_pass_cutoff(f, rate, order), order)
        amp = np.sqrt(2.0) * np.std(y[500:-500])
        assert amp == pytest.approx(1 / np.sqrt(2.0), abs=2e-3), (f, order, amp)
    with pytest.raises(MotionIdError, match="cut-off 60 Hz"):
        dual_pass_cutoff(60.0, rate)


def test_uneven_time_stamps_are_resampled():
    n, mass = 200, 70.0
    rng = np.random.default_rng(1)
    t = np.arange(n) / 100.0 + rng.uniform(-0.002, 0.002, n)
    grf = np.tile([0.0, 350.0, 17.5], (n, 1))
    res = inverse_dynamics_2d(t, static_markers(n), grf, mass)
    np.testing.assert_allclose(res.moments["ankle"], 0.24289, atol=1e-4)


def test_bad_inputs():
    n = 50
    t = np.arange(n) / 100.0
    mk = static_markers(n)
    grf = np.zeros((n, 3))
    with pytest.raises(MotionIdError, match="kilograms"):
        inverse_dynamics_2d(t, mk, grf, 67200.0)
    with pytest.raises(MotionIdError, match=r"\['toe'\]"):
        inverse_dynamics_2d(t, {k: v for k, v in mk.items() if k != "toe"}, grf, 70.0)
    mk["knee"] = mk["knee"].copy()
    mk["knee"][10] = np.nan
    with pytest.raises(MotionIdError, match="'knee' is missing at t = 0.1 s"):
        inverse_dynamics_2d(t, mk, grf, 70.0)


def test_sign_convention_is_stated():
    assert "plantarflexion" in SIGN_CONVENTION and "per kg" in SIGN_CONVENTION
