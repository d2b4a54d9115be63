"""Metocean: site models of the joint Hs-Tp law, scatter diagrams, contours, persistence.

Quick use::

    from posmoor import metocean
    site = metocean.get_site("north-sea")
    site.hs_return_value(100)                       # 100-year Hs [m]
    metocean.contour(site, 100, "iform")            # virocon IFORM contour
    metocean.scatter_from_site(site, 1.0, 1.0)      # scatter diagram
    metocean.synthetic_series(site, years=10)       # sea states with persistence
"""

from __future__ import annotations

from posmoor.metocean.contours import Contour, contour
from posmoor.metocean.scatter import (
    Scatter,
    read_scatter_csv,
    scatter_from_site,
    scatter_from_table,
)
from posmoor.metocean.series import (
    SeaStateSeries,
    fit_correlation_time,
    read_hindcast_csv,
    spells,
    synthetic_series,
    window_probability,
)
from posmoor.metocean.site import (
    SITES,
    HsMarginal,
    SiteModel,
    TpGivenHs,
    WindCurrentGivenSea,
    get_site,
    north_sea,
    norway5,
    site_from_parameters,
)

__all__ = [
    "SITES",
    "Contour",
    "HsMarginal",
    "Scatter",
    "SeaStateSeries",
    "SiteModel",
    "TpGivenHs",
    "WindCurrentGivenSea",
    "contour",
    "fit_correlation_time",
    "get_site",
    "north_sea",
    "norway5",
    "read_hindcast_csv",
    "read_scatter_csv",
    "scatter_from_site",
    "scatter_from_table",
    "site_from_parameters",
    "spells",
    "synthetic_series",
    "window_probability",
]
