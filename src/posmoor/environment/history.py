"""Weather that changes: a scenario's sea state, wind and current as a time history.

A :class:`WeatherHistory` gives the sea-state parameters (Hs, Tp, gamma) and the wind and
current (speed, going-to direction) at given times; between them each parameter is
interpolated linearly (directions along the shorter arc). The sea is realised as **slowly
varying amplitudes of one fixed frequency set**: the components of the scenario's
realisation (frequencies, phases, directions) stay, and each amplitude follows the local
spectrum,

``a_k(t) = sqrt(2 S(omega_k; Hs(t), Tp(t), gamma(t)) d_omega_k)``

(thesis eq. 2.9 with errata 4, with the parameters evaluated at t). Because the phases never
change, the elevation and the wave loads are continuous: the only change at an update is
``sum_k da_k cos(...)``, of order ``|dHs/dt| * update_interval`` (half a millimetre per
second for a 10 m build-up over 6 hours). The record is locally stationary: a window short
against the time scale of the history has ``4 std(zeta) = sqrt(mean Hs(t)^2)`` in
expectation (checked in ``tests/environment/test_history.py``).

References
----------
Priestley, M. B. (1965), "Evolutionary spectra and non-stationary processes", J. R. Stat.
Soc. B 27 (the slowly varying amplitude representation of a locally stationary process);
DNV-RP-C205 (2010), sec. 3.5 (sea-state parameters, breaking limit).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray
from pydantic import BaseModel, ConfigDict, Field, model_validator

from posmoor.environment import spectra

Array = NDArray[np.float64]

_CFG = ConfigDict(extra="forbid", allow_inf_nan=False, validate_assignment=True)

#: Parameter name -> (unit, lowest, highest) accepted in a history.
RANGES: dict[str, tuple[str, float, float]] = {
    "hs": ("m", 0.0, 30.0),
    "tp": ("s", 1.0, 40.0),
    "gamma": ("-", spectra.GAMMA_MIN, spectra.GAMMA_MAX),
    "wind_speed": ("m/s", 0.0, 80.0),
    "wind_direction_deg": ("deg", -360.0, 360.0),
    "current_speed": ("m/s", 0.0, 5.0),
    "current_direction_deg": ("deg", -360.0, 360.0),
}


class WeatherHistory(BaseModel):
    """Weather as a time history (each list one value per entry of ``time``).

    Parameters not given stay at the scenario's stationary values (``waves``, ``wind``,
    ``current``). Values between the times are interpolated linearly, directions along the
    shorter arc; after the last time the last values hold. The wave direction and spreading
    stay those of ``waves`` (a turning sea would move the components' phases).
    """

    model_config = _CFG

    time: list[float] = Field(
        min_length=2, description="Times of the entries [s], strictly increasing, from 0"
    )
    hs: list[float] | None = Field(None, description="Significant wave height Hs [m]")
    tp: list[float] | None = Field(None, description="Spectral peak period Tp [s]")
    gamma: list[float] | None = Field(
        None, description="JONSWAP peak enhancement [-] (jonswap only); null: waves.gamma"
    )
    wind_speed: list[float] | None = Field(None, description="1-hour mean wind speed [m/s]")
    wind_direction_deg: list[float] | None = Field(
        None, description="Wind going-to direction, clockwise from North [deg]"
    )
    current_speed: list[float] | None = Field(None, description="Current speed [m/s]")
    current_direction_deg: list[float] | None = Field(
        None, description="Current going-to direction, clockwise from North [deg]"
    )
    update_interval: float = Field(
        1.0,
        gt=0.0,
        le=60.0,
        description="How often the amplitudes, wind and current follow the history [s]; a "
        "whole multiple of dt",
    )

    @model_validator(mode="after")
    def _check(self) -> WeatherHistory:
        t = np.asarray(self.time, dtype=float)
        if t[0] != 0.0:
            raise ValueError(f"weather.time[0] = {t[0]}: the history must start at 0 s")
        bad = np.flatnonzero(np.diff(t) <= 0.0)
        if bad.size:
            i = int(bad[0]) + 1
            raise ValueError(
                f"weather.time[{i}] = {t[i]} s is not after weather.time[{i - 1}] = "
                f"{t[i - 1]} s: times must increase strictly"
            )
        given = [k for k in RANGES if getattr(self, k) is not None]
        if not given:
            raise ValueError(
                "weather: give at least one of " + ", ".join(RANGES) + " (one value per time)"
            )
        for k in given:
            v = getattr(self, k)
            unit, lo, hi = RANGES[k]
            if len(v) != t.size:
                raise ValueError(
                    f"weather.{k} has {len(v)} values but weather.time has {t.size}: "
                    "give one value per time"
                )
            for i, x in enumerate(v):
                if not lo <= x <= hi:
                    raise ValueError(
                        f"weather.{k}[{i}] = {x} {unit} is outside the allowed range "
                        f"[{lo}, {hi}] {unit}"
                    )
        if self.hs is not None and self.tp is not None:
            for i, (h, p) in enumerate(zip(self.hs, self.tp, strict=True)):
                steep = h / (9.81 * p**2 / (2 * np.pi))
                if steep > 1 / 15.0:  # DNV-RP-C205 3.5.5.4 breaking limit, as for waves
                    raise ValueError(
                        f"weather.hs[{i}] = {h} m with weather.tp[{i}] = {p} s is steeper "
                        f"than the breaking limit (Hs/lambda_p = {steep:.3f} > 1/15)"
                    )
        return self

    def at(self, name: str, t: float | Array, default: float) -> Array:
        """The parameter ``name`` at time(s) ``t`` [s] (``default`` when not given)."""
        v = getattr(self, name)
        tt = np.asarray(t, dtype=float)
        if v is None:
            return np.full(tt.shape, float(default))
        y = np.asarray(v, dtype=float)
        if name.endswith("_deg"):  # shorter arc: unwrap the sequence, wrap the result
            y = np.rad2deg(np.unwrap(np.deg2rad(y)))
            return np.interp(tt, self.time, y)
        return np.interp(tt, self.time, y)


def sea_state_at(history: WeatherHistory, waves, t: float) -> tuple[float, float, float | None]:
    """(Hs [m], Tp [s], gamma [-] or None) of the history at ``t`` [s], with the scenario's
    stationary ``waves`` section for what the history leaves out."""
    hs = float(history.at("hs", t, waves.hs))
    tp = float(history.at("tp", t, waves.tp))
    gamma = float(history.at("gamma", t, 0.0)) if history.gamma is not None else waves.gamma
    return hs, tp, gamma


def amplitudes(
    kind: str, omega: Array, d_omega: Array, hs: float, tp: float, gamma: float | None
) -> Array:
    """Component amplitudes ``a_k = sqrt(2 S(omega_k) d_omega_k)`` of one sea state [m].

    ``hs = 0`` gives zeros (a calm spell in the history). With ``gamma = None`` the JONSWAP
    peak factor follows the DNV rule for the local (Hs, Tp), as for a stationary sea.
    """
    if hs <= 0.0:
        return np.zeros_like(omega)
    S = spectra.make_spectrum(kind, hs, tp, gamma)
    return np.sqrt(2.0 * np.asarray(S(omega), dtype=float) * d_omega)


def band_energy_missing(
    history: WeatherHistory,
    waves,
    omega_min: float,
    omega_max: float,
    n_times: int = 200,
    limits: tuple[float, float] = (0.0, np.inf),
) -> tuple[float, float]:
    """The largest share of a sea state's energy the band [omega_min, omega_max] misses over
    the history, and the time [s] where it is largest (``n_times`` instants checked).

    Energy outside ``limits`` [rad/s] (e.g. the hydrodynamic database's frequencies, which
    no component can load) is not counted as missed."""
    worst, t_worst = 0.0, 0.0
    for t in np.linspace(0.0, history.time[-1], n_times):
        hs, tp, gamma = sea_state_at(history, waves, float(t))
        if hs <= 0.0:
            continue
        S = spectra.make_spectrum(waves.spectrum, hs, tp, gamma)
        wp = 2 * np.pi / tp
        w = np.geomspace(max(0.05 * wp, limits[0]), min(30 * wp, limits[1]), 8001)
        s = S(w)
        total = np.trapezoid(s, w)
        inside = (w >= omega_min) & (w <= omega_max)
        miss = 1.0 - np.trapezoid(s[inside], w[inside]) / total
        if miss > worst:
            worst, t_worst = float(miss), float(t)
    return worst, t_worst


def history_band(history: WeatherHistory, waves, energy_left_out: float = 0.005):
    """A frequency band [rad/s] holding all but ``energy_left_out`` of every sea state of the
    history (union of :func:`posmoor.environment.waves.default_frequency_range`)."""
    from posmoor.environment.waves import default_frequency_range

    lo, hi = np.inf, 0.0
    for t in np.unique(np.concatenate([history.time, np.linspace(0, history.time[-1], 50)])):
        hs, tp, gamma = sea_state_at(history, waves, float(t))
        if hs <= 0.0:
            continue
        S = spectra.make_spectrum(waves.spectrum, hs, tp, gamma)
        a, b = default_frequency_range(S, hs, tp, energy_left_out)
        lo, hi = min(lo, a), max(hi, b)
    return float(lo), float(hi)
