"""Supervisory layer of hybrid position mooring: sea-state estimation, fault detection and
isolation, reference voting and the mode supervisor (issue 13).

Pure components: each is a small class with explicit state and a ``step(t, ...)`` on plain
NumPy arrays, configured by the pydantic models of :mod:`posmoor.supervision.config`; the
engine wraps them as blocks.
"""

from posmoor.supervision.config import MODES, SIGNALS, SupervisorConfig
from posmoor.supervision.cusum import Cusum, design_threshold, integral_time_scale, siegmund_arl
from posmoor.supervision.detectors import (
    ResidualLineBreakDetector,
    TensionLineBreakDetector,
    ThrusterMonitor,
)
from posmoor.supervision.estimates import MeanEnvironmentEstimator, tension_margins
from posmoor.supervision.events import Event
from posmoor.supervision.seastate import SeaStateEstimator, motion_rao
from posmoor.supervision.supervisor import (
    MODE_FLAGS,
    BumplessTransfer,
    Supervisor,
    dwell_time_bound,
)
from posmoor.supervision.voting import SignalVoter, gyro_monitor, position_voter

__all__ = [
    "MODES",
    "MODE_FLAGS",
    "SIGNALS",
    "BumplessTransfer",
    "Cusum",
    "Event",
    "MeanEnvironmentEstimator",
    "ResidualLineBreakDetector",
    "SeaStateEstimator",
    "SignalVoter",
    "Supervisor",
    "SupervisorConfig",
    "TensionLineBreakDetector",
    "ThrusterMonitor",
    "design_threshold",
    "dwell_time_bound",
    "gyro_monitor",
    "integral_time_scale",
    "motion_rao",
    "position_voter",
    "siegmund_arl",
    "tension_margins",
]
