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
