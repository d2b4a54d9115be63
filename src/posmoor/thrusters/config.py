"""Thruster configuration of a scenario (pydantic) and the vessel's thruster data (extras).

The scenario says how the thrusters are used (allocation method, DOFs, sample times,
failures, forbidden sectors); the vessel file says what they are (``extras.thrusters``).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import fields, replace
from typing import Annotated, Any, Literal

from pydantic import BaseModel, ConfigDict, Field, model_validator

from posmoor.thrusters.azimuth import (
    ThrusterData,
    check_layout,
    in_sector,
    scale_thruster_data,
)

_CFG = ConfigDict(extra="forbid", allow_inf_nan=False, validate_assignment=True)

# Longest simulated time a scenario allows (models.Scenario.duration). [s]
_MAX_TIME = 30 * 86400.0

Angle = Annotated[float, Field(ge=-360.0, le=360.0)]


class _Model(BaseModel):
    model_config = _CFG


class ThrusterFailure(_Model):
    """One thruster failure event (ALS: worst single thruster failure, docs/references.md)."""

    thruster: int = Field(ge=1, le=64, description="Thruster number, counted from 1 [-]; 1..r")
    time: float = Field(ge=0.0, le=_MAX_TIME, description="Time the failure happens [s]")
    mode: Literal["stopped", "frozen", "thrust_loss"] = Field(
        description="stopped: the drive trips and the shaft runs down; frozen: the azimuth "
        "stops turning (the propeller still runs ahead and astern); thrust_loss: a fraction "
        "of the thrust is lost"
    )
    fraction: float | None = Field(
        None,
        ge=0.0,
        le=1.0,
        description="thrust_loss only: share of the thrust lost [-], in [0, 1] (1 = stopped)",
    )
    detection_delay: float = Field(
        0.0,
        ge=0.0,
        le=600.0,
        description="Time from the failure until the allocation takes it into account [s], "
        "in [0, 600]; the allocation notices at its first update after time + delay",
    )
    detected_by: Literal["schedule", "monitor"] = Field(
        "schedule",
        description="schedule: the allocation learns of the failure at time + "
        "detection_delay; monitor: only when the thruster monitor (detection."
        "thruster_monitor) detects it (issue 13)",
    )

    @model_validator(mode="after")
    def _check(self) -> ThrusterFailure:
        if self.mode == "thrust_loss" and self.fraction is None:
            raise ValueError(
                f"failures: thruster {self.thruster} mode thrust_loss needs fraction in [0, 1]"
            )
        if self.mode != "thrust_loss" and self.fraction is not None:
            raise ValueError(
                f"failures: thruster {self.thruster} fraction = {self.fraction} is only allowed "
                "with mode thrust_loss"
            )
        return self


class ForbiddenSector(_Model):
    """A sector one thruster's thrust may never point into (e.g. onto a pontoon)."""

    thruster: int = Field(ge=1, le=64, description="Thruster number, counted from 1 [-]; 1..r")
    start_deg: Angle = Field(
        description="Start of the sector, azimuth from the body x-axis towards y [deg], "
        "in [-360, 360]"
    )
    end_deg: Angle = Field(
        description="End of the sector, reached from start_deg turning from x towards y "
        "(clockwise seen from above) [deg], in [-360, 360]"
    )

    @model_validator(mode="after")
    def _check(self) -> ForbiddenSector:
        length = (self.end_deg - self.start_deg) % 360.0
        if not 0.0 < length < 360.0:
            raise ValueError(
                f"forbidden_sectors: thruster {self.thruster} sector ({self.start_deg}, "
                f"{self.end_deg}) deg has length {length} deg; allowed: (0, 360) deg"
            )
        return self


class PowerPlant(_Model):
    """Diesel-electric plant for the fuel estimate, always FULL scale (a model-scale run is
    converted to full scale by Froude scaling before the fuel is computed)."""

    generators: int = Field(
        6, ge=1, le=32, description="Generator sets online, sharing the load equally [-]"
    )
    rating: float = Field(
        6.0e6, gt=0.0, le=1e8, description="Electrical rating of one set, full scale [W]"
    )
    efficiency: float = Field(
        0.93,
        gt=0.0,
        le=1.0,
        description="Switchboard-to-shaft efficiency (converter and motor) [-], in (0, 1]",
    )
    hotel_load: float = Field(
        3.0e6, ge=0.0, le=1e8, description="Constant non-thruster electrical load, full scale [W]"
    )


