"""Mode controllers of hybrid position mooring, switched by the supervisor's ``mode``.

:class:`HybridController` takes the place of the position-mooring controller when a
scenario has a ``supervisor:`` section. It reads ``mode`` (flag of
:data:`posmoor.supervision.config.MODES`) and applies, in the horizontal plane:

- ``passive`` (0): no thrust; the mooring alone holds the rig, thrusters on standby.
- ``damping`` (1): velocity feedback on the slow motions only,
  ``tau = -g_d K_d nu_hat`` (``g_d = supervisor.damping_gain`` times the PID's derivative
  gain, on the observer's wave-filtered body velocity): it damps the slow-drift oscillation
  and leaves the mean load to the mooring.
- ``positioning`` (2): the PID (+ roll-pitch damping, + wind feed-forward) of the scenario's
  ``control`` section, thesis eq. 3.17-3.23.
- ``reliability`` (3): the reliability-based backstepping law
  (:class:`posmoor.control.backstepping.BacksteppingBlock`, thesis eq. 3.53-3.54) with the
  scenario's ``backstepping`` settings: it cancels the catenaries' model load, adapts an
  estimate of the environmental load, and its barrier keeps every line's reliability index
  above ``backstepping.threshold``. Its ramp ``f`` fades it out where the margins are large,
  so a scenario that wants the law fully on whenever the supervisor picks it sets
  ``backstepping.ramp_full`` / ``ramp_off`` above the margins it expects (hybrid-storm does).
  Its margins subtract the dynamic allowance D_i of eq. 3.47 only when a setpoint-chasing
  block feeds it the window statistics; alone it guards the quasi-static index and lets the
  lines carry more of the load than the PID, which is why the built-in supervised scenarios
  ask for dp-assist, not reliability, on tension margins and line breaks. Needs catenary
  lines (``mooring.layout``); without them a rule asking for reliability is refused when
  the blocks are built.
- ``dp-assist`` (4): a DP law with its own gains, ``supervisor.dp_assist``: the same
  nonlinear PID (+RPD, + wind feed-forward) structure designed for shorter periods (70/70/60 s
  by default, against 100/100/90 s for positioning) and a three times stronger integral
  (``K_i = 0.3 K_p w_n``). The integral takes over the mean environmental load from lines
  that can no longer hold it and brings the rig back to the setpoint, where each line sits at
  its pretension; the stiffer proportional part limits the excursions that load the lines.

**Bumpless transfer.** At every switch the commanded [X, Y, N] leaves its last value and
moves to the new mode's demand no faster than ``supervisor.transfer_rate``
(:class:`posmoor.supervision.supervisor.BumplessTransfer`). Entering positioning from a
mode without integral action (passive, damping) starts the integrator from zero, so the
integral cannot hold a windup from a stretch in which the PID was not in the loop. Entering
positioning or dp-assist from another thrusting mode (positioning, reliability, dp-assist)
starts that PID's integrator where the demand at rest equals the thrust being delivered
(:meth:`~posmoor.control.blocks.PositionMooringController.start_integral`), and entering
reliability sets the law's load estimate so its demand equals the last one: the thrusters
keep carrying the mean load across the switch instead of dropping it and taking it up again.

**Positioning from the mean position (opt-in, ``supervisor.positioning_reference:
mean-position``).** Positioning entered from passive or damping does not take the rig back to
the scenario's setpoint: a PID started there sees the whole excursion as error, and once the
rig is back at the setpoint the thrusters carry the whole mean environmental load and fight
every slow-drift swing with it (in the thesis-study sea that peaked at 100 % of the installed
power, docs/supervision.md). Instead the controller low-passes the position estimate
(``mean_position_time_constant``, first order, updated in every mode): in passive and damping,
which add no mean thrust, that is the rig's mean position, where the lines hold the mean load.
At the switch the PID's reference starts at rest at the present estimate (so the proportional
part starts at zero and the integrator at zero) and moves to that mean position, frozen at the
switch, through a copy of the scenario's reference model (thesis eq. 3.51-3.52, its periods
and speed and acceleration limits). The thrusters then add stiffness and damping against the
slow-drift swings without taking the mean load off the lines. Heading keeps the scenario's
reference. Positioning entered from a thrusting mode (dp-assist, reliability) keeps the
scenario's reference and the load hand-over above.

**Thrust bias (opt-in, ``supervisor.thrust_bias``).** Damping and positioning from the mean
position ask for little thrust whose direction turns with the slow velocity; a small demand
that reverses sends the azimuths round, and while they turn the allocation meets it with large
opposing thrusts (measured in the thesis-study sea: 1.5-3 MN of commanded thrust for
0.04-0.7 MN of demand, 30-57 % of installed power for a few seconds). A constant thrust of
``thrust_bias`` newtons from the rig's mean position towards the setpoint (in body axes) is
added to those demands, as DP systems bias their thrusters at low load, so the demand keeps
its direction and the azimuths stay aligned; the bias takes that much of the mean load off the
lines (it costs fuel: about 0.6 MW for 0.3 MN on CyberRig I's eight units).

**Power limit (opt-in, ``supervisor.power_limit``).** As a power management system does, the
[X, Y, N] demand of every mode is scaled down (direction kept) so that its steady thruster
power, :class:`posmoor.thrusters.power.PowerLimit`, stays at most ``power_limit`` times the
installed power; the limit is applied to the mode's demand before the bumpless transfer and
to the transfer's output (a rate-bounded path between two demands inside the limit can leave
it), so the commanded demand never exceeds it.

**Stability across switches (dwell time).** Each mode's closed loop is exponentially stable on
its own: passive and damping are the moored rig (stable through its line stiffness and
hydrodynamic damping) with added damping; positioning and dp-assist are PID loops designed
for the given periods and damping ratios on the moored plant (thesis section 3.4, checked by
``posmoor stability``); reliability has the Lyapunov function of the backstepping design.
Let ``V_p`` be a Lyapunov function of mode p with ``dV_p/dt <= -2 lambda0 V_p`` and
``V_p <= mu V_q`` for all modes p, q. Between switches V decays by ``exp(-2 lambda0 tau)``, and
at a switch it grows at most by mu, so after N switches in ``(t0, t)``
``V(t) <= mu^N exp(-2 lambda0 (t - t0)) V(t0)``. The supervisor keeps consecutive switches at
least ``dwell_time`` apart (immediate escalations aside, at most ``len(MODES) - 1`` in a
row), so ``N <= N0 + (t - t0)/dwell_time`` and the switched loop is exponentially stable
whenever ``dwell_time > ln(mu) / (2 lambda0)`` (Hespanha and Morse 1999; re-derived in
:mod:`posmoor.supervision.supervisor`, whose ``dwell_time_bound`` computes the bound for
linear modes). Bumpless transfer keeps the jump of the plant's input at a switch bounded, which
keeps mu finite in practice.
"""

