"""The FDI study page (docs/fdi-refs-study.md) from its committed results.

The page is its notebook rendered (posmoor.studies.notebook) and keeps the notebook's code
cells, so this test runs the page's own code, read from docs/, on the committed results in
studies/out/: it must give every results table the page shows, and the page's claims (the
faulty unit excluded every time, no event in the fault-free hours) must hold in the data.
"""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest

from posmoor.studies import fdi_refs
from posmoor.studies.notebook import run_code

ROOT = Path(__file__).resolve().parents[2]
OUT = ROOT / "studies" / "out"
FILES = (fdi_refs.TWO_REF_FILE, fdi_refs.GYRO_FILE, fdi_refs.RATE_GYRO_FILE)


@pytest.fixture(scope="module")
def scope(tmp_path_factory):
    data = tmp_path_factory.mktemp("fdi")
    for name in FILES:
        shutil.copy(OUT / name, data / name)
    page = (ROOT / "docs" / "fdi-refs-study.md").read_text(encoding="utf-8")
    sc = run_code(page, {"DATA": str(data), "FIGURES": str(data / "fig")}, folder=data)
    assert sorted(p.name for p in data.iterdir()) == sorted(FILES)  # rendering runs nothing
    return page, sc


def test_every_results_table_of_the_page_comes_from_the_data(scope):
    page, sc = scope
    two, gyro, rate = sc["two"], sc["gyro"], sc["rate"]
    made = [
        fdi_refs.two_reference_table(two),
        fdi_refs.false_alarm_table(two),
        fdi_refs.three_reference_table(two),
        fdi_refs.gyro_table(gyro),
        fdi_refs.false_alarm_table(gyro),
        *fdi_refs.rate_gyro_tables(rate).values(),
    ]
    for table in made:
        assert table in page
    assert page.count("\n|---") == len(made)  # and no other table


def test_the_page_claims_hold_in_the_data(scope):
    _, sc = scope
    # every gyrocompass and rate-gyro fault excluded the faulty unit first
    assert (sc["gyro_right"], sc["gyro_cases"]) == (21, 21)
    assert (sc["rate_right"], sc["rate_cases"]) == (12, 12)
    rows = sc["rate"]
    assert all(r["false_before_onset"] == 0 for r in rows if r["study"] == "delay")
    free = [r for r in rows if r["study"] == "false-alarms"]
    assert sum(r["hours"] for r in free) >= 24.0 and all(r["events"] == [] for r in free)
    free = [r for r in rows if r["study"] == "false-alarms-closed-loop"]
    assert sum(r["hours"] for r in free) >= 24.0 and all(r["events"] == [] for r in free)
    assert all(not r["alarms_exclusions"] for r in sc["gyro"] if "alarms_exclusions" in r)
    # recovery pays: roll std with recovery within 1 % of the fault-free run, well below
    # the same fault without recovery
    cl = {r["case"]: r for r in rows if r["study"] == "closed-loop"}
    free_roll = cl["fault-free"]["roll_std_deg"]
    for fault in ("roll-rate drift", "unit 1 freeze"):
        rec, bad = cl[f"{fault}, recovery"], cl[f"{fault}, no recovery"]
        assert rec["roll_std_deg"] == pytest.approx(free_roll, rel=0.01)
        assert bad["roll_std_deg"] > 1.5 * rec["roll_std_deg"]
    # two references along the sea: isolation and detection before 1 m exclude each other
    b = sc["bound"]
    assert not b["within_1m_possible"]
    assert b["slowest_drift_isolated_along_sea_m_s"] > b["fastest_drift_detected_before_1m_m_s"]


def test_unknown_part_refused_before_anything_runs(tmp_path):
    with pytest.raises(ValueError, match="RUN = \\['gyros'\\]: unknown part; allowed: faults"):
        fdi_refs.run_parts(["gyro", "gyros"], tmp_path, tmp_path)
