"""The supervisory layer as declared-signal blocks (issue 13): estimators, detectors and the
mode supervisor, built from a scenario's ``detection:`` and ``supervisor:`` sections.

Each block wraps one of this package's components (which stay usable on their own) and
talks only through the bus: it declares what it reads and writes, gets its dependencies
(mooring system, setpoint) when it is built, and logs every alarm and switch as a bus event
``(t, "<kind> <source>: <message> {values}")``. Mutable state lives in NumPy attributes
named in ``STATE`` (saved and restored by ``posmoor run --resume``).

| block | reads | writes |
|---|---|---|
| ``offset_estimator`` | ``eta_hat`` | ``offset`` [m] |
| ``mean_load_estimator`` | ``bias_hat`` | ``mean_env_load`` [N] |
| ``tension_margins`` | ``y_tension`` | ``tension_max`` [N], ``tension_margin_min`` [-] |
| ``line_break_detector`` | ``y_tension`` | ``lines_broken_mask`` (n), ``lines_broken`` [-] |
| ``supervisor`` | the signals its rules name | ``mode`` (CF flag 0..4) |
"""

from __future__ import annotations

import math

import numpy as np

from posmoor.signals import U_LOAD6, U_POS6, Bus, Port, Signal
from posmoor.supervision import _kernels as _K
from posmoor.supervision.config import (
    MODES,
    SIGNALS,
    DetectionConfig,
    SupervisorConfig,
    TensionLineBreakConfig,
)
from posmoor.supervision.detectors import TensionLineBreakDetector
from posmoor.supervision.estimates import tension_margins
from posmoor.supervision.events import Event
from posmoor.supervision.supervisor import MODE_FLAGS, Supervisor


def log_event(bus: Bus, ev: Event) -> None:
    """Append a supervisory :class:`Event` to the run's event log (one readable line)."""
    vals = ", ".join(f"{k} = {v:.4g}" for k, v in ev.values.items() if isinstance(v, float))
    text = f"{ev.kind} {ev.source}: {ev.message}" + (f" [{vals}]" if vals else "")
    bus.events.append((float(ev.time), text))


def _scalar(unit: str, long_name: str) -> Signal:
    return Signal((), (), unit, long_name)


class OffsetEstimator:
    """Horizontal distance of the estimated position from the setpoint [m] (``offset``).

    Parameters
    ----------
    setpoint : (2,) array
        North, east of the setpoint. [m]
    sample_time : float
        [s]
    """

    name = "offset_estimator"
    #: a pure function of its inputs and state: runs on the plant kernel's in-chunk samples
    #: (posmoor.simulation.engine.in_chunk_blocks), not cutting the chunk at its own samples
    IN_CHUNK = True
    STATE = ()

    def __init__(self, setpoint, sample_time: float):
        self.setpoint = np.asarray(setpoint, dtype=float)[:2]
        self.sample_time = float(sample_time)
        self.inputs = {"eta_hat": Port((6,), U_POS6)}
        self.outputs = {
            "offset": _scalar("m", "horizontal offset of the estimated position from the setpoint")
        }

    def reset(self, t0: float, bus: Bus) -> None:
        bus["offset"] = np.nan

    def update(self, t: float, bus: Bus) -> None:
        e = bus["eta_hat"]
        bus["offset"] = math.hypot(e[0] - self.setpoint[0], e[1] - self.setpoint[1])


class MeanLoadEstimator:
    """Mean environmental load from the observer's bias (``mean_env_load`` [N]).

    The horizontal magnitude of the bias [X, Y] through a first-order low-pass (the
    component :class:`~posmoor.supervision.estimates.MeanEnvironmentEstimator`, here with its
    state in NumPy arrays for ``--resume``): the load the mooring and thrusters must hold.
    """

    name = "mean_load_estimator"
    #: a pure function of its inputs and state: runs on the plant kernel's in-chunk samples
    #: (posmoor.simulation.engine.in_chunk_blocks), not cutting the chunk at its own samples
    IN_CHUNK = True
    STATE = ("mean", "count")

    def __init__(self, time_constant: float, sample_time: float):
        self.time_constant = float(time_constant)
        self.sample_time = float(sample_time)
        self.mean = np.zeros(3)
        self.count = np.zeros(1)
        self._a = 1.0 - math.exp(-self.sample_time / self.time_constant)
        self.inputs = {"bias_hat": Port((6,), U_LOAD6)}
        self.outputs = {
            "mean_env_load": _scalar(
                "N", "mean environmental load: low-passed horizontal magnitude of the bias"
            )
        }

    def reset(self, t0: float, bus: Bus) -> None:
        self.mean[:] = 0.0
        self.count[:] = 0.0
        bus["mean_env_load"] = np.nan

    def update(self, t: float, bus: Bus) -> None:
        b = bus["bias_hat"]
        x, y, n = float(b[0]), float(b[1]), float(b[5])
        if not (math.isfinite(x) and math.isfinite(y) and math.isfinite(n)):
            return
        m = self.mean
        self.count[0] += 1.0
        # growing-memory mean until one time constant has passed, then exponential
        a = max(1.0 / self.count[0], self._a)
        m[0] += a * (x - m[0])
        m[1] += a * (y - m[1])
        m[2] += a * (n - m[2])
        bus["mean_env_load"] = math.hypot(m[0], m[1])


