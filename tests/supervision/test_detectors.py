"""Fault detectors: line break from load cells (posmoor catenary run and synthetic records),
line break from the observer bias against the mooring model, failed thrusters."""

import math

import numpy as np
import pytest
from pydantic import ValidationError

from posmoor.mooring.layouts import load_layout
from posmoor.supervision.config import (
    ResidualLineBreakConfig,
    TensionLineBreakConfig,
    ThrusterMonitorConfig,
)
from posmoor.supervision.detectors import (
    ResidualLineBreakDetector,
    TensionLineBreakDetector,
    ThrusterMonitor,
)

# -- load cells ------------------------------------------------------------------------------


def _ar1(rng, n, dt, tau, std):
    """Gauss-Markov (AR(1)) record with correlation time tau. [same units as std]"""
    a = math.exp(-dt / tau)
    e = rng.standard_normal(n) * std * math.sqrt(1.0 - a * a)
    x = np.empty(n)
    x[0] = std * rng.standard_normal()
    for k in range(1, n):
        x[k] = a * x[k - 1] + e[k]
    return x


def test_tension_collapse_no_false_alarm_in_24_hours_then_breaks_found_within_2_s():
    rng = np.random.default_rng(1)
    dt, n_lines = 1.0, 8
    n = int(86400 / dt)
    mean = np.linspace(1.0e6, 1.6e6, n_lines)  # [N]
    # harsh weather: slow-drift tension std 15 % of the mean (the posmoor Hs 10 m storm on
    # the north-sea spread: 9-12 %), correlation time 60 s
    T = mean + np.stack([_ar1(rng, n, dt, 60.0, 0.15 * m) for m in mean], axis=1)
    det = TensionLineBreakDetector(TensionLineBreakConfig(), n_lines)
    for k in range(n):
        det.step(k * dt, T[k])
    assert not det.broken.any() and not det.events
    # now every line breaks in turn (one detector per break), load cell noise 20 kN
    delays = []
    for line in range(n_lines):
        det = TensionLineBreakDetector(TensionLineBreakConfig(), n_lines)
        t_break = 600.0
        for k in range(int(700 / dt)):
            t = k * dt
            x = T[k].copy()
            if t >= t_break:
                x[line] = 2.0e4 * abs(rng.standard_normal())  # fairlead break: noise only
            det.step(t, x)
        assert np.flatnonzero(det.broken).tolist() == [line]
        delays.append(det.events[0].time - t_break)
        assert det.events[0].component == f"line {line + 1}"
    assert max(delays) <= 0.5 + dt  # confirm_time + one sample: the 2 s target with margin


@pytest.mark.slow
def test_tension_collapse_on_a_posmoor_catenary_run():
    """Line 1 of the north-sea spread breaks at 300 s in the line-break storm (Hs 10 m)."""
    import posmoor

    sc = posmoor.load_scenario("line-break", ["mooring.failures=[{line: 1, time: 300}]"])
    ds = posmoor.simulate(sc, duration=600.0, seed=2).dataset
    t = ds.time.values
    T = ds.line_tension_fairlead.values
    noise = np.random.default_rng(0).normal(0.0, 2.0e4, T.shape)  # load cell noise [N]
    det = TensionLineBreakDetector(TensionLineBreakConfig(), T.shape[1])
    for k in range(t.size):
        det.step(float(t[k]), T[k] + noise[k])
    assert [e.component for e in det.events] == ["line 1"]
    assert 0.0 <= det.events[0].time - 300.0 <= 2.0


def test_model_tension_reference_catches_a_break_the_slow_mean_would_follow():
    det = TensionLineBreakDetector(TensionLineBreakConfig(confirm_time=1.0), 2)
    expected = np.array([1.2e6, 1.2e6])
    for k in range(100):
        t = 0.1 * k
        meas = np.array([1.2e6, 2.0e5 if t >= 5.0 else 1.2e6])  # break low on line 2
        det.step(t, meas, expected)
    assert det.broken.tolist() == [False, True]
    assert det.events[0].time == pytest.approx(6.0)
    assert det.events[0].values["ratio"] == pytest.approx(2.0e5 / 1.2e6)


# -- observer bias against the mooring model -------------------------------------------------


