"""Thrusters switched on from a scenario file: blocks wired by the engine, fuel in the summary."""

import numpy as np

import posmoor
from posmoor.simulation.scaling import scale_scenario

OV = [
    "waves.spectrum=none",
    "wind.speed=0",
    "current.speed=0",
    "duration=400",
    "mooring={type: linear, natural_periods: {surge: 166.4, sway: 157.6, yaw: 139.2}}",
    "thrusters={method: qp, demand: [5e5, 0, 0, 0, 0, 0], demand_start: 0}",
]


def test_scenario_thrusters_run_and_report_fuel():
    res = posmoor.simulate("default", overrides=OV)
    ds = res.dataset
    for v in ("thrust", "azimuth", "shaft_speed", "power", "tau_thrusters", "tau_demand"):
        assert v in ds, v
    assert ds.thrust.dims == ("time", "thruster") and ds.sizes["thruster"] == 8
    # delivered surge force reaches the open-loop demand
    assert abs(ds.tau_thrusters.sel(dof="surge").values[-1] / 5e5 - 1) < 1e-3
    fuel = res.summary()["fuel"]
    assert fuel and all(np.isfinite(v) for v in fuel.values() if isinstance(v, float))


def test_bad_thruster_failure_named_before_the_run():
    import pytest

    from posmoor.scenario.loader import ScenarioError
    from posmoor.simulation.engine import Simulation

    sc = posmoor.load_scenario(
        "default", OV[:-1] + ["thrusters={failures: [{thruster: 9, time: 10, mode: stopped}]}"]
    )
    with pytest.raises(ScenarioError, match="thruster"):
        Simulation(sc)


def test_model_scale_scenario_with_thrusters_is_froude_similar():
    sc = posmoor.load_scenario("default", OV)
    a = posmoor.simulate(sc).dataset
    b = posmoor.simulate(scale_scenario(sc, 0.01)).dataset
    xa = a.eta.sel(dof="surge").values
    xb = b.eta.sel(dof="surge").values * 100
    assert np.max(np.abs(xa - xb)) < 1e-6 * np.max(np.abs(xa)) + 1e-9
