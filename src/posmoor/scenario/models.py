"""Scenario configuration: pydantic models with units and ranges for every field.

A scenario is everything a run needs: vessel, environment, mooring, blocks, time stepping and
seed. Quantities are SI at the scenario's scale (full scale unless ``scale`` says otherwise);
keys ending in ``_deg`` are degrees. Environment directions are "going to", clockwise from
North (conventions.md).
"""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import BaseModel, ConfigDict, Field, model_validator

from posmoor.control.backstepping import BacksteppingConfig
from posmoor.control.config import ControlConfig
from posmoor.environment import spectra
from posmoor.environment.history import WeatherHistory
from posmoor.guidance.setpoint_chasing import SetpointChasingConfig
from posmoor.hil.config import HilConfig
from posmoor.navigation.config import ObserverConfig
from posmoor.sensors.config import SensorsConfig
from posmoor.supervision.config import DetectionConfig, SupervisorConfig
from posmoor.thrusters.config import ThrustersConfig

MIN_CHECKPOINT_STEPS = 500
"""Fewest plant steps between two checkpoints (each writes a part and the state; issue 12)."""
MIN_CHECKPOINT_WALL = 5.0
"""Shortest wall-clock time between two checkpoints [s]."""
HYDRO_TOLERANCE = 0.02
"""Largest relative difference of displacement and heave restoring, database vs vessel [-]."""
SEED_MAX = 2**63 - 1
"""Largest seed: results.nc stores it as a signed 64-bit integer."""

_CFG = ConfigDict(extra="forbid", allow_inf_nan=False, validate_assignment=True)

Direction = Annotated[
    float,
    Field(ge=-360.0, le=360.0, description="Going-to direction, clockwise from North [deg]"),
]


class _Model(BaseModel):
    model_config = _CFG


class GivenSea(_Model):
    """A deterministic sea given component by component (long-crested, waves.direction_deg).

    zeta(t) = sum_k amplitude_k cos(omega_k t + phase_k) at CO, e.g. the components fitted to
    a measured elevation by :func:`posmoor.tank.compare.reconstruct_waves` (deterministic
    reconstruction, DNV-RP-C205 sec. 3.3) for ``posmoor tank compare``.
    """

    omega: list[float] = Field(..., min_length=1, max_length=20000, description="[rad/s]")
    amplitude: list[float] = Field(..., min_length=1, max_length=20000, description="[m]")
    phase: list[float] = Field(
        ..., min_length=1, max_length=20000, description="Phase at t = 0 and CO [rad]"
    )

    @model_validator(mode="after")
    def _check(self) -> GivenSea:
        n = len(self.omega)
        for name in ("amplitude", "phase"):
            if len(getattr(self, name)) != n:
                raise ValueError(
                    f"waves.given.{name} has {len(getattr(self, name))} values, "
                    f"waves.given.omega {n}; allowed: one per component"
                )
        if min(self.omega) <= 0.0:
            raise ValueError(
                f"waves.given.omega = {min(self.omega)} rad/s: allowed: > 0 (no mean level)"
            )
        if min(self.amplitude) < 0.0:
            raise ValueError(f"waves.given.amplitude = {min(self.amplitude)} m: allowed: >= 0")
        return self


