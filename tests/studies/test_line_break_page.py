"""The line-break study page (docs/line-break-study.md) from its committed records.

The page is its notebook rendered (posmoor.studies.notebook) and keeps the notebook's code
cells, so this test runs the page's own code, read from docs/, on the committed records in
studies/out/: every table it shows must come from the data, byte for byte, and equal the one
docs/supervision.md shows; the page's claims must hold in the records.
"""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest

from posmoor.studies import line_break as lb
from posmoor.studies.notebook import run_code

ROOT = Path(__file__).resolve().parents[2]
OUT = ROOT / "studies" / "out"
FILES = ("breaks.jsonl", "replay.jsonl", lb.RECOVERY_FILE)


@pytest.fixture(scope="module")
def scope(tmp_path_factory):
    data = tmp_path_factory.mktemp("line-break")
    for name in FILES:
        shutil.copy(OUT / name, data / name)
    page = (ROOT / "docs" / "line-break-study.md").read_text(encoding="utf-8")
    sc = run_code(page, {"DATA": str(data)}, folder=data)
    assert sorted(p.name for p in data.iterdir()) == sorted(FILES)  # rendering runs nothing
    return page, sc


def test_every_table_of_the_page_comes_from_the_data_and_equals_supervision_md(scope):
    page, sc = scope
    made = [lb.delay_table(sc["replay"], sc["SETTING"]), *sc["rec_tables"].values()]
    supervision = (ROOT / "docs" / "supervision.md").read_text(encoding="utf-8")
    for table in made:
        assert table in page
        assert table in supervision
    assert page.count("\n|---") == len(made)  # and no other table


def test_the_page_claims_hold_in_the_records(scope):
    _, sc = scope
    # load cells: all 24 right, within the 2 s target; without: all 24 right, none early
    assert (sc["cell_right"], len(sc["cells"])) == (24, 24) and sc["cell_delay"] < 2.0
    assert (sc["right"], len(sc["rep"]), sc["false_before"]) == (24, 24, 0)
    # recovery pays in every run, from the break and from 120 s after the alarm
    for r in sc["recovery"]:
        for tail in ("", ", from alarm + 120 s"):
            rec, bad = r["reconfigured" + tail], r["not reconfigured" + tail]
            assert rec["max_tension_remaining"] < bad["max_tension_remaining"]
            assert rec["max_offset"] < bad["max_offset"]
    assert min(sc["cut_T"]) > 0.4 and min(sc["cut_off"]) > 0.4


def test_delay_table_refuses_an_unknown_setting(scope):
    with pytest.raises(ValueError, match="setting 'radar': no break replay; allowed"):
        lb.delay_table(scope[1]["replay"], "radar")


def test_command_line_refuses_an_unknown_action_before_any_work(tmp_path):
    with pytest.raises(SystemExit, match="ACTION 'breaks2': allowed: faultfree, breaks"):
        lb.main(["breaks2", str(tmp_path / "x")])
    assert not (tmp_path / "x").exists()
