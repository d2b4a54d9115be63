"""Where a run starts: the static equilibrium under the mean environment, and the start-up.

The mean environmental load (mean wind, current, mean wave drift) is evaluated on the rig at
rest at its initial heading and then held fixed in earth axes; the plant's own restoring (the
kernel's right-hand side: hydrostatics, ballast, linear slot or catenaries) balances it. Pure
functions of the scenario; the engine starts from them (issue 11 item 1).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray
from scipy import optimize

from posmoor.simulation import kernel as K
from posmoor.vessel.kinematics import Rzyx

if TYPE_CHECKING:
    from posmoor.scenario.models import Scenario
    from posmoor.simulation.plant import Plant

Array = NDArray[np.float64]

#: Start-up rule: this many periods of the slowest moored mode (surge, sway or yaw).
STARTUP_PERIODS = 3.0
#: ... but never more than this share of the record.
STARTUP_MAX_SHARE = 0.5
#: Control modes whose integral action holds the setpoint on average (thrusters take the rest).
HOLDING_MODES = ("pid", "pid+rpd", "dp", "backstepping")
#: Residual scale of the solve: forces [N] and moments [N m] per 100 m of lever arm.
_SCALE = np.array([1.0, 1.0, 1.0, 100.0, 100.0, 100.0])


def startup_duration(scenario: Scenario, natural_periods: dict[str, float] | None = None) -> float:
    """Start-up time at the head of a record that every statistic excludes. [s]

    ``scenario.startup`` when given. Otherwise :data:`STARTUP_PERIODS` periods of the slowest
    moored horizontal mode (the mode a release transient rings in longest; DNV-RP-C205 and the
    usual practice of discarding the first few slow-drift cycles), capped at
    :data:`STARTUP_MAX_SHARE` of the duration so that a short run keeps a record to analyse.
    Without a finite horizontal period (DP, no lines) the slowest finite period of any DOF.

    Parameters
    ----------
    scenario : Scenario
    natural_periods : dict, optional
        Periods by DOF name (``Plant.natural_periods``). [s] Default: none known, 0 s.
    """
    if scenario.startup is not None:
        return float(scenario.startup)
    periods = natural_periods or {}
    horiz = [periods.get(d, np.inf) for d in ("surge", "sway", "yaw")]
    finite = [float(T) for T in horiz if np.isfinite(T)]
    if not finite:
        finite = [float(T) for T in periods.values() if np.isfinite(T)]
    if not finite:
        return 0.0
    return float(min(STARTUP_PERIODS * max(finite), STARTUP_MAX_SHARE * scenario.duration))


@dataclass(frozen=True)
class StaticEquilibrium:
    """The static equilibrium of a scenario.

    Attributes
    ----------
    eta : (6,) array
        Equilibrium position and attitude, NED. [m, rad]
    load_ned : (6,) array
        Mean environmental load, held fixed in earth axes about CO. [N, N m]
    parts_body : dict
        ``wind``, ``current``, ``wave_drift``: its parts on the rig at rest at the initial
        heading, body axes. [N, N m]
    thrust : (6,) array
        Mean thruster load that holds the setpoint (zero without a holding controller), body
        axes at the equilibrium. [N, N m]
    held : bool
        True when a controller holds x, y and heading at its setpoint.
    """

    eta: Array
    load_ned: Array
    parts_body: dict[str, Array] = field(default_factory=dict)
    thrust: Array = field(default_factory=lambda: np.zeros(6))
    held: bool = False


def mean_square_wind(scenario: Scenario) -> float:
    """Mean of the squared wind speed at 10 m, ``U^2 + sigma_u^2``. [m^2/s^2]

    sigma_u^2 is the NPD (ISO 19901-1) gust variance (:func:`posmoor.environment.wind.
    npd_variance`) when gusts are on, Froude-scaled like the engine's gust record.
    """
    from posmoor.environment.wind import npd_variance

    u = float(scenario.wind.speed)
    if u <= 0.0 or not scenario.wind.gusts:
        return u * u
    lam = float(scenario.scale)
    return u * u + npd_variance(u * lam**0.5) / lam


def mean_environmental_load(plant: Plant, wind_speed: float, psi: float = 0.0) -> dict[str, Array]:
    """Mean wind, current and wave-drift loads on the rig at rest with heading psi. [N, N m]

    Wind: the coefficient-table load (thesis eq. 2.11) at the mean of the squared speed,
    ``U^2 + sigma_u^2`` with the NPD gust variance when the scenario has gusts (gusts along the
    mean direction average out of the speed, not of its square: 1-2 % more load).
    Current: minus the hydrodynamic load of the relative velocity ``-v_c`` (thesis eq. 2.26,
    the same function as the kernel's, Munk moment included), its quadratic drag averaged
    over the Gaussian wave-frequency velocity (:func:`wave_frequency_velocity_std`; the
    slow-drift velocity is left out, it depends on the damping being computed). Wave drift:
    the mean of Newman's approximation, ``sum_k a_k^2 D_k(beta_k - psi)``, of the realised
    components.

    Parameters
    ----------
    plant : Plant
        The scenario's plant (:func:`posmoor.simulation.engine.build_plant`).
    wind_speed : float
        Root mean square wind speed, ``sqrt(U^2 + sigma_u^2)`` (:func:`mean_square_wind`).
        [m/s]
    psi : float
        Heading of the rig. [rad]

    Returns
    -------
    dict
        ``wind``, ``current``, ``wave_drift``: (6,) arrays in body axes about CO.
    """
    s = plant.sc
    out = {k: np.zeros(6) for k in ("wind", "current", "wave_drift")}
    if s[K.S_WIND_ON] > 0.5:
        u = float(wind_speed)
        a = s[K.S_WIND_DIR] - psi
        out["wind"] = plant.wind_load(-u * np.cos(a), -u * np.sin(a))
    if s[K.S_CUR_SPEED] > 0.0:
        b = s[K.S_CUR_DIR] - psi
        nu_r = np.zeros(6)
        nu_r[:2] = -s[K.S_CUR_SPEED] * np.array([np.cos(b), np.sin(b)])
        hyd = np.zeros(6)
        DQ = plant.mats[K.I_DQ]
        K._hydro_load(plant.MA_sym, plant.mats[K.I_DL], DQ, nu_r, np.zeros(6), hyd)
        # The quadratic drag sees the wave-frequency velocity on top of the current: its mean
        # is E[|m + x| (m + x)] for Gaussian x, not |m| m (3-4 % of the default storm's offset).
        sig = wave_frequency_velocity_std(plant, psi)
        quad = np.abs(nu_r) * nu_r
        out["current"] = -(hyd + DQ @ (_gaussian_abs_square(nu_r, sig) - quad))
    if s[K.S_SECOND] > 0.5 and plant.omega.size:
        wt = np.zeros((plant.omega.size, K.N_W, 6))
        K.prepare_waves(psi, plant.headings, plant.Xre, plant.Xim, plant.Dr, plant.direction, wt)
        out["wave_drift"] = (plant.amp**2) @ wt[:, K.W_D, :]
        if getattr(plant, "qtf", None) is not None:  # waves.slow_drift full-qtf: its diagonal
            from posmoor.simulation.qtf_kernel import qtf_mean

            beta = float(np.arctan2(plant.sinb[0], plant.cosb[0]))
            out["wave_drift"] = qtf_mean(plant.amp, beta, psi, plant.qtf[0], plant.qtf[1])
    return out


def _gaussian_abs_square(m: Array, sigma: Array) -> Array:
    """E[|Y| Y] of Y ~ N(m, sigma^2), elementwise (sigma 0 gives |m| m).

    ``(m^2 + s^2) (2 Phi(m / s) - 1) + 2 m s phi(m / s)`` with Phi, phi the standard normal
    distribution and density (the Gaussian integral of the quadratic drag law).
    """
    from scipy.stats import norm

    m = np.asarray(m, dtype=float)
    s = np.asarray(sigma, dtype=float)
    out = np.abs(m) * m
    on = s > 0.0
    z = m[on] / s[on]
    out[on] = (m[on] ** 2 + s[on] ** 2) * (2.0 * norm.cdf(z) - 1.0) + 2.0 * m[on] * s[on] * (
        norm.pdf(z)
    )
    return out


def wave_frequency_velocity_std(plant: Plant, psi: float = 0.0) -> Array:
    """Standard deviation of the first-order (wave-frequency) body velocities. [m/s, rad/s]

    Linear response of the plant to the realised first-order loads ``a_k X_k``:
    ``v_k = i omega_k (-omega_k^2 M + i omega_k D_L + G + G_mo)^-1 a_k X_k`` and
    ``sigma^2 = sum_k |v_k|^2 / 2`` (quadratic damping left out: a slight overestimate).
    Zero without first-order loads.
    """
    s = plant.sc
    if not (s[K.S_FIRST] > 0.5 and plant.omega.size):
        return np.zeros(6)
    wt = np.zeros((plant.omega.size, K.N_W, 6))
    K.prepare_waves(psi, plant.headings, plant.Xre, plant.Xim, plant.Dr, plant.direction, wt)
    F = plant.amp[:, None] * (wt[:, K.W_XRE, :] + 1j * wt[:, K.W_XIM, :])
    M = np.linalg.inv(plant.mats[K.I_MINV])
    G = plant.mats[K.I_G] + (plant.mooring.G_mo if plant.mooring is not None else 0.0)
    w = plant.omega[:, None, None]
    A = -(w**2) * M + 1j * w * plant.mats[K.I_DL] + G
    v = 1j * plant.omega[:, None] * np.linalg.solve(A, F[..., None])[..., 0]
    return np.sqrt(0.5 * np.sum(np.abs(v) ** 2, axis=0))


def _restoring(plant: Plant, dynamic: bool):
    """Static load of the plant on the rig at rest at eta (body axes), as the kernel has it."""
    sc = plant.sc.copy()
    # Environment off: the mean environment enters as the earth-fixed load.
    sc[K.S_FIRST] = sc[K.S_SECOND] = sc[K.S_WIND_ON] = 0.0
    sc[K.S_CUR_SPEED] = 0.0
    M = np.linalg.inv(plant.mats[K.I_MINV])
    data = plant.pack(sc=sc)
    xdot = np.zeros(12)
    system = plant.mooring_system
    ballast = np.zeros(6)
    if dynamic:
        ballast[2:5] = -system.rest_load()[2:5]

    def load(eta: Array) -> Array:
        x = np.concatenate((eta, np.zeros(6)))
        K.rhs(0.0, x, 0.0, data, xdot, False, 0)
        f = M @ xdot[6:]
        if dynamic:  # lumped-mass lines at rest hang as the layout's catenaries
            f = f + system.force(eta) + ballast
        return f

    return load


def solve_static_equilibrium(scenario: Scenario, plant: Plant | None = None) -> StaticEquilibrium:
    """Static equilibrium of a scenario under its mean environment (see the module notes).

    Solves ``tau_static(eta) + [R^T F_n; R^T M_n] (+ tau_thrust) = 0`` in 6 DOF, with
    ``tau_static`` the plant's load at rest (hydrostatics, ballast, mooring slot or lines) and
    ``[F_n; M_n]`` the mean environmental load (:func:`mean_environmental_load` at the initial
    heading, rotated to NED and held there). With a controller that holds a setpoint
    (:data:`HOLDING_MODES`: integral action), x, y and heading sit at the setpoint and the mean
    thrust is what the horizontal balance lacks; heave, roll and pitch are solved with it.

    Parameters
    ----------
    scenario : Scenario
    plant : Plant, optional
        The scenario's plant (built when omitted).

    Returns
    -------
    StaticEquilibrium

    Raises
    ------
    RuntimeError
        When no equilibrium is found (e.g. no restoring in a DOF the environment pushes).
    """
    if plant is None:
        from posmoor.simulation.plant import build_plant

        plant = build_plant(scenario, 2)
    psi0 = float(np.deg2rad(scenario.initial.angles_deg[2]))
    parts = mean_environmental_load(plant, mean_square_wind(scenario) ** 0.5, psi0)
    body = parts["wind"] + parts["current"] + parts["wave_drift"]
    R0 = Rzyx(0.0, 0.0, psi0)
    load_ned = np.concatenate((R0 @ body[:3], R0 @ body[3:]))
    restoring = _restoring(plant, scenario.mooring.type == "dynamic")

    ctrl = scenario.control
    held = ctrl is not None and ctrl.mode in HOLDING_MODES
    eta = np.zeros(6)
    eta[5] = psi0
    free = list(range(6))
    if held:
        ref = ctrl.reference
        eta[[0, 1, 5]] = [ref.setpoint[0], ref.setpoint[1], np.deg2rad(ref.heading_deg)]
        free = [2, 3, 4]

    def total(e: Array) -> Array:
        R = Rzyx(e[3], e[4], e[5])
        env = np.concatenate((R.T @ load_ned[:3], R.T @ load_ned[3:]))
        return restoring(e) + env

    def resid(z: Array) -> Array:
        e = eta.copy()
        e[free] = z
        return total(e)[free] / _SCALE[free]

    # Newton-type hybrid Powell on the scaled residual, from the origin (or the setpoint).
    sol = optimize.root(resid, eta[free], method="hybr", options={"xtol": 1e-13})
    r = resid(sol.x)
    if not np.all(np.isfinite(r)) or np.max(np.abs(r)) > 1e-3:
        raise RuntimeError(
            f"scenario '{scenario.name}': no static equilibrium under the mean environmental "
            f"load {np.round(load_ned, 1).tolist()} N, N m (NED); residual "
            f"{np.max(np.abs(r)):.3g} N ({sol.message})"
        )
    eta[free] = sol.x
    thrust = np.zeros(6)
    if held:
        thrust[[0, 1, 5]] = -total(eta)[[0, 1, 5]]
    return StaticEquilibrium(
        eta=eta, load_ned=load_ned, parts_body=parts, thrust=thrust, held=bool(held)
    )


def static_equilibrium(scenario: Scenario, plant: Plant | None = None) -> Array:
    """Equilibrium eta of a scenario under its mean environment (the run's start). [m, rad]

    See :func:`solve_static_equilibrium`, which also returns the loads and the mean thrust.
    """
    return solve_static_equilibrium(scenario, plant).eta


def ramp_duration(scenario: Scenario, natural_periods: dict[str, float] | None = None) -> float:
    """Ramp time of the dynamic loads. [s]

    ``scenario.ramp`` when given. Otherwise, with an equilibrium start, one period of the
    slowest moored horizontal mode (a half-cosine over one natural period excites that mode
    about a tenth as much as a step; the build-up stage of OrcaFlex and SIMA serves the same
    purpose), at most the start-up (:func:`startup_duration`) so the statistics never see it;
    without a finite horizontal period, the slowest finite period of any DOF. With a given
    initial state (``initial.mode: given``) no ramp: the state is released under the full
    loads, as before issue 11.

    Parameters
    ----------
    scenario : Scenario
    natural_periods : dict, optional
        Periods by DOF name (``Plant.natural_periods``). [s]
    """
    if scenario.ramp is not None:
        return float(scenario.ramp)
    if scenario.initial.resolved_mode != "equilibrium":
        return 0.0
    periods = natural_periods or {}
    finite = [float(periods.get(d, np.inf)) for d in ("surge", "sway", "yaw")]
    finite = [T for T in finite if np.isfinite(T)]
    if not finite:
        finite = [float(T) for T in periods.values() if np.isfinite(T)]
    if not finite:
        return 0.0
    return float(min(max(finite), startup_duration(scenario, natural_periods)))


def ramp_factor(t: float | Array, ramp: float) -> float | Array:
    """Half-cosine ramp ``(1 - cos(pi t / T)) / 2`` for ``t < T``, 1 after (and for T = 0). [-]

    Continuous with a continuous first derivative at both ends (no impulse on the rig).
    """
    if ramp <= 0.0:
        return np.ones_like(t) if np.ndim(t) else 1.0
    tt = np.clip(np.asarray(t, dtype=float) / ramp, 0.0, 1.0)
    r = 0.5 * (1.0 - np.cos(np.pi * tt))
    return r if np.ndim(t) else float(r)


def initial_state(scenario: Scenario, plant: Plant) -> tuple[Array, StaticEquilibrium | None]:
    """The plant state [eta, nu] (12,) at t = 0, and the equilibrium it was solved from.

    ``initial.mode`` equilibrium: eta the static equilibrium (:func:`solve_static_equilibrium`),
    nu zero. given: the scenario's ``initial`` position, angles and velocity, no equilibrium.

    Raises
    ------
    ScenarioError
        When the equilibrium cannot be solved (names ``initial.mode``).
    """
    x = np.zeros(12)
    if scenario.initial.resolved_mode == "given":
        ini = scenario.initial
        x[:3] = ini.position
        x[3:6] = np.deg2rad(ini.angles_deg)
        x[6:] = ini.velocity
        return x, None
    try:
        eq = solve_static_equilibrium(scenario, plant)
    except RuntimeError as exc:
        from posmoor.errors import ScenarioError

        raise ScenarioError(
            [
                f"initial.mode = 'equilibrium': {exc}; allowed: a scenario with restoring in "
                "the loaded DOFs, or initial.mode: given with a start state"
            ],
            scenario.name,
        ) from exc
    x[:6] = eq.eta
    return x, eq


def start_blocks(blocks: list, eq: StaticEquilibrium, bus) -> None:
    """Start the observer and the PID controller in the equilibrium (after their reset).

    The observer's low-frequency position is the equilibrium, its velocity and wave-frequency
    states zero and its bias the load its control plant model lacks there, ``b = J_psi(psi)
    (G_hs eta + J_psi^T G_mo eta - tau_thrust)`` (eq. 2.36b at rest), so it starts converged.
    The PID integrator is set so that the demand at t = 0 is the mean thrust of the
    equilibrium (wind feed-forward included): the thrust is continuous from the start (the
    thruster shafts still spin up from rest, seconds inside the start-up). Other blocks keep
    their own reset; the reference model starts at the observer's estimate.
    """
    from posmoor.navigation.model import S_B, S_ETA, S_NU, S_XI
    from posmoor.navigation.observers import _ObserverBase
    from posmoor.vessel.kinematics import Jpsi

    eta = eq.eta
    for b in blocks:
        if isinstance(b, _ObserverBase) and b.x0 is None:
            m = b.model
            J = Jpsi(float(eta[5]))
            b.x[S_XI] = 0.0
            b.x[S_NU] = 0.0
            b.x[S_ETA] = eta
            b.x[S_B] = J @ (m.G_hs @ eta + J.T @ (m.G_mo @ eta) - eq.thrust)
            b._started = True
            b._write(bus)
    if not eq.held:
        return
    for b in blocks:
        start = getattr(b, "start_integral", None)  # the PID controller's (control/blocks.py)
        if start is not None:
            start(eta, eq.thrust)


def set_ramp(scenario: Scenario, plant: Plant) -> float:
    """Put the scenario's ramp into the plant's kernel parameters; returns the ramp time. [s]

    ``sc[S_RAMP]`` the ramp time (:func:`ramp_duration`), ``sc[S_WIND_MEAN]`` the mean wind
    speed and ``sc[S_WIND_VAR]`` the gust variance (:func:`mean_square_wind` minus U^2) the
    kernel ramps the gusts about. Idempotent (a plant shared by two simulations).

    Raises
    ------
    ScenarioError
        When the ramp is longer than the start-up (names ``ramp``).
    """
    ramp = ramp_duration(scenario, plant.natural_periods)
    startup = startup_duration(scenario, plant.natural_periods)
    if ramp > startup + 1e-9:
        from posmoor.errors import ScenarioError

        raise ScenarioError(
            [
                f"ramp = {ramp:g} s is longer than the start-up {startup:g} s (the startup "
                "rule: 3 periods of the slowest moored mode, at most half the duration): the "
                "statistics would include the ramp; allowed: ramp <= startup (set startup)"
            ],
            scenario.name,
        )
    s = plant.sc
    s[K.S_RAMP] = ramp
    s[K.S_WIND_MEAN] = float(scenario.wind.speed)
    s[K.S_WIND_VAR] = (
        mean_square_wind(scenario) - float(scenario.wind.speed) ** 2
        if s[K.S_WIND_ON] > 0.5
        else 0.0
    )
    return ramp
