"""Summary statistics and short-term extremes of simulation results (conventions.md, Results).

Rayleigh most probable maximum of a narrow-banded Gaussian process (DNV-OS-E301 ch. 2 sec. 2;
Naess and Moan 2013, ch. 7) and the zero-upcrossing period counted from the record.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike


def zero_upcrossing_period(t: ArrayLike, x: ArrayLike) -> float | None:
    """Mean zero-upcrossing period T_z of a signal about its mean, counted from the record.

    Crossing times are found by linear interpolation between samples, and
    ``T_z = (t_last - t_first) / (n_up - 1)`` uses whole crossing-to-crossing intervals only,
    so that a record's ragged ends do not bias it.

    Parameters
    ----------
    t : (n,) array_like
        Time, increasing. [s]
    x : (n,) array_like
        Signal. [unit]

    Returns
    -------
    float or None
        T_z [s]; None if the record has fewer than two upcrossings (a constant or a drift).

    References
    ----------
    Rice, S. O. (1945). Mathematical analysis of random noise. Bell Syst. Tech. J. 24:
    for a Gaussian process T_z = 2 pi sqrt(m0 / m2).
    """
    t = np.asarray(t, dtype=float)
    y = np.asarray(x, dtype=float)
    y = y - np.mean(y)
    # An upcrossing: strictly below, then at or above (so a sample exactly at zero counts once).
    k = np.flatnonzero((y[:-1] < 0.0) & (y[1:] >= 0.0))
    if k.size < 2:
        return None
    tc = t[k] - y[k] * (t[k + 1] - t[k]) / (y[k + 1] - y[k])
    return float((tc[-1] - tc[0]) / (k.size - 1))


def most_probable_maximum_rayleigh(std: float, duration: float, tz: float) -> float:
    """Most probable largest maximum above the mean of a narrow-banded Gaussian process.

    With ``N = duration / tz`` Rayleigh-distributed maxima, the mode of the largest one is
    ``sigma sqrt(2 ln N)`` for large N.

    Parameters
    ----------
    std : float
        Standard deviation sigma of the process. [unit]
    duration : float
        Duration of the short-term condition, e.g. 10800 s for 3 h. [s]
    tz : float
        Mean zero-upcrossing period, i.e. the mean period between maxima. [s]

    Returns
    -------
    float
        Most probable maximum excursion above the mean (add the mean for the level). [unit]

    Notes
    -----
    A wide-banded process (wave-frequency motion on a slow drift) has more maxima than
    upcrossings; counting with T_z keeps the Rayleigh assumption and underestimates the number
    of local maxima, which is the usual engineering convention (DNV-OS-E301).

    References
    ----------
    DNV-OS-E301 (2021). Position mooring, ch. 2 sec. 2.
    Naess, A. and Moan, T. (2013). Stochastic Dynamics of Marine Structures, ch. 7.
    """
    n = duration / tz
    if n <= 1.0:
        raise ValueError(f"duration / tz = {n:g} must exceed 1 (duration={duration}, tz={tz})")
    return float(std * np.sqrt(2.0 * np.log(n)))
