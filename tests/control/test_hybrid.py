"""The hybrid mode laws (issue 13): reliability = the backstepping law, dp-assist = its own
DP gains; bumpless hand-over between thrusting modes."""

from __future__ import annotations

import json

import numpy as np
import pytest

from posmoor.control.hybrid import DP_ASSIST, RELIABILITY, HybridController
from posmoor.errors import ScenarioError
from posmoor.scenario.loader import load_scenario
from posmoor.simulation.engine import Simulation
from posmoor.supervision.config import MODES

BREAK_AT = 400.0


def _fixed(mode: str, duration: float, extra=()):
    sc = load_scenario(
        "thesis-study",
        [
            f"duration={duration}",
            f"supervisor={{initial_mode: {mode}, default_mode: {mode}, dwell_time: 60}}",
            *extra,
        ],
    )
    sim = Simulation(sc)
    return sc, sim, sim.run().dataset


@pytest.fixture(scope="module")
def dp_run():
    return _fixed("dp-assist", 900)


@pytest.mark.slow  # shares the 15-minute dp-assist run
def test_dp_assist_gains_are_its_own_design(dp_run):
    sc, sim, _ = dp_run
    ctl = next(b for b in sim.blocks if b.name == "controller")
    assert isinstance(ctl, HybridController)
    d = ctl.dp.design
    g = sc.supervisor.dp_assist
    # K_p = M w_n^2 - G_mo on the moored plant (pid_gains_from_periods), w_n = 2 pi / T
    for i, (j, T) in enumerate(zip((0, 1, 5), g.periods, strict=True)):
        wn = 2 * np.pi / T
        kp = d.M[j, j] * wn**2 - d.G_mo[j, j]
        assert d.pid.Kp[i, i] == pytest.approx(kp, rel=1e-9)
        assert d.pid.Ki[i, i] == pytest.approx(g.integral_factor * kp * wn, rel=1e-9)
    # stiffer than the positioning PID of the same scenario
    assert np.all(np.diag(d.pid.Kp) > np.diag(ctl.inner.design.pid.Kp))


@pytest.mark.slow
def test_dp_assist_holds_the_mean_load_with_thrust(dp_run):
    sc, _, ds = dp_run
    assert np.all(ds["mode"].values == MODES.index("dp-assist"))
    t = ds.time.values
    late = t > 600.0
    xy = ds.eta.sel(dof=["surge", "sway"]).values[late]
    # integral action: the rig back near the setpoint, so the lines are near their pretension
    # (the passive rig's mean offset in this sea is 7.5 m, docs/closed-loop-study.md)
    assert np.hypot(*xy.mean(axis=0)) < 0.25 * 7.46
    # the mean thrust carries the mean environmental load the mooring would otherwise hold:
    # delivered thrust and mooring load balance the environment on average; with the rig at
    # the setpoint the mooring's mean horizontal load is small against the thrust
    thr = ds.tau_thrusters.sel(dof=["surge", "sway"]).values[late].mean(axis=0)
    moor = ds.tau_mooring.sel(dof=["surge", "sway"]).values[late].mean(axis=0)
    assert np.hypot(*thr) > 3.0 * np.hypot(*moor)


def test_reliability_mode_is_the_backstepping_law():
    sc, sim, ds = _fixed(
        "reliability", 300, ["backstepping={ramp_full: 20.0, ramp_off: 25.0, barrier_margin: 1.0}"]
    )
    ctl = next(b for b in sim.blocks if b.name == "controller")
    assert ctl.bs is not None and ctl.bs.config.sample_time == ctl.sample_time
    t = ds.time.values
    f = ds.backstepping_ramp.values
    # the law is fully on and its (unsaturated) demand is what goes to the thrusters
    k = (t > 5.0) & (f == 1.0)
    assert k.sum() > 100
    dem, law = ds.tau_demand.values[k], ds.tau_backstepping.values[k]
    np.testing.assert_allclose(dem[:, [0, 1, 5]], law[:, [0, 1, 5]], rtol=1e-9, atol=1e-3)
    # the barrier keeps every line above the threshold (margin > 0)
    assert np.nanmin(ds.reliability_margin.values[t > 5.0]) > 0.0


