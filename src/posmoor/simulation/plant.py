"""The plant: the scenario's vessel, hydrodynamics, environment and mooring, packed for the
compiled RK4 kernel (:mod:`posmoor.simulation.kernel`), and the signals the plant puts on the
bus (its true state, the quasi-static line tensions) and takes from it (the held thrust).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from posmoor.constants import DOF_NAMES
from posmoor.environment import spectra
from posmoor.environment import waves as wv
from posmoor.environment import wind as wd
from posmoor.errors import ScenarioError
from posmoor.hydro import load_database
from posmoor.hydro.loads import build_wave_load_tables
from posmoor.mooring.layouts import load_layout
from posmoor.mooring.linear import LinearMooring, stiffness_for_periods
from posmoor.seeding import rng_for
from posmoor.signals import U_LOAD6, U_POS6, U_VEL6, Port, Signal
from posmoor.simulation import kernel as K
from posmoor.vessel.calibrate import natural_modes
from posmoor.vessel.io import load_vessel
from posmoor.vessel.scaling import scale_hydro, scale_vessel

if TYPE_CHECKING:
    from posmoor.scenario.models import Scenario


def _scenario_error(problems, source):
    return ScenarioError(problems, source)


Array = NDArray[np.float64]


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
    #: "memory" (Cummins: A_inf in ``mats``, the fitted fluid memory in ``radiation``) or
    #: "constant" (the vessel's constant M_A)
    radiation_mode: str = "constant"
    #: (rad (5, nx), j_in (nx,), i_out (nx,)) of the fluid-memory model, or None
    radiation: tuple | None = None
    #: (head, tre, tim) of the full QTF at the components (waves.slow_drift full-qtf,
    #: :func:`posmoor.simulation.qtf_kernel.qtf_arrays`), or None for Newman's slow drift
    qtf: tuple | None = None
    #: (tabs, grids, tab_of_line) of the quasi-static lines' catenary tables
    #: (mooring.quasi_static: table, :func:`posmoor.mooring.table.spread_tables`), or None
    qs_table: tuple | None = None

    def wind_load(self, u_rw: float, v_rw: float) -> Array:
        """Wind load (6,) in body axes about CO at the relative wind velocity ``(u_rw, v_rw)``
        (body axes, thesis eq. 2.11-2.12) [m/s], with this plant's coefficients, areas and
        air density, as the kernel computes it. [N, N m]
        """
        s = self.sc
        return np.asarray(
            wd.wind_load_kernel(
                u_rw,
                v_rw,
                self.wind_angles,
                self.wind_C,
                s[K.S_AF],
                s[K.S_AL],
                s[K.S_HF],
                s[K.S_HL],
                s[K.S_LOA],
                s[K.S_RHO_AIR],
            )
        )

    def pack(self, sc: Array | None = None, **outputs) -> K.PlantData:
        """The plant packed for the compiled kernel (:func:`posmoor.simulation.kernel.pack`).

        ``sc`` replaces the scalar parameters (e.g. with the environment off); ``outputs``
        are the keyword arrays of the kernel's :func:`~posmoor.simulation.kernel.pack`
        (``tau_ext``, ``out_x``, ``out_loads``, ``out_zeta``, ``out_tens``, ``event``),
        shared with the kernel.
        """
        waves = (
            self.omega,
            self.amp,
            self.phase,
            self.direction,
            self.kappa,
            self.headings,
            self.Xre,
            self.Xim,
            self.Dr,
        )
        return K.pack(
            mats=self.mats,
            MA_sym=self.MA_sym,
            sc=self.sc if sc is None else sc,
            wind_half=self.wind_half,
            bound=self.bound,
            ml=self.ml,
            waves=waves,
            wind=(self.wind_angles, self.wind_C),
            radiation=self.radiation,
            qtf=self.qtf,
            qs_table=self.qs_table,
            **outputs,
        )


def _natural_periods(M: Array, Gt: Array) -> dict:
    """Undamped periods of the coupled linear system M x'' + Gt x = 0, by dominant DOF [s].

    DOFs without restoring (free surge, sway, yaw) get ``inf``.
    """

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

    Sfun = spectra.make_spectrum(sc.waves.spectrum, sc.waves.hs, sc.waves.tp, sc.waves.gamma)
    wmin, wmax = wv.default_frequency_range(Sfun, sc.waves.hs, sc.waves.tp)
    if db is not None:
        wmin, wmax = max(wmin, float(db.omega.min())), min(wmax, float(db.omega.max()))
    return (sc.waves.omega_min or wmin, sc.waves.omega_max or wmax)


def _given_sea(sc: Scenario) -> wv.WaveComponents:
    """The scenario's ``waves.given`` components, long-crested going to direction_deg."""
    g = sc.waves.given
    w = np.asarray(g.omega, float)
    n = w.size
    dw = np.gradient(w) if n > 1 else np.ones(1)
    return wv.WaveComponents(
        w,
        np.asarray(g.amplitude, float),
        np.asarray(g.phase, float),
        np.full(n, np.deg2rad(sc.waves.direction_deg)),
        wv.wavenumber(w, sc.water_depth),
        np.abs(dw),
    )