class Waves(_Model):
    """Irregular waves (thesis section 2.2.1, errata 1-6)."""

    spectrum: Literal["jonswap", "ittc", "pierson-moskowitz", "torsethaugen", "none"] = Field(
        "jonswap",
        description="Wave spectrum: DNV-RP-C205 JONSWAP, ITTC (gamma 3.3 only), "
        "Pierson-Moskowitz, Torsethaugen (two-peak), or none.",
    )
    hs: float = Field(5.0, ge=0.0, le=30.0, description="Significant wave height Hs [m]")
    tp: float = Field(10.0, gt=0.0, le=40.0, description="Peak period Tp [s]")
    gamma: float | None = Field(
        None,
        ge=spectra.GAMMA_MIN,
        le=spectra.GAMMA_MAX,
        description="JONSWAP peak enhancement [-] (jonswap only; ittc: 3.3 only); null: DNV rule",
    )
    direction_deg: Direction = Field(180.0, description="Mean going-to direction [deg]")
    spreading_s: float | None = Field(
        None, gt=0.0, le=100.0, description="cos-2s spreading exponent s [-]; null: long-crested"
    )
    n_components: int = Field(
        256, ge=1, le=20000, description="Number of harmonic components (one per bin) [-]"
    )
    omega_min: float | None = Field(
        None, gt=0.0, le=20.0, description="Lowest bin edge [rad/s]; null: from the spectrum"
    )
    omega_max: float | None = Field(
        None, gt=0.0, le=60.0, description="Highest bin edge [rad/s]; null: from the spectrum"
    )
    first_order: bool = Field(True, description="Apply first-order wave loads")
    second_order: bool = Field(True, description="Apply slow-drift loads (Newman)")
    slow_drift: Literal["newman", "full-qtf"] = Field(
        "newman",
        description="Slow-drift model when second_order: newman (O(N), from the database's "
        "mean drift, the fast default) or full-qtf (the O(N^2) difference-frequency sum of "
        "the full QTF of waves.qtf, long-crested seas at full scale only)",
    )
    qtf: str | None = Field(
        None,
        description="WAMIT .12d difference-frequency QTF file for slow_drift full-qtf (path "
        "relative to the working directory); its frequencies must cover the sea's components",
    )
    qtf_ulen: float = Field(
        1.0, gt=0.0, le=1000.0, description="WAMIT length scale ULEN of the waves.qtf file [m]"
    )
    given: GivenSea | None = Field(
        None,
        description="A deterministic sea given by its components (omega [rad/s], amplitude "
        "[m], phase [rad]) instead of a random realisation of the spectrum, going to "
        "direction_deg; spectrum, hs and tp then only describe it (hs: its Hm0); null: a "
        "realisation of the spectrum",
    )

    @model_validator(mode="after")
    def _check(self) -> Waves:
        if self.spectrum == "ittc" and self.gamma not in (None, 3.3):
            raise ValueError(
                f"waves.gamma = {self.gamma}: the ITTC form holds gamma 3.3 only (errata 2); "
                "use spectrum: jonswap for another gamma"
            )
        if self.gamma is not None and self.spectrum in ("pierson-moskowitz", "torsethaugen"):
            raise ValueError(
                f"waves.gamma = {self.gamma}: spectrum {self.spectrum} has no peak enhancement "
                "factor; allowed: null (or spectrum: jonswap)"
            )
        if self.spectrum != "none" and self.hs > 0:
            try:  # the spectrum code's own rules, so that what validates also runs
                spectra.make_spectrum(self.spectrum, self.hs, self.tp, self.gamma)
            except ValueError as err:
                raise ValueError(f"waves: {err}") from None
        if self.spectrum != "none" and self.hs > 0:
            # Breaking limit on steepness: Hs / (g Tp^2 / 2 pi) <= 1/15 (DNV-RP-C205 3.5.5.4).
            wavelength = 9.81 * self.tp**2 / (2 * 3.141592653589793)
            if self.hs / wavelength > 1 / 15.0:
                raise ValueError(
                    f"waves.tp = {self.tp} s with hs = {self.hs} m is steeper than the breaking "
                    f"limit (Hs/lambda_p = {self.hs / wavelength:.3f} > 1/15); "
                    f"tp must be at least {(self.hs * 15 * 2 * 3.14159265 / 9.81) ** 0.5:.2f} s"
                )
        if self.given is not None and (self.spectrum == "none" or self.hs <= 0):
            raise ValueError(
                f"waves.given with spectrum = {self.spectrum!r}, hs = {self.hs}: a given sea "
                "needs its description; allowed: a spectrum and hs > 0 (its Hm0)"
            )
        if self.given is not None and self.spreading_s is not None:
            raise ValueError(
                f"waves.spreading_s = {self.spreading_s} with waves.given: a given sea is "
                "long-crested; allowed: null"
            )
        if self.slow_drift == "full-qtf" and self.qtf is None:
            raise ValueError(
                "waves.slow_drift = 'full-qtf' needs waves.qtf: a WAMIT .12d file; allowed: "
                "a path, or slow_drift: newman"
            )
        if self.slow_drift == "full-qtf" and not self.second_order:
            raise ValueError(
                "waves.slow_drift = 'full-qtf' with waves.second_order = false: no slow drift "
                "to compute; allowed: second_order: true, or slow_drift: newman"
            )
        if self.slow_drift == "full-qtf" and self.spreading_s is not None:
            raise ValueError(
                f"waves.spreading_s = {self.spreading_s} with waves.slow_drift = 'full-qtf': "
                "a short-crested sea needs the bidirectional QTF, which is not read; allowed: "
                "null (long-crested), or slow_drift: newman"
            )
        if (
            self.omega_min is not None
            and self.omega_max is not None
            and self.omega_max <= self.omega_min
        ):
            raise ValueError(
                f"waves.omega_max = {self.omega_max} must exceed waves.omega_min = {self.omega_min}"
            )
        return self


