"""A console session: one scenario run paced to the wall clock, with an operator in the loop.

The session is a client of the engine's declared signals (docs/architecture.md). It adds one
block of its own to the diagram, :class:`OperatorBlock`, which produces the operator's
``eta_r`` (setpoint, read by the reference model) and ``mode`` (read by the controller's
optional ``mode`` input), writes every operator action to the run's event log, and asks the
engine for line breaks through :meth:`posmoor.simulation.engine.Simulation.request_line_break`.
Everything shown on the page is read from the bus by signal name after each engine chunk
(the ``progress`` hook of :meth:`~posmoor.simulation.engine.Simulation.run`), where the session
also paces the run: it sleeps until the wall clock reaches the simulated time divided by the
speed-up.

Threads: the engine runs in the thread that calls :meth:`ConsoleSession.run`; the web server
calls :meth:`ConsoleSession.submit` and :meth:`ConsoleSession.snapshot` from its own thread.
Commands cross over through a queue that only the operator block drains (in the engine's
thread), snapshots through a lock-protected reference.
"""

from __future__ import annotations

import math
import queue
import re
import threading
import time
from collections import deque
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from posmoor.console.commands import (
    Acknowledge,
    BreakLine,
    CommandError,
    ConsoleLimits,
    FailThruster,
    Pause,
    PositionFault,
    SetMode,
    SetSetpoint,
    SetSpeed,
    SetSupervisor,
    SetWeather,
    Stop,
    parse_command,
)
from posmoor.console.weather import OperatorWeather
from posmoor.console.weather import describe as describe_weather
from posmoor.scenario.models import Scenario
from posmoor.sensors.position import FAULT_DRIFT, FAULT_FREEZE, FAULT_NONE, U_POSITION_FAULT
from posmoor.signals import U_POS3, Bus, Signal
from posmoor.simulation.engine import Simulation
from posmoor.simulation.plant import build_plant
from posmoor.supervision.config import MODES

#: Operator modes the console offers, as flags of the ``mode`` signal (index in MODES).
MODE_FLAG = {m: float(i) for i, m in enumerate(MODES)}
#: Lowest DNV-OS-E301 (2013) ULS safety factor on the characteristic tension of a quasi-static
#: analysis (consequence class 1): the default tension alarm is at MBL / 1.70.
ULS_QUASI_STATIC_FACTOR = 1.70


class ConsoleStop(KeyboardInterrupt):
    """Raised from the engine's progress hook to end the run at a chunk boundary.

    The engine returns the partial results on KeyboardInterrupt (``completed = False``), so
    the results are written as in any interrupted run.
    """


