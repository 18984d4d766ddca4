"""Each controller of the family identified from synthetic data whose answer is known.

LSCTD and the lookup table contain the generating law exactly and both recover it. LSCTD only
without process noise: with 0.05 N m of (unmodeled) torque noise the deterministic fit at the
true gains is worse (objective 7.4e-8 rad^2, 0.0156 deg) than at gains far from them (4.9e-8,
0.0127 deg), so the optimum itself moves; this is the bias the stochastic method addresses.
"""

import numpy as np
import pytest

from motionid import identify
from motionid.controllers import FPD, LSCTD, LookupTable
from motionid.demo import TRUE_PARAMETERS
from motionid.standing.simulate import synthetic_recording

NOISE = {"process_noise": 0.05, "sensor_noise": 0.0, "measurement_noise": 0.0002}


def fpd_split_over_delays():
    """FPD gains spread over the present state and the 60 ms delayed one (stable)."""
    g = np.array([TRUE_PARAMETERS["fpd"][k] for k in FPD.parameter_names[:8]])
    return np.r_[0.7 * g, 0.3 * g, TRUE_PARAMETERS["fpd"]["ref_ankle"],
                 TRUE_PARAMETERS["fpd"]["ref_hip"]]


@pytest.mark.slow
def test_lsctd_gains_recovered(plant):
    ctrl = LSCTD(delays=(0.0, 0.06))
    true = fpd_split_over_delays()
    rec = synthetic_recording(plant, ctrl, true, duration=20.0, seed=21,
                              **{**NOISE, "process_noise": 0.0})
    guess = np.r_[np.array([TRUE_PARAMETERS["fpd"][k] for k in FPD.parameter_names[:8]]),
                  np.zeros(8), 0.0, 0.0]
    res = identify(rec.window(1.0, 20.0), ctrl, plant=plant, starts=0, initial=[guess],
                   workers=1, nodes_per_second=100)
    # The split between the present and the 60 ms gain matrix is weakly determined (as the
    # passive/active split of FPDTD); the steady-state sum K0 + K1 and the fit are what the
    # data fix.
    got = ctrl.gain_matrices(res.best.parameters).sum(axis=0)
    want = ctrl.gain_matrices(true).sum(axis=0)
    print("LSCTD summed gains", got.round(1).tolist(), "true", want.round(1).tolist())
    big = np.abs(want) > 100
    np.testing.assert_allclose(got[big], want[big], rtol=0.1)
    assert np.degrees(res.best.rms_total) < 0.02


def test_table_recovers_a_pd_law(plant):
    generator = LookupTable(points=5)
    pd = TRUE_PARAMETERS["pd"]
    rec = synthetic_recording(plant, generator, generator.embed_pd(pd), duration=15.0, seed=22,
                              **NOISE)
    table = LookupTable.for_data(rec, points=5)  # the grid spans the data, from zero torques
    assert table.ranges["ankle"][0] < rec.angles["ankle"].min() < table.ranges["ankle"][0] + 0.01
    res = identify(rec, table, plant=plant, starts=0, initial=[np.zeros(table.n_p)], workers=1,
                   solver_options={"max_iter": 300})
    s = table.summary(res.best.parameters)
    assert s["stiffness_ankle_from_ankle"] == pytest.approx(pd["kp_ankle"], rel=0.03)
    assert s["stiffness_hip_from_hip"] == pytest.approx(pd["kp_hip"], rel=0.05)
    assert s["damping_ankle_from_ankle_rate"] == pytest.approx(pd["kd_ankle"], rel=0.15)
    assert np.degrees(res.best.rms_total) < 0.02
