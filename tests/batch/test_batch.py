"""Batch plans, the store and the runner: resumability, sharing, order independence, bad input."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import yaml

import posmoor.batch as batch
from posmoor.batch import BatchError

ROOT = Path(__file__).resolve().parents[2]

# 4 short cases of the default scenario (passive, quasi-static north-sea lines)
SMALL = {
    "name": "small",
    "version": 1,
    "base": "default",
    "set": ["duration=20", "output.interval=1.0"],
    "product": {"waves.hs": [3.0, 5.0], "seed": [1, 2]},
}


def _same(a, b) -> None:
    """Two batch datasets hold the same numbers, bit for bit."""
    for v in ("offset_max", "tension_max", "eta_std", "roll_pitch_max", "line_utilisation_max"):
        np.testing.assert_array_equal(a[v].values, b[v].values, err_msg=v)


def test_plan_expands_to_validated_cases_with_content_hashes():
    ex = batch.expand(*batch.load_plan(SMALL))
    assert ex.shape == (2, 2) and len(ex.cases) == 4
    assert {c.scenario.waves.hs for c in ex.cases} == {3.0, 5.0}
    assert {c.scenario.seed for c in ex.cases} == {1, 2}
    assert len({c.hash for c in ex.cases}) == 4
    # the hash is of the content: the same case from another plan (other name) has the same one
    other = dict(SMALL, name="other", product={"seed": [2], "waves.hs": [5.0]})
    h = batch.expand(*batch.load_plan(other)).cases[0].hash
    assert h in {c.hash for c in ex.cases}


def test_unknown_override_key_is_refused_with_did_you_mean():
    bad = dict(SMALL, product={"waves.hss": [3.0]})
    with pytest.raises(BatchError) as e:
        batch.expand(*batch.load_plan(bad))
    msg = str(e.value)
    assert "waves.hss" in msg and "did you mean 'hs'" in msg


def test_out_of_range_value_names_the_case_and_the_field():
    bad = dict(SMALL, product={"waves.hs": [3.0, -1.0]})
    with pytest.raises(BatchError) as e:
        batch.expand(*batch.load_plan(bad))
    assert "waves.hs=-1.0" in str(e.value) and "waves.hs = -1.0" in str(e.value)


def test_empty_product_axis_and_unknown_plan_key_are_refused():
    with pytest.raises(BatchError, match="'seed' has no values"):
        batch.load_plan(dict(SMALL, product={"seed": []}))
    with pytest.raises(BatchError, match="did you mean 'product'"):
        batch.load_plan({**SMALL, "prodct": {}})
    with pytest.raises(BatchError, match="not a mapping of key paths"):
        batch.expand(*batch.load_plan(dict(SMALL, product={"sea_state": [5.0]})))


def test_builtin_plans_are_valid():
    assert {"quick", "operability-north-sea"} <= set(batch.builtin_names())
    for name in batch.builtin_names():
        ex = batch.expand(*batch.load_plan(name))
        assert len(ex.cases) >= 8
    with pytest.raises(BatchError, match="did you mean 'quick'"):
        batch.builtin_text("quik")


def test_serial_run_stores_each_case_and_a_rerun_computes_nothing(tmp_path):
    rep = batch.run(SMALL, tmp_path / "s", serial=True, progress=False)
    assert rep.total == 4 and len(rep.computed) == 4 and not rep.failed
    ds = batch.open(tmp_path / "s")
    assert ds["offset_max"].dims == ("waves.hs", "seed")
    assert (ds["status"] == 1).all()
    # physics sanity: a higher sea moves the rig more (same seeds)
    assert (
        ds["eta_std"].sel(dof="surge", **{"waves.hs": 5.0})
        > ds["eta_std"].sel(dof="surge", **{"waves.hs": 3.0})
    ).all()
    mtimes = {p: p.stat().st_mtime_ns for p in (tmp_path / "s" / "cases").glob("*.nc")}
    rep2 = batch.run(SMALL, tmp_path / "s", serial=True, progress=False)
    assert rep2.skipped == 4 and rep2.computed == []
    assert mtimes == {p: p.stat().st_mtime_ns for p in (tmp_path / "s" / "cases").glob("*.nc")}


def test_two_plans_share_a_case_and_its_result(tmp_path):
    batch.run(SMALL, tmp_path / "s", serial=True, progress=False)
    other = dict(SMALL, name="other", product={"waves.hs": [5.0, 4.0], "seed": [2]})
    rep = batch.run(other, tmp_path / "s", serial=True, progress=False)
    assert rep.skipped == 1 and len(rep.computed) == 1
    a = batch.open(tmp_path / "s", "small").sel({"waves.hs": 5.0, "seed": 2})
    b = batch.open(tmp_path / "s", "other").sel({"waves.hs": 5.0, "seed": 2})
    np.testing.assert_array_equal(a.tension_max.values, b.tension_max.values)
    with pytest.raises(BatchError, match="holds plans other, small"):
        batch.open(tmp_path / "s")


def test_store_of_another_plan_version_is_detected(tmp_path):
    batch.run(SMALL, tmp_path / "s", serial=True, progress=False)
    changed = dict(SMALL, version=2, product={"waves.hs": [3.0, 5.0, 4.0], "seed": [1, 2]})
    with pytest.raises(BatchError) as e:
        batch.run(changed, tmp_path / "s", serial=True, progress=False)
    msg = str(e.value)
    assert "version 1" in msg and "version 2" in msg and "--replace-plan" in msg
    rep = batch.run(changed, tmp_path / "s", serial=True, progress=False, replace_plan=True)
    assert rep.skipped == 4 and len(rep.computed) == 2  # the shared cases are kept
    # a folder that is not a store, and a store of another format
    (tmp_path / "junk").mkdir()
    (tmp_path / "junk" / "x.txt").write_text("x")
    with pytest.raises(BatchError, match="not a batch store"):
        batch.run(SMALL, tmp_path / "junk", serial=True, progress=False)
    (tmp_path / "s" / "store.json").write_text(
        '{"format": "posmoor-batch-store", "format_version": 99}'
    )
    with pytest.raises(BatchError, match="version 99"):
        batch.run(SMALL, tmp_path / "s", serial=True, progress=False)


def test_a_failing_case_records_its_error_and_the_others_finish(tmp_path, monkeypatch):
    import posmoor.simulation.engine as engine

    real = engine.simulate

    def flaky(sc, *a, **k):
        if sc.seed == 2 and sc.waves.hs == 5.0:
            raise engine.SimulationDiverged("surge left its bounds at t = 12 s (test)")
        return real(sc, *a, **k)

    monkeypatch.setattr(engine, "simulate", flaky)
    rep = batch.run(SMALL, tmp_path / "s", serial=True, progress=False)
    assert len(rep.computed) == 3 and len(rep.failed) == 1
    ((h, msg),) = rep.failed.items()
    assert "SimulationDiverged" in msg
    ds = batch.open(tmp_path / "s")
    st = ds.status.sel({"waves.hs": 5.0, "seed": 2})
    assert int(st) == 2 and np.isnan(float(ds.offset_max.sel({"waves.hs": 5.0, "seed": 2})))
    assert "surge left its bounds" in (tmp_path / "s" / "cases" / f"{h}.error.json").read_text()
    monkeypatch.setattr(engine, "simulate", real)
    rep = batch.run(SMALL, tmp_path / "s", serial=True, progress=False)  # retried, now fine
    assert rep.computed == [h] and not (tmp_path / "s" / "cases" / f"{h}.error.json").exists()


def test_scheduler_that_does_not_answer_gives_a_clear_error_without_hanging(tmp_path):
    t0 = time.perf_counter()
    with pytest.raises(BatchError, match="no dask scheduler answered within 2 s"):
        batch.run(
            SMALL,
            tmp_path / "s",
            scheduler="tcp://127.0.0.1:9",
            connect_timeout=2.0,
            progress=False,
        )
    assert time.perf_counter() - t0 < 30.0
    with pytest.raises(BatchError, match="expected an address"):
        batch.run(SMALL, tmp_path / "s2", scheduler="nowhere", progress=False)


def test_results_do_not_depend_on_workers_or_order(tmp_path):
    """A 2-worker LocalCluster (cases finish in any order) gives the serial run's numbers."""
    ref = batch.run(SMALL, tmp_path / "serial", serial=True, progress=False)
    rep = batch.run(SMALL, tmp_path / "dask", workers=2, progress=False)
    assert rep.workers == 2 and len(rep.computed) == 4 and not rep.failed
    _same(batch.open(tmp_path / "serial"), batch.open(tmp_path / "dask"))
    # reversed product order: other case order, same numbers per case
    rev = dict(SMALL, name="reversed", product={"seed": [2, 1], "waves.hs": [5.0, 3.0]})
    batch.run(rev, tmp_path / "rev", serial=True, progress=False)
    r = batch.open(tmp_path / "rev").transpose("waves.hs", "seed", ...).sortby(["waves.hs", "seed"])
    _same(batch.open(tmp_path / "serial"), r)
    assert len(ref.computed) == 4


