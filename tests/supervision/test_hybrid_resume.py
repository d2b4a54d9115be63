"""run --resume with the hybrid blocks (issue 13): the mode laws' state (PID integrators, the
backstepping law's load estimate, the bumpless transfer) and the sea-state estimator's window
cross a checkpoint, and the resumed run equals the uninterrupted one bit for bit."""

from __future__ import annotations

import json

import numpy as np
import pytest

from posmoor.scenario.loader import load_scenario
from posmoor.simulation.engine import Simulation
from tests.stopping import stop_and_resume

HYBRID = [
    "duration=600",
    "output.checkpoint_interval=100",
    "waves.n_components=64",
    "backstepping={ramp_full: 20.0, ramp_off: 25.0}",
    "detection={sea_state: {window: 240.0, segment: 100.0, update_interval: 60.0}}",
    "supervisor={initial_mode: reliability, default_mode: reliability, dwell_time: 60, "
    "rules: [{signal: hs, comparison: '>', threshold: 3.0, hysteresis: 0.5, "
    "mode: dp-assist, immediate: true}]}",
]


@pytest.mark.slow  # three closed-loop runs of up to 10 minutes (about 1 min)
def test_hybrid_run_stopped_and_resumed_equals_the_uninterrupted_run(tmp_path):
    sc = load_scenario("thesis-study", HYBRID)
    ref = Simulation(sc).run()
    man, res = stop_and_resume(sc, tmp_path, 400.0)  # after the switch, mid-window
    assert res.completed
    a, b = ref.dataset, res.dataset
    for v in a.data_vars:
        assert np.array_equal(a[v].values, b[v].values, equal_nan=True), v
    assert a.attrs["events"] == b.attrs["events"]
    sw = [t for t, m in json.loads(a.attrs["events"]) if "-> dp-assist" in m]
    assert sw and sw[0] < man["time_s"] < sc.duration  # both laws ran before the stop
