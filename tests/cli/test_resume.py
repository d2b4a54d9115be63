"""A run killed with SIGKILL at a random time and resumed gives the uninterrupted run's
results, losing at most one wall-clock checkpoint interval of work (issue 12).

The killed run, its resume and the reference (the same scenario run straight through) each go
through the command line in a fresh process (``posmoor run``, ``posmoor run --resume``), as a
user runs them.
That the default wall-clock interval bounds the lost work whatever the simulated interval is
shown with a fake clock in tests/simulation/test_checkpoint.py.
"""

from __future__ import annotations

import json
import random
import signal
import subprocess
import sys
import time

import numpy as np
import pytest
from typer.testing import CliRunner

from posmoor.cli.app import app
from posmoor.simulation.results import open_results


def _cli(*args: str):
    """``posmoor ARGS`` in this process (the killed run is the subprocess)."""
    return CliRunner().invoke(app, list(args))


def _kill_and_resume(tmp_path, name: str, sets: list[str], refusals: bool = False):
    out = tmp_path / "run"
    set_args = [a for s in sets for a in ("--set", s)]
    p = subprocess.Popen(
        [sys.executable, "-m", "posmoor", "run", name, "-o", str(out), "--no-plots", *set_args],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    manifest = out / "checkpoint" / "manifest.json"
    try:
        deadline = time.monotonic() + 300.0
        while not manifest.exists():  # the time loop is running (first checkpoint)
            assert p.poll() is None, p.communicate()
            assert time.monotonic() < deadline, "no checkpoint within 300 s"
            time.sleep(0.05)
        seed = random.randrange(2**32)
        first = json.loads(manifest.read_text())["time_s"]
        # a random instant before the end: the run's wall speed from its first checkpoint
        wait = random.Random(seed).uniform(0.0, 1.0)
        time.sleep(wait)
        assert p.poll() is None, f"the run ended before the kill (seed {seed})"
        p.send_signal(signal.SIGKILL)
        t_kill = time.time()
        p.communicate(timeout=60)
    finally:
        if p.poll() is None:
            p.kill()
    assert p.returncode == -signal.SIGKILL
    assert not (out / "results.nc").exists()  # killed: nothing but the checkpoint
    man = json.loads(manifest.read_text())
    assert first <= man["time_s"] < float(sets[0].split("=")[1])
    # work lost: the wall time since the last checkpoint, within the default 60 s
    assert t_kill - manifest.stat().st_mtime <= 60.0
    if refusals:
        # a new run into the folder is refused: it holds a run to resume
        r = _cli("run", name, "-o", str(out), *set_args)
        assert r.exit_code == 2 and "--resume" in r.output, r.output
        # another seed than the checkpoint's is refused, naming the field
        r = _cli("run", "--resume", str(out), "--seed", "12345")
        assert r.exit_code == 2 and "scenario differs" in r.output and "seed" in r.output
        r = _cli("run", "--resume", str(tmp_path))
        assert r.exit_code == 2 and "no checkpoint to resume" in r.output
        assert "Traceback" not in r.output
    # the resume, like the killed run, in a fresh process, as a user runs it: the results
    # must not depend on what earlier tests left in this process
    r = subprocess.run(
        [sys.executable, "-m", "posmoor", "run", "--resume", str(out), "--no-plots"],
        capture_output=True,
        text=True,
    )
    assert r.returncode == 0, r.stdout + r.stderr
    assert not (out / "checkpoint").exists()  # spent once the results are written
    return open_results(out / "results.nc"), seed


def _assert_equal_to_uninterrupted(res, name, sets, seed, tmp_path):
    # the uninterrupted run in a fresh process too (see the resume above)
    out = tmp_path / "straight"
    set_args = [a for s in sets for a in ("--set", s)]
    r = subprocess.run(
        [sys.executable, "-m", "posmoor", "run", name, "-o", str(out), "--no-plots", *set_args],
        capture_output=True,
        text=True,
    )
    assert r.returncode == 0, r.stdout + r.stderr
    ref = open_results(out / "results.nc").dataset
    ds = res.dataset
    assert res.completed
    missing = [v for v in ref.data_vars if v not in ds]
    assert not missing
    for v in ref.data_vars:  # the file adds MBL and anchor variables; every recorded one
        assert np.array_equal(ds[v].values, ref[v].values, equal_nan=True), (v, seed)
    assert ds.attrs["events"] == ref.attrs["events"]


@pytest.mark.slow
def test_passive_run_killed_and_resumed_equals_the_uninterrupted_run(tmp_path):
    sets = [
        "duration=12000",
        "output.checkpoint_interval=600",
        "output.interval=1.0",
        "waves.n_components=64",
    ]
    res, seed = _kill_and_resume(tmp_path, "default", sets, refusals=True)
    _assert_equal_to_uninterrupted(res, "default", sets, seed, tmp_path)


@pytest.mark.slow
def test_closed_loop_run_killed_and_resumed_equals_the_uninterrupted_run(tmp_path):
    sets = [
        "duration=2400",
        "output.checkpoint_interval=200",
        "waves.n_components=64",
        "mooring.failures=[{line: 1, time: 600}]",
        "sensors.position.faults=[{kind: dropout, start: 300, end: 360}]",
        "thrusters.failures=[{thruster: 2, time: 900, mode: frozen}]",
    ]
    res, seed = _kill_and_resume(tmp_path, "thesis-study", sets)
    _assert_equal_to_uninterrupted(res, "thesis-study", sets, seed, tmp_path)
