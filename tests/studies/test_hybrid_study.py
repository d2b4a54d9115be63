"""The hybrid study page (docs/hybrid-study.md) and its stress case, on the committed data.

The page keeps its notebook's code cells, so this runs the page's own code with the
committed JSON: it must give the tables the committed ``hybrid-*.md`` files hold (written by
the study's report step from the same rows), byte for byte, and write nothing. The stress
case's scenario and metrics are checked without a 3-h run: the scenario differs from the
fuel plan's case by the rule and the bound only; the metrics count a hand-made record.
"""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

from posmoor.studies import hybrid
from posmoor.studies.notebook import run_code

ROOT = Path(__file__).resolve().parents[2]
DOCS = ROOT / "docs"
SUPERVISION = DOCS / "figures" / "supervision"


def test_hybrid_page_tables_come_from_the_committed_results(tmp_path):
    folder = tmp_path / "figures" / "supervision"
    folder.mkdir(parents=True)
    for name in hybrid.RESULTS.values():
        shutil.copy(SUPERVISION / name, folder / name)
    page = (DOCS / "hybrid-study.md").read_text(encoding="utf-8")
    scope = run_code(page, {"OUT": str(tmp_path)}, folder=tmp_path)
    assert sorted(p.name for p in folder.iterdir()) == sorted(hybrid.RESULTS.values())
    # the report step's own markdown of the same rows, committed beside the JSON
    assert scope["fuel_table"] == (SUPERVISION / "hybrid-fuel.md").read_text()
    storm_md = (SUPERVISION / "hybrid-storm-study.md").read_text()
    assert scope["storm_table"] + "\n" + scope["claim_table"] == storm_md
    for name in ("fuel_table", "storm_table", "claim_table", "stress_table"):
        assert scope[name] in page, name
    # numbers docs/supervision.md quotes: fuel 14 % of DP's, the storm's mean index 1.83,
    # forced positioning's peak with and without the bound
    assert "**14 %\n  of DP's**" in page
    assert "| mean | 34.5 / 34.5 (pid+rpd) ok | 3.97 / 3.97 (pid+rpd) ok | 1.83 / 1.83" in page
    # the stress case: without the bound it is the first recorded stress run (58.7 %, 21
    # positioning samples above 40 %, 1661 in positioning); the bound keeps the peak below
    # its 45 % steady-power cap on the same positioning stretches
    stress = scope["stress"]
    plain, bound = stress["plain"], stress["bound"]
    assert round(100 * plain["power_max_share"], 1) == 58.7
    assert plain["positioning_samples_above_peak_share"] == 21
    assert plain["positioning_samples"] == bound["positioning_samples"] == 1661
    assert bound["power_max_share"] < 0.45
    assert bound["positioning_samples_above_peak_share"] < 10


def test_run_parts_names_an_unknown_part_before_running():
    with pytest.raises(ValueError, match=r"RUN = \['fual'\]: unknown part; allowed: fuel"):
        hybrid.run_parts(("report", "fual"), "nowhere", "nowhere")


def test_stress_scenario_changes_the_positioning_rule_and_the_bound_only():
    from posmoor.batch.plan import expand
    from posmoor.batch.runner import _loaded

    ex = expand(*_loaded(str(hybrid.PLANS["fuel"])))
    case = next(c for c in ex.cases if c.label == "seed=3 mode=hybrid")
    base = case.scenario.model_dump(mode="json")
    for bound in (True, False):
        d = hybrid.stress_scenario(bound).model_dump(mode="json")
        rule = next(r for r in d["supervisor"]["rules"] if r["mode"] == "positioning")
        assert (rule["threshold"], rule["hysteresis"]) == (12.0, 4.0)  # release at 8 m
        assert (d["thrusters"]["thrust_sum_bound"] is not None) is bound
        d["supervisor"]["rules"] = base["supervisor"]["rules"]
        d["thrusters"]["thrust_sum_bound"] = base["thrusters"]["thrust_sum_bound"]
        assert d == base


def test_stress_metrics_count_positioning_peaks_on_a_made_record():
    installed = 32e6
    t = np.arange(10.0)
    mode = np.array([0, 1, 2, 2, 1, 2, 2, 2, 1, 1])  # two entries into positioning, 5 samples
    total = np.array([1, 2, 14, 10, 30, 13, 12, 2, 1, 1]) * 1e6  # [W]
    power = np.stack([total / 2, total / 2], axis=1)
    eta = np.zeros((10, 6))
    eta[:, 0] = np.arange(10.0)
    ds = xr.Dataset(
        {
            "mode": ("time", mode),
            "power": (("time", "thruster"), power),
            "eta": (("time", "dof"), eta),
        },
        coords={"time": t},
        attrs={"startup_s": 1.0},  # the first sample is the start-up, left out
    )
    m = hybrid.stress_metrics(ds, None, installed)
    assert m["power_max_share"] == pytest.approx(30 / 32)  # in damping: counts for the peak
    assert m["positioning_samples_above_peak_share"] == 2  # 14 and 13 MW > 12.8 MW
    assert m["positioning_samples"] == 5
    assert m["positioning_entries"] == 2
    assert m["positioning_hours"] == pytest.approx(5 / 3600)
    assert m["offset_max_in_positioning_m"] == 7.0
    assert m["offset_max_m"] == 9.0
    assert m["power_mean_MW"] == pytest.approx(np.mean(total[1:]) / 1e6)
