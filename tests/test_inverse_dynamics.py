"""2-D inverse dynamics: a static posture with an analytic answer, and real gait (rawdata.txt).

``refresults.mat`` is GaitAnalysisToolKit's own output for ``rawdata.txt`` (leg2d.m, 6 Hz with
its own filter); ours is an independent implementation, so the comparison allows the filter
difference (edges excluded, where leg2d's filter starts from zero state).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import scipy.io

from motionid.errors import MotionIdError
from motionid.io import read_dflow_mocap
from motionid.lab.inverse_dynamics import (
    SIGN_CONVENTION,
    inverse_dynamics_2d,
    inverse_dynamics_from_table,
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


def test_rawdata_agrees_with_gaitanalysistoolkit_reference(gait):
    _, res = gait
    ref = scipy.io.loadmat(DATA / "refresults.mat")["refresults"]
    inner = slice(30, -30)
    for k, j in enumerate(("hip", "knee", "ankle")):
        offset = np.pi / 2 if j == "ankle" else 0.0  # our ankle is zero at a right angle
        d_ang = res.angles[j][inner] - (ref[inner, k] + offset)
        assert np.sqrt(np.mean(d_ang ** 2)) < 0.01  # rad; seen 0.002-0.007
        corr_vel = np.corrcoef(res.velocities[j][inner], ref[inner, 3 + k])[0, 1]
        assert corr_vel > 0.99
        corr = np.corrcoef(res.moments[j][inner], ref[inner, 6 + k])[0, 1]
        rms = np.sqrt(np.mean((res.moments[j][inner] - ref[inner, 6 + k]) ** 2))
        # seen: ankle r 0.9998 / 0.012, knee 0.998 / 0.023, hip 0.950 / 0.063 N m/kg
        assert corr > {"hip": 0.93, "knee": 0.99, "ankle": 0.999}[j]
        assert rms < {"hip": 0.08, "knee": 0.04, "ankle": 0.02}[j]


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
