"""The built-in HIL scenario ``hil-thesis``: the thesis sea with posmoor's controller off,
NMEA out and UDP/JSON commands in, wired for the shipped example controller's defaults; the
example controller, in a process of its own, closes the loop through it."""

from __future__ import annotations

import os
import subprocess
import sys

import numpy as np
import pytest
import yaml

from posmoor.hil.config import COMMAND_PORT, NMEA_PORT
from posmoor.scenario.loader import builtin_text, load_scenario
from posmoor.simulation.engine import Simulation
from tests.hil.helpers import free_port

WATCH_CIRCLE = 10.0  # [m] as the HIL loop test (docs/hil-and-fmu.md)


def test_hil_thesis_is_the_thesis_sea_wired_for_the_example_controller():
    hil = load_scenario("hil-thesis")
    ref = load_scenario("thesis-study")
    for sec in ("waves", "wind", "current", "mooring", "sensors", "thrusters"):
        assert getattr(hil, sec) == getattr(ref, sec), sec
    assert hil.control.mode == "passive"  # the external controller commands the thrusters
    h = hil.hil
    assert h.pacing == "lock-step"
    assert (h.nmea.port, h.commands.port) == (NMEA_PORT, COMMAND_PORT)
    # the datum the documented controller command line gives
    assert (h.nmea.datum_lat_deg, h.nmea.datum_lon_deg) == (61.0, 2.0)
    assert h.commands.period == ref.sensors.position.sample_time  # one command per fix
    text = builtin_text("hil-thesis")
    assert "python -m posmoor.hil.example_controller --datum-lat 61 --datum-lon 2" in text
    assert yaml.safe_load(text)["name"] == "hil-thesis"


@pytest.mark.slow
def test_example_controller_closes_the_loop_through_hil_thesis():
    nmea, cmd = free_port(), free_port()
    sc = load_scenario(
        "hil-thesis", ["duration=60", f"hil.nmea.port={nmea}", f"hil.commands.port={cmd}"]
    )
    sim = Simulation(sc)  # binds the command port first
    env = dict(os.environ)
    src = os.path.join(os.path.dirname(__file__), "..", "..", "src")
    env["PYTHONPATH"] = os.pathsep.join([os.path.abspath(src), env.get("PYTHONPATH", "")])
    child = subprocess.Popen(
        [sys.executable, "-m", "posmoor.hil.example_controller", "--datum-lat", "61",
         "--datum-lon", "2", "--nmea-port", str(nmea), "--command-port", str(cmd)],
        env=env, stdout=subprocess.DEVNULL,
    )  # fmt: skip
    try:
        ds = sim.run().dataset
    finally:
        child.kill()
        child.wait()
        for b in sim.blocks:
            getattr(b, "close", lambda: None)()
    assert ds.attrs["completed"] in (True, 1, "true", "True")
    r = np.hypot(ds["eta"].values[:, 0], ds["eta"].values[:, 1])
    assert ds["thrust"].values.max() > 1e5  # the external controller's thrust acts
    assert r.max() < WATCH_CIRCLE
    assert np.all(ds["hil_watchdog"].values == 0.0)
