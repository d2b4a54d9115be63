"""Rate gyros for the body angular velocities p, q, r (noise, Gauss-Markov bias, latency)."""

from __future__ import annotations

import numpy as np

from posmoor.seeding import rng_for
from posmoor.sensors.base import DelayLine, FaultState, GaussMarkov, NormalDraws, noisy_sample
from posmoor.sensors.config import GyroConfig
from posmoor.signals import U_VEL6, Bus, Port, Signal


class Gyro:
    """Discrete block writing ``bus["y_gyro"]`` (6,) [rad/s].

    The record is a DOF vector so that it lines up with ``nu``: entries 3-5 are the measured
    p, q, r; entries 0-2 (u, v, w, not measured by a gyro) are always NaN. NaN everywhere
    during a dropout.
    """

    name = "gyro"
    #: depends only on its inputs and state: the engine may run it on the kernel's in-chunk
    #: samples (posmoor.simulation.engine.in_chunk_blocks), not cutting the chunk every dt
    IN_CHUNK = True
    STATE = ("_noise", "_bias", "_delay", "_faults")  # mutable state, for checkpoints

    def __init__(self, cfg: GyroConfig, sample_time: float, seed: int):
        self.cfg = cfg
        self.sample_time = float(sample_time)
        self.seed = int(seed)
        self.inputs = {"nu": Port((6,), U_VEL6)}
        self.outputs = {
            "y_gyro": Signal(
                (6,),
                ("dof",),
                "rad/s (p, q, r; u, v, w are NaN)",
                "rate gyro measurement of p, q, r",
            ),
        }

    def reset(self, t0: float, bus: Bus) -> None:
        c = self.cfg
        self._noise = NormalDraws(rng_for(self.seed, "sensors.gyro.noise"), 3)
        self._bias = GaussMarkov(
            np.asarray(c.bias_std),
            c.bias_time_constant,
            self.sample_time,
            rng_for(self.seed, "sensors.gyro.bias"),
        )
        self._delay = DelayLine(c.latency_samples)
        self._faults = FaultState(self.cfg.faults, 6)
        self._noise_std = np.asarray(c.noise_std, dtype=float)
        self._mask = np.ones(3)
        self._nan6 = np.full(6, np.nan)  # the output's template (u, v, w are never measured)
        self._nu = bus["nu"]  # the bus's arrays never move during a run
        bus["y_gyro"] = np.full(6, np.nan)

    def update(self, t: float, bus: Bus) -> None:
        # y[3:] = nu[3:] + bias.step() + noise_std * n, in one compiled call on the same draws
        y = self._nan6.copy()
        gm = self._bias
        noisy_sample(
            self._nu, 3, self._noise.take(), self._noise_std, gm.a, gm._gain, gm.draws.take(),
            gm.value, self._mask, y,
        )  # fmt: skip
        if self._delay.n:
            y[3:] = self._delay.push(y[3:])
        y = self._faults.apply(t, y, bus, self.name)
        bus["y_gyro"] = y


class RateGyroUnits:
    """Redundant rate-gyro units (``sensors.gyro.count`` > 1; DP class 2/3 practice: three
    MRUs), a discrete block writing ``bus["y_gyro_units"]`` (n, 6) [rad/s].

    Every unit measures ``y_k = omega + b_k + v_k`` with the noise model of ``sensors.gyro``
    (white noise, first-order Gauss-Markov bias, latency) and its own fault windows
    (:class:`~posmoor.sensors.config.RateGyroFault`, ``unit`` k). Unit 1 draws from the
    single gyro's streams (``sensors.gyro.noise`` / ``.bias``), unit k > 1 from
    ``sensors.gyro_<k>.noise`` / ``.bias``: unit 1 alone is, to the bit, what the same
    scenario with ``count: 1`` measures, and adding a unit or a fault never changes another
    unit's numbers. Row k holds unit k + 1 in the DOF layout of ``y_gyro`` (u, v, w NaN;
    the whole row NaN in a dropout). The voter (``detection.rate_gyro_voting``,
    :class:`posmoor.supervision.rate_gyros.RateGyroVoterBlock`) writes the ``y_gyro`` the
    consumers read.

    Parameters
    ----------
    cfg : GyroConfig
        ``count`` >= 2.
    sample_time : float
        Resolved sample interval. [s]
    seed : int
        Scenario seed.
    """

    name = "rate_gyros"
    IN_CHUNK = True  # depends only on nu and its state: posmoor.simulation.engine.in_chunk_blocks
    STATE = ("_noise", "_bias", "_delay", "_faults")  # mutable state, for checkpoints

    def __init__(self, cfg: GyroConfig, sample_time: float, seed: int):
        self.cfg = cfg
        self.n = int(cfg.count)
        self.sample_time = float(sample_time)
        self.seed = int(seed)
        self.inputs = {"nu": Port((6,), U_VEL6)}
        self.outputs = {
            "y_gyro_units": Signal(
                (self.n, 6),
                ("rate_gyro", "dof"),
                "rad/s (p, q, r; u, v, w are NaN)",
                "rate gyro measurement of p, q, r by each unit (NaN: no output)",
            ),
        }

    def reset(self, t0: float, bus: Bus) -> None:
        c = self.cfg
        self._noise, self._bias, self._delay, self._faults = [], [], [], []
        for k in range(self.n):
            stream = "sensors.gyro" if k == 0 else f"sensors.gyro_{k + 1}"
            self._noise.append(NormalDraws(rng_for(self.seed, f"{stream}.noise"), 3))
            self._bias.append(
                GaussMarkov(
                    np.asarray(c.bias_std),
                    c.bias_time_constant,
                    self.sample_time,
                    rng_for(self.seed, f"{stream}.bias"),
                )
            )
            self._delay.append(DelayLine(c.latency_samples))
            self._faults.append(FaultState([f for f in c.faults if f.unit == k + 1], 6))
        self._noise_std = np.asarray(c.noise_std, dtype=float)
        self._mask = np.ones(3)
        self._nan6 = np.full(6, np.nan)
        self._nu = bus["nu"]  # the bus's arrays never move during a run
        bus["y_gyro_units"] = np.full((self.n, 6), np.nan)

    def update(self, t: float, bus: Bus) -> None:
        out = np.empty((self.n, 6))
        for k in range(self.n):
            # the single gyro's sample (Gyro.update) per unit; drawn every sample, faults or
            # not, so a fault does not shift the streams
            y = self._nan6.copy()
            gm = self._bias[k]
            noisy_sample(
                self._nu, 3, self._noise[k].take(), self._noise_std, gm.a, gm._gain,
                gm.draws.take(), gm.value, self._mask, y,
            )  # fmt: skip
            if self._delay[k].n:
                y[3:] = self._delay[k].push(y[3:])
            out[k] = self._faults[k].apply(t, y, bus, f"rate gyro {k + 1}")
        bus["y_gyro_units"] = out


def gyro_block(cfg: GyroConfig, sample_time: float, seed: int) -> Gyro | RateGyroUnits:
    """The rate-gyro sensor block of ``sensors.gyro``: :class:`Gyro` (writes ``y_gyro``) for
    one unit, :class:`RateGyroUnits` (writes ``y_gyro_units``, voted into ``y_gyro``) for
    ``count`` > 1."""
    if cfg.count > 1:
        return RateGyroUnits(cfg, sample_time, seed)
    return Gyro(cfg, sample_time, seed)
