"""Blocks run on the plant kernel's in-chunk samples (sensors and observer between updates).

The engine runs a block that reads only the plant's state on the states the kernel stores
inside a chunk, instead of cutting the chunk at each of its samples (issue 10: one kernel
restart per gyro sample was the loop's largest cost). The fact checked here: every recorded
number, and every event, is bit-identical to the run that cuts the chunk at every sample,
also through a line that breaks on tension inside a chunk; and the chunks are fewer.
"""

from __future__ import annotations

import pytest

import posmoor
from posmoor.simulation import engine as E
from posmoor.simulation import kernel as K
from posmoor.simulation.engine import Simulation, in_chunk_blocks
from tests.equality import assert_same_results

OV = ["duration=40", "output.interval=0.6"]  # stride 3: rows fall between gyro samples too


def _run(monkeypatch, sampled: bool, extra: list[str]):
    if not sampled:  # every block cuts the chunk at each of its samples, as before
        monkeypatch.setattr(E, "in_chunk_blocks", lambda blocks, wiring, dt: [False] * len(blocks))
    else:
        monkeypatch.setattr(E, "in_chunk_blocks", in_chunk_blocks)
    calls = []
    orig = K.integrate

    def counted(*a):
        calls.append(a[3])
        return orig(*a)

    monkeypatch.setattr(K, "integrate", counted)
    sim = Simulation(posmoor.load_scenario("thesis-study", OV + extra))
    ds = sim.run().dataset
    flags = E.in_chunk_blocks(sim.blocks, sim.wiring, sim.scenario.dt)
    return ds, len(calls), dict(zip([b.name for b in sim.blocks], flags, strict=True))


@pytest.mark.parametrize("case", ["plain", "tension-break"])
def test_in_chunk_gyro_gives_the_same_numbers_with_fewer_chunks(monkeypatch, case):
    extra: list[str] = []
    if case == "tension-break":
        # a limit between line 1's start tension and its peak: it breaks inside a chunk
        ds, _, _ = _run(monkeypatch, False, [])
        t1 = ds["line_tension_fairlead"].values[:, 0]
        limit = t1[0] + 0.5 * (t1.max() - t1[0])
        extra = [f"mooring.failures=[{{line: 1, tension: {limit:.6f}}}]"]
    cut, n_cut, flags_cut = _run(monkeypatch, False, extra)
    samp, n_samp, flags = _run(monkeypatch, True, extra)
    assert not any(flags_cut.values())
    # the sensors and the observer; the controller, allocation and thrusters cut the chunk
    on = {k for k, v in flags.items() if v}
    assert on == {"gyro", "position_reference", "passive_observer"}
    assert_same_results(samp, cut)
    if case == "tension-break":
        assert "broke: fairlead tension" in samp.attrs["events"]
    # the gyro samples every 0.2 s, the sensors and observer every 0.4 s; now only the
    # controller's 1 s (and the engine's longest chunk, 0.8 s in a 40 s run) cut the chunk
    assert n_samp < 0.45 * n_cut
