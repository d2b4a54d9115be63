"""Environmental contours of a site model, computed by ``virocon`` (IFORM, ISORM, HDC)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np
from numpy.typing import NDArray

from posmoor.metocean.site import SiteModel

Method = Literal["iform", "isorm", "highest-density"]


@dataclass(frozen=True)
class Contour:
    """An N-year contour: points (Hs [m], period [s]) and how it was made.

    ``tp`` holds the site's period: Tp, or Tz for a site with ``period="tz"`` (``period``).
    """

    method: str
    return_period_years: float
    alpha: float
    hs: NDArray[np.float64]
    tp: NDArray[np.float64]
    period: str = "tp"

    @property
    def beta(self) -> float:
        """Reliability index of the contour, Phi^-1(1 - alpha) [-]."""
        from scipy import stats

        return float(stats.norm.ppf(1.0 - self.alpha))

    @property
    def hs_max(self) -> float:
        return float(self.hs.max())

    @property
    def tp_at_hs_max(self) -> float:
        return float(self.tp[int(np.argmax(self.hs))])

    def tp_range_at(self, hs_fraction: float = 0.9) -> tuple[float, float]:
        """Tp range of the contour where Hs >= hs_fraction * max Hs [s]."""
        sel = self.hs >= hs_fraction * self.hs.max()
        return float(self.tp[sel].min()), float(self.tp[sel].max())


def contour(
    site: SiteModel,
    return_period_years: float,
    method: Method = "iform",
    n_points: int = 360,
) -> Contour:
    """The N-year contour of a site's (Hs, Tp) model (3-hour sea states).

    Parameters
    ----------
    site : SiteModel
    return_period_years : float
        Return period [years], > 0; the exceedance probability per 3-hour state is
        posmoor's ``alpha = 3 h / (N 8766 h)`` (:meth:`SiteModel.exceedance_probability`,
        365.25-day years: the conversion virocon's ``calculate_alpha`` makes too, and the one
        its published contours use, checked in ``tests/metocean``).
    method : {"iform", "isorm", "highest-density"}
        Inverse FORM (Winterstein et al. 1993), inverse SORM (Chai and Leira 2018), or the
        highest-density contour (Haselsteiner et al. 2017), each as virocon computes it (the
        highest-density one on a 400 x 800 grid: about 20-60 s).
    n_points : int
        Points on the IFORM/ISORM circle.
    """
    import virocon

    if not return_period_years > 0:
        raise ValueError(f"return_period_years = {return_period_years!r}: must be > 0")
    alpha = site.exceedance_probability(return_period_years)
    model = site.virocon_model()
    if method == "iform":
        c = virocon.IFORMContour(model, alpha, n_points=n_points)
    elif method == "isorm":
        c = virocon.ISORMContour(model, alpha, n_points=n_points)
    elif method == "highest-density":
        hs_hi = 1.6 * site.hs_return_value(return_period_years)
        c = virocon.HighestDensityContour(
            model, alpha, limits=[(0.0, hs_hi), (0.0, 40.0)], deltas=[hs_hi / 400.0, 0.05]
        )
    else:
        raise ValueError(f"method = {method!r}: must be 'iform', 'isorm' or 'highest-density'")
    xy = np.asarray(c.coordinates, dtype=float)
    return Contour(
        method, float(return_period_years), float(alpha), xy[:, 0], xy[:, 1], site.period
    )
