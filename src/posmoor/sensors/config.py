"""Sensor configuration: pydantic models with units and ranges (the scenario schema's style).

Every sensor runs as its own discrete block at its own ``sample_time`` (a whole multiple of the
scenario's ``dt``; ``null`` means one plant step). Noise, drift and fault draws come from the
scenario seed, split per source (conventions.md).
"""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import BaseModel, ConfigDict, Field, model_validator

_CFG = ConfigDict(extra="forbid", allow_inf_nan=False, validate_assignment=True)


class _Model(BaseModel):
    model_config = _CFG


# A standard deviation: pydantic names the offending index, value and bound on bad input.
NonNeg = Annotated[float, Field(ge=0.0)]


class FaultWindow(_Model):
    """A time window in which a sensor fails: no output (``dropout``), a held value
    (``freeze``), an error growing at ``rate`` (``drift``, e.g. a DGNSS drift-off) or a
    constant ``offset`` (``jump``); the last two only on DOF-vector sensors (position
    references, gyros)."""

    kind: Literal["dropout", "freeze", "drift", "jump"] = Field(
        "dropout",
        description="dropout: output NaN (no fix); freeze: last value repeated; drift: "
        "rate x (t - start) added; jump: offset added",
    )
    start: float = Field(ge=0.0, le=1e9, description="Start of the window [s], >= 0")
    end: float = Field(gt=0.0, le=1e9, description="End of the window [s], > start")
    rate: list[float] | None = Field(
        None,
        min_length=6,
        max_length=6,
        description="drift only: growth of the error per DOF [m/s, rad/s; for a gyro rad/s^2]",
    )
    offset: list[float] | None = Field(
        None,
        min_length=6,
        max_length=6,
        description="jump only: error added per DOF [m, rad; for a gyro rad/s]",
    )

    @model_validator(mode="after")
    def _check(self) -> FaultWindow:
        if self.end <= self.start:
            raise ValueError(f"fault end = {self.end} s must exceed start = {self.start} s")
        for kind, name in (("drift", "rate"), ("jump", "offset")):
            given = getattr(self, name) is not None
            if self.kind == kind and not given:
                raise ValueError(f"fault kind = {kind!r} needs {name} (6 values, DOF order)")
            if self.kind != kind and given:
                raise ValueError(f"fault {name} is only allowed with kind = {kind!r}")
        return self


class PositionSensorConfig(_Model):
    """Position reference: a laboratory camera (6 DOF) or DGNSS + MRU (3 or 6 DOF).

    Measurement ``y = eta + b_s + v`` (thesis eq. 2.37e without the wave term, which the plant
    motion already holds); ``b_s`` a first-order Gauss-Markov drift, ``v`` white noise.
    """

    enabled: bool = Field(True, description="Include the position reference")
    sample_time: float | None = Field(
        None,
        gt=0.0,
        le=3600.0,
        description="Sample interval [s], a whole multiple of dt; null: dt",
    )
    dofs: Literal["6dof", "3dof"] = Field(
        "6dof", description="6dof: all of eta; 3dof: x, y, psi only (others NaN)"
    )
    noise_std: list[NonNeg] = Field(
        [0.0] * 6,
        min_length=6,
        max_length=6,
        description="White-noise std per DOF [m, m, m, rad, rad, rad]; each >= 0",
    )
    bias_std: list[NonNeg] = Field(
        [0.0] * 6,
        min_length=6,
        max_length=6,
        description="Stationary std of the Gauss-Markov drift per DOF [m, rad]; each >= 0",
    )
    bias_time_constant: float = Field(
        600.0, gt=0.0, le=1e7, description="Correlation time of the drift [s], > 0"
    )
    latency_samples: int = Field(
        0, ge=0, le=10000, description="Delay of the output in samples [-], 0-10000"
    )
    faults: list[FaultWindow] = Field(
        default_factory=list, description="Dropout / freeze windows (simulated time)"
    )


