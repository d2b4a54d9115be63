"""A console session: operator actions reach the loop through declared signals and events,
the results carry them, and the 1x pacing keeps the simulated clock on the wall clock."""

from __future__ import annotations

import json
import threading

import numpy as np
import pytest

from posmoor.console.commands import SetSpeed
from posmoor.console.session import ConsoleSession
from posmoor.scenario.loader import load_scenario


@pytest.fixture(scope="module")
def run_with_actions():
    sc = load_scenario("thesis-study", ["duration=120"])
    s = ConsoleSession(sc, speed=0.0)
    op = s.operator
    # queued before t = 0 would act at t = 0; act mid-run instead, from the engine's hook
    acted = threading.Event()
    orig = op.update

    def update(t, bus):
        if t >= 40.0 and not acted.is_set():
            acted.set()
            s.submit('{"type": "break_line", "line": 3}')
            s.submit('{"type": "mode", "mode": "passive"}')
        orig(t, bus)

    op.update = update
    res = s.run()
    return s, res


def test_operator_actions_are_events_in_the_results(run_with_actions):
    _, res = run_with_actions
    ev = res.events if hasattr(res, "events") else None
    import json

    ev = json.loads(res.dataset.attrs["events"])
    texts = [e[1] for e in ev]
    assert "operator: break line 3" in texts
    assert "operator: mode -> passive" in texts
    t_break = [e[0] for e in ev if e[1].startswith("line 3 broke")]
    assert t_break and t_break[0] == pytest.approx(40.0, abs=0.25)


def test_mode_signal_recorded_and_passive_mode_gives_zero_demand(run_with_actions):
    _, res = run_with_actions
    ds = res.dataset
    t = ds["time"].values
    mode = ds["mode"].values
    assert np.all(mode[t < 39.0] == 2.0)  # positioning
    assert np.all(mode[t > 41.0] == 0.0)  # passive
    dem = ds["tau_demand"].values
    before = np.abs(dem[(t > 20) & (t < 39)]).max()
    after = np.abs(dem[t > 42]).max()
    assert before > 1e4 and after == 0.0  # the controller obeys the mode signal


def test_broken_line_carries_no_tension_after_the_break(run_with_actions):
    _, res = run_with_actions
    ds = res.dataset
    t = ds["time"].values
    name = "line_tension_fairlead" if "line_tension_fairlead" in ds else "line_tension"
    T = ds[name].values
    line_axis = [i for i, d in enumerate(ds[name].dims) if d != "time"][0]
    T3 = np.take(T, 2, axis=line_axis)
    assert T3[t < 39].min() > 1e5
    assert np.all(T3[t > 41] == 0.0)


def test_alarm_raised_for_the_broken_line(run_with_actions):
    s, _ = run_with_actions
    kinds = {(a.kind, a.text.split(" (")[0]) for a in s.alarms.values()}
    assert ("fault", "line 3 broke") in kinds


def test_pacing_at_1x_keeps_the_simulated_clock_within_50_ms():
    sc = load_scenario("thesis-study", ["duration=8"])
    s = ConsoleSession(sc, speed=0.0)
    # warm every kernel at full speed for 2 s of simulated time, then pace at 1x
    orig = s._progress

    def progress(t, T):
        if t >= 2.0 and s.speed == 0.0:
            s.apply(SetSpeed(type="speed", speed=1.0))
        orig(t, T)

    s._progress = progress
    s.run()
    p = s.pacing
    assert p.n > 20  # one check per chunk over ~6 s
    assert p.max_lag < 0.050, f"max lag {p.max_lag * 1e3:.1f} ms"


def test_position_reference_drift_and_freeze_reach_the_measurement():
    """Injected through the declared ``position_fault`` input: a drift of 0.05 m/s north
    adds 0.05 m/s x elapsed time to y_position (noise-free here); a freeze repeats it."""
    sc = load_scenario(
        "thesis-study",
        [
            "duration=60",
            "sensors.position.noise_std=[0,0,0,0,0,0]",
            "sensors.position.bias_std=[0,0,0,0,0,0]",
        ],
    )
    s = ConsoleSession(sc, speed=0.0)
    orig = s.operator.update
    done = set()

    def update(t, bus):
        if t >= 20.0 and "drift" not in done:
            done.add("drift")
            s.submit('{"type": "position_reference", "action": "drift", "north_rate": 0.05}')
        if t >= 40.0 and "freeze" not in done:
            done.add("freeze")
            s.submit('{"type": "position_reference", "action": "freeze"}')
        orig(t, bus)

    s.operator.update = update
    ds = s.run().dataset
    t = ds["time"].values
    err = ds["y_position"].values[:, 0] - ds["eta"].values[:, 0]
    ts = 0.4  # the position reference's sample time
    # zero-order hold on the output grid: compare at the sensor's own samples
    on = (t > 21.0) & (t < 39.0) & (np.abs(t / ts - np.round(t / ts)) < 1e-6)
    expected = 0.05 * (t[on] - 20.0 + ts)  # one increment per sample from t = 20 s
    assert np.allclose(err[on], expected, atol=0.05 * ts + 1e-9)
    y = ds["y_position"].values[:, 0]
    frozen = y[(t > 41.0)]
    assert np.all(frozen == frozen[0])  # frozen: the same value repeated
    assert np.ptp(ds["eta"].values[t > 41.0, 0]) > 0.0  # while the rig moves


