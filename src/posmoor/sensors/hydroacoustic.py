"""Hydroacoustic position reference (HPR / USBL to a seabed transponder), a second reference of
another kind than DGNSS for voting (issue 13).

Model, once per ping: ``y[k] = [x, y](t_k - L h) + b_s + v``: white noise ``v``, a slow
first-order Gauss-Markov error ``b_s`` (sound-speed profile), a latency of ``L`` pings, and
each ping lost with probability ``dropout_probability`` (aeration, thruster noise). A fix
carries its time of validity ``t_k - L h`` (``t_hydroacoustic``), so that a voter can compare
it with the others at the instant it describes. Heave, roll, pitch and yaw are not measured
(NaN).
"""

from __future__ import annotations

import numpy as np

from posmoor.seeding import rng_for
from posmoor.sensors.base import DelayLine, FaultState, GaussMarkov
from posmoor.sensors.config import HydroacousticConfig
from posmoor.signals import U_POS6, Bus, Port, Signal


class HydroacousticReference:
    """Discrete block writing ``y_hydroacoustic`` (6,) [m, rad] (x, y only; NaN: no fix) and
    ``t_hydroacoustic`` [s], the time of validity of the last fix (NaN before the first).

    Parameters
    ----------
    cfg : HydroacousticConfig
    sample_time : float
        Ping interval, a whole multiple of the plant step. [s]
    seed : int
        Scenario seed; noise, slow error and lost pings draw from their own streams
        (``sensors.hydroacoustic.*``).
    """

    name = "hydroacoustic_reference"
    STATE = ("_noise_rng", "_loss_rng", "_bias", "_delay", "_faults")

    def __init__(self, cfg: HydroacousticConfig, sample_time: float, seed: int):
        self.cfg = cfg
        self.sample_time = float(sample_time)
        self.seed = int(seed)
        self.inputs = {"eta": Port((6,), U_POS6)}
        self.outputs = {
            "y_hydroacoustic": Signal(
                (6,), ("dof",), U_POS6, "hydroacoustic position fix, x and y (NaN: no fix)"
            ),
            "t_hydroacoustic": Signal(
                (), (), "s", "time of validity of the last hydroacoustic fix"
            ),
        }

    def reset(self, t0: float, bus: Bus) -> None:
        c = self.cfg
        self._noise_rng = rng_for(self.seed, "sensors.hydroacoustic.noise")
        self._loss_rng = rng_for(self.seed, "sensors.hydroacoustic.dropout")
        self._bias = GaussMarkov(
            np.full(2, c.bias_std),
            c.bias_time_constant,
            self.sample_time,
            rng_for(self.seed, "sensors.hydroacoustic.bias"),
        )
        # the delayed entries are [x, y, time of validity]
        self._delay = DelayLine(c.latency_samples)
        self._faults = FaultState(c.faults, 6)
        bus["y_hydroacoustic"] = np.full(6, np.nan)
        bus["t_hydroacoustic"] = np.nan

    def update(self, t: float, bus: Bus) -> None:
        c = self.cfg
        # every draw is made each ping, lost or not, so that the streams stay aligned
        v = c.noise_std * self._noise_rng.standard_normal(2)
        lost = self._loss_rng.random() < c.dropout_probability
        e = bus["eta"]
        x = self._delay.push(np.array([e[0], e[1], t]) + np.r_[self._bias.step() + v, 0.0])
        y = np.full(6, np.nan)
        y[:2] = x[:2]
        y = self._faults.apply(t, y, bus, self.name)
        if lost:
            y = np.full(6, np.nan)
        bus["y_hydroacoustic"] = y
        bus["t_hydroacoustic"] = x[2] if np.isfinite(y[0]) else np.nan
