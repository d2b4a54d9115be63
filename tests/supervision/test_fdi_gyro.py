"""The gyro monitor wired as a block (issue 13): the gyro's yaw rate against the rate from the
differentiated heading, in thesis-study at a short duration."""

from __future__ import annotations

import json

import numpy as np
import pytest

from posmoor.errors import ScenarioError
from posmoor.scenario.loader import load_scenario
from posmoor.simulation.engine import Simulation

MONITOR = "detection={gyro_monitor: {noise_std: [1.0e-4], sample_time: 2.0, readmit_time: 600}}"
T0 = 200.0


def test_gyro_bias_step_excluded_and_none_before():
    bias = (
        f"sensors.gyro.faults=[{{kind: jump, start: {T0}, end: 1.0e6, "
        "offset: [0, 0, 0, 0, 0, 0.004]}]"
    )
    sc = load_scenario("thesis-study", ["duration=300", MONITOR, bias])
    ds = Simulation(sc).run().dataset
    events = json.loads(ds.attrs["events"])
    gyro = [(t, m) for t, m in events if m.startswith(("exclude gyro", "readmit gyro"))]
    # a 4 mrad/s bias (2 sigma of the differentiated-heading arbiter): one exclusion, within
    # 60 s, and no alarm in the 200 fault-free seconds before it
    assert len(gyro) == 1 and "gyro 1) excluded: drift" in gyro[0][1], gyro
    assert 0.0 < gyro[0][0] - T0 < 60.0
    t = ds.time.values
    assert np.all(ds.gyros_valid.values[t < T0] == 1.0)
    assert np.all(ds.gyros_valid.values[t > gyro[0][0] + 1e-9] == 0.0)
    assert np.all(np.isnan(ds.yaw_rate_voted.values[t > gyro[0][0] + 1e-9]))
    # while accepted, the voted rate is the gyro's own (at the monitor's samples)
    k = (t > 10.0) & (t < T0) & np.isclose(t % 2.0, 0.0)
    np.testing.assert_allclose(ds.yaw_rate_voted.values[k], ds.y_gyro.values[k, 5], rtol=1e-12)


def test_gyro_monitor_sample_time_must_fit_the_sensors():
    sc = load_scenario(
        "thesis-study",
        ["duration=10", "detection={gyro_monitor: {noise_std: [1.0e-4], sample_time: 1.0}}"],
    )
    with pytest.raises(
        ScenarioError,
        match=r"gyro_monitor\.sample_time = 1\.0 s is not a whole "
        r"multiple of sensors\.position\.sample_time = 0\.4 s",
    ):
        Simulation(sc)
