"""Deprecated location of the line reliability index, now :mod:`posmoor.mooring.reliability`.

The reliability index is a property of the mooring lines (issue 10). Importing this module
warns; it will be removed in the release after next.
"""

import warnings

from posmoor.mooring.reliability import (  # noqa: F401  (names of the old module)
    line_reliability_indices,
    reliability_index,
    reliability_index_gumbel,
    reliability_index_gust,
)

warnings.warn(
    "posmoor.guidance.reliability moved to posmoor.mooring.reliability; the old name goes in "
    "the release after next",
    DeprecationWarning,
    stacklevel=2,
)