def test_failed_thruster_stops_and_the_allocation_redistributes():
    """Trip thruster 2 at 20 s through the declared ``thruster_trip`` input: its shaft runs
    down (thrust and power to zero), the allocation stops commanding it, both log events."""
    import json

    sc = load_scenario("thesis-study", ["duration=60"])
    s = ConsoleSession(sc, speed=0.0)
    assert s.limits.n_thrusters == 8
    orig = s.operator.update
    done = []

    def update(t, bus):
        if t >= 20.0 and not done:
            done.append(t)
            s.submit('{"type": "fail_thruster", "thruster": 2}')
        orig(t, bus)

    s.operator.update = update
    ds = s.run().dataset
    t = ds["time"].values
    thrust = ds["thrust"].values[:, 1]
    cmd = ds["thrust_cmd"].values[:, 1]
    assert np.abs(thrust[(t > 5) & (t < 19.5)]).max() > 1e3
    assert np.all(cmd[t > 21.0] == 0.0)  # the allocation no longer uses it
    assert np.abs(thrust[t > 50.0]).max() < 0.01 * np.abs(thrust[(t > 5) & (t < 19.5)]).max()
    ev = [e[1] for e in json.loads(ds.attrs["events"])]
    assert "operator: fail thruster 2" in ev
    assert any(e.startswith("thruster 2 failed (stopped)") for e in ev)
    assert any("failure of thruster 2 (stopped) taken into account" in e for e in ev)


def test_a_speed_it_cannot_hold_raises_the_pacing_alarm_with_the_speed_it_holds():
    sc = load_scenario("thesis-study", ["duration=20000"])
    # far beyond what it holds (some hundred to a thousand times real time on this machine:
    # asking 1000x was within reach of an idle core, so the alarm did not always come)
    s = ConsoleSession(sc, speed=20000.0)
    orig = s._progress

    def progress(t, T):
        orig(t, T)
        if s.behind:
            s.stop()

    s._progress = progress
    res = s.run()
    assert not res.completed
    assert s.behind.startswith("cannot keep 20000x real time: the machine holds about")
    held = float(s.behind.rsplit("about ", 1)[1].rstrip("x"))
    rtf = res.dataset.attrs["real_time_factor"]
    assert 0.3 * rtf < held < 3.0 * rtf  # the engine's own rate, not the asked one
    assert any(a.kind == "pacing" for a in s.alarms.values())


def test_pause_holds_the_simulated_clock_and_resume_goes_on():
    import time

    from posmoor.console.commands import Pause

    sc = load_scenario("thesis-study", ["duration=600"])
    s = ConsoleSession(sc, speed=20.0, paused=False)
    th = threading.Thread(target=s.run, daemon=True)
    th.start()
    end = time.monotonic() + 60
    while s.snapshot()["t"] < 2.0 and time.monotonic() < end:
        time.sleep(0.02)
    s.apply(Pause(type="pause", paused=True))
    time.sleep(0.3)
    t1 = s.snapshot()["t"]
    time.sleep(1.0)
    assert s.snapshot()["t"] == t1 and s.snapshot()["paused"]
    s.apply(Pause(type="pause", paused=False))
    time.sleep(1.0)
    t2 = s.snapshot()["t"]
    assert t2 > t1 + 5.0  # 20x for about a second
    s.stop()
    th.join(timeout=30)
    texts = [e[1] for e in s.events]
    assert "operator: pause" in texts and "operator: resume" in texts


def test_fault_words_are_whole_words_and_mode_switches_are_not_alarms():
    from posmoor.console.session import _FAULT_WORDS

    assert _FAULT_WORDS.search("line 3 broke (operator fault injection)")
    assert _FAULT_WORDS.search("thruster 5 failed (trip): shaft runs down")
    assert _FAULT_WORDS.search("alarm line-break detector: line 2 broken")
    assert _FAULT_WORDS.search("detector: line 2 broken")
    assert not _FAULT_WORDS.search("mean_env_load = 4e5, lines_broken = 0")


def test_commands_accepted_but_not_reached_before_a_stop_are_still_events():
    s = ConsoleSession(load_scenario("thesis-study", ["duration=20"]), speed=0.0)
    orig = s._progress

    def progress(t, duration):  # between two engine chunks, as a browser's clicks come
        if t >= 2.0 and not s._stop.is_set():
            s.submit('{"type": "weather", "current_speed": 1.0}')
            s.submit('{"type": "break_line", "line": 2}')
            s.submit('{"type": "stop"}')
        orig(t, duration)

    s._progress = progress
    ev = [txt for _, txt in json.loads(s.run().dataset.attrs["events"])]
    assert "operator: weather -> current speed 1 m/s over 60 s (not applied: the run stopped)" in ev
    assert "operator: break line 2 (not applied: the run stopped)" in ev
    assert "operator: stop" in ev