class ThrustSumBound(_Model):
    """Bound on the QP allocation's total thrust against the demand (opt-in): while the
    azimuths slew, no internal (opposing) forces beyond it
    (:class:`~posmoor.thrusters.allocation.QPAllocator`, ``thrust_sum_ratio``)::

        sum_i |F_i| cos h <= min(ratio max(|(X, Y)|, |N| / L_h) + floor, S_prev + rate dt, max)
    """

    ratio: float = Field(
        ...,
        ge=1.0,
        le=100.0,
        description="kappa: total thrust allowed per unit of the least the demand needs [-], "
        "in [1, 100]",
    )
    floor: float = Field(
        0.0, ge=0.0, le=1e9, description="Thrust allowed for a zero demand [N], >= 0"
    )
    rate: float | None = Field(
        None,
        gt=0.0,
        le=1e9,
        description="Largest rise of the total thrust per second [N/s], > 0; null: no rate term",
    )
    max: float | None = Field(
        None,
        gt=0.0,
        le=1e12,
        description="Cap on the total thrust [N], > 0 (a power cap: steady power <= "
        "max_i(P_i / T_i) max / cos h); null: no cap",
    )


class ThrustersConfig(_Model):
    """Thruster assistance: allocation and thruster dynamics in the loop (thesis 2.3.3, 3.7).

    All dimensional numbers are at the scenario's scale, like every scenario field (except
    ``power_plant``, which is full scale).
    """

    enabled: bool = Field(True, description="Put the allocation and thruster blocks in the loop")
    method: Literal["pseudo-inverse", "qp"] = Field(
        "qp",
        description="Allocation: qp (rotatable azimuths, limits, rate and sectors) or "
        "pseudo-inverse (weighted, on the installed angles, no limits)",
    )
    dofs: Literal[3, 5] = Field(
        3, description="Controlled DOFs: 3 (surge, sway, yaw) or 5 (+ roll, pitch) [-]"
    )
    allocation_sample_time: float = Field(
        1.0,
        gt=0.0,
        le=60.0,
        description="Sample time of the allocation block [s], in (0, 60]; a whole multiple of dt",
    )
    thruster_sample_time: float = Field(
        1.0,
        gt=0.0,
        le=60.0,
        description="Sample time of the thruster block (the delivered load is held between "
        "updates; the shafts are integrated inside in substeps) [s], in (0, 60]; a whole "
        "multiple of dt",
    )
    weights: list[Annotated[float, Field(gt=0.0, le=1e6)]] | None = Field(
        None,
        description="Allocation cost weight per thruster [-], one value > 0 per thruster; "
        "null: all 1",
    )
    failures: list[ThrusterFailure] = Field(
        default_factory=list, description="Thruster failures at given times"
    )
    forbidden_sectors: list[ForbiddenSector] = Field(
        default_factory=list, description="Forbidden thrust sectors, per thruster [deg]"
    )
    demand: list[Annotated[float, Field(ge=-1e12, le=1e12)]] | None = Field(
        None,
        min_length=6,
        max_length=6,
        description="Open-loop demand [surge, sway, heave, roll, pitch, yaw] [N, N m], used "
        "when no controller writes the bus signal tau_demand; null: zero",
    )
    demand_start: float = Field(
        0.0, ge=0.0, le=_MAX_TIME, description="Time the open-loop demand starts [s]"
    )
    demand_ramp: float = Field(
        0.0,
        ge=0.0,
        le=86400.0,
        description="Linear ramp time of the open-loop demand from zero [s]; 0: a step",
    )
    power_plant: PowerPlant = Field(
        default_factory=PowerPlant, description="Power plant for the fuel estimate (full scale)"
    )
    thrust_sum_bound: ThrustSumBound | None = Field(
        None,
        description="Allocation (qp only): bound the total thrust against the demand, so "
        "that slewing azimuths get no opposing thrusts; null: no bound",
    )

    @model_validator(mode="after")
    def _check_bound(self) -> ThrustersConfig:
        if self.thrust_sum_bound is not None and self.method != "qp":
            raise ValueError(
                f"thrust_sum_bound is set with method = {self.method!r}: the bound is a "
                "constraint of the QP allocation; allowed: method qp, or thrust_sum_bound null"
            )
        return self