class OperatorBlock:
    """The operator's block: setpoint and mode as declared signals, actions as events.

    Parameters
    ----------
    sample_time : float
        How often operator commands reach the loop. [s]
    setpoint : (3,) array or None
        Initial [north, east, heading] [m, m, rad]; None: the block does not produce ``eta_r``.
    mode : str or None
        Initial mode (a name of posmoor.supervision.config.MODES); None: no ``mode`` signal.
    position_fault : bool
        Produce ``position_fault`` (the position reference's injected fault).
    n_thrusters : int
        Produce ``thruster_trip`` (n,) for the allocation and thruster blocks (0: not).
    supervisor : bool
        The scenario has a mode supervisor: produce ``supervisor_on`` and ``operator_mode``
        (read by the supervisor block) instead of ``mode``.
    """

    name = "operator"
    STATE = ()  # what it holds is on the bus (its outputs); the console does not resume

    def __init__(
        self,
        sample_time: float,
        setpoint=None,
        mode: str | None = None,
        position_fault: bool = False,
        n_thrusters: int = 0,
        supervisor: bool = False,
    ):
        self.sample_time = float(sample_time)
        self.inputs: dict = {}
        self.outputs: dict[str, Signal] = {}
        self._setpoint0 = None if setpoint is None else np.asarray(setpoint, dtype=float)
        self._mode0 = mode
        if setpoint is not None:
            self.outputs["eta_r"] = Signal(
                (3,), ("dof_h",), U_POS3, "operator setpoint (north, east, heading)"
            )
        self.supervised = bool(supervisor)
        if supervisor:
            self.outputs["supervisor_on"] = Signal(
                (), (), "1", "mode supervisor switched on by the operator (1) or off (0)"
            )
            self.outputs["operator_mode"] = Signal(
                (), (), "1", "operator's mode flag while the supervisor is off (NaN: hold)"
            )
        elif mode is not None:
            self.outputs["mode"] = Signal(
                (),
                (),
                "1",
                "control mode flag: index in " + ", ".join(f"{i} {m}" for i, m in enumerate(MODES)),
            )
        if position_fault:
            self.outputs["position_fault"] = Signal(
                (3,), ("fault_field",), U_POSITION_FAULT, "injected position-reference fault"
            )
        self.n_thrusters = int(n_thrusters)
        if n_thrusters:
            self.outputs["thruster_trip"] = Signal(
                (n_thrusters,), ("thruster",), "1", "thruster tripped by the operator (1)"
            )
        self.commands: queue.SimpleQueue = queue.SimpleQueue()
        self.break_line = None  # set by the session: Simulation.request_line_break

    def reset(self, t0: float, bus: Bus) -> None:
        if self._setpoint0 is not None:
            bus["eta_r"] = self._setpoint0
        if self.supervised:
            bus["supervisor_on"] = 1.0
            bus["operator_mode"] = np.nan
        elif self._mode0 is not None:
            bus["mode"] = MODE_FLAG[self._mode0]
        if "position_fault" in self.outputs:
            bus["position_fault"] = np.array([FAULT_NONE, 0.0, 0.0])
        if self.n_thrusters:
            bus["thruster_trip"] = np.zeros(self.n_thrusters)

    def update(self, t: float, bus: Bus) -> None:
        while True:
            try:
                item = self.commands.get_nowait()
            except queue.Empty:
                return
            cmd, text = item
            if isinstance(cmd, SetSetpoint):
                bus["eta_r"] = np.array([cmd.north, cmd.east, math.radians(cmd.heading_deg)])
            elif isinstance(cmd, SetMode):
                bus["operator_mode" if self.supervised else "mode"] = MODE_FLAG[cmd.mode]
            elif isinstance(cmd, SetSupervisor):
                bus["supervisor_on"] = 1.0 if cmd.on else 0.0
                bus["operator_mode"] = np.nan  # off: the present mode holds until chosen
            elif isinstance(cmd, FailThruster):
                bus["thruster_trip"][cmd.thruster - 1] = 1.0
            elif isinstance(cmd, PositionFault):
                kind = {"normal": FAULT_NONE, "freeze": FAULT_FREEZE, "drift": FAULT_DRIFT}
                bus["position_fault"] = np.array([kind[cmd.action], cmd.north_rate, cmd.east_rate])
            bus.events.append((t, f"operator: {text}"))
            if isinstance(cmd, BreakLine) and self.break_line is not None:
                try:  # validated against the limits already; never stop the run over it
                    self.break_line(cmd.line, "operator fault injection")
                except ValueError as err:
                    bus.events.append((t, f"operator: break line {cmd.line} refused: {err}"))


@dataclass
class Alarm:
    """One alarm of the console's list (raised, active while its condition holds, acked)."""

    id: int
    t: float
    kind: str
    text: str
    active: bool = True
    acked: bool = False

    def as_dict(self) -> dict:
        return {
            "id": self.id,
            "t": self.t,
            "kind": self.kind,
            "text": self.text,
            "active": self.active,
            "acked": self.acked,
        }


@dataclass
class PacingStats:
    """How well the simulated clock follows the wall clock (measured after each chunk).

    ``lag`` is wall time minus the wall time the simulated time was due at (0 when on time;
    the session never runs ahead: it sleeps). [s]
    """

    n: int = 0
    max_lag: float = 0.0
    sum_lag: float = 0.0
    sum_lag2: float = 0.0
    busy: float = 0.0  # wall time spent outside sleeps and pauses [s]
    lags: list = field(default_factory=list)

    def add(self, lag: float) -> None:
        self.n += 1
        self.max_lag = max(self.max_lag, lag)
        self.sum_lag += lag
        self.sum_lag2 += lag * lag
        if len(self.lags) < 200_000:
            self.lags.append(lag)

    @property
    def rms_lag(self) -> float:
        return math.sqrt(self.sum_lag2 / self.n) if self.n else 0.0


