"""Sea state from the wave radar (issue 13): Hs within the chi-square sampling bound of the
true sea over a window, Tp within the Whittle fit's Fisher bound, the mean direction from a
3-point array's cross-spectra, gaps bridged or refused, bad settings refused by name."""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest
from pydantic import ValidationError
from scipy.stats import chi2

from posmoor.environment.spectra import make_spectrum
from posmoor.environment.waves import default_frequency_range, realise_waves
from posmoor.sensors.config import SensorsConfig, WaveRadarConfig
from posmoor.sensors.wave_radar import WaveRadar
from posmoor.signals import open_bus
from posmoor.supervision.config import DetectionConfig, SeaStateRadarConfig
from posmoor.supervision.seastate_radar import (
    RadarSeaState,
    SeaStateRadarBlock,
    hs_dof,
    sea_state_radar_block,
)

WINDOW = 1200.0
PSI = math.radians(30.0)  # rig heading: the body-frame array is turned
ETA = np.array([-6.0, 2.0, 0.0, 0.0, 0.0, PSI])


def _record(hs, tp, direction_deg, seed, spreading_s=None, noise=0.05, dropout=0.0):
    """(sea, elevation record (n, 3) of the default radar array, spectrum)."""
    S = make_spectrum("jonswap", hs, tp, None)
    wmin, wmax = default_frequency_range(S, hs, tp)
    rng = np.random.default_rng(seed)
    c = realise_waves(
        S, 256, wmin, wmax, math.radians(direction_deg), rng, spreading_s, water_depth=200.0
    )
    comps = (c.omega, c.amplitude, c.phase, np.cos(c.direction), np.sin(c.direction))
    cfg = WaveRadarConfig(enabled=True, noise_std=noise, dropout_probability=dropout)
    radar = WaveRadar(cfg, 1.0, seed, (*comps, c.wavenumber))
    bus = open_bus([radar], eta=ETA)
    radar.reset(0.0, bus)
    z = []
    for t in np.arange(0.0, WINDOW, 1.0):
        radar.update(t, bus)
        z.append(bus["y_wave_radar"].copy())
    return radar, np.array(z), S


def _estimator(radar):
    return RadarSeaState(SeaStateRadarConfig(), 1.0, radar.points, radar.cfg.noise_std, 200.0)


@pytest.mark.parametrize(("hs", "tp", "seed"), [(2.5, 7.0, 1), (6.0, 11.0, 2), (11.0, 15.0, 3)])
def test_hs_and_tp_within_their_sampling_bounds(hs, tp, seed):
    radar, z, S = _record(hs, tp, 200.0, seed)
    est = _estimator(radar)
    e = est.estimate(z, PSI)
    # m0_hat / m0 ~ chi2(nu) / nu, nu the equivalent dof of a 20-minute record of this sea
    # (about 130-200 here); two-sided 99.9 % bound on Hs = 4 sqrt(m0)
    w = np.linspace(0.01, 4.0, 8000)
    nu = hs_dof(w, S(w), WINDOW)
    lo, hi = (math.sqrt(chi2.ppf(p, nu) / nu) for p in (0.0005, 0.9995))
    assert 100.0 < nu < 400.0
    assert lo < e[0] / hs < hi, (e[0], hs, nu)
    # Tp: within 4 asymptotic standard deviations of the Whittle fit (inverse Fisher
    # information of this sea over the window's Welch bins)
    sd = est.tp_std(hs, tp, z.shape[0])
    assert abs(e[1] - tp) < 4.0 * sd, (e[1], tp, sd)
    assert sd < 0.05 * tp  # and that bound is informative


@pytest.mark.parametrize(
    ("direction_deg", "spreading_s", "bound_deg"), [(200.0, None, 2.0), (75.0, 8.0, 6.0)]
)
def test_mean_direction_from_the_three_point_array(direction_deg, spreading_s, bound_deg):
    # stated bounds: 2 deg long-crested (the bins' phase noise at the radar's 5 cm noise is a
    # fraction of a degree); 6 deg for a cos-2s sea with s = 8 (the record's 256 components
    # each have one random direction: their energy-weighted mean direction scatters by about
    # the spreading's std / sqrt(effective number of components), ~2-3 deg)
    radar, z, _ = _record(6.0, 11.0, direction_deg, 4, spreading_s)
    e = _estimator(radar).estimate(z, PSI)
    err = math.degrees(math.remainder(e[2] - math.radians(direction_deg), 2 * math.pi))
    assert abs(err) < bound_deg, err


def test_dropouts_are_bridged_and_long_gaps_give_no_estimate():
    radar, z, _ = _record(6.0, 11.0, 200.0, 5, dropout=0.03)
    assert np.isnan(z).any()
    est = _estimator(radar)
    e = est.estimate(z, PSI)
    clean = est.estimate(np.where(np.isfinite(z), z, 0.0), PSI)
    assert np.all(np.isfinite(e)) and abs(e[0] / 6.0 - 1.0) < 0.15
    assert abs(e[0] - clean[0]) < 0.05 * e[0]
    z[100:120, 0] = np.nan  # 20 s gap > max_gap 10 s
    assert np.all(np.isnan(est.estimate(z, PSI)))


def test_block_writes_hs_after_one_window_and_holds_its_state():
    radar, z, _ = _record(6.0, 11.0, 200.0, 6)
    blk = SeaStateRadarBlock(SeaStateRadarConfig(), _estimator(radar), True, True)
    bus = open_bus([blk], y_position=ETA)
    blk.reset(0.0, bus)
    hs = []
    for k, zk in enumerate(z):
        bus["y_wave_radar"] = zk
        blk.update(float(k), bus)
        hs.append(float(bus["hs"]))
    hs = np.array(hs)
    assert np.all(np.isnan(hs[:-1])) and abs(hs[-1] / 6.0 - 1.0) < 0.15
    assert all(hasattr(blk, s) for s in blk.STATE)


def test_bad_radar_estimator_settings_are_refused_by_name():
    with pytest.raises(ValidationError, match="segment"):
        DetectionConfig(sea_state_radar={"window": 300.0, "segment": 200.0})
    sens = SensorsConfig(wave_radar={"enabled": True, "sample_time": 2.0})
    sc = SimpleNamespace(sensors=sens, dt=0.2, water_depth=200.0)
    with pytest.raises(ValueError, match="omega_max = 2.0 rad/s is above the radar's Nyquist"):
        sea_state_radar_block(SeaStateRadarConfig(), sc, True)
    sc.sensors = SensorsConfig()
    with pytest.raises(ValueError, match="needs the wave radar"):
        sea_state_radar_block(SeaStateRadarConfig(), sc, True)


def test_a_scenario_wires_the_radar_and_refuses_a_point_inside_the_hull():
    from posmoor.scenario.loader import load_scenario
    from posmoor.simulation.engine import Simulation

    base = ["duration=10", "sensors.wave_radar.enabled=true", "detection={sea_state_radar: {}}"]
    sim = Simulation(load_scenario("thesis-study", base))
    names = [b.name for b in sim.blocks]
    # the radar before the estimator, which writes hs, tp, wave_direction alone
    assert names.index("wave_radar") < names.index("sea_state_radar")
    assert {"hs", "tp", "wave_direction"} <= set(sim.blocks[names.index("sea_state_radar")].outputs)
    bad = [*base, "sensors.wave_radar.points=[[-80.0, 0.0], [20.0, 5.0]]"]
    with pytest.raises(
        ValueError, match=r"sensors.wave_radar.points\[1\] = \[20, 5\] m lies inside"
    ):
        Simulation(load_scenario("thesis-study", bad))
