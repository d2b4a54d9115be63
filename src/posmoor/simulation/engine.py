"""The engine: runs a wired block diagram against the compiled plant (the scheduler).

Block diagram (thesis Fig. 3.1): environment -> plant (vessel, mooring, thrusters) -> sensors
-> navigation -> guidance -> control -> allocation -> thrusters -> plant. The pieces live
apart: :mod:`~posmoor.simulation.plant` builds the plant, :mod:`~posmoor.simulation.assembly`
builds and wires the blocks (:func:`posmoor.signals.wire`),
:mod:`~posmoor.simulation.recorder` holds every recorded variable. This module only
schedules: the continuous plant is integrated by the compiled RK4 loop
(:mod:`posmoor.simulation.kernel`) in chunks between block updates; blocks run at their own
sample times and the plant holds their thrust between updates (zero-order hold).
"""

from __future__ import annotations

import time as _time
from collections.abc import Callable

import numpy as np
from numpy.typing import NDArray

from posmoor import __version__
from posmoor.constants import DOF_NAMES
from posmoor.errors import ScenarioError
from posmoor.mooring.system import spread_force_kernel
from posmoor.scenario.loader import load_scenario
from posmoor.scenario.models import Scenario
from posmoor.seeding import rng_for  # noqa: F401  (re-exported)
from posmoor.signals import PLANT, Block, Signal  # noqa: F401  (re-exported)
from posmoor.simulation import kernel as K
from posmoor.simulation.assembly import assemble, scenario_blocks  # noqa: F401  (re-exported)
from posmoor.simulation.plant import (  # noqa: F401  (re-exported)
    Plant,
    build_plant,
    resolve_vessel_and_database,
    wave_band,
)
from posmoor.simulation.recorder import Recorder
from posmoor.simulation.results import Results, make_dataset

Array = NDArray[np.float64]

STATE_NAMES = tuple(f"eta.{d}" for d in DOF_NAMES) + tuple(f"nu.{d}" for d in DOF_NAMES)


class SimulationDiverged(RuntimeError):
    """The plant state left its physical bounds or became non-finite."""


def _diagnose(sc: Scenario, plant: Plant, x_good: Array, x_try_t: float) -> str:
    """Explain a divergence: which state, when, and the likely cause."""
    ratio = np.abs(x_good) / plant.bound
    i = int(np.argmax(np.where(np.isfinite(ratio), ratio, np.inf)))
    finite = [T for T in plant.natural_periods.values() if np.isfinite(T)]
    causes = []
    # An unstable linearised plant explains most divergences: find its growing mode.
    v = plant.vessel
    Kt = v.G + (plant.mooring.G_mo if plant.mooring is not None else 0.0)
    Dt = v.D_L + (plant.mooring.D_mo if plant.mooring is not None else 0.0)
    Minv = np.linalg.inv(v.M_RB + v.M_A)
    A = np.block([[np.zeros((6, 6)), np.eye(6)], [-Minv @ Kt, -Minv @ Dt]])
    lam, vec = np.linalg.eig(A)
    j = int(np.argmax(lam.real))
    if lam[j].real > 1e-9:
        shape = np.abs(vec[:6, j]) * np.sqrt(np.abs(np.diag(Kt)) + np.abs(np.diag(Dt)) + 1e-30)
        dof = DOF_NAMES[int(np.argmax(shape))]
        causes.append(
            f"the linearised plant is unstable in a mode dominated by {dof} "
            f"(growth time {1 / lam[j].real:.3g} s): negative stiffness or damping "
            "(check mooring.stiffness, mooring.damping, control gains)"
        )
    if finite and sc.dt > min(finite) / 20:
        causes.append(
            f"the time step dt = {sc.dt} s is coarse for the shortest natural "
            f"period {min(finite):.2f} s"
        )
    if not causes and (abs(x_good[3]) > 0.5 or abs(x_good[4]) > 0.5):
        causes.append(
            "roll or pitch beyond 30 degrees: hydrostatic restoring too weak or "
            "overturning loads (wind areas, heel moment)"
        )
    if not causes:
        causes.append(
            "loads or control gains that feed energy into the motion (unstable "
            "closed loop, negative damping or stiffness)"
        )
    return (
        f"simulation diverged at t = {x_try_t:.2f} s: state {STATE_NAMES[i]} = "
        f"{x_good[i]:.4g} (bound {plant.bound[i]:.3g}); likely cause: " + "; ".join(causes)
    )


