"""The thruster monitor wired as a block (issue 13): detection, isolation, removal from the
allocation, in the built-in ``fault-thruster`` scenario at a short duration."""

from __future__ import annotations

import json

import numpy as np
import pytest

from posmoor.errors import ScenarioError
from posmoor.scenario.loader import load_scenario
from posmoor.simulation.engine import Simulation
from posmoor.supervision.fdi import commanded_shaft_speed
from posmoor.thrusters.azimuth import cyberrig1_thrusters

T_FAIL = 200.0


@pytest.fixture(scope="module")
def tripped():
    fail = (
        f"thrusters.failures=[{{thruster: 1, time: {T_FAIL}, mode: stopped, detected_by: monitor}}]"
    )
    sc = load_scenario("fault-thruster", ["duration=400", fail])
    return Simulation(sc).run().dataset


def test_commanded_speed_inverts_the_open_water_thrust():
    th = cyberrig1_thrusters()
    T = np.array([0.3, -0.2, 0.0, 0.9, 0.5, -0.5, 0.1, 0.7]) * th[0].bollard_thrust_forward
    n = commanded_shaft_speed(T, th)
    # eq. 2.29a: T = K_T rho D^4 |n| n (K_T forward or reverse by the sign)
    for i, t in enumerate(th):
        kt = t.kt_forward if T[i] >= 0 else t.kt_reverse
        assert kt * t.rho * t.diameter**4 * abs(n[i]) * n[i] == pytest.approx(T[i], rel=1e-12)


def test_trip_isolated_within_5_s_and_removed_from_allocation(tripped):
    ds = tripped
    events = json.loads(ds.attrs["events"])
    alarms = [(t, m) for t, m in events if m.startswith("alarm thruster")]
    # exactly one alarm, for thruster 1, on its shaft speed, within 5 s of the trip
    assert len(alarms) == 1, alarms
    t_alarm, msg = alarms[0]
    assert "thruster 1 failed: shaft speed" in msg
    assert 0.0 < t_alarm - T_FAIL <= 5.0
    removed = [t for t, m in events if "detected failed by the monitor: removed" in m]
    assert len(removed) == 1 and 0.0 < removed[0] - t_alarm <= 1.0 + 1e-9
    t = ds.time.values
    mask = ds.thrusters_failed_mask.values
    assert np.all(mask[t < t_alarm - 1e-9] == 0.0)
    assert np.all(mask[t >= t_alarm + 1e-9, 0] == 1.0) and np.all(mask[t > t_alarm, 1:] == 0.0)
    # after removal the allocation gives it no thrust, and the others meet the demand
    after = t >= removed[0] + 1e-9
    assert np.all(ds.thrust_cmd.values[after, 0] == 0.0)
    assert np.abs(ds.thrust_cmd.values[after, 1:]).max() > 0.0
    # (on average: right after the removal the azimuths slew to the new solution)
    assert ds.allocation_shortfall.values[after].mean() < 0.05
    # the rig holds: the offset after the trip stays within 1.5 x the largest before it
    # (and well inside a 5 % of water depth watch circle, 10 m)
    off = np.hypot(ds.eta.values[:, 0], ds.eta.values[:, 1])
    before = off[(t > 50.0) & (t < T_FAIL)].max()
    assert off[t >= T_FAIL].max() < max(1.5 * before, 5.0) and off.max() < 10.0


def test_healthy_thrusters_stay_far_inside_the_tolerance(tripped):
    ds = tripped
    t = ds.time.values
    e = ds.thruster_speed_error.values
    tol = load_scenario("fault-thruster").detection.thruster_monitor.speed_tolerance
    # the drive model (speed ramp, 1 s) fits a healthy shaft within a quarter of the tolerance
    assert e[(t > 20.0) & (t < T_FAIL)].max() < 0.25 * tol
    assert e[t > T_FAIL, 1:].max() < 0.25 * tol


def test_monitor_detection_needs_a_monitor():
    sc = load_scenario(
        "fault-thruster",
        ["duration=10", "detection.thruster_monitor=null"],
    )
    with pytest.raises(ScenarioError, match=r"failures\[0\]\.detected_by = 'monitor'"):
        Simulation(sc)
