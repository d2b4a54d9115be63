"""The rate-gyro study (posmoor.studies.rate_gyro, formerly studies/rate_gyro_fdi.py): its
cases are the ones the committed records hold, and its command line refuses a call without an
action before any work. The tables of its records are checked on the FDI study page
(tests/studies/test_fdi_refs_page.py)."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from posmoor.studies import rate_gyro

ROOT = Path(__file__).resolve().parents[2]


def _rows() -> list[dict]:
    text = (ROOT / "studies" / "out" / "rate_gyro.jsonl").read_text()
    return [json.loads(x) for x in text.splitlines() if x.strip()]


def test_the_committed_records_are_the_modules_cases():
    rows = _rows()
    delays = [(r["fault"], r["unit"], r["seed"]) for r in rows if r["study"] == "delay"]
    assert delays == [(label, unit, seed) for label, unit, seed, _ in rate_gyro.FAULTS]
    free = [r["seed"] for r in rows if r["study"] == "false-alarms-closed-loop"]
    assert free == [seed for seed, _ in rate_gyro.CLOSED_LOOP_FREE]
    storm = [r["sea"] for r in rows if r["study"] == "false-alarms-closed-loop"]
    assert storm[-1] == "storm Hs 9.5 m" and set(storm[:-1]) == {"thesis Hs 5 m"}


def test_command_line_without_an_action_is_refused_before_any_work(tmp_path, capsys):
    out = tmp_path / "out"
    with pytest.raises(SystemExit) as e:
        rate_gyro.main(["--out", str(out)])
    assert e.value.code == 2
    assert "no action given; allowed: --closed-loop, --delays" in capsys.readouterr().err
    assert not out.exists()
