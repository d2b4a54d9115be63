"""The FMI 2.0 co-simulation slave of a posmoor scenario (run by pythonfmu inside the importing
tool's Python, which must have posmoor installed).

Rig, mooring and environment are the scenario's plant; the scenario's sensors stay in the loop;
posmoor's own control system (observer, guidance, control, allocation, thrusters) is replaced
by the FMU's input, the thruster load ``tau_thrusters`` on the rig (body axes about CO, held
over each communication step). The unchanged engine runs in a worker thread: a gate block,
due at every plant step, hands the sampled signals to the master at each communication point
and waits there for its next ``do_step``, so that the FMU integrates exactly what
``posmoor.simulate`` integrates.
"""

from __future__ import annotations

import gc
import math
import queue
import threading
from pathlib import Path
from typing import Any

import numpy as np
import yaml
from pythonfmu import Fmi2Causality, Fmi2Slave, Fmi2Variability, Integer, Real

from posmoor.constants import DOF_NAMES
from posmoor.scenario.loader import scenario_from_dict
from posmoor.scenario.models import Scenario
from posmoor.signals import U_LOAD6, Bus, Port, Signal
from posmoor.simulation.engine import Simulation

#: Name of the scenario file among the FMU's resources.
SCENARIO_FILE = "scenario.yaml"
#: Scenario sections whose numeric fields are FMU parameters (``waves.hs``, ``seed``, ...).
PARAMETER_SECTIONS = ("waves", "wind", "current", "initial")
#: Sections the FMU's input replaces (left out of the scenario it runs).
REPLACED = ("observer", "control", "setpoint_chasing", "backstepping", "thrusters", "hil")
#: Wall-clock limit of one hand-over between the master and the engine thread. [s]
HANDOVER_TIMEOUT = 600.0
_EPS = 1e-9


class _Stop(Exception):
    """Raised in the engine thread to end the run when the master terminates."""


def open_loop(data: dict) -> dict:
    """The scenario mapping the FMU runs: posmoor's control system removed (the FMU input
    is the thruster load), the scenario's sensors kept."""
    d = dict(data)
    for key in REPLACED:
        d.pop(key, None)
    return d


def _outputs_of(sim: Simulation) -> list[tuple[str, str, int, str]]:
    """(FMU name, signal, index, units) of every output: the sensors' measurements (entries a
    sensor never measures are left out), then the true eta, nu and line tensions."""
    out: list[tuple[str, str, int, str]] = []
    wired = sim.wiring.signals
    for sig in ("y_position", "y_gyro", "y_wind", "y_tension"):
        if sig not in wired:
            continue
        n = int(np.prod(wired[sig].shape))
        for i in range(n):
            if sig == "y_gyro" and i < 3:
                continue  # a gyro measures p, q, r only
            sensors = sim.scenario.sensors
            if sig == "y_position" and sensors is not None and sensors.position.dofs == "3dof":
                if i not in (0, 1, 5):
                    continue
            label = DOF_NAMES[i] if wired[sig].dims == ("dof",) else str(i + 1)
            if sig == "y_wind":
                label = ("speed", "direction")[i]
            out.append((f"{sig}.{label}", sig, i, wired[sig].units))
    for sig in ("eta", "nu"):
        out += [(f"{sig}.{d}", sig, i, wired[sig].units) for i, d in enumerate(DOF_NAMES)]
    if "line_tension" in wired:
        n = int(np.prod(wired["line_tension"].shape))
        out += [(f"line_tension[{i + 1}]", "line_tension", i, "N") for i in range(n)]
    return out