class RateGyroFault(FaultWindow):
    """A fault window on one rate-gyro unit of ``sensors.gyro`` (``unit``, from 1; default 1,
    the only unit when ``count = 1``); ``rate`` [rad/s^2] / ``offset`` [rad/s] in DOF order,
    only the p, q, r entries (indices 3-5) used."""

    unit: int = Field(1, ge=1, le=16, description="The rate-gyro unit that fails, from 1")


class GyroConfig(_Model):
    """Rate gyros for p, q, r (body frame): ``y = omega + b_g + v``.

    ``count`` > 1: redundant units (DP class 2/3 practice: three MRUs), each with the same
    noise model and its own random streams and faults, voted by
    ``detection.rate_gyro_voting`` (which then writes the ``y_gyro`` every consumer reads).
    """

    enabled: bool = Field(False, description="Include the rate gyros")
    count: int = Field(
        1,
        ge=1,
        le=16,
        description="Number of rate-gyro units [-], 1-16; more than one needs "
        "detection.rate_gyro_voting (at least 3)",
    )
    sample_time: float | None = Field(
        None, gt=0.0, le=3600.0, description="Sample interval [s], multiple of dt; null: dt"
    )
    noise_std: list[NonNeg] = Field(
        [0.0] * 3,
        min_length=3,
        max_length=3,
        description="White-noise std of p, q, r [rad/s]; each >= 0",
    )
    bias_std: list[NonNeg] = Field(
        [0.0] * 3,
        min_length=3,
        max_length=3,
        description="Stationary std of the Gauss-Markov bias of p, q, r [rad/s]; each >= 0",
    )
    bias_time_constant: float = Field(
        3600.0, gt=0.0, le=1e7, description="Correlation time of the gyro bias [s], > 0"
    )
    latency_samples: int = Field(0, ge=0, le=10000, description="Output delay [samples]")
    faults: list[RateGyroFault] = Field(
        default_factory=list,
        description="Fault windows (dropout / freeze / drift / jump), each naming its unit",
    )

    @model_validator(mode="after")
    def _check_units(self) -> GyroConfig:
        for i, f in enumerate(self.faults):
            if f.unit > self.count:
                raise ValueError(
                    f"faults[{i}].unit = {f.unit}, but count = {self.count} rate gyros; "
                    f"allowed: 1-{self.count}"
                )
        return self


class GyrocompassFault(FaultWindow):
    """A fault window on one gyrocompass of ``sensors.gyrocompasses`` (``unit``, from 1);
    ``rate`` / ``offset`` in DOF order, only the yaw entry (index 5) used [rad/s, rad]."""

    unit: int = Field(ge=1, le=16, description="The gyrocompass that fails, numbered from 1")


class GyrocompassConfig(_Model):
    """Redundant gyrocompasses (issue 13; DP class 2/3 practice: three, voted): each unit
    measures the heading ``psi_k = psi + b_k + v_k`` with its own white noise, first-order
    Gauss-Markov slow error and random streams (``sensors.gyrocompass_<k>``).

    With them the heading the observer reads (``y_position`` entry yaw) is the voted one
    (``detection.heading_voting``), not the position sensor's.
    """

    count: int = Field(3, ge=1, le=16, description="Number of gyrocompasses [-], 1-16")
    sample_time: float | None = Field(
        None,
        gt=0.0,
        le=3600.0,
        description="Sample interval [s]; null: the position sensor's (the heading is "
        "voted at every position fix, so any other value is refused)",
    )
    noise_std: list[NonNeg] = Field(
        [0.00035],
        min_length=1,
        max_length=16,
        description="White heading noise std [rad]: one value for every unit or one per "
        "unit; each >= 0",
    )
    bias_std: list[NonNeg] = Field(
        [0.0],
        min_length=1,
        max_length=16,
        description="Stationary std of the slow heading error [rad] (settling, speed and "
        "latitude errors): one value or one per unit; each >= 0",
    )
    bias_time_constant: float = Field(
        1800.0, gt=0.0, le=1e7, description="Correlation time of the slow error [s], > 0"
    )
    latency_samples: int = Field(0, ge=0, le=10000, description="Output delay [samples]")
    faults: list[GyrocompassFault] = Field(
        default_factory=list,
        description="Fault windows, each naming its unit: dropout / freeze / drift / jump",
    )

    @model_validator(mode="after")
    def _check(self) -> GyrocompassConfig:
        for name in ("noise_std", "bias_std"):
            k = len(getattr(self, name))
            if k not in (1, self.count):
                raise ValueError(
                    f"{name} has {k} entries for count = {self.count} gyrocompasses; "
                    f"allowed: 1 (every unit) or {self.count} (one per unit)"
                )
        for i, f in enumerate(self.faults):
            if f.unit > self.count:
                raise ValueError(
                    f"faults[{i}].unit = {f.unit}, but count = {self.count} gyrocompasses; "
                    f"allowed: 1-{self.count}"
                )
        return self

    def per_unit(self, name: str) -> list[float]:
        """``noise_std`` or ``bias_std`` for each unit. [rad]"""
        v = list(getattr(self, name))
        return v * self.count if len(v) == 1 else v


