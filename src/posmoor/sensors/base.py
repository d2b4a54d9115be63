"""Building blocks shared by the sensors: Gauss-Markov drift, delay line, fault windows."""

from __future__ import annotations

from collections import deque

import numpy as np
from numba import njit
from numpy.typing import NDArray

Array = NDArray[np.float64]

#: samples of standard normal draws a :class:`NormalDraws` takes from its Generator at once
DRAW_BLOCK = 256


class NormalDraws:
    """Standard normal draws of one Generator, ``size`` per sample, fetched in blocks.

    ``numpy.random.Generator.standard_normal`` fills an array in the order single draws
    would come (no cached values between calls), so taking ``block`` samples at once and
    handing them out row by row gives the same numbers, in the same order, as one call per
    sample: the random streams of a run do not change, but a sample no longer pays NumPy's
    per-call overhead (issue 10).

    Parameters
    ----------
    rng : numpy.random.Generator
    size : int
        Draws per sample.
    block : int
        Samples fetched at once.
    """

    STATE = ("rng", "buf", "pos")  # mutable state, for checkpoints

    def __init__(self, rng: np.random.Generator, size: int, block: int = DRAW_BLOCK):
        self.rng = rng
        self.size = int(size)
        self.block = int(block)
        self.buf = np.empty((0, self.size))
        self.pos = 0

    def take(self) -> Array:
        """The next sample's ``size`` draws (a view, valid until the next block is fetched)."""
        if self.pos >= self.buf.shape[0]:
            self.buf = self.rng.standard_normal((self.block, self.size))
            self.pos = 0
        row = self.buf[self.pos]
        self.pos += 1
        return row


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
        This process's own stream: it is read ahead in blocks (:class:`NormalDraws`), so
        another user of the same Generator would see other numbers.
    """

    STATE = ("value", "draws")  # mutable state, for checkpoints

    def __init__(self, sigma: Array, T: float, h: float, rng: np.random.Generator):
        self.sigma = np.asarray(sigma, dtype=float)
        self.a = float(np.exp(-h / T))
        self.rng = rng
        self.value = self.sigma * rng.standard_normal(self.sigma.size)
        self._gain = self.sigma * np.sqrt(1 - self.a**2)  # formed once, not per sample
        self.draws = NormalDraws(rng, self.sigma.size)  # the same stream, in blocks

    def step(self) -> Array:
        """Advance one sample and return the new value."""
        self.value = self.a * self.value + self._gain * self.draws.take()
        return self.value


@njit(cache=True)
def noisy_sample(
    x: Array,
    lo: int,
    noise: Array,
    noise_std: Array,
    a: float,
    gain: Array,
    drift: Array,
    bias: Array,
    mask: Array,
    y: Array,
) -> None:
    """One sample of a DOF sensor, in place: ``y[lo + i] = (x[lo + i] + b_i) + s_i n_i``.

    ``b`` (``bias``, updated in place) is the Gauss-Markov drift advanced by one sample,
    ``b_i = a b_i + g_i w_i`` (:meth:`GaussMarkov.step`), ``s`` the white-noise std, ``n``
    and ``w`` the sample's draws; entries whose ``mask`` is 0 are NaN. The operations and
    their order are those of the NumPy form ``x + bias.step() + noise_std * n`` (no fused
    multiply-add: numba compiles without fast-math), so the result is the same to the bit.

    Parameters
    ----------
    x : (6,) ndarray
        True signal (``eta`` or ``nu``). [m, rad or m/s, rad/s]
    lo : int
        First entry measured: ``y[lo + i]`` is the measurement of ``x[lo + i]``.
    noise, drift : (n,) ndarray
        The sample's white-noise draws n and the drift's draws w. [-]
    noise_std, gain : (n,) ndarray
        s and g. [unit of x]
    a : float
        exp(-h / T). [-]
    bias : (n,) ndarray
        The drift b, advanced in place. [unit of x]
    mask : (n,) ndarray
        1 measured, 0 NaN. [-]
    y : (6,) ndarray
        Written at ``lo .. lo + n - 1``. [unit of x]
    """
    for i in range(bias.shape[0]):
        b = a * bias[i] + gain[i] * drift[i]
        bias[i] = b
        v = noise_std[i] * noise[i]
        y[lo + i] = (x[lo + i] + b) + v if mask[i] != 0.0 else np.nan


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
