"""Site models against their published figures and against virocon; scatter; bad input."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import stats

from posmoor import metocean as mo


@pytest.mark.parametrize(
    ("name", "hs100", "tp100"),
    # references.md: the 100-year 3-hour IFORM contours (beta = 4.50) of the two published
    # northern North Sea models peak near Hs 14.5-14.9 m at Tp 15.4-15.8 s (Kvitebjorn the
    # lower Hs and the longer Tp, Norway 5 the other ends); given there to 0.1 m and 0.1 s
    [("north-sea", 14.5, 15.8), ("norway5", 14.9, 15.4)],
)
def test_100_year_hs_and_its_tp_reproduce_the_published_values(name, hs100, tp100):
    site = mo.get_site(name)
    assert site.hs_return_value(100.0) == pytest.approx(hs100, abs=0.05)
    c = mo.contour(site, 100.0, "iform")
    assert c.beta == pytest.approx(4.50, abs=0.005)
    assert c.hs_max == pytest.approx(hs100, abs=0.05)
    assert c.tp_at_hs_max == pytest.approx(tp100, abs=0.05)


def test_hybrid_marginal_is_continuous_and_its_quantiles_invert_the_cdf():
    for site in (mo.north_sea(), mo.norway5()):
        m = site.hs
        p = np.array([0.01, 0.3, 0.5, float(m.cdf(m.eta)) - 1e-6, 0.9, 0.999, 1 - 1e-6])
        np.testing.assert_allclose(m.cdf(m.ppf(p)), p, rtol=1e-10)
        e = m.eta
        assert abs(float(m.cdf(e * (1 + 1e-9))) - float(m.cdf(e))) < 3e-4
        # the density integrates to 1 less the CDF's step at eta (the published coefficients
        # are rounded: the two branches meet within 2e-4)
        step = (1 - np.exp(-((e / m.alpha) ** m.beta))) - stats.norm.cdf(
            (np.log(e) - m.mu) / m.sigma
        )
        assert abs(step) < 2e-4
        h = np.concatenate([np.linspace(1e-9, e, 200_001), np.linspace(e, 40.0, 400_001)[1:]])
        assert np.trapezoid(m.pdf(h), h) == pytest.approx(1.0 - step, abs=2e-6)
    # the lognormal part is the published one: median exp(mu) below eta
    assert float(mo.north_sea().hs.ppf(0.5)) == pytest.approx(np.exp(0.77), rel=1e-12)


def test_iform_contour_equals_an_independent_rosenblatt_inverse():
    """virocon's IFORM against the Rosenblatt inverse written out here (Winterstein 1993)."""
    site = mo.north_sea()
    c = mo.contour(site, 10.0, "iform", n_points=72)
    beta = stats.norm.ppf(1 - 3.0 / (10.0 * 8766.0))
    phi = np.linspace(0, 2 * np.pi, 72, endpoint=False)
    u1, u2 = beta * np.cos(phi), beta * np.sin(phi)
    h = site.hs.ppf(stats.norm.cdf(u1))
    t = np.exp(site.tp.mu(h) + site.tp.sigma(h) * u2)
    np.testing.assert_allclose(c.hs, h, rtol=1e-8)
    np.testing.assert_allclose(c.tp, t, rtol=1e-8)
    # 1 < 10 < 100 years, nested
    assert mo.contour(site, 1.0).hs_max < c.hs_max < mo.contour(site, 100.0).hs_max


def test_second_method_contours_enclose_the_iform_one():
    site = mo.norway5()
    iform = mo.contour(site, 100.0, "iform")
    isorm = mo.contour(site, 100.0, "isorm")
    # ISORM uses the chi distribution of the 2-D radius: a larger beta, a wider contour
    assert isorm.hs_max > iform.hs_max + 1.0
    # (the highest-density contour takes a minute on a fine grid: exercised in the study)
    with pytest.raises(ValueError, match="must be 'iform'"):
        mo.contour(site, 100.0, "form")


