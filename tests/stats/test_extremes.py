"""Peaks, Weibull and Gumbel extremes against Rayleigh theory, closed forms and coverage."""

from __future__ import annotations

import numpy as np
import pytest

from posmoor.stats.extremes import (
    EULER_GAMMA,
    MIN_CYCLES,
    MIN_PEAKS,
    MovingWindowExtremes,
    WeibullFit,
    extract_peaks,
    extreme_by_gust_factor,
    fit_gumbel,
    fit_weibull,
    fit_weibull_series,
    gust_factor,
    most_probable_maximum,
)

DT = 0.5  # [s], 20 samples per 10-s period
STORM = 10800.0  # [s]


def narrow_band(
    rng: np.random.Generator, n: int, band: float = 0.1, nseeds: int = 1
) -> tuple[np.ndarray, float]:
    """Gaussian process of unit variance with a flat spectrum on omega0 (1 +- band), T0 = 10 s.

    A sum of harmonics on the FFT grid of the record (spacing 2 pi / (n DT), so none repeats
    within the record) with equal amplitudes and seeded uniform phases: the variance is exactly
    1 and T_z = 2 pi sqrt(m0 / m2) is known from the amplitudes.
    """
    w = 2.0 * np.pi * np.fft.rfftfreq(n, DT)
    w0 = 2.0 * np.pi / 10.0
    on = (w >= w0 * (1.0 - band)) & (w <= w0 * (1.0 + band))
    a = np.where(on, np.sqrt(2.0 / on.sum()), 0.0)
    phase = rng.uniform(0.0, 2.0 * np.pi, (nseeds, w.size))
    x = np.fft.irfft(a * np.exp(1j * phase) * (n / 2.0), n)
    tz = 2.0 * np.pi * np.sqrt(np.sum(a**2) / np.sum(a**2 * w**2))
    return x, float(tz)


def rayleigh_mpm(tz: float, sigma: float = 1.0) -> float:
    return sigma * np.sqrt(2.0 * np.log(STORM / tz))


# ---------------------------------------------------------------------------------- peaks


def test_upcrossing_peaks_of_a_sine_are_its_crests_one_per_cycle():
    t = np.arange(0.0, 1000.0, DT)
    x = 3.0 + 2.0 * np.sin(2.0 * np.pi * t / 10.0 - 1.0)
    idx, pk = extract_peaks(x)
    # Upcrossings at t = 10 k + 1.59 s, k = 0..99: 99 complete cycles between them.
    assert pk.size == 99
    # The parabola through three samples at 20 per period is within 2e-4 of the crest ...
    np.testing.assert_allclose(pk, 5.0, atol=2e-4 * 2.0)
    # ... where the raw samples miss it by up to 1 - cos(pi / 20) = 1.2 %.
    raw = extract_peaks(x, interpolate=False)[1]
    assert np.max(5.0 - raw) > 10.0 * np.max(np.abs(5.0 - pk))
    np.testing.assert_array_equal(np.diff(idx), 20)


def test_local_maxima_count_the_riding_wave_that_upcrossing_peaks_skip():
    t = np.arange(0.0, 2000.0, 0.1)
    # A 100-s slow oscillation carrying a steeper 10-s ripple: every ripple crest is a local
    # maximum (ten per 100 s, half below the mean), while upcrossings of the mean happen only
    # near the slow wave's zero crossings (one or two per 100 s).
    x = np.sin(2.0 * np.pi * t / 100.0 - 1.0) + 0.3 * np.sin(2.0 * np.pi * t / 10.0)
    n_up = extract_peaks(x, "upcrossing")[1].size
    loc = extract_peaks(x, "local")[1]
    assert n_up < loc.size / 4
    assert loc.size == pytest.approx(200, abs=2)
    assert np.sum(loc < 0.0) > 50


# ---------------------------------------------------------------------------------- Weibull


@pytest.mark.parametrize("method, tol", [("mle", 0.03), ("lsq", 0.05)])
def test_weibull_fit_recovers_shape_and_scale_of_weibull_samples(method, tol):
    rng = np.random.default_rng(11)
    shape, scale = 1.6, 2.0e5
    y = 1.0e6 + scale * rng.weibull(shape, 5000)
    f = fit_weibull(y, location=1.0e6, method=method)
    assert f.shape == pytest.approx(shape, rel=tol)
    assert f.scale == pytest.approx(scale, rel=tol)
    assert f.n_peaks == 5000


