"""The simulation engine: the one place that wires environment, plant and the discrete blocks.

Block diagram (thesis Fig. 3.1): environment -> plant (vessel, mooring, thrusters) -> sensors
-> navigation -> guidance -> control -> allocation -> thrusters -> plant. The continuous plant
is integrated by a compiled RK4 loop (:mod:`posmoor.simulation.kernel`); discrete blocks run
in Python at their own sample times and hand the plant a thrust vector that is held between
their updates (zero-order hold).
"""

from __future__ import annotations

import time as _time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from posmoor import __version__
from posmoor.constants import DOF_NAMES
from posmoor.mooring.system import spread_force_kernel
from posmoor.simulation import kernel as K
from posmoor.simulation.bus import Block, Signal, rng_for  # noqa: F401  (re-exported)

if TYPE_CHECKING:
    from posmoor.scenario.models import Scenario


def __getattr__(name):
    # ScenarioError is imported lazily: the scenario schema imports block configurations whose
    # modules import this engine's bus
    if name == "ScenarioError":
        from posmoor.scenario.loader import ScenarioError

        return ScenarioError
    raise AttributeError(name)


def _scenario_error(problems, source):
    from posmoor.scenario.loader import ScenarioError

    return ScenarioError(problems, source)


Array = NDArray[np.float64]

STATE_NAMES = tuple(f"eta.{d}" for d in DOF_NAMES) + tuple(f"nu.{d}" for d in DOF_NAMES)


class SimulationDiverged(RuntimeError):
    """The plant state left its physical bounds or became non-finite."""


@dataclass
class Plant:
    """The packed, numeric plant model the kernel integrates (built by :func:`build_plant`)."""

    mats: Array
    MA_sym: Array
    sc: Array
    waves: object
    omega: Array
    amp: Array
    phase: Array
    direction: Array
    cosb: Array
    sinb: Array
    kappa: Array
    headings: Array
    Xre: Array
    Xim: Array
    Dr: Array
    wind_angles: Array
    wind_C: Array
    wind_half: Array
    vessel: object
    mooring: object
    hydro: object
    natural_periods: dict = field(default_factory=dict)
    mooring_system: object = None
    ml: tuple = ()
    wave_spectrum: tuple | None = None
    bound: Array = field(default_factory=lambda: np.full(12, np.inf))


def _natural_periods(M: Array, Gt: Array) -> dict:
    """Undamped periods of the coupled linear system M x'' + Gt x = 0, by dominant DOF [s].

    DOFs without restoring (free surge, sway, yaw) get ``inf``.
    """
    from posmoor.vessel.calibrate import natural_modes

    modes = natural_modes(M, Gt)
    return {
        name: (modes[i].period if i in modes else float("inf")) for i, name in enumerate(DOF_NAMES)
    }


def wave_band(sc: Scenario, db) -> tuple[float, float]:
    """Frequency band of the wave components [rad/s].

    ``waves.omega_min`` / ``omega_max`` when given; otherwise the band holding all but 0.5 % of
    the spectrum's energy (:func:`posmoor.environment.waves.default_frequency_range`), kept
    inside the database's frequencies (components it cannot load would be wasted).
    """
    from posmoor.environment import spectra
    from posmoor.environment import waves as wv

    Sfun = spectra.make_spectrum(sc.waves.spectrum, sc.waves.hs, sc.waves.tp, sc.waves.gamma)
    wmin, wmax = wv.default_frequency_range(Sfun, sc.waves.hs, sc.waves.tp)
    if db is not None:
        wmin, wmax = max(wmin, float(db.omega.min())), min(wmax, float(db.omega.max()))
    return (sc.waves.omega_min or wmin, sc.waves.omega_max or wmax)