from __future__ import annotations

import numpy as np

from posmoor.control.pid import H
from posmoor.guidance.reference_model import ReferenceModel, reference_model_from_config
from posmoor.signals import Bus, Port
from posmoor.supervision.config import MODES, SupervisorConfig
from posmoor.supervision.supervisor import BumplessTransfer
from posmoor.thrusters.power import PowerLimit
from posmoor.vessel.kinematics import Rpsi

_H = list(H)
#: Mode flags (index in MODES).
PASSIVE, DAMPING, POSITIONING, RELIABILITY, DP_ASSIST = range(5)
#: Modes that deliver thrust for the mean load (a switch between them hands the load over).
THRUSTING = frozenset({POSITIONING, RELIABILITY, DP_ASSIST})


class HybridController:
    """The position-mooring controller switched between modes (see the module docstring).

    Parameters
    ----------
    inner : PositionMooringController
        The scenario's PID controller (its design, gains and inputs): the positioning law.
    config : SupervisorConfig
        For the initial mode and the transfer rate.
    reliability : BacksteppingBlock, optional
        The reliability law; None: no rule may ask for reliability.
    dp_assist : PositionMooringController, optional
        The dp-assist law (own gains); None: no rule may ask for dp-assist.
    power_limit : PowerLimit, optional
        The power management limit on the demand (module docstring); None: no limit.
    reference_model : ReferenceModel, optional
        A copy of the scenario's reference model, run by this controller for positioning from
        the mean position (``supervisor.positioning_reference: mean-position``); None: the
        positioning PID follows the scenario's reference.
    """

    name = "controller"
    #: its own state and the laws' (restored in place by run --resume)
    STATE = ("_last_mode", "bt", "inner", "dp", "bs", "_mean_pos", "_target", "_chase", "_ref")

    def __init__(
        self,
        inner,
        config: SupervisorConfig,
        reliability=None,
        dp_assist=None,
        power_limit: PowerLimit | None = None,
        reference_model: ReferenceModel | None = None,
    ):
        self.inner = inner
        self.design = inner.design
        self.sample_time = inner.sample_time
        self.config = config
        self.bs = reliability
        self.dp = dp_assist
        self.inputs = dict(inner.inputs)
        self.inputs["mode"] = Port((), "1")
        self.outputs = dict(inner.outputs)
        if self.bs is not None:
            for k, p in self.bs.inputs.items():
                self.inputs.setdefault(k, p)
            for k, s in self.bs.outputs.items():
                self.outputs.setdefault(k, s)
        self.Kd = config.damping_gain * np.asarray(inner.design.pid.Kd, dtype=float)
        self.B = inner.B
        self._B_pinv = np.linalg.pinv(self.B)  # tau_demand = B v -> v (B has full column rank)
        self.bt = BumplessTransfer(np.asarray(self.config.transfer_rate, dtype=float))
        self._last_mode = np.zeros(1)
        self.limit = power_limit
        self._ref = reference_model
        # positioning from the mean position: the low-passed estimate [x, y, psi] [m, rad]
        # (psi unused), the reference's target frozen at the switch, 1.0 while the own
        # reference drives the PID, and the reference the PID reads (eta_d, nu_d)
        self._mean_pos = np.full(3, np.nan)
        self._target = np.zeros(3)
        self._chase = np.zeros(1)
        self._eta_ref = np.zeros(3)
        self._nu_ref = np.zeros(3)
        self._a_ref = np.zeros(3)
        self._alpha = -np.expm1(-self.sample_time / config.mean_position_time_constant)
        self.bias = float(config.thrust_bias)
        self._track = self._ref is not None or self.bias > 0.0

    def reset(self, t0: float, bus: Bus) -> None:
        self.inner.reset(t0, bus)
        if self.dp is not None:
            self.dp.reset(t0, bus)
        if self.bs is not None:
            self.bs.reset(t0, bus)
            bus["tau_demand"] = np.zeros(6)
        self.bt = BumplessTransfer(np.asarray(self.config.transfer_rate, dtype=float))
        self._last_mode = np.array([float(MODES.index(self.config.initial_mode))])
        self._chase[0] = 0.0
        eta = bus[self.inner.eta_input]
        self._mean_pos[:] = eta[_H] if np.all(np.isfinite(eta[_H])) else np.nan
        if self._ref is not None:
            self._reset_reference(bus)

    def _reset_reference(self, bus: Bus) -> None:
        """Let the positioning PID read this controller's reference instead of the scenario's.

        The PID reads its reference through the (eta_d, nu_d) entries of the input tuple its
        reset built; they become this controller's arrays, which copy the scenario's
        reference except while positioning runs from the mean position.
        """
        inner = self.inner
        ins = getattr(inner, "_in", None)
        if not (isinstance(ins, tuple) and len(ins) == 7 and np.shape(ins[2]) == (3,)):
            raise RuntimeError(
                "supervisor.positioning_reference = 'mean-position' needs the positioning "
                "PID's input layout (eta, nu, eta_d, nu_d, rates, wind, residual)"
            )
        self._scn_ref = (ins[2], ins[3])
        self._eta_ref[:] = ins[2]
        self._nu_ref[:] = ins[3]
        inner._in = (*ins[:2], self._eta_ref, self._nu_ref, *ins[4:])
        self._ref._eta_r = self._target
        self._ref._dst = (self._eta_ref, self._nu_ref, self._a_ref)

    def _track_mean_position(self, bus: Bus) -> None:
        """One step of the first-order low-pass of the position estimate (x, y)."""
        eta = bus[self.inner.eta_input]
        x = eta[_H]
        if not np.all(np.isfinite(x[:2])):
            return
        m = self._mean_pos
        if not np.all(np.isfinite(m[:2])):
            m[:] = x
        else:
            m[:2] += self._alpha * (x[:2] - m[:2])
            m[2] = x[2]

    def _bias_force(self, bus: Bus) -> np.ndarray:
        """The thrust bias [X, Y] in body axes: ``supervisor.thrust_bias`` from the mean
        position towards the setpoint (zero within 0.5 m of it). [N]"""
        d = self.inner.setpoint[:2] - self._mean_pos[:2]
        r = float(np.hypot(d[0], d[1]))
        psi = float(bus[self.inner.eta_input][5])
        if not (r > 0.5 and np.isfinite(psi)):
            return np.zeros(2)
        return self.bias * (Rpsi(psi)[:2, :2].T @ (d / r))

    def _start_reference(self, bus: Bus) -> None:
        """Positioning from passive or damping: the reference at rest at the estimate, moving
        to the mean position (module docstring)."""
        eta = bus[self.inner.eta_input][_H]
        m = self._mean_pos
        if not (np.all(np.isfinite(eta)) and np.all(np.isfinite(m[:2]))):
            self._chase[0] = 0.0
            return
        self._target[:2] = m[:2]
        self._target[2] = self._scn_ref[0][2]
        st = self._ref.state
        st[0:3] = eta
        st[3:6] = eta
        st[6:9] = 0.0
        self._ref.a_d[:] = 0.0
        self._eta_ref[:] = eta
        self._nu_ref[:] = 0.0
        self._chase[0] = 1.0

    def _hand_over(self, mode: int, last: int, bus: Bus) -> None:
        """Start the new mode's law from the present state (module docstring)."""
        out = self.bt.output
        if self._ref is not None:
            self._chase[0] = 0.0
        if mode == POSITIONING and last not in THRUSTING:
            self.inner.pid_integral[:] = 0.0
            if self._ref is not None:
                self._start_reference(bus)
        elif mode in (POSITIONING, DP_ASSIST) and last in THRUSTING:
            law = self.inner if mode == POSITIONING else self.dp
            law.start_integral(bus[law.eta_input], self.B @ out)
        elif mode == RELIABILITY:
            bs = self.bs
            eta, nu = bus[bs.eta_input], bus[bs.nu_input]
            if not (np.all(np.isfinite(eta)) and np.all(np.isfinite(nu))):
                return
            act, allowance, scale = bs._line_stats(bus)
            r = bs.evaluate(eta, nu, *bs._reference(bus), act, allowance, scale)
            # tau = ... - R^T b_hat: the estimate that makes the law's demand the last one
            b = bs.b_hat + Rpsi(float(eta[5])) @ (r["tau"] - out)
            bs.b_hat = np.clip(b, -bs.bias_box, bs.bias_box)

    def update(self, t: float, bus: Bus) -> None:
        mode = int(round(float(bus["mode"])))
        last = int(self._last_mode[0])
        bt = self.bt
        if mode != last:
            if (mode == RELIABILITY and self.bs is None) or (mode == DP_ASSIST and self.dp is None):
                raise RuntimeError(f"mode {MODES[mode]} has no law in this scenario")
            bt.switch()
            self._hand_over(mode, last, bus)
        if self._track:
            self._track_mean_position(bus)
        if mode == POSITIONING:
            if self._ref is not None:
                if self._chase[0] == 1.0:
                    self._ref.update(t, bus)  # writes self._eta_ref, self._nu_ref
                else:
                    self._eta_ref[:] = self._scn_ref[0]
                    self._nu_ref[:] = self._scn_ref[1]
            self.inner.update(t, bus)
            demand = self._B_pinv @ bus["tau_demand"]
            if self.bias > 0.0 and self._chase[0] == 1.0:
                demand[:2] += self._bias_force(bus)
        elif mode == DP_ASSIST:
            self.dp.update(t, bus)
            demand = self._B_pinv @ bus["tau_demand"]
        elif mode == RELIABILITY:
            z6 = np.zeros(6)
            for k in ("tau_pid", "tau_rpd", "tau_wff"):
                bus[k] = z6
            self.bs.update(t, bus)
            # the law's demand is [X, Y, N] through the deep-thruster map (roll/pitch follow)
            demand = self._B_pinv @ bus["tau_demand"]
        else:
            z6 = np.zeros(6)
            for k in ("tau_pid", "tau_rpd", "tau_wff"):
                bus[k] = z6
            if mode == DAMPING:
                nu = bus[self.inner.nu_input][_H]
                demand = -self.Kd @ np.where(np.isfinite(nu), nu, 0.0)
                if self.bias > 0.0:
                    demand[:2] += self._bias_force(bus)
            else:
                demand = np.zeros(3)
        lim = self.limit
        if lim is not None:
            demand = lim.scale(demand)
        out = bt.step(t, demand)
        if lim is not None and lim.power(out) > lim.limit:
            out = lim.scale(out)
            bt.output = out
        self._last_mode[0] = mode
        bus["tau_demand"] = self.B @ out


