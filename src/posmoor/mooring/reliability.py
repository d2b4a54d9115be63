"""Reliability index of each mooring line against breaking, from online tension statistics.

Thesis section 3.7.3, eq. 3.47 (Berntsen, Aamo and Leira 2006), with the scatter of the storm's
extreme tension added to the denominator, which the thesis notes is missing.

A property of the mooring lines (their strength against the storm's extreme tension), so it
lives in ``posmoor.mooring`` and uses only the leaf statistics of :mod:`posmoor.stats`; the
guidance (setpoint chasing) and the analysis of results import it from here.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy import integrate, optimize, stats

from posmoor.stats.extremes import (
    STORM_DURATION,
    Gumbel,
    MovingWindowExtremes,
    extreme_by_gust_factor,
    gust_factor,
)


def _check_strength(mbl_mean: ArrayLike, mbl_cov: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
    mu = np.asarray(mbl_mean, dtype=float)
    cov = np.asarray(mbl_cov, dtype=float)
    if not np.all(np.isfinite(mu)) or np.any(mu <= 0.0):
        raise ValueError(
            f"mbl_mean={mbl_mean!r}: mean breaking strength must be finite and > 0 [N]"
        )
    if not np.all(np.isfinite(cov)) or np.any(cov < 0.0):
        raise ValueError(
            f"mbl_cov={mbl_cov!r}: coefficient of variation of the breaking strength must be "
            "finite and >= 0 (a fraction, e.g. 0.05)"
        )
    return mu, cov


def reliability_index(
    mbl_mean: ArrayLike,
    mbl_cov: ArrayLike,
    extreme_tension: ArrayLike,
    extreme_std: ArrayLike = 0.0,
) -> NDArray[np.float64]:
    """Second-moment reliability index of a line, resistance and extreme load both uncertain.

    ``delta = (T_c - T_ex) / sqrt(sigma_c^2 + sigma_ex^2)``, ``sigma_c = cov T_c``.

    With ``extreme_std = 0`` this is thesis eq. 3.47 exactly. The thesis remarks (sec. 3.7.3)
    that eq. 3.47 leaves out the scatter of the dynamic tension and so overstates the index;
    posmoor adds it as the standard deviation sigma_ex of the storm's extreme tension, treated
    as a random load independent of the strength: this is Cornell's index for the safety margin
    M = R - S with R ~ (T_c, sigma_c) and S ~ (T_ex, sigma_ex) (Cornell 1969; Madsen, Krenk and
    Lind 1986, ch. 3). For a Gumbel extreme (eq. 3.41-3.43) ``T_ex = u + gamma / alpha`` and
    ``sigma_ex = pi / (alpha sqrt 6)`` (``reliability_index_gumbel``).

    Parameters
    ----------
    mbl_mean : array_like
        Mean breaking strength T_c of each line, > 0. [N]
    mbl_cov : array_like
        Coefficient of variation of the breaking strength, >= 0. [-]
    extreme_tension : array_like
        Mean (expected) extreme tension T_ex of the storm. [N]
    extreme_std : array_like
        Standard deviation of the extreme tension, >= 0. [N]

    Returns
    -------
    ndarray
        delta, one per line (broadcast of the inputs). [-]
    """
    mu, cov = _check_strength(mbl_mean, mbl_cov)
    s_ex = np.asarray(extreme_std, dtype=float)
    if not np.all(np.isfinite(s_ex)) or np.any(s_ex < 0.0):
        raise ValueError(f"extreme_std={extreme_std!r}: must be finite and >= 0 [N]")
    den = np.sqrt((cov * mu) ** 2 + s_ex**2)
    if np.any(den == 0.0):
        raise ValueError(
            "mbl_cov=0 and extreme_std=0: no scatter at all, the index is undefined; give the "
            "breaking strength a coefficient of variation > 0"
        )
    return (mu - np.asarray(extreme_tension, dtype=float)) / den


def reliability_index_gust(
    mbl_mean: ArrayLike,
    mbl_cov: ArrayLike,
    mean: ArrayLike,
    std: ArrayLike,
    k: ArrayLike,
    n_peaks: ArrayLike | None = None,
) -> NDArray[np.float64]:
    """Reliability index with the gust-factor extreme T_ex = T + k sigma (eq. 3.44, 3.47).

    Parameters
    ----------
    mbl_mean, mbl_cov : array_like
        Mean breaking strength [N] and its coefficient of variation [-].
    mean, std : array_like
        Mean and standard deviation of each line's tension record. [N]
    k : array_like
        Gust factor (``posmoor.stats.extremes.gust_factor`` gives the Gaussian value). [-]
    n_peaks : array_like, optional
        Number of peaks (cycles) in the storm. Given: the dynamic scatter term is included as
        the std of the largest of n Rayleigh peaks, ``pi sigma / (sqrt 6 sqrt(2 ln n))``
        (eq. 3.42 with beta_w = 2, theta_w = sigma sqrt 2). None: eq. 3.47 as printed.

    Returns
    -------
    ndarray
        delta per line. [-]
    """
    t_ex = extreme_by_gust_factor(mean, std, k)
    if n_peaks is None:
        s_ex: ArrayLike = 0.0
    else:
        n = np.asarray(n_peaks, dtype=float)
        if np.any(~(n > 1.0)):
            raise ValueError(f"n_peaks={n_peaks!r}: number of peaks must exceed 1")
        s_ex = np.pi * np.asarray(std, dtype=float) / (np.sqrt(6.0) * np.sqrt(2.0 * np.log(n)))
    return reliability_index(mbl_mean, mbl_cov, t_ex, s_ex)


def reliability_index_gumbel(
    mbl_mean: float, mbl_cov: float, extreme: Gumbel, exact: bool = False
) -> float:
    """Reliability index of one line against a Gumbel-distributed storm extreme (eq. 3.41).

    Parameters
    ----------
    mbl_mean : float
        Mean breaking strength T_c, > 0. [N]
    mbl_cov : float
        Coefficient of variation of the (normal) breaking strength, >= 0. [-]
    extreme : Gumbel
        Law of the storm's largest tension, e.g. ``WeibullFit.gumbel(N)`` (eq. 3.42) or a
        ``fit_gumbel`` to per-seed maxima. [N]
    exact : bool
        False: the second-moment index of ``reliability_index`` with the Gumbel mean and std.
        True: the generalised index ``-Phi^-1(P_f)`` (Ditlevsen 1979) with
        ``P_f = P(R < S) = integral f_R(r) (1 - F_S(r)) dr`` by quadrature, R normal and S
        Gumbel; this accounts for the Gumbel's heavy upper tail, which the second-moment index
        does not, and so is lower.

    Returns
    -------
    float
        delta. [-]
    """
    mu, cov = (float(v) for v in _check_strength(mbl_mean, mbl_cov))
    if not exact:
        return float(reliability_index(mu, cov, extreme.mean, extreme.std))
    sig = cov * mu
    if sig == 0.0:
        raise ValueError("mbl_cov=0: the exact index needs a breaking strength with scatter")
    a, u = extreme.alpha, extreme.u

    def log_integrand(zr: float) -> float:
        # In the standard strength variable zr = (r - mu) / sig. 1 - F_S(r) =
        # -expm1(-exp(-a (r - u))) is taken in logs so that the tails do not underflow.
        e = -a * (mu + sig * zr - u)
        log_tail = e if e < -30.0 else float(np.log(-np.expm1(-np.exp(min(e, 700.0)))))
        return -0.5 * zr * zr - 0.5 * np.log(2.0 * np.pi) + log_tail

    # The integrand is one bump at the "design point" z*; integrate +-15 standard widths of the
    # strength around it (beyond, the normal factor alone is below e^-100 of the peak), split
    # there and scaled by the peak value so that quad sees order-one numbers.
    z_lo = min((u - mu) / sig, 0.0) - 40.0
    z_star = float(
        optimize.minimize_scalar(
            lambda zr: -log_integrand(zr),
            bounds=(z_lo, 40.0),
            method="bounded",
            options={"xatol": 1e-9},
        ).x
    )
    peak = log_integrand(z_star)
    f = lambda zr: np.exp(log_integrand(zr) - peak)
    p1 = integrate.quad(f, z_star - 15.0, z_star, epsabs=0.0, epsrel=1e-10, limit=200)[0]
    p2 = integrate.quad(f, z_star, z_star + 15.0, epsabs=0.0, epsrel=1e-10, limit=200)[0]
    log_pf = peak + np.log(p1 + p2)
    # P_f below 1e-300 is beyond any strength data: report an infinite index.
    return float(-stats.norm.ppf(np.exp(log_pf))) if log_pf > -690.0 else float("inf")


def line_reliability_indices(
    windows: Sequence[MovingWindowExtremes],
    mbl_mean: ArrayLike,
    mbl_cov: ArrayLike,
    duration: float = STORM_DURATION,
    route: Literal["weibull", "gust"] = "weibull",
    k: ArrayLike | None = None,
) -> NDArray[np.float64]:
    """Reliability index of every line from its online tension statistics (eq. 3.47 + scatter).

    Parameters
    ----------
    windows : sequence of MovingWindowExtremes
        One moving window of fairlead tension per line (line 1 first). [N]
    mbl_mean, mbl_cov : array_like
        Mean breaking strength [N] and its coefficient of variation [-], per line or shared.
    duration : float
        Storm duration the extreme refers to, default 3 h. [s]
    route : {"weibull", "gust"}
        ``"weibull"``: Weibull fit to the window's peaks, Gumbel law of the storm maximum
        (eq. 3.42), T_ex its mean (eq. 3.43) and sigma_ex its std. ``"gust"``: T_ex = T + k sigma
        (eq. 3.44) with sigma_ex from the Rayleigh extreme of N = duration / T_z cycles.
    k : array_like, optional
        Gust factor per line for ``"gust"``; default the Gaussian expected-extreme value
        ``gust_factor(N, "expected")``.

    Returns
    -------
    ndarray
        delta per line. [-]

    Notes
    -----
    Cost O(window) per line (see ``MovingWindowExtremes``): call at the guidance rate.
    """
    if len(windows) == 0:
        raise ValueError("windows: 0 lines; one MovingWindowExtremes per line is needed")
    _check_strength(mbl_mean, mbl_cov)
    mu = np.broadcast_to(np.asarray(mbl_mean, dtype=float), (len(windows),))
    cov = np.broadcast_to(np.asarray(mbl_cov, dtype=float), (len(windows),))
    if route == "weibull":
        g = [w.gumbel(duration) for w in windows]
        return reliability_index(mu, cov, [x.mean for x in g], [x.std for x in g])
    if route != "gust":
        raise ValueError(f"route={route!r}: must be 'weibull' or 'gust'")
    n = np.array([duration / w.tz() for w in windows])
    kk = np.array([gust_factor(v, "expected") for v in n]) if k is None else k
    mean = np.array([w.mean for w in windows])
    std = np.array([w.std for w in windows])
    return reliability_index_gust(mu, cov, mean, std, kk, n)