class Simulation:
    """A run of one scenario: builds the plant and the wired blocks once; :meth:`run` runs it.

    Everything that can be refused is refused here, before t = 0: the scenario against the
    vessel, the blocks' configuration, and the block diagram (:func:`posmoor.signals.wire`).

    Parameters
    ----------
    scenario : Scenario
    blocks : list of Block
        A caller's own blocks (declaring ``inputs`` and ``outputs``), run with the
        scenario's; the execution order follows their dependencies.
    plant : Plant, optional
        The scenario's plant when it is built already (e.g. to build ``blocks`` from it).
    control_system : bool
        Build the scenario's own sensors, observer, guidance, control and thrusters (False:
        ``blocks`` replace them; the dynamic lines stay).
    """

    def __init__(
        self,
        scenario: Scenario,
        blocks: list | None = None,
        plant: Plant | None = None,
        control_system: bool = True,
    ):
        self.scenario = scenario
        self.n_steps = int(round(scenario.duration / scenario.dt))
        self.stride = int(round((scenario.output.interval or scenario.dt) / scenario.dt))
        self.plant = build_plant(scenario, self.n_steps) if plant is None else plant
        self.wiring = assemble(
            scenario, self.plant, list(blocks or []), self._check_rates, control_system
        )
        self.blocks = self.wiring.order
        self.bus = self.wiring.bus
        self._line_breaks: list[tuple[int, str]] = []

    def request_line_break(self, line: int, reason: str = "operator command") -> None:
        """Break quasi-static line ``line`` (1-based) at the current step of :meth:`run`.

        The hook a block (e.g. the live console's operator block) calls from its ``update``
        to inject a line failure during a run: the engine applies it right after the due
        blocks' updates, like a scheduled ``mooring.failures`` entry, and logs the event
        ``"line N broke (reason)"``. A line already broken is left as it is.

        Raises
        ------
        ValueError
            The scenario has no quasi-static lines, or ``line`` is not one of them.
        """
        n_lines = self.plant.ml[2].size if self.plant.ml else 0
        if n_lines == 0:
            raise ValueError(
                "line breaks during a run need quasi-static lines "
                f"(mooring.type = {self.scenario.mooring.type!r})"
            )
        if not 1 <= int(line) <= n_lines:
            raise ValueError(f"line = {line}; allowed: 1..{n_lines}")
        self._line_breaks.append((int(line) - 1, str(reason)))

    def _check_rates(self, blocks: list) -> None:
        sc = self.scenario
        for b in blocks:
            k = b.sample_time / sc.dt
            if b.sample_time < sc.dt or abs(k - round(k)) > 1e-9:
                raise ScenarioError(
                    [
                        f"block {b.name}: sample_time = {b.sample_time} s must be a whole "
                        f"multiple of dt = {sc.dt} s"
                    ],
                    sc.name,
                )

    def run(
        self,
        progress: Callable[[float, float], None] | None = None,
        checkpoint: Callable[[object], None] | None = None,
    ):
        """Integrate the whole duration and return :class:`~posmoor.simulation.results.Results`.

        ``progress(t, duration)`` is called after every chunk; ``checkpoint(results)`` gets the
        partial results every ``output.checkpoint_interval`` of simulated time. On
        KeyboardInterrupt the partial results are returned with ``completed = False``.
        """
        sc, p, bus = self.scenario, self.plant, self.bus
        dt, n = sc.dt, self.n_steps
        n_out = n // self.stride + 1
        n_lines = p.ml[2].size
        rec = Recorder(n_out, self.stride, n_lines, self.wiring.signals, self.wiring.producers, bus)
        self.recorder = rec
        event = np.zeros(2)
        # scheduled breaks of quasi-static lines (a dynamic-lines block handles its own)
        timed = sorted(
            (int(round(f.time / dt)), f.line - 1)
            for f in sc.mooring.failures
            if f.time is not None and n_lines
        )
        x = np.zeros(12)
        x[:3] = sc.initial.position
        x[3:6] = np.deg2rad(sc.initial.angles_deg)
        x[6:] = sc.initial.velocity
        tau_ext = np.zeros(6)
        # the plant's side of the bus: what it writes before every update, what it holds
        tau_thr, tau_dyn = bus["tau_thrusters"], bus["tau_mooring_dynamic"]
        # true line tensions before every update (the catenary solve also warm-starts the
        # kernel's next one: skipping it when nobody reads them moves results by ~1e-11)
        has_lines = self.wiring.producers.get("line_tension") == PLANT

        def plant_to_bus(k: int) -> None:
            bus["t"] = k * dt
            bus["eta"] = x[:6]
            bus["nu"] = x[6:]
            if has_lines:  # true line tensions at this state, for sensors
                spread_force_kernel(x[:6], *p.ml[:8], np.zeros(6), p.ml[8], p.ml[9])
                bus["line_tension"] = p.ml[8]
                bus["line_active"] = p.ml[6]

        bus.events.clear()
        plant_to_bus(0)
        for b in self.blocks:
            b.reset(0.0, bus)
        tau_ext[:] = tau_thr + tau_dyn
        blocks = self.blocks
        block_steps = [int(round(b.sample_time / dt)) for b in blocks]
        chunk_default = max(1, int(round(min(600.0, sc.duration / 50) / dt)))
        ck_steps = max(1, int(round(sc.output.checkpoint_interval / dt)))
        next_ck = ck_steps
        data = p.pack(
            tau_ext=tau_ext,
            out_x=rec.x,
            out_loads=rec.loads,
            out_zeta=rec.zeta,
            out_tens=rec.kernel_tensions,
            event=event,
        )
        # Compile the kernel (or load it from numba's cache) before the clock starts, so the
        # real-time factor measures the simulation, not the compiler.
        t_c = _time.perf_counter()
        K.integrate(x.copy(), 0.0, 0, 0, dt, self.stride, data)
        self.compile_time = _time.perf_counter() - t_c
        k = 0
        completed = True
        wall0 = _time.perf_counter()
        try:
            while k < n:
                due = [b for b, m in zip(blocks, block_steps, strict=True) if k % m == 0]
                if due:
                    plant_to_bus(k)
                    for b in due:
                        b.update(k * dt, bus)
                    tau_ext[:] = tau_thr + tau_dyn
                while timed and timed[0][0] <= k:
                    _, li = timed.pop(0)
                    if p.ml[6][li] > 0.5:
                        p.ml[6][li] = 0.0
                        bus.events.append((k * dt, f"line {li + 1} broke (scheduled)"))
                while self._line_breaks:  # requested by a block (request_line_break)
                    li, why = self._line_breaks.pop(0)
                    if p.ml[6][li] > 0.5:
                        p.ml[6][li] = 0.0
                        bus.events.append((k * dt, f"line {li + 1} broke ({why})"))
                nxt = min(
                    [n, k + chunk_default, next_ck]
                    + [(k // m + 1) * m for m in block_steps]
                    + [ks for ks, _ in timed[:1]]
                )
                # bus signals are constant over the chunk (zero-order hold)
                rec.hold(k, nxt)
                status = K.integrate(x, k * dt, k, nxt - k, dt, self.stride, data)
                if status >= 0:
                    raise SimulationDiverged(_diagnose(sc, p, x, (k + status + 1) * dt))
                if status <= -2:  # a line broke on tension: log it, go on from that step
                    k += -status - 2
                    msg = (
                        f"line {int(event[0]) + 1} broke: fairlead tension {event[1]:.4g} N "
                        "above its limit"
                    )
                    bus.events.append((k * dt, msg))
                    continue
                k = nxt
                if progress is not None:
                    progress(k * dt, sc.duration)
                if checkpoint is not None and k >= next_ck and k < n:
                    checkpoint(self._results(k, False, wall0))
                if k >= next_ck:
                    next_ck += ck_steps
        except KeyboardInterrupt:
            completed = False
        # The final state (step n) is recorded if it falls on the output grid.
        if completed and n % self.stride == 0:
            row = n // self.stride
            rec.x[row] = x
            rec.hold_row(row)
            loads = np.zeros((K.N_LOADS, 6))
            rec.zeta[row] = K.record_state(n * dt, x, p.wind_half[2 * n], data, loads)
            rec.loads[row] = loads
            if n_lines:
                rec.tensions[row, :, 0] = p.ml[8]
                rec.tensions[row, :, 1] = p.ml[9]
        return self._results(k, completed, wall0)

    def _results(self, k_done: int, completed: bool, wall0: float) -> Results:
        sc, rec = self.scenario, self.recorder
        rows = rec.rows_done(k_done, completed)
        t = np.arange(rows) * self.stride * sc.dt
        ds = make_dataset(
            sc,
            t,
            rec.x[:rows],
            rec.loads[:rows],
            rec.zeta[:rows],
            completed=completed,
            version=__version__,
            extra=rec.variables(rows),
            events=list(self.bus.events),
        )
        wall = _time.perf_counter() - wall0
        ds.attrs["wall_time_s"] = wall
        ds.attrs["real_time_factor"] = (k_done * sc.dt / wall) if wall > 0 else float("inf")
        return Results(ds, scenario=sc, plant=self.plant)


def simulate(
    scenario: Scenario | str,
    duration: float | None = None,
    seed: int | None = None,
    blocks: list | None = None,
    overrides: list[str] | None = None,
    progress: Callable[[float, float], None] | None = None,
    checkpoint=None,
):
    """Run a scenario and return its :class:`~posmoor.simulation.results.Results`.

    Parameters
    ----------
    scenario : Scenario or str
        A scenario, a built-in name or a YAML path.
    duration : float, optional
        Override the simulated time. [s]
    seed : int, optional
        Override the seed.
    blocks : list of Block, optional
        Discrete blocks in the loop.
    overrides : list of str, optional
        ``key.path=value`` items.
    """
    ov = list(overrides or [])
    if duration is not None:
        ov.append(f"duration={duration}")
    if seed is not None:
        ov.append(f"seed={seed}")
    sc = load_scenario(scenario, ov) if (ov or not isinstance(scenario, Scenario)) else scenario
    return Simulation(sc, blocks).run(progress=progress, checkpoint=checkpoint)
