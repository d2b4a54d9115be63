"""Redundant gyrocompasses: the heading of each unit with noise, slow error, latency, faults.

Model (per unit k): ``psi_k[j] = psi(t_j - L h) + b_k + v_k`` with white noise ``v_k``, a
first-order Gauss-Markov slow error ``b_k`` (a gyrocompass's settling, speed and latitude
errors) and a latency of ``L`` samples; the fault windows of the unit (dropout, freeze,
drift, jump) are the position sensors' (:class:`posmoor.sensors.base.FaultState`) on the yaw
entry. Every unit draws from its own streams (``sensors.gyrocompass_<k>.noise`` / ``.bias``),
so adding a unit or a fault never changes another unit's numbers.
"""

from __future__ import annotations

import numpy as np

from posmoor.seeding import rng_for
from posmoor.sensors.base import DelayLine, FaultState, GaussMarkov, NormalDraws, noisy_sample
from posmoor.sensors.config import GyrocompassConfig
from posmoor.signals import U_POS6, Bus, Port, Signal

_YAW = 5  # DOF index of psi


class Gyrocompasses:
    """Discrete block writing ``bus["y_gyrocompass"]`` (n,) [rad], NaN where a unit has no
    output (dropout).

    Parameters
    ----------
    cfg : GyrocompassConfig
    sample_time : float
        Resolved sample interval [s].
    seed : int
        Scenario seed.
    """

    name = "gyrocompasses"
    IN_CHUNK = True  # depends only on eta and its state: posmoor.simulation.engine.in_chunk_blocks
    STATE = ("_noise", "_bias", "_delay", "_faults")  # mutable state, for checkpoints

    def __init__(self, cfg: GyrocompassConfig, sample_time: float, seed: int):
        self.cfg = cfg
        self.n = int(cfg.count)
        self.sample_time = float(sample_time)
        self.seed = int(seed)
        self.inputs = {"eta": Port((6,), U_POS6)}
        self.outputs = {
            "y_gyrocompass": Signal(
                (self.n,), ("gyrocompass",), "rad", "heading of each gyrocompass (NaN: none)"
            ),
        }

    def reset(self, t0: float, bus: Bus) -> None:
        c = self.cfg
        noise, bias = c.per_unit("noise_std"), c.per_unit("bias_std")
        self._noise, self._bias, self._delay, self._faults = [], [], [], []
        self._noise_std = []
        for k in range(self.n):
            stream = f"sensors.gyrocompass_{k + 1}"
            self._noise.append(NormalDraws(rng_for(self.seed, f"{stream}.noise"), 1))
            self._bias.append(
                GaussMarkov(
                    np.array([bias[k]]),
                    c.bias_time_constant,
                    self.sample_time,
                    rng_for(self.seed, f"{stream}.bias"),
                )
            )
            self._delay.append(DelayLine(c.latency_samples))
            self._faults.append(FaultState([f for f in c.faults if f.unit == k + 1], 6))
            self._noise_std.append(np.array([noise[k]]))
        self._one = np.ones(1)
        self._eta = bus["eta"]  # the bus's arrays never move during a run
        bus["y_gyrocompass"] = np.full(self.n, np.nan)

    def update(self, t: float, bus: Bus) -> None:
        out = np.empty(self.n)
        for k in range(self.n):
            # y[5] = psi + b.step() + s n (the position sensor's compiled sample, yaw only);
            # drawn every sample, faults or not, so a fault does not shift the streams
            y = np.full(6, np.nan)
            gm = self._bias[k]
            noisy_sample(
                self._eta, _YAW, self._noise[k].take(), self._noise_std[k], gm.a, gm._gain,
                gm.draws.take(), gm.value, self._one, y,
            )  # fmt: skip
            if self._delay[k].n:
                y[_YAW] = self._delay[k].push(y[_YAW : _YAW + 1])[0]
            y = self._faults[k].apply(t, y, bus, f"gyrocompass {k + 1}")
            out[k] = y[_YAW]
        bus["y_gyrocompass"] = out
