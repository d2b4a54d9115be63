"""Recovery on the detected line mask (issue 13): with ``detection.recovery`` setpoint chasing
and the backstepping law drop a broken line from the detector's alarm, not from the break
(the plant's truth); without recovery they keep reading the plant's ``line_active``."""

from __future__ import annotations

import json

import numpy as np
import pytest

from posmoor.scenario.loader import load_scenario
from posmoor.simulation.engine import Simulation

BREAK_AT = 150.0  # [s]
CONFIRM = 30.0  # [s] the load-cell detector's confirmation: the alarm comes this much later
UPDATE = 2.0  # [s] chasing's update interval: its index set is renewed this often


def _run(recovery: bool):
    sc = load_scenario(
        "fault-line-break-loadcells",
        [
            "duration=220",
            f"mooring.failures=[{{line: 1, time: {BREAK_AT}}}]",
            f"detection.line_break_tension.confirm_time={CONFIRM}",
            f"detection.recovery={str(recovery).lower()}",
            f"setpoint_chasing={{update_interval: {UPDATE}, window: 200.0}}",
            "output.interval=1.0",
        ],
    )
    sim = Simulation(sc)
    ds = sim.run().dataset
    ev = json.loads(ds.attrs["events"])
    return sim, ds, ev


@pytest.fixture(scope="module")
def runs():
    return {rec: _run(rec) for rec in (True, False)}


def _first_nan(ds, line: int) -> float:
    """Time [s] from which line ``line`` (0-based) has no reliability index."""
    ri = ds["reliability_index"].values[:, line]
    t = ds.time.values
    gone = np.flatnonzero(~np.isfinite(ri))
    assert gone.size, "the line never left chasing's index set"
    assert np.all(~np.isfinite(ri[gone[0] :])), "the line came back"
    return float(t[gone[0]])


def test_chasing_drops_the_line_at_the_alarm_with_recovery(runs):
    sim, ds, ev = runs[True]
    t_alarm = next(t for t, m in ev if m.startswith("alarm") and "line 1" in m)
    # the alarm comes after the confirmation, so break and alarm times are told apart
    assert BREAK_AT + CONFIRM - 1.0 <= t_alarm <= BREAK_AT + CONFIRM + 2.0
    t_gone = _first_nan(ds, 0)
    assert t_alarm <= t_gone <= t_alarm + UPDATE + 1.0
    # between the break and the alarm the control system still counts line 1
    t = ds.time.values
    between = (t > BREAK_AT + UPDATE + 1.0) & (t < t_alarm)
    assert between.sum() > 10
    assert np.all(np.isfinite(ds["reliability_index"].values[between, 0]))
    # the mask it used is the recovery block's, recorded
    mask = ds["line_active_detected"].values
    assert np.all(mask[t < t_alarm, 0] == 1.0) and np.all(mask[t > t_alarm + 1.0, 0] == 0.0)
    assert np.all(mask[:, 1:] == 1.0)
    # the backstepping law (the reliability mode inside the hybrid controller) reads it too
    bs = next(b for b in sim.blocks if b.name == "controller").bs
    assert bs is not None and bs._active_input == "line_active_detected"
    chase = next(b for b in sim.blocks if b.name == "setpoint_chasing")
    assert chase._active_input == "line_active_detected"


def test_without_recovery_chasing_reads_the_plants_truth(runs):
    sim, ds, ev = runs[False]
    t_gone = _first_nan(ds, 0)
    assert BREAK_AT <= t_gone <= BREAK_AT + UPDATE + 1.0  # from the break, before any alarm
    assert "line_active_detected" not in ds
    chase = next(b for b in sim.blocks if b.name == "setpoint_chasing")
    assert chase._active_input == "line_active"
