"""Position-reference voting wired before the observer (issue 13): the built-in
``fault-reference`` scenario (DGNSS drift-off with a second DGNSS and a hydroacoustic
reference) at a short duration, the two-reference case and the refusals."""

from __future__ import annotations

import json

import numpy as np
import pytest

from posmoor.errors import ScenarioError
from posmoor.scenario.loader import load_scenario
from posmoor.simulation.engine import Simulation
from tests.stopping import stop_and_resume

T0, RATE = 300.0, 0.05  # drift-off start [s] and speed [m/s]
DRIFT = (
    f"sensors.position.faults=[{{kind: drift, start: {T0}, end: 1e6, "
    "rate: [0.04, 0.03, 0, 0, 0, 0]}]"
)
TWO = (
    "detection.voting.references=[{name: dgnss, kind: dgnss, noise_std: 0.2}, "
    "{name: hpr, kind: hydroacoustic, noise_std: 0.4}]"
)


def _fix_errors(ds):
    t = ds.time.values
    eta, y = ds.eta.values, ds.y_position.values
    fix = np.hypot(y[:, 0] - eta[:, 0], y[:, 1] - eta[:, 1])
    p = ds.eta_hat.values + ds.eta_wf_hat.values
    obs = np.hypot(p[:, 0] - eta[:, 0], p[:, 1] - eta[:, 1])
    return t, fix, obs


@pytest.fixture(scope="module")
def three():
    sc = load_scenario("fault-reference", ["duration=360", DRIFT])
    return Simulation(sc).run().dataset


def test_drift_off_rejected_before_the_position_error_reaches_1_m(three):
    ds = three
    events = json.loads(ds.attrs["events"])
    excl = [(t, m) for t, m in events if m.startswith("exclude")]
    # one exclusion, of DGNSS 1, and none in the fault-free minutes before the drift-off
    assert len(excl) == 1 and "reference 1 (dgnss-1) excluded: drift" in excl[0][1], excl
    t_ex = excl[0][0]
    assert T0 < t_ex and RATE * (t_ex - T0) < 1.0
    t, fix, obs = _fix_errors(ds)
    after = t > t_ex + 1e-9
    assert np.all(ds.reference_weights.values[after, 0] == 0.0)
    assert np.all(ds.references_valid.values[after] == 2.0)
    assert np.all(ds.references_valid.values[(t > 1.0) & (t < T0)] == 3.0)
    # the fix the observer reads is never 1 m off the true position, and neither is the
    # observer's predicted measurement after its start-up
    # (a fix at every sample: a reference between its pings does not blank the voted fix)
    assert np.all(np.isfinite(fix[t > 1.0]))
    assert fix[t > 1.0].max() < 1.0
    assert obs[t > 100.0].max() < 1.0
    # the other DOFs (MRU, gyrocompass) pass through from the primary reference
    np.testing.assert_array_equal(ds.y_position.values[:, 2:], ds.y_position_dgnss.values[:, 2:])


def test_voted_fix_weights_are_inverse_variance(three):
    ds = three
    t = ds.time.values
    w = ds.reference_weights.values[(t > 1.0) & (t < T0)]
    s = np.array([0.2, 0.2, 0.4])
    full = (1 / s**2) / (1 / s**2).sum()  # at a ping: all three
    no_hpr = np.array([0.5, 0.5, 0.0])  # between pings: the DGNSS receivers
    near = [np.allclose(r, full, atol=1e-12) or np.allclose(r, no_hpr, atol=1e-12) for r in w]
    assert all(near)


def test_two_references_detect_the_disagreement_but_keep_both():
    sc = load_scenario(
        "fault-reference", ["duration=340", DRIFT, TWO, "detection.voting.method=weighted"]
    )
    ds = Simulation(sc).run().dataset
    events = json.loads(ds.attrs["events"])
    alarms = [(t, m) for t, m in events if m.startswith("alarm position-reference")]
    assert len(alarms) == 1 and "cannot tell which one drifts" in alarms[0][1]
    assert not [m for _, m in events if m.startswith("exclude")]
    t = ds.time.values
    assert T0 < alarms[0][0] < T0 + 40.0
    assert np.all(ds.references_disagree.values[t > alarms[0][0] + 1e-9] == 1.0)
    assert np.all(ds.references_disagree.values[t < T0] == 0.0)


def test_voting_with_a_single_reference_is_refused():
    with pytest.raises(ScenarioError, match=r"references.*at least two"):
        load_scenario(
            "fault-reference",
            ["detection.voting.references=[{name: dgnss, kind: dgnss, noise_std: 0.15}]"],
        )


def test_voting_on_a_reference_the_rig_does_not_have_is_refused():
    sc = load_scenario("fault-reference", ["duration=10", "sensors.hydroacoustic.enabled=false"])
    with pytest.raises(
        ScenarioError,
        match=r"references\[2\]\.kind = 'hydroacoustic' needs "
        r"sensors\.hydroacoustic\.enabled: true",
    ):
        Simulation(sc)


def test_resume_across_the_exclusion_and_a_monitored_trip(tmp_path):
    """The fault-detection blocks' STATE crosses a checkpoint: a run stopped after the
    DGNSS exclusion and the thruster alarm and resumed equals the uninterrupted run."""

    sc = load_scenario(
        "fault-reference",
        [
            "duration=400",
            "output.checkpoint_interval=100",
            DRIFT,
            "detection.thruster_monitor={}",
            "detection.gyro_monitor={noise_std: [1.0e-4], sample_time: 2.0}",
            "thrusters.failures=[{thruster: 2, time: 320, mode: stopped, detected_by: monitor}]",
        ],
    )
    ref = Simulation(sc).run()
    man, res = stop_and_resume(sc, tmp_path, 340.0)
    assert 330.0 < man["time_s"] < 400.0
    a, b = ref.dataset, res.dataset
    for v in a.data_vars:
        assert np.array_equal(a[v].values, b[v].values, equal_nan=True), v
    assert a.attrs["events"] == b.attrs["events"]
    texts = json.loads(a.attrs["events"])
    assert any("thruster 2 failed: shaft speed" in m for _, m in texts)
    assert any("dgnss-1) excluded: drift" in m for _, m in texts)
