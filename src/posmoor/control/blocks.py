"""Control blocks for the engine: the position-mooring controller, an ideal actuator, and
:func:`build_blocks` that turns a scenario's control configuration into the block list.

The controller writes ``tau_demand = tau_pid + tau_rpd + tau_wff`` (thesis eq. 3.23 with
errata 19) as a 6-vector whose roll and pitch moments are those the horizontal thrust gives
at the thrusters' depth, so a 5-DOF allocator meets it exactly and a 3-DOF one ignores them.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from posmoor.control.backstepping import BacksteppingBlock, BacksteppingConfig
from posmoor.control.backstepping import validate as validate_backstepping
from posmoor.control.config import ControlConfig
from posmoor.control.feedforward import wind_feedforward
from posmoor.control.kernels import controller_step, pack_controller
from posmoor.control.pid import H, NonlinearPID, PIDGains, pid_gains_from_periods
from posmoor.control.rpd import (
    damping_signs,
    deep_thruster_map,
    rpd_gains_from_damping,
    rpd_matrix,
)
from posmoor.environment.wind import load_wind_coefficients
from posmoor.errors import ScenarioError
from posmoor.guidance.reference_model import reference_model_from_config
from posmoor.signals import U_LOAD6, U_POS3, U_POS6, U_VEL3, U_VEL6, Bus, Port, Signal
from posmoor.thrusters.rig import thruster_depth, vessel_thrusters
from posmoor.vessel.calibrate import natural_modes
from posmoor.vessel.kinematics import Rpsi

Array = NDArray[np.float64]

_UNITS6 = U_LOAD6
_H = list(H)
_U_GYRO = "rad/s (p, q, r; u, v, w are NaN)"
#: rate source -> (signal, units) the roll-pitch damping reads p and q from
_RATE_INPUTS = {"observer": ("nu_hat", U_VEL6), "gyro": ("y_gyro", _U_GYRO), "true": ("nu", U_VEL6)}
#: control.feedback -> the (position, velocity) signals the laws feed back
FEEDBACK_INPUTS = {"observer": ("eta_hat", "nu_hat"), "true-state": ("eta", "nu")}
_TWO_PI = 2.0 * np.pi
#: Flags of the controller's optional ``mode`` input (an operator's or a supervisor's mode:
#: the index in posmoor.supervision.config.MODES, a test checks they agree). Passive: no
#: thrust demand, the integrator held; damping: roll-pitch damping only; any higher mode
#: (positioning, ...) or no ``mode`` producer: the whole law.
MODE_PASSIVE, MODE_DAMPING = 0.0, 1.0


#: Deprecated, used by no law (issue 10): the depth of the CyberRig I azimuths, 23 m full
#: scale. The laws take the depth from the vessel's thrusters (thrusters.rig.thruster_depth).
CYBERRIG1_THRUSTER_DEPTH = 23.0


def _scenario_error(problems: list[str], name: str) -> ScenarioError:
    return ScenarioError(problems, name)


@dataclass
class ControlDesign:
    """Everything the laws and the stability analysis need, resolved for one scenario.

    Attributes
    ----------
    config : ControlConfig
    l_z : float
        Thruster depth, z down. [m]
    M, D, G, G_mo, D_mo : (6, 6) arrays
        Vessel mass, linear damping D_L, hydrostatics; linear mooring stiffness and damping
        (zeros without lines). [SI]
    pid : PIDGains
    D_rpd : (3, 2) array
        Zero unless mode 'pid+rpd'. [N s/rad]
    K_acc : (3, 2) array or None
        Acceleration feedback gains. [N s^2/rad]
    roll_mode, pitch_mode : (float, float)
        (w_n [rad/s], modal inertia [kg m^2]) of the moored roll and pitch modes.
    sample_time : float
        [s]
    """

    config: ControlConfig
    l_z: float
    M: Array
    D: Array
    G: Array
    G_mo: Array
    D_mo: Array
    pid: PIDGains
    D_rpd: Array
    K_acc: Array | None
    roll_mode: tuple[float, float]
    pitch_mode: tuple[float, float]
    sample_time: float


def design_control(config: ControlConfig, scenario, plant) -> ControlDesign:
    """Resolve the physical-form gains with the plant's matrices and check them.

    Raises
    ------
    ScenarioError
        Naming the ``control.*`` field: a period longer than the moored one, mode 'dp' with
        lines, a reference model too slow for the mooring, RPD gains of the destabilising sign.
    """
    v = plant.vessel
    problems: list[str] = []
    M = v.M_RB + v.M_A
    if plant.mooring is not None:
        G_mo, D_mo = np.asarray(plant.mooring.G_mo), np.asarray(plant.mooring.D_mo)
    else:
        G_mo, D_mo = np.zeros((6, 6)), np.zeros((6, 6))
    if config.mode == "dp" and plant.mooring is not None:
        problems.append(
            "control.mode = 'dp' is the no-lines reference: it needs "
            "mooring.type = none (got a mooring)"
        )
    if config.thruster_depth is not None:
        l_z = config.thruster_depth
    else:  # the mean depth of the vessel's own thrusters, at the scenario's scale
        try:
            l_z = thruster_depth(vessel_thrusters(v))
        except ValueError as err:
            problems.append(f"control.thruster_depth: not given and {err}")
            l_z = 0.0
    dt = scenario.dt
    ts = config.sample_time if config.sample_time is not None else dt
    if abs(ts / dt - round(ts / dt)) > 1e-9:
        problems.append(f"control.sample_time = {ts} s must be a whole multiple of dt = {dt} s")
    ix = np.ix_(H, H)
    p = config.pid
    if p.gains is not None:
        g = p.gains
        wn = None
        gains = PIDGains(
            np.diag(g.kp),
            np.diag(g.kd),
            np.diag(g.ki),
            np.diag(g.kp3),
            np.full(3, p.tracking_time or 10.0),
            wn,
        )
    else:
        axes = (p.surge, p.sway, p.yaw)
        try:
            gains = pid_gains_from_periods(
                [a.period for a in axes],
                [a.damping_ratio for a in axes],
                M[ix],
                (v.D_L + D_mo)[ix],
                G_mo[ix],
                [a.integral_factor for a in axes],
                [a.cubic_crossover for a in axes],
                p.tracking_time,
            )
        except ValueError as err:
            problems.append(str(err))
            gains = PIDGains(np.zeros((3, 3)), np.zeros((3, 3)), np.zeros((3, 3)))
    # Reference model against the mooring: a model much slower than the moored periods
    # would make setpoint changes (and setpoint chasing) lag the loads they answer.
    ref = config.reference
    moored = [plant.natural_periods.get(n, np.inf) for n in ("surge", "sway", "yaw")]
    moored = [T for T in moored if np.isfinite(T)]
    if not moored and gains.omega_n is not None:
        moored = list(2 * np.pi / gains.omega_n)
    if moored:
        t_long = max(moored)
        for name in ("surge", "sway", "yaw"):
            ax = getattr(ref, name)
            scale = ax.period + 2 * np.pi * ax.filter_time
            if scale > ref.max_period_ratio * t_long:
                problems.append(
                    f"control.reference.{name}: period {ax.period} s + 2 pi x filter_time "
                    f"{ax.filter_time} s = {scale:.0f} s is more than max_period_ratio = "
                    f"{ref.max_period_ratio} times the longest moored period {t_long:.0f} s; "
                    f"allowed: <= {ref.max_period_ratio * t_long:.0f} s"
                )
    modes = natural_modes(M, v.G + G_mo)
    roll = (modes[3].omega, modes[3].modal_mass) if 3 in modes else (0.0, 0.0)
    pitch = (modes[4].omega, modes[4].modal_mass) if 4 in modes else (0.0, 0.0)
    D_rpd = np.zeros((3, 2))
    K_acc = None
    r = config.rpd
    if config.rpd_on:
        try:
            d_xq, d_yp = rpd_gains_from_damping(
                r.roll_added_damping, r.pitch_added_damping, l_z, roll, pitch
            )
        except ValueError as err:
            problems.append(str(err))
            d_xq = d_yp = 0.0
        if (r.d_xq is None or r.d_yp is None) and l_z != 0.0 and not problems:
            # The energy estimate ignores the sway/surge the PID lets the roll/pitch modes
            # carry (about a third off for CyberRig I); the closed loop's eigenvalue
            # sensitivity gives the gain that adds the requested damping ratio to first order.
            d_xq, d_yp = _rpd_from_sensitivity(
                M,
                v,
                G_mo,
                D_mo,
                l_z,
                gains,
                roll,
                pitch,
                r.roll_added_damping,
                r.pitch_added_damping,
                (d_xq, d_yp),
            )
        d_xq = r.d_xq if r.d_xq is not None else d_xq
        d_yp = r.d_yp if r.d_yp is not None else d_yp
        s_xq, s_yp = damping_signs(l_z)
        if not r.allow_destabilising:
            if d_xq * s_xq < 0.0:
                problems.append(
                    f"control.rpd.d_xq = {d_xq:.4g} N s/rad removes pitch damping for thrusters "
                    f"at l_z = {l_z:g} m (a surge force at depth gives the pitch moment "
                    f"+l_z d_xq q); allowed: sign {s_xq:+.0f} (or allow_destabilising: true)"
                )
            if d_yp * s_yp < 0.0:
                problems.append(
                    f"control.rpd.d_yp = {d_yp:.4g} N s/rad removes roll damping for thrusters "
                    f"at l_z = {l_z:g} m (a sway force at depth gives the roll moment "
                    f"-l_z d_yp p); allowed: sign {s_yp:+.0f} (or allow_destabilising: true)"
                )
        D_rpd = rpd_matrix(d_xq, d_yp)
        if r.acceleration_feedback and l_z != 0.0:
            K_acc = np.zeros((3, 2))
            K_acc[0, 1] = -r.pitch_added_inertia * pitch[1] / l_z
            K_acc[1, 0] = r.roll_added_inertia * roll[1] / l_z
    if problems:
        raise _scenario_error(problems, scenario.name)
    return ControlDesign(
        config,
        float(l_z),
        M,
        v.D_L.copy(),
        v.G.copy(),
        G_mo,
        D_mo,
        gains,
        D_rpd,
        K_acc,
        roll,
        pitch,
        float(ts),
    )


def _rpd_from_sensitivity(M, v, G_mo, D_mo, l_z, gains, roll, pitch, add_roll, add_pitch, fallback):
    """(d_xq, d_yp) = added damping ratio / (d zeta / d gain) of the closed loop at zero RPD."""
    from posmoor.control.stability import StabilityModel, damping_sensitivity

    model = StabilityModel(
        M,
        v.D_L,
        v.D_Q,
        v.G,
        G_mo,
        D_mo,
        l_z,
        gains.Kp,
        gains.Kd,
        gains.Ki,
        np.zeros((3, 2)),
        None,
        1.0,
        roll,
        pitch,
    )
    out = list(fallback)
    for j, (dof, pos, add) in enumerate((("pitch", (0, 1), add_pitch), ("roll", (1, 0), add_roll))):
        unit = np.zeros((3, 2))
        unit[pos] = 1.0
        slope = damping_sensitivity(model, dof, unit)
        # keep the energy estimate if the loop disagrees on the sign (it never has)
        if slope != 0.0 and np.sign(slope) == np.sign(fallback[j] or slope):
            out[j] = add / slope
    return out[0], out[1]


class PositionMooringController:
    """PID + roll-pitch damping + wind feed-forward (thesis eq. 3.17, 3.20, 3.22, 3.23).

    Reads the fed-back position and velocity (``eta_hat``/``nu_hat`` of an observer, or the
    true ``eta``/``nu`` when ``control.feedback: true-state``); ``eta_d``/``nu_d`` (3,) of the
    reference model (without one in the diagram, the fixed ``setpoint``); the roll and pitch
    rates from the configured source; ``y_wind`` = (speed, going-to direction [rad]) of a wind
    sensor (NaN or absent: the weather history's mean wind, ``weather_wind_speed`` and
    ``weather_wind_direction``, when the scenario has one, else the scenario's mean wind); and,
    one sample late, for the
    anti-windup, ``allocation_residual`` (6,) and ``allocation_saturated``.
    Writes ``tau_pid``, ``tau_rpd``, ``tau_wff``, ``tau_demand`` (6,) [N, N m] in body axes
    (roll and pitch from the thruster depth) and ``pid_integral`` (3,).

    Parameters
    ----------
    design : ControlDesign
    setpoint : (3,) array
        [x, y, psi] held when no reference model is in the diagram. [m, m, rad]
    wind : WindParameters or None
        The vessel's wind areas (``vessel.wind``); None: no feed-forward.
    air_density : float
        [kg/m^3]
    mean_wind : (float, float)
        Scenario's mean wind (speed [m/s], going-to direction [rad]).
    """

    name = "controller"
    #: numpy-array attributes holding the block's state between samples: PID integrator z
    #: (3,) [m s, m s, rad s], acceleration filter [p_f, q_f, started] (3,) [rad/s], last
    #: demand (6,) [N, N m]
    STATE = ("pid_integral", "rate_filter", "last_demand")

    def __init__(
        self,
        design: ControlDesign,
        setpoint: Array | None = None,
        wind=None,
        air_density: float = 1.226,
        mean_wind: tuple[float, float] = (0.0, 0.0),
    ):
        self.design = design
        cfg = design.config
        self.sample_time = design.sample_time
        self.rpd_on = bool(cfg.rpd_on)
        self.B = deep_thruster_map(design.l_z)
        self.setpoint = np.zeros(3) if setpoint is None else np.asarray(setpoint, dtype=float)
        self.wff_gain = cfg.wind_feedforward.gain
        self.wind = wind
        self.air_density = float(air_density)
        self.mean_wind = (float(mean_wind[0]), float(mean_wind[1]))
        self._coeffs = None
        if wind is not None and self.wff_gain > 0.0:
            self._coeffs = load_wind_coefficients(wind.coefficients)
        # the compiled step's constants (control/kernels.py), resolved once here
        self._const = pack_controller(
            design.pid,
            cfg.pid.anti_windup,
            self.sample_time,
            self.B,
            design.D_rpd if self.rpd_on else None,
            design.K_acc if self.rpd_on else None,
            cfg.rpd.derivative_filter_time,
            self._coeffs,
            wind,
            self.wff_gain,
            self.air_density,
            self.mean_wind,
        )
        # the block's state (snapshotted by name for run --resume, see STATE)
        self.pid_integral = np.zeros(3)
        self.rate_filter = np.zeros(3)
        self.last_demand = np.zeros(6)
        self._out = np.zeros((4, 6))
        self._wind_in = np.zeros(4)
        self._wff_on = self._coeffs is not None
        self.eta_input, self.nu_input = FEEDBACK_INPUTS[cfg.feedback]
        self.inputs = {
            self.eta_input: Port((6,), U_POS6),
            self.nu_input: Port((6,), U_VEL6),
            "eta_d": Port((3,), U_POS3, optional=True),
            "nu_d": Port((3,), U_VEL3, optional=True),
            "y_wind": Port((2,), "m/s (speed), rad (going-to direction)", optional=True),
            "allocation_residual": Port((6,), U_LOAD6, delayed=True, optional=True),
            "allocation_saturated": Port((), "1", delayed=True, optional=True, default=0.0),
            "mode": Port((), "1", optional=True),
            # the weather history's mean wind, for the feed-forward without a wind sensor
            "weather_wind_speed": Port((), "m/s", optional=True),
            "weather_wind_direction": Port((), "rad", optional=True),
        }
        self.rate_input = None
        if self.rpd_on:
            self.rate_input, units = _RATE_INPUTS[cfg.rpd.rate_source]
            self.inputs[self.rate_input] = Port((6,), units)
        sig = lambda ln: Signal((6,), ("dof",), _UNITS6, ln)  # noqa: E731
        self.outputs = {
            "tau_demand": sig("thrust demand tau_pid + tau_rpd + tau_wff, body axes"),
            "tau_pid": sig("nonlinear PID part of the demand (thesis eq. 3.17)"),
            "tau_rpd": sig("roll-pitch damping part of the demand (thesis eq. 3.22, 3.39)"),
            "tau_wff": sig("wind feed-forward part of the demand (thesis eq. 3.20)"),
            "pid_integral": Signal(
                (3,),
                ("dof_h",),
                "m s (x, y), rad s (psi)",
                "PID integrator state z (thesis eq. 3.18c)",
            ),
        }

    def reset(self, t0: float, bus: Bus) -> None:
        self.pid_integral[:] = 0.0
        self.rate_filter[:] = 0.0
        self.last_demand[:] = 0.0
        # which optional inputs the diagram connects (fixed for the run), and the bus
        # arrays read and written every sample (the bus's arrays never move during a run)
        guided = "eta_d" in bus
        flags = ("y_wind" in bus, "allocation_residual" in bus, "allocation_saturated" in bus)
        self._flags = np.array(flags, dtype=np.int64)
        nan6 = np.full(6, np.nan)
        self._in = (
            bus[self.eta_input],
            bus[self.nu_input],
            bus["eta_d"] if guided else self.setpoint,
            bus["nu_d"] if guided else np.zeros(3),
            bus[self.rate_input] if self.rate_input is not None else nan6,
            bus["y_wind"] if flags[0] else np.full(2, np.nan),
            bus["allocation_residual"] if flags[1] else np.zeros(6),
        )
        self._sat = bus["allocation_saturated"] if flags[2] else np.zeros(())
        self._dst = tuple(bus[k] for k in ("tau_pid", "tau_rpd", "tau_wff", "tau_demand"))
        self._dst_z = bus["pid_integral"]
        for d in self._dst:
            d[...] = 0.0
        self._dst_z[...] = 0.0
        # an operator's or supervisor's mode (optional input): passive or damping only
        self._moded = "mode" in bus
        self._mode = bus["mode"] if self._moded else np.full((), np.nan)
        self._weather = (
            (bus["weather_wind_speed"], bus["weather_wind_direction"])
            if "weather_wind_speed" in bus and "weather_wind_direction" in bus
            else None
        )

    def retune_mooring(self, G_old: Array, G_new: Array) -> Array:
        """Keep the designed closed-loop periods when the mooring stiffness changes (line-break
        recovery, issue 13): ``K_p = M w_n^2 - G_mo`` (eq. 3.17 tuning) becomes
        ``K_p + G_old - G_new`` on the diagonal of surge, sway and yaw, at least 0.

        Parameters
        ----------
        G_old, G_new : (6, 6) arrays
            Mooring stiffness the gains were designed with, and the new one. [N/m, N m/rad]

        Returns
        -------
        (3, 3) array
            The new K_p. [N/m, N m/rad]
        """
        kp = self._const[0][0]  # the compiled step reads the gains from this stack
        d = np.diag(np.asarray(G_old)[np.ix_(H, H)] - np.asarray(G_new)[np.ix_(H, H)])
        np.fill_diagonal(kp, np.maximum(np.diag(kp) + d, 0.0))
        return kp.copy()

    def _relative_wind(self, nu: Array, psi: float) -> None:
        """[on, u_rw, v_rw, gamma_rw] of this sample into ``self._wind_in`` (eq. 2.11).

        The sensor's wind when it has a finite sample, else the scenario's mean; the angle
        with NumPy's arctan2, as :func:`~posmoor.environment.wind.relative_wind_angle`.
        """
        wi = self._wind_in
        y = self._in[5]
        if self._flags[0] and math.isfinite(y[0]) and math.isfinite(y[1]):
            speed, direction = float(y[0]), float(y[1])
        elif self._weather is not None and math.isfinite(float(self._weather[0])):
            speed, direction = float(self._weather[0]), float(self._weather[1])
        else:
            speed, direction = self.mean_wind
        if speed <= 0.0:
            wi[0] = 0.0
            return
        u = nu[0] - speed * np.cos(direction - psi)
        v = nu[1] - speed * np.sin(direction - psi)
        gam = float(np.arctan2(v, u)) % _TWO_PI
        wi[0], wi[1], wi[2], wi[3] = 1.0, u, v, 0.0 if gam >= _TWO_PI else gam

    def start_integral(self, eta: Array, thrust: Array) -> bool:
        """Start the PID integrator so that the demand at rest at ``eta`` is ``thrust``.

        At rest (nu = 0, rates 0) at the equilibrium ``eta`` (6,) [m, rad] the demand is
        ``tau_P + tau_I + tau_wff`` (eq. 3.17, 3.20); ``tau_I = -R^T(psi) K_i z`` (eq. 3.18c)
        must supply what the rest lacks of the equilibrium's mean thrust [X, Y, N] (the
        horizontal part of ``thrust`` (6,) [N, N m]), so the thrust is continuous from t = 0.
        Call after :meth:`reset`. Returns False (integrator left empty) when some axis has no
        integral action.
        """
        gains = self.design.pid
        ki = np.diag(gains.Ki)
        if np.any(ki <= 0.0):
            return False
        eta_h = np.asarray(eta, dtype=float)[_H]
        zero = np.zeros(3)
        rest = NonlinearPID(gains).force(eta_h, zero, self.setpoint, zero)  # z = 0
        if self._coeffs is not None:
            y = self._in[5]
            if self._flags[0] and math.isfinite(y[0]) and math.isfinite(y[1]):
                speed, direction = float(y[0]), float(y[1])
            else:
                speed, direction = self.mean_wind
            rest = rest + wind_feedforward(
                speed,
                direction,
                float(eta_h[2]),
                zero,
                self._coeffs,
                self.wind,
                self.air_density,
                self.wff_gain,
            )
        R = Rpsi(float(eta_h[2]))
        self.pid_integral[:] = -(R @ (np.asarray(thrust, dtype=float)[_H] - rest)) / ki
        self._dst_z[:] = self.pid_integral
        return True

    def update(self, t: float, bus: Bus) -> None:
        # PID (eq. 3.17-3.19) + RPD (eq. 3.22) + wind FF (eq. 3.20) in one compiled call;
        # NonlinearPID, RollPitchDamping and wind_feedforward are its readable reference.
        # Without a mode input the engine runs this sample fused with the allocation's
        # (posmoor.simulation.chain.chain_step): a change here goes there too
        d_pid, d_rpd, d_wff, d_dem = self._dst
        mode = float(self._mode)
        if mode == MODE_PASSIVE:  # no demand, the integrator held
            for d in self._dst:
                d[:] = 0.0
            self.last_demand[:] = 0.0
            return
        eta, nu, eta_d, nu_d, rates, _, residual = self._in
        if self._wff_on:
            self._relative_wind(nu, float(eta[5]))
        out = self._out
        held = self.pid_integral.copy() if mode == MODE_DAMPING else None
        controller_step(
            eta,
            nu,
            eta_d,
            nu_d,
            rates,
            self._wind_in,
            residual,
            float(self._sat),
            self._flags,
            *self._const,
            self.pid_integral,
            self.rate_filter,
            self.last_demand,
            out,
        )
        if held is not None:  # damping: roll-pitch damping only, the integrator held
            self.pid_integral[:] = held
            d_pid[:] = 0.0
            d_rpd[:] = out[1]
            d_wff[:] = 0.0
            d_dem[:] = out[1]
            self.last_demand[:] = out[1]
            return
        d_pid[:] = out[0]
        d_rpd[:] = out[1]
        d_wff[:] = out[2]
        d_dem[:] = out[3]
        self._dst_z[:] = self.pid_integral


class IdealActuator:
    """Thrusters without dynamics: the plant gets ``tau_demand`` (for tests and studies).

    Optionally saturates the horizontal demand [X, Y, N] at ``limits`` (inside the time
    window ``saturation_window``) and lags it by a first-order time constant; the roll and
    pitch moments are recomputed from the delivered horizontal force at the thruster depth.
    Writes ``tau_thrusters`` (6,), ``allocation_residual`` (6,; demand minus delivered in
    surge, sway, yaw) and ``allocation_saturated`` (bool), like an allocator would.

    Parameters
    ----------
    sample_time : float
        [s]
    l_z : float
        Thruster depth, z down. [m]
    limits : (3,) array or None
        |X|, |Y|, |N| limits. [N, N, N m]
    saturation_window : (t_on, t_off) or None
        When the limits apply; None: always. [s]
    time_constant : float
        First-order thrust lag, 0 for none. [s]
    """

    name = "ideal_actuator"
    STATE = ("_h",)  # mutable state, for checkpoints

    def __init__(
        self,
        sample_time: float,
        l_z: float,
        limits: Array | None = None,
        saturation_window: tuple[float, float] | None = None,
        time_constant: float = 0.0,
    ):
        self.sample_time = float(sample_time)
        self.B = deep_thruster_map(l_z)
        self.limits = None if limits is None else np.asarray(limits, dtype=float)
        self.window = saturation_window
        self.time_constant = float(time_constant)
        self._h = np.zeros(3)
        self.inputs = {"tau_demand": Port((6,), _UNITS6)}
        self.outputs = {
            "tau_thrusters": Signal(
                (6,), ("dof",), _UNITS6, "load the plant gets from the actuator", record=False
            ),
            "tau_thrusters_cmd": Signal(
                (6,), ("dof",), _UNITS6, "load delivered by the ideal actuator"
            ),
            "allocation_residual": Signal(
                (6,), ("dof",), _UNITS6, "demand minus delivered (surge, sway, yaw)", record=False
            ),
            "allocation_saturated": Signal(
                (), (), "1", "1 while the limits clip the demand", record=False
            ),
        }

    def reset(self, t0: float, bus: Bus) -> None:
        self._h = np.zeros(3)
        bus["tau_thrusters"] = np.zeros(6)
        bus["allocation_residual"] = np.zeros(6)
        bus["allocation_saturated"] = 0.0

    def update(self, t: float, bus: Bus) -> None:
        d = bus["tau_demand"][_H]
        if self.time_constant > 0.0:
            a = np.exp(-self.sample_time / self.time_constant)
            self._h = a * self._h + (1.0 - a) * d
        else:
            self._h = d.copy()
        out = self._h
        sat = False
        on = self.window is None or (self.window[0] <= t < self.window[1])
        if self.limits is not None and on:
            out = np.clip(self._h, -self.limits, self.limits)
            sat = bool(np.any(out != self._h))
        res = np.zeros(6)
        res[_H] = d - out
        tau = self.B @ out
        bus["tau_thrusters"] = tau
        bus["tau_thrusters_cmd"] = tau
        bus["allocation_residual"] = res
        bus["allocation_saturated"] = float(sat)


def build_blocks(config: ControlConfig, scenario, plant) -> list:
    """The guidance and control blocks of a scenario: [reference model, controller].

    Empty for mode 'passive'. Thrusters (allocation and dynamics, or :class:`IdealActuator`)
    follow in the engine's list; an observer, when used, precedes them. The vessel's wind
    data, the air density and the mean wind are handed to the controller here (build time).
    """
    if config.mode == "passive":
        return []
    design = design_control(config, scenario, plant)
    ref = config.reference
    setpoint = np.array([ref.setpoint[0], ref.setpoint[1], np.deg2rad(ref.heading_deg)])
    refm = reference_model_from_config(
        ref, setpoint, design.sample_time, FEEDBACK_INPUTS[config.feedback][0]
    )
    wind = (
        scenario.wind.speed,
        float(np.deg2rad(scenario.wind.direction_deg)),
    )
    ctl = PositionMooringController(design, setpoint, plant.vessel.wind, scenario.air_density, wind)
    return [refm, ctl]


#: Signals this package's blocks can produce, and what in a scenario switches them on.
PROVIDES = {
    "tau_demand": "a controller (control.mode: pid, pid+rpd, dp or backstepping)",
    "allocation_residual": "the allocation (thrusters.enabled: true) or the ideal actuator",
    "tau_thrusters": "the thrusters (thrusters.enabled: true) or the ideal actuator",
}


def scenario_blocks(scenario, plant) -> list:
    """The reference model and the law of a scenario's ``control`` section, and an
    :class:`IdealActuator` when no thrusters are configured (the demand delivered exactly)."""
    ctl = scenario.control
    if ctl is None or ctl.mode == "passive":
        return []
    if ctl.mode == "backstepping":
        bcfg = scenario.backstepping or BacksteppingConfig()
        validate_backstepping(bcfg, scenario)
        # the reference model and the actuator design of a PID set-up; the law itself
        # replaces the PID
        cb = build_blocks(ctl.model_copy(update={"mode": "pid"}), scenario, plant)
        design = cb[-1].design
        cb[-1] = BacksteppingBlock(bcfg, plant.mooring_system, plant.vessel, feedback=ctl.feedback)
    else:
        cb = build_blocks(ctl, scenario, plant)
        design = cb[-1].design
        if getattr(scenario, "supervisor", None) is not None:  # issue 13: modes switched
            from posmoor.control.hybrid import hybrid_controller

            cb[-1] = hybrid_controller(cb[-1], scenario, plant)
    th = scenario.thrusters
    if th is None or not th.enabled:
        cb.append(IdealActuator(design.sample_time, design.l_z))
    return cb
