"""Two-reference drift isolation (issue 13): the ramp GLR on the difference of a DGNSS and a
hydroacoustic reference, isolation by the rig's inertia, and the built-in
``fault-reference-2ref`` at a short duration."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from posmoor.errors import ScenarioError
from posmoor.scenario.loader import load_scenario
from posmoor.simulation.engine import Simulation
from posmoor.supervision import _kernels as K
from posmoor.supervision.voting import isolate_ramp, ramp_glr_threshold, ramp_kink

T0 = 300.0  # drift-off start [s]
RATE = np.array([0.04, 0.03])  # [m/s] north, east: 5 cm/s


def _glr(t, d, sigma2=0.1, n=60):
    ring, head, mu, out = np.full((n, 3), np.nan), np.zeros(1), np.zeros(3), np.zeros(4)
    rows = []
    for tk, dk in zip(t, d, strict=True):
        K.ramp_glr(float(tk), np.ascontiguousarray(dk), ring, head, mu, 0.01, sigma2, out)
        rows.append(out.copy())
    return np.array(rows)


def test_glr_of_a_noiseless_ramp_finds_its_onset_slope_and_statistic():
    # 60 zero samples fill the window (pre-window mean 0), then a ramp from t0 = 100 s
    t = np.arange(0.0, 130.0, 1.0)
    s = np.array([0.04, -0.03])
    d = np.maximum(t - 100.0, 0.0)[:, None] * s
    g, t0, sn, se = _glr(t, d)[-1]
    assert t0 == 100.0
    np.testing.assert_allclose([sn, se], s, rtol=1e-12)
    tau = t[t > 100.0] - 100.0
    assert g == pytest.approx(s @ s * np.sum(tau**2) / 0.1, rel=1e-12)  # |s|^2 Q / sigma^2


def test_glr_on_white_noise_stays_below_the_design_threshold():
    rng = np.random.default_rng(3)
    t = np.arange(0.0, 4000.0, 1.0)
    g = _glr(t, rng.normal(0.0, math.sqrt(0.1), (t.size, 2)))[:, 0]
    h = ramp_glr_threshold(60.0, 1.0, 3.15e8)
    assert h == pytest.approx(2.0 * math.log(60 * 3.15e8))
    # at a fixed onset g is chi-square(2): its largest over 60 onsets and 4000 samples is far
    # below the Bonferroni threshold, and above the single-test median 2 ln 2
    assert 2.0 * math.log(2.0) < g.max() < h


def test_kink_fit_and_isolation_name_the_reference_with_the_velocity_step():
    rng = np.random.default_rng(5)
    t = np.arange(0.0, 60.0, 0.4)
    x = 0.5 * np.sin(2 * np.pi * t / 600.0)  # slow true motion: smooth at the kink
    ramp = np.maximum(t - 40.0, 0.0)
    # least squares is linear: the fault's kink adds to the true motion's own kink m
    m, _ = ramp_kink(t, x, 40.0, 0.1)
    k, sd = ramp_kink(t, x + 0.05 * ramp, 40.0, 0.1)
    assert k - m == pytest.approx(0.05, rel=1e-9)
    assert 0.0 < sd < 0.01
    for faulty in (0, 1):
        y = np.empty((t.size, 2, 2))
        for r, s in enumerate((0.1, 0.3)):
            y[:, r, :] = x[:, None] + rng.normal(0.0, s, (t.size, 2))
            if r == faulty:
                y[:, r, :] += ramp[:, None] * RATE
        ms = np.full(2, abs(m))  # the motion's kink spread, as learnt from fault-free windows
        f, stat, _ = isolate_ramp(t, y, 40.0, np.array([0.1, 0.3]), ms)
        assert f == faulty and stat > 9.0


def _scenario():
    return load_scenario(
        "fault-reference-2ref",
        [
            "duration=345",
            "output.checkpoint_interval=100",
            f"sensors.position.faults=[{{kind: drift, start: {T0}, end: 1e6, "
            f"rate: [{RATE[0]}, {RATE[1]}, 0, 0, 0, 0]}}]",
        ],
    )


@pytest.fixture(scope="module")
def drift():
    return Simulation(_scenario()).run().dataset


def test_two_reference_drift_off_is_excluded_before_1_m(drift):
    ds = drift
    ev = json.loads(ds.attrs["events"])
    bad = [(t, m) for t, m in ev if m.split()[0] in ("alarm", "exclude")]
    assert len(bad) == 1 and "reference 1 (dgnss) excluded: drift" in bad[0][1], bad
    assert "isolated by the rig's inertia" in bad[0][1]
    t_ex = bad[0][0]
    assert T0 < t_ex and float(np.hypot(*RATE)) * (t_ex - T0) < 1.0
    t = ds.time.values
    after = t > t_ex + 1e-9
    assert np.all(ds.reference_weights.values[after, 0] == 0.0)
    assert np.all(ds.references_valid.values[after] == 1.0)
    # the fix the observer reads never carries 1 m of drift: before the exclusion it is the
    # weighted mean (DGNSS weight 0.8 between pings), after it the HPR alone
    eta, y = ds.eta.values, ds.y_position.values
    fix = np.hypot(y[:, 0] - eta[:, 0], y[:, 1] - eta[:, 1])
    ok = np.isfinite(fix) & (t > 1.0)
    assert fix[ok].max() < 1.5  # HPR alone: 0.3 m per axis, 5-sigma tails
    assert np.nanmax(fix[ok & (t < t_ex)]) < 1.0
    # the observer stays bounded on the late HPR alone (with late_only_gain 1 it diverged)
    p = ds.eta_hat.values + ds.eta_wf_hat.values
    obs = np.hypot(p[:, 0] - eta[:, 0], p[:, 1] - eta[:, 1])
    assert obs[after].max() < 3.0


def test_two_reference_test_needs_exactly_two_references():
    with pytest.raises(ScenarioError, match=r"two_reference is for exactly two references"):
        load_scenario(
            "fault-reference",
            ["detection.voting.method=weighted", "detection.voting.two_reference={}"],
        )


def test_resume_across_the_two_reference_exclusion(drift, tmp_path):
    """The voter's packed state (GLR window, isolation history, learnt motion spread) crosses
    a checkpoint taken during the drift-off: resumed equals uninterrupted."""
    from tests.stopping import stop_and_resume

    sc = _scenario()
    man, res = stop_and_resume(sc, tmp_path, T0 + 5.0)
    assert T0 < man["time_s"] < T0 + 15.0  # before the exclusion
    a, b = drift, res.dataset
    for v in a.data_vars:
        assert np.array_equal(a[v].values, b[v].values, equal_nan=True), v
    assert a.attrs["events"] == b.attrs["events"]
