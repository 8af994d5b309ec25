"""The overlapping Allan deviation: against allantools, and against white-noise theory.

Expected values: ``allantools.oadev(..., data_type="freq")`` (an independent
implementation of the same estimator, W. J. Riley, NIST SP 1065), and the closed form
``sigma(tau) = sigma_0 sqrt(T0 / tau)`` of white rate noise (IEEE Std 952, Annex C).
"""

import allantools
import numpy as np
import pytest

from gyroctl import ParameterError
from gyroctl.allan import allan_deviation, octave_taus


def records():
    rng = np.random.default_rng(7)
    white = rng.standard_normal(20_001)
    walk = np.cumsum(rng.standard_normal(20_001)) * 1e-2 + white
    return {"white": white, "white plus rate random walk": walk}


@pytest.mark.parametrize("name", ["white", "white plus rate random walk"])
def test_equals_allantools(name):
    y = records()[name]
    for taus in (None, [0.02, 0.05, 0.37, 10.0, 100.0]):
        t, adev = allan_deviation(y, 0.01, taus)
        t_ref, adev_ref, _, _ = allantools.oadev(y, rate=100.0, data_type="freq", taus=t)
        np.testing.assert_allclose(t, t_ref, rtol=1e-12)
        # The same estimator (M - 2m + 1 terms): rounding only (measured 1e-15).
        np.testing.assert_allclose(adev, adev_ref, rtol=1e-9)


def test_white_noise_follows_the_closed_form():
    # sigma(tau) = sigma_0 sqrt(T0 / tau). Confidence: the estimate of sigma from
    # n = M / m independent clusters has a relative standard deviation of about
    # 1 / sqrt(2 (n - 1)); the overlapping estimator does better. A band of 4 such
    # deviations (a false alarm below 1e-4 per point) holds every point.
    sigma0, t0, n = 3.0, 1e-3, 200_000
    y = sigma0 * np.random.default_rng(11).standard_normal(n)
    taus, adev = allan_deviation(y, t0)
    clusters = n / np.rint(taus / t0)
    keep = clusters >= 20
    expected = sigma0 * np.sqrt(t0 / taus[keep])
    band = 4.0 / np.sqrt(2.0 * (clusters[keep] - 1.0))
    assert np.all(np.abs(adev[keep] / expected - 1.0) < band)
    # The default cluster times are octaves from T0 to half the record.
    np.testing.assert_allclose(taus, t0 * 2.0 ** np.arange(taus.size))
    assert 2 * taus[-1] <= (n - 1) * t0 < 4 * taus[-1]
    assert octave_taus(9, 1.0).tolist() == [1.0, 2.0, 4.0]


def test_bad_records_and_taus_are_named():
    with pytest.raises(ParameterError, match="at least 3 samples"):
        allan_deviation([1.0, 2.0], 1.0)
    with pytest.raises(ParameterError, match="sample_time"):
        allan_deviation(np.zeros(10), 0.0)
    with pytest.raises(ParameterError, match=r"taus = 0\.015"):
        allan_deviation(np.zeros(100), 0.01, taus=[0.015])
    with pytest.raises(ParameterError, match="half the record"):
        allan_deviation(np.zeros(100), 0.01, taus=[0.6])
    with pytest.raises(ParameterError, match="finite"):
        allan_deviation([0.0, np.nan, 1.0], 1.0)
