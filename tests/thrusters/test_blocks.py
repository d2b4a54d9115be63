"""Allocation and thruster blocks on a bare bus (no plant), the capability LP and fuel."""

from __future__ import annotations

import math

import numpy as np
import pytest
import xarray as xr
import yaml

from posmoor.scenario.loader import load_scenario
from posmoor.signals import open_bus
from posmoor.thrusters.allocation import configuration_matrix
from posmoor.thrusters.azimuth import ThrusterData, cyberrig1_thrusters, wrap_pi
from posmoor.thrusters.blocks import (
    AllocationBlock,
    build_blocks,
    fuel_summary,
    thruster_load,
)
from posmoor.thrusters.capability import capability_envelope, max_force
from posmoor.thrusters.config import ThrustersConfig
from posmoor.thrusters.power import fuel_rate

SC = load_scenario("default", ["waves.spectrum=none", "wind.speed=0", "current.speed=0"])


def _loop(config: ThrustersConfig, t_end: float, t0: float = 0.0):
    al, th = build_blocks(config, SC)
    bus = open_bus([al, th])
    al.reset(t0, bus)
    th.reset(t0, bus)
    ts = config.allocation_sample_time
    history = []
    for k in range(int(round((t_end - t0) / ts)) + 1):
        t = t0 + k * ts
        al.update(t, bus)
        th.update(t, bus)
        history.append({key: np.copy(bus[key]) for key in al.outputs | th.outputs})
    return al, th, bus, history


def test_thruster_load_is_the_configuration_matrix_times_thrust() -> None:
    rng = np.random.default_rng(3)
    pos = np.array([t.position for t in cyberrig1_thrusters()])
    for _ in range(5):
        a, f = rng.uniform(-np.pi, np.pi, 8), rng.uniform(-4e5, 5e5, 8)
        np.testing.assert_allclose(
            thruster_load(a, f, pos), configuration_matrix(a, pos) @ f, rtol=1e-12, atol=1e-6
        )


def test_open_loop_demand_steps_and_ramps() -> None:
    cfg = ThrustersConfig(demand=[1e6, 0, 0, 0, 0, 2e7], demand_start=10.0, demand_ramp=20.0)
    al = AllocationBlock(cfg, cyberrig1_thrusters())
    np.testing.assert_array_equal(al.open_loop_demand(9.0), np.zeros(6))
    np.testing.assert_allclose(al.open_loop_demand(20.0), [5e5, 0, 0, 0, 0, 1e7])
    np.testing.assert_allclose(al.open_loop_demand(100.0), [1e6, 0, 0, 0, 0, 2e7])


@pytest.mark.parametrize("method", ["qp", "pseudo-inverse"])
def test_blocks_deliver_the_demand_and_tau_is_t_alpha_f(method: str) -> None:
    demand = [8e5, -3e5, 0, 0, 0, 1.5e7]
    cfg = ThrustersConfig(method=method, demand=demand)
    _, _, bus, hist = _loop(cfg, 60.0)
    np.testing.assert_allclose(
        bus["tau_thrusters"][[0, 1, 5]], np.array(demand)[[0, 1, 5]], rtol=2e-3, atol=2e3
    )
    pos = np.array([t.position for t in cyberrig1_thrusters()])
    for h in hist:
        np.testing.assert_allclose(
            configuration_matrix(h["azimuth"], pos) @ h["thrust"],
            h["tau_thrusters"],
            rtol=1e-12,
            atol=1e-3,
        )
    np.testing.assert_allclose(bus["allocation_residual"], 0.0, atol=1.0)
    np.testing.assert_array_equal(bus["tau_demand"], demand)


def test_a_controller_demand_takes_precedence_over_the_open_loop_one() -> None:
    cfg = ThrustersConfig(demand=[1e6, 0, 0, 0, 0, 0])
    al, th = build_blocks(cfg, SC, open_loop=False)  # a controller in the diagram
    assert "tau_demand" in al.inputs and "tau_demand" not in al.outputs
    ctrl = np.array([0.0, 4e5, 0, 0, 0, 0])
    bus = open_bus([al, th], tau_demand=ctrl)
    al.reset(0.0, bus)
    th.reset(0.0, bus)
    for k in range(40):
        al.update(float(k), bus)
        th.update(float(k), bus)
    np.testing.assert_array_equal(bus["tau_demand"], ctrl)
    assert bus["tau_thrusters"][1] == pytest.approx(4e5, rel=2e-3)
    assert abs(bus["tau_thrusters"][0]) < 1e3


def test_five_dof_allocation_meets_a_consistent_roll_pitch_demand() -> None:
    # equal-depth thrusters: roll = -23 sway, pitch = +23 surge are the only attainable pairs
    fx, fy = 6e5, 2e5
    cfg = ThrustersConfig(dofs=5, demand=[fx, fy, 0, -23 * fy, 23 * fx, 0])
    _, _, bus, _ = _loop(cfg, 60.0)
    np.testing.assert_allclose(
        bus["tau_thrusters"], [fx, fy, 0, -23 * fy, 23 * fx, 0], rtol=2e-3, atol=3e4
    )