class ConsoleSession:
    """A paced, operator-controlled run of one scenario.

    Parameters
    ----------
    scenario : Scenario
    speed : float
        Speed-up over real time (1: real time; 0: as fast as the machine goes). [-]
    paused : bool
        Start paused.
    watch_circles : (float, float), optional
        Warning and alarm radii of the offset from the setpoint; default 3 % and 5 % of the
        water depth. [m]
    tension_alarm : float
        Alarm when a line's tension exceeds this fraction of its MBL; default 1 / 1.70
        (DNV-OS-E301 ULS, quasi-static). [-]
    setpoint_radius : float, optional
        Largest setpoint move from the scenario's setpoint; default the alarm radius. [m]
    publish_rate : float
        Largest rate of snapshots for the page. [1/s]
    """

    def __init__(
        self,
        scenario: Scenario,
        speed: float = 1.0,
        paused: bool = False,
        watch_circles: tuple[float, float] | None = None,
        tension_alarm: float = 1.0 / ULS_QUASI_STATIC_FACTOR,
        setpoint_radius: float | None = None,
        publish_rate: float = 20.0,
    ):
        if not (speed >= 0.0 and math.isfinite(speed)):
            raise ValueError(f"speed = {speed}; allowed: >= 0 (0: full speed)")
        sc = scenario
        self.scenario = sc
        depth = sc.water_depth
        self.watch_circles = watch_circles or (0.03 * depth, 0.05 * depth)
        if not 0 < self.watch_circles[0] <= self.watch_circles[1]:
            raise ValueError(
                f"watch_circles = {self.watch_circles}; allowed: 0 < warning <= alarm [m]"
            )
        if not 0.0 < tension_alarm <= 1.0:
            raise ValueError(f"tension_alarm = {tension_alarm}; allowed: (0, 1] of MBL")
        self.tension_alarm = float(tension_alarm)
        ctrl = sc.control
        controlled = ctrl is not None and ctrl.mode in ("pid", "pid+rpd", "dp")
        chased = sc.setpoint_chasing is not None and getattr(sc.setpoint_chasing, "enabled", True)
        setpoint = None
        modes: tuple[str, ...] = ()
        origin = (0.0, 0.0)
        supervised = getattr(sc, "supervisor", None) is not None
        if controlled:
            ref = ctrl.reference
            origin = (float(ref.setpoint[0]), float(ref.setpoint[1]))
            if not chased:
                setpoint = np.array([origin[0], origin[1], math.radians(ref.heading_deg)])
            modes = (
                ("passive", "damping", "positioning")
                if ctrl.rpd_on
                else (
                    "passive",
                    "positioning",
                )
            )
            if supervised:  # the hybrid controller has every mode of the supervisor
                modes = tuple(MODES)
        # Operator commands reach the loop every 0.4 s of simulated time: a tick at every plant
        # step cut the compiled chunks 5x more often than the blocks do (console cost at full
        # speed +24 %; at 0.4 s +5.5 %, benchmarks/bench_console.py).
        tick = sc.dt * max(1, round(0.4 / sc.dt))
        posref = sc.sensors is not None
        plant = build_plant(sc, int(round(sc.duration / sc.dt)))
        n_thr = 0
        if sc.thrusters is not None and sc.thrusters.enabled:
            from posmoor.thrusters.rig import vessel_thrusters

            n_thr = len(vessel_thrusters(plant.vessel))
        self.operator = OperatorBlock(
            tick,
            setpoint,
            "positioning" if modes else None,
            position_fault=posref,
            n_thrusters=n_thr,
            supervisor=supervised and bool(modes),
        )
        blocks: list = [self.operator]
        self.weather = OperatorWeather(sc, plant, sc.dt * max(1, round(1.0 / sc.dt)))
        if self.weather.fields:
            blocks.append(self.weather)
        self.simulation = Simulation(sc, blocks=blocks, plant=plant)
        sim = self.simulation
        self.operator.break_line = sim.request_line_break
        p = sim.plant
        n_lines = p.ml[2].size if p.ml else 0
        self.limits = ConsoleLimits(
            n_lines=int(n_lines),
            modes=modes if "mode" in sim.bus else (),
            setpoint=setpoint is not None,
            setpoint_radius=float(setpoint_radius or self.watch_circles[1]),
            origin=origin,
            position_reference=posref and "y_position" in sim.bus,
            n_thrusters=n_thr if "thrust" in sim.bus else 0,
            weather=self.weather.fields,
            weather_refused=self.weather.refused,
            supervisor=self.operator.supervised,
        )
        self._supervisor_on = self.operator.supervised
        self.origin = origin
        self.geometry = self._geometry()
        self._lock = threading.Lock()
        self._speed = float(speed)
        self._paused = bool(paused)
        self._stop = threading.Event()
        self._wall_ref = None
        self._sim_ref = 0.0
        self._slept = 0.0
        self._t_paced: float | None = None
        self._pending_events: queue.SimpleQueue = queue.SimpleQueue()
        self.pacing = PacingStats()
        self.behind: str | None = None
        self._publish_dt = 1.0 / publish_rate
        self._last_pub = -math.inf
        self._snapshot: dict = {"seq": 0, "t": 0.0}
        self._seq = 0
        self._n_events_seen = 0
        self.events: list[tuple[float, str]] = []
        self.alarms: dict[tuple[str, str], Alarm] = {}
        self._alarm_id = 0
        self.history: deque = deque(maxlen=3000)
        self._hist_dt = 0.5  # [s] of simulated time between the page's history rows
        self._hist_wall = 0.02  # [s] of wall time at least (at full speed: 50 rows a second)
        self._next_hist = 0.0
        self._last_hist = -math.inf
        self.results = None
        self.done = threading.Event()
        self._mbl = np.asarray(self.geometry["mbl"], dtype=float)
        self._tensions = "line_tension" in sim.bus and self._mbl.size > 0
        self._t_alarm = self.tension_alarm * self._mbl  # [N]
        self._tension_on = False
        self._t = 0.0

    # --- what the page gets --------------------------------------------------------------

    def _geometry(self) -> dict[str, Any]:
        """Static drawing data (given at build time: the mooring layout and the thrusters)."""
        p = self.simulation.plant
        ms = p.mooring_system
        out: dict[str, Any] = {
            "scenario": self.scenario.name,
            "duration": self.scenario.duration,
            "dt": self.scenario.dt,
            "anchors": [],
            "fairleads": [],
            "mbl": [],
            "thrusters": [],
            "watch_circles": list(self.watch_circles),
            "tension_alarm": self.tension_alarm,
            "limits": {
                "n_lines": 0,
                "modes": [],
                "setpoint": False,
                "setpoint_radius": 0.0,
                "origin": [0.0, 0.0],
            },
        }
        if ms is not None:
            out["anchors"] = np.asarray(ms.anchors)[:, :2].tolist()
            out["fairleads"] = np.asarray(ms.fairleads_body)[:, :2].tolist()
            out["mbl"] = np.asarray(ms.mbl).tolist()
        try:
            from posmoor.thrusters.rig import vessel_thrusters

            out["thrusters"] = [list(t.position[:2]) for t in vessel_thrusters(p.vessel)]
        except (ValueError, KeyError, AttributeError):
            out["thrusters"] = []
        return out

    def info(self) -> dict[str, Any]:
        """The geometry, the limits and the history so far (the page's first message)."""
        g = dict(self.geometry)
        lim = self.limits
        g["limits"] = {
            "n_lines": lim.n_lines,
            "modes": list(lim.modes),
            "setpoint": lim.setpoint,
            "setpoint_radius": lim.setpoint_radius,
            "origin": list(lim.origin),
            "position_reference": lim.position_reference,
            "n_thrusters": lim.n_thrusters,
            "weather": list(lim.weather),
            "weather_refused": lim.weather_refused,
            "supervisor": lim.supervisor,
        }
        with self._lock:
            g["history"] = list(self.history)
        return g

    def snapshot(self) -> dict:
        """The latest published state (a JSON-ready dict with a sequence number ``seq``)."""
        with self._lock:
            return self._snapshot

    @property
    def speed(self) -> float:
        return self._speed

    @property
    def paused(self) -> bool:
        return self._paused

    # --- commands --------------------------------------------------------------------------

    def submit(self, raw: str | bytes) -> dict:
        """Validate and apply one operator message (any thread); returns the reply.

        Raises
        ------
        CommandError
            The message is refused (nothing is applied; the run goes on).
        """
        if self.done.is_set():
            raise CommandError("the run has ended: no more commands")
        cmd = parse_command(raw, self.limits)
        if isinstance(cmd, SetWeather):
            self.weather.check(cmd)
        elif isinstance(cmd, SetMode) and self._supervisor_on:
            raise CommandError(
                f"mode.mode = {cmd.mode!r}: the supervisor chooses the mode; allowed: switch "
                "the supervisor off first (supervisor.on = false)"
            )
        return self.apply(cmd)

    def apply(self, cmd) -> dict:
        """Apply a validated command (see :mod:`posmoor.console.commands`)."""
        text = _describe(cmd)
        if isinstance(cmd, SetSpeed | Pause | Acknowledge | Stop):
            with self._lock:
                if isinstance(cmd, SetSpeed):
                    self._speed = float(cmd.speed)
                    self._wall_ref = None  # re-anchor the pacing
                    self.behind = None
                elif isinstance(cmd, Pause):
                    self._paused = bool(cmd.paused)
                    self._wall_ref = None
                elif isinstance(cmd, Acknowledge):
                    for a in self.alarms.values():
                        if cmd.id is None or a.id == cmd.id:
                            a.acked = True
            self._pending_events.put(text)  # logged before the stop takes effect
            if isinstance(cmd, Stop):
                self._stop.set()
        elif isinstance(cmd, SetWeather):  # through the weather block, in the engine's thread
            self.weather.submit(cmd, text)
        else:  # physics: through the operator block, in the engine's thread
            if isinstance(cmd, SetSupervisor):
                self._supervisor_on = bool(cmd.on)
            self.operator.commands.put((cmd, text))
        return {"type": "reply", "ok": True, "command": cmd.type, "text": text}

    def stop(self) -> None:
        """End the run at the next chunk (thread-safe)."""
        self._stop.set()

    # --- the run ---------------------------------------------------------------------------

    def run(self):
        """Run the scenario paced to the wall clock until its end or a stop; the results.

        Returns
        -------
        posmoor.simulation.results.Results
            ``completed`` is False when the operator (or Ctrl-C) stopped the run early.
        """
        try:
            self.results = self.simulation.run(progress=self._progress)
        finally:
            self._publish(force=True)
            self.done.set()
        return self.results

    def _progress(self, t: float, duration: float) -> None:
        t0 = time.perf_counter()
        self._t = t
        bus = self.simulation.bus
        self._log_pending(t, bus)
        self._watch(t, bus)
        if t >= self._next_hist and t0 - self._last_hist >= self._hist_wall:
            self._last_hist = t0
            self._record_history(t, bus)
            self._next_hist = t + self._hist_dt
        if t0 - self._last_pub >= self._publish_dt:
            self._publish()
            self._last_pub = t0
        self.pacing.busy += time.perf_counter() - t0
        self._pace(t)
        if self._stop.is_set():
            self._log_pending(t, bus)
            # accepted commands the loop has not reached yet are still the operator's actions
            for q in (self.operator.commands, self.weather.commands):
                while True:
                    try:
                        _, text = q.get_nowait()
                    except queue.Empty:
                        break
                    bus.events.append((t, f"operator: {text} (not applied: the run stopped)"))
            raise ConsoleStop

    def _log_pending(self, t: float, bus: Bus) -> None:
        """The operator's pacing actions go to the event log from the engine's thread."""
        while True:
            try:
                text = self._pending_events.get_nowait()
            except queue.Empty:
                return
            bus.events.append((t, f"operator: {text}"))

    def _pace(self, t: float) -> None:
        while self._paused and not self._stop.is_set():
            self._publish()
            time.sleep(0.02)
        speed = self._speed
        if speed <= 0.0:
            return
        now = time.perf_counter()
        if self._wall_ref is None:
            self._wall_ref, self._sim_ref, self._slept = now, t, 0.0
            if self._t_paced is None:
                self._t_paced = now
            return
        due = self._wall_ref + (t - self._sim_ref) / speed
        if due > now:
            time.sleep(due - now)
            after = time.perf_counter()
            self._slept += after - now
            now = after
        lag = now - due if now > due else 0.0
        self.pacing.add(lag)
        if lag > 1.0:  # more than a second behind: say so, with the speed it holds
            # (a stall in the first 5 s of pacing is start-up: compiles, caches)
            if now - self._t_paced > 5.0:
                work = max(now - self._wall_ref - self._slept, 1e-9)
                held = (t - self._sim_ref) / work
                self.behind = (
                    f"cannot keep {speed:g}x real time: the machine holds about {held:.3g}x"
                )
                self._raise_alarm(t, "pacing", "pacing", self.behind)
            self._wall_ref, self._sim_ref, self._slept = now, t, 0.0

    # --- alarms and the page's data ---------------------------------------------------------

    def _raise_alarm(self, t: float, kind: str, subject: str, text: str) -> None:
        key = (kind, subject)
        a = self.alarms.get(key)
        if a is None or (not a.active and a.acked):
            self._alarm_id += 1
            self.alarms[key] = Alarm(self._alarm_id, t, kind, text)
        else:
            a.active = True

    def _clear_alarm(self, kind: str, subject: str) -> None:
        a = self.alarms.get((kind, subject))
        if a is not None:
            a.active = False

    def _watch(self, t: float, bus: Bus) -> None:
        """Alarms from the declared signals and the run's events."""
        ev = bus.events
        while self._n_events_seen < len(ev):
            te, text = ev[self._n_events_seen]
            self._n_events_seen += 1
            self.events.append((float(te), str(text)))
            low = text.lower()
            own = low.startswith(("operator:", "mode-switch", "override"))
            if not own and _FAULT_WORDS.search(low):
                self._raise_alarm(float(te), "fault", text, f"{text} (t = {te:.1f} s)")
        # the tension check costs one comparison per chunk until an alarm is on
        if self._tensions and (self._tension_on or (bus["line_tension"] > self._t_alarm).any()):
            ratio = bus["line_tension"] / self._mbl
            for i in np.flatnonzero(ratio > self.tension_alarm):
                self._raise_alarm(
                    t,
                    "tension",
                    str(i + 1),
                    f"line {i + 1} tension {ratio[i]:.0%} of MBL "
                    f"(alarm at {self.tension_alarm:.0%})",
                )
            on = False
            for key, a in self.alarms.items():
                if key[0] == "tension" and a.active:
                    a.active = bool(ratio[int(key[1]) - 1] > self.tension_alarm)
                    on = on or a.active
            self._tension_on = on
        off = self._offset(bus)
        if off > self.watch_circles[1]:
            self._raise_alarm(
                t,
                "offset",
                "position",
                f"offset {off:.1f} m outside the alarm circle {self.watch_circles[1]:.1f} m",
            )
        else:
            self._clear_alarm("offset", "position")
        # acknowledged and cleared alarms leave the list
        if not self.alarms:
            return
        with self._lock:
            for key in [k for k, a in self.alarms.items() if a.acked and not a.active]:
                del self.alarms[key]

    def _setpoint(self, bus: Bus) -> np.ndarray:
        if "eta_r" in bus:
            return bus["eta_r"]
        if "eta_d" in bus:
            return bus["eta_d"]
        return np.array([self.origin[0], self.origin[1], 0.0])

    def _offset(self, bus: Bus) -> float:
        eta, sp = bus["eta"], self._setpoint(bus)
        return float(math.hypot(eta[0] - sp[0], eta[1] - sp[1]))

    def _mode_name(self, bus: Bus) -> str:
        if "mode" in bus:
            m = bus["mode"]
            return MODES[int(m)] if np.isfinite(m) else "?"
        ctrl = self.scenario.control
        return ctrl.mode if ctrl is not None else "passive"

    def _record_history(self, t: float, bus: Bus) -> None:
        row = {
            "t": t,
            "x": float(bus["eta"][0]),
            "y": float(bus["eta"][1]),
            "offset": self._offset(bus),
            "tension": _list(bus["line_tension"] / self._mbl)
            if "line_tension" in bus and self._mbl.size
            else [],
            "thrust": float(np.nansum(np.abs(bus["thrust"]))) if "thrust" in bus else 0.0,
            "power": float(np.nansum(bus["power"])) if "power" in bus else 0.0,
            "mode": self._mode_name(bus),
            "hs": float(bus["weather_hs"]) if "weather_hs" in bus else None,
            "wind": float(bus["weather_wind_speed"]) if "weather_wind_speed" in bus else None,
        }
        with self._lock:
            self.history.append(row)

    def _publish(self, force: bool = False) -> None:
        bus = self.simulation.bus
        sp = self._setpoint(bus)
        self._seq += 1
        snap = {
            "type": "state",
            "seq": self._seq,
            "t": self._t,
            "duration": self.scenario.duration,
            "speed": self._speed,
            "paused": self._paused,
            "done": bool(force),
            "behind": self.behind,
            "eta": _list(bus["eta"]),
            "setpoint": _list(sp),
            "offset": self._offset(bus),
            "mode": self._mode_name(bus),
            "supervisor": self._supervisor_on if self.limits.supervisor else None,
            "weather": {
                k: float(bus[f"weather_{k}"])
                for k in ("hs", "tp", "wind_speed", "current_speed")
                if f"weather_{k}" in bus
            },
            "line_tension": _list(bus["line_tension"]) if "line_tension" in bus else [],
            "line_active": _list(bus["line_active"]) if "line_active" in bus else [],
            "thrust": _list(bus["thrust"]) if "thrust" in bus else [],
            "azimuth": _list(bus["azimuth"]) if "azimuth" in bus else [],
            "power": float(np.nansum(bus["power"])) if "power" in bus else 0.0,
            "tau_thrusters": _list(bus["tau_thrusters"]) if "tau_thrusters" in bus else [],
            "alarms": [a.as_dict() for a in self.alarms.values()],
            "events": [[te, txt] for te, txt in self.events[-50:]],
            "pacing": {"max_lag": self.pacing.max_lag, "rms_lag": self.pacing.rms_lag},
        }
        with self._lock:
            self._snapshot = snap


