"""Fused in-chunk samples (simulation/samples.py): the same numbers as the blocks one by one.

The engine runs the gyro, the position reference and the passive observer of a chunk's
in-chunk samples as one compiled call (issue 10 benchmark: the engine's share). The facts
checked: every recorded number and every event is bit-identical to the run where each block
makes its own update at each sample, also through sensor faults (a dropout, a freeze, a jump:
those samples go through the blocks' own updates) and across a stop and resume; the fused
call really runs the samples (the blocks' own updates run only where it must leave them:
chunk ends, draw refills, fault windows); diagrams it cannot run are left to the blocks.
"""

from __future__ import annotations

import pytest

import posmoor
from posmoor.simulation import samples as S
from posmoor.simulation.engine import Simulation, in_chunk_blocks
from tests.equality import assert_same_results
from tests.stopping import stop_and_resume

OV = ["duration=40", "output.interval=0.6"]  # stride 3: rows fall between gyro samples too
FAULTS = [
    "sensors.position.faults=[{kind: dropout, start: 10.3, end: 14.1}, "
    "{kind: freeze, start: 20.0, end: 22.5}]",
    "sensors.gyro.faults=[{kind: jump, start: 5.0, end: 7.9, offset: [0, 0, 0, 0.01, 0.01, 0]}, "
    "{kind: dropout, start: 25.1, end: 25.3}]",
]


def _run(fuse: bool, monkeypatch=None):
    sim = Simulation(posmoor.load_scenario("thesis-study", OV + FAULTS))
    sim.fuse = fuse
    counts = {"fused": 0, "gyro": 0}
    if monkeypatch is not None:
        orig = S.replay

        def counted(d, samples, i, rows, *a):
            out = orig(d, samples, i, rows, *a)
            counts["fused"] += out - i
            return out

        monkeypatch.setattr(S, "replay", counted)
        orig_at = S.at_step

        def counted_at(*a):
            out = orig_at(*a)
            counts["fused"] += bool(out)
            return out

        monkeypatch.setattr(S, "at_step", counted_at)
        gyro = next(b for b in sim.blocks if b.name == "gyro")
        upd = gyro.update

        def seen(t, bus, _u=upd):
            counts["gyro"] += 1
            return _u(t, bus)

        gyro.update = seen
    return sim.run().dataset, counts


@pytest.fixture(scope="module")
def one_by_one():
    return _run(False)[0]


def test_fused_samples_are_bit_identical_to_the_blocks(monkeypatch, one_by_one):
    fused, counts = _run(True, monkeypatch)
    assert_same_results(fused, one_by_one)
    events = fused.attrs["events"]
    for text in ("position_reference: dropout begins", "position_reference: freeze ends",
                 "gyro: jump begins", "gyro: jump ends"):  # fmt: skip
        assert text in events, text
    print(counts)
    # 200 gyro samples in 40 s (every 0.2 s, k = 0 .. 199), each by one path; the block's
    # own update runs only where the fused calls leave a sample, in chunks and at chunk ends:
    # at t = 0 (the first draw fetch), in a fault window or at the sample ending it (the
    # gyro's jump, 16 steps; its dropout, 2; the position reference's dropout and freeze, 11
    # and 8 of its 0.4 s samples), at the second draw fetch of the position reference
    print(counts)
    assert counts["fused"] + counts["gyro"] == 200
    assert counts["gyro"] <= 1 + 16 + 2 + 11 + 8 + 1


def test_resume_across_a_stop_gives_the_uninterrupted_run(tmp_path, one_by_one):
    sc = posmoor.load_scenario(
        "thesis-study", OV + FAULTS + ["output.checkpoint_interval=40.0"]
    )  # stop inside the position reference's dropout
    _, res = stop_and_resume(sc, tmp_path / "run", 12.0)
    assert_same_results(res.dataset, one_by_one)


def test_what_is_fused_and_what_is_not():
    def plan(extra):
        sim = Simulation(posmoor.load_scenario("thesis-study", ["duration=1"] + extra))
        bus = sim.bus
        for b in sim.blocks:
            b.reset(0.0, bus)
        flags = in_chunk_blocks(sim.blocks, sim.wiring, sim.scenario.dt)
        return S.InChunkSamples.plan([b for b, f in zip(sim.blocks, flags, strict=True) if f])

    assert plan([])
    assert not plan(["sensors.gyro.latency_samples=2"])  # a delay line: the blocks' own
    assert not plan(["observer.kind=ekf"])  # not compiled
    assert not plan(["observer.rate_source=gyro"])  # gyro-aided rates: another block
