"""No statistic uses the start-up: compare, batch records and design checks (issue 11 item 2).

One short run of the default storm with a 60 s start-up; every consumer of results must give
the numbers of the record after it, computed here independently with NumPy.
"""

from __future__ import annotations

import numpy as np
import pytest

import posmoor

STARTUP = 60.0


@pytest.fixture(scope="module")
def run():
    return posmoor.simulate(
        posmoor.load_scenario(
            "default", ["duration=150", f"startup={STARTUP}", "output.interval=1.0", "seed=5"]
        )
    )


def _after(res):
    ds = res.dataset
    keep = ds["time"].values >= STARTUP
    # the start-up is part of the record (recorded), only the statistics skip it
    assert 0 < (~keep).sum() < keep.size
    return ds, keep


def test_compare_metrics_skip_the_startup(run):
    from posmoor.studies.compare import variant_metrics

    ds, keep = _after(run)
    row = variant_metrics(run)
    x = ds["eta"].sel(dof="surge").values
    assert row["surge_mean"] == pytest.approx(x[keep].mean(), rel=1e-12)
    assert row["surge_std"] == pytest.approx(x[keep].std(), rel=1e-12)
    yaw = np.rad2deg(ds["eta"].sel(dof="yaw").values)
    assert row["yaw_std"] == pytest.approx(yaw[keep].std(), rel=1e-12)
    r = np.hypot(ds["eta"].values[:, 0], ds["eta"].values[:, 1])
    assert row["max_offset"] == pytest.approx(r[keep].max(), rel=1e-12)
    # the whole record (ramp included) would give another standard deviation
    assert abs(x.std() - x[keep].std()) > 1e-3 * x[keep].std()


def test_batch_record_skips_the_startup(run):
    from posmoor.batch.extract import case_record

    ds, keep = _after(run)
    rec = case_record(run)
    eta = ds["eta"].values
    np.testing.assert_allclose(rec["eta_max"].values, eta[keep].max(axis=0), rtol=1e-12)
    np.testing.assert_allclose(rec["eta_std"].values, eta[keep].std(axis=0), rtol=1e-12)
    tf = ds["line_tension_fairlead"].values
    np.testing.assert_allclose(rec["tension_max"].values, tf[keep].max(axis=0), rtol=1e-12)
    # a plan's transient beyond the start-up cuts further
    later = case_record(run, transient=100.0)
    t = ds["time"].values
    np.testing.assert_allclose(later["eta_min"].values, eta[t >= 100.0].min(axis=0), rtol=1e-12)


def test_design_checks_read_the_record_after_the_startup(run, tmp_path):
    from posmoor.design.checks import load_results

    ds, keep = _after(run)
    run.save(tmp_path, plots=False)
    rs = load_results([tmp_path])
    np.testing.assert_allclose(rs.tension[0], ds["line_tension_fairlead"].values[keep])
    np.testing.assert_allclose(rs.eta[0], ds["eta"].values[keep])


def test_summary_skips_the_startup(run):
    ds, keep = _after(run)
    s = run.summary()
    assert s["_run"]["startup_s"] == STARTUP
    assert s["_run"]["statistics_window_s"] == [STARTUP, 150.0]
    x = ds["eta"].sel(dof="surge").values
    surge = s["eta"]["surge"]
    assert surge["mean"] == pytest.approx(x[keep].mean(), rel=1e-9)
    assert surge["max"] == pytest.approx(x[keep].max(), rel=1e-12)
