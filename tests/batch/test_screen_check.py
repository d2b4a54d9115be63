"""A plan's screen decides the clear cases, records them as such and is checked by time domain.

The fact: a case the frequency-domain screen decides (``decided_by: screen``) is decided as the
time domain decides it. The test's plan has four sea states of a passive rig with no wind or
current (the mean offset is the waves' drift, ~Hs^2): Hs 2 and 3 m clear passes, Hs 5 m at the
limit (runs), Hs 7 m a clear fail. The check subset (the decided cells nearest the margin:
Hs 3 m and Hs 7 m) also runs in time domain, whose records must give the screen's verdicts;
Hs 2 m stays decided by the screen alone.
"""

from __future__ import annotations

import csv

import numpy as np
import pytest

import posmoor.batch as batch
from posmoor.analysis.operability import evaluate
from posmoor.batch import BatchError

DURATION, TRANSIENT = 300.0, 100.0  # [s] each case, and the start left out of its record
RECORD = DURATION - TRANSIENT  # [s]


def _plan(offset_limit: float, check: int = 2) -> dict:
    return {
        "name": "scr-check",
        "base": "default",
        "set": [f"duration={DURATION}", "output.interval=1.0", "wind.speed=0", "current.speed=0"],
        "transient": TRANSIENT,
        "product": {
            "sea_state": [
                {"waves.hs": 2.0, "waves.tp": 8.8},
                {"waves.hs": 3.0, "waves.tp": 9.5},
                {"waves.hs": 5.0, "waves.tp": 10.5},
                {"waves.hs": 7.0, "waves.tp": 11.5},
            ],
            "heading": [{"label": "180", "waves.direction_deg": 180.0}],
            "mode": [{"label": "passive"}],
            "seed": [1, 2],
        },
        "operability": {
            "criteria": {
                "offset": offset_limit,
                "line_utilisation": None,
                "roll_pitch_deg": None,
                "thruster_utilisation": None,
            },
            # the screen's maxima and the time domain's over the same record: with two seeds
            # the time domain's estimate is the larger seed maximum (no extrapolation)
            "reference_duration": RECORD,
            "series_years": 2,
        },
        "screen": {"margin": 0.2, "check": check},
    }


@pytest.fixture(scope="module")
def checked(tmp_path_factory):
    # the limit at the Hs 5 m cell's screened offset: that cell is inside the margin
    rows = batch.screen_plan(batch.expand(*batch.load_plan(_plan(100.0))))
    off = {}
    for r in rows:
        off.setdefault(r["label"].split()[0], []).append(r["offset_max_m"])
    lim = max(off["sea_state=waves.hs=5.0,waves.tp=10.5"])
    plan = _plan(float(lim))
    store = tmp_path_factory.mktemp("scr") / "store"
    rep = batch.run(plan, store, serial=True, progress=False)
    return plan, lim, rep, batch.open(store), store


def test_screen_decides_the_clear_cases_and_records_them_as_decided_by_the_screen(checked):
    plan, lim, rep, ds, _ = checked
    dec = ds.screen_decision.squeeze(("heading", "mode")).values
    assert (dec[:, 0] == dec[:, 1]).all()  # a cell's seeds are decided together
    assert list(dec[:, 0]) == ["pass", "pass", "run", "fail"]
    by = ds.decided_by.squeeze(("heading", "mode")).values
    # Hs 2 m decided by the screen (not run); Hs 3 and 7 m decided, but the check subset
    assert list(by[:, 0]) == ["screen", "time_domain", "time_domain", "time_domain"]
    assert bool(ds.screen_check.squeeze(("heading", "mode"))[[1, 3]].all())
    assert not bool(ds.screen_check.squeeze(("heading", "mode"))[[0, 2]].any())
    assert ds.attrs["n_screened"] == 2 and len(rep.computed) == 6
    assert set(rep.screened.values()) == {"pass"} and len(rep.checked) == 4
    # every screened case keeps the screen's values, and its ratio is the screened offset over
    # the limit (pass < 0.8, fail > 1.2)
    r = ds.screen_ratio.squeeze(("heading", "mode")).values
    assert np.isfinite(ds.screen_offset_mean).all()
    assert (r[:2] < 0.8).all() and (r[3] > 1.2).all() and (abs(r[2] - 1.0) <= 0.2).all()
    # a screen-decided case has no time-domain record
    assert np.isnan(ds.offset_max.isel(sea_state=0)).all()
    # the plan's CSV says the same
    with (checked[4] / "screen" / "scr-check.csv").open() as fh:
        csv_rows = list(csv.DictReader(fh))
    assert sum(r["check"] == "True" for r in csv_rows) == 4
    assert [r["decision"] for r in csv_rows].count("pass") == 4


def test_screened_passes_pass_and_screened_fails_fail_in_time_domain(checked):
    plan, lim, _, ds, _ = checked
    off = ds.offset_max.squeeze(("heading", "mode")).values  # time domain, per seed
    # the directly read fact: the screened pass (Hs 3 m) stays inside the watch circle over
    # its record in every seed, the screened fail (Hs 7 m) leaves it
    assert (off[1] < lim).all()
    assert (off[3] > lim).any()
    res = evaluate(ds, plan["operability"], case_duration=RECORD).dataset
    chk = res.screen_checked.squeeze(("heading", "mode")).values
    assert list(chk) == [False, True, False, True]
    assert bool(res.screen_agrees.sel(mode="passive").squeeze()[1]) and bool(
        res.screen_agrees.sel(mode="passive").squeeze()[3]
    )
    passed = res.passed.squeeze(("heading", "mode")).values
    assert list(passed) == [True, True, bool(passed[2]), False]
    assert bool(res.screened.squeeze()[0]) and not bool(res.screened.squeeze()[1])


def test_a_rerun_keeps_the_decisions_and_computes_nothing(checked):
    plan, _, _, ds, store = checked
    rep = batch.run(plan, store, serial=True, progress=False)
    assert not rep.computed and len(rep.screened) == 2
    again = batch.open(store)
    np.testing.assert_array_equal(again.decided_by.values, ds.decided_by.values)


def test_bad_screen_criteria_and_extends_are_refused_naming_the_field():
    base = _plan(10.0)
    with pytest.raises(BatchError) as e:
        batch.load_plan(dict(base, screen={"criteria": ["thruster_utilisation"]}))
    assert "screen.criteria" in str(e.value) and "thruster_utilisation" in str(e.value)
    with pytest.raises(BatchError) as e:
        batch.load_plan(dict(base, screen={"check": -1}))
    assert "screen.check" in str(e.value)
    with pytest.raises(BatchError) as e:
        batch.load_plan(dict(base, extends="operability-nort-sea"))
    assert "extends" in str(e.value) and "did you mean 'operability-north-sea'" in str(e.value)


def test_the_screened_builtin_plan_extends_the_study_and_shares_its_cases():
    main = batch.load_plan("operability-north-sea")[0]
    scr = batch.load_plan("operability-north-sea-screened")[0]
    assert scr.screen is not None and scr.screen.check > 0 and main.screen is None
    # every key that makes a case is the study's, so the cases and their hashes are the same
    # (a case's hash is of its scenario and record spec: tests/batch/test_batch.py)
    keys = ("base", "set", "product", "cases", "transient", "store_timeseries", "operability")
    assert {k: getattr(scr, k) for k in keys} == {k: getattr(main, k) for k in keys}
    assert scr.name != main.name and scr.version == main.version