def test_scatter_rows_are_the_exact_hs_marginal_and_the_table_sums_to_one():
    site = mo.north_sea()
    sc = mo.scatter_from_site(site, hs_step=0.5, tp_step=1.0)
    assert sc.probability.sum() == pytest.approx(1.0, abs=1e-12)
    rows = sc.probability.sum(axis=1)
    ref = np.diff(site.hs.cdf(sc.hs_edges))
    np.testing.assert_allclose(rows[:-1], ref[:-1], atol=1e-14)
    # Tp split of a row: the conditional probability at the row's Hs (narrow bin)
    i = 8  # Hs 4-4.5 m
    h = sc.hs[i]
    cond = np.diff(np.concatenate([[0], site.tp.cdf(sc.tp_edges[1:-1], h), [1]]))
    np.testing.assert_allclose(sc.probability[i] / rows[i], cond, atol=5e-3)
    # refining the quadrature does not move it
    sc2 = mo.scatter_from_site(site, hs_step=0.5, tp_step=1.0, n_sub=120)
    np.testing.assert_allclose(sc2.probability, sc.probability, atol=1e-10)


def test_scatter_table_that_does_not_sum_to_one_is_refused(tmp_path):
    edges_h, edges_t = [0, 2, 4, 6], [4, 8, 12]
    good = [[0.3, 0.2], [0.1, 0.3], [0.05, 0.05]]
    assert mo.scatter_from_table(edges_h, edges_t, good).probability.shape == (3, 2)
    bad = [[0.3, 0.2], [0.1, 0.3], [0.05, 0.0]]
    with pytest.raises(ValueError, match="sums to 0.95"):
        mo.scatter_from_table(edges_h, edges_t, bad)
    counts = [[30, 20], [10, 30], [5, 5]]
    s = mo.scatter_from_table(edges_h, edges_t, counts, normalise=True)
    assert s.probability.sum() == pytest.approx(1.0)
    with pytest.raises(ValueError, match="shape"):
        mo.scatter_from_table(edges_h, edges_t, [[1.0]])
    f = tmp_path / "sc.csv"
    f.write_text(",4,8,12\n0,0.3,0.2\n2,0.1,0.3\n4,0.05,0.05\n6\n")
    r = mo.read_scatter_csv(f)
    np.testing.assert_array_equal(r.hs_edges, edges_h)
    np.testing.assert_allclose(r.probability, good)


def test_user_site_parameters_and_bad_sectors():
    site = mo.site_from_parameters(
        {
            "hs": {"kind": "weibull3", "alpha": 2.0, "beta": 1.4, "gamma": 0.5},
            "tp": {"a1": 1.5, "a2": 0.5, "a3": 0.4, "b1": 0.005, "b2": 0.1, "b3": 0.3},
            "sectors_deg": [0, 90, 180, 270],
            "sector_probability": [0.4, 0.1, 0.4, 0.1],
        }
    )
    # 3-parameter Weibull quantile in closed form (DNV-RP-C205 eq. 3.6.3)
    p = 1 - site.exceedance_probability(100.0)
    assert site.hs_return_value(100.0) == pytest.approx(0.5 + 2.0 * (-np.log(1 - p)) ** (1 / 1.4))
    with pytest.raises(ValueError, match="sums to 0.9"):
        mo.site_from_parameters(
            {
                "hs": {"kind": "weibull3", "alpha": 2.0, "beta": 1.4},
                "tp": {"a1": 1.5, "a2": 0.5, "a3": 0.4, "b1": 0.005, "b2": 0.1, "b3": 0.3},
                "sectors_deg": [0, 180],
                "sector_probability": [0.5, 0.4],
            }
        )
    with pytest.raises(ValueError, match="continuous"):
        mo.HsMarginal("lonowe", alpha=2.691, beta=1.503, mu=0.77, sigma=0.6565, eta=4.0)
    with pytest.raises(ValueError, match="did you mean 'north-sea'"):
        mo.get_site("northsea")


def test_wind_and_current_given_the_sea_state():
    wc = mo.north_sea().wind_current
    # fully developed sea: Hs = 0.21 U19.5^2 / g, so U19.5 = 15.28 m/s at Hs 5 m
    u10 = float(wc.wind_speed(5.0))
    assert u10 == pytest.approx(np.sqrt(5 * 9.81 / 0.21) * (10 / 19.5) ** 0.12, rel=1e-12)
    assert float(wc.current_speed(5.0)) == pytest.approx(0.2 + 0.015 * u10)
