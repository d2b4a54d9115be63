"""Supervisor on/off from the console (issue 16): switched off, the operator's mode holds
against the supervisor's rules; switched on again, the rules choose (after the dwell time)."""

from __future__ import annotations

import json

import numpy as np
import pytest

from posmoor.console.commands import CommandError
from posmoor.console.session import ConsoleSession
from posmoor.scenario.loader import load_scenario
from posmoor.supervision.config import MODES

# hybrid-storm at its start: Hs 2 m, the rules ask for passive (default_mode)
SET = ["duration=150", "supervisor.dwell_time=20", "output.interval=1.0"]
T_OFF, T_ON, DWELL = 20.0, 80.0, 20.0
PASSIVE, POSITIONING = MODES.index("passive"), MODES.index("positioning")


@pytest.fixture(scope="module")
def run():
    s = ConsoleSession(load_scenario("hybrid-storm", SET), speed=0.0)
    orig = s._progress
    done: dict = {}

    def progress(t, duration):
        if t >= 5.0 and "early" not in done:  # the supervisor is on: the mode is its choice
            with pytest.raises(CommandError, match="supervisor chooses"):
                s.submit('{"type": "mode", "mode": "positioning"}')
            done["early"] = t
        if t >= T_OFF and "off" not in done:
            s.submit('{"type": "supervisor", "on": false}')
            s.submit('{"type": "mode", "mode": "positioning"}')
            done["off"] = t
        if t >= T_ON and "on" not in done:
            s.submit('{"type": "supervisor", "on": true}')
            done["on"] = t
        orig(t, duration)

    s._progress = progress
    return s.run().dataset, done


def test_with_the_supervisor_off_the_operators_mode_holds_and_on_the_rules_resume(run):
    ds, done = run
    t, mode = ds["time"].values, ds["mode"].values
    t_off, t_on = done["off"], done["on"]
    assert np.all(mode[t < t_off] == PASSIVE)  # the rules' choice at Hs 2 m
    # off: positioning from the operator's next sample on, held for a whole minute although
    # the rules keep asking for passive (and the dwell time has long passed)
    held = (t > t_off + 1.5) & (t < t_on)
    assert held.sum() > 50 and np.all(mode[held] == POSITIONING)
    # on: the rules choose again once the dwell time since the operator's switch has passed
    assert np.all(mode[t > t_on + 2.0] == PASSIVE)
    events = json.loads(ds.attrs["events"])
    texts = [txt for _, txt in events]
    assert "operator: supervisor off" in texts
    assert "operator: mode -> positioning" in texts
    assert "operator: supervisor on (its rules choose the mode)" in texts
    assert any("override to positioning" in x for x in texts)
    assert any("override released" in x for x in texts)
    back = [te for te, txt in events if "mode-switch" in txt and "-> passive" in txt]
    assert back and t_on <= back[0] <= t_on + 2.0


def test_supervisor_on_off_refused_without_a_supervisor():
    s = ConsoleSession(load_scenario("thesis-study", ["duration=20"]), speed=0.0)
    with pytest.raises(CommandError, match="no mode supervisor"):
        s.submit('{"type": "supervisor", "on": false}')
    assert s.info()["limits"]["supervisor"] is False
