"""The two study pages (docs/closed-loop-study.md, docs/reliability-study.md) from their data.

Each page is its notebook rendered (posmoor.studies.notebook) and keeps the notebook's code
cells, so these tests run the page's own code, read from docs/: on the committed results it
must give every table the page shows, byte for byte (and the committed tables.md and CSV); on
a short case it must run the study's simulations end to end.
"""

from __future__ import annotations

import json
import math
import shutil
from pathlib import Path

import pytest

from posmoor.studies.notebook import run_code
from posmoor.studies.pages import table_sections
from posmoor.studies.reliability_report import write_csv

ROOT = Path(__file__).resolve().parents[2]
DOCS = ROOT / "docs"
CLOSED_LOOP = DOCS / "figures" / "closed-loop"


def _page(name: str) -> str:
    return (DOCS / name).read_text(encoding="utf-8")


def _page_tables(text: str) -> list[str]:
    """Every pipe table of a Markdown text (consecutive lines starting with ``|``)."""
    out, block = [], []
    for line in [*text.splitlines(), ""]:
        if line.startswith("|"):
            block.append(line)
        elif block:
            out.append("\n".join(block))
            block = []
    return out


def test_closed_loop_page_tables_come_from_the_committed_runs(tmp_path):
    for name in ("full.json", "model.json", "stability.json"):
        shutil.copy(CLOSED_LOOP / name, tmp_path / name)
    page = _page("closed-loop-study.md")
    scope = run_code(page, {"FIGURES": str(tmp_path)}, folder=tmp_path)
    text = scope["text"]
    assert text == (CLOSED_LOOP / "tables.md").read_text()  # the committed tables.md
    assert sorted(p.name for p in tmp_path.iterdir()) == [
        "full.json",
        "model.json",
        "stability.json",
    ]
    made = [t for ts in table_sections(text).values() for t in ts]
    made += [
        scope["band_table"](text, s, scope["SIGNALS"], scope["BANDS"])
        for s in ("thesis-study", "thesis-study-harsh")
    ]
    shown = _page_tables(page)
    from_data = [t for t in shown if t in made]
    # Table 4.4 x 2 sea states, band stds x 2, model scale, model verdict, default modes x 2
    assert len(from_data) == 8
    # the two others are prose: the variants of the set-up and the benchmark's shares
    rest = [t.splitlines()[0] for t in shown if t not in made]
    assert rest == [
        "| variant | overrides | what it isolates |",
        "| part | sample time [s] | calls | time [s] | share [%] | per call [us] |",
    ]
    assert "| Max offset | 17.16 | 4.485 |" in page  # a number of the page, from full.json


def test_reliability_page_tables_and_csv_come_from_the_committed_results(tmp_path):
    results = DOCS / "figures" / "reliability" / "results.json"
    shutil.copy(results, tmp_path / "results.json")
    page = _page("reliability-study.md")
    params = {"RESULTS": str(tmp_path / "results.json"), "OUT": str(tmp_path / "out")}
    scope = run_code(page, params, folder=tmp_path)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["results.json"]  # renders only
    csv = tmp_path / "reliability-study.csv"
    write_csv(scope["runs"], csv)
    assert csv.read_text() == (DOCS / "reliability-study.csv").read_text()
    tables = scope["tables"]
    assert sorted(tables) == ["bs", "line-break", "loops", "qp", "qp-lb", "storm", "survey"]
    for name, table in tables.items():
        assert table in page, name
    # the prose's numbers come from the same rows: e.g. the passive storm's worst line
    sp = scope["sp"]
    assert f"the passive worst line reaches {sp['max_util']:.2f} MBL" in page
    assert f"({scope['MN'](sp):.2f} MN, line\n{sp['max_tension_line']})" in page
    assert len(scope["runs"].rows) == 27


@pytest.fixture(scope="module")
def closed_loop_short(tmp_path_factory):
    out = tmp_path_factory.mktemp("closed-loop")
    params = {
        "RUN": ("full", "model"),
        "DURATION": 30.0,
        "ONLY": ["passive", "pid"],
        "JOBS": 1,
        "FIGURES": str(out),
    }
    return out, run_code(_page("closed-loop-study.md"), params, folder=out)