def resolve_vessel_and_database(sc: Scenario):
    """The scenario's vessel and hydrodynamic database, at the scenario's scale and density.

    Raises :class:`ScenarioError` naming ``vessel`` or ``hydro`` when they cannot be loaded.
    """
    from posmoor.hydro import load_database
    from posmoor.vessel.io import load_vessel
    from posmoor.vessel.scaling import scale_hydro, scale_vessel

    try:
        vessel = load_vessel(sc.vessel)
    except (ValueError, FileNotFoundError, OSError) as err:
        raise _scenario_error([f"vessel = {sc.vessel!r}: {err}"], sc.name) from None
    # lam = L_to / L_from
    lam = vessel.scale / sc.scale
    if lam != 1.0 or vessel.rho != sc.water_density:
        vessel = scale_vessel(vessel, lam, sc.water_density)
    hydro_name = sc.hydro or vessel.hydro
    db = None
    if hydro_name and (sc.waves.spectrum != "none" and sc.waves.hs > 0):
        try:
            db = load_database(hydro_name)
        except (ValueError, FileNotFoundError, OSError) as err:
            raise _scenario_error([f"hydro = {hydro_name!r}: {err}"], sc.name) from None
        db_scale = float(db.attrs.get("scale", 1.0))
        if db_scale / sc.scale != 1.0 or db.rho != sc.water_density:
            db = scale_hydro(db, db_scale / sc.scale, sc.water_density)
    return vessel, db