class WindSensorConfig(_Model):
    """Anemometer: the true wind speed and going-to direction at the rig, plus white noise."""

    enabled: bool = Field(False, description="Include the wind sensor")
    sample_time: float | None = Field(
        None, gt=0.0, le=3600.0, description="Sample interval [s], multiple of dt; null: dt"
    )
    speed_noise_std: float = Field(0.0, ge=0.0, le=20.0, description="Speed noise std [m/s]")
    direction_noise_std_deg: float = Field(
        0.0, ge=0.0, le=90.0, description="Direction noise std [deg], 0-90"
    )
    faults: list[FaultWindow] = Field(default_factory=list, description="Fault windows")


class TensionSensorConfig(_Model):
    """Load cells at the fairleads (needs a mooring with lines: quasi-static or dynamic)."""

    enabled: bool = Field(False, description="Include the line-tension sensors")
    sample_time: float | None = Field(
        None, gt=0.0, le=3600.0, description="Sample interval [s], multiple of dt; null: dt"
    )
    relative_noise_std: float = Field(
        0.0, ge=0.0, le=0.5, description="White noise relative to the tension [-], 0-0.5"
    )
    noise_std: float = Field(0.0, ge=0.0, le=1e7, description="Absolute white noise std [N]")
    bias_std: float = Field(0.0, ge=0.0, le=1e7, description="Zero-drift stationary std [N]")
    bias_time_constant: float = Field(
        3600.0, gt=0.0, le=1e7, description="Correlation time of the zero drift [s], > 0"
    )
    faults: list[FaultWindow] = Field(default_factory=list, description="Fault windows")


class HydroacousticConfig(_Model):
    """Hydroacoustic position reference (HPR/USBL to a seabed transponder): horizontal fix
    ``y = [x, y] + b_s + v`` once per ping, latency, random lost pings (aeration, thruster
    noise) and fault windows; the other DOFs are NaN."""

    enabled: bool = Field(False, description="Include the hydroacoustic reference")
    sample_time: float = Field(
        1.0,
        gt=0.0,
        le=60.0,
        description="Ping interval [s], a whole multiple of dt (two-way travel 2 x depth / "
        "1500 m/s plus processing)",
    )
    noise_std: float = Field(
        0.5,
        gt=0.0,
        le=100.0,
        description="Horizontal white-noise std per axis [m], > 0 (about 0.25 % of the slant "
        "range for a USBL)",
    )
    bias_std: float = Field(
        0.0, ge=0.0, le=100.0, description="Stationary std of the slow error [m] (sound speed)"
    )
    bias_time_constant: float = Field(
        1800.0, gt=0.0, le=1e7, description="Correlation time of the slow error [s], > 0"
    )
    latency_samples: int = Field(1, ge=0, le=100, description="Delay of a fix in pings [-], 0-100")
    dropout_probability: float = Field(
        0.02, ge=0.0, lt=1.0, description="Chance that a ping brings no fix [-], in [0, 1)"
    )
    faults: list[FaultWindow] = Field(
        default_factory=list, description="Dropout / freeze / drift / jump windows"
    )