def test_three_parameter_fit_finds_the_location():
    rng = np.random.default_rng(12)
    y = 4.0e6 + 3.0e5 * rng.weibull(1.3, 5000)
    f = fit_weibull(y, location=None, method="lsq")
    assert f.location == pytest.approx(4.0e6, abs=0.05 * 3.0e5)
    assert f.shape == pytest.approx(1.3, rel=0.08)


def test_eq_3_42_is_the_1_over_n_quantile_and_eq_3_43_the_gumbel_mean():
    f = WeibullFit(shape=1.7, scale=3.0, location=10.0, rate=0.1)
    n = 1080.0
    g = f.gumbel(n)
    # Eq. 3.42 u is the peak level exceeded with probability 1 / N.
    assert g.u == pytest.approx(float(f.ppf(1.0 - 1.0 / n)), rel=1e-12)
    # The Gumbel alpha is the hazard rate N f(u) of the parent at u (the asymptote's slope).
    e = (g.u - 10.0) / 3.0
    hazard = 1.7 / 3.0 * e**0.7
    assert g.alpha == pytest.approx(hazard, rel=1e-12)
    assert f.expected_extreme(n) == pytest.approx(g.u + EULER_GAMMA / g.alpha, rel=1e-12)
    # The Gumbel is the asymptotic law of the largest of N peaks: F_Weibull^N against eq. 3.41
    # (the convergence is slow, logarithmic in N; 0.013 off at the 90 % point for N = 1080).
    y = g.ppf(np.array([0.1, 0.5, 0.9]))
    np.testing.assert_allclose(f.cdf(y) ** n, g.cdf(y), atol=0.02)
    assert f.mpm(STORM) == pytest.approx(f.gumbel(0.1 * STORM).u)


# -------------------------------------------------------------------------------- gust factor


@pytest.mark.parametrize("n", [100.0, 1080.0, 5000.0])
def test_gust_factor_is_the_rayleigh_case_of_eq_3_42_and_3_43(n):
    sigma = 2.5e5
    # Rayleigh peaks: Weibull shape 2 and scale sigma sqrt 2.
    f = WeibullFit(shape=2.0, scale=sigma * np.sqrt(2.0), location=0.0)
    r = np.sqrt(2.0 * np.log(n))
    assert gust_factor(n, "mpm") == pytest.approx(r, rel=1e-14)
    assert gust_factor(n, "expected") == pytest.approx(r + EULER_GAMMA / r, rel=1e-14)
    assert f.gumbel(n).u == pytest.approx(gust_factor(n, "mpm") * sigma, rel=1e-12)
    assert f.expected_extreme(n) == pytest.approx(gust_factor(n, "expected") * sigma, rel=1e-12)
    t_ex = extreme_by_gust_factor(3.0e6, sigma, gust_factor(n))
    assert t_ex == pytest.approx(3.0e6 + f.expected_extreme(n), rel=1e-12)


def test_gust_factor_lies_in_the_thesis_range_for_storm_cycle_counts():
    # Thesis sec. 3.7.1: k normally 3-4; a 3-h storm of 8-14 s waves has 770-1350 cycles.
    for n in (STORM / 14.0, STORM / 8.0):
        assert 3.0 < gust_factor(n, "mpm") < gust_factor(n, "expected") < 4.0


def test_gust_factor_from_data_matches_the_closed_form():
    x, tz = narrow_band(np.random.default_rng(4), int(30 * 3600 / DT))
    f = fit_weibull_series(x[0], DT)
    k_data = (f.expected_extreme(STORM / tz) - np.mean(x)) / np.std(x)
    assert k_data == pytest.approx(gust_factor(STORM / tz, "expected"), rel=0.03)


