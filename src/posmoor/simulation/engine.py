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

import math
import time as _time
from collections.abc import Callable

import numpy as np
from numpy.typing import NDArray

from posmoor import __version__
from posmoor.constants import DOF_NAMES
from posmoor.errors import PosmoorError, ScenarioError
from posmoor.mooring.system import spread_force_kernel
from posmoor.scenario.loader import load_scenario
from posmoor.scenario.models import Scenario
from posmoor.seeding import rng_for  # noqa: F401  (re-exported)
from posmoor.signals import PLANT, Block, Signal  # noqa: F401  (re-exported)
from posmoor.simulation import kernel as K
from posmoor.simulation import plant_bus as PB
from posmoor.simulation.assembly import assemble, scenario_blocks  # noqa: F401  (re-exported)
from posmoor.simulation.chain import fuse_blocks
from posmoor.simulation.initial import initial_state, set_ramp, start_blocks
from posmoor.simulation.plant import (  # noqa: F401  (re-exported)
    Plant,
    build_plant,
    resolve_vessel_and_database,
    wave_band,
)
from posmoor.simulation.recorder import Recorder
from posmoor.simulation.results import Results, make_dataset
from posmoor.simulation.samples import InChunkSamples

Array = NDArray[np.float64]

STATE_NAMES = tuple(f"eta.{d}" for d in DOF_NAMES) + tuple(f"nu.{d}" for d in DOF_NAMES)


class SimulationDiverged(RuntimeError):
    """The plant state left its physical bounds or became non-finite.

    ``results`` holds everything computed up to the divergence (``completed = False``, the
    divergence in the ``divergence`` attribute and as the last event), when the engine got
    that far; ``None`` otherwise.
    """

    def __init__(self, message: str, results=None):
        super().__init__(message)
        self.results = results


def _nonfinite_inputs(wiring, bus) -> list[str]:
    """Produced bus signals that hold non-finite values, with their producers."""
    out = []
    for name, prod in wiring.producers.items():
        if prod == PLANT or name not in bus:
            continue
        a = bus[name]
        if a.size and not np.all(np.isfinite(a)):
            out.append(f"{name} (from {prod})")
    return out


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


#: plant signals an in-chunk block may read: the kernel's samples hold the state at the step
#: and, with quasi-static lines, their true fairlead tensions (the activity flags change only
#: between chunks: a break on tension ends the chunk)
_SAMPLED_SIGNALS = frozenset({"t", "eta", "nu", "line_tension", "line_active"})
#: what the plant reads from the blocks: a block writing it always cuts the chunk
_PLANT_INPUTS = frozenset({"tau_thrusters", "tau_mooring_dynamic"})


def in_chunk_blocks(blocks: list, wiring, dt: float) -> list[bool]:
    """Per block: whether it runs on the plant kernel's in-chunk samples.

    A block opts in with the class attribute ``IN_CHUNK = True``: its update depends on
    nothing but its declared inputs, its own state and ``t`` (no engine hooks, no wall
    clock). Such a block is run after each compiled chunk on the states the kernel stored at
    its sample steps, in step and wiring order, instead of cutting the chunk at each of its
    samples: bit-identical results (the same inputs, the same order of its own random draws,
    the same recorder rows and events), one kernel restart and one pass of the engine's loop
    fewer per sample (issue 10). It holds when

    * of the plant's signals it reads only ``t``, ``eta``, ``nu`` and the quasi-static lines'
      ``line_tension``, ``line_active`` (what a sample holds);
    * it writes nothing the plant reads (the thrust, the dynamic lines' load);
    * its other inputs come from blocks that cut the chunk (they are constant over it, as
      they were at its samples), from other in-chunk blocks (run before it at the same
      sample) or from nobody (a constant default);
    * its sample step is a multiple of ``m``, the shortest sample step among such blocks,
      so that one of them is due at each of the kernel's samples (taken every ``m`` steps,
      where the chunk would have been cut).

    A block that does not meet them runs as every other block.
    """
    out = []
    for b in blocks:
        ok = bool(getattr(b, "IN_CHUNK", False))
        ok = ok and all(n in _SAMPLED_SIGNALS for n in b.inputs if wiring.producers.get(n) == PLANT)
        ok = ok and not set(b.outputs) & _PLANT_INPUTS
        out.append(ok)
    steps = steps_of(blocks, dt)
    chosen = [m for m, f in zip(steps, out, strict=True) if f]
    if not chosen:
        return out
    m0 = min(chosen)
    return [f and m % m0 == 0 for m, f in zip(steps, out, strict=True)]