class TensionMargins:
    """Largest measured tension and smallest margin ``(MBL - T)/MBL`` over the lines."""

    name = "tension_margins"
    #: a pure function of its inputs and state: runs on the plant kernel's in-chunk samples
    #: (posmoor.simulation.engine.in_chunk_blocks), not cutting the chunk at its own samples
    IN_CHUNK = True
    STATE = ()

    def __init__(self, mbl, sample_time: float):
        self.mbl = np.asarray(mbl, dtype=float)
        self._inv_mbl = 1.0 / self.mbl
        self._ratio = np.empty_like(self.mbl)  # scratch for T / MBL
        self.sample_time = float(sample_time)
        n = self.mbl.size
        self.inputs = {"y_tension": Port((n,), "N")}
        self.outputs = {
            "tension_max": _scalar("N", "largest measured fairlead tension"),
            "tension_margin_min": _scalar("-", "smallest tension margin (MBL - T)/MBL"),
        }

    def reset(self, t0: float, bus: Bus) -> None:
        bus["tension_max"] = np.nan
        bus["tension_margin_min"] = np.nan
        # one compiled call on the bus buffer per update (issue 13 benchmark), when the
        # outputs live in it (they do in a wired run)
        self._y = bus["y_tension"]
        off = bus.offsets
        self._io: np.ndarray | None = None
        if "tension_max" in off and "tension_margin_min" in off and self._y.flags.c_contiguous:
            self._buf = bus.buffer
            self._io = np.array([off["tension_max"][0], off["tension_margin_min"][0]])

    def update(self, t: float, bus: Bus) -> None:
        if self._io is not None:
            _K.tension_margins_step(self._y, self.mbl, self._inv_mbl, self._buf, self._io)
            return
        y = bus["y_tension"]
        t_max = float(y.max())  # the method: a third of np.max's call overhead
        if math.isfinite(t_max):  # every reading present (the usual case): no masking
            bus["tension_max"] = t_max
            np.multiply(y, self._inv_mbl, out=self._ratio)
            bus["tension_margin_min"] = 1.0 - float(self._ratio.max())
            return
        ok = np.isfinite(y)
        if ok.any():
            bus["tension_max"] = float(np.max(y[ok]))
            bus["tension_margin_min"] = float(np.min(tension_margins(y[ok], self.mbl[ok])))


class LineBreakDetector:
    """Broken line from the load cells (:class:`TensionLineBreakDetector`): the tension
    collapses below ``collapse_ratio`` times its slow mean for ``confirm_time``.

    Writes ``lines_broken_mask`` (n; 1 broken) and ``lines_broken`` (count); each new break
    is an ``alarm`` event naming the line (user numbering) and the tensions.
    """

    name = "line_break_detector"
    #: a pure function of its inputs and state: runs on the plant kernel's in-chunk samples
    #: (posmoor.simulation.engine.in_chunk_blocks), not cutting the chunk at its own samples
    IN_CHUNK = True
    STATE = ("_reference", "_low_since", "_broken", "_t_last")

    def __init__(self, config: TensionLineBreakConfig, n_lines: int, sample_time: float):
        self.config = config
        self.n = int(n_lines)
        self.sample_time = float(sample_time)
        self.inputs = {"y_tension": Port((self.n,), "N")}
        self.outputs = {
            "lines_broken_mask": Signal(
                (self.n,), ("line",), "1", "lines detected broken (1 broken)"
            ),
            "lines_broken": _scalar("-", "number of lines detected broken"),
        }

    def reset(self, t0: float, bus: Bus) -> None:
        self.det = TensionLineBreakDetector(self.config, self.n)
        # the component's state arrays, named for --resume
        self._reference = self.det.reference
        self._low_since = self.det.low_since
        self._broken = self.det.broken
        self._t_last = np.full(1, np.nan)
        self._dirty = True  # write the outputs at the first update (also after a restore)
        bus["lines_broken_mask"] = np.zeros(self.n)
        bus["lines_broken"] = 0.0

    def update(self, t: float, bus: Bus) -> None:
        # the component's step (TensionLineBreakDetector.step) on the block's state arrays
        # (whether restored in place or not), its compiled kernel called directly: the
        # component's Python only when a line is declared broken (issue 13 benchmark)
        d = self.det
        c = self.config
        t_last = self._t_last[0]
        dt = t - t_last if t_last == t_last else 0.0  # NaN before the first update
        T = bus["y_tension"]
        if not T.flags.c_contiguous:
            T = np.ascontiguousarray(T, dtype=float)
        n_new = _K.tension_step(
            float(t), dt, T, d._ref, False, c.collapse_ratio, c.confirm_time,
            c.reference_time_constant, self._reference, self._low_since, self._broken,
            d._code, d._ref,
        )  # fmt: skip
        self._t_last[0] = t
        if self._dirty or n_new:  # outputs change only with an alarm
            self._dirty = False
            d.reference, d.low_since, d.broken, d._t = (
                self._reference,
                self._low_since,
                self._broken,
                float(t),
            )
            n_ev = len(d.events)
            if n_new:
                d.log_new_breaks(t, T)
            for ev in d.events[n_ev:]:
                log_event(bus, ev)
            bus["lines_broken_mask"] = self._broken
            bus["lines_broken"] = float(self._broken.sum())


