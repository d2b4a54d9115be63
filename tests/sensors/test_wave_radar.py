"""The wave radar block (issue 13): the incident elevation of thesis eq. 2.9 at its points,
rig-fixed points following the rig, noise and dropouts at their stated rates, bad input
refused with the field."""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest
from pydantic import ValidationError

from posmoor.environment.spectra import make_spectrum
from posmoor.environment.waves import realise_waves
from posmoor.sensors.config import SensorsConfig, WaveRadarConfig
from posmoor.sensors.wave_radar import WaveRadar, wave_radar_block
from posmoor.signals import open_bus


@pytest.fixture(scope="module")
def sea():
    S = make_spectrum("jonswap", 4.0, 9.0, None)
    rng = np.random.default_rng(5)
    c = realise_waves(S, 128, 0.3, 2.0, math.radians(200.0), rng, spreading_s=10.0)
    comps = (c.omega, c.amplitude, c.phase, np.cos(c.direction), np.sin(c.direction))
    return c, (*comps, c.wavenumber)


def _run(block, etas, times):
    bus = open_bus([block], eta=np.zeros(6))
    block.reset(0.0, bus)
    out = []
    for t, eta in zip(times, etas, strict=True):
        bus["eta"] = eta
        block.update(t, bus)
        out.append(bus["y_wave_radar"].copy())
    return np.array(out)


def test_earth_points_read_the_incident_elevation_of_eq_2_9(sea):
    c, comps = sea
    cfg = WaveRadarConfig(enabled=True, frame="earth", points=[[0.0, 0.0], [150.0, -40.0]])
    cfg.noise_std = 0.0
    t = np.arange(0.0, 200.0, 1.0)
    z = _run(WaveRadar(cfg, 1.0, 1, comps), [np.zeros(6)] * t.size, t)
    for j, (x, y) in enumerate(cfg.points):
        np.testing.assert_allclose(z[:, j], c.elevation(t, x, y), atol=1e-12)


def test_body_points_move_and_turn_with_the_rig(sea):
    c, comps = sea
    cfg = WaveRadarConfig(enabled=True, points=[[-80.0, 10.0]], noise_std=0.0)
    eta = np.array([12.0, -7.0, 0.0, 0.0, 0.0, math.radians(30.0)])
    t = np.arange(0.0, 50.0, 1.0)
    z = _run(WaveRadar(cfg, 1.0, 1, comps), [eta] * t.size, t)
    cs, sn = math.cos(eta[5]), math.sin(eta[5])
    x, y = 12.0 + cs * -80.0 - sn * 10.0, -7.0 + sn * -80.0 + cs * 10.0
    np.testing.assert_allclose(z[:, 0], c.elevation(t, x, y), atol=1e-12)


def test_noise_and_dropouts_at_their_rates(sea):
    c, comps = sea
    cfg = WaveRadarConfig(enabled=True, frame="earth", points=[[0.0, 0.0]] * 2)
    cfg.noise_std, cfg.dropout_probability = 0.1, 0.2
    t = np.arange(0.0, 4000.0, 1.0)
    z = _run(WaveRadar(cfg, 1.0, 3, comps), [np.zeros(6)] * t.size, t)
    miss = ~np.isfinite(z)
    n = miss.size
    # binomial: the missing share within 4 standard errors of p
    assert abs(miss.mean() - 0.2) < 4.0 * math.sqrt(0.2 * 0.8 / n)
    e = (z - c.elevation(t, 0.0, 0.0)[:, None])[~miss]
    # sample std of m Gaussian draws: relative standard error 1/sqrt(2 m)
    assert abs(np.std(e) / 0.1 - 1.0) < 4.0 / math.sqrt(2 * e.size)


def test_a_point_inside_the_hull_is_refused_with_the_field(sea):
    _, comps = sea
    cfg = WaveRadarConfig(enabled=True, points=[[-80.0, 0.0], [10.0, 20.0]])
    with pytest.raises(ValueError, match=r"sensors.wave_radar.points\[1\] = \[10, 20\] m lies "):
        WaveRadar(cfg, 1.0, 1, comps)


@pytest.mark.parametrize(
    ("field", "value"),
    [("sample_time", -1.0), ("dropout_probability", 1.0), ("noise_std", -0.1), ("points", [])],
)
def test_bad_radar_settings_are_refused_by_name(field, value):
    with pytest.raises(ValidationError, match=field):
        SensorsConfig(wave_radar={"enabled": True, field: value})


def test_sample_time_off_the_step_and_a_run_without_waves_are_refused(sea):
    _, comps = sea
    plant = SimpleNamespace(
        omega=comps[0], amp=comps[1], phase=comps[2], cosb=comps[3], sinb=comps[4],
        kappa=comps[5],
    )  # fmt: skip
    sc = SimpleNamespace(dt=0.4, seed=1)
    with pytest.raises(ValueError, match="sensors.wave_radar.sample_time = 1.0 s is not a whole"):
        wave_radar_block(WaveRadarConfig(enabled=True), sc, plant)
    plant.omega = np.zeros(0)
    with pytest.raises(ValueError, match="run without waves"):
        wave_radar_block(WaveRadarConfig(enabled=True), SimpleNamespace(dt=0.2, seed=1), plant)
