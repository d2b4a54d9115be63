"""Mode controllers of hybrid position mooring, switched by the supervisor's ``mode``.

:class:`HybridController` takes the place of the position-mooring controller when a
scenario has a ``supervisor:`` section. It reads ``mode`` (flag of
:data:`posmoor.supervision.config.MODES`) and applies, in the horizontal plane:

- ``passive`` (0): no thrust; the mooring alone holds the rig, thrusters on standby.
- ``damping`` (1): velocity feedback on the slow motions only,
  ``tau = -K_d nu_hat`` (the PID's derivative gain on the observer's wave-filtered body
  velocity): it damps the slow-drift oscillation and leaves the mean load to the mooring.
- ``positioning`` (2): the PID (+ roll-pitch damping, + wind feed-forward) of the scenario's
  ``control`` section, thesis eq. 3.17-3.23.
- ``reliability`` (3) and ``dp-assist`` (4): in this version the same PID law as
  positioning (the backstepping law and a DP-assist gain set are not switched in yet).

**Bumpless transfer.** At every switch the commanded [X, Y, N] leaves its last value and
moves to the new mode's demand no faster than ``supervisor.transfer_rate``
(:class:`posmoor.supervision.supervisor.BumplessTransfer`). Entering a PID mode from a
non-PID one starts the integrator from zero, so the integral cannot hold a windup from a
stretch in which the PID was not in the loop.

**Stability across switches.** Each mode's closed loop is exponentially stable on its own
(passive and damping: the moored rig with added damping; PID: thesis section 3.4); the
supervisor's dwell time keeps the switching slow enough for the whole to stay stable
(average-dwell-time argument, :mod:`posmoor.supervision.supervisor`).
"""

from __future__ import annotations

import numpy as np

from posmoor.control.pid import H
from posmoor.signals import Bus, Port
from posmoor.supervision.config import MODES, SupervisorConfig
from posmoor.supervision.supervisor import BumplessTransfer

_H = list(H)
#: Modes whose law is the PID (positioning, reliability, dp-assist).
PID_MODES = frozenset({2, 3, 4})


class HybridController:
    """The position-mooring controller switched between modes (see the module docstring).

    Parameters
    ----------
    inner : PositionMooringController
        The scenario's PID controller (its design, gains and inputs).
    config : SupervisorConfig
        For the initial mode and the transfer rate.
    """

    name = "controller"
    #: its own state and the inner controller's (restored in place by run --resume)
    STATE = ("_last_mode", "_out", "_active", "pid_integral", "rate_filter", "last_demand")

    @property
    def pid_integral(self) -> np.ndarray:
        return self.inner.pid_integral

    @property
    def rate_filter(self) -> np.ndarray:
        return self.inner.rate_filter

    @property
    def last_demand(self) -> np.ndarray:
        return self.inner.last_demand

    def __init__(self, inner, config: SupervisorConfig):
        self.inner = inner
        self.design = inner.design
        self.sample_time = inner.sample_time
        self.config = config
        self.inputs = dict(inner.inputs)
        self.inputs["mode"] = Port((), "1")
        self.outputs = dict(inner.outputs)
        self.Kd = np.asarray(inner.design.pid.Kd, dtype=float)
        self.B = inner.B
        self._B_pinv = np.linalg.pinv(self.B)  # tau_demand = B v -> v (B has full column rank)

    def reset(self, t0: float, bus: Bus) -> None:
        self.inner.reset(t0, bus)
        self.bt = BumplessTransfer(np.asarray(self.config.transfer_rate, dtype=float))
        self._last_mode = np.array([float(MODES.index(self.config.initial_mode))])
        self._out = np.zeros(3)
        self._active = np.zeros(1)

    def update(self, t: float, bus: Bus) -> None:
        mode = int(round(float(bus["mode"])))
        last = int(self._last_mode[0])
        bt = self.bt
        bt.output = self._out.copy()
        bt.active = bool(self._active[0])
        if mode != last:
            bt.switch()
            if mode in PID_MODES and last not in PID_MODES:
                self.inner.pid_integral[:] = 0.0
        if mode in PID_MODES:
            self.inner.update(t, bus)
            demand = self._B_pinv @ bus["tau_demand"]
        else:
            z6 = np.zeros(6)
            for k in ("tau_pid", "tau_rpd", "tau_wff"):
                bus[k] = z6
            if mode == 1:
                nu = bus[self.inner.nu_input][_H]
                demand = -self.Kd @ np.where(np.isfinite(nu), nu, 0.0)
            else:
                demand = np.zeros(3)
        out = bt.step(t, demand)
        self._out[:] = out
        self._active[0] = float(bt.active)
        self._last_mode[0] = mode
        bus["tau_demand"] = self.B @ out