def steps_of(blocks: list, dt: float) -> list[int]:
    """Sample step of each block, in plant steps. [-]"""
    return [int(round(b.sample_time / dt)) for b in blocks]


class Schedule:
    """The block updates of a run, worked out once before t = 0 (the scheduler's table).

    Block i runs at the steps ``k`` with ``k % m_i == 0`` (``m_i = sample_time_i / dt``).
    The pattern repeats every ``L = lcm(m_i)`` steps, so for each phase ``k % L`` the tuple
    of due ``update`` methods (in wiring order) and the number of steps to the next update
    are tabulated; the loop then does one look-up per chunk instead of building lists.
    With no blocks, or an ``L`` too long to tabulate, they are worked out per chunk.

    Parameters
    ----------
    blocks : list of Block
        In execution order.
    steps : list of int
        ``m_i`` per block. [-]
    max_period : int
        Longest table kept. [steps]
    in_chunk : list of bool, optional
        Per block: it also runs on the plant kernel's in-chunk samples
        (:func:`in_chunk_blocks`), so its updates are due at the chunk's ends as usual but
        do not cut a chunk (the gap ignores them).
    """

    def __init__(
        self,
        blocks: list,
        steps: list[int],
        max_period: int = 100_000,
        in_chunk: list[bool] | None = None,
    ):
        self.blocks = list(blocks)
        self.steps = [int(m) for m in steps]
        flags = [False] * len(self.steps) if in_chunk is None else [bool(f) for f in in_chunk]
        #: the sample steps that cut a chunk (blocks run on in-chunk samples do not)
        self._cut = [m for m, f in zip(self.steps, flags, strict=True) if not f]
        period = math.lcm(*self.steps) if self.steps else 1
        self.period = period if period <= max_period else 0
        #: per phase ``k % period``: the due update methods and the steps to the next update
        self.due: list[tuple] = []
        self.gap: list[int] = []
        if self.period:
            for r in range(self.period):
                self.due.append(self._due_at(r))
                self.gap.append(self._gap_at(r))

    def _due_at(self, k: int) -> tuple:
        # the bound update methods, read when the schedule is built (after every reset)
        return tuple(b.update for b, m in zip(self.blocks, self.steps, strict=True) if k % m == 0)

    def _gap_at(self, k: int) -> int:
        if not self._cut:
            return 1 << 62
        return min((k // m + 1) * m for m in self._cut) - k

    def at(self, k: int) -> tuple[tuple, int]:
        """(due update methods, steps to the next block update) at step ``k``."""
        if self.period:
            r = k % self.period
            return self.due[r], self.gap[r]
        return self._due_at(k), self._gap_at(k)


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
        # the dynamic loads' ramp from the equilibrium start (kernel parameters)
        self.ramp = set_ramp(scenario, self.plant)
        self.wiring = assemble(
            scenario, self.plant, list(blocks or []), self._check_rates, control_system
        )
        self.blocks = self.wiring.order
        self.bus = self.wiring.bus
        #: run consecutive compiled blocks of one sample time as one call
        #: (:func:`posmoor.simulation.chain.fuse_blocks`) and a chunk's in-chunk samples of
        #: the gyro, position reference and observer as one call
        #: (:class:`posmoor.simulation.samples.InChunkSamples`); the same numbers, False:
        #: each block's own update, e.g. to time them one by one
        self.fuse = True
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
        checkpoint=None,
        resume_from=None,
        stop: Callable[[], bool] | None = None,
    ):
        """Integrate the whole duration and return :class:`~posmoor.simulation.results.Results`.

        Parameters
        ----------
        progress : callable, optional
            ``progress(t, duration)`` after every chunk.
        checkpoint : CheckpointWriter or callable, optional
            A :class:`~posmoor.simulation.checkpoint.CheckpointWriter` appends the new rows and
            the engine's whole state every ``output.checkpoint_interval`` of simulated time
            and every ``output.checkpoint_wall_interval`` of wall time, and when ``stop``
            asks to stop; a plain callable gets the partial results every
            ``output.checkpoint_interval`` of simulated time.
        resume_from : path, optional
            Output folder of an interrupted run: continue from its last checkpoint (the
            recorder rows, plant, bus, block, RNG and event states), giving the results of
            the uninterrupted run.
        stop : callable, optional
            Polled after every chunk; True stops the run there (a checkpoint is written).

        On KeyboardInterrupt (or ``stop``) the partial results are returned with
        ``completed = False``. A divergence raises :class:`SimulationDiverged` holding the
        results up to it.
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
        # the static equilibrium under the mean loads, or the scenario's given state
        x, self.equilibrium = initial_state(sc, p)
        tau_ext = np.zeros(6)
        # the plant's side of the bus: what it writes before every update, what it holds
        tau_thr, tau_dyn = bus["tau_thrusters"], bus["tau_mooring_dynamic"]
        # true line tensions before every update (the catenary solve also warm-starts the
        # kernel's next one: skipping it when nobody reads them moves results by ~1e-11)
        has_lines = self.wiring.producers.get("line_tension") == PLANT

        # the bus arrays the plant writes (bound once: the bus's arrays never move)
        b_t, b_eta, b_nu = bus["t"], bus["eta"], bus["nu"]
        b_tens = bus["line_tension"] if has_lines else None
        b_act = bus["line_active"] if has_lines else None
        x_eta, x_nu = x[:6], x[6:]
        ml_args, ml_t, ml_ta, ml_active = p.ml[:8], p.ml[8], p.ml[9], p.ml[6]
        tau_lines = np.zeros(6)  # the kernel's load output, not used here

        cat_reported: list[int] = []  # lines whose catenary non-convergence is logged

        def report_catenary(nfail: int, hv, k: int, failed=None) -> None:
            # the kernel keeps the last Newton iterate of a line that did not converge (and
            # starts it cold next time); the run goes on, the event says where and which line
            # (``failed``: per line, whether it did, when hv has moved on since: samples)
            if nfail <= 0:
                return
            for i in range(n_lines):
                if failed is not None:
                    bad = failed[i] > 0.5
                else:
                    bad = p.ml[6][i] > 0.5 and hv[i, 0] == 0.0 and hv[i, 1] == 0.0
                if bad:
                    if i not in cat_reported:
                        cat_reported.append(i)
                        bus.events.append(
                            (
                                k * dt,
                                f"catenary of line {i + 1} did not converge at this state "
                                "(its load is the last Newton iterate; later ones are not "
                                "logged)",
                            )
                        )

        def check_catenary(k: int) -> None:
            # on a copy of the warm start: the check must not move the run's results
            if n_lines:
                hv = p.ml[7].copy()
                nf = spread_force_kernel(
                    x[:6], *p.ml[:7], hv, np.zeros(6), np.zeros(n_lines), np.zeros(n_lines)
                )
                report_catenary(int(nf), hv, k)

        def plant_to_bus(k: int) -> None:
            b_t[...] = k * dt
            b_eta[:] = x_eta
            b_nu[:] = x_nu
            if has_lines:  # true line tensions at this state, for sensors
                nf = spread_force_kernel(x_eta, *ml_args, tau_lines, ml_t, ml_ta)
                report_catenary(int(nf), p.ml[7], k)
                b_tens[:] = ml_t
                b_act[:] = ml_active

        bus.events.clear()
        plant_to_bus(0)
        to_bus = PB.to_bus  # bound once (a benchmark may wrap it before the run)
        plant_on_bus = PB.plant_bus(bus, tuple(p.ml[:10]), has_lines)
        for b in self.blocks:
            b.reset(0.0, bus)
        if self.equilibrium is not None:  # observer and integrators start converged
            start_blocks(self.blocks, self.equilibrium, bus)
        tau_ext[:] = tau_thr + tau_dyn
        blocks = self.blocks
        block_steps = steps_of(blocks, dt)
        # blocks that read only the plant's state run on the kernel's in-chunk samples
        # (in_chunk_blocks): they do not cut the chunk at each of their samples
        in_chunk = in_chunk_blocks(blocks, self.wiring, dt)
        sampled = [
            (b.update, m) for b, m, f in zip(blocks, block_steps, in_chunk, strict=True) if f
        ]
        m_s = min(m for _, m in sampled) if sampled else 0  # each a multiple of it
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
            sample_every=m_s,
            sample_rows=chunk_default // m_s + 2 if m_s else 0,
            sample_lines=has_lines,
        )
        samp, samples = K.chunk_samples(data)  # the kernel's in-chunk samples (shared)
        from posmoor.simulation.checkpoint import plant_radiation_states

        plant_xr = plant_radiation_states(data)  # shares the kernel's array
        writer = checkpoint if hasattr(checkpoint, "write") else None
        wall_ck = float(getattr(sc.output, "checkpoint_wall_interval", 60.0))
        k = 0
        wall_before = 0.0
        if resume_from is not None:
            k, next_ck, timed, wall_before = self._restore(resume_from, x, event, tau_ext)
            cat_reported[:] = self._restored_catenary
            xr_saved = self._restored_xr
            if xr_saved is not None:
                if xr_saved.shape != plant_xr.shape:
                    raise ScenarioError(
                        [f"{resume_from}: the checkpoint's fluid-memory states do not fit"],
                        sc.name,
                    )
                plant_xr[:] = xr_saved  # Cummins radiation states (in the packed plant data)
        # The scheduler's table, on the blocks as reset (and restored): consecutive compiled
        # blocks of one sample time run as one fused call (simulation/chain.py)
        if self.fuse:
            units, unit_steps, unit_flags = fuse_blocks(blocks, block_steps, in_chunk)
        else:
            units, unit_steps, unit_flags = blocks, block_steps, in_chunk
        # the in-chunk samples as one compiled call per chunk when every in-chunk block is one
        # it runs (simulation/samples.py); else block by block. At the chunk ends, too, when
        # those blocks are consecutive in the wiring order: one unit of the schedule, due
        # every m_s steps, in their place
        s_blocks = [b for b, f in zip(blocks, in_chunk, strict=True) if f]
        s_steps = [m for m, f in zip(block_steps, in_chunk, strict=True) if f]
        fused_samples = (
            InChunkSamples(s_blocks, s_steps, bus, rec, dt, has_lines)
            if self.fuse and InChunkSamples.plan(s_blocks)
            else None
        )
        if fused_samples is not None:
            at = [i for i, u in enumerate(units) if any(u is b for b in s_blocks)]
            if at == list(range(at[0], at[0] + len(s_blocks))):
                i0, i1 = at[0], at[0] + len(s_blocks)
                units = [*units[:i0], fused_samples, *units[i1:]]
                unit_steps = [*unit_steps[:i0], m_s, *unit_steps[i1:]]
                unit_flags = [*unit_flags[:i0], True, *unit_flags[i1:]]
        schedule = Schedule(units, unit_steps, in_chunk=unit_flags)
        period, due_tab, gap_tab = schedule.period, schedule.due, schedule.gap
        # Compile the kernel (or load it from numba's cache) before the clock starts, so the
        # real-time factor measures the simulation, not the compiler.
        t_c = _time.perf_counter()
        K.integrate(x.copy(), 0.0, 0, 0, dt, self.stride, data)
        self.compile_time = _time.perf_counter() - t_c
        completed = True
        wall0 = _time.perf_counter()
        self._wall_before = wall_before
        last_ck = wall0

        def write_checkpoint(k: int) -> None:
            engine = {
                "k": k,
                "next_ck": next_ck,
                "timed": [list(t) for t in timed],
                "x": x,
                "event": event,
                "tau_ext": tau_ext,
                "ml": [a for a in p.ml if isinstance(a, np.ndarray)],
                "bus": bus.buffer,
                "events": [[float(te), str(txt)] for te, txt in bus.events],
                "wall_s": wall_before + _time.perf_counter() - wall0,
                "catenary_reported": list(cat_reported),
                "xr": np.array(plant_xr),  # fluid-memory (Cummins) states of the plant
                # further plant arrays that change during a run (e.g. fluid-memory states),
                # named by the plant in STATE
                "plant": {a: getattr(p, a) for a in getattr(p, "STATE", ())},
            }
            writer.write(self, k, engine, min(rec.x.shape[0], -(-k // self.stride)))

        def block_failed(update, t_k: float, k: int, e: Exception) -> SimulationDiverged:
            # a block's update raised: the diagnosis, with the results up to step k
            name = getattr(getattr(update, "__self__", None), "name", "?")
            return SimulationDiverged(
                f"block {name} failed at t = {t_k:.2f} s "
                f"({type(e).__name__}: {e}); non-finite signals: "
                + (", ".join(_nonfinite_inputs(self.wiring, bus)) or "none"),
                self._diverged(k, wall0, f"block {name} failed: {e}"),
            )

        # what a block's update may raise when its numbers go wrong (an input error found
        # late, a PosmoorError, keeps its own class)
        block_errors = (ArithmeticError, ValueError, np.linalg.LinAlgError)

        # views of the kernel's sample rows, and the in-chunk updates due per phase of their
        # steps (tabulated once, like the Schedule)
        s_eta, s_nu = samples[:, K.C_X : K.C_X + 6], samples[:, K.C_X + 6 : K.C_X + 12]
        s_nfail = samples[:, K.C_NFAIL]
        s_failed = samples[:, K.S_COLS : K.S_COLS + n_lines]
        s_tens = samples[:, K.S_COLS + n_lines : K.S_COLS + 2 * n_lines]
        s_period = math.lcm(*(m for _, m in sampled)) if sampled else 1
        if s_period > 100_000:  # too long to tabulate (as in Schedule): per sample
            s_period = 0
        s_due = [tuple(u for u, m in sampled if r % m == 0) for r in range(s_period)]
        # eta and nu side by side on the bus (the plant's signals are declared in that order):
        # one copy of the sample's state instead of two
        (e0, e1), (n0, n1) = bus.offsets["eta"], bus.offsets["nu"]
        b_x = bus.buffer[e0:n1] if e1 == n0 and e1 - e0 == 6 and n1 - n0 == 6 else None
        s_x = samples[:, K.C_X : K.C_X + 12]
        stride = self.stride
        rec_table, rec_region = rec.table, rec.region

        def sample_one(i: int, j: int, nxt: int) -> None:
            # one in-chunk sample (row i, step j; the next one at step nxt) as if it had been
            # a chunk end: the plant's signals on the bus, the catenary report, the due
            # updates, the recorder rows up to the next sample (zero-order hold; the
            # recorder's hold written out here, it runs once per sample)
            t_j = j * dt
            b_t[...] = t_j
            if b_x is not None:
                b_x[:] = s_x[i]
            else:
                b_eta[:] = s_eta[i]
                b_nu[:] = s_nu[i]
            if has_lines:
                b_tens[:] = s_tens[i]  # the kernel's solve at this sample (load cells)
                nf = int(s_nfail[i])
                if nf > 0:
                    report_catenary(nf, None, j, s_failed[i])
            due_j = s_due[j % s_period] if s_period else tuple(u for u, m in sampled if j % m == 0)
            update = None
            try:
                for update in due_j:
                    update(t_j, bus)
            except block_errors as e:
                if isinstance(e, PosmoorError):
                    raise
                raise block_failed(update, t_j, j, e) from e
            r0, r1 = -(-j // stride), -(-nxt // stride)
            if r1 > r0:
                rec.table[r0:r1] = rec.region

        def run_samples(rows: int, end: int) -> None:
            # the in-chunk blocks on the kernel's samples, in step order: the fused call
            # (simulation/samples.py) as far as it goes, each sample it leaves (a draw
            # refill, a fault window, an event) by the blocks' own updates; or all of them so
            # without a fused plan
            if fused_samples is None:
                steps = samples[:rows, K.C_STEP].astype(np.int64).tolist()
                steps.append(end)
                for i in range(rows):
                    sample_one(i, steps[i], steps[i + 1])
                return
            i = 0
            while True:
                i = fused_samples.replay(samples, i, rows, end, dt)
                if i >= rows:
                    return
                nxt = int(samples[i + 1, K.C_STEP]) if i + 1 < rows else end
                sample_one(i, int(samples[i, K.C_STEP]), nxt)
                i += 1
                fused_samples.rebuild()  # the blocks may have rebound their arrays

        try:
            while k < n:
                if period:  # the precomputed table (Schedule)
                    r = k % period
                    due, gap = due_tab[r], gap_tab[r]
                else:
                    due, gap = schedule.at(k)
                if due:
                    # plant_to_bus(k) in one compiled call (simulation/plant_bus.py): the
                    # same writes and catenary solve on the same arrays
                    t_k = k * dt
                    nf = to_bus(plant_on_bus, x, t_k)
                    if nf > 0:
                        report_catenary(int(nf), p.ml[7], k)
                    update = None
                    try:
                        for update in due:
                            update(t_k, bus)
                    except block_errors as e:
                        if isinstance(e, PosmoorError):
                            raise
                        raise block_failed(update, t_k, k, e) from e
                    np.add(tau_thr, tau_dyn, out=tau_ext)
                    # a finite sum of six finite loads (one Python float), checked entry by
                    # entry only when it is not
                    if not math.isfinite(sum(tau_ext.tolist())) and not np.all(
                        np.isfinite(tau_ext)
                    ):
                        bad = _nonfinite_inputs(self.wiring, bus)
                        msg = (
                            f"simulation diverged at t = {t_k:.2f} s: the load the blocks "
                            f"hand the plant is not finite; non-finite signals: "
                            + (", ".join(bad) or "none")
                            + " (an observer or controller that does not converge: check "
                            "its gains and sample time)"
                        )
                        raise SimulationDiverged(msg, self._diverged(k, wall0, msg))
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
                nxt = min(n, k + chunk_default, next_ck, k + gap)
                if timed and timed[0][0] < nxt:
                    nxt = timed[0][0]
                # bus signals are constant over the chunk (zero-order hold)
                r0, r1 = -(-k // stride), -(-nxt // stride)  # rec.hold(k, nxt) written out
                if r1 > r0:
                    rec_table[r0:r1] = rec_region
                if m_s:
                    samp[1] = 0
                status = K.integrate(x, k * dt, k, nxt - k, dt, self.stride, data)
                if m_s and samp[1]:  # up to the step the kernel stopped at
                    stop_k = nxt if status == -1 else k + (status if status >= 0 else -status - 2)
                    run_samples(int(samp[1]), min(nxt, stop_k + 1) if status != -1 else nxt)
                if status >= 0:
                    msg = _diagnose(sc, p, x, (k + status + 1) * dt)
                    raise SimulationDiverged(msg, self._diverged(k + status, wall0, msg))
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
                due_ck = k >= next_ck
                if due_ck or k >= n:
                    check_catenary(k)
                if writer is None and checkpoint is not None and due_ck and k < n:
                    checkpoint(self._results(k, False, wall0))
                if due_ck:
                    next_ck += ck_steps
                halt = stop is not None and stop()
                if writer is not None and k < n:
                    now = _time.perf_counter()
                    if due_ck or halt or now - last_ck >= wall_ck:
                        write_checkpoint(k)
                        last_ck = _time.perf_counter()
                if halt and k < n:
                    completed = False
                    break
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

    def _restore(self, outdir, x, event, tau_ext):
        """Put the last checkpoint of ``outdir`` into this (reset) run; see :meth:`run`."""
        from posmoor.simulation.checkpoint import (
            CheckpointError,
            decode_engine,
            load_checkpoint,
            restore_state,
        )

        ck = load_checkpoint(outdir, self)
        arrays, state = ck["arrays"], ck["state"]
        eng = decode_engine(state["engine"], arrays)
        names = [b.name for b in self.blocks]
        specs = state.get("blocks")
        if specs is None or len(specs) != len(names):
            raise CheckpointError(f"{outdir}: the checkpoint's blocks are not this run's {names}")
        x[:] = eng["x"]
        event[:] = eng["event"]
        tau_ext[:] = eng["tau_ext"]
        mls = [a for a in self.plant.ml if isinstance(a, np.ndarray)]
        if len(mls) != len(eng["ml"]):
            raise CheckpointError(f"{outdir}: the checkpoint's mooring lines are not this run's")
        for a, saved in zip(mls, eng["ml"], strict=True):
            a[...] = saved
        for a, saved in eng.get("plant", {}).items():
            cur = getattr(self.plant, a)
            if isinstance(cur, np.ndarray) and isinstance(saved, np.ndarray):
                cur[...] = saved
            else:
                setattr(self.plant, a, saved)
        self.bus.buffer[:] = eng["bus"]
        self.bus.events[:] = [(float(te), str(txt)) for te, txt in eng["events"]]
        for b, spec in zip(self.blocks, specs, strict=True):
            restore_state(b, spec, arrays, f"block {b.name}")
        for b in self.blocks:  # state that rebuilds other blocks' models (recovery)
            if callable(getattr(b, "restored", None)):
                b.restored()
        timed = [(int(a), int(b)) for a, b in eng["timed"]]
        self._restored_catenary = [int(i) for i in eng.get("catenary_reported", [])]
        self._restored_xr = eng.get("xr")
        return int(eng["k"]), int(eng["next_ck"]), timed, float(eng["wall_s"])

    def _diverged(self, k_done: int, wall0: float, message: str) -> Results | None:
        """The results up to a divergence, with the divergence recorded in them."""
        try:
            self.bus.events.append((k_done * self.scenario.dt, f"simulation diverged: {message}"))
            res = self._results(max(0, k_done), False, wall0)
        except Exception:  # noqa: BLE001 - the diagnosis must reach the user regardless
            return None
        res.dataset.attrs["divergence"] = message
        return res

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
        wall = _time.perf_counter() - wall0 + getattr(self, "_wall_before", 0.0)
        ds.attrs["wall_time_s"] = wall
        ds.attrs["real_time_factor"] = (k_done * sc.dt / wall) if wall > 0 else float("inf")
        ds.attrs["initial_mode"] = sc.initial.resolved_mode
        ds.attrs["ramp_s"] = self.ramp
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
