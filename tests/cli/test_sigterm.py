"""SIGTERM is handled like Ctrl-C (issue 12): the run stops and keeps what it computed.

The three runs are started together (a module fixture), so that their start-ups (each a new
Python process importing posmoor and loading the compiled kernel) overlap; each is then
signalled on its own, after its first checkpoint.
"""

from __future__ import annotations

import json
import signal
import subprocess
import sys
import time

import pytest

from posmoor.simulation.results import open_results

DURATION = 43200.0  # [s] 12 hours: far longer than the test waits
CHECKPOINT = 1200.0  # [s] simulated between checkpoints
CASES = [
    ([signal.SIGTERM], 143, "terminated (SIGTERM)"),
    ([signal.SIGINT, signal.SIGINT], 130, "interrupted"),  # two quick Ctrl-C
    ([signal.SIGTERM, signal.SIGTERM], 143, "terminated (SIGTERM)"),
]


@pytest.fixture(scope="module")
def signalled(tmp_path_factory):
    runs = []
    try:
        for i, _ in enumerate(CASES):
            out = tmp_path_factory.mktemp(f"sig{i}") / "run"
            cmd = [sys.executable, "-m", "posmoor", "run", "default", "-o", str(out),
                   "--duration", str(DURATION), "--no-plots",
                   "--set", f"output.checkpoint_interval={CHECKPOINT}"]  # fmt: skip
            p = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
            runs.append((p, out))
        done = []
        for (p, out), (signals, _, _) in zip(runs, CASES, strict=True):
            # the first checkpoint proves the time loop is running
            deadline = time.monotonic() + 300.0
            while not (out / "checkpoint" / "manifest.json").exists():
                assert p.poll() is None, p.communicate()
                assert time.monotonic() < deadline, "no checkpoint within 300 s"
                time.sleep(0.1)
            time.sleep(0.5)  # the loop runs on past the checkpoint
            for sig in signals:
                p.send_signal(sig)
                time.sleep(0.05)
        for p, out in runs:
            _, stderr = p.communicate(timeout=120)
            done.append((p.returncode, stderr, out))
    finally:
        for p, _ in runs:
            if p.poll() is None:
                p.kill()
    return done


@pytest.mark.parametrize("case", range(len(CASES)), ids=["sigterm", "two-sigint", "two-sigterm"])
def test_sigterm_writes_the_partial_results_like_ctrl_c(signalled, case):
    _, code, message = CASES[case]
    returncode, stderr, out = signalled[case]
    assert returncode == code, stderr
    assert message in stderr
    res = open_results(out / "results.nc")
    assert not res.completed
    t_end = float(res.dataset.time.values[-1])
    # everything up to the signal is kept: at least the first checkpoint, not the whole run
    assert CHECKPOINT <= t_end < DURATION
    # and a checkpoint where it stopped, to continue from (issue 12)
    assert "posmoor run --resume" in " ".join(stderr.split())
    man = json.loads((out / "checkpoint" / "manifest.json").read_text())
    assert t_end <= man["time_s"] < DURATION