class Wind(_Model):
    """Mean wind with gusts (NPD / ISO 19901-1 spectrum) and coefficient-table loads (eq. 2.11)."""

    speed: float = Field(
        0.0, ge=0.0, le=80.0, description="1-hour mean wind speed at 10 m above sea [m/s]"
    )
    direction_deg: Direction = Field(180.0, description="Going-to direction [deg]")
    gusts: bool = Field(True, description="Add gusts from the NPD (ISO 19901-1) spectrum")
    gust_sum: Literal["direct", "rotation"] = Field(
        "direct",
        description="Gust harmonics summed directly, or by phasor rotation (same realisation "
        "to round-off, 20x faster; posmoor.environment.wind.wind_speed_series)",
    )


class Current(_Model):
    """Uniform current acting through the relative velocity (thesis eq. 2.12)."""

    speed: float = Field(0.0, ge=0.0, le=5.0, description="Current speed [m/s]")
    direction_deg: Direction = Field(180.0, description="Going-to direction [deg]")


class HorizontalPeriods(_Model):
    surge: float = Field(gt=0.0, le=10000.0, description="Moored surge period [s]")
    sway: float = Field(gt=0.0, le=10000.0, description="Moored sway period [s]")
    yaw: float = Field(gt=0.0, le=10000.0, description="Moored yaw period [s]")


class LineFailure(_Model):
    """A line that breaks during the run: at a time, or when its fairlead tension passes a limit."""

    line: int = Field(ge=1, le=100, description="Line number (1-based, as in reports) [-]")
    time: float | None = Field(None, ge=0.0, description="Break at this time [s]")
    tension: float | None = Field(
        None, gt=0.0, description="Break when the fairlead tension exceeds this [N]"
    )

    @model_validator(mode="after")
    def _check(self) -> LineFailure:
        if self.time is None and self.tension is None:
            raise ValueError(
                f"mooring.failures: line {self.line} needs a time [s] or a tension [N] at which "
                "it breaks"
            )
        return self