def resolve_vessel_and_database(sc: Scenario):
    """The scenario's vessel and hydrodynamic database, at the scenario's scale and density.

    Raises :class:`ScenarioError` naming ``vessel`` or ``hydro`` when they cannot be loaded.
    """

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
    waves_on = sc.waves.spectrum != "none" and sc.waves.hs > 0
    # still water needs no database, unless the fluid memory is asked for (decay tests)
    if hydro_name and (waves_on or sc.hydro_radiation == "memory"):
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

    problems: list[str] = []
    vessel, db = resolve_vessel_and_database(sc)
    radiation = _radiation_model(sc, vessel, db)
    if radiation is None:
        M = vessel.M_RB + vessel.M_A
        M_kernel = M
        MA_kernel = vessel.M_A
        MA_slow = vessel.M_A
    else:
        # Cummins: inertia with A_inf, the memory adds (A(0) - A_inf) for slow motions, so
        # the mooring design and the natural periods use the low-frequency mass M_RB + A(0).
        MA_kernel = radiation.added_mass_inf
        M_kernel = vessel.M_RB + MA_kernel
        MA_slow = _low_frequency_added_mass(db)
        M = vessel.M_RB + MA_slow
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
    if radiation is not None:
        fastest = float(np.abs(np.linalg.eigvals(radiation.state_space()[0])).max())
        if fastest * sc.dt > 2.5:
            problems.append(
                f"dt = {sc.dt} s: too long for the fluid-memory states of hydro.radiation = "
                f"memory (fastest pole {fastest:.3g} 1/s; RK4 needs |pole| dt < 2.8); allowed: "
                f"dt <= {2.5 / fastest:.3g} s"
            )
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
        if sc.waves.given is None:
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
        else:  # a deterministic sea, e.g. reconstructed from a tank record (tank compare)
            comps = _given_sea(sc)
            wmin, wmax = float(comps.omega.min()), float(comps.omega.max())
            w_hist = sc.weather
            if w_hist is not None and any(
                getattr(w_hist, k) is not None for k in ("hs", "tp", "gamma")
            ):
                problems.append(
                    "weather.hs/tp/gamma with waves.given: a given sea has fixed amplitudes; "
                    "allowed: a history of wind and current only (or a realised spectrum)"
                )
        if 2 * np.pi / wmax < 6 * sc.dt:
            problems.append(
                f"dt = {sc.dt} s: the shortest wave component ({2 * np.pi / wmax:.2f} s) gets "
                f"fewer than 6 steps per period; allowed: dt <= {2 * np.pi / wmax / 6:.3g} s "
                "(or lower waves.omega_max)"
            )
        tables = build_wave_load_tables(db, comps)
        qtf = _full_qtf(sc, comps, problems) if sc.waves.slow_drift == "full-qtf" else None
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
        qtf = None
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
            wd.wind_speed_series(
                t_half * r, sc.wind.speed * r, rng_for(sc.seed, "wind"), method=sc.wind.gust_sum
            )
            / r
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
    mats[K.I_MINV] = np.linalg.inv(M_kernel)
    mats[K.I_MRB] = vessel.M_RB
    mats[K.I_MA] = MA_kernel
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
    qs_table = None
    if qs:
        brk = np.full(system.n_lines, np.inf)
        for f in sc.mooring.failures:
            if f.tension is not None:
                brk[f.line - 1] = f.tension
        ballast = np.zeros(6)
        ballast[2:5] = -system.rest_load()[2:5]
        try:
            line_arrays = system.kernel_arrays()
        except ValueError as err:  # e.g. a multi-segment layout: solved statically only
            raise _scenario_error(
                [f"mooring.layout = {sc.mooring.layout!r} with mooring.type quasi-static: {err}"],
                sc.name,
            ) from None
        ml = K.mooring_lines(line_arrays, brk, ballast)
        if sc.mooring.quasi_static == "table":
            from posmoor.mooring.table import spread_tables

            try:
                qs_table = spread_tables(line_arrays, system.depth)
            except ValueError as err:
                raise _scenario_error([f"mooring.quasi_static = 'table': {err}"], sc.name) from None
    else:
        ml = K.mooring_lines(None)
    if sc.mooring.type == "dynamic" and system is not None:
        # lumped-mass compositions need an element per composition segment (issue 15)
        most = max(c.n_segments for c in system.lines)
        if sc.mooring.segments < most:
            raise _scenario_error(
                [f"mooring.segments = {sc.mooring.segments!r}: the layout's lines have up to "
                 f"{most} composition segments; give at least one element each (>= {most})"],
                sc.name,
            )  # fmt: skip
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
        MA_sym=0.5 * (MA_slow + MA_slow.T),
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
        radiation_mode="constant" if radiation is None else "memory",
        radiation=None if radiation is None else _radiation_arrays(radiation),
        qtf=qtf,
        qs_table=qs_table,
    )


