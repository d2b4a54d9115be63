"""Checkpoints that append and a resume that gives the uninterrupted run's results (issue 12).

The reference of every resume check is the same scenario run straight through in the same
process: a resumed run must reproduce it bit for bit (plant, lines, blocks, RNG streams,
events, recorder).
"""

from __future__ import annotations

import json
from collections import deque

import numpy as np
import pytest

from posmoor import __version__
from posmoor.scenario.loader import load_scenario
from posmoor.simulation import engine as E
from posmoor.simulation.checkpoint import (
    CheckpointError,
    CheckpointWriter,
    _Arrays,
    check_resumable,
    read_manifest,
    restore_state,
    snapshot_state,
)
from posmoor.simulation.engine import Simulation
from tests.stopping import stop_past

PASSIVE = ["duration=1000", "output.checkpoint_interval=100", "waves.n_components=64"]
# closed loop with every kind of event state: a scheduled line break, a frozen and a lossy
# thruster, a dropout and a freeze of the position reference, a gyro dropout
CLOSED = [
    "duration=800",
    "output.checkpoint_interval=100",
    "waves.n_components=64",
    "mooring.failures=[{line: 1, time: 300}]",
    "sensors.position.faults=[{kind: dropout, start: 150, end: 200}, "
    "{kind: freeze, start: 420, end: 460}]",
    "sensors.gyro.faults=[{kind: dropout, start: 100, end: 500}]",
    "thrusters.failures=[{thruster: 2, time: 350, mode: frozen}, "
    "{thruster: 5, time: 600, mode: thrust_loss, fraction: 0.5}]",
]


def _stop_after(n_calls: int):
    calls = [0]

    def stop() -> bool:
        calls[0] += 1
        return calls[0] == n_calls

    return stop


def _assert_identical(a, b) -> None:
    assert list(a.data_vars) == list(b.data_vars)
    for v in a.data_vars:
        assert np.array_equal(a[v].values, b[v].values, equal_nan=True), v
    assert a.attrs["events"] == b.attrs["events"]


def _interrupt_and_resume(sc, tmp_path, n_calls, t_stop=None):
    ref = Simulation(sc).run()
    sim = Simulation(sc)
    writer = CheckpointWriter(tmp_path, sc, __version__)
    if t_stop is None:
        part = sim.run(checkpoint=writer, stop=_stop_after(n_calls))
    else:
        progress, stop = stop_past(t_stop)
        part = sim.run(checkpoint=writer, stop=stop, progress=progress)
    assert not part.completed
    man = read_manifest(tmp_path)
    t_stop = man["time_s"]
    assert 0.0 < t_stop < sc.duration
    sim2 = Simulation(sc)
    res = sim2.run(
        checkpoint=CheckpointWriter(tmp_path, sc, __version__, man), resume_from=tmp_path
    )
    assert res.completed
    return ref, res, t_stop


def test_passive_run_stopped_and_resumed_equals_the_uninterrupted_run(tmp_path):
    sc = load_scenario("default", PASSIVE)
    ref, res, t_stop = _interrupt_and_resume(sc, tmp_path, 23)
    assert t_stop > 200.0
    _assert_identical(ref.dataset, res.dataset)


def test_closed_loop_resumed_after_faults_equals_the_uninterrupted_run(tmp_path):
    sc = load_scenario("thesis-study", CLOSED)
    # stop inside the freeze window, after the break and the first thruster failure, before
    # the second: pending failures, a frozen sensor output and RNG streams all cross over
    ref, res, t_stop = _interrupt_and_resume(sc, tmp_path, 0, t_stop=430.0)
    assert 420.0 < t_stop < 460.0
    _assert_identical(ref.dataset, res.dataset)
    events = json.loads(res.dataset.attrs["events"])
    texts = [e[1] for e in events]
    # sensor faults are events like the others (issue 12)
    assert "sensor position_reference: dropout begins" in texts
    assert "sensor position_reference: freeze ends" in texts
    assert "sensor gyro: dropout ends" in texts
    assert [e[0] for e in events if e[1] == "sensor position_reference: dropout begins"] == [150.0]