@pytest.mark.filterwarnings("error::UserWarning")  # e.g. Welch's segment longer than the case
def test_closed_loop_study_runs_end_to_end_on_a_short_case(closed_loop_short):
    out, scope = closed_loop_short
    full = json.loads((out / "full.json").read_text())
    assert sorted(full) == ["thesis-study", "thesis-study-harsh"]
    for scen, r in full.items():
        rows = {x["variant"]: x for x in r["rows"]}
        assert sorted(rows) == ["passive", "pid"]
        # passive: no thrusters, no thruster power, and the generators carry the 3 MW hotel
        # load alone (26 t/day, as the page says); the PID's thrusters burn more
        assert math.isnan(rows["passive"]["power_max_settled"])
        assert rows["passive"]["fuel_t_per_day_with_hotel"] == pytest.approx(26.0, abs=0.5)
        assert rows["pid"]["fuel_t_per_day_thrusters"] > 0.0
        assert (
            rows["pid"]["fuel_t_per_day_with_hotel"] > rows["passive"]["fuel_t_per_day_with_hotel"]
        )
        assert (out / scen / "comparison.png").is_file() and (out / scen / "spectra.png").is_file()
    model = json.loads((out / "model.json").read_text())
    assert sorted(model) == ["passive", "pid"]
    # neither runs RPD, so neither adds damping
    assert all(row["roll_added_damping_estimate"] == 0.0 for row in model.values())
    assert (out / "model-tank-rpd-spectra.png").is_file()
    assert "thesis-study (Hs 5 m, Tp 7.854 s), Table 4.4 style" in scope["text"]
    assert (out / "tables.md").read_text() == scope["text"]


@pytest.mark.filterwarnings("error::UserWarning")  # e.g. a legend with nothing to label
def test_reliability_study_runs_end_to_end_on_a_short_case(tmp_path):
    only = [("storm", "fixed + PID"), ("lyapunov", "backstepping + observer, calm, f = 1")]
    params = {
        "RUN": True,
        "ONLY": only,
        "EXTRA": ["duration=120"],
        "WORKERS": 1,
        "RESULTS": str(tmp_path / "results.json"),
        "OUT": str(tmp_path),
    }
    scope = run_code(_page("reliability-study.md"), params, folder=tmp_path)
    runs = scope["runs"]
    assert [(r["case"], r["variant"]) for r in runs.rows] == only
    pid, calm = scope["spid"], scope["calm"]
    assert pid["duration"] == calm["duration"] == 120.0 and pid["thrust_mean"] > 0.0
    # released 30 m south in calm water with the law fully on, V decays (after the law's
    # transient) and the rig comes back towards the centre
    assert calm["V_last"] < 1e-2 * calm["V_max"]
    assert calm["max_offset"] == pytest.approx(30.0) and -30.0 < calm["mean_x"] < -5.0
    # the results file holds the numbers (no series) and reads back the same
    from posmoor.studies.reliability import code_version, load_results, results_commit

    rows, _ = load_results(tmp_path / "results.json")
    # the results name the code that made them (the page states it), as git describes it
    assert results_commit(tmp_path / "results.json") == code_version() == scope["made_with"]
    assert rows[0]["max_offset"] == pid["max_offset"] and "series" not in rows[0]
    assert (tmp_path / "reliability-study.csv").read_text().count("\n") == 3
    assert (tmp_path / "figures" / "reliability-comparison.png").is_file()


def test_reliability_study_refuses_a_run_it_does_not_have():
    from posmoor.studies.reliability import select_runs

    with pytest.raises(ValueError, match=r"\('storm', 'pid'\).* not in the study"):
        select_runs([("storm", "pid")])


def test_v_after_peak_finds_the_peak_and_the_increases_after_it():
    """On V = t exp(-t / 10) (peak at t = 10 s, V = 10/e) with one bump of 1e-3 J added at
    t = 30 s: the peak's time, and the one increase after it, of the bump's size."""
    import numpy as np

    from posmoor.studies.reliability import v_after_peak

    t = np.arange(0.0, 60.0, 0.5)
    v = t * np.exp(-t / 10.0)
    bump = 1e-3 + (v[60] - v[61])  # V(30.5) = V(30) + 1e-3
    v[61:] += bump
    r = v_after_peak(t, v)
    assert r["V_peak_time"] == 10.0
    assert r["V_steps_after_peak"] == t.size - 1 - 20
    assert r["V_increases_after_peak"] == 1
    assert r["V_largest_increase_after_peak"] == pytest.approx(1e-3, rel=1e-9)
    assert r["V_largest_increase_after_peak_rel"] == pytest.approx(1e-3 / (10 / math.e), rel=1e-9)


def test_reliability_observer_variants_feed_the_observer_estimate_back():
    """The study's scenarios say ``control.feedback: true-state`` (they have no observer); a
    variant with an observer must switch the law to ``eta_hat``/``nu_hat``, or the observer
    only runs alongside the true-state law (how the storm's gust + observer row lost its
    observer between 4868d5d and the wiring of bd525c0)."""
    from posmoor.control.backstepping import _FEEDBACK
    from posmoor.scenario.loader import load_scenario
    from posmoor.studies.reliability import CASES, RUNS

    with_observer = [job for job in RUNS if any(o.startswith("observer=") for o in job[2])]
    assert len(with_observer) == 4
    for case, name, ov in RUNS:
        sc = load_scenario(CASES.get(case, "storm-reliability"), ov)
        want = "observer" if (case, name, ov) in with_observer else "true-state"
        assert sc.control.feedback == want, (case, name)
    assert _FEEDBACK["observer"] == ("eta_hat", "nu_hat")  # what the law then reads
