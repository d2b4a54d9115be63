"""Position-reference voting and gyro monitoring: refusals, drift-off rejection before 1 m,
freeze and jump exclusion, median voting, readmission, no false exclusion when healthy."""

import math

import numpy as np
import pytest
from pydantic import ValidationError

from posmoor.supervision.config import GyroMonitorConfig, VotingConfig
from posmoor.supervision.voting import gyro_monitor, position_voter

DGNSS = {"name": "dgnss", "kind": "dgnss", "noise_std": 0.1}
HPR = {"name": "hipap", "kind": "hydroacoustic", "noise_std": 0.5}
LASER = {"name": "laser", "kind": "laser", "noise_std": 0.2}


def test_a_single_reference_cannot_be_voted_on():
    with pytest.raises(ValidationError, match="references: 1 given; voting needs at least two"):
        VotingConfig(references=[DGNSS])
    with pytest.raises(ValidationError, match="method = 'median' needs at least three"):
        VotingConfig(references=[DGNSS, HPR], method="median")
    with pytest.raises(ValidationError, match="names must differ"):
        VotingConfig(references=[DGNSS, DGNSS])
    with pytest.raises(ValidationError, match="noise_std"):
        VotingConfig(references=[DGNSS, dict(HPR, noise_std=0.0)])


def _truth(t):
    """Slow excursion plus wave-frequency motion, [north, east]. [m]"""
    return np.stack(
        [
            5.0 * np.sin(2 * np.pi * t / 120.0) + 1.0 * np.sin(2 * np.pi * t / 10.0),
            3.0 * np.sin(2 * np.pi * t / 150.0) + 0.5 * np.cos(2 * np.pi * t / 9.0),
        ],
        axis=-1,
    )


def _measure(rng, t, specs):
    x = _truth(t)
    return np.stack([x + rng.normal(0.0, s["noise_std"], x.shape) for s in specs], axis=1)


def test_dgnss_drift_off_is_rejected_before_one_metre_with_a_second_reference():
    rng = np.random.default_rng(1)
    t = np.arange(0.0, 4200.0, 1.0)
    y = _measure(rng, t, [DGNSS, HPR])
    pred = _truth(t) + rng.normal(0.0, 0.2, (t.size, 2))  # the observer's prediction
    t0 = 3600.0
    drift = np.clip(t - t0, 0.0, None) * 0.05  # 5 cm/s drift-off towards north-east
    y[:, 0, 0] += drift / math.sqrt(2.0)
    y[:, 0, 1] += drift / math.sqrt(2.0)
    voter = position_voter(VotingConfig(references=[DGNSS, HPR], prediction_std=0.2))
    fused = np.array([voter.step(tk, y[k], pred[k]) for k, tk in enumerate(t)])
    assert [e.component for e in voter.events] == ["reference 1 (dgnss)"]
    e = voter.events[0]
    assert e.time > t0 and "drift" in e.message
    assert drift[t == e.time][0] < 1.0  # rejected before its error reached 1 m
    err = np.linalg.norm(fused - _truth(t), axis=1)
    assert err[t <= e.time].max() < 1.0  # the fused position was never 1 m off meanwhile
    assert voter.weights.tolist() == [0.0, 1.0]  # the hydroacoustic reference carries on


def test_freeze_and_jump_are_excluded():
    rng = np.random.default_rng(2)
    t = np.arange(0.0, 400.0, 1.0)
    y = _measure(rng, t, [DGNSS, HPR, LASER])
    pred = _truth(t)
    y[200:, 0] = y[199, 0]  # DGNSS freezes at 199 s while the rig moves
    y[300:, 2] += np.array([8.0, 0.0])  # the laser jumps 8 m at 300 s
    voter = position_voter(VotingConfig(references=[DGNSS, HPR, LASER]))
    for k, tk in enumerate(t):
        voter.step(tk, y[k], pred[k])
    ev = {e.component: e for e in voter.events}
    assert set(ev) == {"reference 1 (dgnss)", "reference 3 (laser)"}
    # a frozen fix on a moving rig fails the innovation test or the freeze test, in 5 s
    assert 199.0 < ev["reference 1 (dgnss)"].time <= 199.0 + 5.0
    assert "jump" in ev["reference 3 (laser)"].message
    assert ev["reference 3 (laser)"].time == 300.0


