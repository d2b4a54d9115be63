"""Response spectra of simulated or measured time series, in rad/s (thesis Figs. 4.10-4.11).

Welch's averaged periodogram (scipy.signal.welch), converted from Hz to the angular-frequency
density used by posmoor's wave spectra (DNV-RP-C205 section 3.5).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.signal import welch

Array = NDArray[np.float64]


def response_spectrum(
    t: ArrayLike, x: ArrayLike, nperseg: int | None = None
) -> tuple[Array, Array]:
    """One-sided variance spectrum S(omega) of a uniformly sampled signal by Welch's method.

    scipy returns the one-sided density in Hz, ``S_f(f)`` [unit^2/Hz] with
    ``integral S_f df = variance``. With ``omega = 2 pi f`` and ``d omega = 2 pi df`` the same
    variance requires ``S(omega) = S_f(omega / (2 pi)) / (2 pi)``, so
    ``integral S(omega) d omega = variance`` as for a wave spectrum.

    Parameters
    ----------
    t : (n,) array_like
        Time, uniformly spaced. [s]
    x : (n,) array_like
        Signal. [unit]
    nperseg : int, optional
        Samples per Welch segment (Hann window, 50 % overlap). The default, ``n // 8`` but at
        least 256 samples and at most n, averages about 15 segments; the frequency
        resolution is ``2 pi / (nperseg dt)`` [rad/s], so slow-drift responses need long
        segments and hence long records. A value above n is taken as n (one segment: the
        record).

    Returns
    -------
    omega : (m,) ndarray
        Angular frequency, 0 to the Nyquist frequency pi / dt. [rad/s]
    S : (m,) ndarray
        One-sided spectral density of ``x`` about its mean (each segment's mean is removed).
        [unit^2 s/rad]

    References
    ----------
    Welch, P. D. (1967). The use of fast Fourier transform for the estimation of power
    spectra. IEEE Trans. Audio Electroacoust. 15(2), 70-73.
    DNV-RP-C205 (2021), section 3.5.
    """
    t = np.asarray(t, dtype=float)
    x = np.asarray(x, dtype=float)
    dt = (t[-1] - t[0]) / (t.size - 1)
    # Welch assumes a constant step; a variable-step log would silently smear the spectrum.
    if not np.allclose(np.diff(t), dt, rtol=1e-6, atol=0.0):
        raise ValueError("response_spectrum needs uniformly sampled t; resample first")
    if nperseg is None:
        nperseg = max(256, x.size // 8)
    elif int(nperseg) < 2:
        raise ValueError(f"response_spectrum: nperseg={nperseg!r}; it must be an integer >= 2")
    # a segment longer than the record is the record (what scipy does, with a warning)
    nperseg = min(int(nperseg), x.size)
    f, s_f = welch(
        x, fs=1.0 / dt, window="hann", nperseg=nperseg, detrend="constant", scaling="density"
    )
    return 2.0 * np.pi * f, s_f / (2.0 * np.pi)


def spectral_moment(omega: ArrayLike, S: ArrayLike, n: int = 0) -> float:
    """Spectral moment m_n = integral omega^n S(omega) d omega (trapezoidal rule).

    Parameters
    ----------
    omega : (m,) array_like
        Angular frequency. [rad/s]
    S : (m,) array_like
        One-sided spectral density. [unit^2 s/rad]
    n : int
        Order of the moment.

    Returns
    -------
    float
        m_n. [unit^2 (rad/s)^n]

    References
    ----------
    DNV-RP-C205 (2021), eq. 3.5.
    """
    omega = np.asarray(omega, dtype=float)
    return float(np.trapezoid(omega**n * np.asarray(S, dtype=float), omega))


def significant_value(omega: ArrayLike, S: ArrayLike) -> float:
    """Significant double amplitude 4 sqrt(m0), as H_s = 4 sqrt(m0) for waves.

    Parameters
    ----------
    omega : (m,) array_like
        Angular frequency. [rad/s]
    S : (m,) array_like
        One-sided spectral density. [unit^2 s/rad]

    Returns
    -------
    float
        4 sqrt(m0): the mean of the highest third of peak-to-trough heights of a narrow-band
        Gaussian process. [unit]

    References
    ----------
    DNV-RP-C205 (2021), section 3.5.5 (H_m0 = 4 sqrt(m0)).
    """
    return 4.0 * float(np.sqrt(spectral_moment(omega, S, 0)))
