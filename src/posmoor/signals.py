"""Declared signals, the block protocol, the preallocated bus and the one wiring step.

This is a leaf module (NumPy and the standard library only): every block package imports it,
and it imports nothing of posmoor's, so it cannot take part in an import cycle.

A block declares what it reads (``inputs``: name -> :class:`Port`) and what it writes
(``outputs``: name -> :class:`Signal`). :func:`wire` checks the whole diagram before t = 0,
in the spirit of python-control's ``interconnect``: every input has exactly one producer
(a block or the plant), units and shapes agree, and no algebraic loop is left unless a
declared one-sample delay (``Port(delayed=True)``) breaks it. It returns the execution order
and a :class:`Bus` of preallocated arrays, one per signal, written in place by the blocks.
"""

from __future__ import annotations

import difflib
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from typing import Protocol

import numpy as np

#: Units strings shared by producers and consumers (conventions.md: SI, body axes about CO).
U_LOAD6 = "N (surge, sway, heave), N m (roll, pitch, yaw)"
U_POS6 = "m (surge, sway, heave), rad (roll, pitch, yaw)"
U_VEL6 = "m/s (u, v, w), rad/s (p, q, r)"
U_POS3 = "m (x, y), rad (psi)"
U_VEL3 = "m/s, rad/s"
U_ACC3 = "m/s^2, rad/s^2"

#: Name of the pseudo-block that stands for the continuous plant in wiring messages.
PLANT = "plant"


@dataclass(frozen=True)
class Signal:
    """An output a block (or the plant) writes on the bus.

    Attributes
    ----------
    shape : tuple of int
        Shape of one sample (``(6,)`` for a DOF vector, ``()`` for a scalar).
    dims : tuple of str
        Dataset dimensions of one sample: ``("dof",)``, ``("thruster",)``, ``("line",)``.
    units, long_name : str
        NetCDF attributes (conventions.md); a consumer's :class:`Port` must use the same units.
    record : bool
        Recorded in the results as a zero-order-hold time series (False: internal signal).
    sample_time : float or None
        Sample time of the producer [s]; filled in by :func:`wire` (None for the plant, which
        refreshes its signals before every block update).
    """

    shape: tuple
    dims: tuple
    units: str
    long_name: str
    record: bool = True
    sample_time: float | None = None


@dataclass(frozen=True)
class Port:
    """An input a block reads from the bus.

    Attributes
    ----------
    shape : tuple of int
        Expected shape of one sample (must equal the producer's).
    units : str
        Expected units (must equal the producer's string).
    delayed : bool
        The value is used one sample late (the producer runs after this block in a sample,
        e.g. the allocation residual fed back to the controller): breaks an algebraic loop.
    optional : bool
        Without a producer the input reads ``default`` for the whole run (decided once by
        :func:`wire` and shown in its table, never a per-step fallback). Only for inputs whose
        absence is physically meaningful (no thrusters: zero thrust; no wind sensor: NaN).
    default : float
        Fill value of an optional input without a producer.
    """

    shape: tuple
    units: str
    delayed: bool = False
    optional: bool = False
    default: float = np.nan


class Block(Protocol):
    """A discrete-time block of the control system (sensor, observer, controller, ...).

    The engine calls :meth:`reset` once before t = 0 and :meth:`update` at
    ``t = k * sample_time``, in the order :func:`wire` returns. A block reads its declared
    ``inputs`` as ``bus[name]`` (an array it must not keep: copy what it holds across
    samples), writes its declared ``outputs`` with ``bus[name] = value`` (copied into the
    preallocated array), and logs events with ``bus.events.append((t, text))``.
    Dependencies (vessel, mooring system, thrusters, sea state) are given when it is built.
    """

    name: str
    sample_time: float
    inputs: Mapping[str, Port]
    outputs: Mapping[str, Signal]

    def reset(self, t0: float, bus: Bus) -> None: ...

    def update(self, t: float, bus: Bus) -> None: ...


class WiringError(ValueError):
    """The block diagram is inconsistent; raised by :func:`wire` before any work starts."""


