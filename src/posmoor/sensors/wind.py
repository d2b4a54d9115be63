"""Anemometer: the plant's true wind (speed at the current half step, going-to direction)."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from posmoor.seeding import rng_for
from posmoor.sensors.base import FaultState
from posmoor.sensors.config import WindSensorConfig
from posmoor.signals import Bus, Port, Signal


class WindSensor:
    """Discrete block writing ``y_wind`` = [speed (m/s), going-to direction (rad)].

    The true speed is ``wind_half[2 k]`` at ``t = k dt`` (the plant's wind record at every
    half step, given when the block is built); the direction is the weather history's
    (``weather_wind_direction`` [rad], when the scenario has a ``weather`` block), else the
    scenario's ``wind.direction_deg`` (going to, clockwise from North, conventions.md), in
    radians.

    Parameters
    ----------
    cfg : WindSensorConfig
    sample_time : float
        [s]
    seed : int
        Scenario seed; the stream is ``sensors.wind``.
    wind_half : (2 n + 3,) array
        The plant's wind speed at every half time step. [m/s]
    dt : float
        The plant's time step. [s]
    direction_deg : float
        Mean going-to wind direction. [deg]
    """

    name = "wind_sensor"
    STATE = ("_rng", "_faults")  # mutable state, for checkpoints

    def __init__(
        self,
        cfg: WindSensorConfig,
        sample_time: float,
        seed: int,
        wind_half: NDArray[np.float64],
        dt: float,
        direction_deg: float,
    ):
        self.cfg = cfg
        self.sample_time = float(sample_time)
        self.seed = int(seed)
        self.wind_half = np.asarray(wind_half, dtype=float)
        self.dt = float(dt)
        self.direction_deg = float(direction_deg)
        self.inputs: dict = {
            "weather_wind_direction": Port((), "rad", optional=True),  # NaN: no history
        }
        self.outputs = {
            "y_wind": Signal(
                (2,),
                ("wind_quantity",),
                "m/s (speed), rad (going-to direction)",
                "wind sensor: speed and going-to direction",
            ),
        }

    def reset(self, t0: float, bus: Bus) -> None:
        self._rng = rng_for(self.seed, "sensors.wind")
        self._faults = FaultState(self.cfg.faults, 2)
        bus["y_wind"] = np.full(2, np.nan)

    def update(self, t: float, bus: Bus) -> None:
        k = int(round(t / self.dt))
        speed = float(self.wind_half[min(2 * k, self.wind_half.size - 1)])
        n = self._rng.standard_normal(2)
        d = float(bus["weather_wind_direction"])
        direction = self.direction_deg if not np.isfinite(d) else float(np.rad2deg(d))
        y = np.array(
            [
                max(0.0, speed + self.cfg.speed_noise_std * n[0]),
                np.deg2rad(direction + self.cfg.direction_noise_std_deg * n[1]),
            ]
        )
        y = self._faults.apply(t, y, bus, self.name)
        bus["y_wind"] = y