@pytest.fixture(scope="module")
def spread():
    ms = load_layout("north-sea")
    eta = np.array([-8.0, 0.0, 0.0, 0.0, 0.0, 0.0])  # offset south under a northern storm
    f = []
    for i in range(ms.n_lines):
        one = np.zeros(ms.n_lines, dtype=bool)
        one[i] = True
        f.append(ms.force(eta, active=one)[[0, 1, 5]])
    return np.array(f)


def _bias_record(rng, f, line, n, ts, t_break, sigma, tau_obs=20.0):
    env = np.array([-3.0e6, 2.0e5, 1.0e6])  # mean environmental load [N, N, N m]
    b = env + rng.standard_normal((n, 3)) * sigma
    if line is not None:
        t = np.arange(n) * ts
        lag = np.clip(1.0 - np.exp(-(t - t_break) / tau_obs), 0.0, None)
        b -= lag[:, None] * f[line]  # the observer's bias takes the lost line's load
    return b


def test_residual_detector_no_false_alarm_in_24_hours(spread):
    cfg = ResidualLineBreakConfig(noise_std=[3.0e5, 3.0e5, 3.0e7])
    rng = np.random.default_rng(2)
    for _ in range(2):
        det = ResidualLineBreakDetector(cfg, spread)
        b = _bias_record(rng, spread, None, 43200, cfg.sample_time, 0.0, cfg.noise_std)
        for k in range(b.shape[0]):
            det.step(k * cfg.sample_time, b[k], spread)
        assert not det.events


def test_residual_detector_detects_every_line_within_60_s_and_isolates_it(spread):
    """32 breaks (8 lines x 4 seeds), residual std 0.3 MN / 30 MN m, observer lag 20 s."""
    cfg = ResidualLineBreakConfig(noise_std=[3.0e5, 3.0e5, 3.0e7])
    rng = np.random.default_rng(3)
    detect, right = [], 0
    t_break, n = 1200.0, 800
    for _ in range(4):
        for line in range(spread.shape[0]):
            det = ResidualLineBreakDetector(cfg, spread)
            b = _bias_record(rng, spread, line, n, cfg.sample_time, t_break, cfg.noise_std)
            for k in range(n):
                det.step(k * cfg.sample_time, b[k], spread)
            kinds = [e.kind for e in det.events]
            assert kinds == ["detection", "alarm"]  # detected, then isolated
            assert det.events[0].time == det.events[1].values["detected_at"]
            e = det.events[1]
            detect.append(e.values["detected_at"] - t_break)
            assert e.time - e.values["detected_at"] <= cfg.isolation_time
            if e.component == f"line {line + 1}":
                right += 1
            else:  # a wrong isolation is flagged, and names the true line as the other one
                assert e.values["ambiguous"] == 1.0 and e.values["runner_up"] == line + 1
    detect = np.array(detect)
    assert np.all(detect > 0.0) and np.all(detect <= 60.0)
    assert right >= 0.8 * len(detect)
    # Siegmund's mean delay plus the observer's 20 s lag covers the median seen
    assert np.median(detect) < np.median(det.expected_delay) + 2.0 * 20.0


def test_residual_detector_isolates_a_second_break_with_the_first_line_out_of_its_model(spread):
    """After line 1 is isolated, the model's load of it is zero (its signature d_1 = 0, so
    q_1 = 0): the GLR ranking leaves it out without dividing by zero (no RuntimeWarning), and
    a later break of line 5 is detected and isolated on the remaining lines."""
    import warnings

    cfg = ResidualLineBreakConfig(noise_std=[3.0e5, 3.0e5, 3.0e7])
    rng = np.random.default_rng(5)
    ts, n, t1, t2 = cfg.sample_time, 1500, 600.0, 1800.0
    b = _bias_record(rng, spread, 0, n, ts, t1, cfg.noise_std)
    t = np.arange(n) * ts
    b -= np.clip(1.0 - np.exp(-(t - t2) / 20.0), 0.0, None)[:, None] * spread[4]
    det = ResidualLineBreakDetector(cfg, spread)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # a 0/0 in the ranking would raise here
        for k in range(n):
            forces = np.where(det.broken[:, None], 0.0, spread)  # the model without line 1
            det.step(t[k], b[k], forces)
    assert [e.kind for e in det.events] == ["detection", "alarm", "detection", "alarm"]
    assert det.events[1].component == "line 1" and t1 < det.events[0].time < t1 + 60.0
    assert det.events[3].component != "line 1" and t2 < det.events[2].time < t2 + 60.0
    assert det.broken[0] and det.broken.sum() == 2