class Bus:
    """The signals of one run: one preallocated array per signal, written in place.

    ``bus[name]`` returns the array (NaN until written); ``bus[name] = value`` copies into it;
    ``name in bus`` is true when a block or the plant produces the signal (an optional input
    without a producer reads its default but is not "in" the bus). ``events`` is the run's
    event log, a list of ``(t [s], text)``.
    """

    __slots__ = ("_a", "_produced", "events", "specs", "buffer", "offsets", "n_recorded")

    def __init__(
        self,
        specs: Mapping[str, Signal],
        produced: Iterable[str] | None = None,
        defaults: Mapping[str, tuple[tuple, float]] | None = None,
    ):
        # One contiguous buffer holds every signal (each array is a view into it), the
        # recorded ones first: a recorder copies ``buffer[:n_recorded]`` in one operation.
        names = sorted(specs, key=lambda n: not specs[n].record)  # stable: recorded first
        self.specs = {n: specs[n] for n in names}
        sizes = [int(np.prod(self.specs[n].shape, dtype=int)) for n in names]
        self.buffer = np.full(sum(sizes), np.nan)
        self.offsets: dict[str, tuple[int, int]] = {}
        self._a: dict[str, np.ndarray] = {}
        off = 0
        for n, size in zip(names, sizes, strict=True):
            self.offsets[n] = (off, off + size)
            self._a[n] = self.buffer[off : off + size].reshape(self.specs[n].shape)
            off += size
        self.n_recorded = sum(
            sz for n, sz in zip(names, sizes, strict=True) if self.specs[n].record
        )
        for n, (shape, fill) in (defaults or {}).items():
            self._a[n] = np.full(shape, fill, dtype=float)
            self._a[n].flags.writeable = False  # nobody produces it: read-only
        self._produced = frozenset(self.specs if produced is None else produced)
        self.events: list[tuple[float, str]] = []

    def __getitem__(self, name: str) -> np.ndarray:
        try:
            return self._a[name]
        except KeyError:
            raise KeyError(_unknown(name, self._a)) from None

    def __setitem__(self, name: str, value) -> None:
        try:
            self._a[name][...] = value
        except KeyError:
            raise KeyError(_unknown(name, self._a)) from None

    def __contains__(self, name: object) -> bool:
        return name in self._produced

    def names(self) -> list[str]:
        """Every signal on the bus (produced and optional defaults)."""
        return list(self._a)


def _unknown(name: str, known: Iterable[str]) -> str:
    close = difflib.get_close_matches(name, list(known), n=3)
    hint = f"; did you mean {' or '.join(repr(c) for c in close)}?" if close else ""
    return f"signal {name!r} is not on the bus{hint}"


@dataclass
class Wiring:
    """The result of :func:`wire`: execution order, bus and the resolved connections.

    Attributes
    ----------
    order : list
        The blocks in execution order within a sample.
    bus : Bus
    producers : dict
        Signal name -> name of its producing block (or ``"plant"``).
    defaults : dict
        Optional inputs without a producer: signal name -> the blocks reading its default.
    signals : dict
        Every produced signal (with its producer's sample time).
    plant_inputs : dict
        What the plant reads from the bus.
    """

    order: list
    bus: Bus
    producers: dict[str, str]
    defaults: dict[str, list[str]]
    signals: dict[str, Signal]
    plant_inputs: dict[str, Port] = field(default_factory=dict)


def _inputs(block) -> Mapping[str, Port]:
    return getattr(block, "inputs", None) or {}


def _outputs(block) -> Mapping[str, Signal]:
    return getattr(block, "outputs", None) or {}


def wire(
    blocks: Iterable,
    plant_signals: Mapping[str, Signal] | None = None,
    plant_inputs: Mapping[str, Port] | None = None,
    providers: Mapping[str, str] | None = None,
) -> Wiring:
    """Check a block diagram and build its bus (every check runs before t = 0).

    Parameters
    ----------
    blocks : iterable of Block
        In their preferred order (kept where the dependencies allow).
    plant_signals : mapping, optional
        Signals the plant produces (true ``eta``, ``nu``, line tensions, ...).
    plant_inputs : mapping, optional
        Signals the plant consumes (held thrust, dynamic lines' load), as ports.
    providers : mapping, optional
        Signal name -> which configurable block would produce it (a hint for the message of
        a missing producer, e.g. ``"observer (observer.kind: passive or ekf)"``).

    Returns
    -------
    Wiring

    Raises
    ------
    WiringError
        Naming the block and the signal: a second producer; an input without producer (with
        the blocks that could provide it, or a "did you mean" for a misspelt name); units or
        shapes that disagree; an algebraic loop not broken by a declared delay.
    """
    blocks = list(blocks)
    providers = dict(providers or {})
    names = [getattr(b, "name", type(b).__name__) for b in blocks]
    if len(set(names)) != len(names):
        dup = sorted({n for n in names if names.count(n) > 1})
        raise WiringError(f"block names must be unique; repeated: {', '.join(dup)}")
    signals: dict[str, Signal] = {}
    producer: dict[str, str] = {}
    for name, sig in (plant_signals or {}).items():
        signals[name], producer[name] = sig, PLANT
    for b, bn in zip(blocks, names, strict=True):
        for name, sig in _outputs(b).items():
            if name in producer:
                raise WiringError(
                    f"signal {name!r} has two producers: block {producer[name]!r} and block "
                    f"{bn!r}; allowed: exactly one"
                )
            ts = getattr(b, "sample_time", None)
            signals[name] = Signal(sig.shape, sig.dims, sig.units, sig.long_name, sig.record, ts)
            producer[name] = bn
    consumers = [(b, bn, _inputs(b)) for b, bn in zip(blocks, names, strict=True)]
    consumers.append((None, PLANT, plant_inputs or {}))
    defaults: dict[str, list[str]] = {}
    default_fill: dict[str, tuple[tuple, float]] = {}
    problems: list[str] = []
    missing: dict[str, list[str]] = {}  # signal -> the blocks that read it
    for _, bn, ports in consumers:
        for name, port in ports.items():
            if name not in producer:
                if port.optional:
                    defaults.setdefault(name, []).append(bn)
                    default_fill.setdefault(name, (tuple(port.shape), float(port.default)))
                    continue
                missing.setdefault(name, []).append(bn)
                continue
            sig = signals[name]
            if tuple(sig.shape) != tuple(port.shape):
                problems.append(
                    f"block {bn!r} reads {name!r} with shape {tuple(port.shape)}, but "
                    f"{producer[name]!r} writes shape {tuple(sig.shape)}"
                )
            if sig.units != port.units:
                problems.append(
                    f"block {bn!r} reads {name!r} in units {port.units!r}, but "
                    f"{producer[name]!r} writes it in {sig.units!r}"
                )
    problems = [
        _missing(who, name, producer, providers) for name, who in missing.items()
    ] + problems
    if problems:
        raise WiringError("\n".join(problems))
    order = _schedule(blocks, names, producer)
    bus = Bus(signals, produced=signals, defaults=default_fill)
    return Wiring(order, bus, producer, defaults, signals, dict(plant_inputs or {}))