class Mooring(_Model):
    """The plant's mooring slot.

    ``linear``: tau = -J^T(psi) G_mo eta - D_mo nu (thesis eq. 2.22), with G_mo from
    ``natural_periods``, ``stiffness`` or, with a ``layout``, the layout's analytic stiffness at
    rest. ``quasi-static``: the layout's elastic catenaries evaluated at every RK4 stage.
    ``dynamic``: the layout's lines as lumped-mass cables (thesis eq. 2.13-2.20), coupled to
    the rig every step.
    """

    type: Literal["linear", "quasi-static", "dynamic", "none"] = Field(
        "linear",
        description="Mooring model: linear, quasi-static (catenary lines), dynamic "
        "(lumped-mass lines) or none",
    )
    layout: str | None = Field(
        None, description="Built-in layout (north-sea, thesis) or a layout YAML path"
    )
    fairlead_z: float | None = Field(
        None,
        ge=-50.0,
        le=100.0,
        description="Override the layout's fairlead depth below the waterline [m]",
    )
    natural_periods: HorizontalPeriods | None = Field(
        None, description="Tune G_mo (surge, sway, yaw diagonal) to these moored periods [s]"
    )
    stiffness: list[float] | list[list[float]] | None = Field(
        None,
        description="G_mo as 6 diagonal entries or a 6x6 matrix [N/m, N, N m/rad]; "
        "diagonal >= 0 unless allow_unphysical",
    )
    damping: list[float] | None = Field(
        None,
        description="D_mo as 6 diagonal entries [N s/m, N m s/rad]; >= 0 unless allow_unphysical",
    )
    allow_unphysical: bool = Field(
        False,
        description="Accept negative mooring stiffness or damping (energy-feeding lines), "
        "e.g. for a stability study; false: refuse them",
    )
    failures: list[LineFailure] = Field(
        default_factory=list, description="Lines that break during the run"
    )
    quasi_static: Literal["exact", "table"] = Field(
        "exact",
        description="Quasi-static lines solved exactly at every RK4 stage, or interpolated in "
        "precomputed catenary tables (posmoor.mooring.table; H, V within 3e-5 of the tension)",
    )
    segments: int = Field(
        20, ge=2, le=500, description="Segments per line of the dynamic (lumped-mass) model [-]"
    )

    @model_validator(mode="after")
    def _check(self) -> Mooring:
        given = [
            n for n in ("natural_periods", "stiffness", "layout") if getattr(self, n) is not None
        ]
        if self.type == "linear":
            if not given:
                raise ValueError(
                    "mooring: a linear mooring needs natural_periods, stiffness or a layout"
                )
            if len(given) > 1:
                raise ValueError(f"mooring: give one of {', '.join(given)}, not several")
            if self.stiffness is not None:
                s = self.stiffness
                ok = (len(s) == 6 and all(isinstance(v, float | int) for v in s)) or (
                    len(s) == 6 and all(isinstance(r, list) and len(r) == 6 for r in s)
                )
                if not ok:
                    raise ValueError("mooring.stiffness: give 6 numbers or a 6x6 matrix")
        if self.type in ("quasi-static", "dynamic") and self.layout is None:
            raise ValueError(
                f"mooring.layout: a {self.type} mooring needs a layout "
                "(north-sea, thesis or a YAML path)"
            )
        if self.failures and self.type not in ("quasi-static", "dynamic"):
            raise ValueError(
                "mooring.failures: lines can only break in a quasi-static or dynamic mooring"
            )
        if self.damping is not None and len(self.damping) != 6:
            raise ValueError(f"mooring.damping: {len(self.damping)} entries given, 6 allowed")
        if not self.allow_unphysical:
            if self.damping is not None and min(self.damping) < 0:
                i = min(range(6), key=lambda j: self.damping[j])
                raise ValueError(
                    f"mooring.damping[{i + 1}] = {self.damping[i]}: negative damping feeds "
                    "energy into the motion; allowed: >= 0 (or mooring.allow_unphysical: true)"
                )
            diag = _stiffness_diagonal(self.stiffness)
            if diag and min(diag) < 0:
                i = min(range(6), key=lambda j: diag[j])
                raise ValueError(
                    f"mooring.stiffness: diagonal entry {i + 1} = {diag[i]} is negative (the "
                    "lines would push the rig away); allowed: >= 0 (or mooring.allow_unphysical: "
                    "true)"
                )
        return self


def _stiffness_diagonal(s) -> list[float]:
    if s is None or len(s) != 6:
        return []
    if all(isinstance(v, float | int) for v in s):
        return [float(v) for v in s]
    if all(isinstance(r, list) and len(r) == 6 for r in s):
        return [float(s[i][i]) for i in range(6)]
    return []


