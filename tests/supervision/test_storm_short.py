"""A short storm (issue 13 must-show claims at short duration): the supervisor against the
fixed PID+RPD on the same seed and weather, hybrid-storm's rules with a shorter dwell."""

from __future__ import annotations

import json

import numpy as np
import pytest

from posmoor.studies.compare import comparison_table, run_variants

SHORT = [
    "duration=1500",
    "output.interval=1.0",
    "weather={time: [0.0, 300.0, 1500.0], hs: [2.0, 9.0, 9.0], tp: [7.0, 13.0, 13.0], "
    "wind_speed: [10.0, 25.0, 25.0], current_speed: [0.3, 0.8, 0.8], update_interval: 1.0}",
    "supervisor.dwell_time=200.0",
    "detection.mean_load_time_constant=120.0",
]


pytestmark = pytest.mark.slow  # two 25-minute closed-loop runs (about 1 min)


@pytest.fixture(scope="module")
def runs():
    res = run_variants("hybrid-storm", ["supervisor", "pid:supervisor=null"], SHORT)
    return res, {r["variant"]: r for r in comparison_table(res)}


def test_supervisor_escalates_with_the_dwell_time_between_switches(runs):
    res, rows = runs
    sc = res["supervisor"].scenario
    events = json.loads(res["supervisor"].dataset.attrs["events"])
    sw = [(t, m) for t, m in events if m.startswith("mode-switch")]
    assert len(sw) >= 2, events
    times = [t for t, m in sw if "immediate" not in m]
    assert np.all(np.diff(times) >= sc.supervisor.dwell_time - 1e-9)
    # calm start in passive, then the build-up escalates it (the rules' order: passive <
    # damping < positioning)
    assert sw[0][1].startswith("mode-switch supervisor: passive -> "), sw
    first_target = sw[0][1].split("-> ")[1].split(":")[0]
    assert first_target in ("damping", "positioning"), sw


def test_supervisor_uses_less_fuel_than_the_fixed_pid(runs):
    _, rows = runs
    sup, pid = rows["supervisor"], rows["pid"]
    assert sup["fuel"] < pid["fuel"]
    # and keeps the rig inside the 20 m watch circle (10 % of the depth)
    assert sup["max_offset"] < 20.0


def test_positioning_forgets_the_modes_before_it(runs):
    """After the supervisor's last switch into positioning the two runs are one closed loop
    driven by the same waves and noise, so the difference of their states must decay: a
    state that kept a memory of the supervisor's passive and damping stretches (integrator
    hand-over, reference, azimuth branch, bias estimate) would keep the trajectories apart.
    The 12-hour storm study relies on it: on seed 5 the position difference falls from 9 m
    at the switch to 1e-6 m, and the worst index window (15 600 s later) is the same window
    in both runs (docs/supervision.md, the storm study).

    Here the switch comes in Hs 9 m, where the allocation reports a residual in about 80 %
    of the samples; conditional integration (``control.pid.anti_windup``) then stops the
    integrator's growth, so its difference decays with a time constant of about 1300 s
    instead of the design's 160 s (1 / (0.1 w_n); measured 729 -> 334 m s in surge over
    1000 s); the position's difference falls by more than ten within the run."""
    res, _ = runs
    sup, pid = res["supervisor"].dataset, res["pid"].dataset
    mode = sup["mode"].values
    pos = 2  # MODES.index("positioning")
    t = sup.time.values
    entered = np.flatnonzero((mode[1:] == pos) & (mode[:-1] != pos)) + 1
    assert entered.size, "positioning never entered"
    t_sw = t[entered[-1]]
    assert np.all(mode[t >= t_sw] == pos)  # positioning to the end of the run
    assert t[-1] - t_sw > 600.0, t_sw

    def gap(name: str, col: int, lo: float, hi: float) -> float:
        s = (t >= lo) & (t < hi)
        return float(np.max(np.abs(sup[name].values[s, col] - pid[name].values[s, col])))

    for name, col, ratio in (
        ("eta", 0, 0.1),
        ("eta", 1, 0.1),
        ("pid_integral", 0, 0.6),
        ("pid_integral", 1, 0.6),
    ):
        early = gap(name, col, t_sw, t_sw + 100.0)
        late = gap(name, col, t[-1] - 100.0, t[-1] + 1.0)
        assert early > 0.0, (name, col)  # the runs did start apart
        assert late < ratio * early, (name, col, early, late)
