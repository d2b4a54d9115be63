"""Real-time pacing: the NMEA sentences leave at the wall-clock times t / speed (jitter measured
on the receiving side), and a run the machine cannot keep up with says so."""

from __future__ import annotations

import socket
import threading
import time

import numpy as np

from posmoor.hil.commands import Pacer
from posmoor.signals import open_bus
from posmoor.simulation.engine import Simulation
from tests.hil.helpers import DATUM, hil_scenario

SPEED = 4.0  # [-]
JITTER_LIMIT = 0.1  # [s] largest |arrival - t / speed| accepted on a loaded 2-core machine


def test_real_time_pacing_sends_each_fix_on_the_wall_clock():
    rx = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    rx.bind(("127.0.0.1", 0))
    rx.settimeout(60.0)
    arrivals: list[tuple[float, str]] = []

    def listen():
        try:
            while True:
                data = rx.recv(4096).decode()
                if data == "END":
                    return
                arrivals.append((time.monotonic(), data))
        except (TimeoutError, OSError):
            return

    nmea = {"port": rx.getsockname()[1], "datum_lat_deg": DATUM[0], "datum_lon_deg": DATUM[1],
            "sentences": ["gga"]}  # fmt: skip
    sc = hil_scenario({"pacing": "real-time", "speed": SPEED, "nmea": nmea}, duration=8.0)
    sc.control.mode = "passive"  # the sensors alone: no first-call numba loads at t = 0
    sc.thrusters.enabled = False
    sim = Simulation(sc)
    th = threading.Thread(target=listen, daemon=True)
    th.start()
    ds = sim.run().dataset
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as tx:
        tx.sendto(b"END", rx.getsockname())
    th.join(timeout=10.0)
    rx.close()
    ts = sc.sensors.position.sample_time
    assert len(arrivals) == round(sc.duration / ts)
    wall = np.array([a for a, _ in arrivals])
    sim_t = np.arange(len(wall)) * ts
    err = (wall - wall[0]) - sim_t / SPEED
    assert np.max(np.abs(err)) < JITTER_LIMIT, err
    assert ds.attrs["real_time_factor"] < SPEED * 1.1  # held back to the chosen speed-up
    print(f"pacing at {SPEED:g}x: |arrival - t / speed| max {np.max(np.abs(err)) * 1e3:.1f} ms, "
          f"median {np.median(np.abs(err)) * 1e3:.1f} ms")  # fmt: skip


def test_pacer_reports_once_when_the_machine_falls_behind():
    p = Pacer(0.1, speed=1.0)
    bus = open_bus([p])
    p.reset(0.0, bus)
    t0 = time.monotonic()
    for k in range(4):
        p.update(0.1 * k, bus)
    assert time.monotonic() - t0 >= 0.3 - 1e-3  # it slept to hold 1x
    time.sleep(0.3)  # the "simulation" stalls for three samples
    p.update(0.4, bus)
    p.update(0.5, bus)
    assert len(bus.events) == 1 and "cannot hold this speed" in bus.events[0][1]
    assert p.max_lag > 0.2
