"""Anemometer: the plant's true wind (speed at the current half step, going-to direction)."""

from __future__ import annotations

import numpy as np

from posmoor.sensors.base import FaultState
from posmoor.sensors.config import WindSensorConfig
from posmoor.simulation.engine import Signal, rng_for


class WindSensor:
    """Discrete block writing ``bus["y_wind"]`` = [speed (m/s), going-to direction (rad)].

    The true speed is ``plant.wind_half[2 k]`` at ``t = k dt`` (the plant stores the wind at
    every half step); the direction is the scenario's ``wind.direction_deg`` (going to,
    clockwise from North, conventions.md), in radians in the record.
    """

    name = "wind_sensor"

    def __init__(self, cfg: WindSensorConfig, sample_time: float, seed: int):
        self.cfg = cfg
        self.sample_time = float(sample_time)
        self.seed = int(seed)
        self.outputs = {
            "y_wind": Signal(
                (2,),
                ("wind_quantity",),
                "m/s (speed), rad (going-to direction)",
                "wind sensor: speed and going-to direction",
            ),
        }

    def reset(self, t0: float, bus: dict) -> None:
        self._rng = rng_for(self.seed, "sensors.wind")
        self._faults = FaultState(self.cfg.faults, 2)
        bus["y_wind"] = np.full(2, np.nan)

    def update(self, t: float, bus: dict) -> None:
        sc, plant = bus["scenario"], bus["plant"]
        k = int(round(t / sc.dt))
        speed = float(plant.wind_half[min(2 * k, plant.wind_half.size - 1)])
        n = self._rng.standard_normal(2)
        y = np.array(
            [
                max(0.0, speed + self.cfg.speed_noise_std * n[0]),
                np.deg2rad(sc.wind.direction_deg + self.cfg.direction_noise_std_deg * n[1]),
            ]
        )
        y = self._faults.apply(t, y)
        bus["y_wind"] = y