def build_plant(sc: Scenario, n_steps: int) -> Plant:
    """Resolve the scenario's vessel, database, environment and mooring into a :class:`Plant`.

    Raises :class:`ScenarioError` naming the field for problems that need the vessel
    (missing vessel file, time step too long for the natural periods, ...).
    """
    from posmoor.environment import spectra
    from posmoor.environment import waves as wv
    from posmoor.environment import wind as wd
    from posmoor.hydro.loads import build_wave_load_tables
    from posmoor.mooring.linear import LinearMooring, stiffness_for_periods

    problems: list[str] = []
    vessel, db = resolve_vessel_and_database(sc)
    M = vessel.M_RB + vessel.M_A
    # Mooring slot.
    system = None
    D_mo = np.diag(sc.mooring.damping) if sc.mooring.damping else np.zeros((6, 6))
    if sc.mooring.layout is not None:
        system = _load_layout(sc)
        if any(f.line > system.n_lines for f in sc.mooring.failures):
            bad = max(f.line for f in sc.mooring.failures)
            raise _scenario_error(
                [
                    f"mooring.failures: line {bad} does not exist; the layout "
                    f"'{sc.mooring.layout}' has lines 1..{system.n_lines}"
                ],
                sc.name,
            )
    if sc.mooring.type == "linear":
        if sc.mooring.natural_periods is not None:
            G_mo = stiffness_for_periods(M, vessel.G, sc.mooring.natural_periods.model_dump())
        elif sc.mooring.stiffness is not None:
            s = np.asarray(sc.mooring.stiffness, dtype=float)
            G_mo = np.diag(s) if s.ndim == 1 else s
        else:  # the layout linearised at rest (thesis eq. 2.22-2.23)
            G_mo = system.linearised().G_mo
        mooring = LinearMooring(G_mo, D_mo)
        G_kernel = G_mo
    elif sc.mooring.type in ("quasi-static", "dynamic"):
        # the plant uses the lines; the linearisation is kept for analysis and control design
        G_mo = system.linearised().G_mo
        mooring = LinearMooring(G_mo, D_mo)
        G_kernel = np.zeros((6, 6))
    else:
        G_mo = np.zeros((6, 6))
        G_kernel = G_mo
        mooring = None
    periods = _natural_periods(M, vessel.G + G_mo)
    finite = [T for T in periods.values() if np.isfinite(T)]
    if finite and sc.dt > min(finite) / 10:
        dof = min((T, d) for d, T in periods.items())[1]
        problems.append(
            f"dt = {sc.dt} s: longer than a tenth of the shortest natural period "
            f"({dof} {min(finite):.2f} s); allowed: dt <= {min(finite) / 10:.3g} s"
        )

    # Waves.
    wave_spectrum = None
    rng_w = rng_for(sc.seed, "waves")
    if sc.waves.spectrum != "none" and sc.waves.hs > 0 and db is not None:
        Sfun = spectra.make_spectrum(sc.waves.spectrum, sc.waves.hs, sc.waves.tp, sc.waves.gamma)
        wmin, wmax = wave_band(sc, db)
        comps = wv.realise_waves(
            Sfun,
            sc.waves.n_components,
            wmin,
            wmax,
            np.deg2rad(sc.waves.direction_deg),
            rng_w,
            spreading_s=sc.waves.spreading_s,
            water_depth=sc.water_depth,
        )
        if 2 * np.pi / wmax < 6 * sc.dt:
            problems.append(
                f"dt = {sc.dt} s: the shortest wave component ({2 * np.pi / wmax:.2f} s) gets "
                f"fewer than 6 steps per period; allowed: dt <= {2 * np.pi / wmax / 6:.3g} s "
                "(or lower waves.omega_max)"
            )
        tables = build_wave_load_tables(db, comps)
        wg = np.linspace(wmin, wmax, 400)
        wave_spectrum = (wg, Sfun(wg))
        arrays = (
            comps.omega,
            comps.amplitude,
            comps.phase,
            comps.direction,
            comps.wavenumber,
            tables.headings,
            tables.Xre,
            tables.Xim,
            tables.D,
        )
    else:
        comps = None
        z = np.zeros(0)
        arrays = (
            z,
            z,
            z,
            z,
            z,
            np.zeros(1),
            np.zeros((0, 1, 6)),
            np.zeros((0, 1, 6)),
            np.zeros((0, 1, 6)),
        )
    if problems:
        raise _scenario_error(problems, sc.name)

    # Wind: the NPD spectrum is a full-scale model, so a model-scale run Froude-scales a
    # full-scale gust record (time and speed by sqrt(lambda)): runs stay Froude-similar.
    t_half = np.arange(2 * n_steps + 3) * (0.5 * sc.dt)
    wind_on = sc.wind.speed > 0 and vessel.wind is not None
    if wind_on and sc.wind.gusts:
        r = np.sqrt(sc.scale)
        wind_half = (
            wd.wind_speed_series(t_half * r, sc.wind.speed * r, rng_for(sc.seed, "wind")) / r
        )
    else:
        wind_half = np.full(t_half.size, sc.wind.speed)
    if vessel.wind is not None:
        coef = wd.load_wind_coefficients(vessel.wind.coefficients)
        wind_angles = np.ascontiguousarray(coef["angle"], dtype=float)
        wind_C = np.ascontiguousarray(coef["C"], dtype=float)
        wa = vessel.wind
        wpar = (
            wa.frontal_area,
            wa.lateral_area,
            wa.frontal_height,
            wa.lateral_height,
            wa.length_overall,
        )
    else:
        wind_angles = np.array([0.0, 2 * np.pi])
        wind_C = np.zeros((6, 2))
        wpar = (0.0, 0.0, 0.0, 0.0, 0.0)

    mats = np.zeros((K.N_MATS, 6, 6))
    mats[K.I_MINV] = np.linalg.inv(M)
    mats[K.I_MRB] = vessel.M_RB
    mats[K.I_MA] = vessel.M_A
    mats[K.I_DL] = vessel.D_L
    mats[K.I_DQ] = vessel.D_Q
    mats[K.I_G] = vessel.G
    mats[K.I_GMO] = G_kernel
    mats[K.I_DMO] = D_mo
    scal = np.zeros(K.N_SC)
    scal[K.S_WIND_DIR] = np.deg2rad(sc.wind.direction_deg)
    scal[K.S_AF : K.S_LOA + 1] = wpar
    scal[K.S_RHO_AIR] = sc.air_density
    scal[K.S_CUR_SPEED] = sc.current.speed
    scal[K.S_CUR_DIR] = np.deg2rad(sc.current.direction_deg)
    scal[K.S_FIRST] = float(sc.waves.first_order and comps is not None)
    scal[K.S_SECOND] = float(sc.waves.second_order and comps is not None)
    scal[K.S_WIND_ON] = float(wind_on)
    qs = sc.mooring.type == "quasi-static"
    scal[K.S_QS] = float(qs)
    if qs:
        brk = np.full(system.n_lines, np.inf)
        for f in sc.mooring.failures:
            if f.tension is not None:
                brk[f.line - 1] = f.tension
        ballast = np.zeros(6)
        ballast[2:5] = -system.rest_load()[2:5]
        ml = K.mooring_lines(system.kernel_arrays(), brk, ballast)
    else:
        ml = K.mooring_lines(None)
    c = np.ascontiguousarray
    # Bounds beyond which the run is declared diverged: far outside any moored or DP state.
    L = 1.0 / sc.scale
    bound = np.array(
        [
            5e4 * L,
            5e4 * L,
            1e3 * L,
            1.2,
            1.2,
            1e3,
            1e2 * L**0.5,
            1e2 * L**0.5,
            1e2 * L**0.5,
            10 / L**0.5,
            10 / L**0.5,
            10 / L**0.5,
        ]
    )
    return Plant(
        mats=mats,
        MA_sym=0.5 * (vessel.M_A + vessel.M_A.T),
        sc=scal,
        waves=comps,
        omega=c(arrays[0]),
        amp=c(arrays[1]),
        phase=c(arrays[2]),
        direction=c(arrays[3]),
        cosb=np.cos(arrays[3]),
        sinb=np.sin(arrays[3]),
        kappa=c(arrays[4]),
        headings=c(arrays[5]),
        Xre=c(arrays[6]),
        Xim=c(arrays[7]),
        Dr=c(arrays[8]),
        wind_angles=wind_angles,
        wind_C=wind_C,
        wind_half=c(wind_half),
        vessel=vessel,
        mooring=mooring,
        hydro=db,
        natural_periods=periods,
        wave_spectrum=wave_spectrum,
        bound=bound,
        mooring_system=system,
        ml=ml,
    )