# -- the vessel's thruster data -------------------------------------------------------------
#: ThrusterData fields a vessel file may set in ``extras.thrusters.unit`` / ``units[i]``.
UNIT_FIELDS = tuple(
    f.name
    for f in fields(ThrusterData)
    if f.name not in ("position", "alpha0", "forbidden_sectors", "rho")
)
_TOP_KEYS = {"scale", "rho", "unit", "units", "source"}


def thrusters_from_extras(
    extras: Mapping[str, Any], where: str = "vessel"
) -> tuple[list[ThrusterData], float]:
    """The thrusters a vessel file describes in ``extras.thrusters``, at the file's scale.

    Layout (SI, body frame about CO, z down; docs/conventions.md)::

        thrusters:
          scale: 1.0        # Froude scale the data are given at (1 = full scale)
          rho: 1025.0       # water density the thrust coefficients are used with [kg/m^3]
          unit: {diameter: 4.0, kt_forward: 0.445, ...}   # ThrusterData fields for all
          units:
            - {position: [57.0, 40.0, 23.0], alpha0_deg: 0.0}   # + any field to override
          source: {...}

    Parameters
    ----------
    extras : mapping
        The vessel's ``extras``.
    where : str
        Name used in error messages.

    Returns
    -------
    thrusters : list of ThrusterData
    scale : float
        The Froude scale of the data (``extras.thrusters.scale``). [-]

    Raises
    ------
    ValueError
        Missing or malformed data, naming the field, the value and what is allowed.
    """
    th = extras.get("thrusters") if isinstance(extras, Mapping) else None
    if not isinstance(th, Mapping):
        raise ValueError(
            f"{where}: extras.thrusters = {th!r}; allowed: a mapping with 'units' (the vessel "
            "file has no thruster data)"
        )
    unknown = set(th) - _TOP_KEYS
    if unknown:
        raise ValueError(
            f"{where}: extras.thrusters has unknown keys {sorted(unknown)}; "
            f"allowed: {sorted(_TOP_KEYS)}"
        )
    scale = th.get("scale", 1.0)
    rho = th.get("rho", 1025.0)
    for key, val in (("scale", scale), ("rho", rho)):
        if (
            isinstance(val, bool)
            or not isinstance(val, int | float)
            or not (math.isfinite(val) and val > 0)
        ):
            raise ValueError(f"{where}: extras.thrusters.{key} = {val!r}; allowed: a number > 0")
    unit = th.get("unit") or {}
    units = th.get("units")
    if not isinstance(unit, Mapping):
        raise ValueError(f"{where}: extras.thrusters.unit = {unit!r}; allowed: a mapping")
    if not isinstance(units, list) or len(units) == 0:
        raise ValueError(
            f"{where}: extras.thrusters.units = {units!r}; allowed: a list of at least one "
            "thruster ({position: [x, y, z], alpha0_deg: a})"
        )
    bad = set(unit) - set(UNIT_FIELDS)
    if bad:
        raise ValueError(
            f"{where}: extras.thrusters.unit has unknown keys {sorted(bad)}; "
            f"allowed: {list(UNIT_FIELDS)}"
        )
    out = []
    for i, u in enumerate(units):
        field = f"{where}: extras.thrusters.units[{i}] (thruster {i + 1})"
        if not isinstance(u, Mapping) or "position" not in u:
            raise ValueError(f"{field} = {u!r}; allowed: a mapping with position [x, y, z] m")
        bad = set(u) - set(UNIT_FIELDS) - {"position", "alpha0_deg"}
        if bad:
            raise ValueError(
                f"{field} has unknown keys {sorted(bad)}; allowed: position, alpha0_deg, "
                f"{', '.join(UNIT_FIELDS)}"
            )
        kw = dict(unit) | {k: v for k, v in u.items() if k not in ("position", "alpha0_deg")}
        try:
            out.append(
                ThrusterData(
                    position=tuple(u["position"]),
                    alpha0=math.radians(float(u.get("alpha0_deg", 0.0))),
                    rho=float(rho),
                    **kw,
                )
            )
        except (TypeError, ValueError) as err:
            raise ValueError(f"{field}: {err}") from None
    try:
        check_layout(out)
    except ValueError as err:
        raise ValueError(f"{where}: extras.thrusters.units: {err}") from None
    return out, float(scale)


