"""Most probable maxima of Gaussian processes from stored moments (mean, variance, m2).

Used by the frequency-domain screen (:mod:`posmoor.batch.screen`) and by the operability
analysis of screened cases (:mod:`posmoor.analysis.operability`): pure maths on arrays, so it
lives below both (the analysis must not import the batch layer, which runs the engine).
"""

from __future__ import annotations

from typing import Any

import numpy as np

Array = np.ndarray

#: The moments stored per quantity: mean, variance, and the variance of the derivative
#: (m2 = spectral moment of order 2).
MOMENTS = ("mean", "var", "m2")


def gaussian_mpm(mean: Array, var: Array, m2: Array, duration: float) -> Array:
    """Most probable maximum of a Gaussian process over ``duration`` (Rayleigh peaks).

    ``mean + sigma sqrt(2 ln N)`` with ``N = duration / Tz`` zero up-crossings and
    ``Tz = 2 pi sqrt(var / m2)`` (Rice 1944: narrow-band, Rayleigh-distributed peaks).
    [units of the process]
    """
    var = np.maximum(var, 0.0)
    tz = 2.0 * np.pi * np.sqrt(var / np.where(m2 > 0, m2, np.inf))
    n = np.where(tz > 0, duration / np.where(tz > 0, tz, 1.0), 1.0)
    return mean + np.sqrt(var) * np.sqrt(2.0 * np.log(np.maximum(n, 1.0)))


def stats_maxima(stats: dict[str, Any], mbl: Any, duration: float) -> dict[str, Any]:
    """Most probable maxima over ``duration`` [s] from stored moments (arrays broadcast).

    Parameters
    ----------
    stats : mapping
        ``offset_mean``, ``offset_var``, ``offset_m2`` (trailing axis of size 1),
        ``roll_pitch_*`` (trailing axis 2) and ``tension_*`` (trailing axis n_lines), as
        :meth:`posmoor.batch.screen.ScreenResult.maxima` or the ``screen_*`` variables of a
        store (:func:`posmoor.batch.screen.screen_record`) hold them. [m, rad, N; squares;
        squares per s^2]
    mbl : array
        Minimum breaking load per line (trailing axis). [N]
    duration : float
        Duration the maxima are over. [s]

    Returns
    -------
    dict
        ``offset_max`` [m], ``roll_pitch_max`` [rad], ``tension_max`` per line [N],
        ``line_utilisation_max`` [-] (NaN without quasi-static lines).
    """

    def mx(k: str) -> Array:
        m, v, m2 = (np.asarray(stats[f"{k}_{q}"], float) for q in MOMENTS)
        return gaussian_mpm(m, v, m2, duration)

    tmax = mx("tension")
    mbl = np.asarray(mbl, float)
    util = (
        np.max(tmax / mbl, axis=-1)
        if tmax.shape[-1:] and tmax.shape[-1] > 0
        else np.full(tmax.shape[:-1], np.nan)
    )
    return {
        "offset_max": np.max(mx("offset"), axis=-1),
        "roll_pitch_max": np.max(mx("roll_pitch"), axis=-1),
        "tension_max": tmax,
        "line_utilisation_max": util,
    }
