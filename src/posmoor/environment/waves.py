"""Irregular long- or short-crested sea as a sum of harmonic components.

Thesis eq. 2.9 with errata item 4; dispersion relation, cos-2s spreading, frequency band.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.special import betaincinv

from posmoor.constants import GRAVITY

Array = NDArray[np.float64]


@dataclass
class WaveComponents:
    """One realisation of an irregular sea.

    The elevation at NED point (x, y) is
    ``zeta(x, y, t) = sum_k a_k cos(omega_k t - kappa_k (x cos beta_k + y sin beta_k) + eps_k)``.

    Attributes
    ----------
    omega : (N,) array
        Component frequencies, one drawn at random inside each equal bin. [rad/s]
    amplitude : (N,) array
        a_k = sqrt(2 S(omega_k) d_omega_k) (times the spreading weight). [m]
    phase : (N,) array
        eps_k, uniform in [0, 2 pi). [rad]
    direction : (N,) array
        Propagation ("going to") direction of each component, clockwise from North. [rad]
    wavenumber : (N,) array
        kappa_k from the dispersion relation at the water depth. [rad/m]
    d_omega : (N,) array
        Bin width of each component. [rad/s]
    """

    omega: Array
    amplitude: Array
    phase: Array
    direction: Array
    wavenumber: Array
    d_omega: Array

    @property
    def n(self) -> int:
        return int(self.omega.size)

    def elevation(self, t: Array, x: float = 0.0, y: float = 0.0) -> Array:
        """Wave elevation zeta(t) at the fixed NED point (x, y). [m] (positive up)"""
        t = np.atleast_1d(np.asarray(t, dtype=float))
        k = self.wavenumber * (x * np.cos(self.direction) + y * np.sin(self.direction))
        # in blocks of time samples, in place: the (time x component) phase array of a long
        # record with many components (a tank record: 24 000 x 1 500) need not sit in memory
        # three times (the same operations: equal to rounding, the matrix-vector product
        # may sum a block's rows in another grouping)
        out = np.empty(t.shape)
        block = max(1, 2**20 // max(1, self.omega.size))
        for i in range(0, t.size, block):
            arg = np.outer(t[i : i + block], self.omega)
            arg -= k
            arg += self.phase
            np.cos(arg, out=arg)
            out[i : i + block] = arg @ self.amplitude
        return out


def wavenumber(omega: ArrayLike, depth: float = np.inf, g: float = GRAVITY) -> Array:
    """Wavenumber from the linear dispersion relation ``omega^2 = g k tanh(k h)``.

    Parameters
    ----------
    omega : array_like
        Angular frequency, >= 0. [rad/s]
    depth : float, optional
        Water depth h; ``np.inf`` gives deep water, k = omega^2 / g. [m]
    g : float, optional
        Acceleration of gravity. [m/s^2]

    Returns
    -------
    ndarray
        Wavenumber k, same shape as `omega`. [rad/m]

    Notes
    -----
    Vectorised Newton iteration from Eckart's (1952) explicit approximation
    ``k0 = (omega^2/g) / sqrt(tanh(omega^2 h / g))``, which is within 5% everywhere, so the
    iteration converges quadratically in a few steps. The derivative uses
    sech^2 = 1 - tanh^2 so that large k h cannot overflow ``cosh``.

    References
    ----------
    DNV-RP-C205 (2010), sec. 3.2 (linear wave theory, dispersion relation); Eckart, C. (1952), "The
    propagation of gravity waves from deep to shallow water", NBS Circular 521.
    """
    w = np.asarray(omega, dtype=float)
    k_deep = w**2 / g
    if not np.isfinite(depth):
        return k_deep
    h = float(depth)
    with np.errstate(divide="ignore", invalid="ignore"):
        k = np.where(w > 0.0, k_deep / np.sqrt(np.tanh(k_deep * h)), 0.0)
        for _ in range(50):
            th = np.tanh(k * h)
            f = g * k * th - w**2
            df = g * th + g * k * h * (1.0 - th**2)
            step = np.where(w > 0.0, f / df, 0.0)
            k = k - step
            if np.all(np.abs(step) <= 1e-15 * np.maximum(k, 1e-300)):
                break
    return k


def cos2s_pdf(theta: ArrayLike, s: float) -> Array:
    """Probability density of the cos-2s directional spreading function.

    ``D(theta) = Gamma(s+1) / (2 sqrt(pi) Gamma(s+1/2)) cos^(2s)(theta/2)`` on
    theta in (-pi, pi], theta measured from the mean direction.

    Parameters
    ----------
    theta : array_like
        Direction relative to the mean direction. [rad]
    s : float
        Spreading exponent, > 0. [-]

    Returns
    -------
    ndarray
        D(theta), integrating to one over a full turn. [1/rad]

    References
    ----------
    Longuet-Higgins, Cartwright and Smith (1963); DNV-RP-C205 (2010), sec. 3.5.8.
    """
    th = np.asarray(theta, dtype=float)
    c = math.exp(math.lgamma(s + 1.0) - math.lgamma(s + 0.5)) / (2.0 * math.sqrt(math.pi))
    return c * np.abs(np.cos(th / 2.0)) ** (2.0 * s)


def _cos2s_directions(u: Array, mean: float, s: float) -> Array:
    # Exact inverse-CDF sampling: with X = (theta - mean)/2, sin^2 X ~ Beta(1/2, s + 1/2)
    # (substitute u = sin^2 X in cos^(2s) X dX). One uniform in (-1, 1) per component
    # gives both the sign and the Beta quantile, so one draw per component fixes the order.
    beta_q = betaincinv(0.5, s + 0.5, np.abs(u))
    x = np.sign(u) * np.arcsin(np.sqrt(beta_q))
    return np.mod(mean + 2.0 * x, 2.0 * np.pi)


def realise_waves(
    spectrum: Callable[[Array], Array],
    n_components: int,
    omega_min: float,
    omega_max: float,
    direction: float,
    rng: np.random.Generator,
    spreading_s: float | None = None,
    water_depth: float = np.inf,
    g: float = GRAVITY,
) -> WaveComponents:
    """One random realisation of an irregular sea (thesis eq. 2.9, errata item 4).

    The band [omega_min, omega_max] is cut into `n_components` equal bins; one frequency is
    drawn uniformly inside each bin (so the record has no repetition period, docs/conventions.md),
    each with amplitude ``a_k = sqrt(2 S(omega_k) d_omega)`` and a uniform random phase.

    Parameters
    ----------
    spectrum : callable
        ``S(omega)`` one-sided wave spectrum, e.g. from
        :func:`posmoor.environment.spectra.make_spectrum`. [m^2 s/rad]
    n_components : int
        Number of harmonic components N, >= 1. [-]
    omega_min, omega_max : float
        Band to realise, 0 <= omega_min < omega_max; see :func:`default_frequency_range`.
        [rad/s]
    direction : float
        Mean propagation ("going to") direction, clockwise from North. [rad]
    rng : numpy.random.Generator
        Random source; the draws are, in this order, N frequency uniforms, N phases and (only
        with spreading) N direction uniforms, so the same generator state gives bit-identical
        components.
    spreading_s : float, optional
        Exponent s of cos-2s spreading, D ~ cos^(2s)((theta - direction)/2). Each component
        then gets one direction drawn from D (a single direction per frequency, so no phase
        locking between directions and amplitudes unchanged). ``None``: long-crested. [-]
    water_depth : float, optional
        Water depth for the dispersion relation; ``np.inf`` for deep water. [m]
    g : float, optional
        Acceleration of gravity. [m/s^2]

    Returns
    -------
    WaveComponents
        The realisation; ``.elevation(t, x, y)`` gives zeta(t).

    References
    ----------
    Thesis eq. 2.9 (with the time t, errata 4); Faltinsen (1990), *Sea Loads on Ships and
    Offshore Structures*, sec. 2.3; DNV-RP-C205 (2010), sec. 3.5.8 (cos-2s spreading).
    """
    if n_components < 1:
        raise ValueError(f"n_components = {n_components!r} is invalid: it must be >= 1")
    if not (0.0 <= omega_min < omega_max):
        raise ValueError(
            f"omega_min = {omega_min!r}, omega_max = {omega_max!r} are invalid: need "
            "0 <= omega_min < omega_max [rad/s]"
        )
    if spreading_s is not None and not spreading_s > 0.0:
        raise ValueError(f"spreading_s = {spreading_s!r} is invalid: it must be > 0 or None")
    n = int(n_components)
    edges = np.linspace(omega_min, omega_max, n + 1)
    d_omega = np.diff(edges)
    omega = edges[:-1] + rng.random(n) * d_omega
    phase = rng.uniform(0.0, 2.0 * np.pi, n)
    if spreading_s is None:
        theta = np.full(n, float(direction))
    else:
        theta = _cos2s_directions(rng.uniform(-1.0, 1.0, n), float(direction), spreading_s)
    amplitude = np.sqrt(2.0 * np.asarray(spectrum(omega), dtype=float) * d_omega)
    return WaveComponents(
        omega=omega,
        amplitude=amplitude,
        phase=phase,
        direction=theta,
        wavenumber=wavenumber(omega, water_depth, g),
        d_omega=d_omega,
    )


def default_frequency_range(
    spectrum: Callable[[Array], Array], hs: float, tp: float, energy_left_out: float = 0.005
) -> tuple[float, float]:
    """Frequency band that holds all but `energy_left_out` of a spectrum's energy.

    Rule: integrate S on a fine logarithmic grid from min(0.1 wp, 0.5 w_swell) to 30 wp, with
    wp = 2 pi/Tp and w_swell = 2 pi/(6.6 Hs^(1/3) + 2) the lowest secondary swell peak of the
    Torsethaugen model; return the omega at which the cumulative energy reaches
    energy_left_out/2 and 1 - energy_left_out/2 (equal tails).

    Parameters
    ----------
    spectrum : callable
        ``S(omega)``. [m^2 s/rad]
    hs : float
        Significant wave height, used only to place the low end of the search grid. [m]
    tp : float
        Spectral peak period. [s]
    energy_left_out : float, optional
        Fraction of m0 left outside the band, split equally between both tails. [-]

    Returns
    -------
    (float, float)
        (omega_min, omega_max). [rad/s]

    Notes
    -----
    For Pierson-Moskowitz the cumulative energy is exp(-5/4 (wp/w)^4), so the default rule
    gives 0.675 wp and 4.73 wp (checked in the tests). The omega^-5 tail makes the upper
    bound high; realisations with few components may prefer a narrower band.
    """
    wp = 2.0 * np.pi / tp
    w_swell = 2.0 * np.pi / (6.6 * hs ** (1.0 / 3.0) + 2.0)
    w = np.geomspace(min(0.1 * wp, 0.5 * w_swell), 30.0 * wp, 20001)
    s = np.asarray(spectrum(w), dtype=float)
    cum = np.concatenate(([0.0], np.cumsum(0.5 * (s[1:] + s[:-1]) * np.diff(w))))
    cum /= cum[-1]
    tail = 0.5 * energy_left_out
    return float(np.interp(tail, cum, w)), float(np.interp(1.0 - tail, cum, w))
