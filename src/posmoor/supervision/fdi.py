"""Fault detection, isolation and recovery blocks for thrusters, position references and gyros
(issue 13), built from a scenario's ``detection:`` section.

- ``thruster_monitor`` (``detection.thruster_monitor``): reads ``thrust_cmd``,
  ``alpha_cmd``, ``shaft_speed``, ``azimuth``; writes ``thrusters_failed_mask`` (r),
  ``thrusters_failed``, ``thruster_speed_error`` (r), ``thruster_azimuth_error`` (r).

Recovery: the allocation reads ``thrusters_failed_mask`` one sample late and removes a failed
thruster (it gets no thrust from then on); the observer reads the voted ``y_position``, so a
rejected reference no longer reaches it. Each block wraps a component of
:mod:`posmoor.supervision.detectors` / :mod:`posmoor.supervision.voting` (usable on their own)
and keeps its mutable state in NumPy arrays named in ``STATE`` (``posmoor run --resume``).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from posmoor.signals import Bus, Port, Signal
from posmoor.supervision.blocks import log_event
from posmoor.supervision.config import ThrusterMonitorConfig
from posmoor.supervision.detectors import ThrusterMonitor
from posmoor.thrusters.blocks import _RAMP_BW


def _scalar(unit: str, long_name: str) -> Signal:
    return Signal((), (), unit, long_name)


def commanded_shaft_speed(thrust_cmd: np.ndarray, thrusters: list) -> np.ndarray:
    """Shaft speed a thrust command asks for: eq. 2.29a inverted, ``n = sign(T) sqrt(|T| /
    (K_T rho D^4))``, the thrust clipped to the bollard limits (what the drive's speed
    controller sets as its reference). [rev/s]

    Parameters
    ----------
    thrust_cmd : (r,) array
        [N]
    thrusters : list of ThrusterData
    """
    out = np.zeros(len(thrusters))
    for i, t in enumerate(thrusters):
        T = min(max(float(thrust_cmd[i]), -t.bollard_thrust_reverse), t.bollard_thrust_forward)
        kt = t.kt_forward if T >= 0.0 else t.kt_reverse
        if kt > 0.0 and T != 0.0:
            n = math.copysign(math.sqrt(abs(T) / (kt * t.rho * t.diameter**4)), T)
            out[i] = min(max(n, -t.max_shaft_speed), t.max_shaft_speed)
    return out


class ThrusterMonitorBlock:
    """Failed thruster (:class:`~posmoor.supervision.detectors.ThrusterMonitor`) as a block.

    At each update (the thruster block's sample time) the shaft speed and azimuth the thruster
    block reports are compared with what the commands held over the last sample should have
    given: the commanded speed (:func:`commanded_shaft_speed`) through the lag
    ``shaft_time_constant``, the commanded azimuth through the slew limit (the thrusters' own
    ``azimuth_rate`` unless the configuration sets ``azimuth_rate_deg``). An error beyond its
    tolerance for ``confirm_time`` isolates the thruster: an ``alarm`` event with the time, the
    thruster (user numbering), the quantity and the errors, and ``thrusters_failed_mask`` [1]
    set for it (latched), which the allocation reads to remove it.

    False alarms: the tolerances (15 % of the rated shaft speed, 15 deg) sit well above a
    healthy drive's mismatch against the first-order model (largest seen in one hour of
    thesis-study: see docs/supervision.md), so the design false-alarm rate is zero in the
    sense of a deterministic margin, not a statistical one. Not seen: a trip while the command
    is below the speed tolerance, a frozen azimuth whose command does not move, and a thrust
    loss (the shaft still turns as commanded; no thrust measurement is assumed).

    Parameters
    ----------
    config : ThrusterMonitorConfig
    thrusters : list of ThrusterData
        At the scenario's scale.
    sample_time : float
        [s]
    """

    name = "thruster_monitor"
    STATE = ("_n_exp", "_a_exp", "_bad_since", "_failed", "_prev", "_t_last")

    def __init__(
        self,
        config: ThrusterMonitorConfig,
        thrusters: list,
        sample_time: float,
        scale: float = 1.0,
    ):
        self.thrusters = list(thrusters)
        r = len(self.thrusters)
        rt = math.sqrt(float(scale))  # Froude: model-scale drives are sqrt(scale) faster
        upd: dict = {}
        if "azimuth_rate_deg" not in config.model_fields_set:
            upd["azimuth_rate_deg"] = math.degrees(min(t.azimuth_rate for t in self.thrusters))
        if "shaft_time_constant" not in config.model_fields_set:
            # the drive's speed-reference ramp dominates the response (the speed loop is
            # twice as fast): one hour of thesis-study fits within 2 % of the rated speed
            upd["shaft_time_constant"] = 1.0 / (_RAMP_BW * rt)
        config = config.model_copy(update=upd)
        self.config = config
        self.r = r
        self.sample_time = float(sample_time)
        self.n_max = np.array([t.max_shaft_speed for t in self.thrusters])
        self.inputs = {
            "thrust_cmd": Port((r,), "N"),
            "alpha_cmd": Port((r,), "rad"),
            "shaft_speed": Port((r,), "rev/s"),
            "azimuth": Port((r,), "rad"),
        }
        self.outputs = {
            "thrusters_failed_mask": Signal(
                (r,), ("thruster",), "1", "thrusters detected failed (1 failed)"
            ),
            "thrusters_failed": _scalar("-", "number of thrusters detected failed"),
            "thruster_speed_error": Signal(
                (r,),
                ("thruster",),
                "1",
                "|measured - expected shaft speed| / rated shaft speed (monitor statistic)",
            ),
            "thruster_azimuth_error": Signal(
                (r,), ("thruster",), "rad", "|measured - expected azimuth| (monitor statistic)"
            ),
        }

    def reset(self, t0: float, bus: Bus) -> None:
        self.mon = ThrusterMonitor(self.config, self.n_max)
        r = self.r
        self._n_exp = np.full(r, np.nan)
        self._a_exp = np.full(r, np.nan)
        self._bad_since = self.mon.bad_since
        self._failed = self.mon.failed
        # the commands held since the last update: [n_cmd, alpha_cmd]
        self._prev = np.full((2, r), np.nan)
        self._t_last = np.full(1, np.nan)
        self._dirty = True
        bus["thrusters_failed_mask"] = np.zeros(r)
        bus["thrusters_failed"] = 0.0
        bus["thruster_speed_error"] = np.zeros(r)
        bus["thruster_azimuth_error"] = np.zeros(r)

    def update(self, t: float, bus: Bus) -> None:
        m = self.mon
        m.bad_since, m.failed = self._bad_since, self._failed
        n_meas, a_meas = bus["shaft_speed"], bus["azimuth"]
        n_ev = len(m.events)
        if np.isfinite(self._t_last[0]) and np.all(np.isfinite(self._prev)):
            # the component's state is the block's arrays (updated in place by its kernel)
            m._t = float(self._t_last[0])
            m.n_exp, m.alpha_exp = self._n_exp, self._a_exp
            m.step(t, self._prev[0], n_meas, self._prev[1], a_meas)
            bus["thruster_speed_error"] = m._en
            bus["thruster_azimuth_error"] = m._ea
        else:  # first sample: the expected state starts at the measured one
            self._n_exp[:] = n_meas
            self._a_exp[:] = a_meas
        self._t_last[0] = t
        self._prev[0] = commanded_shaft_speed(bus["thrust_cmd"], self.thrusters)
        self._prev[1] = bus["alpha_cmd"]
        if self._dirty or len(m.events) > n_ev:
            self._dirty = False
            for ev in m.events[n_ev:]:
                log_event(bus, ev)
            bus["thrusters_failed_mask"] = self._failed.astype(float)
            bus["thrusters_failed"] = float(self._failed.sum())


PROVIDES = {
    "thrusters_failed": "the thruster monitor (detection.thruster_monitor, thrusters.enabled)",
    "thrusters_failed_mask": "the thruster monitor (detection.thruster_monitor, thrusters.enabled)",
}


def _thruster_monitor(scenario: Any, plant: Any, det) -> list:
    th = scenario.thrusters
    if det is not None and det.thruster_monitor is not None:
        if th is None or not th.enabled:
            raise ValueError(
                "detection.thruster_monitor needs thrusters (thrusters.enabled: true); "
                "allowed without thrusters: null"
            )
        from posmoor.thrusters.blocks import _scenario_vessel
        from posmoor.thrusters.config import resolve_thrusters

        vessel = plant.vessel if plant is not None else _scenario_vessel(scenario)
        thrusters = resolve_thrusters(th, vessel)
        return [
            ThrusterMonitorBlock(
                det.thruster_monitor, thrusters, th.thruster_sample_time, float(vessel.scale)
            )
        ]
    if th is not None:
        for k, f in enumerate(th.failures):
            if f.detected_by == "monitor":
                raise ValueError(
                    f"thrusters.failures[{k}].detected_by = 'monitor' needs a thruster monitor "
                    "(detection.thruster_monitor); allowed without one: 'schedule'"
                )
    return []


def scenario_blocks(scenario: Any, plant: Any) -> list:
    """The thruster-monitor, reference-voting and gyro-monitor blocks of a scenario's
    ``detection:`` section (none without them)."""
    det = getattr(scenario, "detection", None)
    blocks = _thruster_monitor(scenario, plant, det)
    return blocks
