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

The amplitudes are evaluated exactly at most ``amplitude_step`` apart (60 s by default, and
at the history's own times) and interpolated linearly in between (:class:`AmplitudeTable`):
an update then costs a few microseconds instead of a spectrum evaluation. The interpolation
error is ``step^2 / 8 * max |d^2 a_k / dt^2|`` (zero for a history of Hs alone: a_k is
linear in Hs); an interval is halved until its middle is within 1e-4 of the largest
amplitude (:data:`AMPLITUDE_TOL`). For the 12-hour ``hybrid-storm`` history (Hs 2 -> 12 ->
2 m, Tp 7 -> 14 -> 7 s, 256 components) the 60 s intervals already are: the error is at
most 7e-5 of the largest amplitude and 7e-6 of Hs, no more than the one-second hold of
the updates itself leaves (``tests/environment/test_history.py`` measures it).

References
----------
Priestley, M. B. (1965), "Evolutionary spectra and non-stationary processes", J. R. Stat.
Soc. B 27 (the slowly varying amplitude representation of a locally stationary process);
DNV-RP-C205 (2010), sec. 3.5 (sea-state parameters, breaking limit).
"""

from __future__ import annotations

import math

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
    amplitude_step: float = Field(
        60.0,
        ge=0.0,
        le=3600.0,
        description="The wave amplitudes are the exact local spectrum's every amplitude_step "
        "(and at the history's times), linear in time between [s]; 0: exact at every update",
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


#: Largest deviation of the interpolated amplitudes from the exact ones in the middle of an
#: interval of :class:`AmplitudeTable`, relative to the largest amplitude there [-]
AMPLITUDE_TOL = 1e-4
#: How often an interval may be halved to meet it (60 s / 2^12 = 15 ms) [-]
MAX_HALVINGS = 12


class AmplitudeTable:
    """Component amplitudes of a history at any time, linear between exact evaluations.

    The exact amplitudes (:func:`amplitudes` of the local sea state, :func:`sea_state_at`) are
    evaluated at the ends of the interval holding ``t``: the multiples of ``step`` and the
    history's own times (where Hs(t), Tp(t) have kinks), halved towards ``t`` until the
    straight line between its ends is within :data:`AMPLITUDE_TOL` of the exact amplitudes
    at its middle; between the ends the amplitudes are that straight line in time. Only the
    present interval's two ends are kept; the intervals depend on the history alone, so the
    values depend on ``t`` alone, not on the calls before (a resumed run gets the same
    numbers).

    Parameters
    ----------
    history : WeatherHistory
    waves : Waves
        The scenario's stationary section (spectrum kind, what the history leaves out).
    omega, d_omega : (n,) array
        The components' frequencies and bin widths. [rad/s]
    step : float
        Interval between exact evaluations; 0: exact at every call. [s]
    """

    def __init__(self, history: WeatherHistory, waves, omega: Array, d_omega: Array, step: float):
        self.history, self.waves = history, waves
        self.omega = np.asarray(omega, dtype=float)
        self.d_omega = np.asarray(d_omega, dtype=float)
        self.step = float(step)
        self.knots = np.asarray(history.time, dtype=float)
        self._lo, self._hi = np.inf, -np.inf  # the interval held (none yet)
        self._a0 = np.zeros_like(self.omega)
        self._slope = np.zeros_like(self.omega)

    def exact(self, t: float) -> Array:
        """The local spectrum's amplitudes at ``t`` [s]. [m]"""
        hs, tp, gamma = sea_state_at(self.history, self.waves, t)
        return amplitudes(self.waves.spectrum, self.omega, self.d_omega, hs, tp, gamma)

    def _load(self, t: float) -> None:
        g = math.floor(t / self.step) * self.step
        kn = self.knots
        i = int(np.searchsorted(kn, t, side="right"))  # kn[i - 1] <= t < kn[i]
        lo = max(g, float(kn[i - 1])) if i > 0 else g
        hi = g + self.step
        if i < kn.size:
            hi = min(hi, float(kn[i]))
        a_lo, a_hi = self.exact(lo), self.exact(hi)
        # halve the interval (towards t) until the straight line is within AMPLITUDE_TOL of
        # the exact amplitudes at its middle: that deviation is the interpolation error
        # step^2/8 a'' itself, so a fast-changing history gets short intervals
        for _ in range(MAX_HALVINGS):
            mid = 0.5 * (lo + hi)
            a_mid = self.exact(mid)
            scale = max(float(a_lo.max()), float(a_hi.max()), float(a_mid.max()))
            if np.max(np.abs(a_mid - 0.5 * (a_lo + a_hi))) <= AMPLITUDE_TOL * scale:
                break
            if t < mid:
                hi, a_hi = mid, a_mid
            else:
                lo, a_lo = mid, a_mid
        self._slope[:] = (a_hi - a_lo) / (hi - lo)
        self._a0[:] = a_lo
        self._lo, self._hi = lo, hi

    def at(self, t: float, out: Array | None = None) -> Array:
        """Amplitudes at ``t`` [s] (into ``out`` when given). [m]"""
        if self.step <= 0.0:
            a = self.exact(t)
            if out is None:
                return a
            out[:] = a
            return out
        if not self._lo <= t < self._hi:
            self._load(t)
        if out is None:
            out = np.empty_like(self._a0)
        np.multiply(self._slope, t - self._lo, out=out)
        out += self._a0
        return out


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
