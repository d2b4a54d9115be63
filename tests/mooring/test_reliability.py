"""Line reliability index (thesis eq. 3.47) against hand calculations and Monte Carlo."""

from __future__ import annotations

import numpy as np
import pytest

from posmoor.mooring.reliability import (
    line_reliability_indices,
    reliability_index,
    reliability_index_gumbel,
    reliability_index_gust,
)
from posmoor.stats.extremes import (
    Gumbel,
    MovingWindowExtremes,
    fit_weibull_series,
    gust_factor,
)

DT = 0.5  # [s]


def test_eq_3_47_and_the_dynamic_scatter_term_by_hand():
    # Line: MBL 10 MN with CoV 5 % -> sigma_c = 0.5 MN. Tension: mean 4 MN, std 0.5 MN, k = 3.7.
    # T_ex = 4 + 3.7 * 0.5 = 5.85 MN; eq. 3.47: (10 - 5.85) / 0.5 = 8.3.
    assert reliability_index_gust(10e6, 0.05, 4e6, 0.5e6, 3.7) == pytest.approx(8.3, rel=1e-12)
    # With the scatter of the extreme of 1080 Rayleigh peaks:
    # sigma_ex = pi 0.5e6 / (sqrt 6 sqrt(2 ln 1080)) = 1.570796e6 / (2.449490 * 3.737570)
    #          = 171 575 N; delta = 4.15e6 / sqrt(0.5e6^2 + 171 575^2) = 4.15e6 / 528 619.
    s_ex = 1.5707963e6 / (2.4494897 * 3.7375704)
    assert s_ex == pytest.approx(171_575.0, rel=1e-5)
    delta = reliability_index_gust(10e6, 0.05, 4e6, 0.5e6, 3.7, n_peaks=1080)
    assert delta == pytest.approx(4.15e6 / np.hypot(0.5e6, s_ex), rel=1e-7)
    assert delta == pytest.approx(7.8507, abs=1e-3)
    # The thesis' remark: leaving the dynamic term out overstates the index.
    assert delta < 8.3


def test_index_is_per_line_and_broadcasts():
    d = reliability_index([10e6, 8e6, 12e6], 0.05, [5e6, 5e6, 5e6], [0.0, 3e5, 4e5])
    np.testing.assert_allclose(
        d, [5e6 / 0.5e6, 3e6 / np.hypot(0.4e6, 3e5), 7e6 / np.hypot(0.6e6, 4e5)], rtol=1e-12
    )


def test_gumbel_second_moment_index_uses_eq_3_43_mean_and_gumbel_std():
    g = Gumbel(u=5.0e6, alpha=1.0 / 2.0e5)
    mean = 5.0e6 + 0.5772156649015329 * 2.0e5  # eq. 3.43
    std = np.pi * 2.0e5 / np.sqrt(6.0)
    expected = (9.0e6 - mean) / np.hypot(0.05 * 9.0e6, std)
    assert reliability_index_gumbel(9.0e6, 0.05, g) == pytest.approx(expected, rel=1e-12)


def test_exact_gumbel_index_against_monte_carlo():
    # A line close to its limit, so that P_f (~ 2 %) is within reach of sampling.
    mu, cov, g = 6.0e6, 0.06, Gumbel(u=5.0e6, alpha=1.0 / 2.0e5)
    rng = np.random.default_rng(8)
    n = 2_000_000
    r = rng.normal(mu, cov * mu, n)
    s = g.u - np.log(-np.log(rng.random(n))) / g.alpha
    pf = np.mean(r < s)
    from scipy.stats import norm

    beta_mc = -norm.ppf(pf)
    d_pf = np.sqrt(pf * (1 - pf) / n) / norm.pdf(beta_mc)  # scatter of beta_mc
    beta = reliability_index_gumbel(mu, cov, g, exact=True)
    assert beta == pytest.approx(beta_mc, abs=4.0 * d_pf)
    # The Gumbel's heavy upper tail makes the exact index lower than the second-moment one.
    assert beta < reliability_index_gumbel(mu, cov, g)


def test_exact_gumbel_index_tends_to_eq_3_47_for_a_sharp_extreme():
    # A Gumbel of tiny spread is a deterministic extreme at u: eq. 3.47 exactly.
    g = Gumbel(u=5.0e6, alpha=1.0 / 10.0)
    beta = reliability_index_gumbel(9.0e6, 0.05, g, exact=True)
    assert beta == pytest.approx((9.0e6 - 5.0e6) / (0.05 * 9.0e6), rel=1e-4)