class Initial(_Model):
    """Initial state: the static equilibrium under the mean loads, or a given state.

    ``mode`` null (the default) is ``equilibrium`` unless the scenario gives a non-zero
    ``position``, ``angles_deg`` or ``velocity``, which it then keeps (``given``); a release at
    rest from the origin needs ``mode: given``.
    """

    mode: Literal["equilibrium", "given"] | None = Field(
        None,
        description="equilibrium: start at rest at the static equilibrium under the mean "
        "wind, current and wave drift (earth-fixed) with the mooring and, with a holding "
        "controller, the mean thrust at the setpoint; position, angles_deg and velocity are "
        "then not used. given: start from position, angles_deg and velocity (zeros: released "
        "at the origin with the loads on). null: given when any of the three is non-zero, "
        "else equilibrium",
    )
    position: list[float] = Field(
        [0.0, 0.0, 0.0], min_length=3, max_length=3, description="[x, y, z] NED [m]"
    )
    angles_deg: list[float] = Field(
        [0.0, 0.0, 0.0], min_length=3, max_length=3, description="[roll, pitch, yaw] [deg]"
    )
    velocity: list[float] = Field(
        [0.0] * 6, min_length=6, max_length=6, description="nu = [u, v, w, p, q, r] [m/s, rad/s]"
    )

    @property
    def resolved_mode(self) -> str:
        """``equilibrium`` or ``given`` (see ``mode``)."""
        if self.mode is not None:
            return self.mode
        # by value, not by which keys were written: a dumped and re-read scenario (scaled,
        # overridden, stored in results.nc) starts the same way
        moved = any(v != 0.0 for v in (*self.position, *self.angles_deg, *self.velocity))
        return "given" if moved else "equilibrium"

    @model_validator(mode="after")
    def _check_mode(self) -> Initial:
        if self.mode == "equilibrium":
            for name in ("position", "angles_deg", "velocity"):
                if any(v != 0.0 for v in getattr(self, name)):
                    raise ValueError(
                        f"initial.{name} = {getattr(self, name)} is not used with "
                        "initial.mode = 'equilibrium' (the start is solved); allowed: drop it, "
                        "or set initial.mode: given"
                    )
        return self


class Output(_Model):
    interval: float | None = Field(
        None, gt=0.0, description="Results sample interval [s] (a multiple of dt); null: dt"
    )
    checkpoint_interval: float = Field(
        1800.0,
        gt=0.0,
        description="Simulated time between checkpoints [s]; at least "
        f"{MIN_CHECKPOINT_STEPS} steps of dt (each checkpoint appends the new rows and the "
        "run's state to OUTPUT/checkpoint, from which posmoor run --resume continues)",
    )
    checkpoint_wall_interval: float = Field(
        60.0,
        ge=MIN_CHECKPOINT_WALL,
        le=86400.0,
        description="Wall-clock time between checkpoints [s] (besides checkpoint_interval): "
        "a killed run loses at most this much work",
    )


