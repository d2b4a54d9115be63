"""Weather changed from the console (issue 16): the operator's Hs reaches the waves through
slowly varying amplitudes of the run's own components, so after the ramp the wave elevation
is exactly the stationary run's scaled by Hs_new / Hs_old (linear superposition, S ~ Hs^2 at
a fixed Tp and gamma), before the command it is the stationary run's, and nothing jumps."""

from __future__ import annotations

import dataclasses
import json

import numpy as np
import pytest

from posmoor.console.commands import CommandError, SetWeather
from posmoor.console.session import ConsoleSession
from posmoor.scenario.loader import load_scenario
from posmoor.simulation.engine import Simulation

SET = ["duration=70", "ramp=10", "startup=10"]
T_CMD, RAMP, HS0, HS1 = 30.0, 10.0, 5.0, 6.0


def _session(extra=()):
    return ConsoleSession(load_scenario("thesis-study", [*SET, *extra]), speed=0.0)


@pytest.fixture(scope="module")
def runs():
    s = _session()
    w = s.simulation.plant.waves
    comps = dataclasses.replace(w, amplitude=w.amplitude.copy())  # the scenario's sea
    orig = s._progress
    sent = []

    def progress(t, duration):
        if t >= T_CMD and not sent:
            sent.append(s.submit(f'{{"type": "weather", "hs": {HS1}, "ramp_time": {RAMP}}}'))
        orig(t, duration)

    s._progress = progress
    console = s.run().dataset
    plain = Simulation(load_scenario("thesis-study", SET)).run().dataset
    return console, plain, sent, comps


def test_hs_rises_in_the_results_and_the_change_is_an_event(runs):
    ds, _, sent, _ = runs
    assert sent[0]["ok"]
    hs = ds["weather_hs"].values
    t = ds["time"].values
    assert np.all(hs[t < T_CMD] == HS0)
    assert np.allclose(hs[t > T_CMD + RAMP + 1.0], HS1)
    assert np.all(np.diff(hs) >= 0.0)  # a ramp, no overshoot
    mid = (t > T_CMD + 2.0) & (t < T_CMD + RAMP - 2.0)
    assert np.all((hs[mid] > HS0) & (hs[mid] < HS1))
    events = json.loads(ds.attrs["events"])
    hit = [te for te, txt in events if txt == f"operator: weather -> hs {HS1:g} m over {RAMP:g} s"]
    assert len(hit) == 1 and T_CMD <= hit[0] <= T_CMD + 1.0


def test_the_new_sea_is_the_old_one_scaled_exactly(runs):
    ds, plain, _, comps = runs
    t = ds["time"].values
    z, z0 = ds["wave_elevation"].values, plain["wave_elevation"].values
    before, after = t < T_CMD - 0.5, t > T_CMD + RAMP + 1.5
    assert np.allclose(z[before], z0[before], rtol=0, atol=1e-12)
    # the elevation at the rig, recomputed from the run's components (eq. 2.9): after the
    # ramp the same frequencies, phases and directions with amplitudes times Hs1 / Hs0
    # (S ~ Hs^2 at a fixed Tp and gamma)
    scaled = dataclasses.replace(comps, amplitude=(HS1 / HS0) * comps.amplitude)
    x, y = ds["eta"].values[:, 0], ds["eta"].values[:, 1]
    for k in np.flatnonzero(after)[::5]:
        assert scaled.elevation(t[k], x[k], y[k])[0] == pytest.approx(z[k], abs=1e-9)
    for k in np.flatnonzero(before)[::5]:
        assert comps.elevation(t[k], x[k], y[k])[0] == pytest.approx(z[k], abs=1e-9)
    # no jump: the largest step of the elevation is that of the stationary sea, scaled
    dz, dz0 = np.abs(np.diff(z)).max(), np.abs(np.diff(z0)).max()
    assert dz <= 1.1 * (HS1 / HS0) * dz0


def test_weather_commands_are_checked_server_side():
    s = _session(["duration=20"])
    for msg, words in [
        ('{"type": "weather"}', "at least one"),
        ('{"type": "weather", "hs": 12}', "breaking limit"),
        ('{"type": "weather", "tp": 30}', "wave band"),
        ('{"type": "weather", "hs": 6, "ramp_time": 1}', "ramp_time"),
        ('{"type": "weather", "wind_speed": 100}', "wind_speed"),
        ('{"type": "weather", "current_speed": -1}', "current_speed"),
        ('{"type": "weather", "hs": 6, "volcano": 1}', "volcano"),
    ]:
        with pytest.raises(CommandError, match=words):
            s.submit(msg)
    assert s.submit('{"type": "weather", "wind_speed": 20, "current_speed": 0.8}')["ok"]


def test_wind_speed_scales_the_rest_of_the_gust_record():
    s = _session(["duration=20"])
    p, w = s.simulation.plant, s.weather
    base = p.wind_half.copy()
    w.reset(0.0, s.simulation.bus)  # the block as at t = 0
    w.submit(SetWeather(type="weather", wind_speed=30.0, ramp_time=20.0), "wind")
    w.update(4.0, s.simulation.bus)
    th = np.arange(base.size) * 0.5 * s.scenario.dt
    u = np.interp(th, [4.0, 24.0], [15.0, 30.0])
    k = th >= 4.0
    assert np.array_equal(p.wind_half[~k], base[~k])
    assert np.allclose(p.wind_half[k], base[k] * u[k] / 15.0, rtol=1e-12)
    assert s.simulation.bus["weather_wind_speed"] == 15.0  # the ramp starts from the present


def test_a_scenario_with_its_own_weather_history_refuses_console_weather():
    s = ConsoleSession(load_scenario("hybrid-storm", ["duration=10"]), speed=0.0)
    with pytest.raises(CommandError, match="own weather history"):
        s.submit('{"type": "weather", "hs": 3}')


def test_the_new_sea_shows_in_the_results_plots(runs, tmp_path):
    from posmoor.analysis.plots import plot_all, plot_weather

    ds, plain, _, _ = runs
    names = [p.name for p in plot_all(ds, tmp_path, dpi=30)]
    assert "weather.png" in names and (tmp_path / "weather.png").read_bytes()[:4] == b"\x89PNG"
    assert "weather.png" not in [p.name for p in plot_all(plain, tmp_path / "plain", dpi=30)]
    fig = plot_weather(ds, window_periods=2.0)
    top = fig.axes[0]
    hs_line = [ln for ln in top.lines if ln.get_label() == "Hs (intended)"][0]
    np.testing.assert_array_equal(hs_line.get_ydata(), ds["weather_hs"].values)
    # the realised 4 std of the elevation over two peak periods, from the recorded elevation
    real = [ln for ln in top.lines if ln.get_label().startswith("4 std")][0]
    y = real.get_ydata()
    z = ds["wave_elevation"].values
    n = int(round(2.0 * 7.854 / 0.4))
    assert y.size == z.size - n + 1
    assert y[0] == pytest.approx(4.0 * np.std(z[:n]), rel=1e-9)