#: A QTF tabulated at one heading serves relative headings this close to it. [deg]
QTF_HEADING_TOLERANCE_DEG = 5.0


def _full_qtf(sc: Scenario, comps: wv.WaveComponents, problems: list[str]) -> tuple | None:
    """The kernel's full-QTF tables of ``waves.qtf`` at the components (waves.slow_drift
    full-qtf), or None with the reasons appended to ``problems`` (each naming the field).

    Refused: a file that cannot be read, a scale other than 1 (WAMIT QTFs are full scale),
    components outside the QTF's frequency band (they would get no second-order load), and a
    sea whose relative heading at the start (waves.direction_deg minus the initial yaw) is
    outside the tabulated headings (more than QTF_HEADING_TOLERANCE_DEG from a single one).
    """
    from posmoor.hydro.qtf import read_wamit_12d
    from posmoor.simulation.qtf_kernel import qtf_arrays

    w = sc.waves
    if sc.scale != 1.0:
        problems.append(
            f"waves.slow_drift = 'full-qtf' with scale = {sc.scale}: the QTF file is full "
            "scale and is not Froude-scaled; allowed: scale: 1, or slow_drift: newman"
        )
        return None
    try:
        q = read_wamit_12d(w.qtf, rho=sc.water_density, ulen=w.qtf_ulen)
    except (ValueError, FileNotFoundError, OSError) as err:
        problems.append(f"waves.qtf = {w.qtf!r}: {err}")
        return None
    lo, hi = float(q.omega[0]), float(q.omega[-1])
    out = (comps.omega < lo * (1 - 1e-9)) | (comps.omega > hi * (1 + 1e-9))
    if out.any():
        problems.append(
            f"waves.qtf = {w.qtf!r}: {int(out.sum())} of {out.size} wave components "
            f"({comps.omega[out].min():.4g}..{comps.omega[out].max():.4g} rad/s) lie outside "
            f"its band [{lo:.4g}, {hi:.4g}] rad/s; allowed: waves.omega_min >= {lo:.7g} and "
            f"waves.omega_max <= {hi:.7g} (or slow_drift: newman)"
        )
    rel = np.deg2rad(w.direction_deg - sc.initial.angles_deg[2])
    h = q.heading
    gap = np.abs(np.angle(np.exp(1j * (rel - h))))
    if h.size == 1:
        covered = gap[0] <= np.deg2rad(QTF_HEADING_TOLERANCE_DEG)
    else:
        b = h[0] + (rel - h[0]) % (2 * np.pi)
        covered = b <= h[-1] + 1e-9 or gap.min() < 1e-9
    if not covered:
        tab = ", ".join(f"{np.rad2deg(x):.4g}" for x in h)
        problems.append(
            f"waves.direction_deg = {w.direction_deg}: the relative wave heading "
            f"{np.rad2deg(np.angle(np.exp(1j * rel))):.4g} deg (minus initial.angles_deg yaw) is "
            f"not covered by the headings of waves.qtf = {w.qtf!r} ({tab} deg"
            + (f", +-{QTF_HEADING_TOLERANCE_DEG:g} deg" if h.size == 1 else "")
            + "); allowed: a direction within them"
        )
    if out.any() or not covered:
        return None
    return qtf_arrays(q, comps.omega)