def test_a_freeze_on_a_still_rig_is_found_by_the_freeze_test():
    rng = np.random.default_rng(6)
    t = np.arange(0.0, 300.0, 1.0)
    y = rng.normal(0.0, 0.1, (t.size, 2, 2)) * np.array([1.0, 5.0])[None, :, None]
    y[100:, 0] = y[99, 0]  # still within noise of the truth: only the freeze test sees it
    voter = position_voter(VotingConfig(references=[DGNSS, HPR]))
    for k, tk in enumerate(t):
        voter.step(tk, y[k], np.zeros(2))
    assert [e.component for e in voter.events] == ["reference 1 (dgnss)"]
    assert "frozen" in voter.events[0].message
    assert voter.events[0].time == pytest.approx(99.0 + 5.0)


def test_median_voting_of_three_without_a_prediction_and_readmission():
    rng = np.random.default_rng(3)
    t = np.arange(0.0, 1500.0, 1.0)
    specs = [DGNSS, dict(DGNSS, name="dgnss-2"), LASER]
    y = _measure(rng, t, specs)
    bump = np.where((t >= 400.0) & (t < 700.0), 0.02 * (t - 400.0), 0.0)
    bump = np.where((t >= 700.0) & (t < 800.0), 0.0, bump)
    y[:, 1, 1] += bump  # dgnss-2 drifts east, then its correction comes back at 700 s
    voter = position_voter(VotingConfig(references=specs, method="median", readmit_time=60.0))
    for k, tk in enumerate(t):
        voter.step(tk, y[k])  # no prediction at all: the median is the arbiter
    kinds = [(e.kind, e.component) for e in voter.events]
    assert kinds == [("exclude", "reference 2 (dgnss-2)"), ("readmit", "reference 2 (dgnss-2)")]
    assert voter.events[0].values["innovation"] < 1.0
    assert 700.0 + 60.0 <= voter.events[1].time < 700.0 + 70.0
    assert voter.accepted.all()


def test_no_false_exclusion_in_three_healthy_hours():
    rng = np.random.default_rng(4)
    t = np.arange(0.0, 3 * 3600.0, 1.0)
    y = _measure(rng, t, [DGNSS, HPR, LASER])
    pred = _truth(t) + rng.normal(0.0, 0.3, (t.size, 2))
    voter = position_voter(VotingConfig(references=[DGNSS, HPR, LASER]))
    fused = np.array([voter.step(tk, y[k], pred[k]) for k, tk in enumerate(t)])
    assert not voter.events
    # inverse-variance weighting: the fused error std is 1/sqrt(sum 1/sigma^2) = 0.088 m
    sd = np.std(fused - _truth(t), axis=0)
    assert sd == pytest.approx(np.full(2, 1.0 / math.sqrt(100 + 4 + 25)), rel=0.05)


def test_gyro_bias_freeze_and_range_faults():
    rng = np.random.default_rng(5)
    t = np.arange(0.0, 2000.0, 1.0)
    r_true = 0.01 * np.sin(2 * np.pi * t / 300.0)  # yaw rate [rad/s]
    arbiter = r_true + rng.normal(0.0, 0.002, t.size)  # differentiated heading
    g = r_true + rng.normal(0.0, 0.0005, t.size)
    g[t >= 1000.0] += 0.004  # a bias step of 4 mrad/s (0.23 deg/s)
    mon = gyro_monitor(GyroMonitorConfig(noise_std=[0.0005]))
    for k, tk in enumerate(t):
        mon.step(tk, [g[k]], [arbiter[k]])
    assert [e.component for e in mon.events] == ["reference 1 (gyro 1)"]
    assert 1000.0 < mon.events[0].time < 1060.0 and "drift" in mon.events[0].message
    # three gyros vote by median: a frozen one and one out of range are excluded
    g3 = r_true[:, None] + rng.normal(0.0, 0.0005, (t.size, 3))
    g3[500:, 0] = g3[499, 0]
    g3[800, 2] = 0.5  # beyond the 0.2 rad/s a semi-submersible can turn
    mon3 = gyro_monitor(GyroMonitorConfig(noise_std=[0.0005] * 3))
    for k, tk in enumerate(t[:900]):
        mon3.step(tk, g3[k])
    msgs = {}
    for e in mon3.events:
        msgs.setdefault(e.component, e.message)
    assert "frozen" in msgs["reference 1 (gyro 1)"]
    assert "range" in msgs["reference 3 (gyro 3)"] or "jump" in msgs["reference 3 (gyro 3)"]
