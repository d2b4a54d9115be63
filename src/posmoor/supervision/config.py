"""Configuration of the supervisory layer (pydantic): sea-state estimation, fault detectors,
reference voting and the supervisor's switching rules.

Every field has a unit and a range; a mistake is refused with the field, the value and what is
allowed. Thresholds are in SI units (the signal catalogue :data:`SIGNALS` gives each unit);
only keys ending in ``_deg`` are in degrees (conventions.md).
"""

from __future__ import annotations

import difflib
from typing import Literal

from pydantic import BaseModel, ConfigDict, Field, model_validator

_CFG = ConfigDict(extra="forbid", allow_inf_nan=False, validate_assignment=True)

#: Control modes in increasing order of thruster use (the supervisor escalates upwards).
MODES: tuple[str, ...] = ("passive", "damping", "positioning", "reliability", "dp-assist")
ModeName = Literal["passive", "damping", "positioning", "reliability", "dp-assist"]

#: Signals a switching rule may watch: name -> (unit, meaning). Produced by the estimators and
#: detectors of this package or by the plant's measurements (wired next to the supervisor).
SIGNALS: dict[str, tuple[str, str]] = {
    "hs": ("m", "estimated significant wave height"),
    "tp": ("s", "estimated spectral peak period"),
    "wave_direction": ("rad", "estimated mean wave direction (going-to, from North)"),
    "wind_speed": ("m/s", "measured mean wind speed"),
    "current_speed": ("m/s", "current speed"),
    "offset": ("m", "horizontal distance of the estimated position from the setpoint"),
    "tension_max": ("N", "largest measured or estimated line tension"),
    "tension_margin_min": ("-", "smallest (MBL - T)/MBL over the lines"),
    "reliability_index_min": ("-", "smallest line reliability index"),
    "mean_env_load": ("N", "horizontal magnitude of the observer's bias (mean environment)"),
    "lines_broken": ("-", "number of lines detected broken"),
    "thrusters_failed": ("-", "number of thrusters detected failed"),
    "references_valid": ("-", "number of position references accepted by the voter"),
}


class _Model(BaseModel):
    model_config = _CFG


def _did_you_mean(name: str, known) -> str:
    close = difflib.get_close_matches(name, list(known), n=1)
    return f"; did you mean '{close[0]}'?" if close else ""


# -- supervisor -------------------------------------------------------------------------------


class SwitchRule(_Model):
    """One switching rule: while ``signal <comparison> threshold`` holds, ask for ``mode``.

    The rule engages when the comparison becomes true and releases only when the signal has
    come back past the threshold by ``hysteresis`` (for ``>``: released at
    ``signal <= threshold - hysteresis``; for ``<``: at ``signal >= threshold + hysteresis``).
    With ``release_time`` > 0 that release condition must hold at every evaluation for
    ``release_time`` seconds in a row (an off-delay, as in alarm management, ISA-18.2); a
    value back inside the band restarts the wait.
    """

    signal: str = Field(description="Signal name, one of posmoor.supervision.config.SIGNALS")
    comparison: Literal[">", ">=", "<", "<="] = Field(description="How signal meets threshold")
    threshold: float = Field(ge=-1e12, le=1e12, description="Threshold [unit of the signal]")
    hysteresis: float = Field(
        0.0, ge=0.0, le=1e12, description="Release band [unit of the signal], >= 0"
    )
    mode: ModeName = Field(description=f"Mode asked for while engaged, one of {MODES}")
    immediate: bool = Field(
        False,
        description="Escalate at once, before the dwell time has passed (only to a mode higher "
        "than the present one; see the average-dwell-time argument in the supervisor)",
    )
    release_time: float = Field(
        0.0,
        ge=0.0,
        le=86400.0,
        description="Off-delay [s], in [0, 86400]: once engaged, the rule lets go only after "
        "its release condition (the signal back past the threshold by the hysteresis) has "
        "held at every evaluation for this long; 0: at the first such value. For a signal "
        "with fast peaks (the measured tension margin) it releases once the peaks have passed, "
        "not in the trough between two",
    )

    @property
    def upward(self) -> bool:
        return self.comparison in (">", ">=")


class DpAssistGains(_Model):
    """Own gains of the *dp-assist* mode (:mod:`posmoor.control.hybrid`): a PID designed like
    the positioning one (thesis eq. 3.17-3.19, physical form) but shorter periods and a
    stronger integral, so the thrusters take over the mean load from lines that can no longer
    hold it and bring the rig back to the setpoint, where the lines sit at their pretension."""

    periods: list[float] = Field(
        [70.0, 70.0, 60.0],
        min_length=3,
        max_length=3,
        description="Closed-loop natural periods, surge, sway, yaw [s], each in (1, 5000] and "
        "shorter than the moored period",
    )
    damping_ratio: float = Field(
        0.8, gt=0.0, le=3.0, description="Closed-loop damping ratio [-], in (0, 3]"
    )
    integral_factor: float = Field(
        0.3,
        ge=0.0,
        le=1.0,
        description="K_i = factor K_p w_n [-], in [0, 1]; 0.3 (positioning: 0.1) takes over "
        "the mean load within about one period",
    )

    @model_validator(mode="after")
    def _check(self) -> DpAssistGains:
        for name, t in zip(("surge", "sway", "yaw"), self.periods, strict=True):
            if not 1.0 < t <= 5000.0:
                raise ValueError(
                    f"supervisor.dp_assist.periods: the {name} period {t} s is outside (1, 5000] s"
                )
        return self


