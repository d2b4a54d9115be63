"""Pure statistics of records (NumPy and SciPy only), at the bottom of posmoor's layers.

:mod:`posmoor.stats.extremes` (peaks, Weibull and Gumbel fits, most probable maxima, gust
factors, moving-window statistics) and :mod:`posmoor.stats.short_term` (zero-upcrossing
period, Rayleigh most probable maximum) import nothing else of posmoor, so that the physics
packages (e.g. the line reliability index in :mod:`posmoor.mooring.reliability`), the
guidance blocks and the analysis of results all share one implementation. The historical
names ``posmoor.analysis.extremes`` and ``posmoor.analysis.statistics`` re-export them.
"""