#: Words of a fault event (whole words: a mode switch's ``lines_broken = 0`` is not a fault).
_FAULT_WORDS = re.compile(r"\b(broke|broken|fault\w*|fail\w*|detected|lost|alarm)\b")


def _list(a) -> list:
    """A JSON-safe list (NaN -> None)."""
    arr = np.asarray(a, dtype=float).ravel()
    return [float(v) if math.isfinite(v) else None for v in arr]


def _describe(cmd) -> str:
    if isinstance(cmd, SetMode):
        return f"mode -> {cmd.mode}"
    if isinstance(cmd, SetSetpoint):
        return (
            f"setpoint -> north {cmd.north:g} m, east {cmd.east:g} m, "
            f"heading {cmd.heading_deg:g} deg"
        )
    if isinstance(cmd, BreakLine):
        return f"break line {cmd.line}"
    if isinstance(cmd, FailThruster):
        return f"fail thruster {cmd.thruster}"
    if isinstance(cmd, PositionFault):
        if cmd.action == "drift":
            return (
                f"position reference drift (north {cmd.north_rate:g} m/s, "
                f"east {cmd.east_rate:g} m/s)"
            )
        return f"position reference {cmd.action}"
    if isinstance(cmd, SetWeather):
        return describe_weather(cmd)
    if isinstance(cmd, SetSupervisor):
        return "supervisor on (its rules choose the mode)" if cmd.on else "supervisor off"
    if isinstance(cmd, SetSpeed):
        return f"speed -> {cmd.speed:g}x" if cmd.speed > 0 else "speed -> full"
    if isinstance(cmd, Pause):
        return "pause" if cmd.paused else "resume"
    if isinstance(cmd, Acknowledge):
        return "acknowledge all alarms" if cmd.id is None else f"acknowledge alarm {cmd.id}"
    if isinstance(cmd, Stop):
        return "stop"
    return cmd.type