class SupervisorConfig(_Model):
    """The supervisor: its rules, default mode and minimum dwell time."""

    initial_mode: ModeName = Field("passive", description="Mode at t = 0")
    default_mode: ModeName = Field("passive", description="Mode asked for when no rule is engaged")
    dwell_time: float = Field(
        120.0,
        gt=0.0,
        le=86400.0,
        description="Minimum time between two switches [s], in (0, 86400]; at least the "
        "controller sample time",
    )
    rules: list[SwitchRule] = Field(default_factory=list, description="Switching rules")
    sample_time: float = Field(
        1.0,
        gt=0.0,
        le=60.0,
        description="How often the supervisor evaluates its rules [s] (as a block in a "
        "scenario); a whole multiple of dt",
    )
    transfer_rate: list[float] = Field(
        [2.0e5, 2.0e5, 2.0e7],
        min_length=3,
        max_length=3,
        description="Bumpless transfer: bound on the rate of change of the commanded "
        "[X, Y, N] after a switch [N/s, N/s, N m/s], each > 0",
    )
    damping_gain: float = Field(
        1.0,
        gt=0.0,
        le=2.0,
        description="Share of the positioning PID's derivative gain K_d the damping mode "
        "applies to the slow velocity [-], in (0, 2]",
    )
    dp_assist: DpAssistGains = Field(
        default_factory=DpAssistGains,
        description="Gains of the dp-assist mode's PID (periods [s], damping ratio, integral "
        "factor)",
    )
    power_limit: float | None = Field(
        None,
        gt=0.0,
        le=1.0,
        description="Power-management limit of the hybrid controller as a share of the "
        "installed thruster power [-], in (0, 1]: the [X, Y, N] demand is scaled down so that "
        "its steady thruster power stays below it (posmoor.control.hybrid); null: no limit",
    )
    positioning_reference: Literal["scenario", "mean-position"] = Field(
        "scenario",
        description="Where positioning entered from passive or damping holds the rig: "
        "'scenario' (the scenario's reference, eta_d) or 'mean-position' (a reference that "
        "starts at the position estimate and moves to the rig's mean position, where the lines "
        "hold the mean load)",
    )
    thrust_bias: float = Field(
        0.0,
        ge=0.0,
        le=1e8,
        description="Thrust bias [N], >= 0: a constant horizontal thrust from the rig's mean "
        "position towards the setpoint added to the damping demand (and to positioning from "
        "the mean position), so that a small demand does not reverse and the azimuths stay "
        "aligned; 0: none",
    )
    mean_position_time_constant: float = Field(
        600.0,
        gt=0.0,
        le=86400.0,
        description="Time constant of the low-pass filter giving the rig's mean position for "
        "positioning_reference 'mean-position' [s], in (0, 86400]",
    )

    @model_validator(mode="after")
    def _check(self) -> SupervisorConfig:
        problems = []
        for i, r in enumerate(self.rules):
            if r.signal not in SIGNALS:
                problems.append(
                    f"supervisor.rules[{i}].signal = '{r.signal}' is not a known signal"
                    f"{_did_you_mean(r.signal, SIGNALS)} (known: {', '.join(SIGNALS)})"
                )
        for i, a in enumerate(self.rules):
            for j in range(i + 1, len(self.rules)):
                b = self.rules[j]
                if a.signal != b.signal or a.mode == b.mode:
                    continue
                if a.hysteresis > 0.0 or b.hysteresis > 0.0:
                    continue
                if a.upward == b.upward:
                    if a.threshold == b.threshold:
                        problems.append(
                            f"supervisor.rules[{i}] and rules[{j}] watch '{a.signal}' "
                            f"{a.comparison} {a.threshold} for different modes ('{a.mode}', "
                            f"'{b.mode}') "
                            "without hysteresis: give one a hysteresis > 0 or another threshold"
                        )
                    continue
                up, down = (a, b) if a.upward else (b, a)
                if up.threshold <= down.threshold:
                    problems.append(
                        f"supervisor.rules[{i}] and rules[{j}]: thresholds overlap without "
                        "hysteresis "
                        f"('{a.signal}' {a.comparison} {a.threshold} -> '{a.mode}' and "
                        f"{b.comparison} {b.threshold} -> '{b.mode}' are both true or meet at "
                        "one value): give hysteresis > 0 or separate the thresholds"
                    )
        if any(not x > 0.0 for x in self.transfer_rate):
            problems.append(
                f"supervisor.transfer_rate = {self.transfer_rate}: each entry must be > 0"
            )
        if problems:
            raise ValueError("; ".join(problems))
        return self

    def check_sample_time(self, controller_sample_time: float, field: str = "supervisor") -> None:
        """Refuse a dwell time shorter than the controller's sample time.

        Raises
        ------
        ValueError
            Naming ``<field>.dwell_time``, its value and the sample time.
        """
        if self.dwell_time < controller_sample_time:
            raise ValueError(
                f"{field}.dwell_time = {self.dwell_time} s is shorter than the controller "
                f"sample time {controller_sample_time} s: it must be >= the sample time (a "
                "mode must hold for at least one control update)"
            )