# -- thrusters -------------------------------------------------------------------------------


def _shafts(rng, n_thr, dt, steps, trip=None, freeze=None, t_fault=None):
    """First-order shafts and rate-limited azimuths following smooth random commands."""
    t = np.arange(steps) * dt
    n_cmd = 1.5 + 0.5 * np.sin(2 * np.pi * t[:, None] / 300.0 + np.arange(n_thr))
    a_cmd = np.radians(60.0) * np.sin(2 * np.pi * t[:, None] / 200.0 + np.arange(n_thr))
    if t_fault is not None:
        a_cmd[t >= t_fault] += math.radians(45.0)  # allocation turns the thrusters then
    n = np.empty_like(n_cmd)
    a = np.empty_like(a_cmd)
    n[0], a[0] = n_cmd[0], a_cmd[0]
    rate = math.radians(10.0) * dt
    for k in range(1, steps):
        n[k] = n[k - 1] + (1.0 - math.exp(-dt / 2.0)) * (n_cmd[k] - n[k - 1])
        a[k] = a[k - 1] + np.clip(a_cmd[k] - a[k - 1], -rate, rate)
        if t_fault is not None and t[k] >= t_fault:
            if trip is not None:  # the drive trips: the shaft runs down (5 s)
                n[k, trip] = n[k - 1, trip] * math.exp(-dt / 5.0)
            if freeze is not None:
                a[k, freeze] = a[k - 1, freeze]
    n_meas = n + rng.normal(0.0, 0.02, n.shape)  # [rev/s]
    a_meas = a + rng.normal(0.0, math.radians(0.5), a.shape)
    return t, n_cmd, n_meas, a_cmd, a_meas


def test_thruster_monitor_quiet_on_healthy_drives_and_isolates_failures_within_5_s():
    rng = np.random.default_rng(4)
    n_thr, dt = 8, 0.2
    cfg = ThrusterMonitorConfig()
    nmax = np.full(n_thr, 2.5)
    t, nc, nm, ac, am = _shafts(rng, n_thr, dt, int(3600 / dt))
    mon = ThrusterMonitor(cfg, nmax)
    for k in range(t.size):
        mon.step(t[k], nc[k], nm[k], ac[k], am[k])
    assert not mon.events  # one healthy hour
    for trip, freeze, what in ((4, None, "shaft speed"), (None, 2, "azimuth")):
        t, nc, nm, ac, am = _shafts(rng, n_thr, dt, int(400 / dt), trip, freeze, 300.0)
        mon = ThrusterMonitor(cfg, nmax)
        for k in range(t.size):
            mon.step(t[k], nc[k], nm[k], ac[k], am[k])
        bad = trip if trip is not None else freeze
        assert [e.component for e in mon.events] == [f"thruster {bad + 1}"]
        assert what in mon.events[0].values["quantity"]
        assert mon.events[0].time - 300.0 < 5.0


def test_bad_construction_is_refused_with_the_argument():
    with pytest.raises(ValueError, match="n_lines = 0"):
        TensionLineBreakDetector(TensionLineBreakConfig(), 0)
    with pytest.raises(ValueError, match=r"line_forces0 has shape \(8,\)"):
        ResidualLineBreakDetector(ResidualLineBreakConfig(), np.ones(8))
    f = np.ones((3, 3))
    f[1] = 0.0
    with pytest.raises(ValueError, match=r"line\(s\) 2 carry no load"):
        ResidualLineBreakDetector(ResidualLineBreakConfig(), f)
    with pytest.raises(ValueError, match="n_max"):
        ThrusterMonitor(ThrusterMonitorConfig(), np.array([2.5, 0.0]))
    with pytest.raises(ValueError, match="thrust_max"):
        ThrusterMonitor(ThrusterMonitorConfig(), np.array([2.5, 2.5]), np.array([1e5]))
    with pytest.raises(ValidationError, match="collapse_ratio"):
        TensionLineBreakConfig(collapse_ratio=1.2)
    with pytest.raises(ValidationError, match="noise_std"):
        ResidualLineBreakConfig(noise_std=[1.0, 0.0, 1.0])
