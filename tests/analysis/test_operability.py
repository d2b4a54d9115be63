"""Operability from a batch dataset: Gumbel over seeds, limiting Hs, weighting, windows."""

from __future__ import annotations

import math

import numpy as np
import pytest
import xarray as xr

from posmoor.analysis.extremes import fit_gumbel
from posmoor.analysis.operability import evaluate
from posmoor.metocean import north_sea

HS = np.array([2.0, 6.0, 10.0])
HEADS = np.array([180.0, 225.0, 270.0])
MODES = ["passive", "pm"]
SEEDS = 5


def _batch(offset_per_hs: dict[str, float]) -> xr.Dataset:
    """A dataset shaped like posmoor.batch.open's: offsets Gumbel-distributed over seeds."""
    q = (np.arange(1, SEEDS + 1) - 0.44) / (SEEDS + 0.12)  # Gringorten plotting positions
    z = -np.log(-np.log(q))  # standard Gumbel quantiles
    shape = (len(HS), len(HEADS), len(MODES), SEEDS)
    off = np.zeros(shape)
    for k, m in enumerate(MODES):
        for j, _ in enumerate(HEADS):
            for i, h in enumerate(HS):
                off[i, j, k] = offset_per_hs[m] * h * (1.0 + 0.1 * j) + 1.5 * z
    dims = ("sea_state", "heading", "mode", "seed")
    nan = np.full(shape, np.nan)
    return xr.Dataset(
        {
            "status": (dims, np.ones(shape, dtype=np.int8)),
            "offset_max": (dims, off),
            "line_utilisation_max": (dims, 0.01 * off),
            "roll_pitch_max": (dims, np.full(shape, 0.01)),
            "thruster_utilisation_max": (dims, nan),
            "fuel_tonnes_per_day": (
                dims,
                np.where(np.arange(2)[None, None, :, None] == 1, 40.0, 0.0) * np.ones(shape),
            ),
        },
        coords={
            "sea_state": ["a", "b", "c"],
            "sea_state:waves.hs": ("sea_state", HS),
            "sea_state:waves.tp": ("sea_state", [8.0, 11.0, 14.0]),
            "heading": ["180", "225", "270"],
            "heading:waves.direction_deg": ("heading", HEADS),
            "mode": MODES,
            "seed": np.arange(1, SEEDS + 1),
        },
    )


CFG = {
    "site": "north-sea",
    "criteria": {
        "offset": 20.0,
        "line_utilisation": None,
        "roll_pitch_deg": 4.0,
        "thruster_utilisation": None,
    },
    "series_years": 5,
}


def test_extremes_limits_and_operability_follow_their_definitions():
    ds = _batch({"passive": 2.5, "pm": 1.0})
    res = evaluate(ds, CFG, case_duration=10800.0).dataset
    # the estimate is the Gumbel MLE mode of the seeds' maxima (same duration: no shift)
    vals = ds.offset_max.values[1, 0, 0]
    assert float(res.estimate.sel(criterion="offset")[1, 0, 0]) == pytest.approx(
        fit_gumbel(vals).u, rel=1e-12
    )
    est = res.estimate.sel(criterion="offset").values
    # limiting Hs: the offset's ratio to 20 m interpolated linearly in Hs between the last
    # state that passes and the first that fails
    for j in range(3):
        for k in range(2):
            r = est[:, j, k] / 20.0
            fail = np.flatnonzero(r > 1.0)
            if fail.size == 0:
                expect = HS[-1]
            else:
                i1 = fail[0]
                i0 = i1 - 1
                expect = HS[i0] + (1 - r[i0]) / (r[i1] - r[i0]) * (HS[i1] - HS[i0])
            assert float(res.hs_limit[j, k]) == pytest.approx(expect, rel=1e-12)
    # operability: the sectors' probability of Hs below the limit of their heading (double
    # symmetry: going-to 0/180 -> head (180), 45/135/225/315 -> quartering, 90/270 -> beam)
    site = north_sea()
    lim = res.hs_limit.values
    for k in range(2):
        expect = (
            2 * site.hs.cdf(lim[0, k]) + 4 * site.hs.cdf(lim[1, k]) + 2 * site.hs.cdf(lim[2, k])
        ) / 8
        assert float(res.operability[k]) == pytest.approx(float(expect), rel=1e-12)
    assert float(res.operability.sel(mode="pm")) > float(res.operability.sel(mode="passive"))
    # the synthetic series gives the same fraction of workable states (sampling error)
    np.testing.assert_allclose(res.series_operability, res.operability, atol=0.05)
    # windows: longer windows are rarer
    assert np.all(np.diff(res.window_probability.values, axis=1) <= 0)
    # fuel: 40 t/day in every state for pm
    assert float(res.fuel_tonnes_per_year.sel(mode="pm")) == pytest.approx(40 * 365.25, rel=1e-9)
    assert float(res.fuel_tonnes_per_year.sel(mode="passive")) == 0.0