@pytest.mark.slow
def test_dynamic_lines_resume_with_their_nodes_and_seabed_state(tmp_path):
    sc = load_scenario(
        "default",
        [
            "duration=300",
            "output.checkpoint_interval=100",
            "waves.n_components=32",
            "mooring.type=dynamic",
            "mooring.failures=[{line: 1, time: 120}]",
        ],
    )
    ref, res, t_stop = _interrupt_and_resume(sc, tmp_path, 900)  # one chunk per step
    assert 120.0 < t_stop < 300.0
    _assert_identical(ref.dataset, res.dataset)


def test_checkpoints_append_and_never_rewrite(tmp_path):
    sc = load_scenario("default", PASSIVE)
    seen: dict[str, bytes] = {}

    class Spy(CheckpointWriter):
        def write(self, sim, k, engine, rows):
            super().write(sim, k, engine, rows)
            for f in sorted(self.dir.glob("rows-*.npz")):
                data = f.read_bytes()
                assert seen.setdefault(f.name, data) == data, f"{f.name} rewritten"

    Simulation(sc).run(checkpoint=Spy(tmp_path, sc, __version__))
    # 1000 s at 100 s: a part at 100, 200, ..., 900 s (the end writes the results instead)
    assert len(seen) == 9
    man = read_manifest(tmp_path)
    assert man["rows"] == round(900 / (sc.output.interval or sc.dt))
    assert len(list((tmp_path / "checkpoint").glob("state-*"))) == 2  # only the last state


def test_checkpoints_by_wall_time(tmp_path, monkeypatch):
    # every 60 s of wall time whatever the simulated interval: a fake clock, 30 s a reading
    sc = load_scenario("default", ["duration=1000", "output.checkpoint_interval=1000"])
    assert sc.output.checkpoint_wall_interval == 60.0
    clock = [0.0]

    def fake() -> float:
        clock[0] += 30.0
        return clock[0]

    monkeypatch.setattr(E._time, "perf_counter", fake)
    times = []

    class Spy(CheckpointWriter):
        def write(self, sim, k, engine, rows):
            times.append(k * sc.dt)
            super().write(sim, k, engine, rows)

    Simulation(sc).run(checkpoint=Spy(tmp_path, sc, __version__))
    assert len(times) >= 20  # no simulated-interval checkpoint falls inside the run


def test_checkpoint_intervals_have_a_floor_in_the_schema():
    from posmoor.errors import ScenarioError

    with pytest.raises(ScenarioError, match="checkpoint_wall_interval"):
        load_scenario("default", ["output.checkpoint_wall_interval=1"])
    with pytest.raises(ScenarioError, match="checkpoint_interval"):
        load_scenario("default", ["output.checkpoint_interval=10"])  # 50 steps < 500


def test_resume_refuses_another_scenario_or_version(tmp_path):
    sc = load_scenario("default", PASSIVE)
    Simulation(sc).run(checkpoint=CheckpointWriter(tmp_path, sc, __version__), stop=_stop_after(5))
    man = read_manifest(tmp_path)
    check_resumable(man, sc, __version__, tmp_path)  # the same: accepted
    other = load_scenario("default", [*PASSIVE, "seed=99"])
    with pytest.raises(CheckpointError, match="scenario differs.*seed"):
        check_resumable(man, other, __version__, tmp_path)
    with pytest.raises(CheckpointError, match="written by posmoor"):
        check_resumable(man, sc, "0.0.0-other", tmp_path)
    with pytest.raises(CheckpointError, match="no checkpoint to resume"):
        read_manifest(tmp_path / "nothing-here")


def test_a_block_without_state_makes_the_run_not_resumable(tmp_path):
    from posmoor.signals import Signal

    class Counter:  # a user's block that declares no STATE
        name = "counter"
        sample_time = 1.0
        inputs: dict = {}
        outputs = {"count": Signal((), (), "1", "count")}

        def reset(self, t0, bus):
            self.n = 0

        def update(self, t, bus):
            self.n += 1
            bus["count"] = self.n

    sc = load_scenario("default", PASSIVE)
    sim = Simulation(sc, blocks=[Counter()])
    sim.run(checkpoint=CheckpointWriter(tmp_path, sc, __version__), stop=_stop_after(5))
    man = read_manifest(tmp_path)
    assert man["not_resumable"] == ["counter"]
    assert man["rows"] > 0  # the rows are kept all the same
    with pytest.raises(CheckpointError, match="counter declare no STATE"):
        check_resumable(man, sc, __version__, tmp_path)


