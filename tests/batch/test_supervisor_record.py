"""The batch record of a case with the mode supervisor keeps its modes (issue 14).

Checked against the supervisor's own event log (every mode switch is logged with its time,
independently of the recorded mode samples) and against the fuel of the whole record: the
modes' fuel shares add up to it.
"""

from __future__ import annotations

import json

import numpy as np
import pytest

import posmoor.batch as batch
from posmoor.analysis.operability import evaluate
from posmoor.batch.extract import case_record
from posmoor.batch.plan import case_hash, record_spec

DURATION, TRANSIENT, STARTUP = 150.0, 5.0, 10.0  # [s] it switches at 20 s (its dwell time)


def _plan() -> dict:
    study = batch.load_plan("operability-north-sea")[0]
    sup = dict(study.product["mode"][2])  # the study's supervisor mode
    sup["supervisor"] = dict(sup["supervisor"], dwell_time=20.0)  # [s] switch within the run
    sup["detection"] = dict(sup["detection"], mean_load_time_constant=20.0)  # [s]
    return {
        "name": "sup-record",
        "base": "thesis-study",
        "set": [f"duration={DURATION}", f"startup={STARTUP}", "ramp=5"],
        "transient": TRANSIENT,
        "product": {
            "sea_state": [study.product["sea_state"][4]],  # Hs 10 m: passive, then positioning
            "heading": [study.product["heading"][0]],
            "mode": [{"label": "pm"}, sup],
            "seed": [1],
        },
        "operability": {"site": "north-sea", "series_years": 2},
    }


@pytest.fixture(scope="module")
def sup_case(tmp_path_factory):
    from posmoor.simulation.engine import simulate

    ex = batch.expand(*batch.load_plan(_plan()))
    c = next(c for c in ex.cases if "supervisor" in c.label)
    res = simulate(c.scenario)
    return ex, res, case_record(res, TRANSIENT)


def test_time_in_each_mode_and_switches_agree_with_the_supervisors_event_log(sup_case):
    ex, res, rec = sup_case
    t = res.dataset.time.values
    t = t[t >= max(TRANSIENT, STARTUP)]  # the record: the start-up and transient left out
    dt = float(t[1] - t[0])
    events = json.loads(res.dataset.attrs["events"])
    sw = [(te, txt) for te, txt in events if txt.startswith("mode-switch")]
    inside = [(te, txt) for te, txt in sw if t[0] < te <= t[-1]]
    assert len(inside) >= 1  # the premise: the supervisor switched within the record
    assert int(rec.mode_switches) == len(inside)
    # the mode between the logged switches, clipped to the record: time in each mode
    mode = "passive"  # the plan's initial mode
    edges = [(float(t[0]), None)]
    for te, txt in sw:
        new = txt.split(": ", 1)[1].split(" -> ")[1].split(":")[0]
        if te <= t[0]:
            mode = new
        else:
            edges.append((te, new))
    expect: dict[str, float] = {}
    for (ta, _), (tb, new) in zip(edges, [*edges[1:], (float(t[-1]) + dt, None)], strict=True):
        expect[mode] = expect.get(mode, 0.0) + (tb - ta)
        mode = new or mode
    got = dict(zip(rec.supervisor_mode.values, rec.mode_time.values, strict=True))
    for m, v in got.items():
        assert v == pytest.approx(expect.get(m, 0.0), abs=(len(inside) + 1) * dt), m
    assert float(rec.mode_time_fraction.sum()) == pytest.approx(1.0, abs=1e-12)


def test_fuel_by_mode_adds_up_to_the_records_fuel(sup_case):
    from posmoor.thrusters.blocks import fuel_summary

    ex, res, rec = sup_case
    ds = res.dataset.isel(time=np.flatnonzero(res.dataset.time.values >= max(TRANSIENT, STARTUP)))
    whole = fuel_summary(ds, res.scenario.thrusters)["fuel_tonnes_per_day"]
    by = rec.fuel_tonnes_per_day_by_mode.values
    assert float(by.sum()) == pytest.approx(whole, rel=1e-9)
    assert (by[rec.mode_time.values == 0.0] == 0.0).all()
    assert (by[rec.mode_time.values > 0.0] > 0.0).all()