# ------------------------------------------------------------------ narrow band vs Rayleigh


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_weibull_route_mpm_matches_rayleigh_on_a_narrow_band_process(seed):
    x, tz = narrow_band(np.random.default_rng(seed), int(30 * 3600 / DT))
    ref = rayleigh_mpm(tz)
    mpm = most_probable_maximum(x[0], DT, STORM, "weibull")
    assert mpm == pytest.approx(ref, rel=0.03)
    # The fit sees Rayleigh peaks: shape 2, scale sigma sqrt 2, one peak per T_z.
    f = fit_weibull_series(x[0], DT)
    assert f.shape == pytest.approx(2.0, rel=0.05)
    assert f.scale == pytest.approx(np.sqrt(2.0), rel=0.03)
    assert f.rate * tz == pytest.approx(1.0, rel=0.01)
    assert most_probable_maximum(x[0], DT, STORM, "rayleigh") == pytest.approx(ref, rel=0.01)


def test_three_parameter_and_local_maxima_routes_agree_with_rayleigh():
    x, tz = narrow_band(np.random.default_rng(0), int(30 * 3600 / DT))
    ref = rayleigh_mpm(tz)
    assert most_probable_maximum(x[0], DT, three_parameter=True) == pytest.approx(ref, rel=0.03)
    assert most_probable_maximum(x[0], DT, peak_method="local") == pytest.approx(ref, rel=0.03)


def test_gumbel_fit_to_per_seed_maxima_matches_rayleigh():
    # 100 seeds of 3 h. Band +-20 %: in a narrower band the peaks cluster in wave groups, the
    # independent-peak (Poisson) assumption behind sigma sqrt(2 ln N) fails and the true
    # maxima sit lower (Vanmarcke 1975); measured -5 % at +-10 %, -1 % at +-20 %.
    x, tz = narrow_band(np.random.default_rng(7), int(STORM / DT), band=0.2, nseeds=100)
    maxima = np.array([extract_peaks(r)[1].max() for r in x])
    g = fit_gumbel(maxima)
    ref = rayleigh_mpm(tz)
    assert g.u == pytest.approx(ref, rel=0.03)
    assert g.u_ci[0] < ref * 1.03 and g.u_ci[1] > ref * 0.97
    # The Rayleigh extreme's scale 1 / alpha = sigma / sqrt(2 ln N).
    assert 1.0 / g.alpha == pytest.approx(1.0 / ref, rel=0.25)


# ------------------------------------------------------------------- Gumbel fits and coverage


@pytest.mark.parametrize("method", ["mle", "moments"])
def test_gumbel_fit_recovers_known_parameters_within_its_intervals(method):
    u0, b0 = 5.0e6, 2.0e5
    rng = np.random.default_rng(21)
    x = u0 - b0 * np.log(-np.log(rng.random(20)))
    g = fit_gumbel(x, method, 0.9, rng=np.random.default_rng(1))
    assert g.u_ci[0] < u0 < g.u_ci[1]
    assert g.alpha_ci[0] < 1.0 / b0 < g.alpha_ci[1]
    assert g.u_ci[0] < g.u < g.u_ci[1]
    assert g.n == 20 and g.ci_method == ("profile" if method == "mle" else "bootstrap")
    # Bootstrap intervals are reproducible from the seed.
    again = fit_gumbel(x, method, 0.9, "bootstrap", rng=np.random.default_rng(1))
    same = fit_gumbel(x, method, 0.9, "bootstrap", rng=np.random.default_rng(1))
    assert again.u_ci == same.u_ci


@pytest.mark.parametrize(
    "method, ci, reps, tol",
    [
        ("mle", "profile", 200, 0.065),
        ("mle", "bootstrap", 300, 0.05),
        ("moments", "bootstrap", 300, 0.05),
    ],
)
def test_gumbel_interval_coverage_matches_the_nominal_level(method, ci, reps, tol):
    # 20 seeds per fit, 90 % intervals; binomial scatter of the coverage sqrt(0.09 / reps)
    # is 0.02 (200) / 0.017 (300). Profile likelihood is asymptotic: measured 0.86 for u.
    u0, b0 = 5.0e6, 2.0e5
    rng = np.random.default_rng(3)
    hit_u = hit_a = 0
    for _ in range(reps):
        x = u0 - b0 * np.log(-np.log(rng.random(20)))
        g = fit_gumbel(x, method, 0.9, ci, n_boot=1000, rng=rng)
        hit_u += g.u_ci[0] <= u0 <= g.u_ci[1]
        hit_a += g.alpha_ci[0] <= 1.0 / b0 <= g.alpha_ci[1]
    assert hit_u / reps == pytest.approx(0.9, abs=tol)
    assert hit_a / reps == pytest.approx(0.9, abs=tol)


