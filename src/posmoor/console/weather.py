"""The operator's weather: Hs, Tp, wind and current changed from the console during a run.

A change is realised as the ``weather`` time history of a scenario is
(:mod:`posmoor.environment.history`, :mod:`posmoor.simulation.weather`): the run's wave
components (frequencies, phases, directions) stay and their amplitudes follow the local
spectrum, ``a_k(t) = sqrt(2 S(omega_k; Hs(t), Tp(t)) d_omega_k)`` (thesis eq. 2.9, errata 4),
so the elevation and the wave loads stay continuous; the current speed and direction and the
wind direction go into the plant's kernel parameters, and the mean wind speed scales the
rest of the gust record by ``U(t) / wind.speed`` (the turbulence intensity stays). Each
commanded value is reached from the present one by a linear ramp over the command's
``ramp_time`` (directions along the shorter arc); values not commanded hold.

Server-side checks before a command is queued (:meth:`OperatorWeather.check`): the ranges of
:data:`posmoor.environment.history.RANGES`, the breaking limit Hs / lambda_p <= 1/15
(DNV-RP-C205 3.5.5.4) and the share of the new sea state's energy outside the run's wave band
(at most :data:`posmoor.simulation.weather.BAND_MISS_MAX`; the band is fixed when the plant is
built), all through :class:`~posmoor.environment.history.WeatherHistory` and
:func:`~posmoor.environment.history.band_energy_missing`.
"""

from __future__ import annotations

import math
import queue

import numpy as np
from pydantic import ValidationError

from posmoor.console.commands import WEATHER_FIELDS, CommandError, SetWeather
from posmoor.environment.history import WeatherHistory, amplitudes, band_energy_missing
from posmoor.signals import Bus, Signal
from posmoor.simulation import kernel as K
from posmoor.simulation.weather import BAND_MISS_MAX

#: Index of each weather field in the block's state arrays.
_IX = {k: i for i, k in enumerate(WEATHER_FIELDS)}
_DIRS = (_IX["wind_direction_deg"], _IX["current_direction_deg"])
_UNITS = {
    "hs": "m",
    "tp": "s",
    "wind_speed": "m/s",
    "wind_direction_deg": "deg",
    "current_speed": "m/s",
    "current_direction_deg": "deg",
}


def weather_offer(scenario, plant) -> tuple[tuple[str, ...], str]:
    """The weather fields an operator may change in this run, and why the others not.

    Returns
    -------
    (tuple of str, str)
        Field names of :class:`~posmoor.console.commands.SetWeather`; the reason for the
        ones left out ("" when none is).
    """
    if getattr(scenario, "weather", None) is not None:
        return (), "the scenario has its own weather history (weather:)"
    fields = ["current_speed", "current_direction_deg"]
    why = []
    if plant.waves is not None:
        fields[:0] = ["hs", "tp"]
    else:
        why.append("hs, tp: the run has no wave components (waves.hs 0 or no database)")
    if scenario.wind.speed > 0.0 and plant.vessel.wind is not None:
        fields[2:2] = ["wind_speed", "wind_direction_deg"]
    else:
        why.append("wind: the run has no wind (wind.speed 0 or a vessel without wind data)")
    return tuple(fields), "; ".join(why)


