"""SIGTERM is handled like Ctrl-C (issue 12): the run stops and keeps what it computed."""

from __future__ import annotations

import json
import signal
import subprocess
import sys
import time

import pytest

from posmoor.simulation.results import open_results


@pytest.mark.parametrize(
    "signals, code, message",
    [
        ([signal.SIGTERM], 143, "terminated (SIGTERM)"),
        ([signal.SIGINT, signal.SIGINT], 130, "interrupted"),  # two quick Ctrl-C
        ([signal.SIGTERM, signal.SIGTERM], 143, "terminated (SIGTERM)"),
    ],
)
def test_sigterm_writes_the_partial_results_like_ctrl_c(tmp_path, signals, code, message):
    out = tmp_path / "run"
    duration = 43200.0  # [s] 12 hours: far longer than the test waits
    cmd = [sys.executable, "-m", "posmoor", "run", "default", "-o", str(out),
           "--duration", str(duration), "--no-plots",
           "--set", "output.checkpoint_interval=3600"]  # fmt: skip
    p = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        # the first checkpoint (3600 s simulated) proves the time loop is running
        deadline = time.monotonic() + 300.0
        while not (out / "checkpoint" / "manifest.json").exists():
            assert p.poll() is None, p.communicate()
            assert time.monotonic() < deadline, "no checkpoint within 300 s"
            time.sleep(0.1)
        time.sleep(1.0)  # between two checkpoints (each a few s of wall time apart)
        for sig in signals:
            p.send_signal(sig)
            time.sleep(0.05)
        _, stderr = p.communicate(timeout=120)
    finally:
        if p.poll() is None:
            p.kill()
    assert p.returncode == code, stderr
    assert message in stderr
    res = open_results(out / "results.nc")
    assert not res.completed
    t_end = float(res.dataset.time.values[-1])
    # everything up to the signal is kept: at least the first checkpoint, not the whole run
    assert 3600.0 <= t_end < duration
    # and a checkpoint where it stopped, to continue from (issue 12)
    assert "posmoor run --resume" in " ".join(stderr.split())
    man = json.loads((out / "checkpoint" / "manifest.json").read_text())
    assert t_end <= man["time_s"] < duration
