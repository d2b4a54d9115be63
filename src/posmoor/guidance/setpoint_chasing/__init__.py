"""Optimal setpoint chasing on a structural reliability criterion (thesis sec. 3.7, eq. 3.45-3.50).

Fang and Blanke (2011) and Fang et al. (2013): move the position (and heading) setpoint so that
the reliability indices of the lines (eq. 3.47, :mod:`posmoor.mooring.reliability`) meet their
target, from the tensions linearised about the present working point; errata 21 re-derived.

The package is split along its seams: :mod:`.config` (the scenario section),
:mod:`.reliability` (the lines' reliability about the working point, eq. 3.47, and the
configuration checks), :mod:`.objective` (eq. 3.46, 3.48-3.49 and the static loop) and
:mod:`.block` (the block in the loop). There are no compiled kernels: the block runs once per
chasing sample (tens of seconds) and its cost is the quasi-static line solves. Every public
name stays importable from ``posmoor.guidance.setpoint_chasing``.
"""

from __future__ import annotations

from posmoor.guidance.setpoint_chasing.block import (
    SetpointChasingBlock,
)
from posmoor.guidance.setpoint_chasing.config import (
    H as H,  # horizontal DOF indices, as before the split
)
from posmoor.guidance.setpoint_chasing.config import SetpointChasingConfig
from posmoor.guidance.setpoint_chasing.objective import (
    ChasingObjective,
    chasing_objective,
    numerical_optimum,
    optimal_increment,
    polar_optimum,
    steady_position,
)
from posmoor.guidance.setpoint_chasing.reliability import (
    LinearisedReliability,
    check_threshold,
    check_window,
    intact_index,
    linearise_reliability,
    quasi_static_indices,
    validate,
)

__all__ = [
    "ChasingObjective",
    "LinearisedReliability",
    "SetpointChasingBlock",
    "SetpointChasingConfig",
    "chasing_objective",
    "check_threshold",
    "check_window",
    "intact_index",
    "linearise_reliability",
    "numerical_optimum",
    "optimal_increment",
    "polar_optimum",
    "quasi_static_indices",
    "steady_position",
    "validate",
]