# -- detectors --------------------------------------------------------------------------------


class CusumDesign(_Model):
    """A CUSUM's design: the change to detect and the accepted false-alarm rate."""

    shift: float = Field(
        2.0, gt=0.0, le=100.0, description="Change to detect, in fault-free sigmas [-]"
    )
    mean_time_between_false_alarms: float = Field(
        3.15e8,
        gt=0.0,
        le=1e12,
        description="Target fault-free mean time to a false alarm [s] (default 10 years)",
    )


class TensionLineBreakConfig(_Model):
    """Broken line from load cells: the fairlead tension collapses."""

    collapse_ratio: float = Field(
        0.3,
        gt=0.0,
        lt=1.0,
        description="Alarm when measured tension < ratio x expected tension [-], in (0, 1)",
    )
    confirm_time: float = Field(
        0.5, ge=0.0, le=60.0, description="The collapse must persist this long [s], in [0, 60]"
    )
    reference_time_constant: float = Field(
        600.0,
        gt=0.0,
        le=1e5,
        description="Time constant of the slow mean used as expected tension when no mooring "
        "model prediction is given [s]",
    )


class ResidualLineBreakConfig(_Model):
    """Broken line without load cells: CUSUM on the observer bias against the mooring model."""

    sample_time: float = Field(
        2.0,
        gt=0.0,
        le=600.0,
        description="Interval of the residual samples [s]; choose it at least the residual's "
        "decorrelation time (the design assumes white samples)",
    )
    noise_std: list[float] = Field(
        [2.0e5, 2.0e5, 2.0e7],
        min_length=3,
        max_length=3,
        description="Fault-free std of the bias residual [X, Y, N] [N, N, N m], each > 0",
    )
    noise_correlation: list[float] | None = Field(
        None,
        min_length=3,
        max_length=3,
        description="Correlation coefficients [XY, XN, YN] of the residual's noise [-], each "
        "in (-1, 1), the matrix positive definite: the CUSUM then whitens the residual with "
        "the full covariance (the sway force and the yaw moment of the environment are "
        "strongly correlated); null: uncorrelated (diagonal)",
    )
    baseline_time_constant: float = Field(
        900.0,
        gt=0.0,
        le=1e6,
        description="Time constant of the slow baseline the residual is taken against [s]",
    )
    mean_time_between_false_alarms: float = Field(
        3.15e8, gt=0.0, le=1e12, description="Target for all lines together [s]"
    )
    isolation_margin: float = Field(
        4.6,
        gt=0.0,
        le=100.0,
        description="After detection, the best line must lead the next by this generalised "
        "log-likelihood ratio [-] (4.6 = odds of 100 to 1)",
    )
    isolation_time: float = Field(
        60.0, ge=0.0, le=3600.0, description="Longest wait for that margin [s]"
    )
    warmup: float = Field(
        120.0,
        ge=0.0,
        le=1e5,
        description="Initial averaging of the baseline before detection starts [s]",
    )

    @model_validator(mode="after")
    def _check(self) -> ResidualLineBreakConfig:
        if any(not s > 0.0 for s in self.noise_std):
            raise ValueError(f"noise_std = {self.noise_std}: each entry must be > 0")
        r = self.noise_correlation
        if r is not None:
            C = [[1.0, r[0], r[1]], [r[0], 1.0, r[2]], [r[1], r[2], 1.0]]
            det = (
                C[0][0] * (C[1][1] * C[2][2] - C[1][2] ** 2)
                - C[0][1] * (C[0][1] * C[2][2] - C[1][2] * C[0][2])
                + C[0][2] * (C[0][1] * C[1][2] - C[1][1] * C[0][2])
            )
            if any(not -1.0 < x < 1.0 for x in r) or det <= 1e-9:
                raise ValueError(
                    f"noise_correlation = {r}: each entry must lie in (-1, 1) and the "
                    f"correlation matrix must be positive definite (its determinant is {det:.3g})"
                )
        return self

    def weight_matrix(self) -> list[list[float]]:
        """Inverse noise covariance Sigma^-1 [1/N^2, ...]: diag(1/noise_std^2) without
        ``noise_correlation``."""
        import numpy as np

        s = np.asarray(self.noise_std, dtype=float)
        if self.noise_correlation is None:
            return np.diag(1.0 / s**2).tolist()
        r = self.noise_correlation
        C = np.array([[1.0, r[0], r[1]], [r[0], 1.0, r[2]], [r[1], r[2], 1.0]])
        return np.linalg.inv(C * np.outer(s, s)).tolist()