def hybrid_controller(inner, scenario, plant) -> HybridController:
    """The :class:`HybridController` of a scenario with a ``supervisor:`` section.

    Builds the reliability law (``scenario.backstepping`` or its defaults, at the
    controller's sample time) when the scenario has catenary lines, and the dp-assist PID from
    ``supervisor.dp_assist`` (the scenario's ``control`` section otherwise).

    Raises
    ------
    ValueError
        When a rule or the initial/default mode asks for reliability without catenary lines
        (``mooring.layout``), naming the field.
    """
    from posmoor.control.backstepping import BacksteppingBlock, BacksteppingConfig
    from posmoor.control.backstepping import validate as validate_backstepping
    from posmoor.control.blocks import PositionMooringController, design_control
    from posmoor.control.config import AxisPeriods, PIDConfig

    sup: SupervisorConfig = scenario.supervisor
    ctl = scenario.control
    wanted = {sup.initial_mode, sup.default_mode} | {r.mode for r in sup.rules}
    bs = None
    system = plant.mooring_system
    if system is not None:
        bcfg = (scenario.backstepping or BacksteppingConfig()).model_copy(
            update={"sample_time": inner.sample_time}
        )
        validate_backstepping(bcfg, scenario)
        bs = BacksteppingBlock(bcfg, system, plant.vessel, feedback=ctl.feedback)
    elif "reliability" in wanted:
        raise ValueError(
            "supervisor: a rule asks for mode 'reliability' (the backstepping law), which needs "
            "catenary lines; mooring.layout is not set (allowed: a layout, or no reliability rule)"
        )
    g = sup.dp_assist
    axes = [
        AxisPeriods(period=T, damping_ratio=g.damping_ratio, integral_factor=g.integral_factor)
        for T in g.periods
    ]
    pid = PIDConfig(surge=axes[0], sway=axes[1], yaw=axes[2], anti_windup=ctl.pid.anti_windup)
    dcfg = ctl.model_copy(update={"pid": pid})
    design = design_control(dcfg, scenario, plant)
    ref = ctl.reference
    setpoint = np.array([ref.setpoint[0], ref.setpoint[1], np.deg2rad(ref.heading_deg)])
    wind = (scenario.wind.speed, float(np.deg2rad(scenario.wind.direction_deg)))
    dp = PositionMooringController(design, setpoint, plant.vessel.wind, scenario.air_density, wind)
    limit = None
    if sup.power_limit is not None:
        from posmoor.thrusters.rig import vessel_thrusters

        try:
            limit = PowerLimit(vessel_thrusters(plant.vessel), sup.power_limit)
        except ValueError as e:
            raise ValueError(
                f"supervisor.power_limit = {sup.power_limit}: needs the rig's thruster data "
                f"({e}); allowed: a vessel with extras.thrusters, or no power_limit"
            ) from None
    refm = None
    if sup.positioning_reference == "mean-position":
        # a copy of the scenario's reference model (as control/blocks.py builds it), run by
        # the hybrid controller itself from the position at the switch
        refm = reference_model_from_config(ref, setpoint, inner.sample_time, inner.eta_input)
    return HybridController(
        inner, sup, reliability=bs, dp_assist=dp, power_limit=limit, reference_model=refm
    )
