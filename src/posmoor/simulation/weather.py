"""The weather block: makes the plant's environment follow a scenario's ``weather`` history.

The compiled kernel (:mod:`posmoor.simulation.kernel`) reads the wave amplitudes, the wind
and current parameters from the plant's arrays at the start of every chunk; this block, at
its own sample time (``weather.update_interval``), rewrites them in place: the amplitudes of
the fixed frequency set (slowly varying amplitudes, :mod:`posmoor.environment.history`),
the current speed and direction, the wind direction. The mean wind speed is applied once,
when the block is built: the plant's wind record (gusts drawn for ``wind.speed``) is scaled
by ``U(t) / wind.speed``, so the turbulence intensity stays that of the stationary record.
No kernel change is needed and the elevation stays continuous (the phases never change).
"""

from __future__ import annotations

import numpy as np

from posmoor.environment.history import (
    WeatherHistory,
    amplitudes,
    band_energy_missing,
    history_band,
    sea_state_at,
)
from posmoor.errors import ScenarioError
from posmoor.signals import Bus, Signal
from posmoor.simulation import kernel as K

#: Most of a history sea state's energy the plant's frequency band may miss [-].
BAND_MISS_MAX = 0.02


class WeatherDriver:
    """Block writing the history's weather into the plant (no inputs).

    Writes ``weather_hs`` [m], ``weather_tp`` [s], ``weather_wind_speed`` [m/s] (mean, before
    gusts) and ``weather_current_speed`` [m/s]: the intended values, recorded so that a run
    shows the history it followed. It holds no state of its own (everything follows from
    ``t``), so a resumed run needs nothing saved.

    Parameters
    ----------
    history : WeatherHistory
    scenario : Scenario
    plant : Plant
        Its ``amp``, ``sc`` and ``wind_half`` arrays are rewritten in place.

    Raises
    ------
    ScenarioError
        Naming the field: a wave history without waves in the plant, a history whose sea
        states fall outside the plant's frequency band, a wind history without wind.
    """

    name = "weather"
    STATE = ()

    def __init__(self, history: WeatherHistory, scenario, plant):
        self.history = history
        self.sample_time = float(history.update_interval)
        self.plant = plant
        self.waves = scenario.waves
        self.wind_speed0 = float(scenario.wind.speed)
        self.wind_direction0 = float(scenario.wind.direction_deg)
        problems: list[str] = []
        self.wave_on = any(getattr(history, k) is not None for k in ("hs", "tp", "gamma"))
        if self.wave_on:
            comps = plant.waves
            if comps is None:
                problems.append(
                    "weather.hs/tp/gamma: the plant has no waves (waves.spectrum none, "
                    "waves.hs 0 or no hydrodynamic database); give waves.hs > 0"
                )
            else:
                self.omega = comps.omega
                self.d_omega = comps.d_omega
                lo = float(comps.omega[0] - 0.5 * comps.d_omega[0])
                hi = float(comps.omega[-1] + 0.5 * comps.d_omega[-1])
                db = plant.hydro
                lim = (float(db.omega.min()), float(db.omega.max()))
                miss, t_miss = band_energy_missing(history, scenario.waves, lo, hi, limits=lim)
                if miss > BAND_MISS_MAX:
                    need = history_band(history, scenario.waves)
                    need = (max(need[0], lim[0]), min(need[1], lim[1]))
                    problems.append(
                        f"weather: at t = {t_miss:.0f} s the sea state has {100 * miss:.1f} % "
                        f"of its energy outside the wave band [{lo:.3f}, {hi:.3f}] rad/s "
                        f"(allowed: {100 * BAND_MISS_MAX:.0f} %); set waves.omega_min: "
                        f"{need[0]:.3f} and waves.omega_max: {need[1]:.3f} [rad/s]"
                    )
        if history.wind_speed is not None:
            if scenario.wind.speed <= 0.0 or plant.vessel.wind is None:
                problems.append(
                    "weather.wind_speed needs wind in the plant: wind.speed > 0 and a vessel "
                    "with wind data (the gust record is scaled from wind.speed)"
                )
            else:
                self._scale_wind(scenario)
        if problems:
            raise ScenarioError(problems, scenario.name)
        self.outputs = {
            "weather_hs": Signal((), (), "m", "significant wave height Hs of the weather history"),
            "weather_tp": Signal((), (), "s", "peak period Tp of the weather history"),
            "weather_wind_speed": Signal(
                (), (), "m/s", "1-hour mean wind speed of the weather history"
            ),
            "weather_current_speed": Signal((), (), "m/s", "current speed of the weather history"),
            "weather_wind_direction": Signal(
                (), (), "rad", "wind going-to direction of the weather history, from North"
            ),
        }
        self.inputs: dict = {}

    def _scale_wind(self, scenario) -> None:
        p = self.plant
        # the stationary record, kept once on the plant (building the blocks twice must not
        # scale twice)
        base = getattr(p, "_wind_half_stationary", None)
        if base is None:
            base = p.wind_half.copy()
            p._wind_half_stationary = base
        t_half = np.arange(base.size) * (0.5 * scenario.dt)
        u = self.history.at("wind_speed", t_half, scenario.wind.speed)
        p.wind_half[:] = base * (u / scenario.wind.speed)

    def reset(self, t0: float, bus: Bus) -> None:
        self.update(t0, bus)

    def update(self, t: float, bus: Bus) -> None:
        h, p = self.history, self.plant
        hs, tp, gamma = sea_state_at(h, self.waves, t)
        if self.wave_on:
            p.amp[:] = amplitudes(self.waves.spectrum, self.omega, self.d_omega, hs, tp, gamma)
        if h.current_speed is not None:
            p.sc[K.S_CUR_SPEED] = float(h.at("current_speed", t, 0.0))
        if h.current_direction_deg is not None:
            p.sc[K.S_CUR_DIR] = np.deg2rad(float(h.at("current_direction_deg", t, 0.0)))
        if h.wind_direction_deg is not None:
            p.sc[K.S_WIND_DIR] = np.deg2rad(float(h.at("wind_direction_deg", t, 0.0)))
        bus["weather_hs"] = hs
        bus["weather_tp"] = tp
        bus["weather_wind_speed"] = float(h.at("wind_speed", t, self.wind_speed0))
        bus["weather_current_speed"] = float(p.sc[K.S_CUR_SPEED])
        bus["weather_wind_direction"] = np.deg2rad(
            float(h.at("wind_direction_deg", t, self.wind_direction0))
        )


def scenario_blocks(scenario, plant) -> list:
    """The weather block when the scenario gives a ``weather`` history (else none)."""
    history = getattr(scenario, "weather", None)
    if history is None:
        return []
    return [WeatherDriver(history, scenario, plant)]


PROVIDES = {
    "weather_hs": "a weather history (weather: time, hs, ...)",
}
