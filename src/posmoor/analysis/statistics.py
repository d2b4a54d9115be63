"""Zero-upcrossing period and Rayleigh most probable maximum: the analysis-side name.

The implementation is :mod:`posmoor.stats.short_term`, a leaf module (issue 10: the line
reliability index below the analysis layer needs the same statistics); this module
re-exports it and stays the documented place to import it from when post-processing results.
"""

from posmoor.stats.short_term import most_probable_maximum_rayleigh, zero_upcrossing_period

__all__ = ["most_probable_maximum_rayleigh", "zero_upcrossing_period"]
