"""Bumpless, power-bounded entry into positioning (issue 13, fuel and wear): the opt-in
``supervisor.power_limit`` and ``supervisor.positioning_reference: mean-position`` of the
hybrid controller."""

from __future__ import annotations

import json

import numpy as np
import pytest

from posmoor.control.hybrid import POSITIONING
from posmoor.errors import ScenarioError
from posmoor.scenario.loader import load_scenario
from posmoor.simulation.engine import Simulation
from posmoor.thrusters.azimuth import ThrusterData
from posmoor.thrusters.power import PowerLimit, equal_share_power
from posmoor.thrusters.rig import vessel_thrusters

LIMIT = 0.1  # [-] of installed: binds in this sea, so the test sees the limit act


def _units(n: int = 8, r: float = 40.0) -> list[ThrusterData]:
    ang = 2 * np.pi * (np.arange(n) + 0.5) / n
    return [ThrusterData(position=(r * np.cos(a), r * np.sin(a), 23.0)) for a in ang]


def test_power_limit_estimate_and_scaling_are_exact():
    units = _units()
    lim = PowerLimit(units, 0.25)
    # a pure force on a symmetric layout is shared equally: the equal-share bollard power
    tau = np.array([1.2e6, -0.5e6, 0.0])
    p_eq = equal_share_power(tau[None, :2], units[0], len(units))[0]
    assert lim.power(tau) == pytest.approx(p_eq, rel=1e-12)
    # homogeneous of degree 3/2 in the demand (P ~ |T|^(3/2), thesis eq. 2.28e-2.29)
    tau = np.array([2.0e6, 1.0e6, 3.0e7])
    assert lim.power(2.0 * tau) == pytest.approx(2.0**1.5 * lim.power(tau), rel=1e-12)
    # above the limit the demand keeps its direction and its power is the limit exactly
    big = 4.0 * tau
    assert lim.power(big) > lim.limit
    s = lim.scale(big)
    assert lim.power(s) == pytest.approx(lim.limit, rel=1e-12)
    np.testing.assert_allclose(s / np.linalg.norm(s), big / np.linalg.norm(big), rtol=1e-12)
    small = 0.01 * tau
    np.testing.assert_array_equal(lim.scale(small), small)
    assert lim.installed == pytest.approx(8 * 4.0e6)
    with pytest.raises(ValueError, match=r"power_limit = 1.5.*\(0, 1\]"):
        PowerLimit(units, 1.5)


def test_bad_power_settings_are_refused_with_the_field():
    with pytest.raises(ScenarioError, match="power_limit"):
        load_scenario("thesis-study", ["supervisor={power_limit: 1.5}"])
    with pytest.raises(ScenarioError, match="positioning_reference"):
        load_scenario("thesis-study", ["supervisor={positioning_reference: origin}"])
    with pytest.raises(ScenarioError, match="mean_position_time_constant"):
        load_scenario("thesis-study", ["supervisor={mean_position_time_constant: 0.0}"])


def _scenario(extra=()):
    sup = (
        "supervisor={initial_mode: damping, default_mode: damping, dwell_time: 100, "
        "damping_gain: 0.3, positioning_reference: mean-position, "
        "mean_position_time_constant: 60.0, "
        f"thrust_bias: 3.0e5, power_limit: {LIMIT}, "
        "rules: [{signal: offset, comparison: '>', threshold: 3.0, "
        "hysteresis: 1.0, mode: positioning}]}"
    )
    return load_scenario(
        "thesis-study",
        ["duration=240", "waves.n_components=64", "detection={offset: true}", sup, *extra],
    )


@pytest.fixture(scope="module")
def switched():
    """Damping while the mean load comes in (the rig drifts 7-9 m off), then positioning from
    a 3 m offset rule after the 100 s dwell, with a 10 % power limit and a 0.3 MN thrust bias;
    the mean position is low-passed over 60 s so that it has settled by the switch."""
    sc = _scenario()
    sim = Simulation(sc)
    return sc, sim, sim.run().dataset


def test_positioning_starts_at_the_estimate_and_holds_the_mean_position(switched):
    sc, sim, ds = switched
    events = json.loads(ds.attrs["events"])
    sw = [te for te, m in events if "-> positioning" in m]
    assert len(sw) == 1
    t = ds.time.values
    mode = ds["mode"].values
    assert mode[-1] == POSITIONING
    k = int(np.searchsorted(t, sw[0] - 1e-9))
    # bumpless: the demand's step at the switch within the transfer rate x sample (1 s)
    h = ds.tau_demand.values[:, [0, 1, 5]]
    rate = np.asarray(sc.supervisor.transfer_rate)
    rows = [int(np.searchsorted(t, sw[0] + d - 1e-9)) for d in (-1.0, 0.0)]
    steps = np.abs(np.diff(h[rows], axis=0))
    assert np.all(steps <= rate * 1.0 * (1 + 1e-9))
    # the positioning PID's proportional part starts at zero: its error at the switch is the
    # estimate against a reference started at that estimate (the scenario's eta_d stays 0)
    pid = ds.tau_pid.values[k, [0, 1]]
    kp = np.diag(next(b for b in sim.blocks if b.name == "controller").inner.design.pid.Kp)
    off = np.hypot(*ds.eta_hat.values[k, :2])
    assert off > 3.0
    assert np.hypot(*pid) < 0.2 * kp[0] * off  # the P-term on the offset would be kp * off
    # the lines keep the mean load: the rig stays near its mean position, not pulled to 0
    late = t > sw[0] + 60.0
    xy = ds.eta.values[late][:, :2]
    assert np.hypot(*xy.mean(axis=0)) > 0.6 * off


def test_demand_power_stays_below_the_limit(switched):
    sc, sim, ds = switched
    ctl = next(b for b in sim.blocks if b.name == "controller")
    lim = PowerLimit(vessel_thrusters(sim.plant.vessel), LIMIT)
    assert ctl.limit is not None and ctl.limit.limit == pytest.approx(lim.limit)
    h = ds.tau_demand.values[:, [0, 1, 5]]
    p = np.array([lim.power(x) for x in h])
    assert np.all(p <= lim.limit * (1 + 1e-9))
    assert np.mean(p > 0.99 * lim.limit) > 0.05  # the limit acted
    # (the limit bounds the demand's steady power; what the allocator and the thruster
    # dynamics deliver around a small, reversing demand is not bounded by it: that is what
    # supervisor.thrust_bias is for, docs/supervision.md)


@pytest.mark.slow  # three runs of 4 minutes (about 25 s)
def test_run_stopped_in_positioning_and_resumed_equals_the_uninterrupted_run(tmp_path):
    from tests.stopping import stop_and_resume

    sc = _scenario(["output.checkpoint_interval=100"])
    ref = Simulation(sc).run()
    # stopped in positioning (from the mean position since 100 s)
    man, res = stop_and_resume(sc, tmp_path, 150.0)
    a, b = ref.dataset, res.dataset
    sw = [te for te, m in json.loads(a.attrs["events"]) if "-> positioning" in m]
    assert sw and sw[0] < man["time_s"] < sc.duration
    for v in a.data_vars:
        assert np.array_equal(a[v].values, b[v].values, equal_nan=True), v
