"""Observer configuration: pydantic models with units and ranges (the scenario schema's style).

Gains are given in physical form (frequencies, damping ratios, time constants) and resolved
against the vessel's mass matrix and the sea state by :func:`posmoor.navigation.blocks.
resolve_passive_gains`; ``raw`` overrides any resolved gain entry by entry.
"""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import BaseModel, ConfigDict, Field

_CFG = ConfigDict(extra="forbid", allow_inf_nan=False, validate_assignment=True)
Pos = Annotated[float, Field(gt=0.0)]
NonNeg = Annotated[float, Field(ge=0.0)]


class _Model(BaseModel):
    model_config = _CFG


class RawGains(_Model):
    """Raw diagonal gains of thesis eq. 3.1, overriding the resolved ones (null: keep)."""

    K1: list[float] | None = Field(
        None,
        min_length=12,
        max_length=12,
        description="Wave-filter gains: K1[i] (xi_1 rows, [-]) then K1[i+6] (xi_2 rows, "
        "[rad/s]), errata 17; any sign",
    )
    K2: list[Pos] | None = Field(
        None, min_length=6, max_length=6, description="Position injection K2 per DOF [1/s]; > 0"
    )
    K3: list[Pos] | None = Field(
        None,
        min_length=6,
        max_length=6,
        description="Bias injection K3 per DOF [N/(m s), N m/(rad s)]; > 0",
    )
    K4: list[Pos] | None = Field(
        None,
        min_length=6,
        max_length=6,
        description="Force injection K4 per DOF [N/m, N m/rad]; > 0",
    )


class EkfConfig(_Model):
    """Process-noise tuning of the extended Kalman filter (measurement noise: the sensor's)."""

    wave_motion_std: list[NonNeg] | None = Field(
        None,
        min_length=6,
        max_length=6,
        description="Expected std of the wave-frequency motion per DOF [m, rad]; null: Hs/4 "
        "for translations, (Hs/4) / (40 m at full scale) for rotations",
    )
    bias_accel_std: float = Field(
        2e-3,
        gt=0.0,
        le=10.0,
        description="Std of the slowly varying load as an acceleration [m/s^2] (rotations: "
        "divided by a 40 m full-scale lever); Froude-invariant; > 0",
    )
    velocity_accel_std: float = Field(
        2e-4,
        gt=0.0,
        le=10.0,
        description="Unmodelled acceleration white noise [m/s^2 per sqrt(Hz) scale]; > 0",
    )
    measurement_std_floor: float = Field(
        1e-3,
        gt=0.0,
        le=10.0,
        description="Lower bound of the position measurement std at full scale [m] (rad for "
        "rotations, / 40 m lever); keeps R invertible for a noise-free sensor; > 0",
    )


class ObserverConfig(_Model):
    """Navigation: passive observer (Fossen and Strand 1999), EKF, or none."""

    kind: Literal["passive", "ekf", "none"] = Field(
        "passive",
        description="passive: thesis eq. 3.1; ekf: extended Kalman filter on the "
        "same control plant model; none: no observer",
    )
    sample_time: float | None = Field(
        None,
        gt=0.0,
        le=3600.0,
        description="Observer step [s], a multiple of dt; null: the position sensor's",
    )
    omega_o: list[Pos] | None = Field(
        None,
        min_length=6,
        max_length=6,
        description="Wave-filter peak frequency per DOF [rad/s], > 0; null: 2 pi / Tp of the "
        "scenario (the dominant wave frequency)",
    )
    lambda_w: list[Pos] = Field(
        [0.1] * 6,
        min_length=6,
        max_length=6,
        description="Damping ratio lambda of the wave model per DOF [-], > 0, < zeta_n; the "
        "notch depth at omega_o is about lambda / zeta_n",
    )
    zeta_n: list[Pos] = Field(
        [1.0] * 6,
        min_length=6,
        max_length=6,
        description="Notch damping ratio zeta_n per DOF [-], > lambda (eq. 3.14)",
    )
    omega_c: list[Pos] | None = Field(
        None,
        min_length=6,
        max_length=6,
        description="Cut-off frequency per DOF [rad/s], > omega_o; null: 1.5 omega_o (1.1 "
        "omega_o puts the error phase below -90 deg just under the notch)",
    )
    bias_time_constant: list[Pos] | None = Field(
        None,
        min_length=6,
        max_length=6,
        description="Bias time constant T_b per DOF [s], > 0; null: 1000 s at full scale, "
        "Froude-scaled (1000 / sqrt(scale))",
    )
    omega_4: list[Pos] | None = Field(
        None,
        min_length=6,
        max_length=6,
        description="Force-injection frequency [rad/s], > 0: K4 = M_ii omega_c omega_4, so "
        "K4 / omega_c damps the velocity error at about omega_4; null: 0.25 omega_o",
    )
    omega_b: list[Pos] | None = Field(
        None,
        min_length=6,
        max_length=6,
        description="Bias corner K3 / K4 [rad/s], > 0; must lie between 1 / T_b and omega_o "
        "(eq. 3.16); null: 0.1 omega_o",
    )
    raw: RawGains = Field(default_factory=RawGains, description="Raw gain overrides")
    ekf: EkfConfig = Field(default_factory=EkfConfig, description="EKF tuning")
    rate_source: Literal["observer", "gyro"] = Field(
        "observer",
        description="Where nu_hat's p and q come from: the observer, or the "
        "low-pass filtered gyros (needs sensors.gyro.enabled)",
    )
    gyro_cutoff: float | None = Field(
        None,
        gt=0.0,
        le=1000.0,
        description="Cut-off of the first-order gyro low-pass [rad/s], > 0; null: twice the "
        "highest roll / pitch natural frequency (phase lag atan(1/2) = 26.6 deg there)",
    )
    init_from_first_fix: bool = Field(
        True, description="Start eta_hat at the first position fix (else at zero)"
    )
