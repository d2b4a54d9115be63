"""Configuration of setpoint chasing (thesis sec. 3.7): the ``setpoint_chasing`` scenario section.

Part of :mod:`posmoor.guidance.setpoint_chasing` (split along its seams, issue 10 item 6).
"""

from __future__ import annotations

import math
from typing import Literal

import numpy as np
from numpy.typing import NDArray
from pydantic import BaseModel, ConfigDict, Field, model_validator

from posmoor.analysis.extremes import (
    STORM_DURATION,
)

Array = NDArray[np.float64]


#: Horizontal DOFs [x, y, psi] in a 6-vector (conventions.md order).
H = (0, 1, 5)


def _wrap(a: float) -> float:
    return float((a + math.pi) % (2.0 * math.pi) - math.pi)


# --------------------------------------------------------------------------------------------
# Configuration
# --------------------------------------------------------------------------------------------


class SetpointChasingConfig(BaseModel):
    """Setpoint chasing (thesis eq. 3.45-3.50) as a slow guidance block.

    The checks that need the mooring system (a threshold above the intact index) and the sea
    state (a statistics window shorter than ``MIN_PEAKS`` wave periods) are in
    :func:`check_threshold` and :func:`check_window`, called by the block's ``reset``; the
    window check (and sample_time against dt) also by :func:`validate`, before the run.
    """

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False, validate_assignment=True)

    sample_time: float = Field(
        1.0,
        gt=0.0,
        le=60.0,
        description="Sampling step of the tension, position and thrust statistics [s], in "
        "(0, 60]; a multiple of the scenario's dt",
    )
    update_interval: float = Field(
        60.0,
        gt=0.0,
        le=3600.0,
        description="Time between two setpoint updates [s], in (0, 3600]; a multiple of "
        "sample_time (slow against the moored periods of 100-200 s is the intent)",
    )
    window: float = Field(
        1200.0,
        gt=0.0,
        le=86400.0,
        description="Length of the moving statistics window [s], in (0, 86400]; at least "
        "MIN_PEAKS = 20 wave periods (checked against the sea state)",
    )
    threshold: float = Field(
        3.0,
        ge=0.0,
        le=50.0,
        description="Reliability threshold delta_s [-], in [0, 50]; must lie below the intact "
        "index of the spread (checked against the mooring system)",
    )
    target_index: float | None = Field(
        None,
        gt=0.0,
        le=50.0,
        description="Target index delta_c of eq. 3.48 [-], in (0, 50]; null: per update, the "
        "largest index an intact line has with the rig at the operating point",
    )
    weights: list[float] | None = Field(
        None, description="Weight alpha_i >= 0 of each line in eq. 3.48 [-]; null: all 1"
    )
    thrust_weight: float = Field(
        0.0,
        ge=0.0,
        le=1e6,
        description="Weight w_T of the squared mean thrust, scaled by thrust_scale, against "
        "the reliability shortfall [-], in [0, 1e6]; 0: reliability only",
    )
    thrust_scale: float = Field(
        1e6, gt=0.0, le=1e9, description="Thrust F_ref that makes the thrust term one [N]"
    )
    yaw_moment_arm: float = Field(
        50.0,
        gt=0.0,
        le=1000.0,
        description="Arm L_ref turning the yaw moment into a force in the thrust term [m]",
    )
    safety_radius: float = Field(
        20.0,
        gt=0.0,
        le=1000.0,
        description="Radius around the operating point the setpoint stays within [m], in "
        "(0, 1000] (the geometric task of thesis sec. 3.9)",
    )
    max_step: float = Field(
        2.0, gt=0.0, le=100.0, description="Largest setpoint move per update [m], in (0, 100]"
    )
    yaw: bool = Field(False, description="Chase the heading too (the extension after eq. 3.50)")
    max_yaw_offset_deg: float = Field(
        10.0,
        gt=0.0,
        le=90.0,
        description="Largest heading setpoint away from the operating heading [deg], (0, 90]",
    )
    max_yaw_step_deg: float = Field(
        1.0, gt=0.0, le=30.0, description="Largest heading move per update [deg], in (0, 30]"
    )
    operating_point: list[float] = Field(
        [0.0, 0.0],
        min_length=2,
        max_length=2,
        description="Operating point [x, y] (NED, e.g. above the wellhead) [m]",
    )
    operating_heading_deg: float = Field(
        0.0, ge=-360.0, le=360.0, description="Operating heading [deg]"
    )
    mbl_cov: float = Field(
        0.1,
        gt=0.0,
        le=0.5,
        description="Coefficient of variation of the breaking strength [-], in (0, 0.5]",
    )
    route: Literal["weibull", "gust"] = Field(
        "weibull",
        description="Storm extreme from the window: Weibull peaks and Gumbel (eq. 3.42-3.43) "
        "or the gust factor (eq. 3.44)",
    )
    storm_duration: float = Field(
        STORM_DURATION, gt=0.0, le=86400.0, description="Duration the extreme refers to [s]"
    )
    gust_factor: float = Field(
        3.7,
        ge=0.0,
        le=10.0,
        description="Gust factor k of eq. 3.44 used when the window holds fewer than "
        "MIN_CYCLES = 10 tension cycles to count (thesis: k = 3-4) [-], in [0, 10]",
    )
    update_mode: Literal["absolute", "incremental"] = Field(
        "absolute",
        description="absolute: setpoint = mean position + optimal increment (eq. 3.50 with "
        "eta_0 the working point), for a positioning loop with integral action; incremental: "
        "setpoint += optimal increment, which also works off the static offset of a loop "
        "without integral action, but integrates and so wants a slow update_interval",
    )

    follow_tolerance: float | None = Field(
        5.0,
        gt=0.0,
        le=1000.0,
        description="absolute mode: largest mean offset |mean position - setpoint| of the rig "
        "over the window for which the loop counts as following its setpoint [m], in "
        "(0, 1000]; beyond it the setpoint is not moved further from the rig (only back "
        "towards it); null: no check",
    )

    @model_validator(mode="after")
    def _check(self) -> SetpointChasingConfig:
        k = self.update_interval / self.sample_time
        if abs(k - round(k)) > 1e-9:
            raise ValueError(
                f"update_interval = {self.update_interval} s must be a whole multiple of "
                f"sample_time = {self.sample_time} s"
            )
        if self.window < self.update_interval:
            raise ValueError(
                f"window = {self.window} s is shorter than update_interval = "
                f"{self.update_interval} s; allowed: window >= update_interval"
            )
        if self.weights is not None and any(w < 0.0 for w in self.weights):
            raise ValueError(f"weights = {self.weights}: every alpha_i must be >= 0")
        if self.target_index is not None and self.target_index <= self.threshold:
            raise ValueError(
                f"target_index = {self.target_index} must exceed threshold = {self.threshold}"
            )
        return self
