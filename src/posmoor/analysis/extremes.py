"""Short-term extremes of line tension (thesis sec. 3.7.1): the analysis-side name.

The implementation is :mod:`posmoor.stats.extremes`, a leaf module (NumPy and SciPy only) so
that the mooring's reliability index and the guidance blocks can use it below the analysis
layer (issue 10). This module re-exports its public names; it stays the documented place to
import them from when post-processing results.
"""

from posmoor.stats.extremes import (
    EULER_GAMMA,
    MIN_CYCLES,
    MIN_PEAKS,
    MIN_SEEDS,
    STORM_DURATION,
    Gumbel,
    GumbelFit,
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

__all__ = [
    "EULER_GAMMA",
    "MIN_CYCLES",
    "MIN_PEAKS",
    "MIN_SEEDS",
    "STORM_DURATION",
    "Gumbel",
    "GumbelFit",
    "MovingWindowExtremes",
    "WeibullFit",
    "extract_peaks",
    "extreme_by_gust_factor",
    "fit_gumbel",
    "fit_weibull",
    "fit_weibull_series",
    "gust_factor",
    "most_probable_maximum",
]