def resolve_thrusters(config: ThrustersConfig, vessel: Any) -> list[ThrusterData]:
    """The vessel's thrusters at the vessel's scale, with the configuration's sectors.

    The data in ``extras.thrusters`` are at their own ``scale``; ``vessel.scale`` is the
    scale the (possibly Froude-scaled) vessel is at, so they are scaled by
    lam = data scale / vessel scale and to ``vessel.rho`` (``scale_vessel`` copies extras
    unscaled). The configuration is then checked against the thrusters it names.

    Parameters
    ----------
    config : ThrustersConfig
    vessel : posmoor.vessel.model.Vessel

    Raises
    ------
    ValueError
        A failure, sector or weight naming a thruster that does not exist, a thruster whose
        installed angle lies inside its own forbidden sector, or bad vessel data; the message
        names the field, the value and the allowed range.
    """
    base, data_scale = thrusters_from_extras(vessel.extras, where=f"vessel {vessel.name!r}")
    lam = data_scale / float(vessel.scale)
    if lam != 1.0 or base[0].rho != vessel.rho:
        base = [scale_thruster_data(t, lam, vessel.rho) for t in base]
    r = len(base)
    for k, f in enumerate(config.failures):
        if f.thruster > r:
            raise ValueError(
                f"thrusters.failures[{k}].thruster = {f.thruster}; allowed: 1..{r} "
                f"(vessel {vessel.name!r} has {r} thrusters)"
            )
    if config.weights is not None and len(config.weights) != r:
        raise ValueError(
            f"thrusters.weights has {len(config.weights)} values; allowed: {r} (one per "
            f"thruster of vessel {vessel.name!r}) or null"
        )
    sectors: list[list[tuple[float, float]]] = [[] for _ in range(r)]
    for k, s in enumerate(config.forbidden_sectors):
        if s.thruster > r:
            raise ValueError(
                f"thrusters.forbidden_sectors[{k}].thruster = {s.thruster}; allowed: 1..{r} "
                f"(vessel {vessel.name!r} has {r} thrusters)"
            )
        a, b = math.radians(s.start_deg), math.radians(s.end_deg)
        t = base[s.thruster - 1]
        if in_sector(t.alpha0, a, b):
            raise ValueError(
                f"thrusters.forbidden_sectors[{k}] = ({s.start_deg}, {s.end_deg}) deg contains "
                f"thruster {s.thruster}'s installed angle {math.degrees(t.alpha0):g} deg; "
                "allowed: a sector that leaves the installed angle free"
            )
        sectors[s.thruster - 1].append((a, b))
    return [
        replace(t, forbidden_sectors=tuple(t.forbidden_sectors) + tuple(sec))
        for t, sec in zip(base, sectors, strict=True)
    ]


def scale_thrusters_config(
    config: ThrustersConfig, lam: float, rho_ratio: float = 1.0
) -> ThrustersConfig:
    """The configuration at another Froude scale (for ``scale_scenario``).

    Times (sample times, failure times and delays, demand start and ramp) x lam^0.5; the
    open-loop demand as a load 6-vector, forces x rr lam^3 and moments x rr lam^4 (thesis
    eq. 2.39), the thrust-sum bound's floor and cap x rr lam^3, its rate x rr lam^2.5.
    Angles, weights, fractions, the bound's ratio and the (full-scale) power plant are
    unchanged.

    Parameters
    ----------
    config : ThrustersConfig
    lam : float
        Length ratio L_to / L_from. [-]
    rho_ratio : float
        rho_to / rho_from. [-]
    """
    from posmoor.vessel.scaling import scale_vector

    rt = math.sqrt(lam)
    d = config.model_dump()
    d["allocation_sample_time"] *= rt
    d["thruster_sample_time"] *= rt
    d["demand_start"] *= rt
    d["demand_ramp"] *= rt
    for f in d["failures"]:
        f["time"] *= rt
        f["detection_delay"] *= rt
    if d["demand"] is not None:
        d["demand"] = scale_vector(d["demand"], lam, rho_ratio, 3.0).tolist()
    if d["thrust_sum_bound"] is not None:  # a force: x rr lam^3
        d["thrust_sum_bound"]["floor"] *= rho_ratio * lam**3
        if d["thrust_sum_bound"]["rate"] is not None:  # force per time: x rr lam^2.5
            d["thrust_sum_bound"]["rate"] *= rho_ratio * lam**2.5
        if d["thrust_sum_bound"]["max"] is not None:
            d["thrust_sum_bound"]["max"] *= rho_ratio * lam**3
    return ThrustersConfig.model_validate(d)
