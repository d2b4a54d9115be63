"""A DGNSS drift-off along the sea, which two references cannot isolate, isolated by a third
(issue 13): the built-in ``fault-reference-3ref`` (two DGNSS + HPR, median voting) at a short
duration."""

from __future__ import annotations

import json

import numpy as np

from posmoor.scenario.loader import load_scenario
from posmoor.simulation.engine import Simulation

T0, RATE = 150.0, 0.05  # drift-off start [s] and speed due north [m/s]


def test_drift_along_the_sea_excluded_before_1_m_with_a_third_reference():
    drift = (
        f"sensors.position.faults=[{{kind: drift, start: {T0}, end: 1e6, "
        f"rate: [{RATE}, 0, 0, 0, 0, 0]}}]"
    )
    sc = load_scenario("fault-reference-3ref", ["duration=190", drift])
    # the scenario's own drift is along the sea: due north, the head sea travelling south
    assert sc.waves.direction_deg == 180.0
    ds = Simulation(sc).run().dataset
    events = json.loads(ds.attrs["events"])
    excl = [(t, m) for t, m in events if m.startswith("exclude")]
    assert len(excl) == 1 and "reference 1 (dgnss-1) excluded: drift" in excl[0][1], excl
    t_ex = excl[0][0]
    assert T0 < t_ex and RATE * (t_ex - T0) < 1.0
    t, eta, y = ds.time.values, ds.eta.values, ds.y_position.values
    fix = np.hypot(y[:, 0] - eta[:, 0], y[:, 1] - eta[:, 1])
    assert fix[t > 1.0].max() < 1.0
    assert np.all(ds.reference_weights.values[t > t_ex + 1e-9, 0] == 0.0)