class Scenario(_Model):
    """A posmoor run: vessel, environment, mooring, time stepping and seed."""

    name: str = Field("unnamed", description="Scenario name")
    description: str = Field("", description="Free text")
    vessel: str = Field("cyberrig1", description="Built-in vessel name or path to a vessel YAML")
    hydro: str | None = Field(
        None, description="Hydrodynamic database (built-in name or NetCDF path); null: vessel's"
    )
    hydro_consistency: Literal["error", "warn"] = Field(
        "error",
        description="A database whose displacement or waterplane area (heave restoring) "
        f"differs from the vessel's by more than {100 * HYDRO_TOLERANCE:g} %: error (refuse) "
        "or warn; in a file also written hydro: {database: NAME, consistency: warn}",
    )
    hydro_radiation: Literal["memory", "constant"] | None = Field(
        None,
        description="Radiation loads of the plant: memory (Cummins' equation: infinite-"
        "frequency added mass plus the database's fitted state-space fluid memory, from "
        "posmoor hydro fit-radiation; slow motions keep the database's low-frequency added "
        "mass) or constant (the vessel's constant added mass M_A, no memory); null: memory "
        "when the database has a radiation fit, constant otherwise (the built-in cyberrig1 "
        "database has none); in a file also written hydro: {database: NAME, radiation: memory}",
    )
    scale: float = Field(
        1.0,
        ge=1.0,
        le=1000.0,
        description="Froude scale lambda of this scenario (1 full scale, 100 for 1:100); the "
        "vessel and its database are scaled to it",
    )
    water_density: float = Field(1025.0, gt=900.0, le=1100.0, description="[kg/m^3]")
    air_density: float = Field(1.226, gt=0.5, le=2.0, description="[kg/m^3]")
    water_depth: float = Field(200.0, gt=0.0, le=12000.0, description="Water depth [m]")
    duration: float = Field(10800.0, gt=0.0, le=30 * 86400.0, description="Simulated time [s]")
    dt: float = Field(0.2, gt=0.0, le=60.0, description="Plant integration step (RK4) [s]")
    startup: float | None = Field(
        None,
        ge=0.0,
        description="Start-up at the head of the record: recorded, but excluded from every "
        "statistic, summary and extreme [s]; null: 3 periods of the slowest moored mode "
        "(surge, sway or yaw), at most half the duration",
    )
    ramp: float | None = Field(
        None,
        ge=0.0,
        description="Ramp time of the dynamic loads (first-order waves, slow-drift "
        "fluctuation about the mean drift, gusts about the mean wind), a half-cosine from 0 "
        "to 1; the mean loads are on from t = 0 [s]; null: with an equilibrium start, one "
        "period of the slowest moored mode (surge, sway or yaw), at most the start-up; with "
        "a given initial state 0 (no ramp). It must not exceed the start-up",
    )
    seed: int = Field(
        1, ge=0, le=SEED_MAX, description="Seed of every random source (conventions.md) [-]"
    )
    waves: Waves = Field(default_factory=Waves, description="Irregular waves")
    wind: Wind = Field(default_factory=Wind, description="Wind")
    current: Current = Field(default_factory=Current, description="Current")
    weather: WeatherHistory | None = Field(
        None,
        description="Weather as a time history (Hs, Tp, gamma, wind and current at given "
        "times, interpolated linearly; slowly varying amplitudes of the waves' components); "
        "null: stationary weather",
    )
    mooring: Mooring = Field(
        default_factory=lambda: Mooring(
            natural_periods=HorizontalPeriods(surge=166.4, sway=157.6, yaw=139.2)
        ),
        description="Mooring model in the plant's mooring slot",
    )
    initial: Initial = Field(default_factory=Initial, description="Initial state")
    output: Output = Field(default_factory=Output, description="Results sampling")
    sensors: SensorsConfig | None = Field(
        None, description="Sensors in the loop: position reference, gyros, wind; null: none"
    )
    observer: ObserverConfig | None = Field(
        None, description="Navigation: passive observer or EKF on the sensors; null: none"
    )
    control: ControlConfig | None = Field(
        None,
        description="Guidance and control: mode passive | pid | pid+rpd | dp, reference "
        "model, PID, roll-pitch damping, wind feed-forward; null: passive",
    )
    setpoint_chasing: SetpointChasingConfig | None = Field(
        None,
        description="Reliability-based setpoint chasing (eq. 3.45-3.50) feeding the "
        "reference model; null: fixed setpoint",
    )
    backstepping: BacksteppingConfig | None = Field(
        None, description="Settings of control.mode backstepping (eq. 3.53-3.54); null: defaults"
    )
    thrusters: ThrustersConfig | None = Field(
        None,
        description="Thruster assistance: allocation and thruster dynamics in the loop; "
        "null: no thrusters",
    )
    hil: HilConfig | None = Field(
        None,
        description="Hardware in the loop: NMEA 0183 output, external thruster commands with "
        "a watchdog, pacing (docs/hil-and-fmu.md); null: none",
    )
    detection: DetectionConfig | None = Field(
        None,
        description="Estimators and fault detectors as blocks (offset, mean load, tension "
        "margins, line break from load cells); null: none (a supervisor alone gets the "
        "defaults)",
    )
    supervisor: SupervisorConfig | None = Field(
        None,
        description="Mode supervisor of hybrid position mooring: rules on estimated "
        "signals choose passive, damping, positioning, reliability or dp-assist; null: the "
        "fixed control.mode",
    )

    @model_validator(mode="after")
    def _check(self) -> Scenario:
        if self.dt > self.duration:
            raise ValueError(f"dt = {self.dt} s is longer than duration = {self.duration} s")
        if self.startup is not None and self.startup >= self.duration:
            raise ValueError(
                f"startup = {self.startup} s leaves no record to analyse: it must be shorter "
                f"than duration = {self.duration} s"
            )
        if self.ramp is not None and self.ramp >= self.duration:
            raise ValueError(
                f"ramp = {self.ramp} s: the dynamic loads must be on before the end; allowed: "
                f"shorter than duration = {self.duration} s"
            )
        if self.ramp is not None and self.startup is not None and self.ramp > self.startup:
            raise ValueError(
                f"ramp = {self.ramp} s is longer than startup = {self.startup} s: the "
                "statistics would include the ramp; allowed: ramp <= startup"
            )
        if self.setpoint_chasing is not None or (
            self.control is not None and self.control.mode == "backstepping"
        ):
            if self.mooring.type not in ("quasi-static", "dynamic"):
                raise ValueError(
                    "setpoint_chasing / control.mode backstepping need mooring "
                    "lines (mooring.type quasi-static or dynamic) for the line "
                    "reliability indices"
                )
        if self.control is not None:
            if self.control.mode == "dp" and self.mooring.type != "none":
                raise ValueError(
                    "control.mode = 'dp' is the no-lines reference: set mooring.type: none"
                )
            if self.control.sample_time is not None:
                k = self.control.sample_time / self.dt
                if abs(k - round(k)) > 1e-9 or round(k) < 1:
                    raise ValueError(
                        f"control.sample_time = {self.control.sample_time} s must "
                        f"be a whole multiple of dt = {self.dt} s"
                    )
        if self.supervisor is not None:
            if self.control is None or self.control.mode not in ("pid", "pid+rpd"):
                mode = None if self.control is None else self.control.mode
                raise ValueError(
                    f"supervisor: needs the positioning law it switches in: control.mode = "
                    f"{mode!r}; allowed: 'pid' or 'pid+rpd'"
                )
            ts = self.control.sample_time if self.control.sample_time is not None else self.dt
            self.supervisor.check_sample_time(ts)
        if self.weather is not None:
            k = self.weather.update_interval / self.dt
            if abs(k - round(k)) > 1e-9 or round(k) < 1:
                raise ValueError(
                    f"weather.update_interval = {self.weather.update_interval} s must be a "
                    f"whole multiple of dt = {self.dt} s"
                )
            wave_keys = [k for k in ("hs", "tp", "gamma") if getattr(self.weather, k)]
            if wave_keys and (self.waves.spectrum == "none" or self.waves.hs <= 0):
                raise ValueError(
                    f"weather.{wave_keys[0]}: a wave history needs waves in the plant "
                    "(waves.spectrum other than none and waves.hs > 0: they fix the "
                    "components whose amplitudes follow the history)"
                )
            if self.weather.gamma is not None and self.waves.spectrum != "jonswap":
                raise ValueError(
                    f"weather.gamma: spectrum {self.waves.spectrum} takes no peak enhancement "
                    "factor; allowed: waves.spectrum jonswap or no weather.gamma"
                )
        if self.output.checkpoint_interval < MIN_CHECKPOINT_STEPS * self.dt and (
            self.output.checkpoint_interval < self.duration
        ):
            raise ValueError(
                f"output.checkpoint_interval = {self.output.checkpoint_interval} s: each "
                f"checkpoint writes the run's state; allowed: >= {MIN_CHECKPOINT_STEPS} steps "
                f"({MIN_CHECKPOINT_STEPS * self.dt:.6g} s with dt = {self.dt} s) or >= duration"
            )
        if self.output.interval is not None:
            k = self.output.interval / self.dt
            if abs(k - round(k)) > 1e-9 or round(k) < 1:
                raise ValueError(
                    f"output.interval = {self.output.interval} s must be a whole multiple of "
                    f"dt = {self.dt} s"
                )
        return self
