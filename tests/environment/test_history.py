"""Weather histories: slowly varying amplitudes reproduce Hs(t) in windows, without jumps."""

from __future__ import annotations

import numpy as np
import pytest
from pydantic import ValidationError

from posmoor.environment import spectra
from posmoor.environment import waves as wv
from posmoor.environment.history import (
    AmplitudeTable,
    WeatherHistory,
    amplitudes,
    band_energy_missing,
    history_band,
    sea_state_at,
)
from posmoor.scenario.models import Scenario, Waves

HOUR = 3600.0
#: a 12-hour storm: Hs 2 -> 12 -> 2 m, Tp 7 -> 15 -> 7 s
STORM = {
    "time": [0.0, 6 * HOUR, 12 * HOUR],
    "hs": [2.0, 12.0, 2.0],
    "tp": [7.0, 15.0, 7.0],
}


def _realise(history, waves, seed, dt=0.5, update=1.0, n=512, step=0.0):
    """zeta(t) of the fixed component set with amplitudes updated every ``update`` s (from
    the :class:`AmplitudeTable` of ``step``: 0 exact, else linear between exact ones)."""
    lo, hi = history_band(history, waves)
    S0 = spectra.make_spectrum(waves.spectrum, waves.hs, waves.tp, waves.gamma)
    comps = wv.realise_waves(S0, n, lo, hi, np.pi, np.random.default_rng(seed))
    table = AmplitudeTable(history, waves, comps.omega, comps.d_omega, step)
    t = np.arange(0.0, history.time[-1], dt)
    t_upd = np.floor(t / update) * update
    zeta = np.empty(t.size)
    # the samples between two updates at once (one amplitude vector each)
    starts = np.flatnonzero(np.r_[True, t_upd[1:] != t_upd[:-1]])
    for i, j in zip(starts, [*starts[1:], t.size], strict=True):
        a = table.at(float(t_upd[i]))
        zeta[i:j] = np.cos(np.outer(t[i:j], comps.omega) + comps.phase) @ a
    return t, zeta, comps


@pytest.mark.slow
@pytest.mark.parametrize("step", [0.0, 60.0])  # exact; the plant's table (default 60 s)
def test_storm_history_reproduces_hs_in_windows(step):
    h = WeatherHistory(**STORM)
    waves = Waves(hs=5.0, tp=10.0, gamma=3.3)
    window = 1800.0
    ratios = []
    for seed in range(3):
        # 1-s samples: a sample's variance is the process's at any rate (the band's top,
        # 3.8 rad/s, folds above the 3.1 rad/s Nyquist, which a variance does not see);
        # measured, the ratios move by < 1e-3 from 0.5-s samples, at half the cost
        t, z, _ = _realise(h, waves, seed, dt=1.0, update=10.0, step=step)
        for w0 in np.arange(0.0, t[-1] - window + 1, window):
            sel = (t >= w0) & (t < w0 + window)
            # the intended Hs of a window: the energy mean sqrt(<Hs(t)^2>)
            target = np.sqrt(np.mean(h.at("hs", t[sel], 0.0) ** 2))
            ratios.append(4.0 * z[sel].std() / target)
    ratios = np.asarray(ratios)
    # per window: sampling spread of a 30-min Hs estimate is ~5 %; mean: unbiased
    assert np.all(np.abs(ratios - 1) < 0.2), ratios
    assert abs(ratios.mean() - 1) < 0.04, ratios.mean()


def test_updates_give_no_jump_in_elevation():
    """The change of zeta at an amplitude update is ~|dHs/dt| * interval, far below the
    change over one time step."""
    h = WeatherHistory(time=[0.0, 1200.0], hs=[2.0, 8.0], tp=[8.0, 11.0])
    waves = Waves(hs=5.0, tp=10.0, gamma=3.3)
    lo, hi = history_band(h, waves)
    S0 = spectra.make_spectrum("jonswap", 5.0, 10.0, 3.3)
    c = wv.realise_waves(S0, 256, lo, hi, np.pi, np.random.default_rng(4))
    jumps, steps = [], []
    for t in np.arange(1.0, 1200.0, 1.0):
        a_before = amplitudes("jonswap", c.omega, c.d_omega, *sea_state_at(h, waves, t - 1.0))
        a_after = amplitudes("jonswap", c.omega, c.d_omega, *sea_state_at(h, waves, t))
        cs = np.cos(c.omega * t + c.phase)
        jumps.append(abs((a_after - a_before) @ cs))
        steps.append(abs(a_after @ (np.cos(c.omega * (t + 0.2) + c.phase) - cs)))
    # 6 m in 1200 s: 5 mm/s of Hs; the jump is a few mm, a 0.2 s step moves zeta by ~0.5 m
    assert max(jumps) < 0.01
    assert max(jumps) < 0.05 * np.mean(steps)


