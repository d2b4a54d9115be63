"""Fused in-chunk samples: the rate gyro, the position reference and the passive observer of
a whole chunk's samples in one compiled call (issue 10 benchmark: the engine's share).

The engine runs blocks that read only the plant's state on the states the kernel stores
inside a chunk (:func:`posmoor.simulation.engine.in_chunk_blocks`): after each chunk, sample
by sample, it puts the plant's signals on the bus, runs the due updates in wiring order and
writes the recorder's rows up to the next sample. Done in Python that is five samples of
bus writes, ``update`` calls and row copies per 1 s control chunk of the thesis study.

The wiring stays the truth: every block keeps its declared inputs and outputs, its state
(``STATE``) and its own ``update``. :class:`InChunkSamples` is an execution plan the engine
picks when every in-chunk block is one of :class:`~posmoor.sensors.gyro.Gyro`,
:class:`~posmoor.sensors.position.PositionReference` and
:class:`~posmoor.navigation.observers.PassiveObserver` (at most one of each, no latency, no
injected position fault, the observer's outputs side by side on the bus). Its
:func:`replay` runs the blocks' own compiled kernels (``noisy_sample``, ``npo_step``) on the
same arrays (the bus's, the blocks' states, their random draws as fetched) and writes the same
recorder rows, so the numbers are the same to the bit (``tests/simulation/test_samples.py``).
What is not compiled is left to the engine's sample-by-sample path, one sample at a time: a
sample at which a sensor's draw buffer must be refilled, a sensor's fault window is in effect
(or has just ended: its end is logged), the observer has not taken its first fix yet, or a
line's catenary solve did not converge (an event). :func:`replay` stops before such a sample;
after the engine has run it, the plan is rebuilt from the blocks' (possibly rebound) arrays.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit
from numba.core import types
from numba.experimental import structref

from posmoor.navigation.model import npo_step
from posmoor.navigation.observers import PassiveObserver
from posmoor.sensors.base import noisy_sample
from posmoor.sensors.gyro import Gyro
from posmoor.sensors.position import PositionReference
from posmoor.simulation.kernel import C_NFAIL, C_STEP, C_X, S_COLS

#: block codes in :data:`FIELDS` ``order``
GYRO, POSITION, OBSERVER = 0, 1, 2

#: field order of :class:`SampleData`: the plant's signals on the bus (``b_*``), the recorder
#: (``table``, ``region``), the wiring order of the fused blocks and their draw positions
#: (``pos``: gyro noise, gyro drift, position noise, position drift), then the gyro's
#: (``g_*``), the position reference's (``p_*``) and the observer's (``o_*``) arrays; dummies
#: for an absent block
FIELDS = (
    "b_t", "b_eta", "b_nu", "b_tens", "table", "region", "order", "pos",
    "g_m", "g_x", "g_noise", "g_drift", "g_std", "g_a", "g_gain", "g_value", "g_mask", "g_y",
    "g_last", "g_faults",
    "p_m", "p_x", "p_noise", "p_drift", "p_std", "p_a", "p_gain", "p_value", "p_mask", "p_y",
    "p_last", "p_faults",
    "o_m", "o_started", "o_x", "o_y", "o_tau", "o_h", "o_Aw", "o_K1", "o_mats", "o_vecs",
    "o_work", "o_out",
)  # fmt: skip


@structref.register
class SampleDataType(types.StructRef):
    """The numba type of :class:`SampleData`."""

    def preprocess_fields(self, fields):
        return tuple((name, types.unliteral(typ)) for name, typ in fields)


class SampleData(structref.StructRefProxy):
    """The arrays one :func:`replay` reads and writes (shared with the blocks, the bus and the
    recorder, never copied), in the order of :data:`FIELDS`."""


structref.define_proxy(SampleData, SampleDataType, list(FIELDS))


@njit(cache=True)
def _compiled_at(d, j, t, g_stop, p_stop):
    """Whether :func:`_blocks_at` may run the blocks due at step ``j`` (time ``t``): every
    due sensor has its draws fetched and no fault window at or past its stop, the observer
    has its first fix."""
    pos = d.pos
    for b in d.order:
        if b == GYRO and j % d.g_m == 0:
            if pos[0] >= d.g_noise.shape[0] or pos[1] >= d.g_drift.shape[0] or t >= g_stop:
                return False
        elif b == POSITION and j % d.p_m == 0:
            if pos[2] >= d.p_noise.shape[0] or pos[3] >= d.p_drift.shape[0] or t >= p_stop:
                return False
        elif b == OBSERVER and j % d.o_m == 0:
            if not d.o_started:
                return False
    return True


@njit(cache=True)
def _blocks_at(d, j):
    """The updates due at step ``j``, in wiring order, on the bus as it is: the blocks' own
    compiled kernels on their arrays (``Gyro.update``, ``PositionReference.update``,
    ``PassiveObserver.update`` outside fault windows, after the first fix)."""
    pos = d.pos
    for b in d.order:
        if b == GYRO and j % d.g_m == 0:  # Gyro.update
            y = d.g_y
            y[0] = np.nan
            y[1] = np.nan
            y[2] = np.nan
            noisy_sample(
                d.g_x, 3, d.g_noise[pos[0]], d.g_std, d.g_a, d.g_gain, d.g_drift[pos[1]],
                d.g_value, d.g_mask, y,
            )  # fmt: skip
            pos[0] += 1
            pos[1] += 1
            if d.g_faults:  # FaultState.apply outside a fault: the output remembered
                d.g_last[:] = y
        elif b == POSITION and j % d.p_m == 0:  # PositionReference.update
            y = d.p_y
            noisy_sample(
                d.p_x, 0, d.p_noise[pos[2]], d.p_std, d.p_a, d.p_gain, d.p_drift[pos[3]],
                d.p_value, d.p_mask, y,
            )  # fmt: skip
            pos[2] += 1
            pos[3] += 1
            if d.p_faults:
                d.p_last[:] = y
        elif b == OBSERVER and j % d.o_m == 0:  # PassiveObserver.update (started)
            npo_step(
                d.o_x, d.o_y, d.o_tau, d.o_h, d.o_Aw, d.o_K1, d.o_mats, d.o_vecs, d.o_work,
                d.o_out,
            )  # fmt: skip


@njit(cache=True)
def at_step(d, j, dt, g_stop, p_stop):
    """The blocks due at a chunk's end, step ``j``, with the plant's signals on the bus
    already (the engine's): True, or False when they are left to their own updates
    (:func:`replay`'s reasons). ``dt`` [s]; ``g_stop``, ``p_stop`` as for :func:`replay`."""
    if not _compiled_at(d, j, j * dt, g_stop, p_stop):
        return False
    _blocks_at(d, j)
    return True


@njit(cache=True)
def replay(d, samples, i, rows, end, dt, stride, lines, g_stop, p_stop):
    """The in-chunk samples ``i .. rows - 1`` of a chunk, as the engine's sample-by-sample
    path runs them (module docstring), up to the first one it must leave to that path.

    Parameters
    ----------
    d : SampleData
    samples : (rows_max, cols) ndarray
        The kernel's in-chunk samples (:func:`posmoor.simulation.kernel.chunk_samples`).
    i, rows : int
        First sample to run and the chunk's sample count. [-]
    end : int
        The step the chunk ended at (the last sample's recorder rows reach up to it). [-]
    dt : float
        Plant step. [s]
    stride : int
        Plant steps per recorder row. [-]
    lines : bool
        The samples hold the true line tensions (quasi-static lines read by a block).
    g_stop, p_stop : float
        The gyro's and the position reference's next fault-window start (``-inf``: one is in
        effect or just ended, ``inf``: none to come): their samples from then on are left to
        the engine. [s]

    Returns
    -------
    int
        The first sample not run (``rows``: all of them).
    """
    n_lines = d.b_tens.shape[0]
    while i < rows:
        j = int(samples[i, C_STEP])
        if lines and samples[i, C_NFAIL] > 0.0:
            return i  # a catenary did not converge: the engine logs it
        if not _compiled_at(d, j, j * dt, g_stop, p_stop):
            return i
        # the plant's signals at this sample (Simulation.run: sample_one)
        d.b_t[0] = j * dt
        for m in range(6):
            d.b_eta[m] = samples[i, C_X + m]
            d.b_nu[m] = samples[i, C_X + 6 + m]
        if lines:
            for m in range(n_lines):
                d.b_tens[m] = samples[i, S_COLS + n_lines + m]
        _blocks_at(d, j)
        # the recorder's rows up to the next sample (zero-order hold)
        nxt = int(samples[i + 1, C_STEP]) if i + 1 < rows else end
        for r in range(-(-j // stride), -(-nxt // stride)):
            d.table[r, :] = d.region
        i += 1
    return rows


def _writeable(a: np.ndarray) -> np.ndarray:
    """The array itself, or a copy of a read-only one (an optional input nobody produces:
    a constant), so that one compiled type of the struct serves every diagram."""
    return a if a.flags.writeable else a.copy()


def _noisy_sensor_part(b, m, source: np.ndarray, out: np.ndarray) -> tuple:
    """The fused call's view of a noisy sensor (the gyro or a position reference: both
    ``posmoor.sensors.base.noisy_sample`` on white draws and a Gauss-Markov bias): its step
    count, the true signal it reads, its draw buffers, noise and bias state, mask, the bus
    array it writes, a scratch row and whether it has faults scheduled."""
    gm = b._bias
    return (
        m,
        source,
        b._noise.buf,
        gm.draws.buf,
        b._noise_std,
        gm.a,
        gm._gain,
        gm.value,
        b._mask,
        out,
        np.empty(6),
        int(bool(b._faults.faults)),
    )


def _fusable(b) -> bool:
    if type(b) is Gyro:
        return not b._delay.n
    if type(b) is PositionReference:
        return not b._delay.n and not b._injected
    if type(b) is PassiveObserver:
        return not b.gyro_aided and b._dst == ()
    return False


def _next_start(faults, t: float) -> float:
    """The start of the first fault window not over at ``t`` (``inf``: none). [s]"""
    return min((f.start for f in faults if f.end > t), default=math.inf)


class InChunkSamples:
    """The engine's in-chunk samples of a fused group of blocks (see the module docstring).

    Built after the blocks' ``reset`` (and a resume's restore), from the arrays they bound
    there, and again after every sample the engine runs itself. Not a block of the diagram:
    it declares nothing, and the blocks' states stay theirs (the draw positions and the
    fault state's last output are written back after every call).

    Parameters
    ----------
    blocks : list
        The in-chunk blocks, in wiring order (:meth:`plan` checks them).
    steps : list of int
        Their sample steps. [-]
    bus : Bus
    recorder : Recorder
    dt : float
        Plant step. [s]
    lines : bool
        The plant produces ``line_tension`` (quasi-static lines a block reads): the kernel's
        samples hold it.
    """

    def __init__(self, blocks: list, steps: list[int], bus, recorder, dt: float, lines: bool):
        self.blocks = list(blocks)
        self.name = "+".join(b.name for b in self.blocks)
        self._steps = [int(m) for m in steps]
        self._bus = bus
        self._rec = recorder
        # the samples hold the quasi-static lines' true tensions (the plant's line_tension;
        # dynamic lines' is their block's, and not in the samples)
        self._lines = bool(lines)
        self._gyro = next((b for b in self.blocks if type(b) is Gyro), None)
        self._position = next((b for b in self.blocks if type(b) is PositionReference), None)
        self._faulted = any(
            b is not None and b._faults.faults for b in (self._gyro, self._position)
        )
        self._dt = float(dt)
        #: as a scheduler unit (:meth:`update`): its sample step, the shortest of the blocks'
        self.sample_time = min(b.sample_time for b in self.blocks)
        self._updates = tuple((b.update, m) for b, m in zip(self.blocks, self._steps, strict=True))
        self.rebuild()

    @staticmethod
    def plan(blocks: list) -> bool:
        """Whether :func:`replay` runs every one of ``blocks`` (the in-chunk ones)."""
        kinds = [type(b) for b in blocks]
        return bool(blocks) and all(_fusable(b) for b in blocks) and len(set(kinds)) == len(kinds)

    def rebuild(self) -> None:
        """Take the blocks' current arrays (after the engine ran a sample itself)."""
        bus = self._bus
        z6 = np.zeros(6)
        b_part = (
            bus["t"].reshape(1),
            bus["eta"],
            bus["nu"],
            bus["line_tension"] if self._lines else np.zeros(0),
            self._rec.table,
            self._rec.region,
        )
        order = []
        g_part = p_part = o_part = None
        for b, m in zip(self.blocks, self._steps, strict=True):
            if type(b) is Gyro:
                order.append(GYRO)
                g_part = _noisy_sensor_part(b, m, b._nu, bus["y_gyro"])
            elif type(b) is PositionReference:
                order.append(POSITION)
                p_part = _noisy_sensor_part(b, m, b._eta, bus[b.output])
            else:
                order.append(OBSERVER)
                o_part = (
                    m,
                    int(bool(b.started)),
                    b.x,
                    b._y,
                    _writeable(b._tau),
                    float(b.sample_time),
                    b._Aw,
                    b._K1,
                    b._mats,
                    b._vecs,
                    b._work,
                    b._out,
                )
        if g_part is None:
            g_part = (
                1,
                z6,
                np.zeros((0, 3)),
                np.zeros((0, 3)),
                np.zeros(3),
                0.0,
                np.zeros(3),
                np.zeros(3),
                np.zeros(3),
                z6.copy(),
                z6.copy(),
                0,
            )
        if p_part is None:
            p_part = (
                1,
                z6,
                np.zeros((0, 6)),
                np.zeros((0, 6)),
                z6.copy(),
                0.0,
                z6.copy(),
                z6.copy(),
                z6.copy(),
                z6.copy(),
                z6.copy(),
                0,
            )
        if o_part is None:
            o_part = (
                1,
                0,
                np.zeros(30),
                z6.copy(),
                z6.copy(),
                1.0,
                np.zeros((12, 12)),
                np.zeros((12, 6)),
                np.zeros((4, 6, 6)),
                np.zeros((4, 6)),
                np.zeros((6, 30)),
                np.zeros(30),
            )
        # the draw objects in the order of ``pos`` (gyro noise, drift, position noise, drift)
        g, p = self._gyro, self._position
        self._draws = ((g._noise, g._bias.draws) if g is not None else (None, None)) + (
            (p._noise, p._bias.draws) if p is not None else (None, None)
        )
        self._pos = np.zeros(4, dtype=np.int64)
        self._live = [(i, dr) for i, dr in enumerate(self._draws) if dr is not None]
        #: what the blocks' own updates (at chunk ends, and the samples left to the engine)
        #: may rebind: the draw buffers on a refill, the observer's first fix
        self._bound = [dr.buf for _, dr in self._live]
        obs = next((b for b in self.blocks if type(b) is PassiveObserver), None)
        self._obs = obs
        self._started = obs is not None and bool(obs.started)
        self._data = SampleData(
            *b_part, np.array(order, dtype=np.int64), self._pos, *g_part, *p_part, *o_part
        )
        self._g_last, self._p_last = g_part[10], p_part[10]

    def _sync(self) -> None:
        # the blocks' own updates may have run since the last call (at chunk ends, the
        # samples left to the engine): take their draw positions, and their arrays again
        # when they rebound one (a draw refill, the observer's first fix)
        obs = self._obs
        if any(dr.buf is not buf for (_, dr), buf in zip(self._live, self._bound, strict=True)) or (
            obs is not None and bool(obs.started) != self._started
        ):
            self.rebuild()
        pos = self._pos
        for k, dr in self._live:
            pos[k] = dr.pos

    def _stops(self, t: float) -> tuple[float, float]:
        # the sensors' fault stops from time t (see replay), and their last outputs as the
        # blocks left them (a sensor need not be due in this call)
        g, p = self._gyro, self._position
        g_stop = p_stop = math.inf
        if g is not None and g._faults.faults:
            g_stop = -math.inf if g._faults.kind is not None else _next_start(g._faults.faults, t)
            self._g_last[:] = g._faults.last
        if p is not None and p._faults.faults:
            p_stop = -math.inf if p._faults.kind is not None else _next_start(p._faults.faults, t)
            self._p_last[:] = p._faults.last
        return g_stop, p_stop

    def _write_back(self) -> None:
        # the draw positions and the fault states' last outputs, into the blocks
        pos = self._pos.tolist()
        for dr, n in zip(self._draws, pos, strict=True):
            if dr is not None:
                dr.pos = n
        g, p = self._gyro, self._position
        if g is not None and g._faults.faults:
            g._faults.last = self._g_last.copy()
        if p is not None and p._faults.faults:
            p._faults.last = self._p_last.copy()

    def replay(self, samples: np.ndarray, i: int, rows: int, end: int, dt: float) -> int:
        """Run the chunk's samples from ``i`` (see :func:`replay`); returns the first sample
        left to the engine (``rows``: none). The blocks' draw positions and fault states are
        up to date on return."""
        self._sync()
        g_stop = p_stop = math.inf
        if i < rows and self._faulted:
            g_stop, p_stop = self._stops(float(samples[i, C_STEP]) * dt)
        done = replay(
            self._data, samples, i, rows, end, dt, self._rec.stride, self._lines, g_stop, p_stop
        )
        if done > i:
            self._write_back()
        return done

    def update(self, t: float, bus) -> None:
        """The group's updates due at a chunk's end ``t`` (the scheduler's unit in place of
        the blocks): one compiled call, or the blocks' own updates where :func:`replay` would
        leave the sample to them."""
        self._sync()
        g_stop, p_stop = self._stops(t) if self._faulted else (math.inf, math.inf)
        j = int(round(t / self._dt))
        if at_step(self._data, j, self._dt, g_stop, p_stop):
            self._write_back()
            return
        for u, m in self._updates:
            if j % m == 0:
                u(t, bus)