@pytest.mark.slow
def test_sigkill_then_resume_runs_every_case_exactly_once(tmp_path):
    plan = dict(
        SMALL,
        name="killme",
        set=["duration=600", "output.interval=2.0"],
        product={"waves.hs": [3.0, 4.0, 5.0], "seed": [1, 2]},
    )
    pfile = tmp_path / "plan.yaml"
    pfile.write_text(yaml.safe_dump(plan))
    store = tmp_path / "store"
    env = dict(os.environ, PYTHONPATH=str(ROOT / "src"))
    proc = subprocess.Popen(
        [sys.executable, "-m", "posmoor", "batch", str(pfile), "--store", str(store), "--serial"],
        env=env,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        start_new_session=True,
    )
    cases = store / "cases"
    try:
        t0 = time.time()
        while time.time() - t0 < 240:
            if cases.exists() and len(list(cases.glob("*[0-9a-f].nc"))) >= 2:
                break
            if proc.poll() is not None:
                break
            time.sleep(0.05)
        os.killpg(proc.pid, signal.SIGKILL)
    finally:
        proc.wait(timeout=30)
    done = {p.name: p.stat().st_mtime_ns for p in cases.glob("*[0-9a-f].nc")}
    assert 2 <= len(done) < 6, f"{len(done)} cases were done when killed"
    rep = batch.run(pfile, store, serial=True, progress=False)
    assert rep.skipped == len(done) and len(rep.computed) == 6 - len(done)
    assert set(rep.computed).isdisjoint({n[:-3] for n in done})  # finished ones not recomputed
    assert done == {n: (cases / n).stat().st_mtime_ns for n in done}
    finished = sorted(p.name for p in cases.glob("*[0-9a-f].nc"))
    assert len(finished) == 6 == len(set(finished))  # every case exactly once
    ref = batch.run(pfile, tmp_path / "ref", serial=True, progress=False)
    assert len(ref.computed) == 6
    _same(batch.open(store), batch.open(tmp_path / "ref"))