def test_amplitude_table_is_exact_at_its_ends_continuous_and_close_between():
    """Linear between exact evaluations every 60 s and at the history's times: over the
    12-hour storm the error is below 1e-4 of the largest amplitude (the bound the module
    states; the one-second hold of the updates leaves about as much), Hs within 1e-5."""
    h = WeatherHistory(**{**STORM, "time": [0.0, 6 * HOUR + 30.0, 12 * HOUR]})  # off-grid knot
    waves = Waves(hs=5.0, tp=10.0, gamma=None)  # DNV gamma: kinks in gamma(Hs, Tp) too
    lo, hi = history_band(h, waves)
    S0 = spectra.make_spectrum("jonswap", 5.0, 10.0, 3.3)
    c = wv.realise_waves(S0, 256, lo, hi, np.pi, np.random.default_rng(2))
    table = AmplitudeTable(h, waves, c.omega, c.d_omega, 60.0)
    exact = AmplitudeTable(h, waves, c.omega, c.d_omega, 0.0)
    err, hs_err = 0.0, 0.0
    for t in np.arange(0.0, 12 * HOUR + 120.0, 7.0):
        a, e = table.at(float(t)).copy(), exact.at(float(t))
        err = max(err, float(np.max(np.abs(a - e)) / np.max(e)))
        hs_err = max(hs_err, abs(float(np.sqrt(np.sum(a**2) / np.sum(e**2))) - 1.0))
    assert err < 1e-4 and hs_err < 1e-5, (err, hs_err)
    # exact at the grid and at the history's own time (the storm's peak, a kink in Hs(t))
    for t in (0.0, 600.0, 6 * HOUR + 30.0, 12 * HOUR):
        np.testing.assert_allclose(table.at(t), exact.at(t), rtol=1e-12, atol=1e-15)
    # no jump where one interval ends and the next begins: the line reaches the next end
    for t_end in (660.0, 6 * HOUR + 30.0):
        before = table.at(t_end - 1e-6).copy()
        assert np.max(np.abs(table.at(t_end) - before)) < 1e-8 * np.max(before)
    # after the history's end the last sea state holds
    np.testing.assert_allclose(table.at(13 * HOUR), exact.at(12 * HOUR), rtol=1e-12)


def test_band_check_and_band_union():
    h = WeatherHistory(**STORM)
    waves = Waves(hs=5.0, tp=10.0, gamma=3.3)
    lo, hi = history_band(h, waves)
    # the union holds the 12 m / 15 s and the 2 m / 7 s seas
    assert band_energy_missing(h, waves, lo, hi)[0] < 0.01
    lo5, hi5 = wv.default_frequency_range(spectra.make_spectrum("jonswap", 5, 10, 3.3), 5, 10)
    miss, t_miss = band_energy_missing(h, waves, lo5, hi5)
    assert miss > 0.02
    # the swell-dominated storm peak or the calm ends: somewhere the narrow band misses
    assert 0.0 <= t_miss <= 12 * HOUR


def test_interpolation_and_directions_on_the_shorter_arc():
    h = WeatherHistory(time=[0.0, 100.0], wind_direction_deg=[350.0, 10.0], hs=[1.0, 3.0])
    assert h.at("hs", 50.0, 0.0) == pytest.approx(2.0)
    assert np.mod(h.at("wind_direction_deg", 50.0, 0.0), 360.0) == pytest.approx(0.0, abs=1e-9)
    assert h.at("tp", 50.0, 9.0) == 9.0  # not given: the stationary value
    assert h.at("hs", 500.0, 0.0) == pytest.approx(3.0)  # after the end: last value


@pytest.mark.parametrize(
    ("fields", "needle"),
    [
        ({"time": [0.0, 10.0, 10.0], "hs": [1, 2, 3]}, "weather.time[2]"),
        ({"time": [5.0, 10.0], "hs": [1, 2]}, "weather.time[0]"),
        ({"time": [0.0, 10.0], "hs": [1, 2, 3]}, "weather.hs has 3 values"),
        ({"time": [0.0, 10.0], "hs": [1, 40]}, "weather.hs[1] = 40"),
        ({"time": [0.0, 10.0], "hs": [12, 12], "tp": [6, 6]}, "breaking limit"),
        ({"time": [0.0, 10.0]}, "give at least one"),
        ({"time": [0.0, 10.0], "hs": [1, 2], "wind": [1, 2]}, "wind"),
    ],
)
def test_bad_history_refused_with_the_field(fields, needle):
    with pytest.raises(ValidationError, match=None) as err:
        WeatherHistory(**fields)
    assert needle in str(err.value)


def test_scenario_refuses_history_without_waves_or_off_grid_interval():
    with pytest.raises(ValidationError, match="weather.update_interval"):
        Scenario(dt=0.2, weather={"time": [0, 10], "hs": [1, 2], "update_interval": 0.3})
    with pytest.raises(ValidationError, match="weather.hs: a wave history needs waves"):
        Scenario(waves={"spectrum": "none"}, weather={"time": [0, 10], "hs": [1, 2]})