class SupervisorBlock:
    """The mode supervisor (:class:`~posmoor.supervision.supervisor.Supervisor`) as a block.

    Reads every signal its rules name (units from
    :data:`~posmoor.supervision.config.SIGNALS`; the wiring refuses a rule on a signal no
    block produces, naming what would) and writes ``mode``, the flag of
    :data:`~posmoor.supervision.config.MODES` (recorded as a CF flag variable). Every switch
    is a ``mode-switch`` event with the rule, the threshold and the values. The stability
    argument across switches (minimum dwell time) is in :mod:`posmoor.supervision.supervisor`.

    Two optional inputs let an operator (the live console) switch it off: ``supervisor_on``
    (default 1) and ``operator_mode`` (a mode flag, default NaN). While ``supervisor_on`` is
    0 the mode is the operator's (an override; NaN: the mode it had holds) and the rules are
    still evaluated; back at 1 the override is released and the rules choose again (after
    the dwell time, or at once by an immediate escalation). Without a producer nothing
    changes.
    """

    name = "supervisor"
    STATE = ("_mode", "_t_switch", "_engaged", "_release_since", "_override")

    def __init__(self, config: SupervisorConfig, sample_time: float):
        self.config = config
        self.sample_time = float(sample_time)
        self.sup = Supervisor(config)
        self.inputs = {s: Port((), SIGNALS[s][0]) for s in self.sup.signals}
        self.inputs["supervisor_on"] = Port((), "1", optional=True, default=1.0)
        self.inputs["operator_mode"] = Port((), "1", optional=True, default=np.nan)
        self.outputs = {
            "mode": Signal(
                (),
                (),
                "1",
                "control mode chosen by the supervisor: "
                + ", ".join(f"{i} {m}" for i, m in enumerate(MODES)),
            )
        }

    def reset(self, t0: float, bus: Bus) -> None:
        self.sup = Supervisor(self.config, t0)
        self._mode = np.array([float(MODE_FLAGS[self.config.initial_mode])])
        self._t_switch = np.array([float(t0)])
        self._engaged = np.zeros(len(self.config.rules))
        self._release_since = np.full(len(self.config.rules), np.nan)  # rules' off-delays
        self._override = np.array([np.nan])  # the operator's mode flag while switched off
        bus["mode"] = self._mode[0]
        # the rules compiled on the bus buffer (_kernels.supervisor_rules, issue 13
        # benchmark): an update without a switch or an override is one compiled call, the
        # Supervisor's Python step only when the rules ask for a switch (the kernel makes the
        # same decision) or the operator has the mode
        off = bus.offsets
        self._rules: np.ndarray | None = None
        if all(r.signal in off for r in self.config.rules):
            self._rules = np.array(
                [
                    [
                        off[r.signal][0],
                        _K.RULE_OPS[r.comparison],
                        r.threshold,
                        r.hysteresis,
                        MODE_FLAGS[r.mode],
                        1.0 if r.immediate else 0.0,
                        r.release_time,
                    ]  # fmt: skip
                    for r in self.config.rules
                ],
                dtype=float,
            ).reshape(len(self.config.rules), 7)
        self._scratch = np.zeros((len(self.config.rules), 2))
        self._buf = bus.buffer
        self._on = bus["supervisor_on"]
        self._out = bus["mode"]
        self._dwell = float(self.config.dwell_time)
        self._default = float(MODE_FLAGS[self.config.default_mode])

    def update(self, t: float, bus: Bus) -> None:
        if (
            self._rules is not None
            and not self._on[()] < 0.5
            and self._override[0] != self._override[0]  # NaN: no override
            and _K.supervisor_rules(
                float(t),
                self._buf,
                self._rules,
                self._engaged,
                self._release_since,
                self._scratch,
                self._mode,
                self._t_switch,
                self._dwell,
                self._default,
            )  # fmt: skip
            == 0
        ):
            self._out[()] = self._mode[0]
            return
        s = self.sup
        # state from the arrays (a resumed run restores them)
        s.mode = MODES[int(self._mode[0])]
        s.t_switch = float(self._t_switch[0])
        for rs, e, r0 in zip(s._rules, self._engaged, self._release_since, strict=True):
            rs.engaged = bool(e)
            rs.release_since = float(r0)
        ov = self._override[0]
        s.override_mode = MODES[int(ov)] if math.isfinite(ov) else None
        n_ev = len(s.events)
        if float(bus["supervisor_on"]) < 0.5:  # the operator has the mode
            op = float(bus["operator_mode"])
            want = MODES[int(op)] if math.isfinite(op) else s.mode
            if s.override_mode != want:
                s.set_override(t, want, "supervisor off, the operator's mode")
        elif s.override_mode is not None:
            s.set_override(t, None, "supervisor on, the rules choose")
        values = np.array([float(bus[name]) for name in s.signals])
        flag = s.step(t, values)
        for ev in s.events[n_ev:]:
            log_event(bus, ev)
        self._mode[0] = flag
        self._t_switch[0] = s.t_switch
        self._engaged[:] = [rs.engaged for rs in s._rules]
        self._release_since[:] = [rs.release_since for rs in s._rules]
        self._override[0] = np.nan if s.override_mode is None else MODE_FLAGS[s.override_mode]
        bus["mode"] = float(flag)