def test_only_supervisor_cases_get_new_hashes_and_open_and_operability_give_the_modes(
    sup_case, tmp_path
):
    ex, res, rec = sup_case
    spec = record_spec(ex.plan)
    pm, sup = ex.cases
    assert pm.hash == case_hash(pm.scenario, spec)  # a PM case keeps its hash
    assert sup.hash != case_hash(sup.scenario, spec)  # a supervisor case's record grew
    # a store with the supervisor case's record (computed above) and the PM case's
    from posmoor.batch.store import Store

    st = Store(tmp_path / "s")
    st.register(ex)
    st.write_case(sup.hash, rec)
    pm_rec = rec.drop_vars(
        ["mode_time_fraction", "mode_time", "mode_switches", "fuel_tonnes_per_day_by_mode"]
    ).drop_dims("supervisor_mode")
    st.write_case(pm.hash, pm_rec)
    ds = batch.open(tmp_path / "s")
    m = ds.mode_time.squeeze(("sea_state", "heading", "seed"))
    assert np.isnan(m.sel(mode="pm")).all()  # the PM case has no supervisor modes
    np.testing.assert_array_equal(m.sel(mode="supervisor").values, rec.mode_time.values)
    op = evaluate(ds, ex.plan.operability, DURATION - TRANSIENT)
    d = op.dataset
    hours = d.supervisor_hours_per_year.sel(mode="supervisor")
    # one sea state: the year's hours in each mode are the record's time fractions
    np.testing.assert_allclose(hours.values, 8766.0 * rec.mode_time_fraction.values, rtol=1e-9)
    fuel = d.supervisor_fuel_tonnes_per_year.sel(mode="supervisor")
    assert float(fuel.sum()) == pytest.approx(
        365.25 * float(rec.fuel_tonnes_per_day_by_mode.sum()), rel=1e-9
    )
    assert np.isnan(d.supervisor_hours_per_year.sel(mode="pm")).all()
    summ = op.summary()["modes"]["supervisor"]
    assert set(summ["supervisor_modes"]) == set(rec.supervisor_mode.values)


def test_the_hotel_load_is_its_own_part_of_the_annual_fuel_and_of_each_mode(sup_case, tmp_path):
    """The hotel load's part of the fuel (issue 14's figure): in the supervisor's passive mode
    the thrusters are idle, so its recorded fuel rate there is the hotel load alone, which
    :func:`posmoor.batch.hotel_fuel_per_day` computes from the power plant; a mode with no
    thrusters counts none. The hotel parts add up, and the plots split the bars by them."""
    from posmoor.analysis.operability import plot
    from posmoor.batch.store import Store

    ex, res, rec = sup_case
    rates = batch.hotel_fuel_per_day(ex)
    assert set(rates) == {"pm", "supervisor"} and rates["pm"] == rates["supervisor"] > 0.0
    frac = dict(zip(rec.supervisor_mode.values, rec.mode_time_fraction.values, strict=True))
    by = dict(zip(rec.supervisor_mode.values, rec.fuel_tonnes_per_day_by_mode.values, strict=True))
    assert frac["passive"] > 0.0  # the premise: some of the record in passive mode
    assert by["passive"] / frac["passive"] == pytest.approx(rates["supervisor"], rel=1e-9)
    assert batch.hotel_fuel_per_day(dict(_plan(), product={**_plan()["product"], "mode": [
        {"label": "passive", "control": None, "thrusters": None, "sensors": None,
         "observer": None}]}))["passive"] == 0.0  # fmt: skip
    st = Store(tmp_path / "s")
    st.register(ex)
    pm, sup = ex.cases
    st.write_case(sup.hash, rec)
    st.write_case(
        pm.hash,
        rec.drop_vars(
            ["mode_time_fraction", "mode_time", "mode_switches", "fuel_tonnes_per_day_by_mode"]
        ).drop_dims("supervisor_mode"),
    )
    ds = batch.open(tmp_path / "s")
    with pytest.raises(ValueError, match=r"no rate for the plan's modes \['supervisor'\]"):
        evaluate(ds, ex.plan.operability, DURATION - TRANSIENT, {"pm": rates["pm"]})
    op = evaluate(ds, ex.plan.operability, DURATION - TRANSIENT, rates)
    d = op.dataset
    for m in ("pm", "supervisor"):  # the plant carries the hotel load all year
        assert float(d.hotel_fuel_tonnes_per_year.sel(mode=m)) == pytest.approx(
            365.25 * rates[m], rel=1e-9
        )
    hot = d.supervisor_hotel_fuel_tonnes_per_year.sel(mode="supervisor")
    hours = d.supervisor_hours_per_year.sel(mode="supervisor")
    np.testing.assert_allclose(hot.values, rates["supervisor"] * hours.values / 24.0, rtol=1e-12)
    assert float(hot.sum()) == pytest.approx(
        float(d.hotel_fuel_tonnes_per_year.sel(mode="supervisor"))
    )
    # in every mode the thrusters burn on top of the hotel load, never less than it
    fuel = d.supervisor_fuel_tonnes_per_year.sel(mode="supervisor")
    assert (fuel.values >= hot.values * (1 - 1e-9)).all()
    summ = op.summary()["modes"]["supervisor"]
    assert summ["supervisor_modes"]["passive"]["hotel_fuel_tonnes_per_year"] == pytest.approx(
        summ["supervisor_modes"]["passive"]["fuel_tonnes_per_year"], rel=1e-9
    )
    files = plot(op, tmp_path / "p")
    names = {f.name for f in files}
    assert {"annual_fuel.png", "supervisor_fuel_by_mode.png"} <= names
    for f in files:
        assert f.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