def _load_layout(sc: Scenario):
    """The scenario's mooring layout as a MooringSystem, or a ScenarioError naming the field."""
    from posmoor.mooring.layouts import load_layout

    if sc.scale != 1.0:
        raise _scenario_error(
            [
                "mooring.layout: catenary layouts are defined at full scale; use "
                "scale: 1 (model-scale lines are not supported yet)"
            ],
            sc.name,
        )
    over = {} if sc.mooring.fairlead_z is None else {"fairlead_z": sc.mooring.fairlead_z}
    try:
        return load_layout(sc.mooring.layout, **over)
    except (ValueError, FileNotFoundError, OSError) as err:
        raise _scenario_error([f"mooring.layout = {sc.mooring.layout!r}: {err}"], sc.name) from None


def _diagnose(sc: Scenario, plant: Plant, x_good: Array, x_try_t: float) -> str:
    """Explain a divergence: which state, when, and the likely cause."""
    ratio = np.abs(x_good) / plant.bound
    i = int(np.argmax(np.where(np.isfinite(ratio), ratio, np.inf)))
    finite = [T for T in plant.natural_periods.values() if np.isfinite(T)]
    causes = []
    # An unstable linearised plant explains most divergences: find its growing mode.
    v = plant.vessel
    Kt = v.G + (plant.mooring.G_mo if plant.mooring is not None else 0.0)
    Dt = v.D_L + (plant.mooring.D_mo if plant.mooring is not None else 0.0)
    Minv = np.linalg.inv(v.M_RB + v.M_A)
    A = np.block([[np.zeros((6, 6)), np.eye(6)], [-Minv @ Kt, -Minv @ Dt]])
    lam, vec = np.linalg.eig(A)
    j = int(np.argmax(lam.real))
    if lam[j].real > 1e-9:
        shape = np.abs(vec[:6, j]) * np.sqrt(np.abs(np.diag(Kt)) + np.abs(np.diag(Dt)) + 1e-30)
        dof = DOF_NAMES[int(np.argmax(shape))]
        causes.append(
            f"the linearised plant is unstable in a mode dominated by {dof} "
            f"(growth time {1 / lam[j].real:.3g} s): negative stiffness or damping "
            "(check mooring.stiffness, mooring.damping, control gains)"
        )
    if finite and sc.dt > min(finite) / 20:
        causes.append(
            f"the time step dt = {sc.dt} s is coarse for the shortest natural "
            f"period {min(finite):.2f} s"
        )
    if not causes and (abs(x_good[3]) > 0.5 or abs(x_good[4]) > 0.5):
        causes.append(
            "roll or pitch beyond 30 degrees: hydrostatic restoring too weak or "
            "overturning loads (wind areas, heel moment)"
        )
    if not causes:
        causes.append(
            "loads or control gains that feed energy into the motion (unstable "
            "closed loop, negative damping or stiffness)"
        )
    return (
        f"simulation diverged at t = {x_try_t:.2f} s: state {STATE_NAMES[i]} = "
        f"{x_good[i]:.4g} (bound {plant.bound[i]:.3g}); likely cause: " + "; ".join(causes)
    )


