"""The weather block: makes the plant's environment follow a scenario's ``weather`` history.

The compiled kernel (:mod:`posmoor.simulation.kernel`) reads the wave amplitudes, the wind
and current parameters from the plant's arrays at the start of every chunk; this block, at
its own sample time (``weather.update_interval``), rewrites them in place: the amplitudes of
the fixed frequency set (slowly varying amplitudes, :mod:`posmoor.environment.history`),
the current speed and direction, the wind direction. The mean wind speed is applied once,
when the block is built: the plant's wind record (gusts drawn for ``wind.speed``) is scaled
by ``U(t) / wind.speed``, so the turbulence intensity stays that of the stationary record.
No kernel change is needed and the elevation stays continuous (the phases never change).
The amplitudes come from an :class:`~posmoor.environment.history.AmplitudeTable` (exact
every ``weather.amplitude_step``, linear in between) and the other parameters from arrays
made once, so an update costs microseconds (issue 13 benchmark: it was 10 % of the
``hybrid-storm`` run, most of it a spectrum evaluation per second).
"""

from __future__ import annotations

import math

import numpy as np

from posmoor.environment.history import (
    AmplitudeTable,
    WeatherHistory,
    band_energy_missing,
    history_band,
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
        if self.wave_on:
            self.table = AmplitudeTable(
                history, scenario.waves, self.omega, self.d_omega, history.amplitude_step
            )
        # each parameter as (times, values) arrays, made once (directions unwrapped as in
        # WeatherHistory.at), None where the history leaves it out
        t_h = np.asarray(history.time, dtype=float)
        self._series: dict[str, tuple | None] = {}
        for k in ("hs", "tp", "wind_speed", "wind_direction_deg", "current_speed",
                  "current_direction_deg"):  # fmt: skip
            v = getattr(history, k)
            if v is None:
                self._series[k] = None
                continue
            y = np.asarray(v, dtype=float)
            if k.endswith("_deg"):
                y = np.rad2deg(np.unwrap(np.deg2rad(y)))
            self._series[k] = (t_h, y)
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

    def _at(self, name: str, t: float, default: float) -> float:
        """The history's ``name`` at ``t`` (as WeatherHistory.at, on the cached arrays)."""
        s = self._series[name]
        return float(default) if s is None else float(np.interp(t, s[0], s[1]))

    def update(self, t: float, bus: Bus) -> None:
        p = self.plant
        if self.wave_on:
            self.table.at(t, out=p.amp)
        if self._series["current_speed"] is not None:
            p.sc[K.S_CUR_SPEED] = self._at("current_speed", t, 0.0)
        if self._series["current_direction_deg"] is not None:
            p.sc[K.S_CUR_DIR] = math.radians(self._at("current_direction_deg", t, 0.0))
        wind_dir = self._at("wind_direction_deg", t, self.wind_direction0)
        if self._series["wind_direction_deg"] is not None:
            p.sc[K.S_WIND_DIR] = math.radians(wind_dir)
        bus["weather_hs"] = self._at("hs", t, self.waves.hs)
        bus["weather_tp"] = self._at("tp", t, self.waves.tp)
        bus["weather_wind_speed"] = self._at("wind_speed", t, self.wind_speed0)
        bus["weather_current_speed"] = float(p.sc[K.S_CUR_SPEED])
        bus["weather_wind_direction"] = math.radians(wind_dir)


def scenario_blocks(scenario, plant) -> list:
    """The weather block when the scenario gives a ``weather`` history (else none)."""
    history = getattr(scenario, "weather", None)
    if history is None:
        return []
    return [WeatherDriver(history, scenario, plant)]


PROVIDES = {
    "weather_hs": "a weather history (weather: time, hs, ...)",
}