class ModelResidualLineBreakConfig(ResidualLineBreakConfig):
    """Broken line without load cells, wired as a block (``detection.line_break_residual``).

    The residual is the observer's bias minus the mooring model at ``eta_hat`` (the
    environmental load the bias should hold), averaged over each ``sample_time`` and fed to
    the multi-hypothesis CUSUM of :class:`ResidualLineBreakConfig`. The defaults are the
    calibration of docs/supervision.md (posmoor's passive observer, north-sea spread,
    Hs 9.5 m harsh weather): block means over 20 s are close to uncorrelated, and their std is
    ``noise_std``.
    """

    sample_time: float = Field(
        20.0,
        gt=0.0,
        le=600.0,
        description="Averaging window and CUSUM sample interval of the residual [s]; at "
        "least three integral time scales of the averaged fault-free residual",
    )
    noise_std: list[float] = Field(
        [1.2e6, 2.0e5, 2.5e6],
        min_length=3,
        max_length=3,
        description="Fault-free long-run std of the residual averaged over sample_time, "
        "taken against the baseline [X, Y, N] [N, N, N m], each > 0: sigma sqrt((1 + rho) / "
        "(1 - rho)) with rho the lag-one correlation of the averaged samples",
    )
    mean_time_between_false_alarms: float = Field(
        3.6e6,
        gt=0.0,
        le=1e12,
        description="Design mean time between false alarms, all lines together [s] "
        "(default 1000 h)",
    )
    warmup: float = Field(
        600.0,
        ge=0.0,
        le=1e5,
        description="Averaging of the baseline after start_time, before detection starts [s]",
    )
    start_time: float = Field(
        600.0,
        ge=0.0,
        le=1e6,
        description="Simulated time before which the residual is ignored [s]: the observer's "
        "start-up transient (its bias converges with its slowest corner, a few hundred "
        "seconds at full scale)",
    )
    update_interval: float = Field(
        1.0,
        gt=0.0,
        le=60.0,
        description="Interval at which the residual is evaluated and summed into the "
        "sample_time mean [s]; a whole multiple of dt, at most sample_time",
    )

    baseline_time_constant: float = Field(
        600.0,
        gt=0.0,
        le=1e6,
        description="Time constant of the slow baseline the residual is taken against [s]",
    )
    model_lag: list[float] | None = Field(
        None,
        min_length=3,
        max_length=3,
        description="Time constants [X, Y, N] [s], each >= 0 and at most 120 s, of the "
        "lag applied to the mooring model's load before it is taken from the observer's "
        "bias (model_lag_order first-order stages each): the bias follows a change of the "
        "lines' load with the observer's lag, so an unlagged model leaves that lag times the "
        "rate of change in the residual at fast, large excursions (leeward, "
        "docs/supervision.md); null: no lag",
    )
    model_lag_order: int = Field(
        2, ge=1, le=6, description="Number of first-order stages of model_lag [-], 1 to 6"
    )
    wave_drift: Literal["radar"] | None = Field(
        None,
        description="radar: the slow-drift wave load estimated from the wave radar "
        "(sensors.wave_radar; the drift coefficients times the spectrum of its last "
        "wave_drift_window, at the radar's mean direction, detection.sea_state_radar) is "
        "added to the mooring model before the lag and taken out of the residual (windward "
        "lines, docs/supervision.md); null: not modelled",
    )
    wave_drift_window: float = Field(
        40.0,
        ge=10.0,
        le=600.0,
        description="Window of the radar elevations whose spectrum gives the slow-drift "
        "load [s], in [10, 600]",
    )

    @model_validator(mode="after")
    def _check_interval(self) -> ModelResidualLineBreakConfig:
        lag = self.model_lag
        if lag is not None and any(not 0.0 <= x <= 120.0 for x in lag):
            raise ValueError(
                f"model_lag = {lag} s: each time constant [X, Y, N] must lie in [0, 120] s "
                "(the observer's bias lag is tens of seconds); null for no lag"
            )
        if self.update_interval > self.sample_time:
            raise ValueError(
                f"update_interval = {self.update_interval} s is longer than sample_time = "
                f"{self.sample_time} s: the mean over a sample needs at least one evaluation"
            )
        return self


class ThrusterMonitorConfig(_Model):
    """Failed thruster: measured shaft speed, azimuth (and thrust) against the command."""

    shaft_time_constant: float = Field(
        2.0, gt=0.0, le=60.0, description="Expected shaft speed lag behind the command [s]"
    )
    speed_tolerance: float = Field(
        0.15,
        gt=0.0,
        le=1.0,
        description="Alarm on |n - n_expected| > tolerance x n_max [-], in (0, 1]",
    )
    azimuth_rate_deg: float = Field(
        10.0, gt=0.0, le=360.0, description="Azimuth slew rate limit [deg/s]"
    )
    azimuth_tolerance_deg: float = Field(
        15.0, gt=0.0, le=180.0, description="Alarm on azimuth error above this [deg]"
    )
    thrust_tolerance: float = Field(
        0.2,
        gt=0.0,
        le=1.0,
        description="Alarm on |T - T_expected| > tolerance x T_max [-] (when thrust is measured)",
    )
    confirm_time: float = Field(
        1.0, ge=0.0, le=60.0, description="An error must persist this long [s]"
    )