PROVIDES = {
    "offset": "the offset estimator (detection.offset: true, with an observer)",
    "mean_env_load": "the mean-load estimator (detection.mean_load_time_constant, with an "
    "observer)",
    "tension_max": "the tension margins (detection.tension_margins: true, sensors.tension)",
    "tension_margin_min": "the tension margins (detection.tension_margins: true, sensors.tension)",
    "lines_broken": "the load-cell line-break detector (detection.line_break_tension, "
    "sensors.tension)",
    "mode": "the supervisor (supervisor: with rules)",
    "line_break_statistic": "the model-based line-break detector (detection.line_break_residual, "
    "with an observer)",
    "hs": "the sea-state estimator (detection.sea_state, sensors.position)",
    "tp": "the sea-state estimator (detection.sea_state, sensors.position)",
    "wave_direction": "the sea-state estimator (detection.sea_state, sensors.position)",
}


def scenario_blocks(scenario, plant) -> list:
    """The estimator, detector and supervisor blocks of a scenario's ``detection:`` and
    ``supervisor:`` sections (none without them)."""
    det: DetectionConfig | None = getattr(scenario, "detection", None)
    sup: SupervisorConfig | None = getattr(scenario, "supervisor", None)
    if det is None and sup is None:
        return []
    det = det or DetectionConfig()
    h, h_est = det.sample_time, det.estimator_sample_time
    blocks: list = []
    has_observer = scenario.observer is not None and scenario.observer.kind != "none"
    tension = scenario.sensors is not None and scenario.sensors.tension.enabled
    system = plant.mooring_system
    if det.offset and has_observer:
        sp = scenario.control.reference.setpoint if scenario.control is not None else (0, 0)
        blocks.append(OffsetEstimator(sp, h_est))
    if det.mean_load_time_constant is not None and has_observer:
        blocks.append(MeanLoadEstimator(det.mean_load_time_constant, h_est))
    if tension and system is not None:
        if det.tension_margins:
            blocks.append(TensionMargins(system.mbl, h_est))
        if det.line_break_tension is not None:
            blocks.append(LineBreakDetector(det.line_break_tension, system.n_lines, h))
    if det.line_break_residual is not None:
        from posmoor.supervision.line_residual import residual_block

        blocks.append(residual_block(det, scenario, plant, has_observer))
    if det.recovery:
        from posmoor.supervision.recovery import recovery_block

        blocks.append(recovery_block(det, plant, h_est))
    if det.sea_state_radar is not None:  # before the motion-based one, which may read it
        from posmoor.supervision.seastate_radar import sea_state_radar_block

        alone = det.sea_state is None
        blocks.append(sea_state_radar_block(det.sea_state_radar, scenario, alone))
    if det.sea_state is not None:  # the sea-state estimator (hybrid lane)
        from posmoor.supervision.seastate import sea_state_block

        blocks.append(sea_state_block(det.sea_state, scenario, plant))
    if sup is not None:
        blocks.append(SupervisorBlock(sup, sup.sample_time))
    return blocks