# ---------------------------------------------------------------------------- online window


def test_moving_window_matches_the_offline_statistics_of_its_last_window():
    x, tz = narrow_band(np.random.default_rng(5), int(6 * 3600 / DT))
    x = 2.0e6 + 1.5e5 * x[0]  # a tension record [N]: mean 2 MN, std 150 kN
    win = MovingWindowExtremes(window=3600.0, dt=DT)
    cap = win.capacity
    for v in x[:5000]:  # one sample at a time (the control-loop use) ...
        win.push(v)
    win.push(x[5000:31000])  # ... and in batches, wrapping the ring several times
    win.push(x[31000:])
    last = x[-cap:]
    np.testing.assert_array_equal(win.values(), last)
    assert win.n_samples == cap
    assert win.mean == pytest.approx(np.mean(last), rel=1e-12)
    assert win.std == pytest.approx(np.std(last), rel=1e-9)
    off = fit_weibull_series(last, DT)
    assert win.mpm() == pytest.approx(off.mpm(), rel=1e-12)
    assert win.expected_extreme() == pytest.approx(off.expected_extreme(off.n_in(STORM)))
    assert win.mpm(route="rayleigh") == pytest.approx(
        most_probable_maximum(last, DT, route="rayleigh")
    )
    # One hour of window already gives the 3-h MPM within 3 % of Rayleigh theory here.
    assert win.mpm() == pytest.approx(2.0e6 + 1.5e5 * rayleigh_mpm(tz), rel=0.03)


# ---------------------------------------------------------------------------------- bad input


def test_bad_input_raises_clear_errors():
    with pytest.raises(ValueError, match=r"x: 0 samples"):
        extract_peaks([])
    with pytest.raises(ValueError, match=r"x: 0 samples"):
        most_probable_maximum(np.array([]), DT)
    with pytest.raises(ValueError, match="method='peaks'"):
        extract_peaks(np.ones(10), method="peaks")
    # 150 s of a 10-s sine: upcrossings at 1.6, 11.6, ..., 141.6 s, so 14 cycles, fewer than
    # the 20 peaks a Weibull fit needs.
    t = np.arange(0.0, 150.0, DT)
    short = np.sin(2.0 * np.pi * t / 10.0 - 1.0)
    with pytest.raises(ValueError, match=rf"x: 14 peaks in 150 s; at least {MIN_PEAKS}"):
        most_probable_maximum(short, DT)
    # 8 periods: fewer than 10 mean zero-crossing periods for T_z and the Rayleigh route.
    with pytest.raises(ValueError, match=rf"7 mean-upcrossing cycles .* at least {MIN_CYCLES}"):
        most_probable_maximum(short[:160], DT, route="rayleigh")
    with pytest.raises(ValueError, match=r"dt=0\.0: must be a finite number > 0"):
        most_probable_maximum(short, 0.0)
    with pytest.raises(ValueError, match=r"peaks: 5 peaks above location"):
        fit_weibull(np.arange(1.0, 6.0))
    with pytest.raises(ValueError, match=r"maxima: 2 values; at least 3"):
        fit_gumbel([1.0, 2.0])
    with pytest.raises(ValueError, match=r"confidence=1\.5"):
        fit_gumbel([1.0, 2.0, 4.0], confidence=1.5)
    with pytest.raises(ValueError, match="only with method='mle'"):
        fit_gumbel([1.0, 2.0, 4.0], "moments", ci_method="profile")
    with pytest.raises(ValueError, match=r"std=-1\.0: must be finite and >= 0"):
        extreme_by_gust_factor(1.0, -1.0, 3.5)
    with pytest.raises(ValueError, match=r"n=1\.0: number of peaks must exceed 1"):
        gust_factor(1.0)
    win = MovingWindowExtremes(window=600.0, dt=DT)
    with pytest.raises(ValueError, match="window: 0 samples pushed"):
        win.mpm()
    win.push(short)
    with pytest.raises(ValueError, match=r"x: 14 peaks"):
        win.mpm()
    with pytest.raises(ValueError, match=r"window=-1\.0: must be a finite number > 0"):
        MovingWindowExtremes(window=-1.0, dt=DT)
    with pytest.raises(ValueError, match="non-finite"):
        win.push([1.0, np.nan])
