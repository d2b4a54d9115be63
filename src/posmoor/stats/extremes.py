"""Short-term extremes of line tension: peaks, Weibull and Gumbel fits, most probable maxima.

Thesis section 3.7.1 (eq. 3.40-3.44), following Fang et al. (2013) and Leira et al. (2004);
the characteristic tension of DNV-OS-E301 is the most probable maximum (MPM) of a 3-hour storm.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy import optimize, special, stats

from posmoor.stats.short_term import most_probable_maximum_rayleigh, zero_upcrossing_period

#: Euler-Mascheroni constant, the mean of the standard Gumbel distribution (thesis eq. 3.43).
EULER_GAMMA = float(np.euler_gamma)
#: Duration of the short-term (design) sea state of DNV-OS-E301. [s]
STORM_DURATION = 10800.0
#: Fewest peaks a Weibull fit accepts: below this the shape is too uncertain to extrapolate
#: to the 1 / N quantile (ML shape scatter is about 0.78 / sqrt(n); 20 peaks give 17 %).
MIN_PEAKS = 20
#: Fewest complete mean-upcrossing cycles for a zero-upcrossing period and a Rayleigh MPM;
#: a window must hold at least this many mean zero-crossing periods.
MIN_CYCLES = 10
#: Fewest per-seed maxima a Gumbel fit accepts.
MIN_SEEDS = 3

PeakMethod = Literal["upcrossing", "local"]
FitMethod = Literal["mle", "lsq"]


def _as_series(x: ArrayLike, name: str = "x") -> NDArray[np.float64]:
    """A finite 1-D float array with samples, or a ValueError naming the parameter."""
    y = np.asarray(x, dtype=float)
    if y.ndim != 1:
        raise ValueError(f"{name}: must be 1-D (one time series), got shape {y.shape}")
    if y.size == 0:
        raise ValueError(f"{name}: 0 samples; a time series with samples is needed")
    if not np.all(np.isfinite(y)):
        raise ValueError(f"{name}: {int(np.sum(~np.isfinite(y)))} non-finite samples; all finite")
    return y


def _positive(value: float, name: str) -> float:
    v = float(value)
    if not (np.isfinite(v) and v > 0.0):
        raise ValueError(f"{name}={value!r}: must be a finite number > 0")
    return v


# --------------------------------------------------------------------------------------------
# Peaks
# --------------------------------------------------------------------------------------------


def _upcrossings(y: NDArray[np.float64]) -> NDArray[np.intp]:
    """Indices k with y[k] < 0 <= y[k+1], as in ``statistics.zero_upcrossing_period``."""
    return np.flatnonzero((y[:-1] < 0.0) & (y[1:] >= 0.0))


def _parabolic(y: NDArray[np.float64], idx: NDArray[np.intp]) -> NDArray[np.float64]:
    """Vertex height of the parabola through the three samples around each interior peak.

    A sampled crest misses the true one by up to half a step (a bias of 1 - cos(pi dt / T) on a
    sine, 1.2 % at 20 samples a period); the parabola removes nearly all of it.
    """
    out = y[idx].copy()
    inner = (idx > 0) & (idx < y.size - 1)
    i = idx[inner]
    ym, y0, yp = y[i - 1], y[i], y[i + 1]
    curv = ym - 2.0 * y0 + yp
    ok = curv < 0.0
    p = np.zeros_like(y0)
    p[ok] = 0.5 * (ym[ok] - yp[ok]) / curv[ok]
    out[inner] = y0 - 0.25 * (ym - yp) * p
    return out


def extract_peaks(
    x: ArrayLike, method: PeakMethod = "upcrossing", interpolate: bool = True
) -> tuple[NDArray[np.intp], NDArray[np.float64]]:
    """Peaks of a time series: one per mean-upcrossing cycle, or every local maximum.

    Parameters
    ----------
    x : (n,) array_like
        Time series, e.g. a line's fairlead tension, sampled at a constant step. [unit]
    method : {"upcrossing", "local"}
        ``"upcrossing"``: the largest sample between two consecutive upcrossings of the record's
        mean (the ragged cycles before the first and after the last upcrossing are dropped), so
        a peak count is a cycle count and every peak lies above the mean; this is the peak
        definition behind the Rayleigh law and DNV-OS-E301. ``"local"``: every sample larger
        than its left and at least its right neighbour (Fang et al. 2013, thesis sec. 3.7.1);
        a wide-banded record then has more peaks than cycles, some below the mean.
    interpolate : bool
        Refine each peak height by the vertex of a parabola through the three samples around it.

    Returns
    -------
    idx : (m,) ndarray of int
        Sample index of each peak.
    peaks : (m,) ndarray
        Peak heights (interpolated if asked). [unit]
    """
    y = _as_series(x)
    if method == "upcrossing":
        k = _upcrossings(y - np.mean(y))
        if k.size < 2:
            return np.empty(0, dtype=np.intp), np.empty(0)
        # Segment j spans samples k[j]+1 .. k[j+1]: after one upcrossing up to the next.
        start, stop = k[:-1] + 1, k[1:] + 1
        seg_max = np.maximum.reduceat(y[: stop[-1]], start)[: start.size]
        seg_id = np.repeat(np.arange(start.size), stop - start)
        pos = np.arange(start[0], stop[-1])
        hit = y[start[0] : stop[-1]] == seg_max[seg_id]
        _, first = np.unique(seg_id[hit], return_index=True)
        idx = pos[hit][first]
    elif method == "local":
        idx = np.flatnonzero((y[1:-1] > y[:-2]) & (y[1:-1] >= y[2:])) + 1
    else:
        raise ValueError(f"method={method!r}: must be 'upcrossing' or 'local'")
    peaks = _parabolic(y, idx) if interpolate else y[idx].copy()
    return idx, peaks


# --------------------------------------------------------------------------------------------
# Gumbel
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Gumbel:
    """Gumbel (type I largest) distribution ``F(Y) = exp(-exp(-alpha (Y - u)))``, thesis eq. 3.41.

    Attributes
    ----------
    u : float
        Location, which is also the mode: the most probable maximum. [unit]
    alpha : float
        Inverse scale. [1/unit]
    """

    u: float
    alpha: float

    @property
    def mode(self) -> float:
        """Most probable value u. [unit]"""
        return self.u

    @property
    def mean(self) -> float:
        """Expected value u + gamma / alpha (gamma the Euler constant, eq. 3.43). [unit]"""
        return self.u + EULER_GAMMA / self.alpha

    @property
    def std(self) -> float:
        """Standard deviation pi / (alpha sqrt 6). [unit]"""
        return float(np.pi / (self.alpha * np.sqrt(6.0)))

    def cdf(self, y: ArrayLike) -> NDArray[np.float64]:
        """Non-exceedance probability of level y [unit], eq. 3.41."""
        return np.exp(-np.exp(-self.alpha * (np.asarray(y, dtype=float) - self.u)))

    def ppf(self, p: ArrayLike) -> NDArray[np.float64]:
        """Level [unit] with non-exceedance probability p (0 < p < 1)."""
        return self.u - np.log(-np.log(np.asarray(p, dtype=float))) / self.alpha


@dataclass(frozen=True)
class GumbelFit(Gumbel):
    """A Gumbel distribution fitted to per-seed maxima, with confidence intervals.

    Attributes
    ----------
    method : str
        ``"moments"`` or ``"mle"``.
    n : int
        Number of maxima (seeds).
    confidence : float
        Two-sided confidence level of the intervals, e.g. 0.9.
    ci_method : str
        ``"profile"`` (profile likelihood) or ``"bootstrap"`` (parametric, percentile).
    u_ci : tuple of float
        Interval on u, i.e. on the most probable maximum. [unit]
    alpha_ci : tuple of float
        Interval on alpha. [1/unit]
    """

    method: str = "mle"
    n: int = 0
    confidence: float = 0.9
    ci_method: str = "profile"
    u_ci: tuple[float, float] = (np.nan, np.nan)
    alpha_ci: tuple[float, float] = (np.nan, np.nan)


def _gumbel_moments(z: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Method of moments along the last axis: b = s sqrt(6) / pi, u = mean - gamma b."""
    b = np.std(z, axis=-1, ddof=1) * np.sqrt(6.0) / np.pi
    return np.mean(z, axis=-1) - EULER_GAMMA * b, b


