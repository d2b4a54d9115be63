"""The weather block drives the plant through a history (no kernel change)."""

from __future__ import annotations

import numpy as np
import pytest

from posmoor.environment.history import AmplitudeTable, amplitudes, sea_state_at
from posmoor.errors import ScenarioError
from posmoor.scenario.loader import load_scenario
from posmoor.simulation.engine import Simulation

LINEAR = [
    "mooring.type=linear",
    "mooring.layout=null",
    "mooring.natural_periods={surge: 166.4, sway: 157.6, yaw: 139.2}",
]
HISTORY = (
    "weather={time: [0, 400], hs: [2, 6], tp: [7, 9], wind_speed: [10, 20], "
    "current_speed: [0.2, 0.8], current_direction_deg: [200, 150]}"
)


def _run(extra):
    sc = load_scenario("default", ["duration=400", "waves.omega_min=0.48", *LINEAR, *extra])
    sim = Simulation(sc)
    return sc, sim, sim.run().dataset


def test_plant_follows_the_history():
    sc, sim, ds = _run([HISTORY])
    h, p = sc.weather, sim.plant
    t = ds.time.values
    # the recorded intended values are the history's, held over each 1 s update
    t_upd = np.floor(t + 1e-9)
    np.testing.assert_allclose(ds.weather_hs.values[:-1], h.at("hs", t_upd, 0)[:-1], rtol=1e-12)
    np.testing.assert_allclose(
        ds.weather_current_speed.values[:-1], h.at("current_speed", t_upd, 0)[:-1], rtol=1e-12
    )
    # the elevation the kernel wrote is that of the fixed components with the history's
    # amplitudes at the last update: the table's (exact every 60 s, linear between), and
    # within 1 mm of the exact local spectrum's (an independent evaluation in NumPy)
    eta = ds.eta.values
    table = AmplitudeTable(h, sc.waves, p.waves.omega, p.waves.d_omega, h.amplitude_step)
    assert h.amplitude_step == 60.0
    for i in range(0, t.size - 1, 97):
        arg = p.omega * t[i] - p.kappa * (eta[i, 0] * p.cosb + eta[i, 1] * p.sinb) + p.phase
        a = table.at(float(t_upd[i]))
        assert ds.wave_elevation.values[i] == pytest.approx(a @ np.cos(arg), abs=1e-9)
        a = amplitudes(
            "jonswap", p.waves.omega, p.waves.d_omega, *sea_state_at(h, sc.waves, t_upd[i])
        )
        assert ds.wave_elevation.values[i] == pytest.approx(a @ np.cos(arg), abs=1e-3)
    # the wind record was scaled by U(t)/U0: its mean follows the history
    half = p.wind_half
    n = half.size
    assert half[: n // 10].mean() < 0.75 * half[-n // 10 :].mean()


def test_stationary_scenario_has_no_weather_block():
    sc = load_scenario("default", ["duration=10", *LINEAR])
    assert "weather" not in [b.name for b in Simulation(sc).blocks]


def test_history_outside_the_band_is_refused_with_the_fix():
    sc = load_scenario(
        "default", ["duration=10", *LINEAR, "weather={time: [0, 10], hs: [2, 2], tp: [7, 16]}"]
    )
    with pytest.raises(ScenarioError, match="set waves.omega_min"):
        Simulation(sc)