class OperatorWeather:
    """Block: the operator's weather changes, written into the plant (no inputs).

    Writes ``weather_hs`` [m], ``weather_tp`` [s], ``weather_wind_speed`` [m/s] (mean, before
    gusts) and ``weather_current_speed`` [m/s] (the intended values, recorded in the
    results), and logs every change as an ``operator: weather ...`` event. Until the first
    command it leaves the plant as built (the run is that of the scenario).

    Parameters
    ----------
    scenario : Scenario
    plant : Plant
        Its ``amp``, ``sc`` and ``wind_half`` arrays are rewritten in place.
    sample_time : float
        How often the ramps are followed (a whole multiple of dt). [s]
    """

    name = "operator_weather"
    #: ramp start and end values (6,), ramp start and end times (2,) [s]
    STATE = ("_from", "_to", "_times")

    def __init__(self, scenario, plant, sample_time: float):
        self.sample_time = float(sample_time)
        self.plant = plant
        self.waves = scenario.waves
        self.dt = float(scenario.dt)
        self.wind_speed0 = float(scenario.wind.speed)
        self.fields, self.refused = weather_offer(scenario, plant)
        w, c = scenario.wind, scenario.current
        self._base = np.array(
            [
                float(scenario.waves.hs),
                float(scenario.waves.tp),
                float(w.speed),
                float(w.direction_deg),
                float(c.speed),
                float(c.direction_deg),
            ]
        )
        comps = plant.waves
        if comps is not None:
            self.omega, self.d_omega = comps.omega, comps.d_omega
            self.band = (
                float(comps.omega[0] - 0.5 * comps.d_omega[0]),
                float(comps.omega[-1] + 0.5 * comps.d_omega[-1]),
            )
            db = plant.hydro
            self.db_band = (float(db.omega.min()), float(db.omega.max()))
        self._wind_base = plant.wind_half.copy()  # the stationary gust record
        self._t_half = np.arange(plant.wind_half.size) * (0.5 * self.dt)
        self.commands: queue.SimpleQueue = queue.SimpleQueue()
        self.targets = self._base.copy()  # the latest commanded values (server thread reads)
        self.inputs: dict = {}
        self.outputs = {
            "weather_hs": Signal((), (), "m", "significant wave height Hs set by the operator"),
            "weather_tp": Signal((), (), "s", "peak period Tp set by the operator"),
            "weather_wind_speed": Signal(
                (), (), "m/s", "1-hour mean wind speed set by the operator"
            ),
            "weather_current_speed": Signal((), (), "m/s", "current speed set by the operator"),
        }

    # --- server side ---------------------------------------------------------------------

    def check(self, cmd: SetWeather) -> None:
        """Refuse a change the run cannot realise (field, value and what is allowed).

        Raises
        ------
        CommandError
        """
        new = self.targets.copy()
        for k in WEATHER_FIELDS:
            v = getattr(cmd, k)
            if v is not None:
                new[_IX[k]] = v
        hs, tp = float(new[0]), float(new[1])
        try:  # the ranges and the breaking limit of a weather history
            hist = WeatherHistory(time=[0.0, 1.0], hs=[hs, hs], tp=[tp, tp])
        except ValidationError as err:
            msg = err.errors()[0]["msg"].removeprefix("Value error, ")
            raise CommandError(msg.replace("[0]", "")) from None
        if hs > 0.0 and ("hs" in self.fields):
            miss, _ = band_energy_missing(
                hist, self.waves, *self.band, n_times=2, limits=self.db_band
            )
            if miss > BAND_MISS_MAX:
                raise CommandError(
                    f"weather (hs, tp) = ({hs:g} m, {tp:g} s) puts {100 * miss:.1f} % of its "
                    f"energy outside this run's wave band [{self.band[0]:.3f}, "
                    f"{self.band[1]:.3f}] rad/s; allowed: at most {100 * BAND_MISS_MAX:.0f} % "
                    "(a Tp nearer the scenario's, or a wider waves.omega_min/omega_max)"
                )

    def submit(self, cmd: SetWeather, text: str) -> None:
        """Queue a checked change for the engine's thread."""
        for k in WEATHER_FIELDS:
            v = getattr(cmd, k)
            if v is not None:
                self.targets[_IX[k]] = v
        self.commands.put((cmd, text))

    # --- engine side ---------------------------------------------------------------------

    def value(self, t: float) -> np.ndarray:
        """The operator's weather at ``t`` [s] (field order of ``WEATHER_FIELDS``)."""
        t0, t1 = self._times
        if not math.isfinite(t0):
            return self._base.copy()
        r = min(max((t - t0) / (t1 - t0), 0.0), 1.0)
        return self._from + r * (self._to - self._from)

    def reset(self, t0: float, bus: Bus) -> None:
        self._from = self._base.copy()
        self._to = self._base.copy()
        self._times = np.array([np.nan, np.nan])
        self._write(t0, bus, touch_plant=False)

    def update(self, t: float, bus: Bus) -> None:
        while True:
            try:
                cmd, text = self.commands.get_nowait()
            except queue.Empty:
                break
            self._start_ramp(t, cmd)
            bus.events.append((t, f"operator: {text}"))
        self._write(t, bus, touch_plant=math.isfinite(self._times[0]))

    def _start_ramp(self, t: float, cmd: SetWeather) -> None:
        now = self.value(t)
        to = now.copy()
        for k in WEATHER_FIELDS:
            v = getattr(cmd, k)
            if v is not None:
                to[_IX[k]] = v
        for i in _DIRS:  # the shorter arc
            to[i] = now[i] + (to[i] - now[i] + 180.0) % 360.0 - 180.0
        self._from, self._to = now, to
        self._times = np.array([t, t + cmd.ramp_time])
        if cmd.wind_speed is not None:  # the rest of the gust record, once per command
            th = self._t_half
            r = np.clip((th - t) / cmd.ramp_time, 0.0, 1.0)
            u = now[2] + r * (to[2] - now[2])
            i0 = int(np.searchsorted(th, t - 1e-9))
            wh = self.plant.wind_half
            wh[i0:] = self._wind_base[i0:] * (u[i0:] / self.wind_speed0)

    def _write(self, t: float, bus: Bus, touch_plant: bool) -> None:
        v = self.value(t)
        if touch_plant:
            p = self.plant
            if "hs" in self.fields:
                p.amp[:] = amplitudes(
                    self.waves.spectrum, self.omega, self.d_omega, v[0], v[1], self.waves.gamma
                )
            p.sc[K.S_CUR_SPEED] = v[4]
            p.sc[K.S_CUR_DIR] = math.radians(v[5])
            if "wind_direction_deg" in self.fields:
                p.sc[K.S_WIND_DIR] = math.radians(v[3])
        bus["weather_hs"] = v[0]
        bus["weather_tp"] = v[1]
        bus["weather_wind_speed"] = v[2]
        bus["weather_current_speed"] = v[4]


def describe(cmd: SetWeather) -> str:
    """The event text of a weather command."""
    parts = [
        f"{k.removesuffix('_deg').replace('_', ' ')} {getattr(cmd, k):g} {_UNITS[k]}"
        for k in WEATHER_FIELDS
        if getattr(cmd, k) is not None
    ]
    return "weather -> " + ", ".join(parts) + f" over {cmd.ramp_time:g} s"
