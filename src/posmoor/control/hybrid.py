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
from posmoor.signals import Bus, Port
from posmoor.supervision.config import MODES, SupervisorConfig
from posmoor.supervision.supervisor import BumplessTransfer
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
    """

    name = "controller"
    #: its own state and the laws' (restored in place by run --resume)
    STATE = ("_last_mode", "bt", "inner", "dp", "bs")

    def __init__(self, inner, config: SupervisorConfig, reliability=None, dp_assist=None):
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

    def reset(self, t0: float, bus: Bus) -> None:
        self.inner.reset(t0, bus)
        if self.dp is not None:
            self.dp.reset(t0, bus)
        if self.bs is not None:
            self.bs.reset(t0, bus)
            bus["tau_demand"] = np.zeros(6)
        self.bt = BumplessTransfer(np.asarray(self.config.transfer_rate, dtype=float))
        self._last_mode = np.array([float(MODES.index(self.config.initial_mode))])

    def _hand_over(self, mode: int, last: int, bus: Bus) -> None:
        """Start the new mode's law from the present state (module docstring)."""
        out = self.bt.output
        if mode == POSITIONING and last not in THRUSTING:
            self.inner.pid_integral[:] = 0.0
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
        if mode == POSITIONING:
            self.inner.update(t, bus)
            demand = self._B_pinv @ bus["tau_demand"]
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
            else:
                demand = np.zeros(3)
        out = bt.step(t, demand)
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
    return HybridController(inner, sup, reliability=bs, dp_assist=dp)