def test_cli_batch_list_show_and_status(tmp_path):
    from typer.testing import CliRunner

    from posmoor.cli import app

    r = CliRunner().invoke(app, ["batch", "list"])
    assert r.exit_code == 0 and "quick" in r.output and "operability-north-sea" in r.output
    r = CliRunner().invoke(app, ["batch", "show", "quick"])
    assert r.exit_code == 0 and yaml.safe_load(r.output)["name"] == "quick"
    pfile = tmp_path / "p.yaml"
    pfile.write_text(yaml.safe_dump(dict(SMALL, product={"waves.hss": [1.0]})))
    r = CliRunner().invoke(app, ["batch", str(pfile), "--serial", "--store", str(tmp_path / "s")])
    assert r.exit_code == 2 and "did you mean" in r.output


def test_cli_operability_runs_the_plan_and_writes_its_report(tmp_path):
    from typer.testing import CliRunner

    from posmoor.cli import app

    plan = {
        "name": "op-small",
        "base": "default",
        "set": ["duration=40", "output.interval=1.0"],
        "transient": 10.0,
        "product": {
            "sea_state": [{"waves.hs": 2.0, "waves.tp": 8.8}, {"waves.hs": 4.0, "waves.tp": 10.5}],
            "heading": [{"label": "180", "waves.direction_deg": 180.0}],
            "mode": [{"label": "passive"}],
            "seed": [1, 2, 3],
        },
        "operability": {"criteria": {"offset": 20.0}, "series_years": 2},
    }
    pfile = tmp_path / "op.yaml"
    pfile.write_text(yaml.safe_dump(plan))
    store = tmp_path / "s"
    r = CliRunner().invoke(
        app, ["operability", str(pfile), "--store", str(store), "--serial", "--json"]
    )
    assert r.exit_code == 0, r.output
    import json

    rep = json.loads((store / "operability" / "operability.json").read_text())
    op = rep["modes"]["passive"]["operability"]
    assert 0.0 <= op <= 1.0
    assert (store / "operability" / "operability_polar.png").exists()
    # a passive rig has no power plant in the model: no fuel, and no hotel part of it
    assert rep["modes"]["passive"]["fuel_tonnes_per_year"] == 0.0
    assert rep["modes"]["passive"]["hotel_fuel_tonnes_per_year"] == 0.0
    assert (store / "operability" / "annual_fuel.png").exists()
    r = CliRunner().invoke(app, ["operability", "quick", "--store", str(tmp_path / "q")])
    assert r.exit_code == 2 and "no operability section" in r.output


def test_layout_diagnostics_are_issued_once_per_layout_not_per_case(tmp_path):
    """The thesis layout's diagnostics (taut lines, anchor uplift) come once for the batch,
    not once per case: 3 cases on that layout, each message issued once."""
    import warnings

    from posmoor.mooring.layouts import load_layout
    from posmoor.mooring.system import MooringWarning

    with warnings.catch_warnings(record=True) as ref:
        warnings.simplefilter("always")
        load_layout("thesis", fairlead_z=0.0)
    expected = sorted(str(w.message) for w in ref if issubclass(w.category, MooringWarning))
    assert expected  # the layout has findings to report
    plan = {
        "name": "thesis-layout",
        "version": 1,
        "base": "default",
        "set": ["duration=2", "mooring.layout=thesis", "mooring.fairlead_z=0.0"],
        "product": {"seed": [1, 2, 3]},
    }
    with warnings.catch_warnings(record=True) as got:
        warnings.simplefilter("always")  # a repeat would show, whatever the registry holds
        rep = batch.run(plan, tmp_path / "s", serial=True, progress=False)
    assert len(rep.computed) == 3 and not rep.failed
    msgs = sorted(str(w.message) for w in got if issubclass(w.category, MooringWarning))
    assert msgs == expected
