"""Sea-state series with persistence and weather windows."""

from __future__ import annotations

import numpy as np
import pytest

from posmoor import metocean as mo


def test_synthetic_series_has_the_site_marginal_and_the_asked_persistence():
    site = mo.north_sea()
    ser = mo.synthetic_series(site, years=40, seed=3, correlation_hours=36.0)
    assert ser.years == pytest.approx(40.0, rel=1e-3)
    # marginal quantiles: the translated Gaussian keeps the model's marginal (sampling error
    # of correlated data: a few percent at the 99th percentile)
    for p in (0.25, 0.5, 0.9, 0.99):
        assert np.quantile(ser.hs, p) == pytest.approx(float(site.hs.ppf(p)), rel=0.05)
    assert mo.fit_correlation_time(ser.hs, site, 3.0) == pytest.approx(36.0, rel=0.1)
    # Tp given Hs: the conditional median
    sel = (ser.hs > 4.0) & (ser.hs < 4.5)
    assert np.median(ser.tp[sel]) == pytest.approx(float(site.tp.median(4.25)), rel=0.03)
    # sectors drawn with their probabilities
    frac = np.mean(ser.direction_deg == 180.0)
    assert frac == pytest.approx(0.125, abs=0.03)
    # the same seed gives the same series
    again = mo.synthetic_series(site, years=40, seed=3, correlation_hours=36.0)
    np.testing.assert_array_equal(ser.hs, again.hs)


def test_window_probability_is_p_to_the_k_without_persistence_and_more_with_it():
    rng = np.random.default_rng(0)
    ok = rng.random(200_000) < 0.8
    w = mo.window_probability(ok, 3.0, [3.0, 12.0, 24.0])
    np.testing.assert_allclose(w, 0.8 ** np.array([1, 4, 8]), rtol=0.02)
    site = mo.north_sea()
    ser = mo.synthetic_series(site, years=30, seed=1)
    ok = ser.hs <= float(site.hs.ppf(0.8))
    wp = mo.window_probability(ok, 3.0, [24.0])[0]
    assert wp > 2 * 0.8**8  # storms last days: long windows are much likelier than iid
    good, bad = mo.spells(ok, 3.0)
    assert good.sum() + bad.sum() == pytest.approx(ok.size * 3.0)
    assert good.mean() > 24.0  # workable spells of days, not single states


def test_hindcast_csv_and_its_errors(tmp_path):
    f = tmp_path / "h.csv"
    f.write_text("time_hours,hs,tp,direction_deg\n0,1.0,7,180\n3,2.0,8,180\n6,3.0,9,200\n")
    s = mo.read_hindcast_csv(f)
    assert s.dt_hours == 3.0 and list(s.hs) == [1.0, 2.0, 3.0]
    f.write_text("time_hours,hs\n0,1.0\n3,2.0\n")
    with pytest.raises(ValueError, match="missing column"):
        mo.read_hindcast_csv(f)
    f.write_text("time_hours,hs,tp\n0,1.0,7\n3,2.0,8\n7,2.0,8\n")
    with pytest.raises(ValueError, match="constant step"):
        mo.read_hindcast_csv(f)
    with pytest.raises(ValueError, match="correlation_hours"):
        mo.synthetic_series(mo.north_sea(), 1.0, correlation_hours=0.0)