class ReferenceSpec(_Model):
    """One position reference system."""

    name: str = Field(min_length=1, max_length=40, description="Label used in events")
    kind: Literal["dgnss", "hydroacoustic", "laser", "taut-wire", "other"] = Field("dgnss")
    noise_std: float = Field(gt=0.0, le=100.0, description="Horizontal noise std [m], > 0")


class TwoReferenceConfig(_Model):
    """Two-reference drift isolation (posmoor.supervision.voting.RampGLR and
    :func:`~posmoor.supervision.voting.isolate_ramp`): a GLR for a ramp in the difference of
    the two references detects a drift-off; the rig's inertia (its true motion has no velocity
    step) tells which reference carries it."""

    window: float = Field(
        60.0, gt=5.0, le=600.0, description="Onsets searched: the last window seconds [s]"
    )
    noise_std: float | None = Field(
        None,
        gt=0.0,
        le=100.0,
        description="Std of the white part of the difference of the two fixes, per axis [m]; "
        "null: from the two sensors' white noise (sqrt(s1^2 + s2^2))",
    )
    baseline_time_constant: float = Field(
        300.0,
        gt=1.0,
        le=86400.0,
        description="Exponential mean of the difference before the window (the two "
        "references' slow errors) [s]",
    )
    mean_time_between_false_alarms: float = Field(
        3.15e8, gt=0.0, le=1e12, description="Design mean time between false alarms [s]"
    )
    lead: float = Field(
        40.0, gt=5.0, le=300.0, description="History before the onset the isolation fits [s]"
    )
    isolation_margin: float = Field(
        9.0,
        gt=0.0,
        le=1e6,
        description="Twice the log-likelihood ratio the isolation needs [-] (9: odds of "
        "90 to 1); below it: an alarm, both kept, tried again at the next alarm sample",
    )
    isolation_time: float = Field(
        40.0,
        gt=1.0,
        le=600.0,
        description="Isolation is tried only this long after the onset [s]: later the "
        "controller's reaction to the drifting fix moves the rig itself (a kink in the true "
        "motion); past it the alarm stands, both kept",
    )
    calibration_span: float = Field(
        20.0,
        gt=1.0,
        le=300.0,
        description="Fault-free windows (lead + span) learn the true motion's kink spread "
        "per axis, one every span seconds [s]; about the detection delay",
    )
    calibration_time_constant: float = Field(
        1800.0, gt=10.0, le=86400.0, description="Memory of that learning [s]"
    )
    calibration_windows: int = Field(
        5, ge=1, le=1000, description="Fault-free windows needed before isolating [-]"
    )


class VotingConfig(_Model):
    """Position reference voting: weighting, median voting, drift/jump/freeze, exclusion."""

    references: list[ReferenceSpec] = Field(description="The references, at least two")
    method: Literal["weighted", "median"] = Field(
        "weighted",
        description="weighted: inverse-variance mean of the accepted references, checked "
        "against the observer's prediction; median: the median of three or more is the arbiter",
    )
    prediction_std: float = Field(
        0.3,
        gt=0.0,
        le=100.0,
        description="Std of the observer's predicted position used as arbiter [m]",
    )
    jump_limit: float = Field(
        3.0,
        gt=0.0,
        le=1e4,
        description="Largest true motion between two fixes [m]; a step beyond it plus six "
        "noise sigmas is a jump",
    )
    freeze_time: float = Field(
        5.0, gt=0.0, le=3600.0, description="Unchanged value this long is a freeze [s]"
    )
    drift: CusumDesign = Field(
        default_factory=lambda: CusumDesign(shift=2.0),
        description="CUSUM on each reference's innovation (in its sigma); a 2-sigma design "
        "catches a DGNSS drift-off of 5 cm/s before 1 m",
    )
    sample_time: float = Field(1.0, gt=0.0, le=60.0, description="Voter update interval [s]")
    readmit_time: float = Field(
        60.0,
        gt=0.0,
        le=86400.0,
        description="An excluded reference consistent this long comes back [s]",
    )
    late_only_gain: float = Field(
        0.5,
        gt=0.0,
        le=1.0,
        description="While only late references (latency, time-stamped fixes) are in use, "
        "the fix fed to the observer is p + gain (y - p(t_valid)) [-], in (0, 1]: below 1 "
        "the observer's injection loop, closed a latency late, stays stable (1: the passive "
        "observer on a 1 s late HPR alone diverged; 0.5 holds)",
    )
    two_reference: TwoReferenceConfig | None = Field(
        None,
        description="With exactly two references: detect a drift-off by a ramp GLR on their "
        "difference and isolate it by the rig's inertia; null: a disagreement alarm only",
    )

    @model_validator(mode="after")
    def _check(self) -> VotingConfig:
        n = len(self.references)
        if n < 2:
            raise ValueError(
                f"references: {n} given; voting needs at least two position references (a "
                "single reference cannot be voted on)"
            )
        if self.method == "median" and n < 3:
            raise ValueError(
                f"method = 'median' needs at least three references (references: {n} given); "
                "use method = 'weighted' with the observer's prediction as arbiter"
            )
        names = [r.name for r in self.references]
        if len(set(names)) != n:
            raise ValueError(f"references: names must differ, got {names}")
        if self.two_reference is not None and n != 2:
            raise ValueError(
                f"two_reference is for exactly two references (references: {n} given); "
                "allowed with three or more: null (the median arbitrates)"
            )
        return self


