"""Control configuration of a scenario (pydantic): mode, reference model, PID, RPD, wind FF.

Gains are given in physical form (closed-loop natural period and damping ratio per DOF, an
added roll/pitch damping ratio) and converted with the vessel's matrices by
:func:`posmoor.control.pid.pid_gains_from_periods` and
:func:`posmoor.control.rpd.rpd_gains_from_damping`; raw matrices override them. Sign
convention of the roll-pitch damping gains: ``tau_rpd = +D_rpd [p, q]`` (the thesis writes
``-D_rpd``, eq. 3.21; see :mod:`posmoor.control.rpd`).
"""

from __future__ import annotations

from typing import Literal

from pydantic import BaseModel, ConfigDict, Field, model_validator

_CFG = ConfigDict(extra="forbid", allow_inf_nan=False, validate_assignment=True)

Mode = Literal["passive", "pid", "pid+rpd", "dp", "backstepping"]


class _Model(BaseModel):
    model_config = _CFG


class AxisPeriods(_Model):
    """Closed-loop design of one horizontal DOF in physical form (surge, sway or yaw)."""

    period: float = Field(
        gt=1.0,
        le=5000.0,
        description="Closed-loop undamped natural period T_n = 2 pi / w_n [s], in (1, 5000]; "
        "must be shorter than the moored period (K_p = M w_n^2 - G_mo >= 0)",
    )
    damping_ratio: float = Field(
        0.8, gt=0.0, le=3.0, description="Closed-loop damping ratio zeta [-], in (0, 3]"
    )
    integral_factor: float = Field(
        0.1,
        ge=0.0,
        le=1.0,
        description="K_i = factor K_p w_n [-], in [0, 1]; 0.1 puts the integral zero a decade "
        "below w_n",
    )
    cubic_crossover: float | None = Field(
        None,
        gt=0.0,
        le=1000.0,
        description="Offset at which the cubic term K_p3 e^3 equals K_p e (thesis eq. 3.17, "
        "3.19) [m for surge/sway, rad for yaw], in (0, 1000]; null: no cubic term",
    )


class RawPIDGains(_Model):
    """PID gains as diagonal matrices (override the physical form), thesis eq. 3.17."""

    kp: list[float] = Field(
        min_length=3,
        max_length=3,
        description="diag K_P, surge, sway, yaw [N/m, N/m, N m/rad], each >= 0",
    )
    kd: list[float] = Field(
        min_length=3,
        max_length=3,
        description="diag K_D [N s/m, N s/m, N m s/rad], each >= 0",
    )
    ki: list[float] = Field(
        [0.0, 0.0, 0.0],
        min_length=3,
        max_length=3,
        description="diag K_I [N/(m s), N/(m s), N m/(rad s)], each >= 0",
    )
    kp3: list[float] = Field(
        [0.0, 0.0, 0.0],
        min_length=3,
        max_length=3,
        description="diag K_P3 of the cubic term [N/m^3, N/m^3, N m/rad^3], each >= 0",
    )

    @model_validator(mode="after")
    def _check(self) -> RawPIDGains:
        for name in ("kp", "kd", "ki", "kp3"):
            vals = getattr(self, name)
            for dof, v in zip(("surge", "sway", "yaw"), vals, strict=True):
                if v < 0.0:
                    raise ValueError(
                        f"control.pid.gains.{name} = {vals}: the {dof} entry {v} is negative; "
                        "the PID law (thesis eq. 3.17) needs non-negative gains"
                    )
        return self


class PIDConfig(_Model):
    """Nonlinear horizontal PID (thesis eq. 3.17-3.19, errata 18)."""

    surge: AxisPeriods = Field(
        default_factory=lambda: AxisPeriods(period=100.0, damping_ratio=0.8),
        description="Surge design (period [s], damping ratio [-])",
    )
    sway: AxisPeriods = Field(
        default_factory=lambda: AxisPeriods(period=100.0, damping_ratio=0.8),
        description="Sway design (period [s], damping ratio [-])",
    )
    yaw: AxisPeriods = Field(
        default_factory=lambda: AxisPeriods(period=90.0, damping_ratio=0.8),
        description="Yaw design (period [s], damping ratio [-])",
    )
    gains: RawPIDGains | None = Field(
        None, description="Raw gain matrices; when given they replace the physical form"
    )
    anti_windup: Literal["conditional", "back-calculation", "none"] = Field(
        "conditional",
        description="Integrator protection when the allocation saturates: conditional "
        "integration (an integrator component stops growing while the allocation reports "
        "saturation or a residual), back-calculation from bus['allocation_residual'] (the "
        "integral tracks what the thrusters deliver, with time constant tracking_time; it "
        "can pull the integral below zero while the P term alone saturates), or none",
    )
    tracking_time: float | None = Field(
        None,
        gt=0.0,
        le=10000.0,
        description="Back-calculation tracking time T_t [s], in (0, 10000]; null: 1/w_n of "
        "each axis",
    )


