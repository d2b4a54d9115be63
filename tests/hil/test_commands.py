"""External thruster commands: an example controller in a separate process closes the loop
through UDP/JSON and keeps the rig in a stated watch circle in the thesis sea state; killing it
trips the watchdog (safe state + alarm event). Bad messages are refused, the run goes on."""

from __future__ import annotations

import json
import os
import socket
import subprocess
import sys
import time

import numpy as np
import pytest
import yaml

from posmoor.hil.commands import CommandReceiver, parse_command
from posmoor.hil.config import CommandConfig
from posmoor.scenario.loader import builtin_text, scenario_from_dict
from posmoor.signals import open_bus
from posmoor.simulation.engine import Simulation
from tests.hil.helpers import DATUM, free_port, hil_scenario

WATCH_CIRCLE = 10.0  # [m] radius about the setpoint the external controller must hold
KILL_AT = 150.0  # [s] simulated time at which the controller process is killed
PERIOD, TIMEOUT = 0.4, 1.0  # [s] command period (= the GGA interval) and watchdog timeout


def _controller(nmea_port: int, cmd_port: int) -> subprocess.Popen:
    env = dict(os.environ)
    src = os.path.join(os.path.dirname(__file__), "..", "..", "src")
    env["PYTHONPATH"] = os.pathsep.join([os.path.abspath(src), env.get("PYTHONPATH", "")])
    return subprocess.Popen(
        [sys.executable, "-m", "posmoor.hil.example_controller",
         "--datum-lat", str(DATUM[0]), "--datum-lon", str(DATUM[1]),
         "--nmea-port", str(nmea_port), "--command-port", str(cmd_port)],
        env=env, stdout=subprocess.DEVNULL,
    )  # fmt: skip


@pytest.mark.slow
def test_external_controller_holds_the_watch_circle_and_its_death_trips_the_watchdog():
    nmea_port, cmd_port = free_port(), free_port()
    sc = hil_scenario(
        {"pacing": "lock-step",
         "nmea": {"port": nmea_port, "datum_lat_deg": DATUM[0], "datum_lon_deg": DATUM[1]},
         "commands": {"port": cmd_port, "period": PERIOD, "watchdog_timeout": TIMEOUT}},
        duration=KILL_AT + 20.0,
    )  # fmt: skip
    sc.control.mode = "passive"  # the external controller replaces posmoor's
    sim = Simulation(sc)  # binds the command port before the controller starts
    child = _controller(nmea_port, cmd_port)

    def kill_at(t: float, _duration: float) -> None:
        if t >= KILL_AT and child.poll() is None:
            child.kill()  # SIGKILL: no goodbye message
            child.wait()

    try:
        ds = sim.run(progress=kill_at).dataset
    finally:
        if child.poll() is None:
            child.kill()
        for b in sim.blocks:
            getattr(b, "close", lambda: None)()
    t = ds["time"].values
    r = np.hypot(ds["eta"].values[:, 0], ds["eta"].values[:, 1])
    alive = t < KILL_AT
    # the loop is closed: thrust flows, the offset stays in the watch circle
    assert ds["thrust"].values[alive].max() > 1e5
    assert r[alive].max() < WATCH_CIRCLE
    assert np.all(ds["hil_watchdog"].values[alive] == 0.0)
    # the same sea without thrusters holds the rig at its passive equilibrium offset (runs
    # start there); the external controller pulls it towards the setpoint: it does the work
    d = yaml.safe_load(builtin_text("thesis-study"))
    d.update(duration=100.0)
    d["control"]["mode"] = "passive"
    d["thrusters"]["enabled"] = False
    passive = Simulation(scenario_from_dict(d)).run().dataset
    r_passive = np.hypot(*passive["eta"].values[:, :2].T).mean()
    # (measured: 7.5 m passive, 6.1 m after 150 s of control: the moored surge period is
    # ~150 s, so the example PID has pulled the rig a fifth of the way in by then)
    assert r[alive][-25:].mean() < 0.9 * r_passive
    # killing the process trips the watchdog within one command period + the timeout
    alarms = [(float(te), str(m)) for te, m in json.loads(ds.attrs["events"])]
    trips = [te for te, m in alarms if "ALARM hil watchdog tripped" in m]
    assert len(trips) == 1 and KILL_AT <= trips[0] <= KILL_AT + PERIOD
    after = t > trips[0] + 1e-9
    assert np.all(ds["hil_watchdog"].values[after] == 1.0)
    assert np.all(ds["thrust_cmd"].values[after] == 0.0)  # the safe state
    az = ds["alpha_cmd"].values
    np.testing.assert_array_equal(az[after], np.broadcast_to(az[~after][-1], az[after].shape))