def _missing(blocks: list[str], name: str, producer: Mapping[str, str], providers: Mapping) -> str:
    if len(blocks) == 1:
        text = f"block {blocks[0]!r} reads {name!r}, but no block produces it"
    else:
        who = ", ".join(repr(b) for b in blocks)
        text = f"blocks {who} read {name!r}, but no block produces it"
    if name in providers:
        return text + f"; it could be provided by {providers[name]}"
    close = difflib.get_close_matches(name, list(producer) + list(providers), n=3)
    if close:
        return text + f"; did you mean {' or '.join(repr(c) for c in close)}?"
    return text + f"; signals on the bus: {', '.join(sorted(producer))}"


def _schedule(blocks: list, names: list[str], producer: Mapping[str, str]) -> list:
    """Execution order: producers before their direct consumers, delayed readers before the
    producer they read late; the given order where free. Refuses an algebraic loop."""
    index = {n: i for i, n in enumerate(names)}
    after: dict[int, set[int]] = {i: set() for i in range(len(blocks))}  # i runs before these
    for j, b in enumerate(blocks):
        for name, port in _inputs(b).items():
            p = producer.get(name)
            if p is None or p == PLANT or p == names[j]:
                continue
            i = index[p]
            if port.delayed:
                after[j].add(i)  # read last sample's value: run before the producer
            else:
                after[i].add(j)
    indeg = {i: 0 for i in after}
    for i in after:
        for j in after[i]:
            indeg[j] += 1
    ready = sorted(i for i, d in indeg.items() if d == 0)
    out: list[int] = []
    while ready:
        i = ready.pop(0)
        out.append(i)
        for j in sorted(after[i]):
            indeg[j] -= 1
            if indeg[j] == 0:
                ready.append(j)
                ready.sort()
    if len(out) < len(blocks):
        left = [names[i] for i in range(len(blocks)) if i not in out]
        raise WiringError(
            "algebraic loop between blocks " + ", ".join(repr(n) for n in left) + ": each "
            "needs another's output of the same sample; declare the input that may be used "
            "one sample late as Port(..., delayed=True)"
        )
    return [blocks[i] for i in out]


def signal_table(wiring: Wiring) -> str:
    """The wired signals as a Markdown table (name, producer, shape, units, consumers)."""
    readers: dict[str, list[str]] = {}
    consumers = [(getattr(b, "name", "?"), _inputs(b)) for b in wiring.order]
    for bn, ports in consumers + [(PLANT, wiring.plant_inputs)]:
        for name, port in ports.items():
            tag = bn + (" (delayed)" if port.delayed else "")
            readers.setdefault(name, []).append(tag)
    rows = ["| signal | producer | shape | units | read by |", "|---|---|---|---|---|"]
    for name, sig in wiring.signals.items():
        who = ", ".join(readers.get(name, [])) or "-"
        rows.append(
            f"| `{name}` | {wiring.producers[name]} | {tuple(sig.shape)} | {sig.units} | {who} |"
        )
    for name, who in wiring.defaults.items():
        rows.append(f"| `{name}` | (none: default) | | | {', '.join(who)} |")
    return "\n".join(rows)


def open_bus(blocks: Iterable, **values) -> Bus:
    """A bus for driving blocks on their own (unit tests, studies).

    Every required input that none of ``blocks`` produces is declared as an outside signal
    (shape and units of its port) that the caller writes; an optional one only when it is
    named in ``values`` (else it reads its default). ``values`` gives initial values by name.
    """
    blocks = list(blocks)
    made = {n for b in blocks for n in _outputs(b)}
    outside: dict[str, Signal] = {}
    for b in blocks:
        for name, port in _inputs(b).items():
            if name in made or name in outside or (port.optional and name not in values):
                continue
            outside[name] = Signal(tuple(port.shape), (), port.units, name)
    bus = wire(blocks, outside).bus
    for k, v in values.items():
        bus[k] = v
    return bus
