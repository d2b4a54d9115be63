"""posmoor's contour of a DNV-style Hs-Tz model against virocon's own published example output.

The model (Vanem and Bitner-Gregersen 2012, Applied Ocean Research 37, DOI
10.1016/j.apor.2012.05.006; the DNV-RP-C205 sec. 3.6.3 form): Hs 3-parameter Weibull (scale
2.776 m, shape 1.471, location 0.8888 m), Tz given Hs log-normal with
mu = 0.1000 + 1.489 Hs^0.1901 and sigma = 0.0400 + 0.1748 exp(-0.2243 Hs) (sigma itself, not
its square). virocon publishes its 50-year contours of this model for 3-hour sea states, 50
points, as the reference data of its test suite: ``tests/testfiles/IForm2dWL_coordinates.csv``
and ``isorm2dWL_coordinates.csv`` of virocon-organization/virocon (the expected output of its
``test_IForm2d_WL`` and ``test_isorm2d_WL``, asserted there to 8 decimals). Every fifth
point is typed here, rounded to 10 decimals.

What is compared: posmoor's own route, the model written as a posmoor site (its parameter
names and sign convention, ``exp(-b3 Hs)`` with b3 > 0 where virocon 1 wrote ``exp(c Hs)``
with c < 0; ``sigma_form: std``) and posmoor's return-period conversion
(``SiteModel.exceedance_probability``: 3 h / (50 x 8766 h)), against the published numbers;
and, without virocon at all, that each published point lies on posmoor's reliability circle
through posmoor's own CDFs (the Rosenblatt transform, Winterstein et al. 1993).
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy import stats

from posmoor import metocean as mo

#: virocon's published 50-year IFORM contour, points 0, 5, ..., 45 of 50: (Hs [m], Tz [s])
IFORM_50Y = [
    (15.8301307544, 13.6972362575),
    (12.7183727068, 14.0501370113),
    (5.9418169314, 12.7495578822),
    (1.4441753226, 10.8602964290),
    (0.8977789102, 7.5863782121),
    (0.8896559362, 4.7411025134),
    (0.8977789102, 2.9779103356),
    (1.4441753226, 2.7412048908),
    (5.9418169314, 6.2542224948),
    (12.7183727068, 10.8763358901),
]
#: the same for the ISORM contour (Chai and Leira 2018)
ISORM_50Y = [
    (17.9330673608, 14.5500369403),
    (14.2879373931, 14.9335602790),
    (6.3690745864, 13.4229348110),
    (1.3359896557, 11.7007013620),
    (0.8916334820, 8.0188580664),
    (0.8889520580, 4.7400638607),
    (0.8916334820, 2.8065977876),
    (1.3359896557, 2.4276872814),
    (6.3690745864, 6.2796579333),
    (14.2879373931, 11.4001990380),
]


@pytest.fixture(scope="module")
def site() -> mo.SiteModel:
    return mo.site_from_parameters(
        {
            "name": "vanem2012",
            "reference": "Vanem and Bitner-Gregersen (2012), DOI 10.1016/j.apor.2012.05.006",
            "period": "tz",
            "hs": {"kind": "weibull3", "alpha": 2.776, "beta": 1.471, "gamma": 0.8888},
            "tp": {
                "a1": 0.1000,
                "a2": 1.489,
                "a3": 0.1901,
                "b1": 0.0400,
                "b2": 0.1748,
                "b3": 0.2243,
                "sigma_form": "std",
            },
        }
    )


@pytest.mark.parametrize(("method", "published"), [("iform", IFORM_50Y), ("isorm", ISORM_50Y)])
def test_contour_equals_virocons_published_50_year_contour(site, method, published):
    c = mo.contour(site, 50.0, method, n_points=50)
    assert c.period == "tz"
    assert c.alpha == pytest.approx(3.0 / (50.0 * 365.25 * 24.0), rel=1e-15)
    ref = np.asarray(published)
    np.testing.assert_allclose(c.hs[::5], ref[:, 0], rtol=0, atol=1e-8)
    np.testing.assert_allclose(c.tp[::5], ref[:, 1], rtol=0, atol=1e-8)


def test_published_points_lie_on_posmoors_reliability_circles(site):
    """No virocon: the Rosenblatt transform of each published point through posmoor's CDFs."""
    alpha = site.exceedance_probability(50.0)
    for published, radius in (
        (IFORM_50Y, stats.norm.ppf(1.0 - alpha)),  # IFORM: beta = Phi^-1(1 - alpha), 4.349
        (ISORM_50Y, np.sqrt(stats.chi2.ppf(1.0 - alpha, 2))),  # ISORM: chi, 2 dof: 4.877
    ):
        ref = np.asarray(published)
        u1 = stats.norm.ppf(site.hs.cdf(ref[:, 0]))
        u2 = stats.norm.ppf(site.tp.cdf(ref[:, 1], ref[:, 0]))
        # the published 10 decimals hold the radius to about 1e-7 where dHs/du1 is small
        np.testing.assert_allclose(np.hypot(u1, u2), radius, rtol=2e-6)
        # and at the angles of a 50-point circle starting on the u1 axis, every fifth one
        ang = np.mod(np.arctan2(u2, u1), 2 * np.pi)
        want = np.mod(2 * np.pi * np.arange(0, 50, 5) / 50, 2 * np.pi)
        np.testing.assert_allclose(np.angle(np.exp(1j * (ang - want))), 0.0, atol=1e-5)
    assert stats.norm.ppf(1.0 - alpha) == pytest.approx(4.349, abs=0.0005)


def test_variance_and_std_forms_of_sigma_differ_and_a_bad_form_is_refused(site):
    t = site.tp
    assert float(t.sigma(4.0)) == pytest.approx(0.04 + 0.1748 * np.exp(-0.2243 * 4.0))
    ns = mo.north_sea().tp
    assert float(ns.sigma(4.0)) == pytest.approx(np.sqrt(0.005 + 0.120 * np.exp(-0.455 * 4)))
    with pytest.raises(ValueError, match="sigma_form = 'sd'"):
        mo.TpGivenHs(1, 1, 1, 0.1, 0.1, 0.1, sigma_form="sd")  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="period = 'tm'"):
        mo.site_from_parameters(
            {
                "hs": {"kind": "weibull3", "alpha": 2, "beta": 1.4},
                "tp": {"a1": 1, "a2": 1, "a3": 0.2, "b1": 0.1, "b2": 0.1, "b3": 0.1},
                "period": "tm",
            }
        )


def test_a_tz_site_is_refused_for_a_plan_of_sea_states(site):
    from posmoor.analysis.operability import site_plan

    with pytest.raises(ValueError, match="its period law is of tz"):
        site_plan(site, [2.0], [180.0], [1], {"passive": {}}, "default", 600.0)
