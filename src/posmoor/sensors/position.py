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
#: Units of the optional ``position_fault`` input (an operator's fault injection, e.g. the
#: live console): [kind, north drift rate, east drift rate]; kind 0 none, 1 freeze, 2 drift.
U_POSITION_FAULT = "1 (kind: 0 none, 1 freeze, 2 drift), m/s (north, east drift rate)"
FAULT_NONE, FAULT_FREEZE, FAULT_DRIFT = 0.0, 1.0, 2.0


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
    IN_CHUNK = True  # on in-chunk samples: posmoor.simulation.engine.in_chunk_blocks
    STATE = ("_noise_rng", "_bias", "_delay", "_faults")  # mutable state, for checkpoints

    def __init__(self, cfg: PositionSensorConfig, sample_time: float, seed: int):
        self.cfg = cfg
        self.sample_time = float(sample_time)
        self.seed = int(seed)
        self.inputs = {
            "eta": Port((6,), U_POS6),
            "position_fault": Port((3,), U_POSITION_FAULT, optional=True),
        }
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
        self._injected = "position_fault" in bus  # fixed for the run
        self._last = np.full(6, np.nan)
        self._drift = np.zeros(6)
        bus["y_position"] = np.full(6, np.nan)

    def update(self, t: float, bus: Bus) -> None:
        # Noise and drift are drawn every sample, faults or not, so that a fault window does
        # not shift the random streams of the rest of the run.
        v = self._noise_std * self._noise_rng.standard_normal(6)
        b = self._bias.step()
        y = self._delay.push(bus["eta"] + b + v)
        y[~self.mask] = np.nan
        y = self._faults.apply(t, y, bus, self.name)
        if self._injected:
            y = self._inject(bus["position_fault"], y)
        bus["y_position"] = y

    def _inject(self, f, y):
        """An injected fault: freeze (the last output repeated) or drift (a ramp in north and
        east growing at the given rates [m/s] while it lasts); none: the drift is cleared."""
        kind = f[0]
        if kind == FAULT_FREEZE:
            return self._last.copy()
        if kind == FAULT_DRIFT:
            self._drift[:2] += f[1:3] * self.sample_time
            y = y + self._drift
        else:
            self._drift[:] = 0.0
        self._last = y.copy()
        return y