class RPDConfig(_Model):
    """Roll-pitch damping (thesis eq. 3.21-3.22, 3.25, 3.39); used by mode 'pid+rpd'."""

    roll_added_damping: float = Field(
        0.05,
        ge=0.0,
        le=1.0,
        description="Damping ratio the law adds to the roll mode [-], in [0, 1]; sets d_yp",
    )
    pitch_added_damping: float = Field(
        0.05,
        ge=0.0,
        le=1.0,
        description="Damping ratio the law adds to the pitch mode [-], in [0, 1]; sets d_xq",
    )
    d_xq: float | None = Field(
        None,
        ge=-1e13,
        le=1e13,
        description="Raw surge force per pitch rate, tau_x = d_xq q [N s/rad]; null: from "
        "pitch_added_damping. Damps pitch only with sign(d_xq) = -sign(l_z)",
    )
    d_yp: float | None = Field(
        None,
        ge=-1e13,
        le=1e13,
        description="Raw sway force per roll rate, tau_y = d_yp p [N s/rad]; null: from "
        "roll_added_damping. Damps roll only with sign(d_yp) = +sign(l_z)",
    )
    allow_destabilising: bool = Field(
        False,
        description="Accept raw gains of the sign that removes roll/pitch damping (studies "
        "of the wrong sign only)",
    )
    rate_source: Literal["observer", "gyro", "true"] | None = Field(
        None,
        description="Where p and q come from: observer (bus['nu_hat']), gyro (bus['y_gyro']) "
        "or true (bus['nu'], simulation studies); required when RPD is on",
    )
    acceleration_feedback: bool = Field(
        False, description="Add K_acc [p_dot, q_dot] (thesis eq. 3.39)"
    )
    roll_added_inertia: float = Field(
        0.0,
        ge=0.0,
        le=1.0,
        description="Acceleration feedback: roll inertia the law adds, as a share of the "
        "modal roll inertia [-], in [0, 1]",
    )
    pitch_added_inertia: float = Field(
        0.0,
        ge=0.0,
        le=1.0,
        description="Acceleration feedback: pitch inertia added, share of the modal pitch "
        "inertia [-], in [0, 1]",
    )
    derivative_filter_time: float = Field(
        2.0,
        gt=0.0,
        le=100.0,
        description="Time constant of the filtered differentiator giving p_dot, q_dot [s], "
        "in (0, 100]",
    )


class ReferenceAxis(_Model):
    """Third-order reference model of one DOF (thesis eq. 3.51-3.52)."""

    period: float = Field(
        gt=1.0,
        le=20000.0,
        description="Natural period 2 pi / omega_i of the mass-damper-spring [s], in (1, 20000]",
    )
    damping_ratio: float = Field(1.0, gt=0.0, le=3.0, description="zeta_i [-], in (0, 3]")
    filter_time: float = Field(
        20.0, gt=0.0, le=5000.0, description="Prefilter time constant t_i [s], in (0, 5000]"
    )


class ReferenceConfig(_Model):
    """Reference model from the operator's setpoint (or the setpoint-chasing output)."""

    setpoint: list[float] = Field(
        [0.0, 0.0], min_length=2, max_length=2, description="Operator's [x, y] NED [m]"
    )
    heading_deg: float = Field(0.0, ge=-360.0, le=360.0, description="Setpoint heading [deg]")
    surge: ReferenceAxis = Field(
        default_factory=lambda: ReferenceAxis(period=150.0),
        description="North (x) axis of the model [s, -, s]",
    )
    sway: ReferenceAxis = Field(
        default_factory=lambda: ReferenceAxis(period=150.0),
        description="East (y) axis of the model [s, -, s]",
    )
    yaw: ReferenceAxis = Field(
        default_factory=lambda: ReferenceAxis(period=150.0), description="Heading axis [s, -, s]"
    )
    max_speed: float = Field(
        0.5, gt=0.0, le=10.0, description="Speed limit of x_d, y_d each [m/s], in (0, 10]"
    )
    max_acceleration: float = Field(
        0.01, gt=0.0, le=1.0, description="Acceleration limit [m/s^2], in (0, 1]"
    )
    max_yaw_rate_deg: float = Field(
        0.5, gt=0.0, le=30.0, description="Heading rate limit [deg/s], in (0, 30]"
    )
    max_yaw_acceleration_deg: float = Field(
        0.01, gt=0.0, le=5.0, description="Heading acceleration limit [deg/s^2], in (0, 5]"
    )
    max_period_ratio: float = Field(
        10.0,
        ge=1.0,
        le=100.0,
        description="Largest allowed ratio of the reference model's settling scale (period "
        "+ 2 pi filter time) to the longest moored period [-], in [1, 100]",
    )