def test_frozen_and_thrust_loss_failures_are_injected_and_noticed() -> None:
    cfg = ThrustersConfig(
        demand=[1.2e6, 0, 0, 0, 0, 0],
        failures=[
            {"thruster": 3, "time": 20.0, "mode": "frozen"},
            {
                "thruster": 6,
                "time": 20.0,
                "mode": "thrust_loss",
                "fraction": 0.5,
                "detection_delay": 5.0,
            },
        ],
    )
    al, th, bus, hist = _loop(cfg, 120.0)
    frozen_at = hist[20]["azimuth"][2]
    assert all(h["azimuth"][2] == frozen_at for h in hist[20:])
    texts = [e for _, e in bus.events]
    assert any("thruster 3 failed (frozen)" in e for e in texts)
    assert any("thruster 6 failed (thrust_loss): 50 %" in e for e in texts)
    # noticed at the first allocation after the thruster block injected it
    assert [t for t, e in bus.events if e.startswith("allocation: failure of thruster 3")] == [21.0]
    assert any(t == 25.0 and "thruster 6" in e for t, e in bus.events)
    assert th.bank.thrust_factor[5] == 0.5 and al.allocator._fail.factor[5] == 0.5
    # redistributed: the demand is met again
    assert bus["tau_thrusters"][0] == pytest.approx(1.2e6, rel=2e-3)
    assert abs(bus["tau_thrusters"][5]) < 2e4


def test_capability_lp_against_hand_solutions() -> None:
    cap = ThrusterData(position=(0, 0, 0)).thrust_capacity
    two = [ThrusterData(position=(0.0, 10.0, 5.0)), ThrusterData(position=(0.0, -10.0, 5.0))]
    # polygon vertices lie on the disc at 0 deg: two thrusters give exactly 2 c forward
    assert max_force(two, 0.0) == pytest.approx(2 * cap, rel=1e-9)
    # one side thruster alone: a surge force at y = 10 m would yaw the rig, so none is possible
    assert max_force(two, 0.0, working=[True, False]) == pytest.approx(0.0, abs=1e-6 * cap)
    # ... but a sway force at x = 0 makes no yaw moment
    assert max_force(two, math.pi / 2, working=[True, False]) == pytest.approx(cap, rel=1e-9)
    env = capability_envelope(cyberrig1_thrusters(), n_directions=8, n_polygon=64)
    inner = math.cos(math.pi / 64)
    assert np.all(env.intact <= 8 * cap * (1 + 1e-9))
    assert np.all(env.intact >= 8 * cap * inner * (1 - 1e-9))
    assert np.all(env.worst <= 7 * cap * (1 + 1e-9)) and np.all(env.worst > 0.5 * env.intact)
    np.testing.assert_array_equal(env.worst, env.failed.min(axis=0))


def _power_dataset(power: np.ndarray, scale: float, rho: float) -> xr.Dataset:
    t = np.arange(power.shape[0]) * 1.0
    ds = xr.Dataset({"power": (("time", "thruster"), power)}, coords={"time": t})
    ds.attrs["scenario"] = yaml.safe_dump({"scale": scale, "water_density": rho})
    return ds


def test_fuel_summary_matches_the_fuel_model_and_scales_model_runs() -> None:
    cfg = ThrustersConfig()
    pp = cfg.power_plant
    p = np.full((101, 8), 1.5e6)
    p[:, 0] = -2e5  # a braking shaft does not feed the plant
    s = fuel_summary(_power_dataset(p, 1.0, 1025.0), cfg)
    total = 7 * 1.5e6
    ref = fuel_rate(total + pp.hotel_load * pp.efficiency, pp.generators, pp.rating, pp.efficiency)
    assert s["mean_power_W"] == pytest.approx(total)
    assert s["fuel_tonnes_per_day"] == pytest.approx(float(ref.tonnes_per_day))
    assert s["fuel_tonnes"] == pytest.approx(float(ref.kg_per_s) * 100.0 / 1e3)
    # the same run at 1:100 in fresh water gives the same full-scale fuel
    to_model = (1000.0 / 1025.0) * 0.01**3.5
    m = fuel_summary(
        _power_dataset(p * to_model, 100.0, 1000.0).assign_coords(time=np.arange(101) * 0.1), cfg
    )
    assert m["mean_power_full_scale_W"] == pytest.approx(total, rel=1e-12)
    assert m["fuel_tonnes_per_day"] == pytest.approx(s["fuel_tonnes_per_day"], rel=1e-12)
    assert m["fuel_tonnes"] == pytest.approx(s["fuel_tonnes"], rel=1e-12)


def test_sector_reversal_on_the_bare_bus_goes_the_long_way() -> None:
    # thruster 1 points forward; a sector over starboard forces a reversal through port
    cfg = ThrustersConfig(
        demand=[-1.0e6, 0, 0, 0, 0, 0],
        forbidden_sectors=[{"thruster": 1, "start_deg": 20.0, "end_deg": 160.0}],
    )
    _, _, _, hist = _loop(cfg, 60.0)
    a1 = np.array([h["azimuth"][0] for h in hist])
    lo, length = math.radians(20.0), math.radians(140.0)
    assert np.all(
        ((a1 - lo) % (2 * math.pi) <= 1e-12) | ((a1 - lo) % (2 * math.pi) >= length - 1e-12)
    )
    assert np.all(a1 <= 1e-12)  # through port (negative angles) only
    assert abs(wrap_pi(a1[-1] - math.pi)) < math.radians(10.0)