def _tension(seed: int, mean: float, std: float, hours: float) -> np.ndarray:
    """Narrow-band Gaussian tension record around T0 = 10 s, seeded (FFT-grid harmonics)."""
    n = int(hours * 3600 / DT)
    w = 2.0 * np.pi * np.fft.rfftfreq(n, DT)
    on = np.abs(w - 2.0 * np.pi / 10.0) <= 0.1 * 2.0 * np.pi / 10.0
    a = np.where(on, np.sqrt(2.0 / on.sum()), 0.0)
    ph = np.random.default_rng(seed).uniform(0.0, 2.0 * np.pi, w.size)
    return mean + std * np.fft.irfft(a * np.exp(1j * ph) * (n / 2.0), n)


def test_online_indices_match_the_offline_fits_of_each_line():
    x = [_tension(1, 4.0e6, 3.0e5, 2.0), _tension(2, 2.5e6, 1.5e5, 2.0)]
    windows = [MovingWindowExtremes(window=3600.0, dt=DT) for _ in x]
    for w, xi in zip(windows, x, strict=True):
        w.push(xi)
    mbl = np.array([12e6, 12e6])
    d = line_reliability_indices(windows, mbl, 0.05)
    expect = []
    for xi in x:
        f = fit_weibull_series(xi[-7200:], DT)
        g = f.gumbel(f.n_in(10800.0))
        expect.append(reliability_index(12e6, 0.05, g.mean, g.std))
    np.testing.assert_allclose(d, np.ravel(expect), rtol=1e-12)
    # The gust route with the Gaussian k gives nearly the same index on Gaussian tensions.
    dg = line_reliability_indices(windows, mbl, 0.05, route="gust")
    np.testing.assert_allclose(dg, d, rtol=0.03)
    n = 10800.0 / windows[0].tz()
    by_hand = reliability_index_gust(
        12e6, 0.05, windows[0].mean, windows[0].std, gust_factor(n), n_peaks=n
    )
    assert dg[0] == pytest.approx(float(by_hand), rel=1e-12)
    # The more loaded line 1 is the less reliable.
    assert d[0] < d[1]


def test_bad_input_raises_clear_errors():
    with pytest.raises(ValueError, match=r"mbl_cov=-0\.05: coefficient of variation .* >= 0"):
        reliability_index(10e6, -0.05, 5e6)
    with pytest.raises(ValueError, match=r"mbl_mean=0\.0: mean breaking strength .* > 0"):
        reliability_index(0.0, 0.05, 5e6)
    with pytest.raises(ValueError, match=r"extreme_std=-1\.0: must be finite and >= 0"):
        reliability_index(10e6, 0.05, 5e6, -1.0)
    with pytest.raises(ValueError, match="mbl_cov=0 and extreme_std=0"):
        reliability_index(10e6, 0.0, 5e6)
    with pytest.raises(ValueError, match=r"std=-1\.0"):
        reliability_index_gust(10e6, 0.05, 4e6, -1.0, 3.5)
    with pytest.raises(ValueError, match=r"k=-3\.5: gust factor"):
        reliability_index_gust(10e6, 0.05, 4e6, 1e5, -3.5)
    with pytest.raises(ValueError, match=r"n_peaks=1: number of peaks must exceed 1"):
        reliability_index_gust(10e6, 0.05, 4e6, 1e5, 3.5, n_peaks=1)
    with pytest.raises(ValueError, match="windows: 0 lines"):
        line_reliability_indices([], 10e6, 0.05)
    w = MovingWindowExtremes(window=600.0, dt=DT)
    with pytest.raises(ValueError, match="window: 0 samples pushed"):
        line_reliability_indices([w], 10e6, 0.05)
    w.push(_tension(3, 4e6, 3e5, 0.05))  # 180 s: about 18 cycles, fewer than 20 peaks
    with pytest.raises(ValueError, match=r"peaks in 180 s; at least 20"):
        line_reliability_indices([w], 10e6, 0.05)
    with pytest.raises(ValueError, match=r"mbl_cov=-0\.1"):
        line_reliability_indices([w], 10e6, -0.1)
