"""Facts of the reliability study (posmoor issue 7, docs/reliability-study.md) on shortened runs.

The offline index of ``analysis.reliability_post`` is the chasing block's online index; the
built-in storm and line-break scenarios are the same storm; the backstepping law's Lyapunov
function decreases in calm water with the observer in the loop; in the storm the law with the
observer stays bounded and keeps its reliability margin.
"""

from __future__ import annotations

import numpy as np
import pytest
import xarray as xr

from posmoor.analysis.reliability_post import reliability_index
from posmoor.scenario.loader import load_scenario
from posmoor.simulation.engine import Simulation

MBL = 7207506.432  # north-sea layout, 84 mm R4 chain [N]


def _run(name: str, overrides: list[str]):
    sc = load_scenario(name, overrides)
    res = Simulation(sc).run()
    return res.dataset


def test_storm_and_line_break_are_the_same_collinear_storm():
    a, b = load_scenario("storm-reliability"), load_scenario("line-break")
    for sc in (a, b):
        assert sc.waves.direction_deg == sc.wind.direction_deg == sc.current.direction_deg
        assert sc.mooring.layout == "north-sea" and sc.duration == 10800.0
    assert a.mooring.failures == []
    assert [(f.line, f.time) for f in b.mooring.failures] == [(1, 1800.0)]
    da = a.model_dump(exclude={"name", "description", "mooring"})
    db = b.model_dump(exclude={"name", "description", "mooring"})
    assert da == db


def test_offline_index_is_the_chasing_blocks_online_index():
    ds = _run("storm-reliability", ["setpoint_chasing={}", "duration=1500"])
    off = reliability_index(ds, MBL, 0.1, window=1200.0, update_interval=60.0)
    # first full window ends at t = 1199 s (samples t = 0..1199 s, as the block pushes them)
    assert off.time.values[0] == pytest.approx(1199.0)
    on = ds.reliability_index.sel(time=off.time.values).values
    # The same statistics on the same samples; the block reads bus["line_tension"], the last
    # RK4 stage's tension, which differs from the recorded (step-start) tension by ~1e-5
    # relative (see the study report), hence not bit-equal.
    np.testing.assert_allclose(off.values, on, rtol=2e-3)
    # a storm that loads the windward (northern) lines: they have the smallest index
    assert int(off.line.values[np.argmin(off.values[0])]) in (1, 2, 7, 8)


def test_broken_line_has_no_index_after_its_break():
    ds = _run("line-break", ["mooring.failures=[{line: 1, time: 300}]", "duration=600"])
    ten = ds.line_tension_fairlead
    assert float(ten.sel(line=1, time=slice(301, None)).max()) == 0.0
    off = reliability_index(ds, MBL, 0.1, window=240.0, update_interval=60.0)
    after = off.sel(time=slice(301, None))
    assert np.all(np.isnan(after.sel(line=1).values))
    assert np.all(np.isfinite(after.sel(line=[2, 3, 4, 5, 6, 7, 8]).values))


def test_lyapunov_decreases_in_calm_water_with_observer():
    ds = _run(
        "storm-reliability",
        [
            "waves.hs=0",
            "wind.speed=0",
            "current.speed=0",
            "initial.position=[-30,0,0]",
            "control.mode=backstepping",
            "backstepping.ramp_full=20",
            "backstepping.ramp_off=25",
            "observer={kind: passive}",
            "control.feedback=observer",
            "sensors={}",
            "duration=300",
        ],
    )
    v = ds.lyapunov.values[1:]  # row 0 precedes the law's first sample
    assert np.all(ds.backstepping_ramp.values[1:] == 1.0)
    assert v[-1] < 1e-3 * v[0]
    # up to O(sample time) terms and the observer's estimation error, V does not grow
    assert np.max(np.diff(v)) < 1e-5 * v[0]


def test_backstepping_with_observer_bounded_in_the_storm():
    ds = _run(
        "storm-reliability",
        [
            "control.mode=backstepping",
            "setpoint_chasing={}",
            "observer={kind: passive}",
            "control.feedback=observer",
            "sensors={}",
            "duration=1500",
        ],
    )
    assert isinstance(ds, xr.Dataset) and ds.attrs["completed"] in (True, "true", 1)
    xy = ds.eta.sel(dof=["surge", "sway"]).values
    assert np.nanmax(np.hypot(xy[:, 0], xy[:, 1])) < 40.0
    assert np.all(np.isfinite(ds.lyapunov.values))
    # every line's online index stays above the threshold (margin > 0)
    assert np.nanmin(ds.reliability_margin.values) > 0.0
    assert float(ds.line_tension_fairlead.max()) < 0.6 * MBL


def test_backstepping_with_observer_and_bias_adaptation_bounded_after_a_line_break():
    # findings 2-3 on a shortened run: line break, passive observer, the default bias gain
    # 0.1; the demand stays within the azimuths' capacity (4.07 MN, 2.8e8 N m) and the bias
    # estimate within its box, and the loop stays bounded
    ds = _run(
        "line-break",
        [
            "control.mode=backstepping",
            "setpoint_chasing={}",
            "observer={kind: passive}",
            "control.feedback=observer",
            "sensors={}",
            "backstepping.bias_gain=0.1",
            "mooring.failures=[{line: 1, time: 600}]",
            "duration=1800",
        ],
    )
    assert ds.attrs["completed"] in (True, "true", 1)
    tau = ds.tau_demand.values
    assert np.nanmax(np.hypot(tau[:, 0], tau[:, 1])) <= 4.08e6
    assert np.nanmax(np.abs(tau[:, 5])) <= 2.83e8
    b = ds.bias_estimate.values
    assert np.nanmax(np.abs(b[:, :2])) <= 4.08e6
    xy = ds.eta.sel(dof=["surge", "sway"]).values
    assert np.nanmax(np.hypot(xy[:, 0], xy[:, 1])) < 45.0
    assert float(ds.line_tension_fairlead.max()) < 0.7 * MBL


def test_short_statistics_window_refused_before_the_run():
    import pytest

    import posmoor
    from posmoor.scenario.loader import ScenarioError
    from posmoor.simulation.engine import Simulation

    sc = posmoor.load_scenario("default", ["control={mode: pid}", "setpoint_chasing={window: 60}"])
    with pytest.raises(ScenarioError, match="setpoint_chasing.window"):
        Simulation(sc)