class WaveRadarConfig(_Model):
    """Wave radar: the undisturbed wave elevation at one or more points around the rig
    (issue 13), with white noise and random dropouts (:mod:`posmoor.sensors.wave_radar`)."""

    enabled: bool = Field(False, description="Include the wave radar")
    sample_time: float | None = Field(
        1.0, gt=0.0, le=10.0, description="Sample interval [s], multiple of dt; null: dt"
    )
    frame: Literal["body", "earth"] = Field(
        "body",
        description="body: points fixed to the rig (x forward, y starboard, about CO, moving "
        "with it); earth: fixed NED points",
    )
    points: list[Annotated[list[float], Field(min_length=2, max_length=2)]] = Field(
        [[-80.0, 0.0], [-95.0, 0.0], [-87.5, 13.0]],
        min_length=1,
        max_length=16,
        description="Measurement points [x, y] [m] in the chosen frame, outside the hull; the "
        "default is an equilateral 3-point array of 15 m sides, 20-36 m astern of the hull "
        "(a mean direction from cross-spectra needs three points not on a line, closer "
        "than half the shortest wavelength used)",
    )
    noise_std: float = Field(
        0.05, ge=0.0, le=5.0, description="White measurement noise std [m], 0-5"
    )
    dropout_probability: float = Field(
        0.0,
        ge=0.0,
        lt=1.0,
        description="Probability that a sample of a point is missing (NaN) [-], in [0, 1)",
    )
    hull_footprint: list[Annotated[float, Field(gt=0.0)]] = Field(
        [118.5, 95.4],
        min_length=2,
        max_length=2,
        description="Length and breadth of the hull's plan-view rectangle about CO [m] "
        "(default CyberRig I's L_oa x B_oa); body-frame points inside it are refused",
    )
    faults: list[FaultWindow] = Field(default_factory=list, description="Fault windows")


class SensorsConfig(_Model):
    """All sensors of a run."""

    position: PositionSensorConfig = Field(
        default_factory=PositionSensorConfig, description="Position reference"
    )
    gyro: GyroConfig = Field(default_factory=GyroConfig, description="Rate gyros")
    wind: WindSensorConfig = Field(default_factory=WindSensorConfig, description="Wind sensor")
    gyrocompasses: GyrocompassConfig | None = Field(
        None,
        description="Redundant gyrocompasses voted for the observer's heading (needs "
        "detection.heading_voting); null: the heading of sensors.position",
    )
    tension: TensionSensorConfig = Field(
        default_factory=TensionSensorConfig, description="Line-tension load cells"
    )
    hydroacoustic: HydroacousticConfig = Field(
        default_factory=HydroacousticConfig,
        description="Second position reference of another kind (issue 13 voting)",
    )
    position_2: PositionSensorConfig | None = Field(
        None,
        description="A second DGNSS receiver (its own correction link, noise and drift) for "
        "three-reference median voting; only its north and east are used; null: none",
    )
    wave_radar: WaveRadarConfig = Field(
        default_factory=WaveRadarConfig, description="Wave radar (sea-state estimation)"
    )


def resolve_sample_time(value: float | None, dt: float, field: str) -> float:
    """The sample time of a sensor or observer, checked against the plant step ``dt``.

    Raises ValueError naming ``field`` when it is shorter than ``dt`` (faster than the
    simulation) or not a whole multiple of it.
    """
    if value is None:
        return dt
    if value < dt * (1 - 1e-9):
        raise ValueError(
            f"{field} = {value} s is shorter than the simulation step dt = {dt} s; "
            f"allowed: a whole multiple of dt, >= {dt} s"
        )
    k = value / dt
    if abs(k - round(k)) > 1e-6:
        raise ValueError(
            f"{field} = {value} s is not a whole multiple of dt = {dt} s; "
            f"allowed: {round(k) * dt:.6g} s or {(round(k) + 1) * dt:.6g} s"
        )
    return round(k) * dt