def scenario_blocks(scenario: Scenario, plant: Plant) -> list:
    """The control-system blocks a scenario asks for, in the order of thesis Fig. 3.1.

    sensors -> navigation -> guidance -> control -> allocation -> thrusters. Each section of
    the scenario that is present and enabled adds its blocks; configuration errors that need
    the plant (a thruster that does not exist, ...) become a :class:`ScenarioError`.
    """
    blocks: list = []
    try:
        if scenario.sensors is not None or scenario.observer is not None:
            from posmoor.navigation.blocks import build_blocks as navigation_blocks
            from posmoor.navigation.config import ObserverConfig
            from posmoor.sensors.config import SensorsConfig

            blocks += navigation_blocks(
                scenario.sensors or SensorsConfig(),
                scenario.observer or ObserverConfig(kind="none"),
                scenario,
                plant,
            )
        th = scenario.thrusters
        ctl = scenario.control
        if scenario.setpoint_chasing is not None:
            from posmoor.guidance import setpoint_chasing as spc

            spc.validate(scenario.setpoint_chasing, scenario)  # window vs the sea state
            blocks.append(spc.SetpointChasingBlock(scenario.setpoint_chasing, plant.mooring_system))
        if ctl is not None and ctl.mode != "passive":
            from posmoor.control.blocks import IdealActuator
            from posmoor.control.blocks import build_blocks as control_blocks

            if ctl.mode == "backstepping":
                from posmoor.control.backstepping import (
                    BacksteppingBlock,
                    BacksteppingConfig,
                )
                from posmoor.control.backstepping import validate as validate_backstepping

                validate_backstepping(scenario.backstepping or BacksteppingConfig(), scenario)

                # the reference model and the actuator design of a PID set-up; the law
                # itself replaces the PID
                cb = control_blocks(ctl.model_copy(update={"mode": "pid"}), scenario, plant)
                design = cb[-1].design
                cb[-1] = BacksteppingBlock(
                    scenario.backstepping or BacksteppingConfig(), plant.mooring_system
                )
            else:
                cb = control_blocks(ctl, scenario, plant)
                design = cb[-1].design
            blocks += cb
            if th is None or not th.enabled:
                # no thrusters configured: the demand is delivered exactly (an ideal actuator)
                blocks.append(IdealActuator(design.sample_time, design.l_z))
        if th is not None and th.enabled:
            from posmoor.thrusters.blocks import build_blocks as thruster_blocks

            blocks += thruster_blocks(th, scenario, plant)
    except ValueError as err:
        raise _scenario_error([str(err)], scenario.name) from None
    return blocks