class GyroMonitorConfig(_Model):
    """Gyro faults: range, freeze, jump and bias drift against a second rate source."""

    noise_std: list[float] = Field(
        min_length=1, max_length=3, description="Noise std of each gyro [rad/s], each > 0"
    )
    max_rate: float = Field(0.2, gt=0.0, le=10.0, description="Physical rate limit [rad/s]")
    reference_std: float = Field(
        0.002,
        gt=0.0,
        le=1.0,
        description="Std of the arbiter rate (differentiated heading) [rad/s]",
    )
    freeze_time: float = Field(5.0, gt=0.0, le=3600.0, description="[s]")
    jump_limit: float = Field(0.05, gt=0.0, le=10.0, description="Step between samples [rad/s]")
    drift: CusumDesign = Field(default_factory=lambda: CusumDesign(shift=1.0))
    sample_time: float = Field(1.0, gt=0.0, le=60.0, description="[s]")
    readmit_time: float = Field(60.0, gt=0.0, le=86400.0, description="[s]")

    @model_validator(mode="after")
    def _check(self) -> GyroMonitorConfig:
        if any(not s > 0.0 for s in self.noise_std):
            raise ValueError(f"noise_std = {self.noise_std}: each entry must be > 0")
        return self


class RateGyroVotingConfig(_Model):
    """Voting among redundant rate-gyro units (``sensors.gyro.count`` >= 3): median of the
    accepted units per rate, jump, freeze, range, dropout and CUSUM drift tests on each unit
    against the median of the others, exclusion and readmission; every consumer of
    ``y_gyro`` (roll-pitch damping, gyro-aided observer rates, rate-aided heading) reads the
    voted rates (:class:`posmoor.supervision.rate_gyros.RateGyroVoterBlock`)."""

    noise_std: float = Field(
        1.5e-4,
        gt=0.0,
        le=0.1,
        description="Std of each unit in the vote [rad/s], at least the gyros' white noise "
        "(sensors.gyro.noise_std): white noise plus room for the slow bias, so that two healthy "
        "units' bias difference stays well below the CUSUM's reference value",
    )
    max_rate: float = Field(
        0.2, gt=0.0, le=10.0, description="Physical range of p, q, r [rad/s]; beyond it: excluded"
    )
    jump_limit: float = Field(
        0.005,
        gt=0.0,
        le=10.0,
        description="Largest true change of a rate between two samples [rad/s]; a step beyond "
        "it plus six noise sigmas of a difference is a jump",
    )
    freeze_time: float = Field(
        1.0, gt=0.0, le=3600.0, description="Unchanged rates this long are a freeze [s]"
    )
    drift: CusumDesign = Field(
        default_factory=lambda: CusumDesign(shift=2.0),
        description="CUSUM on each unit's p, q, r against the median of the others (in the "
        "pair's sigma); the false-alarm rate is shared among the units and rates",
    )
    readmit_time: float = Field(
        600.0,
        gt=0.0,
        le=86400.0,
        description="An excluded unit live and within 3 sigma of the others this long returns [s]",
    )
    recovery: bool = Field(
        True,
        description="Consumers read the voted rates (true) or unit 1's, faults and all, with "
        "the detection still logged (false: the no-recovery baseline of a study)",
    )


class RateAidConfig(_Model):
    """The rate-aided heading: a pseudo-reference for the heading vote, the heading carried
    forward by the rate gyros' Euler rate and pulled to the voted heading with a long time
    constant (a complementary filter), ``a_dot = psi_dot_gyro + (psi_voted - a) / T``."""

    time_constant: float = Field(
        600.0,
        gt=10.0,
        le=86400.0,
        description="T [s]: the pull to the voted heading; a drift of one compass reaches "
        "the aided heading only through it (a share t / T of it after t seconds)",
    )
    noise_std: float = Field(
        0.005,
        gt=0.0,
        le=1.0,
        description="Std of the aided heading's error [rad] for the vote: the rate gyro's "
        "white noise integrated over T (sigma_r sqrt(h T / 2)) plus a bias times T; it sets "
        "the pseudo-reference's weight in the median and its own CUSUM",
    )


