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