class Simulation:
    """A run of one scenario: builds the plant once, then :meth:`run` integrates it.

    Parameters
    ----------
    scenario : Scenario
    blocks : list of Block
        Discrete blocks in execution order (sensors first, thrusters last).
    """

    def __init__(self, scenario: Scenario, blocks: list | None = None):
        self.scenario = scenario
        self.blocks = list(blocks or [])
        self.plant = build_plant(scenario, int(round(scenario.duration / scenario.dt)))
        if scenario.mooring.type == "dynamic":
            from posmoor.mooring.dynamic_block import DynamicMooringBlock

            # first: the lines' force at the step's start is known before any controller runs
            self.blocks.insert(0, DynamicMooringBlock(self.plant.mooring_system, scenario))
        self.blocks += scenario_blocks(scenario, self.plant)
        for b in self.blocks:
            k = b.sample_time / scenario.dt
            if b.sample_time < scenario.dt or abs(k - round(k)) > 1e-9:
                raise _scenario_error(
                    [
                        f"block {b.name}: sample_time = {b.sample_time} s must be a whole "
                        f"multiple of dt = {scenario.dt} s"
                    ],
                    scenario.name,
                )
        self.n_steps = int(round(scenario.duration / scenario.dt))
        self.stride = int(round((scenario.output.interval or scenario.dt) / scenario.dt))

    def run(
        self,
        progress: Callable[[float, float], None] | None = None,
        checkpoint: Callable[[object], None] | None = None,
    ):
        """Integrate the whole duration and return :class:`~posmoor.simulation.results.Results`.

        ``progress(t, duration)`` is called after every chunk; ``checkpoint(results)`` gets the
        partial results every ``output.checkpoint_interval`` of simulated time. On
        KeyboardInterrupt the partial results are returned with ``completed = False``.
        """

        sc, p = self.scenario, self.plant
        dt, n = sc.dt, self.n_steps
        n_out = n // self.stride + 1
        out_x = np.full((n_out, 12), np.nan)
        out_loads = np.full((n_out, K.N_LOADS, 6), np.nan)
        out_zeta = np.full(n_out, np.nan)
        n_lines = p.ml[2].size
        out_tens = np.full((n_out, n_lines, 2), np.nan)
        event = np.zeros(2)
        # scheduled breaks of quasi-static lines (a dynamic-lines block handles its own)
        timed = sorted(
            (int(round(f.time / dt)), f.line - 1)
            for f in sc.mooring.failures
            if f.time is not None and n_lines
        )
        x = np.zeros(12)
        x[:3] = sc.initial.position
        x[3:6] = np.deg2rad(sc.initial.angles_deg)
        x[6:] = sc.initial.velocity
        tau_ext = np.zeros(6)
        if n_lines:  # line tensions at the initial state, for sensors reading them at t = 0
            spread_force_kernel(x[:6], *p.ml[:8], np.zeros(6), p.ml[8], p.ml[9])
        bus: dict = {
            "t": 0.0,
            "eta": x[:6].copy(),
            "nu": x[6:].copy(),
            "tau_thrusters": tau_ext.copy(),
            "scenario": sc,
            "plant": p,
            "seed": sc.seed,
            "events": [],
        }
        self.bus = bus
        for b in self.blocks:
            b.reset(0.0, bus)
        tau_ext[:] = bus["tau_thrusters"] + bus.get("tau_mooring_dynamic", 0.0)
        signals: dict[str, Signal] = {}
        for b in self.blocks:
            signals.update(getattr(b, "outputs", {}) or {})
        rec = {name: np.full((n_out, *sig.shape), np.nan) for name, sig in signals.items()}
        self._signals, self._rec = signals, rec
        block_steps = [int(round(b.sample_time / dt)) for b in self.blocks]
        chunk_default = max(1, int(round(min(600.0, sc.duration / 50) / dt)))
        ck_steps = max(1, int(round(sc.output.checkpoint_interval / dt)))
        next_ck = ck_steps
        # Compile the kernel (or load it from numba's cache) before the clock starts, so the
        # real-time factor measures the simulation, not the compiler.
        t_c = _time.perf_counter()
        K.integrate(
            x.copy(),
            0.0,
            0,
            0,
            dt,
            self.stride,
            p.wind_half,
            p.mats,
            p.MA_sym,
            p.sc,
            p.omega,
            p.amp,
            p.phase,
            p.direction,
            p.cosb,
            p.sinb,
            p.kappa,
            p.headings,
            p.Xre,
            p.Xim,
            p.Dr,
            p.wind_angles,
            p.wind_C,
            tau_ext,
            out_x,
            out_loads,
            out_zeta,
            p.bound,
            p.ml,
            out_tens,
            event,
        )
        self.compile_time = _time.perf_counter() - t_c
        k = 0
        completed = True
        wall0 = _time.perf_counter()
        try:
            while k < n:
                due = [b for b, m in zip(self.blocks, block_steps, strict=True) if k % m == 0]
                if due:
                    bus["t"], bus["eta"], bus["nu"] = k * dt, x[:6].copy(), x[6:].copy()
                    if p.ml[2].size:  # true line tensions at this state, for sensors
                        spread_force_kernel(x[:6], *p.ml[:8], np.zeros(6), p.ml[8], p.ml[9])
                        bus["line_tension"] = p.ml[8].copy()
                        bus["line_active"] = p.ml[6].copy()
                    for b in due:
                        b.update(k * dt, bus)
                    tau_ext[:] = bus["tau_thrusters"] + bus.get("tau_mooring_dynamic", 0.0)
                while timed and timed[0][0] <= k:
                    _, li = timed.pop(0)
                    if p.ml[6][li] > 0.5:
                        p.ml[6][li] = 0.0
                        bus["events"].append((k * dt, f"line {li + 1} broke (scheduled)"))
                nxt = min(
                    [n, k + chunk_default, next_ck]
                    + [(k // m + 1) * m for m in block_steps]
                    + [ks for ks, _ in timed[:1]]
                )
                steps = nxt - k
                # bus signals are constant over the chunk (zero-order hold): record them on
                # the output rows the chunk covers
                if rec:
                    r0, r1 = -(-k // self.stride), -(-nxt // self.stride)
                    for name, arr in rec.items():
                        if name in bus:
                            arr[r0:r1] = bus[name]
                status = K.integrate(
                    x,
                    k * dt,
                    k,
                    steps,
                    dt,
                    self.stride,
                    p.wind_half,
                    p.mats,
                    p.MA_sym,
                    p.sc,
                    p.omega,
                    p.amp,
                    p.phase,
                    p.direction,
                    p.cosb,
                    p.sinb,
                    p.kappa,
                    p.headings,
                    p.Xre,
                    p.Xim,
                    p.Dr,
                    p.wind_angles,
                    p.wind_C,
                    tau_ext,
                    out_x,
                    out_loads,
                    out_zeta,
                    p.bound,
                    p.ml,
                    out_tens,
                    event,
                )
                if status >= 0:
                    raise SimulationDiverged(_diagnose(sc, p, x, (k + status + 1) * dt))
                if status <= -2:  # a line broke on tension: log it, go on from that step
                    k += -status - 2
                    msg = (
                        f"line {int(event[0]) + 1} broke: fairlead tension {event[1]:.4g} N "
                        "above its limit"
                    )
                    bus["events"].append((k * dt, msg))
                    continue
                k = nxt
                if progress is not None:
                    progress(k * dt, sc.duration)
                if checkpoint is not None and k >= next_ck and k < n:
                    checkpoint(self._results(out_x, out_loads, out_zeta, k, False, wall0, out_tens))
                if k >= next_ck:
                    next_ck += ck_steps
        except KeyboardInterrupt:
            completed = False
        # The final state (step n) is recorded if it falls on the output grid.
        if completed and n % self.stride == 0:
            row = n // self.stride
            out_x[row] = x
            for name, arr in self._rec.items():
                if name in bus:
                    arr[row] = bus[name]
            loads = np.zeros((K.N_LOADS, 6))
            out_zeta[row] = K.record_state(
                n * dt,
                x,
                p.wind_half[2 * n],
                p.mats,
                p.MA_sym,
                p.sc,
                p.omega,
                p.amp,
                p.phase,
                p.direction,
                p.cosb,
                p.sinb,
                p.kappa,
                p.headings,
                p.Xre,
                p.Xim,
                p.Dr,
                p.wind_angles,
                p.wind_C,
                tau_ext,
                loads,
                p.ml,
            )
            out_loads[row] = loads
            if n_lines:
                out_tens[row, :, 0] = p.ml[8]
                out_tens[row, :, 1] = p.ml[9]
        return self._results(out_x, out_loads, out_zeta, k, completed, wall0, out_tens)

    def _results(self, out_x, out_loads, out_zeta, k_done, completed, wall0, out_tens=None):
        from posmoor.simulation.results import Results, make_dataset

        sc = self.scenario
        rows = min(out_x.shape[0], k_done // self.stride + (1 if completed else 0))
        if not completed or rows < out_x.shape[0]:
            rows = max(1, min(rows, int(np.sum(np.isfinite(out_x[:, 0])))))
        t = np.arange(rows) * self.stride * sc.dt
        extra = {
            name: (
                ("time", *sig.dims),
                self._rec[name][:rows],
                {"units": sig.units, "long_name": sig.long_name},
            )
            for name, sig in self._signals.items()
        }
        if out_tens is not None and out_tens.shape[1]:
            extra["line_tension_fairlead"] = (
                ("time", "line"),
                out_tens[:rows, :, 0],
                {"units": "N", "long_name": "line tension at the fairlead (node force magnitude)"},
            )
            extra["line_tension_anchor"] = (
                ("time", "line"),
                out_tens[:rows, :, 1],
                {"units": "N", "long_name": "line tension at the anchor"},
            )
        ds = make_dataset(
            sc,
            t,
            out_x[:rows],
            out_loads[:rows],
            out_zeta[:rows],
            completed=completed,
            version=__version__,
            extra=extra,
            events=list(self.bus.get("events", [])),
        )
        wall = _time.perf_counter() - wall0
        ds.attrs["wall_time_s"] = wall
        ds.attrs["real_time_factor"] = (k_done * sc.dt / wall) if wall > 0 else float("inf")
        return Results(ds, scenario=sc, plant=self.plant)


def simulate(
    scenario: Scenario | str,
    duration: float | None = None,
    seed: int | None = None,
    blocks: list | None = None,
    overrides: list[str] | None = None,
    progress: Callable[[float, float], None] | None = None,
    checkpoint=None,
):
    """Run a scenario and return its :class:`~posmoor.simulation.results.Results`.

    Parameters
    ----------
    scenario : Scenario or str
        A scenario, a built-in name or a YAML path.
    duration : float, optional
        Override the simulated time. [s]
    seed : int, optional
        Override the seed.
    blocks : list of Block, optional
        Discrete blocks in the loop.
    overrides : list of str, optional
        ``key.path=value`` items.
    """
    from posmoor.scenario.loader import load_scenario
    from posmoor.scenario.models import Scenario

    ov = list(overrides or [])
    if duration is not None:
        ov.append(f"duration={duration}")
    if seed is not None:
        ov.append(f"seed={seed}")
    sc = load_scenario(scenario, ov) if (ov or not isinstance(scenario, Scenario)) else scenario
    return Simulation(sc, blocks).run(progress=progress, checkpoint=checkpoint)
