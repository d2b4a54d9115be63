"""The built-in hybrid and fault scenarios (issue 13), at short durations."""

from __future__ import annotations

import json

import numpy as np

from posmoor.scenario.loader import load_scenario
from posmoor.simulation.engine import Simulation
from posmoor.supervision.config import MODES


def test_hybrid_storm_follows_its_build_up_under_the_supervisor():
    sc = load_scenario("hybrid-storm", ["duration=300"])
    sim = Simulation(sc)
    names = [b.name for b in sim.blocks]
    assert names[0] == "weather"
    assert {"supervisor", "line_break_detector", "tension_margins", "controller"} <= set(names)
    ds = sim.run().dataset
    t = ds.time.values
    # Hs rises 10 m over 6 h: the recorded intended Hs is the history's (held 1 s)
    expect = 2.0 + 10.0 * np.floor(t[:-1] + 1e-9) / 21600.0
    np.testing.assert_allclose(ds.weather_hs.values[:-1], expect, rtol=1e-12)
    # calm start: the supervisor holds the initial passive mode and commands no thrust
    assert np.all(ds["mode"].values == MODES.index("passive"))
    assert np.all(ds.tau_demand.values[t > 1.0][:, [0, 1, 5]] == 0.0)


def test_fault_line_break_detected_and_escalated():
    sc = load_scenario(
        "fault-line-break-loadcells", ["duration=520", "mooring.failures=[{line: 1, time: 500}]"]
    )
    ds = Simulation(sc).run().dataset
    events = json.loads(ds.attrs["events"])
    alarms = [(t, m) for t, m in events if m.startswith("alarm")]
    assert len(alarms) == 1 and "line 1 broken" in alarms[0][1]
    assert 0.0 < alarms[0][0] - 500.0 < 2.0
    assert ds["mode"].values[-1] == MODES.index("dp-assist")