class HeadingVotingConfig(_Model):
    """Voting among redundant gyrocompasses (``sensors.gyrocompasses``): median /
    2-out-of-3, jump, freeze, range and CUSUM drift tests, exclusion and readmission; the
    observer reads the voted heading."""

    noise_std: float = Field(
        0.0025,
        gt=0.0,
        le=1.0,
        description="Std of each compass in the vote [rad]: white noise plus room for the "
        "slow errors, so that two healthy units' slow disagreement stays below the CUSUM's "
        "reference value (shift / 2 sigma of the pair)",
    )
    jump_limit: float = Field(
        0.01,
        gt=0.0,
        le=3.2,
        description="Largest true heading change between two samples [rad]; a step beyond "
        "it plus six noise sigmas of a difference is a jump",
    )
    freeze_time: float = Field(
        5.0, gt=0.0, le=3600.0, description="Unchanged heading this long is a freeze [s]"
    )
    drift: CusumDesign = Field(
        default_factory=lambda: CusumDesign(shift=2.0),
        description="CUSUM on each unit's innovation against the median of the others (in "
        "its sigma); the false-alarm rate is shared among the units",
    )
    readmit_time: float = Field(
        60.0, gt=0.0, le=86400.0, description="An excluded unit consistent this long returns [s]"
    )
    rate_aided: RateAidConfig | None = Field(
        None,
        description="Add the rate-aided heading (needs sensors.gyro) as a pseudo-reference: "
        "with two compasses it is what isolates a drift (needed then); null: compasses only",
    )


# -- sea state --------------------------------------------------------------------------------


class SeaStateConfig(_Model):
    """Sea-state estimation from wave-frequency motions (and a wave radar)."""

    dofs: list[Literal["surge", "sway", "heave", "roll", "pitch", "yaw"]] = Field(
        ["heave", "roll", "pitch"],
        min_length=2,
        description="Measured motions used (two or more; heave, roll and pitch carry little "
        "slow motion)",
    )
    sample_time: float = Field(1.0, gt=0.0, le=10.0, description="Motion sampling [s]")
    window: float = Field(
        1200.0, ge=120.0, le=10800.0, description="Analysis window [s], in [120, 10800]"
    )
    segment: float = Field(
        200.0, ge=30.0, le=3600.0, description="Welch segment length [s] (<= window / 2)"
    )
    update_interval: float = Field(
        300.0,
        gt=0.0,
        le=3600.0,
        description="Re-estimation interval [s] (the estimate describes the sea window/2 ago "
        "anyway)",
    )
    omega_min: float = Field(0.3, gt=0.0, le=5.0, description="Wave band low end [rad/s]")
    omega_max: float = Field(1.6, gt=0.0, le=10.0, description="Wave band high end [rad/s]")
    tp_min: float = Field(4.0, gt=1.0, le=30.0, description="Smallest Tp searched [s]")
    tp_max: float = Field(20.0, gt=1.0, le=40.0, description="Largest Tp searched [s]")
    gamma: float | None = Field(
        None, ge=1.0, le=7.0, description="JONSWAP gamma; null: DNV default from Hs and Tp"
    )
    spreading_s: float | None = Field(
        None, gt=0.0, le=100.0, description="cos-2s spreading of the model; null long-crested"
    )
    heading_step_deg: float = Field(5.0, gt=0.0, le=45.0, description="Direction grid [deg]")

    @model_validator(mode="after")
    def _check(self) -> SeaStateConfig:
        if self.omega_max <= self.omega_min:
            raise ValueError(
                f"omega_max = {self.omega_max} rad/s must exceed omega_min = {self.omega_min}"
            )
        if self.tp_max <= self.tp_min:
            raise ValueError(f"tp_max = {self.tp_max} s must exceed tp_min = {self.tp_min} s")
        if self.segment > 0.5 * self.window:
            raise ValueError(
                f"segment = {self.segment} s is longer than window / 2 = {0.5 * self.window} s"
            )
        if len(set(self.dofs)) != len(self.dofs):
            raise ValueError(f"dofs = {self.dofs}: each DOF once")
        return self


