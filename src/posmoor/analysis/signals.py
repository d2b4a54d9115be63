"""Signal measures used by the studies: band-limited standard deviations, transfer estimates
between two records, and the power a load feeds into a resonant mode.

Moved from the closed-loop study (then ``studies/closed_loop_study.py``, now the notebook
``studies/closed-loop-study.md``) so that studies, reports
and tests share one tested implementation.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike

from posmoor.analysis.spectra import response_spectrum


def band_std(t: ArrayLike, x: ArrayLike, lo: float, hi: float, nperseg: int = 4096) -> float:
    """Standard deviation of ``x`` inside the band [lo, hi) from its Welch spectrum.

    sqrt of the integral of the one-sided spectrum S(omega) over the band
    (:func:`posmoor.analysis.spectra.response_spectrum`); 0 when fewer than two spectral lines
    fall inside.

    Parameters
    ----------
    t, x : array_like, shape (n,)
        Equally spaced time [s] and the signal [unit of x].
    lo, hi : float
        Band limits. [rad/s]
    nperseg : int
        Welch segment length (at most the record length). [-]

    Returns
    -------
    float
        [unit of x]
    """
    x = np.asarray(x, dtype=float)
    w, S = response_spectrum(t, x, nperseg=min(int(nperseg), x.size))
    k = (w >= lo) & (w < hi)
    return float(np.sqrt(np.trapezoid(S[k], w[k]))) if k.sum() > 1 else 0.0


def transfer_at(
    t: ArrayLike,
    x: ArrayLike,
    y: ArrayLike,
    omega: float,
    t0: float = 0.0,
    segment: float = 40.0,
) -> tuple[float, float]:
    """H1 estimate of the transfer x -> y at one frequency: gain and phase lag of y behind x.

    ``H1 = S_xy / S_xx`` (Bendat and Piersol, *Random Data*, ch. 9) from Welch cross- and
    auto-spectra over segments of ``segment`` seconds, read at the spectral line nearest to
    ``omega``; samples before ``t0`` are left out, NaNs count as 0.

    Parameters
    ----------
    t, x, y : array_like, shape (n,)
        Equally spaced time [s], input and output records.
    omega : float
        Frequency. [rad/s]
    t0 : float
        Start of the part used. [s]
    segment : float
        Welch segment length. [s]

    Returns
    -------
    tuple of float
        ``(|H| [unit y / unit x], phase lag of y behind x [deg])``.
    """
    from scipy.signal import csd, welch

    t = np.asarray(t, dtype=float)
    k = t >= t0
    fs = 1.0 / float(t[1] - t[0])
    xs = np.nan_to_num(np.asarray(x, dtype=float)[k])
    ys = np.nan_to_num(np.asarray(y, dtype=float)[k])
    n = min(int(segment * fs), xs.size)
    f, pxy = csd(xs, ys, fs=fs, nperseg=n)
    _, pxx = welch(xs, fs=fs, nperseg=n)
    j = int(np.argmin(np.abs(2.0 * np.pi * f - omega)))
    h = pxy[j] / pxx[j]
    return float(abs(h)), float(-np.rad2deg(np.angle(h)))


def band_power(
    t: ArrayLike, force: ArrayLike, velocity: ArrayLike, lo: float, hi: float, order: int = 4
) -> float:
    """Mean power a load puts into a mode inside a frequency band: mean of F v, both
    band-passed to [lo, hi] (zero-phase Butterworth, ``scipy.signal.sosfiltfilt``).

    Positive: energy flows INTO the motion. For a moment, pass the moment and the angular
    velocity.

    Parameters
    ----------
    t : array_like, shape (n,)
        Equally spaced time. [s]
    force, velocity : array_like, shape (n,)
        Load [N or N m] and the velocity it acts on [m/s or rad/s]; NaNs count as 0.
    lo, hi : float
        Band. [rad/s]
    order : int
        Butterworth order.

    Returns
    -------
    float
        [W]
    """
    from scipy.signal import butter, sosfiltfilt

    t = np.asarray(t, dtype=float)
    fs = 1.0 / float(t[1] - t[0])
    sos = butter(order, [lo / (2 * math.pi), hi / (2 * math.pi)], btype="band", fs=fs, output="sos")
    f = sosfiltfilt(sos, np.nan_to_num(np.asarray(force, dtype=float)))
    v = sosfiltfilt(sos, np.nan_to_num(np.asarray(velocity, dtype=float)))
    return float(np.mean(f * v))
