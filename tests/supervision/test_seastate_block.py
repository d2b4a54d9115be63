"""The sea-state estimator wired as a block (issue 13): hs, tp, wave_direction from the
measured motions of a posmoor run, checked against the scenario's known sea, and usable in a
supervisor rule."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from posmoor.scenario.loader import load_scenario
from posmoor.simulation.engine import Simulation
from posmoor.supervision.config import MODES


@pytest.fixture(scope="module")
def run():
    sc = load_scenario(
        "thesis-study",
        [
            "duration=1500",
            "output.interval=1.0",
            "detection={sea_state: {window: 1200.0, update_interval: 200.0}}",
            "supervisor={initial_mode: passive, default_mode: passive, dwell_time: 60, rules: "
            "[{signal: hs, comparison: '>', threshold: 3.0, hysteresis: 0.5, mode: damping}]}",
        ],
    )
    sim = Simulation(sc)
    return sc, sim.run().dataset


def test_sea_state_block_finds_the_known_sea(run):
    sc, ds = run
    hs, tp, d = ds.hs.values, ds.tp.values, ds.wave_direction.values
    ok = np.isfinite(hs)
    assert ok.any() and not ok[ds.time.values < 1199.0].any()  # one full window first
    # the scenario's sea: Hs 5 m, Tp 7.854 s, going to 180 deg (long-crested JONSWAP);
    # stated accuracy of one 20-minute window: Hs 15 %, Tp 10 %, direction 5 deg
    assert np.all(np.abs(hs[ok] / sc.waves.hs - 1.0) < 0.15), hs[ok]
    assert np.all(np.abs(tp[ok] / sc.waves.tp - 1.0) < 0.10), tp[ok]
    err = np.degrees(np.angle(np.exp(1j * (d[ok] - math.radians(sc.waves.direction_deg)))))
    assert np.all(np.abs(err) < 5.0), err


def test_a_rule_on_the_estimated_hs_switches_the_mode(run):
    _, ds = run
    events = json.loads(ds.attrs["events"])
    sw = [(t, m) for t, m in events if m.startswith("mode-switch")]
    assert len(sw) == 1 and "hs > 3.0" in sw[0][1]
    t_first = ds.time.values[np.isfinite(ds.hs.values)][0]
    assert t_first - 1.0 <= sw[0][0] <= t_first + 1.0
    assert ds["mode"].values[-1] == MODES.index("damping")