class SeaStateRadarConfig(_Model):
    """Sea state from a wave radar's elevation record (:mod:`posmoor.supervision.seastate_radar`):
    Hs = 4 sqrt(m0) and Tp from a Welch spectrum over a window, the mean direction from the
    cross-spectra of three or more points."""

    window: float = Field(
        1200.0, ge=120.0, le=10800.0, description="Analysis window [s], in [120, 10800]"
    )
    segment: float = Field(
        200.0, ge=30.0, le=3600.0, description="Welch segment length [s] (<= window / 2)"
    )
    update_interval: float = Field(
        300.0, gt=0.0, le=3600.0, description="Re-estimation interval [s]"
    )
    omega_min: float = Field(0.2, gt=0.0, le=5.0, description="Wave band low end [rad/s]")
    omega_max: float = Field(2.0, gt=0.0, le=10.0, description="Wave band high end [rad/s]")
    tp_min: float = Field(3.0, gt=1.0, le=30.0, description="Smallest Tp fitted [s]")
    tp_max: float = Field(25.0, gt=1.0, le=40.0, description="Largest Tp fitted [s]")
    gamma: float | None = Field(
        None, ge=1.0, le=7.0, description="JONSWAP gamma of the Tp fit; null: DNV default"
    )
    max_gap: float = Field(
        10.0,
        ge=0.0,
        le=120.0,
        description="Longest run of missing samples bridged by linear interpolation [s]; a "
        "window with a longer gap, or more than 10 % missing, gives no new estimate",
    )
    replace_motion_estimate: bool = Field(
        True,
        description="With detection.sea_state as well: the radar's Hs, Tp (and direction, "
        "with three points) replace the motion-based ones whenever the radar has an "
        "estimate; false: both are written (hs and hs_radar)",
    )

    @model_validator(mode="after")
    def _check(self) -> SeaStateRadarConfig:
        if self.omega_max <= self.omega_min:
            raise ValueError(
                f"omega_max = {self.omega_max} rad/s must exceed omega_min = {self.omega_min}"
            )
        if self.tp_max <= self.tp_min:
            raise ValueError(f"tp_max = {self.tp_max} s must exceed tp_min = {self.tp_min} s")
        if self.segment > 0.5 * self.window:
            raise ValueError(
                f"segment = {self.segment} s is longer than window / 2 = {0.5 * self.window} s"
            )
        return self


# -- wired into a scenario ----------------------------------------------------------------------


class DetectionConfig(_Model):
    """The scenario's ``detection:`` section: which estimators and detectors run as blocks.

    Each block only runs when its measurement is in the diagram (the wiring refuses a
    detector whose input nobody produces, naming the sensor that would).
    """

    sample_time: float = Field(
        1.0,
        gt=0.0,
        le=60.0,
        description="Sample time of the line-break detector and the supervisor [s]",
    )
    estimator_sample_time: float = Field(
        2.0,
        gt=0.0,
        le=600.0,
        description="Sample time of the slow estimators (offset, mean load, tension margins) [s]",
    )
    line_break_tension: TensionLineBreakConfig | None = Field(
        None,
        description="Broken line from the load cells (needs sensors.tension); null: off",
    )
    line_break_residual: ModelResidualLineBreakConfig | None = Field(
        None,
        description="Broken line without load cells: CUSUM on the observer's bias against "
        "the mooring model at eta_hat (needs an observer and a mooring layout); null: off",
    )
    recovery: bool = Field(
        False,
        description="After a detected line break switch the observer's mooring model, the "
        "PID's stiffness and the residual detector to the spread without that line "
        "(posmoor.supervision.recovery); needs a line-break detector",
    )
    tension_margins: bool = Field(
        True,
        description="Tension margins (MBL - T)/MBL and the largest tension from the load "
        "cells (signals tension_max, tension_margin_min; needs sensors.tension)",
    )
    mean_load_time_constant: float | None = Field(
        600.0,
        gt=0.0,
        le=1e5,
        description="Mean environmental load from the observer bias through a low-pass of "
        "this time constant [s] (signal mean_env_load); null: off",
    )
    sea_state: SeaStateConfig | None = Field(
        None,
        description="Sea-state estimator from the measured motions (signals hs, tp, "
        "wave_direction; needs the position reference); null: off",
    )
    sea_state_radar: SeaStateRadarConfig | None = Field(
        None,
        description="Sea state from the wave radar (needs sensors.wave_radar); null: off",
    )
    offset: bool = Field(
        True,
        description="Horizontal offset of the estimated position from the setpoint "
        "(signal offset; needs an observer)",
    )
    thruster_monitor: ThrusterMonitorConfig | None = Field(
        None,
        description="Failed thruster from commanded against measured shaft speed and azimuth "
        "(needs thrusters.enabled); a thruster found failed is removed from the allocation; "
        "null: off",
    )
    voting: VotingConfig | None = Field(
        None,
        description="Vote among two or more position references (sensors.position and "
        "sensors.hydroacoustic, matched by each reference's kind); the observer reads the "
        "voted fix; null: off",
    )
    heading_voting: HeadingVotingConfig | None = Field(
        None,
        description="Vote among the gyrocompasses (sensors.gyrocompasses) and feed the voted "
        "heading to the observer; null: off",
    )
    gyro_monitor: GyroMonitorConfig | None = Field(
        None,
        description="Yaw-rate gyro faults against the differentiated heading (needs "
        "sensors.gyro); null: off",
    )
    rate_gyro_voting: RateGyroVotingConfig | None = Field(
        None,
        description="Vote among redundant rate-gyro units (sensors.gyro.count >= 3) and feed "
        "the voted p, q, r (y_gyro) to every consumer; null: off",
    )


#: CF flag attributes of the recorded ``mode`` variable (conventions: CF-1.10 flags).
MODE_FLAG_ATTRS: dict = {
    "flag_values": list(range(len(MODES))),
    "flag_meanings": " ".join(m.replace("-", "_") for m in MODES),
}