def _receiver(period=0.4, timeout=1.0, lock_step=False):
    cfg = CommandConfig(port=free_port(), period=period, watchdog_timeout=timeout,
                        startup_timeout=timeout)  # fmt: skip
    rx = CommandReceiver(cfg, 2, np.zeros(2), lock_step=lock_step)
    bus = open_bus([rx])
    rx.reset(0.0, bus)
    return rx, bus


def test_malformed_commands_are_rejected_and_the_last_good_one_holds():
    rx, bus = _receiver()
    tx = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    good = {"seq": 1, "thrust_N": [1000.0, -500.0], "azimuth_deg": [90.0, 0.0]}
    for payload in (json.dumps(good).encode(), b"{not json", b"[1, 2]",
                    json.dumps({"thrust_N": [1.0], "azimuth_deg": [0.0]}).encode(),
                    json.dumps({**good, "thrust_N": [1e3, float("nan")]}).encode(),
                    json.dumps({**good, "exec": "rm -rf"}).encode()):  # fmt: skip
        tx.sendto(payload, rx.address)
    time.sleep(0.05)
    rx.update(0.4, bus)
    np.testing.assert_array_equal(bus["thrust_cmd"], [1000.0, -500.0])
    np.testing.assert_allclose(bus["alpha_cmd"], [np.pi / 2, 0.0])
    texts = [m for _, m in bus.events]
    assert len(texts) == 5 and all(m.startswith("hil command rejected") for m in texts)
    assert any("not JSON" in m for m in texts) and any("unknown keys" in m for m in texts)
    assert any("list of 2 numbers" in m for m in texts) and any("non-finite" in m for m in texts)
    assert bus["hil_watchdog"] == 0.0
    tx.close()
    rx.close()


def test_oversized_datagram_is_rejected():
    cmd, why = parse_command(b"x" * 70000, 2)
    assert cmd == {} and "bytes" in why


def test_real_time_watchdog_trips_after_the_timeout_without_commands():
    rx, bus = _receiver(period=0.1, timeout=0.2)
    tx = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    tx.sendto(json.dumps({"thrust_N": [5.0, 5.0], "azimuth_deg": [0, 0]}).encode(), rx.address)
    time.sleep(0.02)
    rx.update(0.1, bus)
    assert bus["hil_watchdog"] == 0.0 and bus["thrust_cmd"][0] == 5.0
    time.sleep(0.25)  # longer than the 0.2 s timeout
    rx.update(0.2, bus)
    assert bus["hil_watchdog"] == 1.0 and np.all(bus["thrust_cmd"] == 0.0)
    assert "ALARM hil watchdog tripped" in bus.events[-1][1]
    # latched: a late command does not silently take the thrusters back
    tx.sendto(json.dumps({"thrust_N": [9.0, 9.0], "azimuth_deg": [0, 0]}).encode(), rx.address)
    time.sleep(0.02)
    rx.update(0.3, bus)
    assert bus["hil_watchdog"] == 1.0 and np.all(bus["thrust_cmd"] == 0.0)
    tx.close()
    rx.close()
