"""Deprecated location: Froude scaling moved to :mod:`posmoor.vessel.scaling` (issue 10).

Kept for one release so that ``from posmoor.scaling import scale_scenario`` still works.
"""

import warnings

from posmoor.vessel.scaling import *  # noqa: F403
from posmoor.vessel.scaling import __all__  # noqa: F401

warnings.warn(
    "posmoor.scaling moved to posmoor.vessel.scaling; the old name goes in the next release",
    DeprecationWarning,
    stacklevel=2,
)