class WindFFConfig(_Model):
    """Wind feed-forward (thesis eq. 3.20)."""

    gain: float = Field(
        1.0,
        ge=0.0,
        le=1.0,
        description="K_wind [-], in [0, 1]: share of the estimated wind load countered",
    )


class ControlConfig(_Model):
    """What controls the rig: passive mooring, PID, PID with roll-pitch damping, or DP."""

    mode: Mode = Field(
        "passive",
        description="passive: no control; pid: PID on the mooring; pid+rpd: with roll-pitch "
        "damping; dp: PID without lines (needs mooring.type none), the fuel reference; "
        "backstepping: the reliability-based law of eq. 3.53-3.54 (section backstepping)",
    )
    sample_time: float | None = Field(
        None,
        gt=0.0,
        le=60.0,
        description="Controller and reference-model sample time [s], a multiple of dt; null: dt",
    )
    feedback: Literal["observer", "true-state"] = Field(
        "observer",
        description="What the laws feed back: observer (eta_hat, nu_hat of an observer block; "
        "the run is refused without one) or true-state (the plant's true eta, nu: simulation "
        "studies only, said explicitly)",
    )
    thruster_depth: float | None = Field(
        None,
        ge=-100.0,
        le=200.0,
        description="l_z of the thrusters below the waterline, z down [m]; null: the mean "
        "depth of the vessel's own thrusters (vessel file, extras.thrusters)",
    )
    reference: ReferenceConfig = Field(
        default_factory=ReferenceConfig, description="Reference model (guidance)"
    )
    pid: PIDConfig = Field(default_factory=PIDConfig, description="Nonlinear PID")
    rpd: RPDConfig = Field(default_factory=RPDConfig, description="Roll-pitch damping")
    wind_feedforward: WindFFConfig = Field(
        default_factory=WindFFConfig, description="Wind feed-forward"
    )

    @model_validator(mode="after")
    def _check(self) -> ControlConfig:
        if self.mode == "pid+rpd" and self.rpd.rate_source is None:
            raise ValueError(
                "control.rpd.rate_source: mode 'pid+rpd' needs a roll/pitch rate source "
                "(observer, gyro or true); none was given"
            )
        if self.pid.gains is None:
            for ax in ("surge", "sway", "yaw"):
                tr = getattr(self.reference, ax)
                tc = getattr(self.pid, ax)
                if tr.period < tc.period:
                    raise ValueError(
                        f"control.reference.{ax}.period = {tr.period} s is shorter than the "
                        f"closed-loop period control.pid.{ax}.period = {tc.period} s: the rig "
                        "cannot follow a reference faster than its closed loop"
                    )
        return self

    def froude_scaled(self, lam: float) -> ControlConfig:
        """This configuration at Froude scale 1:lam (times / sqrt(lam), speeds / sqrt(lam)).

        For designing a model-scale run from full-scale numbers: periods and time constants
        scale with sqrt(lam), lengths with lam, linear speeds with sqrt(lam), angular rates
        with 1/sqrt(lam), angular accelerations with 1/lam, linear accelerations not at all.
        Raw gains and RPD gains are left out (they need the matrices' own scaling).
        """
        r = float(lam) ** 0.5
        d = self.model_dump()
        for ax in ("surge", "sway", "yaw"):
            d["pid"][ax]["period"] /= r
            d["reference"][ax]["period"] /= r
            d["reference"][ax]["filter_time"] /= r
            if d["pid"][ax]["cubic_crossover"] is not None and ax != "yaw":
                d["pid"][ax]["cubic_crossover"] /= lam
        ref = d["reference"]
        ref["setpoint"] = [v / lam for v in ref["setpoint"]]
        ref["max_speed"] /= r
        ref["max_yaw_rate_deg"] *= r
        ref["max_yaw_acceleration_deg"] *= lam
        if d["pid"]["tracking_time"] is not None:
            d["pid"]["tracking_time"] /= r
        d["pid"]["gains"] = None
        d["rpd"]["d_xq"] = d["rpd"]["d_yp"] = None
        d["rpd"]["derivative_filter_time"] /= r
        if d["sample_time"] is not None:
            d["sample_time"] /= r
        if d["thruster_depth"] is not None:
            d["thruster_depth"] /= lam
        return ControlConfig.model_validate(d)

    @property
    def rpd_on(self) -> bool:
        """Roll-pitch damping is part of the law."""
        return self.mode == "pid+rpd"
