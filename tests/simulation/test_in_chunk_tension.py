"""Load cells and the supervisory estimators on the kernel's in-chunk samples (issue 13).

The kernel solves the true line tensions at each in-chunk sample (as the engine does before
a block update) and stores them with the state, so the fairlead load cells (every plant
step in ``hybrid-storm``) and the load-cell detector (0.4 s) no longer cut the chunk at each
of their samples: that was what kept ``hybrid-storm`` at one kernel restart per 0.2 s. The
fact checked: every recorded number and event is bit-identical to the run that cuts the
chunk at every sample, through a scheduled line break the detector must see, with fewer
than half the chunks.
"""

from __future__ import annotations

import numpy as np

import posmoor
from posmoor.simulation import engine as E
from posmoor.simulation import kernel as K
from posmoor.simulation.engine import Simulation, in_chunk_blocks
from tests.equality import assert_same_results

# stride 3: rows fall between the samples; line 1 (windward) breaks between two samples
OV = ["duration=30", "output.interval=0.6", "mooring.failures=[{line: 1, time: 12.2}]"]


def _run(monkeypatch, sampled: bool):
    if sampled:
        monkeypatch.setattr(E, "in_chunk_blocks", in_chunk_blocks)
    else:  # every block cuts the chunk at each of its samples
        monkeypatch.setattr(E, "in_chunk_blocks", lambda blocks, wiring, dt: [False] * len(blocks))
    calls = []
    orig = K.integrate

    def counted(*a):
        calls.append(a[3])
        return orig(*a)

    monkeypatch.setattr(K, "integrate", counted)
    sim = Simulation(posmoor.load_scenario("hybrid-storm", OV))
    ds = sim.run().dataset
    flags = in_chunk_blocks(sim.blocks, sim.wiring, sim.scenario.dt)
    return ds, len(calls), {b.name for b, f in zip(sim.blocks, flags, strict=True) if f}


def test_load_cells_in_chunk_give_the_same_numbers_with_fewer_chunks(monkeypatch):
    cut, n_cut, _ = _run(monkeypatch, False)
    samp, n_samp, on = _run(monkeypatch, True)
    assert {"tension_sensor", "line_break_detector", "tension_margins"} <= on
    assert_same_results(samp, cut)
    assert "alarm line-break/tension: line 1 broken" in samp.attrs["events"]
    # measured tensions are the load cells' readings of the kernel's solve, noise ~2 %
    y = samp["y_tension"].values[5:20, 1]
    t = samp["line_tension_fairlead"].values[5:20, 1]
    assert np.all(np.abs(y / t - 1.0) < 0.1)
    # before: a chunk per plant step (load cells at dt); now the controller's 1 s and the
    # engine's longest chunk (0.6 s in a 30 s run) cut it
    assert n_samp < 0.45 * n_cut
