"""Fused control samples (simulation/chain.py): the same numbers as the blocks one by one.

The scheduler runs the reference model, the controller, the allocation and the thruster bank
of one sample time as one compiled call (issue 10 benchmark). The facts checked: every
recorded number and every event is bit-identical to the run where each block makes its own
update, also through thruster failures (the samples at which a failure is due go through the
blocks' own updates, and the chain picks the changed allocation problem up after them); the
chain is really used (the control samples go through it, not the blocks); diagrams it cannot
run are left to the blocks.
"""

from __future__ import annotations

import pytest

import posmoor
from posmoor.simulation import chain as C
from posmoor.simulation.engine import Simulation
from tests.equality import assert_same_results

OV = ["duration=60", "output.interval=1.0"]
FAILURES = (
    "thrusters.failures=[{thruster: 2, time: 20.0, mode: stopped, detection_delay: 3.0}, "
    "{thruster: 5, time: 31.0, mode: thrust_loss, fraction: 0.5}, "
    "{thruster: 7, time: 40.0, mode: frozen}]"
)


def _run(fuse: bool, extra: list[str], monkeypatch=None):
    sim = Simulation(posmoor.load_scenario("thesis-study", OV + extra))
    sim.fuse = fuse
    counts = {"fused": 0, "blocks": 0}
    if monkeypatch is not None:
        orig = C.chain_step

        def counted(*a):
            counts["fused"] += 1
            return orig(*a)

        monkeypatch.setattr(C, "chain_step", counted)
        for b in sim.blocks:
            if b.name == "controller":
                upd = b.update

                def seen(t, bus, _u=upd):
                    counts["blocks"] += 1
                    return _u(t, bus)

                b.update = seen
    return sim.run().dataset, counts


@pytest.mark.parametrize("case", ["plain", "failures"])
def test_fused_samples_are_bit_identical_to_the_blocks(monkeypatch, case):
    extra = [FAILURES] if case == "failures" else []
    fused, counts = _run(True, extra, monkeypatch)
    blocks, _ = _run(False, extra)
    assert_same_results(fused, blocks)
    n_samples = 60  # control samples at t = 1 .. 60 s (t = 0 is the blocks' reset)
    if case == "plain":
        assert counts == {"fused": n_samples, "blocks": 0}
    else:
        # only the samples at which a failure is due run the blocks' own updates (which log
        # the events): thruster 2 fails at 20 s and the allocation learns of it at 23 s;
        # thrusters 5 and 7 fail at 31 s and 40 s, and the allocation, which runs before the
        # thrusters, learns of each one sample later (once the thruster block has injected it)
        assert counts["blocks"] == 6
        assert counts["fused"] == n_samples - 6
        events = fused.attrs["events"]
        assert "thruster 2 failed (stopped)" in events
        assert "failure of thruster 2 (stopped) taken into account" in events


def test_what_is_fused_and_what_is_not():
    sim = Simulation(posmoor.load_scenario("thesis-study", ["duration=1"]))
    bus = sim.bus
    for b in sim.blocks:
        b.reset(0.0, bus)
    steps = [int(round(b.sample_time / sim.scenario.dt)) for b in sim.blocks]
    units, u_steps, _ = C.fuse_blocks(sim.blocks, steps, [False] * len(steps))
    chains = [u for u in units if isinstance(u, C.ControlChain)]
    assert [c.name for c in chains] == ["reference_model+controller+allocation+thrusters"]
    assert u_steps[units.index(chains[0])] == 5  # 1 s at dt 0.2 s
    # the pseudo-inverse allocation has no compiled path: nothing is fused
    sim = Simulation(
        posmoor.load_scenario("thesis-study", ["duration=1", "thrusters.method=pseudo-inverse"])
    )
    for b in sim.blocks:
        b.reset(0.0, sim.bus)
    steps = [int(round(b.sample_time / sim.scenario.dt)) for b in sim.blocks]
    units, _, _ = C.fuse_blocks(sim.blocks, steps, [False] * len(steps))
    assert units == sim.blocks
