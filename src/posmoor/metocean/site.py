"""Joint Hs-Tp site models for 3-hour sea states, with wind and current given the sea state.

The model is hierarchical (DNV-RP-C205 sec. 3.6.3): a marginal distribution of Hs, and Tp
given Hs log-normal with ``mu(Hs) = a1 + a2 Hs^a3`` and ``sigma^2(Hs) = b1 + b2 exp(-b3 Hs)``
(mu, sigma of ln Tp). The Hs marginal is either the 3-parameter Weibull of DNV-RP-C205
eq. 3.6.3 or the hybrid log-normal / Weibull ("LoNoWe", Haver 1985) that the published
northern North Sea models use: log-normal below a threshold Hs, Weibull above, continuous at
the threshold. Contours and probabilities are computed by ``virocon`` from the same model.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy import stats

Array = NDArray[np.float64]

#: Duration of the sea states of every site model here [s] (the models are 3-hour models).
STATE_DURATION = 3 * 3600.0
HOURS_PER_YEAR = 8766.0  # 365.25 days


@dataclass(frozen=True)
class HsMarginal:
    """Marginal distribution of Hs [m].

    ``kind="weibull3"``: ``F(h) = 1 - exp(-((h - gamma) / alpha)^beta)`` (DNV-RP-C205 eq.
    3.6.3; alpha scale [m], beta shape [-], gamma location [m]).
    ``kind="lonowe"``: log-normal with ``mu``, ``sigma`` (of ln h) for ``h <= eta`` [m],
    2-parameter Weibull (alpha, beta) above (Haver 1985).
    """

    kind: Literal["weibull3", "lonowe"]
    alpha: float
    beta: float
    gamma: float = 0.0
    mu: float = 0.0
    sigma: float = 1.0
    eta: float = 0.0

    def __post_init__(self) -> None:
        for name in ("alpha", "beta") + (("sigma", "eta") if self.kind == "lonowe" else ()):
            v = getattr(self, name)
            if not (np.isfinite(v) and v > 0):
                raise ValueError(f"hs.{name} = {v!r}: must be a positive number")
        if self.kind == "lonowe":
            lo = stats.norm.cdf((np.log(self.eta) - self.mu) / self.sigma)
            hi = 1.0 - np.exp(-((self.eta / self.alpha) ** self.beta))
            if abs(lo - hi) > 2e-3:
                raise ValueError(
                    f"hs: the log-normal ({lo:.4f}) and Weibull ({hi:.4f}) CDFs differ at "
                    f"eta = {self.eta} m; a hybrid model must be continuous there (within 0.002)"
                )

    def cdf(self, h: ArrayLike) -> Array:
        h = np.asarray(h, dtype=float)
        if self.kind == "weibull3":
            z = np.clip(h - self.gamma, 0.0, None) / self.alpha
            return 1.0 - np.exp(-(z**self.beta))
        with np.errstate(divide="ignore"):
            ln = stats.norm.cdf((np.log(np.clip(h, 1e-300, None)) - self.mu) / self.sigma)
        wb = 1.0 - np.exp(-((np.clip(h, 0.0, None) / self.alpha) ** self.beta))
        return np.where(h <= self.eta, ln, wb)

    def ppf(self, p: ArrayLike) -> Array:
        p = np.asarray(p, dtype=float)
        if self.kind == "weibull3":
            return self.gamma + self.alpha * (-np.log1p(-p)) ** (1.0 / self.beta)
        p_eta = float(self.cdf(self.eta))
        ln = np.exp(self.mu + self.sigma * stats.norm.ppf(np.clip(p, 1e-300, 1.0)))
        wb = self.alpha * (-np.log1p(-np.clip(p, 0.0, 1.0 - 1e-16))) ** (1.0 / self.beta)
        return np.where(p <= p_eta, ln, wb)

    def pdf(self, h: ArrayLike) -> Array:
        h = np.asarray(h, dtype=float)
        if self.kind == "weibull3":
            z = np.clip(h - self.gamma, 1e-300, None) / self.alpha
            f = self.beta / self.alpha * z ** (self.beta - 1.0) * np.exp(-(z**self.beta))
            return np.where(h > self.gamma, f, 0.0)
        hp = np.clip(h, 1e-300, None)
        ln = stats.lognorm.pdf(hp, s=self.sigma, scale=np.exp(self.mu))
        z = hp / self.alpha
        wb = self.beta / self.alpha * z ** (self.beta - 1.0) * np.exp(-(z**self.beta))
        return np.where(h <= 0, 0.0, np.where(h <= self.eta, ln, wb))


@dataclass(frozen=True)
class TpGivenHs:
    """The period given Hs log-normal: ``mu = a1 + a2 Hs^a3`` and the spread of ln T.

    mu and sigma are those of ln T (T in s, Hs in m). ``sigma_form="variance"`` (the
    published northern North Sea models, Haver 2002): ``sigma^2 = b1 + b2 exp(-b3 Hs)``;
    ``sigma_form="std"`` (DNV-RP-C205 sec. 3.6.3, Vanem and Bitner-Gregersen 2012):
    ``sigma = b1 + b2 exp(-b3 Hs)``.
    """

    a1: float
    a2: float
    a3: float
    b1: float
    b2: float
    b3: float
    sigma_form: Literal["variance", "std"] = "variance"

    def __post_init__(self) -> None:
        if self.sigma_form not in ("variance", "std"):
            raise ValueError(
                f"tp.sigma_form = {self.sigma_form!r}: must be 'variance' (sigma^2 = b1 + b2 "
                "exp(-b3 Hs)) or 'std' (sigma = b1 + b2 exp(-b3 Hs))"
            )

    def mu(self, h: ArrayLike) -> Array:
        return self.a1 + self.a2 * np.asarray(h, dtype=float) ** self.a3

    def sigma(self, h: ArrayLike) -> Array:
        s = self.b1 + self.b2 * np.exp(-self.b3 * np.asarray(h, dtype=float))
        return s if self.sigma_form == "std" else np.sqrt(s)

    def cdf(self, t: ArrayLike, h: ArrayLike) -> Array:
        t = np.clip(np.asarray(t, dtype=float), 1e-300, None)
        return stats.norm.cdf((np.log(t) - self.mu(h)) / self.sigma(h))

    def ppf(self, p: ArrayLike, h: ArrayLike) -> Array:
        return np.exp(self.mu(h) + self.sigma(h) * stats.norm.ppf(p))

    def median(self, h: ArrayLike) -> Array:
        return np.exp(self.mu(h))


@dataclass(frozen=True)
class WindCurrentGivenSea:
    """Wind and current that come with a sea state (an engineering model, stated as such).

    Wind: the 1-hour mean at 10 m of a fully developed sea, from the Pierson-Moskowitz
    relation ``Hs = 0.21 U_19.5^2 / g`` (Pierson and Moskowitz 1964; e.g. Faltinsen 1990
    ch. 2), taken down to 10 m with the power law ``(10 / 19.5)^0.12`` (DNV-RP-C205 sec. 2.3.2,
    open sea alpha 0.12), times ``wind_factor`` (1: fully developed; a growing storm sea has
    more wind for its Hs). Current: a tidal part plus the wind-driven surface current
    ``k U_10`` with k = 0.015-0.03 (DNV-RP-C205 sec. 4.1.4). Wind and current go to the
    waves' direction plus the given offsets [deg].
    """

    wind_factor: float = 1.0
    tidal_current: float = 0.2  # [m/s]
    wind_current_k: float = 0.015  # [-]
    wind_offset_deg: float = 0.0
    current_offset_deg: float = 0.0

    def wind_speed(self, hs: ArrayLike) -> Array:
        """1-hour mean wind at 10 m [m/s] for Hs [m]."""
        u195 = np.sqrt(np.clip(np.asarray(hs, dtype=float), 0.0, None) * 9.81 / 0.21)
        return self.wind_factor * u195 * (10.0 / 19.5) ** 0.12

    def current_speed(self, hs: ArrayLike) -> Array:
        """Surface current [m/s] for Hs [m]."""
        return self.tidal_current + self.wind_current_k * self.wind_speed(hs)


@dataclass(frozen=True)
class SiteModel:
    """A site: joint Hs-Tp model, directional sectors, wind and current given the sea state.

    Attributes
    ----------
    name, reference : str
    hs : HsMarginal
    tp : TpGivenHs
    sectors_deg : tuple of float
        Going-to directions of the wave sectors' centres [deg], clockwise from North.
    sector_probability : tuple of float
        Probability of each sector [-], summing to 1.
    wind_current : WindCurrentGivenSea
    period : {"tp", "tz"}
        The period the conditional law is of: the spectral peak period Tp (every built-in
        site; what a plan's sea states need) or the zero-up-crossing period Tz (a model such
        as DNV-RP-C205's Hs-Tz: contours and probabilities only).
    """

    name: str
    reference: str
    hs: HsMarginal
    tp: TpGivenHs
    sectors_deg: tuple[float, ...] = (0.0, 45.0, 90.0, 135.0, 180.0, 225.0, 270.0, 315.0)
    sector_probability: tuple[float, ...] = (0.125,) * 8
    wind_current: WindCurrentGivenSea = field(default_factory=WindCurrentGivenSea)
    period: Literal["tp", "tz"] = "tp"

    def __post_init__(self) -> None:
        if self.period not in ("tp", "tz"):
            raise ValueError(f"period = {self.period!r}: must be 'tp' or 'tz'")
        p = np.asarray(self.sector_probability, dtype=float)
        if len(p) != len(self.sectors_deg):
            raise ValueError(
                f"sector_probability: {len(p)} values for {len(self.sectors_deg)} sectors"
            )
        if np.any(p < 0) or abs(p.sum() - 1.0) > 1e-6:
            raise ValueError(
                f"sector_probability: sums to {p.sum():.6g}; must be >= 0 and sum to 1 "
                "(within 1e-6)"
            )

    # return values -------------------------------------------------------------------------
    @staticmethod
    def exceedance_probability(return_period_years: float) -> float:
        """Probability per 3-hour sea state of the N-year value, 1 / (N 8766 / 3) [-]."""
        return STATE_DURATION / 3600.0 / (return_period_years * HOURS_PER_YEAR)

    def hs_return_value(self, return_period_years: float) -> float:
        """N-year Hs from the marginal (3-hour states, independent) [m]."""
        return float(self.hs.ppf(1.0 - self.exceedance_probability(return_period_years)))

    # virocon -------------------------------------------------------------------------------
    def virocon_model(self):
        """The same model as a ``virocon.GlobalHierarchicalModel`` (Hs, Tp)."""
        from virocon import DependenceFunction, GlobalHierarchicalModel, LogNormalDistribution

        hs_dist = _virocon_hs(self.hs)
        t = self.tp

        def _mu(x, a=t.a1, b=t.a2, c=t.a3):
            return a + b * x**c

        sigma_tex = "$a + b e^{-c x}$" if t.sigma_form == "std" else "$\\sqrt{a + b e^{-c x}}$"
        if t.sigma_form == "std":

            def _sigma(x, a=t.b1, b=t.b2, c=t.b3):
                return a + b * np.exp(-c * x)

        else:

            def _sigma(x, a=t.b1, b=t.b2, c=t.b3):
                return np.sqrt(a + b * np.exp(-c * x))

        return GlobalHierarchicalModel(
            [
                {"distribution": hs_dist},
                {
                    "distribution": LogNormalDistribution(),
                    "conditional_on": 0,
                    "parameters": {
                        "mu": DependenceFunction(_mu, latex="$a + b x^c$"),
                        "sigma": DependenceFunction(_sigma, latex=sigma_tex),
                    },
                },
            ]
        )


def _virocon_hs(m: HsMarginal):
    """Hs marginal as a virocon distribution (the Weibull one built in, the hybrid wrapped)."""
    from virocon import ScipyDistribution, WeibullDistribution

    if m.kind == "weibull3":
        return WeibullDistribution(alpha=m.alpha, beta=m.beta, gamma=m.gamma)

    class _LoNoWe(stats.rv_continuous):
        def _cdf(self, x):
            return m.cdf(x)

        def _ppf(self, q):
            return m.ppf(q)

        def _pdf(self, x):
            return m.pdf(x)

    class LoNoWeDistribution(ScipyDistribution):
        """Hybrid log-normal / Weibull Hs marginal (Haver 1985), fixed parameters."""

        scipy_dist = _LoNoWe(a=0.0, name="lonowe")

    return LoNoWeDistribution()


# --------------------------------------------------------------------------------------------
# Built-in sites
# --------------------------------------------------------------------------------------------


def north_sea() -> SiteModel:
    """Northern North Sea (Kvitebjorn field), 3-hour sea states.

    Johannessen and Nygaard (2000), "Metocean design criteria for Kvitebjorn", Statoil report
    C193-KVB-N-FD-0001, as quoted by Haver (2002) and in references.md: Hs log-normal
    (mu 0.77, sigma 0.6565) for Hs <= 2.9 m, Weibull (shape 1.503, scale 2.691) above; Tp
    given Hs log-normal, mu = 1.134 + 0.892 Hs^0.225, sigma^2 = 0.005 + 0.120 exp(-0.455 Hs).
    No directional table is published with it: the wave sectors are equally likely (give a
    site's own with :func:`site_from_parameters`).
    """
    return SiteModel(
        name="north-sea",
        reference="Johannessen and Nygaard (2000) / Haver (2002), Kvitebjorn, northern North Sea",
        hs=HsMarginal("lonowe", alpha=2.691, beta=1.503, mu=0.77, sigma=0.6565, eta=2.9),
        tp=TpGivenHs(1.134, 0.892, 0.225, 0.005, 0.120, 0.455),
    )


def norway5() -> SiteModel:
    """Norwegian North Sea site "Norway 5" (Li, Gao and Moan 2013, OMAE2013-10156).

    Hs log-normal (0.871, 0.506) for Hs <= 5 m, Weibull (shape 1.433, scale 2.547) above;
    mu = 1.886 + 0.365 Hs^0.312, sigma^2 = 0.001 + 0.105 exp(-0.264 Hs) (references.md).
    """
    return SiteModel(
        name="norway5",
        reference="Li, Gao and Moan (2013), OMAE2013-10156, site Norway 5",
        hs=HsMarginal("lonowe", alpha=2.547, beta=1.433, mu=0.871, sigma=0.506, eta=5.0),
        tp=TpGivenHs(1.886, 0.365, 0.312, 0.001, 0.105, 0.264),
    )


SITES = {"north-sea": north_sea, "norway5": norway5}


def get_site(name: str) -> SiteModel:
    """A built-in site by name (``north-sea``, ``norway5``)."""
    if name not in SITES:
        import difflib

        close = difflib.get_close_matches(name, list(SITES), n=1, cutoff=0.6)
        hint = f" (did you mean '{close[0]}'?)" if close else ""
        raise ValueError(f"site '{name}' is not built in{hint}; built-in: {', '.join(SITES)}")
    return SITES[name]()


def site_from_parameters(data: dict) -> SiteModel:
    """A user's site from a mapping (YAML): ``hs``, ``tp``, optional sectors, wind_current.

    ``hs: {kind: weibull3, alpha, beta, gamma}`` or ``{kind: lonowe, alpha, beta, mu, sigma,
    eta}``; ``tp: {a1, a2, a3, b1, b2, b3}``; ``sectors_deg``, ``sector_probability``;
    ``wind_current: {wind_factor, tidal_current, wind_current_k, ...}``; ``period: tp`` (the
    default) or ``tz``; ``tp`` may say ``sigma_form: std`` (DNV-RP-C205's sigma of ln T).
    """
    try:
        hs = HsMarginal(**data["hs"])
        tp = TpGivenHs(**data["tp"])
        kw = {}
        if "sectors_deg" in data:
            kw["sectors_deg"] = tuple(float(x) for x in data["sectors_deg"])
        if "sector_probability" in data:
            kw["sector_probability"] = tuple(float(x) for x in data["sector_probability"])
        if "wind_current" in data:
            kw["wind_current"] = WindCurrentGivenSea(**data["wind_current"])
        if "period" in data:
            kw["period"] = str(data["period"])
        return SiteModel(
            name=str(data.get("name", "user")),
            reference=str(data.get("reference", "user parameters")),
            hs=hs,
            tp=tp,
            **kw,
        )
    except KeyError as e:
        raise ValueError(f"site: missing section {e}; a site needs hs and tp") from None
    except TypeError as e:
        raise ValueError(f"site: {e}") from None
