"""Deprecated location: Froude scaling moved to :mod:`posmoor.vessel.scaling` (issue 10).

Kept for one release so that ``from posmoor.scaling import scale_scenario`` still works
(``scale_scenario`` itself is :mod:`posmoor.simulation.scaling`'s).
"""

import warnings

import posmoor.simulation.scaling as _scenario_scaling
from posmoor.vessel.scaling import *  # noqa: F403
from posmoor.vessel.scaling import __all__  # noqa: F401

# The star import brought vessel.scaling's deprecated forwarder; give the real function.
scale_scenario = _scenario_scaling.scale_scenario

warnings.warn(
    "posmoor.scaling moved to posmoor.vessel.scaling (scale_scenario to "
    "posmoor.simulation.scaling); the old name goes in the next release",
    DeprecationWarning,
    stacklevel=2,
)
