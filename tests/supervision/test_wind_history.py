"""Wind direction from the weather history reaches the wind sensor and the feed-forward
(issue 13): before, both read the scenario's fixed wind.direction_deg."""

from __future__ import annotations

import numpy as np

from posmoor.scenario.loader import load_scenario
from posmoor.simulation.engine import Simulation

HISTORY = "weather={time: [0.0, 240.0], wind_direction_deg: [190.0, 280.0], update_interval: 1.0}"


def _history_rad(t):
    return np.deg2rad(np.interp(np.floor(t + 1e-9), [0.0, 240.0], [190.0, 280.0]))


def _run(extra):
    sc = load_scenario("thesis-study", ["duration=300", "output.interval=1.0", HISTORY, *extra])
    return Simulation(sc).run().dataset


def test_wind_sensor_reads_the_history_direction():
    ds = _run(["sensors.wind.enabled=true", "sensors.wind.direction_noise_std_deg=0.5"])
    t = ds.time.values
    y = ds.y_wind.values
    ok = np.isfinite(y[:, 1]) & (t > 2.0)
    err = np.rad2deg(np.angle(np.exp(1j * (y[ok, 1] - _history_rad(t[ok] - 1.0)))))
    # within the sensor's noise (0.5 deg std) and one second of the 90 deg turn (0.375 deg)
    assert np.all(np.abs(err) < 3.0), np.abs(err).max()
    assert np.ptp(np.rad2deg(y[ok, 1])) > 80.0


def test_feedforward_without_a_sensor_follows_the_history():
    ds = _run([])
    t = ds.time.values
    assert "y_wind" not in ds  # no wind sensor: the feed-forward reads the weather history
    f = ds.tau_wff.sel(dof=["surge", "sway"]).values
    psi = ds.eta_hat.sel(dof="yaw").values
    # the feed-forward counters the wind load: it points against the wind, in NED
    ang = np.arctan2(f[:, 1], f[:, 0]) + psi
    for t_at in (60.0, 270.0):
        k = int(np.searchsorted(t, t_at))
        wind_to = _history_rad(min(t_at, 240.0))
        err = np.rad2deg(np.angle(np.exp(1j * (ang[k] - wind_to - np.pi))))
        assert abs(err) < 20.0, (t_at, err)
