"""Cases the frequency-domain screen clears are "screened" in the store and count in operability."""

from __future__ import annotations

import math

import numpy as np
import pytest

import posmoor.batch as batch
from posmoor.analysis.operability import evaluate
from posmoor.batch.screen import screen_scenario

REF = 10800.0  # the operability's reference duration (a 3-hour sea state) [s]


def _plan(offset_limit: float, margin: float = 0.2) -> dict:
    return {
        "name": "scr-op",
        "base": "default",
        "set": ["duration=20", "output.interval=1.0"],
        "product": {
            "sea_state": [{"waves.hs": 2.0, "waves.tp": 8.8}, {"waves.hs": 5.0, "waves.tp": 10.5}],
            "heading": [{"label": "180", "waves.direction_deg": 180.0}],
            "mode": [{"label": "passive"}],
            "seed": [1, 2, 3],
        },
        "operability": {
            "criteria": {"offset": offset_limit, "line_utilisation": None, "roll_pitch_deg": None},
            "series_years": 2,
        },
        "screen": {"margin": margin},
    }


def _rayleigh_mpm(mean: float, var: float, m2: float, duration: float) -> float:
    """Most probable maximum of a narrow-band Gaussian process (Rayleigh peaks)."""
    tz = 2.0 * math.pi * math.sqrt(var / m2)
    return mean + math.sqrt(var) * math.sqrt(2.0 * math.log(duration / tz))


def test_cleared_cells_are_screened_in_the_store_and_judged_by_the_screen(tmp_path):
    ex = batch.expand(*batch.load_plan(_plan(100.0)))
    by_hs = {}
    for c in ex.cases:
        by_hs.setdefault(c.scenario.waves.hs, []).append(screen_scenario(c.scenario))
    # the 3-hour offset maxima of the Hs 5 m seeds; put the limit on the largest of them, so
    # that Hs 5 m is inside the margin (runs in time domain) and Hs 2 m is clear of it
    off5 = max(r.maxima(REF)["offset_max"] for r in by_hs[5.0])
    off2 = max(r.maxima(REF)["offset_max"] for r in by_hs[2.0])
    assert off2 < 0.8 * off5  # otherwise the test's premise does not hold
    plan = _plan(float(off5))
    store = tmp_path / "store"
    rep = batch.run(plan, store, serial=True, progress=False)
    ds = batch.open(store)
    st = ds["status"].squeeze(("heading", "mode")).values
    np.testing.assert_array_equal(st, [[3, 3, 3], [1, 1, 1]])
    assert ds.attrs["n_screened"] == 3 and len(rep.computed) == 3
    # the stored estimates are the screen's moments; their 3-hour maximum is the Rayleigh
    # most probable maximum mean + sigma sqrt(2 ln(T / Tz)), computed here by hand
    cell = ds.isel(sea_state=0, heading=0, mode=0)
    hand = [
        _rayleigh_mpm(
            float(cell.screen_offset_mean[s, 0]),
            float(cell.screen_offset_var[s, 0]),
            float(cell.screen_offset_m2[s, 0]),
            REF,
        )
        for s in range(3)
    ]
    assert max(hand) == pytest.approx(off2, rel=1e-12)
    # a screened case has no TD record (NaN); a TD-run one keeps its screen estimates too
    assert np.isnan(ds.offset_max.isel(sea_state=0)).all()
    assert np.isfinite(ds.screen_offset_mean.isel(sea_state=1)).all()
    by = ds.decided_by.squeeze(("heading", "mode")).values
    assert (by[0] == "screen").all() and (by[1] == "time_domain").all()

    res = evaluate(ds, plan["operability"], case_duration=20.0).dataset
    assert bool(res.screened[0, 0, 0]) and not bool(res.screened[1, 0, 0])
    assert bool(res.passed[0, 0, 0])  # a clear pass by the screen passes
    est = res.estimate.sel(criterion="offset")
    assert float(est[0, 0, 0]) == pytest.approx(max(hand), rel=1e-12)
    assert float(res.estimate_lo.sel(criterion="offset")[0, 0, 0]) == float(est[0, 0, 0])
    assert float(res.operability.sel(mode="passive")) > 0.0  # Hs 2 m counts as workable

    # a rerun computes nothing and keeps the screened cases
    rep2 = batch.run(plan, store, serial=True, progress=False)
    assert not rep2.computed and rep2.skipped == 3 and len(rep2.screened) == 3


def test_a_clear_fail_by_the_screen_fails_its_cell_and_a_mixed_cell_runs_in_full(tmp_path):
    ex = batch.expand(*batch.load_plan(_plan(100.0)))
    off = {}
    for c in ex.cases:
        off.setdefault(c.scenario.waves.hs, []).append(
            screen_scenario(c.scenario).maxima(REF)["offset_max"]
        )
    # a watch circle well inside Hs 2 m's screened offset: both sea states are clear fails
    lim = 0.5 * min(off[2.0])
    plan = _plan(float(lim))
    rows = batch.screen_plan(batch.expand(*batch.load_plan(plan)))
    assert {r["decision"] for r in rows} == {"fail"}
    assert all(r["maxima_over_s"] == REF for r in rows)
    rep = batch.run(plan, tmp_path / "s", serial=True, progress=False)
    assert not rep.computed
    res = evaluate(batch.open(tmp_path / "s"), plan["operability"], case_duration=20.0).dataset
    assert bool(res.screened.all()) and not bool(res.passed.any())
    assert float(res.hs_limit[0, 0]) == 0.0  # the smallest state fails: nothing workable

    # a limit between the seeds' screened offsets of one cell: that cell's seeds disagree
    # (pass / run), so all three run in time domain
    o = sorted(off[5.0])
    mixed = _plan(float(0.5 * (o[0] + o[-1])), margin=1e-6)
    rows = batch.screen_plan(batch.expand(*batch.load_plan(mixed)))
    dec5 = {r["decision"] for r in rows if "waves.hs=5.0" in r["label"]}
    assert dec5 == {"run"}