class Gate:
    """Block due at every plant step: writes the FMU input ``tau_thrusters`` and, at each
    communication point, hands the sampled signals to the master and waits for the next step.
    """

    name = "fmu_gate"

    def __init__(self, dt: float, reads: dict[str, Port]):
        self.sample_time = float(dt)
        self.inputs = reads
        self.outputs = {
            "tau_thrusters": Signal(
                (6,), ("dof",), U_LOAD6, "thruster load on the rig (FMU input), about CO"
            )
        }
        self.to_engine: queue.Queue = queue.Queue()
        self.to_master: queue.Queue = queue.Queue()
        self.target = 0.0
        self.u = np.zeros(6)

    def reset(self, t0: float, bus: Bus) -> None:
        bus["tau_thrusters"] = self.u

    def update(self, t: float, bus: Bus) -> None:
        if t >= self.target - _EPS:
            sample = {name: np.array(bus[name]) for name in self.inputs}
            self.to_master.put((t, sample, list(bus.events)))
            msg = self.to_engine.get(timeout=HANDOVER_TIMEOUT)
            if msg is None:
                raise _Stop
            self.target, self.u = msg
        bus["tau_thrusters"] = self.u


class PosmoorSlave(Fmi2Slave):
    """A posmoor scenario as an FMI 2.0 co-simulation slave.

    Inputs: ``tau_thrusters.surge`` ... ``tau_thrusters.yaw``, the thruster load on the rig
    [N, N m] in body axes about CO, held over each step. Outputs: the scenario's sensor
    signals (``y_position.surge`` ...), the true ``eta.*``, ``nu.*`` and the fairlead
    ``line_tension[i]`` [N]. Parameters: ``seed`` and every number of the scenario's waves,
    wind, current and initial sections (``waves.hs`` ...), fixed at initialisation. The
    communication step must be a whole multiple of the scenario's ``dt``.
    """

    def __init__(self, **kwargs: Any):
        super().__init__(**kwargs)
        path = Path(self.resources or ".") / SCENARIO_FILE
        self._data = open_loop(yaml.safe_load(path.read_text()))
        self._sc = scenario_from_dict(self._data, str(path))
        self.description = f"posmoor scenario {self._sc.name!r}: rig, mooring, environment"
        self._params: dict[str, float | int] = {"seed": self._sc.seed}
        self.register_variable(
            Integer(
                "seed",
                causality=Fmi2Causality.parameter,
                variability=Fmi2Variability.fixed,
                getter=lambda: int(self._params["seed"]),
                setter=lambda v: self._params.__setitem__("seed", int(v)),
                description="seed of every random source [-]",
            )
        )
        dumped = self._sc.model_dump(mode="json")
        for sec in PARAMETER_SECTIONS:
            for key, val in dumped.get(sec, {}).items():
                vals = val if isinstance(val, list) else [val]
                if not all(isinstance(v, int | float) and not isinstance(v, bool) for v in vals):
                    continue
                for i, v in enumerate(vals):
                    name = f"{sec}.{key}" + (f"[{i + 1}]" if isinstance(val, list) else "")
                    self._add_param(name, v)
        self.u = np.zeros(6)
        for i, d in enumerate(DOF_NAMES):
            self.register_variable(
                Real(
                    f"tau_thrusters.{d}",
                    start=0.0,
                    causality=Fmi2Causality.input,
                    variability=Fmi2Variability.continuous,
                    getter=lambda i=i: float(self.u[i]),
                    setter=lambda v, i=i: self.u.__setitem__(i, float(v)),
                    description="thruster load on the rig, body axes about CO "
                    + ("[N]" if i < 3 else "[N m]"),
                )
            )
        # the outputs follow the wired diagram of the scenario (which sensors it has)
        probe = Simulation(self._scenario({"duration": max(self._sc.dt * 2, 1.0)}), [])
        self._outs = _outputs_of(probe)
        self._y = np.full(len(self._outs), math.nan)
        for j, (name, _, _, units) in enumerate(self._outs):
            self.register_variable(
                Real(
                    name,
                    causality=Fmi2Causality.output,
                    variability=Fmi2Variability.continuous,
                    getter=lambda j=j: float(self._y[j]),
                    description=f"[{units}]",
                )
            )
        self._thread: threading.Thread | None = None
        self._gate: Gate | None = None
        self._error: BaseException | None = None
        self._stop_time: float | None = None
        self.events: list = []

    def _add_param(self, name: str, value: float | int) -> None:
        kind = int if isinstance(value, int) else float  # scenario integers stay Integer
        self._params[name] = kind(value)
        self.register_variable(
            (Integer if kind is int else Real)(
                name,
                start=kind(value),
                causality=Fmi2Causality.parameter,
                variability=Fmi2Variability.fixed,
                getter=lambda: kind(self._params[name]),
                setter=lambda v: self._params.__setitem__(name, kind(v)),
                description="scenario field (units as in the scenario schema)",
            )
        )

    def _scenario(self, top: dict | None = None) -> Scenario:
        d = yaml.safe_load(yaml.safe_dump(self._data))  # a deep copy
        d["seed"] = int(self._params["seed"])
        for name, v in self._params.items():
            if name == "seed":
                continue
            sec, rest = name.split(".", 1)
            if "[" in rest:
                key, idx = rest[:-1].split("[")
                d.setdefault(sec, {}).setdefault(key, list(getattr(getattr(self._sc, sec), key)))
                d[sec][key][int(idx) - 1] = v
            else:
                d.setdefault(sec, {})[rest] = v
        d.update(top or {})
        return scenario_from_dict(d, "fmu parameters")

    def setup_experiment(
        self, start_time: float, stop_time: float | None, tolerance: float | None
    ) -> None:
        if start_time != 0.0:
            raise ValueError(f"startTime = {start_time} s; allowed: 0 (posmoor starts at t = 0)")
        self._stop_time = stop_time

    def exit_initialization_mode(self) -> None:
        sc0 = self._sc
        stop = self._stop_time if self._stop_time is not None else sc0.duration
        # one plant step past the stop time, so that the gate also runs at t = stop
        sc = self._scenario({"duration": float(stop) + sc0.dt})
        reads = {}
        probe = Simulation(sc, [])
        for _, sig, _, _ in self._outs:
            s = probe.wiring.signals[sig]
            reads[sig] = Port(tuple(s.shape), s.units)
        self._gate = gate = Gate(sc.dt, reads)
        self._sim = Simulation(sc, [gate], plant=probe.plant)
        self._dt = sc.dt
        self._gate.target = 0.0
        # Inside an FMU the host's Python runs posmoor through pythonfmu's embedded binding,
        # and a full garbage collection there crashed the host (segmentation fault while
        # traversing Cython's shared `_cython_3_*` runtime module; fmpy 0.3, pythonfmu 0.7,
        # found by walking gc.get_objects() in the FMU). Freezing what is alive now (the
        # imported modules, the built plant) keeps every later collection off those objects;
        # the run's own garbage is still collected.
        gc.freeze()
        self._thread = threading.Thread(target=self._run, name="posmoor-fmu", daemon=True)
        self._thread.start()
        self._receive()

    def _run(self) -> None:
        assert self._gate is not None
        try:
            self._sim.run()
        except _Stop:
            pass
        except BaseException as err:  # handed to the master at its next call
            self._error = err
            self._gate.to_master.put(None)

    def _receive(self) -> None:
        assert self._gate is not None
        msg = self._gate.to_master.get(timeout=HANDOVER_TIMEOUT)
        if msg is None:
            raise RuntimeError(f"posmoor FMU: the simulation stopped: {self._error}")
        t, sample, self.events = msg
        for j, (_, sig, i, _) in enumerate(self._outs):
            self._y[j] = sample[sig].reshape(-1)[i]
        self.time = t

    def do_step(self, current_time: float, step_size: float) -> bool:
        k = step_size / self._dt
        if abs(k - round(k)) > 1e-6 or round(k) < 1:
            raise ValueError(
                f"communication step {step_size} s is not a whole multiple of the scenario's "
                f"dt = {self._dt} s"
            )
        assert self._gate is not None, "do_step before exit_initialization_mode"
        self._gate.to_engine.put((current_time + step_size, self.u.copy()))
        self._receive()
        return True

    def terminate(self) -> None:
        if self._gate is not None and self._thread is not None and self._thread.is_alive():
            self._gate.to_engine.put(None)
            self._thread.join(timeout=10.0)
