"""Redundant rate gyros (p, q, r) voted before every consumer (issue 13): the built-in
``fault-rate-gyro`` at a short duration, the replay of the sensors and the voter alone, each
fault kind, the loss of every unit, and the refusals."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from posmoor.errors import ScenarioError
from posmoor.scenario.loader import load_scenario
from posmoor.simulation.engine import Simulation
from posmoor.supervision.cusum import design_threshold
from posmoor.supervision.rate_gyros import replay
from tests.equality import assert_same_results
from tests.stopping import stop_and_resume

T0, RATE = 60.0, 1.0e-4  # roll-rate drift onset [s] and rate [rad/s^2] of the short runs
DRIFT = (
    f"sensors.gyro.faults=[{{unit: 1, kind: drift, start: {T0}, end: 1e6, "
    f"rate: [0, 0, 0, {RATE}, 0, 0]}}]"
)
SHORT = ["duration=100", "output.interval=0.2", DRIFT]


def _exclusions(events):
    return [(t, m) for t, m in events if m.startswith("exclude")]


@pytest.fixture(scope="module")
def drift():
    return Simulation(load_scenario("fault-rate-gyro", SHORT)).run().dataset


def test_drifting_unit_isolated_and_dropped_from_the_consumers(drift):
    ds = drift
    excl = _exclusions(json.loads(ds.attrs["events"]))
    assert len(excl) == 1 and "reference 1 (rate-gyro-1) excluded: drift" in excl[0][1], excl
    t_ex = excl[0][0]
    # detected once the drift is past the CUSUM's reference value (k sigma_pair = 2.1e-4
    # rad/s, below which the design needs 10 years) and before it reaches 5e-4 rad/s
    # (the pitch rate's std in this sea is about 6e-4 rad/s)
    err = RATE * (t_ex - T0)
    assert 1.0 * math.sqrt(2.0) * 1.5e-4 < err < 5.0e-4, err
    t = ds.time.values
    units, y = ds.y_gyro_units.values[:, :, 3:], ds.y_gyro.values[:, 3:]
    before, after = t < t_ex - 1e-9, t > t_ex + 1e-9
    # what every consumer reads: the median of three, then the mean of units 2 and 3
    np.testing.assert_array_equal(y[before], np.median(units[before], axis=1))
    np.testing.assert_array_equal(y[after], units[after, 1:].mean(axis=1))
    acc = ds.rate_gyro_accepted.values
    assert np.all(acc[before] == 1.0) and np.all(acc[after] == [0.0, 1.0, 1.0])
    # the roll-pitch damping's rate error after the exclusion: two healthy units' noise
    # (1e-4 / sqrt(2) rad/s std, 6 sigma) and bias, not the drift (4e-3 rad/s by the end)
    nu = ds.nu.values[:, 3:]
    assert np.abs(y[after] - nu[after]).max() < 6.0 * 1e-4 / math.sqrt(2.0) + 5e-5
    assert units[-1, 0, 0] - nu[-1, 0] > 3.5e-3


def test_replay_is_the_closed_loop_to_the_bit(drift):
    """The sensors and the voter alone, on the run's recorded true motion, give its gyro
    samples, voted rates and events (what the studies' replays rest on). The run's last row
    is its final state, which no block has sampled: the replay stops one sample earlier."""
    ds = drift
    sc = load_scenario("fault-rate-gyro", SHORT)
    t, nu = ds.time.values[:-1], ds.nu.values[:-1]
    r = replay(sc.sensors.gyro, sc.detection.rate_gyro_voting, t, nu, 1)
    np.testing.assert_array_equal(r["units"], ds.y_gyro_units.values[:-1])
    np.testing.assert_array_equal(r["y_gyro"], ds.y_gyro.values[:-1])
    gyro_events = [e for e in json.loads(ds.attrs["events"]) if "rate" in e[1]]
    assert [list(e) for e in r["events"]] == gyro_events


def test_unit_one_alone_is_the_single_gyro():
    """Unit 1 draws the single gyro's streams: count 3 does not move its samples."""
    sc = load_scenario("fault-rate-gyro", ["sensors.gyro.faults=[]"])
    t = np.arange(200) * 0.2
    nu = np.zeros((200, 6))
    nu[:, 3:] = 1e-3 * np.sin(0.6 * t)[:, None]
    from posmoor.sensors.gyro import Gyro
    from posmoor.signals import U_VEL6, Bus, Signal

    g = Gyro(sc.sensors.gyro.model_copy(update={"count": 1}), 0.2, 1)
    bus = Bus({"nu": Signal((6,), ("dof",), U_VEL6, "nu"), **g.outputs})
    g.reset(0.0, bus)
    one = np.empty((200, 6))
    for k in range(200):
        bus["nu"] = nu[k]
        g.update(t[k], bus)
        one[k] = bus["y_gyro"]
    r = replay(sc.sensors.gyro, sc.detection.rate_gyro_voting, t, nu, 1)
    np.testing.assert_array_equal(r["units"][:, 0], one)
    assert not np.array_equal(r["units"][:, 1], one)


def _case(faults: str, overrides=(), n=3000, seed=2):
    """Replay on a synthetic motion (wave-frequency p, q, r) with these fault windows."""
    sc = load_scenario("fault-rate-gyro", [f"sensors.gyro.faults={faults}", *overrides])
    t = np.arange(n) * 0.2
    nu = np.zeros((n, 6))
    nu[:, 3] = 5e-4 * np.sin(0.55 * t)
    nu[:, 4] = 8e-4 * np.sin(0.8 * t + 1.0)
    nu[:, 5] = 2e-4 * np.sin(0.05 * t)
    return replay(sc.sensors.gyro, sc.detection.rate_gyro_voting, t, nu, seed), t


@pytest.mark.parametrize(
    ("spec", "unit", "why"),
    [
        ("kind: jump, offset: [0, 0, 0, 0, 0.02, 0]", 2, "jump of"),  # beyond the jump gate
        ("kind: jump, offset: [0, 0, 0, 0, 0, 1.0e-3]", 3, "drift"),  # small: the CUSUM
        ("kind: freeze", 1, "frozen for"),
        ("kind: dropout", 3, "no output"),
    ],
)
def test_each_fault_kind_excludes_its_unit_and_it_is_readmitted(spec, unit, why):
    faults = f"[{{unit: {unit}, start: 100.0, end: 200.0, {spec}}}]"
    r, t = _case(faults, ["detection.rate_gyro_voting.readmit_time=60"])
    ev = [(tt, m) for tt, m in r["events"] if m.startswith(("exclude", "readmit"))]
    lab = f"reference {unit} (rate-gyro-{unit})"
    assert len(ev) == 2, ev
    (t_ex, m_ex), (t_in, m_in) = ev
    assert lab in m_ex and why in m_ex and 100.0 <= t_ex < 103.0, ev
    # back once consistent (live, within 3 sigma) for readmit_time after the fault's end
    assert lab in m_in and "readmitted" in m_in and 260.0 <= t_in < 265.0, ev
    acc = r["accepted"][:, unit - 1]
    assert np.all(acc[t < t_ex - 1e-9] == 1.0) and np.all(acc[(t > t_ex) & (t < t_in)] == 0.0)


def test_no_unit_left_gives_nan_and_an_alarm():
    faults = "[" + ", ".join(
        f"{{unit: {k}, kind: dropout, start: {50.0 + 10 * k}, end: 1e6}}" for k in (1, 2, 3)
    ) + "]"  # fmt: skip
    r, t = _case(faults, n=600)
    alarms = [(tt, m) for tt, m in r["events"] if m.startswith("alarm")]
    assert len(alarms) == 1 and "roll-pitch damping off" in alarms[0][1]
    assert abs(alarms[0][0] - 80.0) < 1e-9
    assert np.all(np.isnan(r["y_gyro"][t >= 80.0, 3:]))
    assert np.all(np.isfinite(r["y_gyro"][t < 80.0, 3:]))


def test_without_recovery_the_consumers_read_unit_one():
    faults = "[{unit: 1, kind: drift, start: 100.0, end: 1e6, rate: [0, 0, 0, 1.0e-4, 0, 0]}]"
    r, _ = _case(faults, ["detection.rate_gyro_voting.recovery=false"], n=1000)
    np.testing.assert_array_equal(r["y_gyro"][:, 3:], r["units"][:, 0, 3:])
    assert any("reference 1 (rate-gyro-1) excluded: drift" in m for _, m in r["events"])


def test_fault_free_hours_and_the_design_threshold():
    """One fault-free hour: no event, and the CUSUMs stay well below the threshold, which is
    the ARL design of the 10-year target shared by 3 units x 3 rates."""
    r, _ = _case("[]", n=18000, seed=5)
    assert r["events"] == []
    assert r["cusum"].max() < 0.8
    sc = load_scenario("fault-rate-gyro")
    from posmoor.supervision.rate_gyros import rate_gyro_voter

    v = rate_gyro_voter(sc.detection.rate_gyro_voting, 3, 0.2)
    assert v.h == pytest.approx(design_threshold(2.0, 3.15e8 * 9, 0.2, two_sided=True))


def test_resume_is_the_uninterrupted_run(tmp_path):
    sc = load_scenario("fault-rate-gyro", ["duration=40", "output.interval=0.2", DRIFT.replace(
        f"start: {T0}", "start: 10.0")])  # fmt: skip
    full = Simulation(sc).run()
    _, res = stop_and_resume(sc, tmp_path, 18.0)
    assert_same_results(res.dataset, full.dataset)


@pytest.mark.parametrize(
    ("overrides", "field"),
    [
        (["sensors.gyro.count=1"], "sensors.gyro.count = 1"),
        (["sensors.gyro.count=2"], "sensors.gyro.count = 2"),
        (["detection.rate_gyro_voting=null"], "needs detection.rate_gyro_voting"),
        (["detection.rate_gyro_voting.noise_std=5e-5"], "rate_gyro_voting.noise_std = 5e-05"),
        (["sensors.gyro.enabled=false"], "sensors.gyro.enabled"),
    ],
)
def test_bad_configuration_refused_with_the_field(overrides, field):
    sc = load_scenario("fault-rate-gyro", ["duration=10", "sensors.gyro.faults=[]", *overrides])
    with pytest.raises(ScenarioError, match=field.replace(".", r"\.").replace("(", r"\(")):
        Simulation(sc)


@pytest.mark.parametrize(
    ("override", "field"),
    [
        ("sensors.gyro.faults=[{unit: 4, kind: freeze, start: 1.0, end: 2.0}]", "unit = 4"),
        ("detection.rate_gyro_voting.freeze_time=-1", "freeze_time"),
        ("detection.rate_gyro_voting.noise_std=0", "noise_std"),
        ("sensors.gyro.count=0", "count"),
    ],
)
def test_out_of_range_refused_at_load(override, field):
    with pytest.raises((ScenarioError, ValueError), match=field):
        load_scenario("fault-rate-gyro", [override])


@pytest.mark.parametrize("jump", [3.0e-4, 5.0e-4])
def test_bias_jump_delay_is_siegmunds(jump):
    """A bias jump below the jump gate is the CUSUM's: its mean delay over 8 seeds agrees with
    Siegmund's approximation of the design (shift 2, h of the 10-year target) for the change
    jump / sigma_pair, an independent prediction of the same test."""
    from posmoor.supervision.cusum import detection_delay

    faults = f"[{{unit: 2, kind: jump, start: 100.0, end: 1e6, offset: [0, 0, 0, {jump}, 0, 0]}}]"
    got = []
    for seed in range(1, 9):
        r, _ = _case(faults, n=600, seed=seed)
        excl = _exclusions(r["events"])
        assert len(excl) == 1 and "reference 2 (rate-gyro-2)" in excl[0][1]
        got.append(excl[0][0] - 100.0)
    sc = load_scenario("fault-rate-gyro")
    rv = sc.detection.rate_gyro_voting
    h = design_threshold(rv.drift.shift, 3.15e8 * 9, 0.2, two_sided=True)
    want = detection_delay(h, rv.drift.shift, jump / (math.sqrt(2.0) * rv.noise_std), 0.2)
    assert np.mean(got) == pytest.approx(want, rel=0.25), (got, want)


def test_no_unit_left_in_closed_loop_turns_the_damping_off():
    """All three units drop out: the roll-pitch damping, which reads the gyros, gets no rate
    and its demand is zero (not a stale or faulty rate), with the alarm."""
    faults = "[" + ", ".join(
        f"{{unit: {k}, kind: dropout, start: 20.0, end: 1e6}}" for k in (1, 2, 3)
    ) + "]"  # fmt: skip
    sc = load_scenario("fault-rate-gyro", ["duration=40", f"sensors.gyro.faults={faults}"])
    ds = Simulation(sc).run().dataset
    alarms = [m for _, m in json.loads(ds.attrs["events"]) if m.startswith("alarm rate-gyro")]
    assert len(alarms) == 1 and "roll-pitch damping off" in alarms[0]
    t, rpd = ds.time.values, ds.tau_rpd.values
    assert np.all(np.isnan(ds.y_gyro.values[t >= 20.0, 3:]))
    assert np.abs(rpd[t < 20.0]).max() > 0.0
    assert np.all(rpd[t >= 21.0] == 0.0)  # from the controller's first sample after it