def _radiation_model(sc: Scenario, vessel, db):
    """The fluid-memory model the plant integrates, or None for constant added mass.

    ``hydro_radiation``: "memory" needs a database with a radiation fit (ScenarioError naming
    the field otherwise), "constant" never uses one, null uses it when the database has one.
    """
    fit = None if db is None else db.radiation
    mode = sc.hydro_radiation or ("memory" if fit is not None else "constant")
    if mode == "constant":
        return None
    if fit is None:
        name = sc.hydro or vessel.hydro
        why = (
            "the scenario has no hydrodynamic database (hydro: null and the vessel names none)"
            if not name
            else f"the database {name!r} has no radiation fit"
        )
        raise _scenario_error(
            [
                f"hydro.radiation = 'memory': {why}; allowed: a database written by "
                "'posmoor hydro fit-radiation DATABASE -o FILE.nc' (hydro: FILE.nc), or "
                "hydro.radiation: constant"
            ],
            sc.name,
        )
    return fit


def _low_frequency_added_mass(db) -> Array:
    """Low-frequency added mass of the database: its A(0) when it has one (the fit is made to
    keep it), else A at its lowest tabulated frequency (the fit follows the data there).

    The memory plant's natural periods and period-designed mooring use M_RB + this (its slow
    motions carry it through the memory, on top of A_inf). [kg, kg m, kg m^2]
    """
    a = db.added_mass_zero if db.added_mass_zero is not None else db.added_mass[0]
    return 0.5 * (a + a.T)


def _radiation_arrays(model) -> tuple:
    """(rad (5, nx), j_in, i_out): the modal state space in the kernel's O(nx) form."""
    diag, up, lo, b, j_in, c, i_out = model.sparse_state_space()
    return (np.ascontiguousarray(np.stack([diag, up, lo, b, c])), j_in, i_out)


def _load_layout(sc: Scenario):
    """The scenario's mooring layout as a MooringSystem, or a ScenarioError naming the field."""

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


def plant_signals(plant: Plant) -> dict[str, Signal]:
    """What the plant produces on the bus, refreshed before every block update.

    ``t`` [s], the true ``eta`` (6,) and ``nu`` (6,); with quasi-static lines also the true
    fairlead ``line_tension`` (n,) [N] and ``line_active`` (n,) (1 intact, 0 broken).
    """
    out = {
        "t": Signal((), (), "s", "simulation time", record=False),
        "eta": Signal((6,), ("dof",), U_POS6, "true position and attitude, NED", record=False),
        "nu": Signal((6,), ("dof",), U_VEL6, "true body velocity", record=False),
    }
    n = int(plant.ml[2].size) if plant.ml else 0
    if n:
        out["line_tension"] = Signal(
            (n,), ("line",), "N", "true fairlead tension (quasi-static lines)", record=False
        )
        out["line_active"] = Signal((n,), ("line",), "1", "1 intact, 0 broken", record=False)
    return out


#: What the plant takes from the bus, held over the chunk to the next block update
#: (zero-order hold; read after the blocks of a sample, so one sample late for nobody).
PLANT_INPUTS: dict[str, Port] = {
    "tau_thrusters": Port((6,), U_LOAD6, delayed=True, optional=True, default=0.0),
    "tau_mooring_dynamic": Port((6,), U_LOAD6, delayed=True, optional=True, default=0.0),
}
