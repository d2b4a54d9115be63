"""The supervisory layer wired as blocks: switches, alarms, CF mode flag, bad input."""

from __future__ import annotations

import json

import numpy as np
import pytest

from posmoor.errors import ScenarioError
from posmoor.scenario.loader import load_scenario
from posmoor.simulation.engine import Simulation
from posmoor.supervision.config import MODES

RULES = (
    "supervisor={initial_mode: passive, dwell_time: 120, rules: ["
    "{signal: offset, comparison: '>', threshold: 2.0, hysteresis: 0.5, mode: damping}, "
    "{signal: mean_env_load, comparison: '>', threshold: 1.0e6, hysteresis: 1.0e5, "
    "mode: positioning}, "
    "{signal: lines_broken, comparison: '>=', threshold: 1, mode: reliability, immediate: true}]}"
)
BREAK_AT = 500.0


@pytest.fixture(scope="module")
def run():
    sc = load_scenario(
        "thesis-study",
        [
            "duration=700",
            "sensors.tension.enabled=true",
            "sensors.tension.sample_time=0.2",
            "sensors.tension.relative_noise_std=0.02",
            "detection={sample_time: 0.4, line_break_tension: {confirm_time: 0.4}}",
            RULES,
            f"mooring.failures=[{{line: 1, time: {BREAK_AT}}}]",
        ],
    )
    sim = Simulation(sc)
    return sc, sim, sim.run().dataset


def test_line_break_from_load_cells_detected_within_2_s_and_no_false_alarm(run):
    sc, _, ds = run
    events = json.loads(ds.attrs["events"])
    alarms = [(t, m) for t, m in events if m.startswith("alarm")]
    assert len(alarms) == 1, alarms  # none in the fault-free 500 s before the break
    t_alarm, msg = alarms[0]
    assert "line 1 broken" in msg
    assert 0.0 < t_alarm - BREAK_AT < 2.0  # issue 13 target with load cells
    broken = ds.lines_broken_mask.values
    assert np.all(broken[ds.time.values < BREAK_AT] == 0)
    assert broken[-1, 0] == 1 and broken[-1, 1:].sum() == 0


def test_supervisor_switches_with_reasons_dwell_and_cf_flag(run):
    sc, _, ds = run
    mode = ds["mode"]
    assert mode.dtype == np.int8
    assert list(mode.attrs["flag_values"]) == list(range(len(MODES)))
    assert mode.attrs["flag_meanings"].split() == [m.replace("-", "_") for m in MODES]
    events = json.loads(ds.attrs["events"])
    switches = [(t, m) for t, m in events if m.startswith("mode-switch")]
    assert switches, events
    # every switch names its rule, threshold and value
    for _, m in switches:
        assert "rules[" in m and "threshold" in m
    # the immediate escalation after the break, and otherwise the dwell time holds
    last = [t for t, m in switches if "-> reliability" in m]
    assert last and last[0] - BREAK_AT < 2.0
    assert mode.values[-1] == MODES.index("reliability")
    times = [t for t, m in switches if "immediate" not in m]
    assert np.all(np.diff(times) >= sc.supervisor.dwell_time - 1e-9)
    # the recorded flag follows the events
    t = ds.time.values
    for ts, m in switches:
        new = m.split("-> ")[1].split(":")[0]
        after = mode.values[np.searchsorted(t, ts + 1.0)]
        assert MODES[after] == new


def test_passive_mode_commands_no_thrust_and_transfer_is_rate_bounded(run):
    sc, sim, ds = run
    t = ds.time.values
    mode = ds["mode"].values
    dem = ds.tau_demand.values
    passive = mode == 0
    assert passive.any()
    # thrust demand zero while passive (the controller sample after the switch aside)
    assert np.all(dem[passive & (t > 1.0)][:, [0, 1, 5]] == 0.0)
    # bumpless: at a switch the horizontal demand moves at most transfer_rate x sample time
    # (1 s in thesis-study) from its last value; the transfer ends once it meets the new law
    rate = np.asarray(sc.supervisor.transfer_rate)
    h = dem[:, [0, 1, 5]]
    events = json.loads(ds.attrs["events"])
    switches = [te for te, m in events if m.startswith("mode-switch")]
    for ts in switches:
        rows = [int(np.searchsorted(t, ts + k - 1e-9)) for k in (-1.0, 0.0)]
        steps = np.abs(np.diff(h[rows], axis=0))
        assert np.all(steps <= rate * 1.0 * (1 + 1e-9)), (ts, steps)


@pytest.mark.parametrize(
    ("override", "needle"),
    [
        (
            "supervisor={rules: [{signal: hs_estimate, comparison: '>', threshold: 3, "
            "mode: damping}]}",
            "hs_estimate",
        ),
        (
            "supervisor={rules: [{signal: offset, comparison: '>', threshold: 3, mode: dynamic}]}",
            "mode",
        ),
        (
            "supervisor={rules: [{signal: offset, comparison: '>', threshold: 3, mode: damping},"
            " {signal: offset, comparison: '<', threshold: 5, mode: positioning}]}",
            "overlap",
        ),
        ("supervisor={dwell_time: 0.5}", "dwell_time = 0.5"),
    ],
)
def test_bad_supervisor_input_refused_with_the_field(override, needle):
    with pytest.raises(ScenarioError) as err:
        load_scenario("thesis-study", ["duration=10", override])
    assert needle in str(err.value)
    assert "supervisor" in str(err.value)


def test_rule_on_a_signal_nobody_produces_is_refused_before_t0():
    sc = load_scenario(
        "thesis-study",
        [
            "duration=10",
            "supervisor={rules: [{signal: tension_margin_min, comparison: '<', "
            "threshold: 0.2, mode: reliability}]}",
        ],
    )
    with pytest.raises(ScenarioError, match="tension_margin_min.*sensors.tension"):
        Simulation(sc)
