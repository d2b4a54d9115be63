"""Runs whose records would not fit the stated memory limit are refused before any work."""

from __future__ import annotations

import pytest

from posmoor.errors import InputError, ResourceLimitError
from posmoor.scenario.loader import load_scenario
from posmoor.scenario.validate import DEFAULT_MAX_MEMORY_MB, max_memory_mb, prepare, recording_bytes

FAST = ["duration=100", "output.checkpoint_interval=100", "waves.n_components=16"]


def test_estimate_equals_what_the_run_allocates():
    # the estimate against the arrays the recorder and the plant really hold
    sc = load_scenario("thesis-study", [*FAST, "output.interval=0.4"])
    sim = prepare(sc).simulation
    res = sim.run()
    rec = sim.recorder
    held = rec.x.nbytes + rec.loads.nbytes + rec.zeta.nbytes + rec.tensions.nbytes
    held += rec._table.nbytes
    if rec.kernel_tensions is not rec.tensions:
        held += rec.kernel_tensions.nbytes
    assert res.completed
    assert recording_bytes(sc, sim) == 2 * held + sim.plant.wind_half.nbytes


def test_a_run_beyond_the_memory_limit_is_refused_with_the_estimate(monkeypatch):
    assert max_memory_mb() == DEFAULT_MAX_MEMORY_MB
    monkeypatch.setenv("POSMOOR_MAX_MEMORY_MB", "1")
    sc = load_scenario("default", ["duration=10000", "output.checkpoint_interval=1000"])
    with pytest.raises(ResourceLimitError) as e:
        prepare(sc, allow_long=True)  # --allow-long does not lift the memory limit
    msg = str(e.value)
    assert "MB" in msg and "limit of 1 MB" in msg and "POSMOOR_MAX_MEMORY_MB" in msg
    need = float(msg.split("records ")[1].split(" MB")[0])
    assert need == pytest.approx(recording_bytes(sc) / 1e6, rel=1e-3)
    monkeypatch.setenv("POSMOOR_MAX_MEMORY_MB", "lots")
    with pytest.raises(InputError, match="POSMOOR_MAX_MEMORY_MB"):
        max_memory_mb()
