"""Position reference sensor: laboratory camera (6 DOF) or DGNSS + MRU (3 / 6 DOF).

Model: ``y[k] = eta(t_k - L h) + b_s + v`` with white noise ``v``, first-order Gauss-Markov
drift ``b_s`` and a latency of ``L`` samples; dropouts give NaN (no fix), freezes repeat the
last delivered value.
"""

from __future__ import annotations

import numpy as np

from posmoor.seeding import rng_for
from posmoor.sensors.base import DelayLine, FaultState, GaussMarkov, NormalDraws, noisy_sample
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
    output : str
        Name of the output signal: ``y_position`` (read by the observer), or another name
        when a reference voter (posmoor.supervision.fdi) writes ``y_position`` instead.
    stream : str
        Prefix of the random streams and of the block name (``sensors.position_2`` for a
        second receiver: its own noise and drift).
    """

    name = "position_reference"
    IN_CHUNK = True  # on in-chunk samples: posmoor.simulation.engine.in_chunk_blocks
    STATE = ("_noise", "_bias", "_delay", "_faults", "_last", "_drift")  # for checkpoints

    def __init__(
        self,
        cfg: PositionSensorConfig,
        sample_time: float,
        seed: int,
        output: str = "y_position",
        stream: str = "sensors.position",
    ):
        self.cfg = cfg
        self.output = output
        self.stream = stream
        if stream != "sensors.position":
            self.name = "reference_" + stream.split(".")[-1]
        self.sample_time = float(sample_time)
        self.seed = int(seed)
        self.inputs = {
            "eta": Port((6,), U_POS6),
            "position_fault": Port((3,), U_POSITION_FAULT, optional=True),
        }
        self.outputs = {
            output: Signal((6,), ("dof",), U_POS6, "position reference measurement (NaN: no fix)"),
        }
        mask = np.ones(6, dtype=bool)
        if cfg.dofs == "3dof":
            mask[:] = False
            mask[list(HORIZONTAL)] = True
        self.mask = mask

    def reset(self, t0: float, bus: Bus) -> None:
        c = self.cfg
        self._noise = NormalDraws(rng_for(self.seed, f"{self.stream}.noise"), 6)
        self._bias = GaussMarkov(
            np.asarray(c.bias_std),
            c.bias_time_constant,
            self.sample_time,
            rng_for(self.seed, f"{self.stream}.bias"),
        )
        self._delay = DelayLine(c.latency_samples)
        self._faults = FaultState(self.cfg.faults, 6)
        self._noise_std = np.asarray(c.noise_std, dtype=float)
        self._mask = self.mask.astype(float)
        self._eta = bus["eta"]  # the bus's arrays never move during a run
        self._injected = "position_fault" in bus  # fixed for the run
        self._last = np.full(6, np.nan)
        self._drift = np.zeros(6)
        bus[self.output] = np.full(6, np.nan)

    def update(self, t: float, bus: Bus) -> None:
        # Noise and drift are drawn every sample, faults or not, so that a fault window does
        # not shift the random streams of the rest of the run.
        # y = eta + bias.step() + noise_std * n, NaN where not measured: one compiled call
        y = np.empty(6)
        gm = self._bias
        noisy_sample(
            self._eta, 0, self._noise.take(), self._noise_std, gm.a, gm._gain, gm.draws.take(),
            gm.value, self._mask, y,
        )  # fmt: skip
        if self._delay.n:
            y = self._delay.push(y)
        y = self._faults.apply(t, y, bus, self.name)
        if self._injected:
            y = self._inject(bus["position_fault"], y)
        bus[self.output] = y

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
