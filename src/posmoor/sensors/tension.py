"""Line-tension sensors: load cells at the fairleads, reading the mooring's true tensions.

It reads the fairlead tension of every line, ``line_tension`` [N], which the plant
(quasi-static lines) or the dynamic-lines block produces; the sensor adds a relative and an
absolute white noise, a Gauss-Markov drift of the zero point, and dropout / freeze windows.
"""

from __future__ import annotations

import numpy as np

from posmoor.seeding import rng_for
from posmoor.sensors.base import FaultState, GaussMarkov
from posmoor.sensors.config import TensionSensorConfig
from posmoor.signals import Bus, Port, Signal


class TensionSensor:
    """Discrete block writing ``bus["y_tension"]`` (n_lines,) [N]; NaN in a dropout.

    ``y_i = T_i (1 + e_rel v_i) + e_abs w_i + b_i`` with v, w standard white noise and b a
    Gauss-Markov drift (load-cell zero drift). Broken lines read their (zero) tension plus noise.

    Parameters
    ----------
    cfg : TensionSensorConfig
    sample_time : float
        [s]
    seed : int
        Scenario seed; the stream is ``sensors.tension``.
    n_lines : int
    """

    name = "tension_sensor"
    #: reads only the plant's line tensions (sampled by the kernel inside a chunk) and its own
    #: state: runs on the in-chunk samples (posmoor.simulation.engine.in_chunk_blocks)
    IN_CHUNK = True
    STATE = ("_rng", "_drift", "_faults")  # mutable state, for checkpoints

    def __init__(self, cfg: TensionSensorConfig, sample_time: float, seed: int, n_lines: int):
        if n_lines < 1:
            raise ValueError(
                "sensors.tension.enabled = true needs a mooring with lines "
                "(mooring.type quasi-static or dynamic); the linear slot has none"
            )
        self.cfg = cfg
        self.sample_time = float(sample_time)
        self.seed = int(seed)
        self.n = int(n_lines)
        self.inputs = {"line_tension": Port((self.n,), "N")}
        self.outputs = {
            "y_tension": Signal((self.n,), ("line",), "N", "measured fairlead tension (load cell)")
        }

    def reset(self, t0: float, bus: Bus) -> None:
        self._rng = rng_for(self.seed, "sensors.tension.noise")
        self._drift = GaussMarkov(
            np.full(self.n, self.cfg.bias_std),
            self.cfg.bias_time_constant,
            self.sample_time,
            rng_for(self.seed, "sensors.tension.bias"),
        )
        self._faults = FaultState(self.cfg.faults, self.n)
        bus["y_tension"] = np.full(self.n, np.nan)

    def update(self, t: float, bus: Bus) -> None:
        true = bus["line_tension"]
        v = self._rng.standard_normal((2, self.n))
        y = (
            true * (1.0 + self.cfg.relative_noise_std * v[0])
            + self.cfg.noise_std * v[1]
            + self._drift.step()
        )
        y = self._faults.apply(t, y, bus, self.name)
        bus["y_tension"] = y