def _gumbel_mle(z: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Maximum likelihood along the last axis (rows are independent samples), vectorised.

    The scale b = 1 / alpha solves g(b) = b - mean(z) + sum(z w) / sum(w) = 0, w = exp(-z / b);
    g'(b) = 1 + var_w(z) / b^2 > 0 and g runs from min(z) - mean(z) < 0 to +inf, so the root is
    unique and Newton from the moment estimate converges. Then u = -b ln(mean(w)).
    Expects z standardised (mean 0, std 1) so that exp() cannot overflow.
    """
    _, b = _gumbel_moments(z)
    b = np.atleast_1d(b).astype(float)
    zz = np.atleast_2d(z)
    for _ in range(100):
        e = -zz / b[:, None]
        w = np.exp(e - e.max(axis=1, keepdims=True))
        sw = w.sum(axis=1)
        m1 = (zz * w).sum(axis=1) / sw
        m2 = (zz**2 * w).sum(axis=1) / sw
        g = b - zz.mean(axis=1) + m1
        step = g / (1.0 + (m2 - m1**2) / b**2)
        b_new = np.where(b - step > 0.0, b - step, 0.5 * b)
        done = np.all(np.abs(b_new - b) <= 1e-13 * b)
        b = b_new
        if done:
            break
    u = -b * (special.logsumexp(-zz / b[:, None], axis=1) - np.log(zz.shape[1]))
    return u.reshape(np.shape(z)[:-1]), b.reshape(np.shape(z)[:-1])


def _loglik(z: NDArray[np.float64], u: float, b: float) -> float:
    s = (z - u) / b
    return float(-z.size * np.log(b) - np.sum(s) - np.sum(np.exp(-s)))


def _profile_b(z: NDArray[np.float64], b: float) -> float:
    """Profile log-likelihood in b: the best u for a given b is closed form (score in u)."""
    u = -b * (special.logsumexp(-z / b) - np.log(z.size))
    return _loglik(z, u, b)


def _profile_u(z: NDArray[np.float64], u: float) -> float:
    """Profile log-likelihood in u: the best b solves sum(s (1 - exp(-s))) = n, s = (z - u)/b.

    Each term grows with |s|, so the left side falls monotonically with b: one root.
    """
    h = lambda lb: float(np.sum((s := (z - u) / np.exp(lb)) * (1.0 - np.exp(-s))) - z.size)
    lo, hi = -3.0, 3.0
    while h(lo) < 0.0:
        lo -= 3.0
    while h(hi) > 0.0:
        hi += 3.0
    return _loglik(z, u, float(np.exp(optimize.brentq(h, lo, hi, xtol=1e-12))))


def _profile_interval(
    prof, theta_hat: float, lmax: float, crit: float, step: float
) -> tuple[float, float]:
    """Both roots of 2 (lmax - prof(theta)) = crit around the MLE, by bracketing outwards."""
    d = lambda th: 2.0 * (lmax - prof(th)) - crit
    ends = []
    for sgn in (-1.0, 1.0):
        a, s = theta_hat, step
        while d(theta_hat + sgn * s) < 0.0:
            a, s = theta_hat + sgn * s, 2.0 * s
        ends.append(optimize.brentq(d, a, theta_hat + sgn * s, xtol=1e-12 * max(1.0, step)))
    return float(ends[0]), float(ends[1])


def fit_gumbel(
    maxima: ArrayLike,
    method: Literal["mle", "moments"] = "mle",
    confidence: float = 0.9,
    ci_method: Literal["profile", "bootstrap"] | None = None,
    n_boot: int = 2000,
    rng: np.random.Generator | int | None = None,
) -> GumbelFit:
    """Gumbel fit to per-seed maxima (e.g. the largest tension of each 3-hour seed).

    Parameters
    ----------
    maxima : (n,) array_like
        One maximum per seed, all of the same duration (commonly 10-20 seeds, references.md
        DNV-OS-E301), at least ``MIN_SEEDS``. [unit]
    method : {"mle", "moments"}
        Maximum likelihood (asymptotically efficient) or the method of moments
        (``alpha = pi / (s sqrt 6)``, ``u = mean - gamma / alpha``, s with ddof=1).
    confidence : float
        Two-sided level of the intervals, 0 < confidence < 1.
    ci_method : {"profile", "bootstrap"}, optional
        ``"profile"``: profile likelihood, ``{theta : 2 (l_max - l_p(theta)) <= chi2_1(conf)}``
        (Coles 2001, sec. 2.6.6); it is the likelihood's own interval and so is only offered with
        ``method="mle"``. ``"bootstrap"``: parametric bootstrap, ``n_boot`` samples of size n
        drawn from the fitted Gumbel and refitted with the same method; the intervals invert
        the bootstrap quantiles of the pivots ``(u_hat - u) / b_hat`` and ``b_hat / b``
        (b = 1 / alpha), which makes them exact for this location-scale family up to Monte
        Carlo error.
        Default: profile for MLE, bootstrap for moments.
    n_boot : int
        Bootstrap resamples.
    rng : numpy.random.Generator or int, optional
        Random source of the bootstrap (conventions.md: pass a spawned Generator). Default 0,
        so that the same maxima always give the same interval.

    Returns
    -------
    GumbelFit
        u (= the most probable maximum of one seed's duration) [unit], alpha [1/unit] and
        their intervals.

    Notes
    -----
    The fit is done on the maxima standardised by their mean and std (the result is
    transformed back), so that tensions in newtons cannot overflow exp().
    Coverage is measured in tests/analysis/test_extremes.py: with 20 seeds and 90 %, the
    bootstrap pivot intervals cover at the nominal rate, the profile-likelihood ones (an
    asymptotic chi-square calibration) a few percent short for u.
    """
    x = _as_series(maxima, "maxima")
    if x.size < MIN_SEEDS:
        raise ValueError(f"maxima: {x.size} values; at least {MIN_SEEDS} seeds are needed")
    if not 0.0 < confidence < 1.0:
        raise ValueError(f"confidence={confidence!r}: must lie in (0, 1)")
    if method not in ("mle", "moments"):
        raise ValueError(f"method={method!r}: must be 'mle' or 'moments'")
    ci = ci_method or ("profile" if method == "mle" else "bootstrap")
    if ci not in ("profile", "bootstrap"):
        raise ValueError(f"ci_method={ci_method!r}: must be 'profile' or 'bootstrap'")
    if ci == "profile" and method != "mle":
        raise ValueError("ci_method='profile': only with method='mle' (use 'bootstrap')")
    m, s = float(np.mean(x)), float(np.std(x, ddof=1))
    if s == 0.0:
        raise ValueError("maxima: all equal; a Gumbel fit needs scatter between seeds")
    z = (x - m) / s
    fit = _gumbel_mle if method == "mle" else _gumbel_moments
    u_hat, b_hat = (float(v) for v in fit(z))

    if ci == "profile":
        lmax = _loglik(z, u_hat, b_hat)
        crit = float(stats.chi2.ppf(confidence, 1))
        step = b_hat / np.sqrt(z.size)
        u_lo, u_hi = _profile_interval(lambda u: _profile_u(z, u), u_hat, lmax, crit, step)
        # Profile in ln b keeps b > 0 while bracketing; alpha = 1 / b reverses the ends.
        lb_lo, lb_hi = _profile_interval(
            lambda lb: _profile_b(z, float(np.exp(lb))), np.log(b_hat), lmax, crit, 0.2
        )
        u_ci = (u_lo, u_hi)
        b_ci = (float(np.exp(lb_lo)), float(np.exp(lb_hi)))
    else:
        gen = rng if isinstance(rng, np.random.Generator) else np.random.default_rng(rng or 0)
        # Resample from the standardised fit (u_hat, b_hat) and refit each row. The Gumbel is a
        # location-scale family, so (u* - u_hat) / b* and b* / b_hat have the laws of the pivots
        # (u_hat - u) / b_hat and b_hat / b whatever u and b are: inverting their quantiles gives
        # intervals that are exact up to Monte Carlo error (Lawless 2003, sec. 5.1), unlike the
        # percentile interval, which inherits the small-sample bias of b_hat.
        sample = u_hat - b_hat * np.log(-np.log(gen.random((int(n_boot), z.size))))
        ms, ss = sample.mean(axis=1), sample.std(axis=1, ddof=1)
        ub, bb = fit((sample - ms[:, None]) / ss[:, None])
        ub, bb = ms + ss * ub, ss * bb
        q = [(1.0 - confidence) / 2.0, (1.0 + confidence) / 2.0]
        pu_lo, pu_hi = np.quantile((ub - u_hat) / bb, q)
        pb_lo, pb_hi = np.quantile(bb / b_hat, q)
        u_ci = (float(u_hat - pu_hi * b_hat), float(u_hat - pu_lo * b_hat))
        b_ci = (float(b_hat / pb_hi), float(b_hat / pb_lo))
    return GumbelFit(
        u=m + s * u_hat,
        alpha=1.0 / (s * b_hat),
        method=method,
        n=int(x.size),
        confidence=float(confidence),
        ci_method=ci,
        u_ci=(m + s * u_ci[0], m + s * u_ci[1]),
        alpha_ci=(1.0 / (s * b_ci[1]), 1.0 / (s * b_ci[0])),
    )


# --------------------------------------------------------------------------------------------
# Weibull
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class WeibullFit:
    """Weibull distribution of peaks, ``F(y) = 1 - exp(-((y - y0) / theta_w)^beta_w)``, eq. 3.40.

    Attributes
    ----------
    shape : float
        beta_w. [-]
    scale : float
        theta_w. [unit]
    location : float
        y0: the record's mean for the 2-parameter fit above the mean (then eq. 3.40 holds for
        the excess y - mean), fitted for the 3-parameter one. [unit]
    n_peaks : int
        Peaks used in the fit.
    rate : float
        Peaks per unit time, ``n_peaks / record span`` (NaN if no time base was given). [1/s]
    method : str
        ``"mle"`` or ``"lsq"``.
    """

    shape: float
    scale: float
    location: float = 0.0
    n_peaks: int = 0
    rate: float = np.nan
    method: str = "mle"

    def cdf(self, y: ArrayLike) -> NDArray[np.float64]:
        """Non-exceedance probability of a peak level y [unit], eq. 3.40."""
        e = np.clip((np.asarray(y, dtype=float) - self.location) / self.scale, 0.0, None)
        return 1.0 - np.exp(-(e**self.shape))

    def ppf(self, p: ArrayLike) -> NDArray[np.float64]:
        """Peak level [unit] with non-exceedance probability p."""
        return self.location + self.scale * (-np.log1p(-np.asarray(p, dtype=float))) ** (
            1.0 / self.shape
        )

    def n_in(self, duration: float) -> float:
        """Expected number of peaks N in ``duration`` [s]: rate x duration."""
        if not np.isfinite(self.rate):
            raise ValueError("rate: unknown (fit without a time base); pass n directly")
        return self.rate * _positive(duration, "duration")

    def gumbel(self, n: float) -> Gumbel:
        """Gumbel law of the largest of n independent peaks, thesis eq. 3.42.

        ``u = y0 + theta (ln n)^(1/beta)`` (which is also the peak level exceeded with
        probability 1 / n, DNV's characteristic largest value), ``alpha = beta / theta
        (ln n)^((beta - 1) / beta)``.
        """
        if not n > 1.0:
            raise ValueError(f"n={n!r}: number of peaks must exceed 1")
        ln = np.log(n)
        u = self.location + self.scale * ln ** (1.0 / self.shape)
        alpha = self.shape / self.scale * ln ** ((self.shape - 1.0) / self.shape)
        return Gumbel(u=float(u), alpha=float(alpha))

    def expected_extreme(self, n: float) -> float:
        """Expected largest of n peaks, thesis eq. 3.43 (``u + gamma / alpha``). [unit]"""
        return self.gumbel(n).mean

    def mpm(self, duration: float = STORM_DURATION) -> float:
        """Most probable maximum of a storm of ``duration`` [s], default 3 h: u of eq. 3.42."""
        return self.gumbel(self.n_in(duration)).u


def _weibull2_mle(e: NDArray[np.float64]) -> tuple[float, float]:
    """Two-parameter ML: shape from sum(e^b ln e) / sum(e^b) - 1/b - mean(ln e) = 0.

    The left side increases monotonically in b (it is a variance-like derivative of a log-sum),
    so brentq on a wide bracket finds the one root; e is scaled by its max against overflow.
    """
    le = np.log(e / e.max())
    mle = le.mean()

    def score(b: float) -> float:
        w = np.exp(b * le)
        return float(np.sum(w * le) / np.sum(w) - 1.0 / b - mle)

    shape = optimize.brentq(score, 0.02, 200.0, xtol=1e-12)
    scale = e.max() * np.mean(np.exp(shape * le)) ** (1.0 / shape)
    return float(shape), float(scale)


def _weibull_lsq(e: NDArray[np.float64]) -> tuple[float, float, float]:
    """Least squares on Weibull probability paper; returns shape, scale and the residual SS.

    ``ln(-ln(1 - F_i)) = beta ln e_(i) - beta ln theta`` with the plotting position
    ``F_i = i / (n + 1)`` (Weibull 1939); ordinary regression of the paper ordinate on ln e.
    """
    ls = np.log(np.sort(e))
    n = ls.size
    yy = np.log(-np.log1p(-np.arange(1, n + 1) / (n + 1.0)))
    slope, icpt = np.polyfit(ls, yy, 1)
    res = float(np.sum((yy - (slope * ls + icpt)) ** 2))
    return float(slope), float(np.exp(-icpt / slope)), res


def fit_weibull(
    peaks: ArrayLike,
    location: float | None = 0.0,
    method: FitMethod = "mle",
    rate: float = np.nan,
) -> WeibullFit:
    """Weibull fit to peaks (thesis eq. 3.40), 2-parameter above a given level or 3-parameter.

    Parameters
    ----------
    peaks : (m,) array_like
        Peak heights, e.g. from ``extract_peaks``. [unit]
    location : float or None
        Given location y0 (the record's mean for the usual "2-parameter fit above the mean"):
        only peaks above it are fitted, and N of eq. 3.42 then counts those. None: a
        3-parameter fit, the location found by least squares on probability paper over
        y0 < min(peaks) (profile of the residual in y0); ``method`` must then be "lsq", because
        the 3-parameter likelihood is unbounded as y0 -> min(peaks) when beta < 1 (Smith 1985).
    method : {"mle", "lsq"}
        Maximum likelihood (default; weights the tail by its probability, the smaller scatter)
        or least squares on Weibull probability paper (the classical graphical fit). On the
        peaks of a narrow-band Gaussian record (30 h, exact Rayleigh MPM known) the 2-parameter
        ML fit gave the 3-hour MPM within 1 %, while the 2-parameter least-squares fit came out
        3-5 % high: the log axis gives the many small peaks near the mean the most leverage,
        so prefer ML for extrapolation.
    rate : float
        Peaks per second of the record that gave ``peaks`` [1/s]; scaled by the fraction kept.

    Returns
    -------
    WeibullFit
    """
    y = _as_series(peaks, "peaks")
    if method not in ("mle", "lsq"):
        raise ValueError(f"method={method!r}: must be 'mle' or 'lsq'")
    if location is None:
        if method != "lsq":
            raise ValueError("location=None (3-parameter fit): only with method='lsq'")
        if y.size < MIN_PEAKS:
            raise ValueError(f"peaks: {y.size} peaks; at least {MIN_PEAKS} are needed for a fit")
        span = float(np.ptp(y))
        if span == 0.0:
            raise ValueError("peaks: all equal; a Weibull fit needs scatter")
        lo_, hi_ = float(y.min()) - 5.0 * span, float(y.min()) - 1e-6 * span
        res = optimize.minimize_scalar(
            lambda y0: _weibull_lsq(y - y0)[2],
            bounds=(lo_, hi_),
            method="bounded",
            options={"xatol": 1e-9 * span},
        )
        y0 = float(res.x)
        shape, scale, _ = _weibull_lsq(y - y0)
        return WeibullFit(shape, scale, y0, int(y.size), float(rate), "lsq3")
    e = y - float(location)
    keep = e > 0.0
    e = e[keep]
    if e.size < MIN_PEAKS:
        raise ValueError(
            f"peaks: {e.size} peaks above location={location:g}; at least {MIN_PEAKS} are "
            "needed for a Weibull fit (use a window of at least 20 mean zero-crossing periods)"
        )
    if np.ptp(e) == 0.0:
        raise ValueError("peaks: all equal; a Weibull fit needs scatter")
    shape, scale = _weibull2_mle(e) if method == "mle" else _weibull_lsq(e)[:2]
    frac = e.size / y.size
    return WeibullFit(shape, scale, float(location), int(e.size), float(rate) * frac, method)


def fit_weibull_series(
    x: ArrayLike,
    dt: float,
    peak_method: PeakMethod = "upcrossing",
    method: FitMethod = "mle",
    three_parameter: bool = False,
    interpolate: bool = True,
) -> WeibullFit:
    """Peaks of a time series and their Weibull fit, with the peak rate for storm extrapolation.

    Parameters
    ----------
    x : (n,) array_like
        Time series (e.g. one line's fairlead tension). [unit]
    dt : float
        Sample step. [s]
    peak_method : {"upcrossing", "local"}
        See ``extract_peaks``.
    method : {"mle", "lsq"}
        See ``fit_weibull``; a 3-parameter fit is always "lsq".
    three_parameter : bool
        False (default): 2-parameter fit of the excess above the record's mean. True: location
        fitted too.
    interpolate : bool
        Parabolic refinement of the peak heights.

    Returns
    -------
    WeibullFit
        ``rate`` counts peaks over the span between the first and last mean upcrossing for
        ``"upcrossing"`` (whole cycles only), over the record length ``n dt`` for ``"local"``.
    """
    y = _as_series(x)
    dt = _positive(dt, "dt")
    idx, pk = extract_peaks(y, peak_method, interpolate)
    if pk.size < MIN_PEAKS:
        raise ValueError(
            f"x: {pk.size} peaks in {y.size * dt:g} s; at least {MIN_PEAKS} are needed "
            f"(a window of at least {MIN_PEAKS} mean zero-crossing periods)"
        )
    if peak_method == "upcrossing":
        k = _upcrossings(y - np.mean(y))
        span = float(k[-1] - k[0]) * dt
    else:
        span = y.size * dt
    rate = pk.size / span
    if three_parameter:
        return fit_weibull(pk, None, "lsq", rate)
    return fit_weibull(pk, float(np.mean(y)), method, rate)


def most_probable_maximum(
    x: ArrayLike,
    dt: float,
    duration: float = STORM_DURATION,
    route: Literal["weibull", "rayleigh"] = "weibull",
    **weibull_options,
) -> float:
    """Most probable maximum level of a storm (default 3 h) from one stationary record.

    Parameters
    ----------
    x : (n,) array_like
        Stationary time series, e.g. a line's tension. [unit]
    dt : float
        Sample step. [s]
    duration : float
        Storm duration the MPM refers to. [s]
    route : {"weibull", "rayleigh"}
        ``"weibull"``: Weibull fit to peaks, then u of eq. 3.42 with N = rate x duration.
        ``"rayleigh"``: mean + sigma sqrt(2 ln(duration / T_z)) (narrow band, Gaussian;
        ``statistics.most_probable_maximum_rayleigh``), T_z counted from the record.
    **weibull_options
        Passed to ``fit_weibull_series``.

    Returns
    -------
    float
        MPM level (mean included). [unit]
    """
    y = _as_series(x)
    dt = _positive(dt, "dt")
    duration = _positive(duration, "duration")
    if route == "weibull":
        return fit_weibull_series(y, dt, **weibull_options).mpm(duration)
    if route != "rayleigh":
        raise ValueError(f"route={route!r}: must be 'weibull' or 'rayleigh'")
    return float(np.mean(y)) + most_probable_maximum_rayleigh(
        float(np.std(y)), duration, _tz_checked(y, dt)
    )


def _tz_checked(y: NDArray[np.float64], dt: float) -> float:
    """T_z of a record holding at least MIN_CYCLES cycles, or a ValueError saying so."""
    n_cycles = max(int(_upcrossings(y - np.mean(y)).size) - 1, 0)
    if n_cycles < MIN_CYCLES:
        raise ValueError(
            f"x: {n_cycles} mean-upcrossing cycles in {y.size * dt:g} s; at least {MIN_CYCLES} "
            "mean zero-crossing periods are needed"
        )
    tz = zero_upcrossing_period(np.arange(y.size) * dt, y)
    assert tz is not None  # at least two upcrossings, checked above
    return tz


# --------------------------------------------------------------------------------------------
# Gust factor
# --------------------------------------------------------------------------------------------


def gust_factor(n: float, kind: Literal["mpm", "expected"] = "expected") -> float:
    """Closed-form gust factor k of eq. 3.44 for n Rayleigh peaks (narrow-band Gaussian).

    With Weibull shape 2 and scale sigma sqrt 2 in eq. 3.42-3.43: ``k = sqrt(2 ln n)`` for the
    most probable maximum and ``k = sqrt(2 ln n) + gamma / sqrt(2 ln n)`` for the expected one.
    The thesis' range k = 3-4 corresponds to n = 90-3000 peaks.

    Parameters
    ----------
    n : float
        Number of peaks (cycles) in the storm, > 1.
    kind : {"mpm", "expected"}

    Returns
    -------
    float
        k. [-]
    """
    if not n > 1.0:
        raise ValueError(f"n={n!r}: number of peaks must exceed 1")
    r = float(np.sqrt(2.0 * np.log(n)))
    if kind == "mpm":
        return r
    if kind == "expected":
        return r + EULER_GAMMA / r
    raise ValueError(f"kind={kind!r}: must be 'mpm' or 'expected'")


def extreme_by_gust_factor(mean: ArrayLike, std: ArrayLike, k: ArrayLike) -> NDArray[np.float64]:
    """Extreme level T_ex = T + k sigma (thesis eq. 3.44 and the text after eq. 3.47).

    Parameters
    ----------
    mean : array_like
        Mean tension T. [N]
    std : array_like
        Standard deviation sigma of the tension record, >= 0. [N]
    k : array_like
        Gust factor, >= 0 (typically 3-4; ``gust_factor`` gives the Gaussian value). [-]

    Returns
    -------
    ndarray
        T_ex. [N]
    """
    s, kk = np.asarray(std, dtype=float), np.asarray(k, dtype=float)
    if np.any(s < 0.0) or not np.all(np.isfinite(s)):
        raise ValueError(f"std={std!r}: must be finite and >= 0")
    if np.any(kk < 0.0) or not np.all(np.isfinite(kk)):
        raise ValueError(f"k={k!r}: gust factor must be finite and >= 0")
    return np.asarray(mean, dtype=float) + kk * s


# --------------------------------------------------------------------------------------------
# Online statistics over a moving window
# --------------------------------------------------------------------------------------------


class MovingWindowExtremes:
    """Tension statistics over a moving window, for online use (setpoint chasing, supervisor).

    Explicit state: a ring buffer of the last ``window / dt`` samples and running sums of the
    samples and their squares (taken about the first sample, against cancellation, and
    recomputed from the buffer once per window length to stop round-off drift).

    Cost: ``push`` is O(1) amortised per sample (a batch of m samples is O(m), vectorised);
    ``mean``, ``std`` and ``n_samples`` are O(1); ``weibull``, ``mpm``, ``expected_extreme``,
    ``gumbel`` and ``tz`` are O(window): they extract the peaks of the buffer and fit them
    (a few ms for a 3-hour window at 10 Hz), so query them at the guidance rate, not the
    sampling rate.

    Parameters
    ----------
    window : float
        Window length. [s]
    dt : float
        Sample step of the pushed samples. [s]
    peak_method, method, three_parameter, interpolate
        Weibull options, see ``fit_weibull_series``.
    """

    # mutable state, for checkpoints
    STATE = ("_buf", "_head", "_count", "_ref", "_s1", "_s2", "_since_resum")

    def __init__(
        self,
        window: float,
        dt: float,
        peak_method: PeakMethod = "upcrossing",
        method: FitMethod = "mle",
        three_parameter: bool = False,
        interpolate: bool = True,
    ) -> None:
        self.window = _positive(window, "window")
        self.dt = _positive(dt, "dt")
        self.capacity = int(round(self.window / self.dt))
        if self.capacity < 3:
            raise ValueError(f"window={window!r}: holds {self.capacity} samples of dt={dt!r}; >= 3")
        self._opts = dict(
            peak_method=peak_method,
            method=method,
            three_parameter=three_parameter,
            interpolate=interpolate,
        )
        self._buf = np.zeros(self.capacity)
        self._head = 0  # next slot to write
        self._count = 0
        self._ref = 0.0
        self._s1 = 0.0
        self._s2 = 0.0
        self._since_resum = 0

    @property
    def n_samples(self) -> int:
        """Samples in the window."""
        return self._count

    def push(self, x: float | ArrayLike) -> None:
        """Append one sample or a batch (in time order). [unit]"""
        v = np.atleast_1d(np.asarray(x, dtype=float)).ravel()
        if v.size == 0:
            return
        if not np.all(np.isfinite(v)):
            raise ValueError(f"x: {int(np.sum(~np.isfinite(v)))} non-finite samples pushed")
        if self._count == 0:
            self._ref = float(v[0])
        if v.size >= self.capacity:
            self._buf[:] = v[-self.capacity :]
            self._head, self._count = 0, self.capacity
            self._resum()
            return
        slots = (self._head + np.arange(v.size)) % self.capacity
        if self._count == self.capacity:
            old = self._buf[slots] - self._ref
        else:
            # Only the slots past the filled part are free; the rest hold samples to drop.
            n_over = max(self._count + v.size - self.capacity, 0)
            old = self._buf[slots[v.size - n_over :]] - self._ref
        self._s1 -= float(np.sum(old))
        self._s2 -= float(np.sum(old**2))
        d = v - self._ref
        self._s1 += float(np.sum(d))
        self._s2 += float(np.sum(d**2))
        self._buf[slots] = v
        self._head = int((self._head + v.size) % self.capacity)
        self._count = min(self._count + v.size, self.capacity)
        self._since_resum += v.size
        if self._since_resum >= self.capacity:
            self._resum()

    def _resum(self) -> None:
        d = self.values() - self._ref
        self._s1, self._s2 = float(np.sum(d)), float(np.sum(d**2))
        self._since_resum = 0

    def _need(self) -> None:
        if self._count == 0:
            raise ValueError("window: 0 samples pushed; push samples before querying")

    def values(self) -> NDArray[np.float64]:
        """The window's samples, oldest first (a copy, O(window)). [unit]"""
        if self._count < self.capacity:
            return self._buf[: self._count].copy()
        return np.roll(self._buf, -self._head)

    @property
    def mean(self) -> float:
        """Mean of the window, O(1). [unit]"""
        self._need()
        return self._ref + self._s1 / self._count

    @property
    def std(self) -> float:
        """Standard deviation of the window (ddof=0, as ``summary_statistics``), O(1). [unit]"""
        self._need()
        m = self._s1 / self._count
        return float(np.sqrt(max(self._s2 / self._count - m * m, 0.0)))

    def tz(self) -> float:
        """Mean zero-upcrossing period of the window; needs MIN_CYCLES cycles. [s]"""
        self._need()
        return _tz_checked(self.values(), self.dt)

    def weibull(self) -> WeibullFit:
        """Weibull fit to the window's peaks (``fit_weibull_series``); needs MIN_PEAKS peaks."""
        self._need()
        return fit_weibull_series(self.values(), self.dt, **self._opts)

    def gumbel(self, duration: float = STORM_DURATION) -> Gumbel:
        """Gumbel law of the storm maximum (eq. 3.42) from the window's Weibull fit."""
        fit = self.weibull()
        return fit.gumbel(fit.n_in(duration))

    def mpm(
        self, duration: float = STORM_DURATION, route: Literal["weibull", "rayleigh"] = "weibull"
    ) -> float:
        """Most probable maximum level of a storm of ``duration`` [s]. [unit]"""
        self._need()
        if route == "rayleigh":
            return self.mean + most_probable_maximum_rayleigh(
                self.std, _positive(duration, "duration"), self.tz()
            )
        if route != "weibull":
            raise ValueError(f"route={route!r}: must be 'weibull' or 'rayleigh'")
        return self.gumbel(duration).u

    def expected_extreme(self, duration: float = STORM_DURATION) -> float:
        """Expected storm maximum level, eq. 3.43. [unit]"""
        return self.gumbel(duration).mean