def test_switch_into_dp_assist_hands_the_load_over():
    rules = (
        "supervisor={initial_mode: positioning, default_mode: positioning, dwell_time: 60, "
        "rules: [{signal: lines_broken, comparison: '>=', threshold: 1, mode: dp-assist, "
        "immediate: true}]}"
    )
    sc = load_scenario(
        "thesis-study",
        [
            "duration=480",
            "sensors.tension.enabled=true",
            "detection={sample_time: 0.4, line_break_tension: {confirm_time: 0.4}}",
            rules,
            f"mooring.failures=[{{line: 1, time: {BREAK_AT}}}]",
        ],
    )
    ds = Simulation(sc).run().dataset
    events = json.loads(ds.attrs["events"])
    sw = [te for te, m in events if m.startswith("mode-switch") and "-> dp-assist" in m]
    assert len(sw) == 1 and 0.0 < sw[0] - BREAK_AT < 2.0
    t = ds.time.values
    h = ds.tau_demand.values[:, [0, 1, 5]]
    rate = np.asarray(sc.supervisor.transfer_rate)
    # bumpless: the step at the switch bounded by the transfer rate x controller sample (1 s)
    rows = [int(np.searchsorted(t, sw[0] + k - 1e-9)) for k in (-1.0, 0.0)]
    steps = np.abs(np.diff(h[rows], axis=0))
    assert np.all(steps <= rate * 1.0 * (1 + 1e-9))
    assert ds["mode"].values[-1] == DP_ASSIST


def test_reliability_without_catenary_lines_is_refused():
    sc = load_scenario(
        "thesis-study",
        [
            "duration=10",
            "mooring.type=linear",
            "mooring.layout=null",
            "mooring.natural_periods={surge: 166.4, sway: 157.6, yaw: 139.2}",
            "supervisor={rules: [{signal: offset, comparison: '>', threshold: 3, "
            "mode: reliability}]}",
        ],
    )
    with pytest.raises((ScenarioError, ValueError), match="reliability.*mooring.layout"):
        Simulation(sc)
    assert RELIABILITY == MODES.index("reliability")


def test_compare_tabulates_the_supervisor_against_a_fixed_mode(tmp_path):
    from posmoor.studies.compare import (
        HYBRID_METRICS,
        comparison_table,
        run_variants,
        table_metrics,
        write_comparison,
    )

    sup = (
        "hybrid:supervisor={initial_mode: passive, dwell_time: 60, damping_gain: 0.3, rules: "
        "[{signal: offset, comparison: '>', threshold: 2.0, hysteresis: 0.5, mode: damping}]}"
    )
    res = run_variants(
        "thesis-study",
        [sup, "pid:control.mode=pid+rpd"],
        ["duration=300", "detection={offset: true}"],
    )
    rows = comparison_table(res)
    assert [m for m in table_metrics(rows)[-len(HYBRID_METRICS) :]] == list(HYBRID_METRICS)
    hyb, pid = rows
    dur = [sum(r[f"time_{m}"] for m in MODES) for r in rows]
    # the time in the modes adds up to the statistics window (start-up left out)
    for r, d in zip(res.values(), dur, strict=True):
        t = r.dataset.time.values
        assert d == pytest.approx((t[-1] - t[0] - r.dataset.attrs["startup_s"]) / 3600, abs=1e-3)
    assert pid["time_positioning"] == pytest.approx(dur[1]) and pid["switches"] == 0
    events = json.loads(res["hybrid"].dataset.attrs["events"])
    assert hyb["switches"] == sum(1 for _, e in events if e.startswith("mode-switch")) >= 1
    assert hyb["time_damping"] > 0.0
    # the mooring carries the mean load under damping: less fuel than the PID that holds it
    assert hyb["fuel"] < 0.7 * pid["fuel"]
    ten = res["pid"].dataset.line_tension_fairlead.values
    assert pid["tension_max"] <= np.nanmax(ten) / 1e3 + 1e-9
    paths = write_comparison(rows, tmp_path)
    assert "Time in damping" in paths["markdown"].read_text()


def test_bad_mode_law_settings_are_refused_with_the_field():
    with pytest.raises(ScenarioError, match="dp_assist.periods.*surge"):
        load_scenario("thesis-study", ["supervisor={dp_assist: {periods: [0.5, 70.0, 60.0]}}"])
    with pytest.raises(ScenarioError, match="damping_gain"):
        load_scenario("thesis-study", ["supervisor={damping_gain: 0.0}"])
    # a dp-assist period longer than the moored one (K_p < 0) is refused when built
    sc = load_scenario(
        "thesis-study", ["duration=10", "supervisor={dp_assist: {periods: [400.0, 70.0, 60.0]}}"]
    )
    with pytest.raises(ScenarioError, match="period"):
        Simulation(sc)
