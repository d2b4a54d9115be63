"""Deprecated alias of :mod:`posmoor.control.stability` (issue 10: the closed-loop stability
model is control design) and :func:`posmoor.simulation.stability.analyse_scenario`.

Importing it warns; it will be removed in the release after next. Import from
``posmoor.control.stability`` (the linear model) and ``posmoor.simulation.stability``
(the report of a scenario) instead.
"""

from __future__ import annotations

import warnings

from posmoor.analysis.linear import LinearSystem  # noqa: F401
from posmoor.control.stability import (  # noqa: F401  (names of the old module)
    EQUIV_QUAD,
    ClosedLoop,
    Mode,
    StabilityModel,
    closed_loop,
    critical_scale,
    damping_sensitivity,
    definiteness,
    equivalent_quadratic_damping,
    name_modes,
    plot_root_locus,
    root_locus,
    rpd_verdict,
    settling_time,
    tracking_step_response,
)
from posmoor.simulation.stability import analyse_scenario  # noqa: F401

warnings.warn(
    "posmoor.analysis.stability is deprecated: import the linear closed-loop model from "
    "posmoor.control.stability and analyse_scenario from posmoor.simulation.stability",
    DeprecationWarning,
    stacklevel=2,
)
