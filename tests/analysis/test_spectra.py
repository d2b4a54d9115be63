"""Welch response spectra against analytic spectra of white noise, a sinusoid and AR(1) noise."""

from __future__ import annotations

import numpy as np
import pytest

from posmoor.analysis.spectra import response_spectrum, significant_value, spectral_moment

FS = 10.0  # [Hz]
N = 2**16


def _t(n: int = N) -> np.ndarray:
    return np.arange(n) / FS


def test_white_noise_level_and_variance():
    sigma = 2.0
    x = sigma * np.random.default_rng(0).standard_normal(N)
    omega, S = response_spectrum(_t(), x)
    # Variance sigma^2 spread evenly over 0..pi fs [rad/s].
    level = sigma**2 / (np.pi * FS)
    assert omega[-1] == pytest.approx(np.pi * FS)
    assert np.mean(S[1:-1]) == pytest.approx(level, rel=0.02)
    assert spectral_moment(omega, S) == pytest.approx(sigma**2, rel=0.02)


def test_sinusoid_energy_and_frequency():
    amp, w1 = 0.7, 2.3
    t = _t()
    x = 5.0 + amp * np.sin(w1 * t + 0.4)
    omega, S = response_spectrum(t, x)
    d_omega = omega[1] - omega[0]
    assert abs(omega[np.argmax(S)] - w1) <= d_omega
    assert spectral_moment(omega, S) == pytest.approx(amp**2 / 2.0, rel=0.02)
    assert significant_value(omega, S) == pytest.approx(2.0 * np.sqrt(2.0) * amp, rel=0.01)


def test_ar1_spectrum_matches_analytic_and_integrates_to_variance():
    # x_k = phi x_{k-1} + e_k has the one-sided density in Hz
    # S_f = (2 sigma_e^2 / fs) / |1 - phi exp(-i 2 pi f / fs)|^2, and variance
    # sigma_e^2 / (1 - phi^2) (Priestley 1981, section 4.4).
    phi, sigma_e = 0.9, 0.5
    e = sigma_e * np.random.default_rng(3).standard_normal(N)
    x = np.empty(N)
    x[0] = e[0] / np.sqrt(1.0 - phi**2)
    for k in range(1, N):
        x[k] = phi * x[k - 1] + e[k]
    omega, S = response_spectrum(_t(), x, nperseg=1024)

    f = omega / (2.0 * np.pi)
    s_f = (2.0 * sigma_e**2 / FS) / np.abs(1.0 - phi * np.exp(-2j * np.pi * f / FS)) ** 2
    band = (omega > 0.2) & (omega < 0.9 * np.pi * FS)
    # 127 averaged segments: the estimate scatters by about 9 % (1 / sqrt(127)) per bin.
    ratio = S[band] / (s_f[band] / (2.0 * np.pi))
    assert np.median(ratio) == pytest.approx(1.0, abs=0.03)
    assert np.all(np.abs(ratio - 1.0) < 0.45)
    assert spectral_moment(omega, S) == pytest.approx(np.var(x), rel=0.02)
    assert spectral_moment(omega, S) == pytest.approx(sigma_e**2 / (1.0 - phi**2), rel=0.05)


def test_significant_value_of_a_flat_spectrum():
    omega = np.linspace(0.0, 2.0, 201)
    S = np.full_like(omega, 0.25)  # m0 = 0.5 [m^2]
    assert significant_value(omega, S) == pytest.approx(4.0 * np.sqrt(0.5), rel=1e-12)
    assert spectral_moment(omega, S, 2) == pytest.approx(0.25 * 2.0**3 / 3.0, rel=1e-4)


def test_non_uniform_time_raises():
    t = np.sort(np.random.default_rng(1).uniform(0.0, 100.0, 1000))
    with pytest.raises(ValueError, match="uniformly"):
        response_spectrum(t, np.sin(t))


def test_segment_longer_than_the_record_is_the_record_quietly():
    """nperseg > n (a short study case) is clipped to n without scipy's UserWarning: the
    spectrum equals the one-segment periodogram, which still integrates to the variance."""
    import warnings

    amp, w1, n = 0.7, 2.3, 1000
    t = _t(n)
    x = amp * np.sin(w1 * t)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # any warning fails the test
        w_long, s_long = response_spectrum(t, x, nperseg=4 * n)
    w_n, s_n = response_spectrum(t, x, nperseg=n)
    np.testing.assert_array_equal(w_long, w_n)
    np.testing.assert_array_equal(s_long, s_n)
    # a Hann window over one 100-s segment: the variance within its leakage, a few percent
    assert spectral_moment(w_n, s_n) == pytest.approx(np.var(x), rel=0.05)
    with pytest.raises(ValueError, match="nperseg=1"):
        response_spectrum(t, x, nperseg=1)
