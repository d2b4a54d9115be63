"""Building blocks shared by the sensors: Gauss-Markov drift, delay line, fault windows."""

from __future__ import annotations

from collections import deque

import numpy as np
from numpy.typing import NDArray

Array = NDArray[np.float64]


class GaussMarkov:
    """First-order Gauss-Markov process ``b_dot = -b / T + w``, sampled exactly.

    The discrete form ``b[k+1] = a b[k] + sigma sqrt(1 - a^2) n[k]`` with ``a = exp(-h / T)``
    keeps the stationary std ``sigma`` for every sample interval ``h`` (exact discretisation).
    The process starts in its stationary distribution, so there is no warm-up transient.

    Parameters
    ----------
    sigma : (n,) array
        Stationary standard deviation. [unit of the signal]
    T : float
        Correlation time. [s]
    h : float
        Sample interval. [s]
    rng : numpy.random.Generator
    """

    STATE = ("value", "rng")  # mutable state, for checkpoints

    def __init__(self, sigma: Array, T: float, h: float, rng: np.random.Generator):
        self.sigma = np.asarray(sigma, dtype=float)
        self.a = float(np.exp(-h / T))
        self.rng = rng
        self.value = self.sigma * rng.standard_normal(self.sigma.size)
        self._gain = self.sigma * np.sqrt(1 - self.a**2)  # formed once, not per sample

    def step(self) -> Array:
        """Advance one sample and return the new value."""
        self.value = self.a * self.value + self._gain * self.rng.standard_normal(self.sigma.size)
        return self.value


class DelayLine:
    """A pure delay of ``n`` samples (sensor latency); repeats the first value until full."""

    STATE = ("buf",)  # mutable state, for checkpoints

    def __init__(self, n: int):
        self.n = int(n)
        self.buf: deque = deque(maxlen=self.n + 1)

    def push(self, value: Array) -> Array:
        """Insert this sample and return the one ``n`` samples old."""
        self.buf.append(np.array(value, dtype=float))
        return self.buf[0].copy()


def fault_at(t: float, faults) -> str | None:
    """The kind of the fault window covering ``t`` (``start <= t < end``), or None."""
    for f in faults:
        if f.start <= t < f.end:
            return f.kind
    return None


class FaultState:
    """Applies a sensor's fault windows: NaN in a dropout, the last good output when frozen.

    Parameters
    ----------
    faults : list of FaultWindow
    size : int
        Length of the sensor's output vector.
    """

    STATE = ("last", "kind")  # mutable state, for checkpoints

    def __init__(self, faults, size: int):
        self.faults = faults
        for f in faults:
            if f.kind in ("drift", "jump") and size != 6:
                raise ValueError(
                    f"fault kind = {f.kind!r} is only allowed on a DOF-vector sensor "
                    f"(position reference, gyro), not on one with {size} outputs"
                )
        self.last = np.full(size, np.nan)
        self.kind: str | None = None  # the fault in effect at the last sample

    def apply(self, t: float, y: Array, bus=None, sensor: str = "") -> Array:
        """The output at ``t``: ``y`` itself (remembered), NaN, or the frozen last output.

        With ``bus``, the start and the end of every fault window are logged as events
        (``bus.events``), like line breaks and thruster failures (issue 12).
        """
        if not self.faults:  # nothing to freeze or drop: no need to remember
            return y
        kind = fault_at(t, self.faults)
        if kind != self.kind and bus is not None:
            if self.kind is not None:
                bus.events.append((t, f"sensor {sensor}: {self.kind} ends"))
            if kind is not None:
                bus.events.append((t, f"sensor {sensor}: {kind} begins"))
        self.kind = kind
        if kind == "dropout":
            return np.full(y.shape, np.nan)
        if kind == "freeze":
            return self.last.copy()
        if kind in ("drift", "jump"):
            f = next(f for f in self.faults if f.start <= t < f.end)
            err = np.asarray(f.offset) if kind == "jump" else np.asarray(f.rate) * (t - f.start)
            y = y + err
        self.last = y.copy()
        return y
