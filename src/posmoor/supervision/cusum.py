"""CUSUM change detection on a Gaussian residual, with the threshold designed from a target
mean time between false alarms (Basseville and Nikiforov 1993, ch. 2 and 5; Siegmund 1985).

Standardised one-sided CUSUM (Page 1954) for a mean change of a white Gaussian residual
``x_k ~ N(mu0, sigma^2)`` to ``mu0 + delta``: with ``z_k = (x_k - mu0)/sigma`` and the
reference value ``k = delta/(2 sigma)``, the statistic ``S_k = max(0, S_{k-1} + z_k - k)`` is
the log-likelihood ratio CUSUM scaled by ``sigma/delta``; alarm when ``S_k >= h``.

Average run length (Siegmund's corrected diffusion approximation, Basseville and Nikiforov
eq. 5.2.44 in standardised form): for a true standardised mean ``mu``, with ``D = mu - k`` and
``b = h + 1.166``, ``ARL(mu) = (exp(-2 D b) + 2 D b - 1) / (2 D^2)`` (``b^2`` when D = 0).
The fault-free ARL is ARL(0); the mean detection delay of a change of delta is ARL(2k). A
two-sided test runs one CUSUM per sign: ``1/ARL0_two = 2/ARL0_one``.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit
from numpy.typing import NDArray
from scipy.optimize import brentq

Array = NDArray[np.float64]

_RHO = 1.166  # Siegmund's overshoot correction, 2 * 0.583 [-]


def siegmund_arl(h: float, k: float, mu: float = 0.0) -> float:
    """Average run length [samples] of a standardised one-sided CUSUM.

    Parameters
    ----------
    h : float
        Threshold on the standardised statistic, >= 0. [-]
    k : float
        Reference value (half the design shift in sigma), > 0. [-]
    mu : float, optional
        True mean of the standardised residual (0 fault-free). [-]

    Returns
    -------
    float
        Mean number of samples to an alarm (Siegmund 1985; Basseville and Nikiforov 1993,
        eq. 5.2.44). Accurate to a few per cent for h >= 2.
    """
    d = mu - k
    b = h + _RHO
    if abs(d) < 1e-9:
        return b * b
    x = 2.0 * d * b
    if x < -700.0:  # exp overflows: the fault-free ARL is astronomically long
        return math.inf
    return (math.exp(-x) + x - 1.0) / (2.0 * d * d)


def design_threshold(
    shift: float, mean_time_between_false_alarms: float, sample_time: float, two_sided: bool
) -> float:
    """Threshold h that gives a target mean time between false alarms.

    Parameters
    ----------
    shift : float
        Design change delta in units of sigma, > 0 (k = shift/2). [-]
    mean_time_between_false_alarms : float
        Target fault-free mean time to an alarm, > sample_time. [s]
    sample_time : float
        Interval between residual samples (the residual must be white at this rate). [s]
    two_sided : bool
        Both signs of the change are watched (halves each side's false-alarm time).

    Returns
    -------
    float
        h, solving ARL0(h) = T_fa / T_s (times 2 for two-sided). [-]
    """
    k = 0.5 * shift
    target = mean_time_between_false_alarms / sample_time * (2.0 if two_sided else 1.0)
    if siegmund_arl(0.0, k) >= target:
        return 0.0
    hi = 1.0
    while siegmund_arl(hi, k) < target:
        hi *= 2.0
    return float(brentq(lambda h: math.log(siegmund_arl(h, k)) - math.log(target), 0.0, hi))


def detection_delay(h: float, shift: float, change: float, sample_time: float) -> float:
    """Mean detection delay [s] of a change of `change` sigma for a CUSUM designed for `shift`.

    The delay counts from the first changed sample with the statistic at 0 (Lorden's worst
    case is the same to within one sample). [s]
    """
    return siegmund_arl(h, 0.5 * shift, change) * sample_time


def integral_time_scale(x: Array, sample_time: float) -> float:
    """Integral time scale of a stationary record, ``T = dt (1/2 + sum_k rho_k)`` summed to the
    first zero crossing of the autocorrelation rho (trapezoidal rule; Bendat and Piersol
    2010, sec. 5.1). [s]

    A CUSUM designed for white samples keeps its false-alarm rate on a correlated residual
    when it samples the residual every two to three integral time scales (the correlation
    between samples is then ``exp(-2)`` to ``exp(-3)`` for a Gauss-Markov residual); use this
    to choose a detector's ``sample_time`` from a fault-free record.

    Parameters
    ----------
    x : (N,) array
        Fault-free residual record. [any unit]
    sample_time : float
        Its sample interval. [s]

    Returns
    -------
    float
        [s]; for a first-order Gauss-Markov process with time constant tau, about tau.
    """
    z = np.asarray(x, dtype=float) - np.mean(x)
    n = z.size
    f = np.fft.rfft(z, 2 * n)
    acf = np.fft.irfft(f * np.conj(f))[:n]
    rho = acf / acf[0]
    neg = np.flatnonzero(rho <= 0.0)
    m = int(neg[0]) if neg.size else n
    return float(sample_time * (0.5 + np.sum(rho[1:m])))


@njit(cache=True)
def _scan(z: Array, k: float, h: float, two_sided: bool) -> tuple:
    """Run the standardised CUSUM over z, restarting at 0 after each alarm."""
    n = z.size
    alarms = np.zeros(n, dtype=np.bool_)
    gp = 0.0
    gm = 0.0
    for i in range(n):
        gp = max(0.0, gp + z[i] - k)
        if two_sided:
            gm = max(0.0, gm - z[i] - k)
        if gp >= h or gm >= h:
            alarms[i] = True
            gp = 0.0
            gm = 0.0
    return alarms, gp, gm


class Cusum:
    """Two- or one-sided standardised CUSUM on one or several independent residuals.

    Parameters
    ----------
    sigma : float or (n,) array
        Fault-free standard deviation of each residual. [units of the residual]
    shift : float
        Design change in sigma, > 0. [-]
    threshold : float
        h on the standardised statistic (see :func:`design_threshold`). [-]
    mean : float or (n,) array, optional
        Fault-free mean mu0. [units of the residual]
    two_sided : bool, optional
    """

    def __init__(
        self,
        sigma: float | Array,
        shift: float,
        threshold: float,
        mean: float | Array = 0.0,
        two_sided: bool = True,
    ):
        self.sigma = np.atleast_1d(np.asarray(sigma, dtype=float))
        self.mean = np.broadcast_to(np.asarray(mean, dtype=float), self.sigma.shape).copy()
        self.k = 0.5 * float(shift)
        self.h = float(threshold)
        self.two_sided = bool(two_sided)
        self.g_plus = np.zeros(self.sigma.shape)
        self.g_minus = np.zeros(self.sigma.shape)

    def reset(self) -> None:
        """Statistics back to 0 (after an alarm has been handled)."""
        self.g_plus[:] = 0.0
        self.g_minus[:] = 0.0

    def step(self, x: float | Array) -> NDArray[np.bool_]:
        """Add one residual sample; returns which channels are in alarm (statistic >= h).

        NaN samples (no measurement) leave the statistics unchanged.
        """
        z = (np.asarray(x, dtype=float) - self.mean) / self.sigma
        ok = np.isfinite(z)
        z = np.where(ok, z, 0.0)
        self.g_plus = np.where(ok, np.maximum(0.0, self.g_plus + z - self.k), self.g_plus)
        if self.two_sided:
            self.g_minus = np.where(ok, np.maximum(0.0, self.g_minus - z - self.k), self.g_minus)
        return self.statistic >= self.h

    @property
    def statistic(self) -> Array:
        """max(g+, g-) per channel. [-]"""
        return np.maximum(self.g_plus, self.g_minus)

    def run(self, x: Array) -> NDArray[np.bool_]:
        """Scan a whole record of one channel (restarting after every alarm).

        Parameters
        ----------
        x : (N,) array
            Residual samples. [units of the residual]

        Returns
        -------
        (N,) bool array
            True at each alarm sample.
        """
        if self.sigma.size != 1:
            raise ValueError("Cusum.run scans one channel; build one Cusum per channel")
        z = (np.asarray(x, dtype=float) - self.mean[0]) / self.sigma[0]
        alarms, gp, gm = _scan(np.ascontiguousarray(z), self.k, self.h, self.two_sided)
        self.g_plus[0] = gp
        self.g_minus[0] = gm
        return alarms
