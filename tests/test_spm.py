"""SPM{t} with random field theory against spm1d, and the EMG comparison on synthetic EMG."""

from __future__ import annotations

import numpy as np
import pytest

from motionid.errors import MotionIdError
from motionid.lab.emg import compare_emg, envelope_cycles
from motionid.lab.spm import estimate_fwhm, spm_ttest


def _spm1d_cases():
    spm1d = pytest.importorskip("spm1d")
    t2, tp = spm1d.data.uv1d.t2, spm1d.data.uv1d.tpaired
    return spm1d, [(t2.SimulatedTwoLocalMax, False), (t2.PlantarArchAngle, False),
                   (t2.SmallSampleLargePosNegEffects, False), (tp.PlantarArchAngle, True)]


def test_spm_matches_spm1d_on_its_own_example_data():
    spm1d, cases = _spm1d_cases()
    for cls, paired in cases:
        ya, yb = cls().get_data()
        ours = spm_ttest(ya, yb, paired=paired)
        ref = (spm1d.stats.ttest_paired(ya, yb) if paired
               else spm1d.stats.ttest2(ya, yb, equal_var=True))
        inf = ref.inference(0.05, two_tailed=True, interp=True)
        assert np.allclose(ours.t, ref.z, atol=1e-10)
        assert ours.fwhm == pytest.approx(inf.fwhm, rel=1e-12)
        assert ours.threshold == pytest.approx(inf.zstar, abs=1e-8)
        assert len(ours.clusters) == len(inf.clusters)
        for c, r in zip(ours.clusters, inf.clusters, strict=True):
            assert (c.start, c.end) == pytest.approx(tuple(r.endpoints), abs=1e-6)
            assert c.p == pytest.approx(r.P, abs=1e-8)


def test_spm1d_example_result_by_the_numbers():
    # spm1d 0.4.55, SimulatedTwoLocalMax, ttest2(equal_var=True), alpha 0.05 two-tailed:
    # t* = 4.0659, clusters 22.96-26.81 (p = 0.0296) and 75.19-76.79 (p = 0.0456)
    spm1d, _ = _spm1d_cases()
    ya, yb = spm1d.data.uv1d.t2.SimulatedTwoLocalMax().get_data()
    r = spm_ttest(ya, yb)
    assert r.threshold == pytest.approx(4.0659, abs=1e-4)
    assert [(round(c.start, 2), round(c.end, 2), round(c.p, 4)) for c in r.clusters] == [
        (22.96, 26.81, 0.0296), (75.19, 76.79, 0.0456)]


def test_fwhm_of_smoothed_noise_is_its_smoothing():
    rng = np.random.default_rng(1)
    q = np.arange(400)
    kern = np.exp(-0.5 * ((q[:61] - 30) / (20 / 2.3548)) ** 2)  # Gaussian of FWHM 20 nodes
    y = np.array([np.convolve(rng.standard_normal(460), kern, mode="valid")[:400]
                  for _ in range(200)])
    assert estimate_fwhm(y - y.mean(axis=0)) == pytest.approx(20.0, rel=0.1)


def _synthetic_emg(rng, cycles: int, bump: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Raw EMG (1 kHz): noise times an activation with a burst at 60 % of each cycle (height
    1 + bump) and a burst at 15 % (height 1) in every condition."""
    rate = 1000.0
    hs = np.cumsum(np.r_[0.5, rng.uniform(1.0, 1.2, cycles)])
    t = np.arange(0.0, hs[-1] + 0.5, 1.0 / rate)
    phase = np.interp(t, hs, np.arange(hs.size), left=-1, right=-1)
    f = phase - np.floor(phase)
    act = 0.1 + np.exp(-0.5 * ((f - 0.15) / 0.04) ** 2) + (1 + bump) * np.exp(
        -0.5 * ((f - 0.6) / 0.05) ** 2)
    return t, act * rng.standard_normal(t.size), hs


def test_emg_pipeline_finds_the_known_difference_and_nothing_else():
    rng = np.random.default_rng(7)
    ta, ea, ha = _synthetic_emg(rng, 25, 0.0)
    tb, eb, hb = _synthetic_emg(rng, 25, 0.6)
    ca = envelope_cycles(ta, {"rf": ea}, ha)
    cb = envelope_cycles(tb, {"rf": eb}, hb)
    assert ca.cycles["rf"].shape == (25, 101)
    res = compare_emg(ca, cb)["rf"]
    sig = res.spm.significant()
    assert sig[55:66].all()  # the burst at 60 % is larger in b
    assert not sig[:45].any() and not sig[75:].any()
    assert all(c.sign == -1 for c in res.spm.clusters if c.p < 0.05)  # a - b < 0
    assert res.mean_b[60] > 1.3 * res.mean_a[60]
    assert abs(res.mean_b[15] / res.mean_a[15] - 1) < 0.15


def test_spm_bad_input():
    a = np.ones((5, 101))
    with pytest.raises(MotionIdError, match="same nodes"):
        spm_ttest(a, np.ones((5, 50)))
    with pytest.raises(MotionIdError, match="zero variance"):
        spm_ttest(a, a + 1)
    with pytest.raises(MotionIdError, match="equal numbers"):
        spm_ttest(np.random.default_rng(0).normal(size=(5, 101)),
                  np.random.default_rng(1).normal(size=(4, 101)), paired=True)