def test_short_cases_are_taken_to_three_hours_by_gumbel_max_stability():
    ds = _batch({"passive": 2.5, "pm": 1.0})
    long = evaluate(ds, CFG, case_duration=10800.0).dataset
    short = evaluate(ds, CFG, case_duration=1800.0).dataset
    vals = ds.offset_max.values[2, 1, 1]
    g = fit_gumbel(vals)
    assert float(short.estimate.sel(criterion="offset")[2, 1, 1]) == pytest.approx(
        g.u + math.log(6.0) / g.alpha, rel=1e-12
    )
    assert np.all(short.hs_limit.values <= long.hs_limit.values)


def test_missing_axis_is_named():
    ds = _batch({"passive": 2.5, "pm": 1.0}).rename({"mode": "control"})
    with pytest.raises(ValueError, match="'mode' is not an axis"):
        evaluate(ds, CFG, case_duration=1800.0)


def test_a_mode_run_only_where_it_matters_is_judged_on_the_cells_run():
    """Cells none of whose seeds ran are not judged: the limit comes from the states run."""
    ds = _batch({"passive": 2.5, "pm": 1.0})
    full = evaluate(ds, CFG, case_duration=10800.0).dataset
    st = ds.status.values.copy()
    st[0, :, 1] = 0  # pm not run at Hs 2 m (any heading)
    st[:, 2, 1] = 0  # nor in beam seas at all
    part = evaluate(ds.assign(status=(ds.status.dims, st)), CFG, case_duration=10800.0).dataset
    assert not part.judged.values[0, 0, 1] and part.judged.values[1, 0, 1]
    # head and quartering seas: the same limit as with every state run (Hs 2 passed there)
    np.testing.assert_allclose(part.hs_limit.values[:2, 1], full.hs_limit.values[:2, 1])
    assert np.isnan(float(part.hs_limit[2, 1]))  # beam seas: nothing run, no limit
    # a mode with a heading undetermined has no operability, windows or annual fuel
    assert np.isnan(float(part.operability.sel(mode="pm")))
    assert np.isnan(part.window_probability.sel(mode="pm").values).all()
    assert np.isnan(float(part.fuel_tonnes_per_year.sel(mode="pm")))
    # every heading run somewhere: the fuel of a state not run is its nearest run state's
    st3 = ds.status.values.copy()
    st3[0, :, 1] = 0
    res3 = evaluate(ds.assign(status=(ds.status.dims, st3)), CFG, 10800.0).dataset
    assert float(res3.fuel_tonnes_per_year.sel(mode="pm")) == pytest.approx(40 * 365.25)
    # a cell with one seed unfinished is not judged either (a store judged while it runs)
    st4 = ds.status.values.copy()
    st4[1, 0, 0, 0] = 0
    res4 = evaluate(ds.assign(status=(ds.status.dims, st4)), CFG, 10800.0).dataset
    assert not bool(res4.judged[1, 0, 0]) and bool(res4.judged[2, 0, 0])
    # the other mode is untouched
    assert float(part.operability.sel(mode="passive")) == float(
        full.operability.sel(mode="passive")
    )
    # the smallest state run fails with smaller ones not run: the limit is undetermined
    st2 = ds.status.values.copy()
    st2[0, :, 0] = 0
    big = ds.assign(offset_max=ds.offset_max * 6.0, status=(ds.status.dims, st2))
    res = evaluate(big, CFG, case_duration=10800.0).dataset
    assert np.isnan(res.hs_limit.sel(mode="passive").values).all()
    assert (
        evaluate(ds.assign(offset_max=ds.offset_max * 6.0), CFG, 10800.0).dataset.hs_limit.sel(
            mode="passive"
        )
        == 0.0
    ).all()