class _Inner:
    STATE = ("a", "rng", "buf")

    def __init__(self):
        self.a = np.arange(3.0)
        self.rng = np.random.default_rng(5)
        self.buf = deque([np.zeros(2)], maxlen=3)


class _Outer:
    STATE = ("inner", "pending", "limits", "flag", "value")

    def __init__(self):
        self.inner = _Inner()
        self.pending = [(0, 1.5), (2, 3.0)]
        self.limits = {1: 2.0e6}
        self.flag = False
        self.value = None


def test_state_codec_round_trip_in_place():
    from posmoor.thrusters.config import ThrusterFailure

    src = _Outer()
    src.inner.rng.standard_normal(7)  # advance the stream
    src.inner.a[:] = [4.0, 5.0, 6.0]
    src.inner.buf.append(np.ones(2))
    src.pending = [(1, ThrusterFailure(thruster=2, time=5.0, mode="stopped"))]
    src.limits = {3: 1.0}
    src.flag = True
    src.value = np.float64(2.5)
    store = _Arrays()
    spec = json.loads(json.dumps(snapshot_state(src, "outer", store)))  # through JSON
    dst = _Outer()
    arr = dst.inner.a
    restore_state(dst, spec, store.arrays)
    assert dst.inner.a is arr  # filled in place (views and packed kernel data follow)
    assert np.array_equal(dst.inner.a, [4.0, 5.0, 6.0])
    assert dst.inner.rng.standard_normal() == src.inner.rng.standard_normal()
    assert [list(b) for b in dst.inner.buf] == [[0.0, 0.0], [1.0, 1.0]]
    assert dst.inner.buf.maxlen == 3
    assert dst.pending == src.pending and dst.limits == {3: 1.0} and dst.flag is True
    assert dst.value == 2.5


def test_state_codec_refuses_what_it_cannot_restore_faithfully():
    class NoState:
        pass

    o = _Outer()
    o.value = NoState()
    with pytest.raises(CheckpointError, match=r"outer\.value: a NoState declares no STATE"):
        snapshot_state(o, "outer", _Arrays())
    # a checkpoint may only name posmoor's own configuration classes (no code from a file)
    spec = {"__obj__": {"value": {"__model__": "os:system", "data": {}}}}
    with pytest.raises(CheckpointError, match="allowed: posmoor classes"):
        restore_state(_Outer(), spec, {})


@pytest.mark.slow
@pytest.mark.parametrize(
    "variant",
    [["control.mode=backstepping"], ["setpoint_chasing={}"]],
    ids=["backstepping", "setpoint-chasing"],
)
def test_reliability_guidance_and_backstepping_resume(tmp_path, variant):
    # moving windows of tensions and positions, the setpoint history, the bias estimate and
    # the blended line statistics cross the checkpoint
    sc = load_scenario(
        "storm-reliability",
        [
            "duration=900",
            "output.checkpoint_interval=100",
            "waves.n_components=64",
            "mooring.failures=[{line: 1, time: 300}]",
            *variant,
        ],
    )
    ref, res, t_stop = _interrupt_and_resume(sc, tmp_path, 700)
    assert t_stop > 400.0  # after the break and several updates of the chasing block
    _assert_identical(ref.dataset, res.dataset)


@pytest.mark.slow
def test_fluid_memory_states_resume(tmp_path):
    # the Cummins plant's radiation states live in the packed plant data, not in x
    from posmoor.hydro import load_database, save
    from posmoor.hydro.radiation import fit_radiation

    db = load_database("cyberrig1")
    db.radiation = fit_radiation(db)
    if db.added_mass_inf is None:
        db.added_mass_inf = db.radiation.added_mass_inf
    path = tmp_path / "cyberrig1-fit.nc"
    save(db, path)
    sc = load_scenario("default", [*PASSIVE, f"hydro={path}", "hydro_radiation=memory"])
    ref, res, t_stop = _interrupt_and_resume(sc, tmp_path / "run", 15)
    assert t_stop > 200.0
    _assert_identical(ref.dataset, res.dataset)
