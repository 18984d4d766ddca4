"""The NumPy low-pass (:mod:`motionid.filters`) against SciPy's ``butter`` + ``sosfiltfilt``,
which it replaces to keep ``scipy.signal`` out of the standing identification's imports."""

import numpy as np
import pytest
from scipy import signal

from motionid.errors import MotionIdError
from motionid.filters import _BLOCK, butter_sos, lowpass, sosfiltfilt


def _sorted(z):
    return np.array(sorted(np.asarray(z), key=lambda c: (round(c.real, 9), c.imag)))


@pytest.mark.parametrize("order", range(1, 9))
@pytest.mark.parametrize("fraction", [0.01, 0.12, 0.3, 0.45])
def test_the_design_has_scipys_poles_zeros_and_gain(order, fraction):
    rate = 200.0
    want = signal.sos2zpk(signal.butter(order, fraction * rate, fs=rate, output="sos"))
    got = signal.sos2zpk(butter_sos(order, fraction * rate, rate))
    assert np.allclose(_sorted(got[1]), _sorted(want[1]), atol=1e-12)
    assert np.allclose(_sorted(got[0]), _sorted(want[0]), atol=1e-7)  # -1, a double root
    assert got[2] == pytest.approx(want[2], rel=1e-12)


@pytest.mark.parametrize("order", [1, 2, 3, 4, 6])
@pytest.mark.parametrize("n", [2, 5, _BLOCK - 1, _BLOCK, _BLOCK + 1, 1001])
def test_the_forward_backward_filter_is_scipys(order, n):
    """Lengths around the block size and shorter than the default padding; 1-D and 2-D."""
    rng = np.random.default_rng(order * 1000 + n)
    rate, cutoff = 50.0, 6.0
    sos = signal.butter(order, cutoff, fs=rate, output="sos")
    padlen = min(3 * (2 * len(sos) + 1), n - 1)
    x = rng.standard_normal((n, 3)).cumsum(axis=0)
    want = signal.sosfiltfilt(sos, x, axis=0, padlen=padlen)
    assert np.allclose(sosfiltfilt(butter_sos(order, cutoff, rate), x, padlen), want,
                       rtol=0, atol=1e-12 * np.abs(x).max())
    if n * cutoff / rate < 1:  # lowpass refuses a record shorter than one cycle
        return
    assert np.allclose(lowpass(x, rate, cutoff, order), want, rtol=0,
                       atol=1e-12 * np.abs(x).max())
    assert np.allclose(lowpass(x[:, 0], rate, cutoff, order), want[:, 0], rtol=0,
                       atol=1e-12 * np.abs(x).max())


def test_a_constant_passes_unchanged_and_the_cutoff_is_minus_six_db():
    rate, cutoff = 100.0, 5.0
    assert np.allclose(lowpass(np.full(300, 2.5), rate, cutoff), 2.5, atol=1e-12)
    t = np.arange(20000) / rate
    y = lowpass(np.sin(2 * np.pi * cutoff * t), rate, cutoff)
    middle = slice(2000, -2000)
    assert np.abs(y[middle]).max() == pytest.approx(0.5, abs=2e-3)  # -3 dB per pass, twice


def test_a_cutoff_out_of_range_is_refused():
    with pytest.raises(MotionIdError, match="between 0 and half the sampling rate"):
        lowpass(np.zeros(100), 50.0, 25.0)
