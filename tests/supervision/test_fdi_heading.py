"""Redundant gyrocompasses voted for the observer's heading (issue 13): the built-in
``fault-gyro`` (three compasses, one drifts) and two compasses with the rate-aided heading,
at short durations, and the refusals."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from posmoor.errors import ScenarioError
from posmoor.scenario.loader import load_scenario
from posmoor.simulation.engine import Simulation

T0, RATE = 150.0, 1.454e-4  # drift start [s] and rate [rad/s] (0.5 deg/min)
BOUND = math.radians(0.5)  # [rad] the heading error the exclusion must beat


def _drift(unit: int) -> str:
    return (
        f"sensors.gyrocompasses.faults=[{{unit: {unit}, kind: drift, start: {T0}, end: 1e6, "
        f"rate: [0, 0, 0, 0, 0, {RATE}]}}]"
    )


def _exclusions(ds):
    return [(t, m) for t, m in json.loads(ds.attrs["events"]) if m.startswith("exclude")]


@pytest.fixture(scope="module")
def three():
    sc = load_scenario("fault-gyro", ["duration=200", _drift(1)])
    return Simulation(sc).run().dataset


def test_drifting_gyrocompass_excluded_before_half_a_degree(three):
    ds = three
    excl = _exclusions(ds)
    # one exclusion, of compass 1, and none in the fault-free 150 s before the drift
    assert len(excl) == 1 and "reference 1 (gyrocompass-1) excluded: drift" in excl[0][1], excl
    t_ex = excl[0][0]
    assert T0 < t_ex and RATE * (t_ex - T0) < BOUND
    t = ds.time.values
    valid = ds.gyrocompasses_valid.values
    assert np.all(valid[t < t_ex - 1e-9] == 3.0) and np.all(valid[t > t_ex + 1e-9] == 2.0)
    after = t > t_ex + 1e-9
    before = t < t_ex - 1e-9
    w = ds.gyrocompass_weights.values
    np.testing.assert_array_equal(w[after], [[0.0, 0.5, 0.5]] * after.sum())
    # the heading the observer reads: the median of three (one unit at weight 1) ...
    y, psi = ds.y_position.values[:, 5], ds.y_gyrocompass.values
    np.testing.assert_array_equal(y[before], np.median(psi[before], axis=1))
    assert np.all(np.sort(w[before], axis=1) == [0.0, 0.0, 1.0])
    # ... and the mean of the two left after the exclusion
    np.testing.assert_allclose(y[after], psi[after, 1:].mean(axis=1), atol=1e-12)
    # never 0.5 deg off the true heading, nor is the observer's estimate after start-up
    eta = ds.eta.values[:, 5]
    assert np.abs(y - eta)[t > 1.0].max() < 0.2 * BOUND
    p = ds.eta_hat.values[:, 5] + ds.eta_wf_hat.values[:, 5]
    assert np.abs(p - eta)[t > 100.0].max() < BOUND


def test_two_compasses_with_the_rate_aided_heading_isolate_the_drifting_one():
    aid = "detection.heading_voting.rate_aided={time_constant: 600.0, noise_std: 0.005}"
    sc = load_scenario(
        "fault-gyro", ["duration=200", "sensors.gyrocompasses.count=2", _drift(2), aid]
    )
    ds = Simulation(sc).run().dataset
    excl = _exclusions(ds)
    # the drifting compass is the one excluded (compass 2: not the lower-numbered one a tie
    # would pick), before its error reaches 0.5 deg; the rate-aided heading stays in
    assert len(excl) == 1 and "reference 2 (gyrocompass-2) excluded: drift" in excl[0][1], excl
    assert T0 < excl[0][0] and RATE * (excl[0][0] - T0) < BOUND
    t = ds.time.values
    a, eta = ds.heading_rate_aided.values, ds.eta.values[:, 5]
    # the aided heading tracks the true heading well inside its design std
    assert np.abs(a - eta)[t > 1.0].max() < 0.003
    after = t > excl[0][0] + 1e-9
    np.testing.assert_allclose(
        ds.y_position.values[after, 5], ds.y_gyrocompass.values[after, 0], atol=1e-12
    )


def test_frozen_compass_of_two_excluded_by_its_signature():
    aid = "detection.heading_voting.rate_aided={}"
    freeze = f"sensors.gyrocompasses.faults=[{{unit: 1, kind: freeze, start: {T0}, end: 1e6}}]"
    sc = load_scenario("fault-gyro", ["duration=160", "sensors.gyrocompasses.count=2", freeze, aid])
    ds = Simulation(sc).run().dataset
    excl = _exclusions(ds)
    assert len(excl) == 1 and "reference 1 (gyrocompass-1) excluded: frozen" in excl[0][1]
    # its value has not moved since the last fix before the freeze (T0 - 0.4 s): excluded at
    # the first fix at least freeze_time (5 s) after that one
    assert excl[0][0] - (T0 - 0.4) == pytest.approx(5.2, abs=1e-9)


@pytest.mark.parametrize(
    ("overrides", "message"),
    [
        (
            ["sensors.gyrocompasses.count=1"],
            r"sensors\.gyrocompasses\.count = 1: detection\."
            r"heading_voting needs at least two",
        ),
        (
            ["sensors.gyrocompasses.count=2"],
            r"heading_voting\.rate_aided = null with "
            r"sensors\.gyrocompasses\.count = 2",
        ),
        (
            [
                "sensors.gyrocompasses.count=2",
                "sensors.gyrocompasses.faults=[{unit: 3, kind: dropout, start: 0, end: 1}]",
            ],
            r"faults\[0\]\.unit = 3, but count = 2",
        ),
        (
            ["detection.heading_voting=null"],
            r"sensors\.gyrocompasses \(count = 3\) needs "
            r"detection\.heading_voting",
        ),
        (["sensors.gyrocompasses=null"], r"detection\.heading_voting needs gyrocompasses"),
        (
            ["detection.heading_voting.rate_aided={}", "sensors.gyro.enabled=false"],
            r"rate_aided needs the rate gyros \(sensors\.gyro\.enabled: true\)",
        ),
        (
            ["sensors.gyrocompasses.sample_time=1.0"],
            r"sensors\.gyrocompasses\.sample_time = "
            r"1\.0 s differs from sensors\.position\.sample_time = 0\.4 s",
        ),
    ],
)
def test_bad_heading_voting_input_refused_with_the_field(overrides, message):
    with pytest.raises(ScenarioError, match=message):
        Simulation(load_scenario("fault-gyro", ["duration=10", *overrides]))


def test_heading_vote_stopped_and_resumed_equals_the_uninterrupted_run(tmp_path):
    from tests.stopping import stop_and_resume

    # two compasses + the rate-aided heading, drift from 120 s, exclusion after the checkpoint:
    # the CUSUMs, the aided heading and the voted branch cross it
    ov = [
        "duration=170",
        "output.checkpoint_interval=100",
        "sensors.gyrocompasses.count=2",
        "detection.heading_voting.rate_aided={}",
        "sensors.gyrocompasses.faults=[{unit: 2, kind: drift, start: 120, end: 1e6, "
        "rate: [0, 0, 0, 0, 0, 5.8e-4]}]",
    ]
    sc = load_scenario("fault-gyro", ov)
    ref = Simulation(sc).run()
    man, res = stop_and_resume(sc, tmp_path, 130.0)
    a, b = ref.dataset, res.dataset
    for v in a.data_vars:
        assert np.array_equal(a[v].values, b[v].values, equal_nan=True), v
    assert a.attrs["events"] == b.attrs["events"]
    excl = _exclusions(a)
    assert len(excl) == 1 and "(gyrocompass-2)" in excl[0][1]
    assert man["time_s"] < excl[0][0]  # the exclusion came after the resume
