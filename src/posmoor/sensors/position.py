"""Position reference sensor: laboratory camera (6 DOF) or DGNSS + MRU (3 / 6 DOF).

Model: ``y[k] = eta(t_k - L h) + b_s + v`` with white noise ``v``, first-order Gauss-Markov
drift ``b_s`` and a latency of ``L`` samples; dropouts give NaN (no fix), freezes repeat the
last delivered value.
"""

from __future__ import annotations

import numpy as np

from posmoor.seeding import rng_for
from posmoor.sensors.base import DelayLine, FaultState, GaussMarkov
from posmoor.sensors.config import PositionSensorConfig
from posmoor.signals import U_POS6, Bus, Port, Signal

# DOFs a 3-DOF reference (DGNSS + gyrocompass) delivers: x, y, psi.
HORIZONTAL = (0, 1, 5)


class PositionReference:
    """Discrete block writing ``bus["y_position"]`` (6,) [m, rad], NaN where there is no fix.

    Parameters
    ----------
    cfg : PositionSensorConfig
    sample_time : float
        Resolved sample interval [s] (see :func:`posmoor.sensors.config.resolve_sample_time`).
    seed : int
        Scenario seed; the noise and the drift draw from their own streams
        (``sensors.position.noise``, ``sensors.position.bias``).
    """

    name = "position_reference"
    STATE = ("_noise_rng", "_bias", "_delay", "_faults")  # mutable state, for checkpoints

    def __init__(self, cfg: PositionSensorConfig, sample_time: float, seed: int):
        self.cfg = cfg
        self.sample_time = float(sample_time)
        self.seed = int(seed)
        self.inputs = {"eta": Port((6,), U_POS6)}
        self.outputs = {
            "y_position": Signal(
                (6,), ("dof",), U_POS6, "position reference measurement (NaN: no fix)"
            ),
        }
        mask = np.ones(6, dtype=bool)
        if cfg.dofs == "3dof":
            mask[:] = False
            mask[list(HORIZONTAL)] = True
        self.mask = mask

    def reset(self, t0: float, bus: Bus) -> None:
        c = self.cfg
        self._noise_rng = rng_for(self.seed, "sensors.position.noise")
        self._bias = GaussMarkov(
            np.asarray(c.bias_std),
            c.bias_time_constant,
            self.sample_time,
            rng_for(self.seed, "sensors.position.bias"),
        )
        self._delay = DelayLine(c.latency_samples)
        self._faults = FaultState(self.cfg.faults, 6)
        self._noise_std = np.asarray(c.noise_std)
        bus["y_position"] = np.full(6, np.nan)

    def update(self, t: float, bus: Bus) -> None:
        # Noise and drift are drawn every sample, faults or not, so that a fault window does
        # not shift the random streams of the rest of the run.
        v = self._noise_std * self._noise_rng.standard_normal(6)
        b = self._bias.step()
        y = self._delay.push(bus["eta"] + b + v)
        y[~self.mask] = np.nan
        y = self._faults.apply(t, y, bus, self.name)
        bus["y_position"] = y
