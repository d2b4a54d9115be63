"""Sea-state time series with persistence (synthetic or a hindcast) and weather windows.

Synthetic series: a translated Gaussian process (e.g. Guedes Soares and Ferreira 1996; Monbet,
Ailliot and Prevosto 2007, "Survey of stochastic models for wind and sea state time
series"). A standard Gaussian AR(1) ``z`` at the 3-hour step with lag correlation
``exp(-dt / T_c)`` is mapped through the site's Hs marginal, ``Hs = F_H^-1(Phi(z))``, so the
series has the model's marginal exactly and storms and calms that last for days; Tp given Hs
follows from a second AR(1) through the conditional log-normal, and the wave sector is held
for an exponentially distributed time (mean ``direction_hours``) and then redrawn from the
sector probabilities. ``T_c`` can be fitted to a hindcast (:func:`fit_correlation_time`). What
it leaves out: the seasons (a winter-summer cycle would lengthen calm spells in summer and
shorten them in winter; the annual operability is unaffected, the windows of a given month
are not) and the non-exponential tails of storm durations.
"""

from __future__ import annotations

import csv
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy import stats

from posmoor.metocean.site import SiteModel

Array = NDArray[np.float64]

#: Default correlation time of the Gaussian score of Hs [h]: correlation 0.5 after about one
#: day, the order measured at northern North Sea stations (fit it to a hindcast when at hand).
CORRELATION_HOURS = 36.0


@dataclass(frozen=True)
class SeaStateSeries:
    """A series of sea states at a constant step.

    Attributes
    ----------
    dt_hours : float
        Step [h].
    hs, tp : arrays
        Significant wave height [m], peak period [s].
    direction_deg : array
        Going-to direction of the waves [deg], clockwise from North.
    """

    dt_hours: float
    hs: Array
    tp: Array
    direction_deg: Array

    @property
    def years(self) -> float:
        return len(self.hs) * self.dt_hours / 8766.0


def synthetic_series(
    site: SiteModel,
    years: float,
    seed: int | np.random.Generator = 0,
    correlation_hours: float = CORRELATION_HOURS,
    direction_hours: float = 24.0,
    dt_hours: float = 3.0,
) -> SeaStateSeries:
    """Draw a multi-year sea-state series with persistence from a site model.

    Parameters
    ----------
    site : SiteModel
    years : float
        Length [years] (8766 h each).
    seed : int or numpy.random.Generator
        Random source (conventions.md: the same seed gives the same series).
    correlation_hours : float
        Correlation time T_c of the Gaussian AR(1) behind Hs and Tp [h], > 0.
    direction_hours : float
        Mean time a wave sector persists [h], > 0.
    dt_hours : float
        Step [h] (the site model is one of 3-hour states).
    """
    for name, v in (
        ("years", years),
        ("correlation_hours", correlation_hours),
        ("direction_hours", direction_hours),
        ("dt_hours", dt_hours),
    ):
        if not (np.isfinite(v) and v > 0):
            raise ValueError(f"{name} = {v!r}: must be a positive number")
    rng = seed if isinstance(seed, np.random.Generator) else np.random.default_rng(seed)
    r_hs, r_tp, r_dir = rng.spawn(3)
    n = int(round(years * 8766.0 / dt_hours))
    rho = float(np.exp(-dt_hours / correlation_hours))
    z = _ar1(n, rho, r_hs)
    w = _ar1(n, rho, r_tp)
    u = np.clip(stats.norm.cdf(z), 1e-15, 1.0 - 1e-15)
    hs = site.hs.ppf(u)
    tp = site.tp.ppf(np.clip(stats.norm.cdf(w), 1e-15, 1 - 1e-15), hs)
    sectors = np.asarray(site.sectors_deg, dtype=float)
    prob = np.asarray(site.sector_probability, dtype=float)
    change = r_dir.random(n) < (1.0 - np.exp(-dt_hours / direction_hours))
    change[0] = True
    draws = r_dir.choice(len(sectors), size=int(change.sum()), p=prob)
    idx = draws[np.cumsum(change) - 1]
    return SeaStateSeries(float(dt_hours), hs, tp, sectors[idx])


def _ar1(n: int, rho: float, rng: np.random.Generator) -> Array:
    """Stationary standard Gaussian AR(1): z_k = rho z_{k-1} + sqrt(1 - rho^2) e_k."""
    from scipy.signal import lfilter

    e = rng.standard_normal(n)
    e[0] /= np.sqrt(1.0 - rho**2)  # start in the stationary law
    return lfilter([np.sqrt(1.0 - rho**2)], [1.0, -rho], e)


def fit_correlation_time(hs: ArrayLike, site: SiteModel, dt_hours: float) -> float:
    """Correlation time T_c [h] of a series' Gaussian scores ``Phi^-1(F_H(Hs))`` (lag 1)."""
    z = stats.norm.ppf(np.clip(site.hs.cdf(np.asarray(hs, float)), 1e-12, 1 - 1e-12))
    z = z - z.mean()
    r1 = float(np.dot(z[1:], z[:-1]) / np.dot(z, z))
    if not 0.0 < r1 < 1.0:
        raise ValueError(f"lag-1 correlation {r1:.3g}: not a persistent series")
    return -dt_hours / np.log(r1)


def read_hindcast_csv(path: str | Path) -> SeaStateSeries:
    """A user's hindcast: a CSV with a header naming ``hs``, ``tp`` and ``direction_deg``.

    Rows are consecutive sea states at a constant step, given by a ``dt_hours`` column or by
    a ``time_hours`` column (hours since the start). ``direction_deg`` is the going-to
    direction (convert a "coming from" hindcast by adding 180 deg before).
    """
    path = Path(path)
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    if not rows:
        raise ValueError(f"{path}: no rows")
    cols = {c.strip().lower(): c for c in rows[0]}
    missing = [c for c in ("hs", "tp") if c not in cols]
    if missing:
        raise ValueError(f"{path}: missing column(s) {', '.join(missing)}; found {list(cols)}")
    get = lambda k: np.array([float(r[cols[k]]) for r in rows])  # noqa: E731
    hs, tp = get("hs"), get("tp")
    dirs = get("direction_deg") if "direction_deg" in cols else np.full(hs.size, 180.0)
    if "time_hours" in cols:
        t = get("time_hours")
        d = np.diff(t)
        if d.size == 0 or np.any(np.abs(d - d[0]) > 1e-6 * max(1.0, d[0])) or d[0] <= 0:
            raise ValueError(f"{path}: time_hours must increase by a constant step")
        dt = float(d[0])
    elif "dt_hours" in cols:
        dt = float(rows[0][cols["dt_hours"]])
    else:
        raise ValueError(f"{path}: give a time_hours or a dt_hours column")
    if np.any(~np.isfinite(hs)) or np.any(hs < 0):
        raise ValueError(f"{path}: hs must be finite and >= 0 [m]")
    return SeaStateSeries(dt, hs, tp, dirs)


def window_probability(ok: ArrayLike, dt_hours: float, hours: ArrayLike) -> Array:
    """Probability that a window of each length, started at a random step, is all workable.

    Parameters
    ----------
    ok : (n,) bool array
        Workable sea states, consecutive at ``dt_hours``.
    hours : array_like
        Window lengths [h]; a window of h hours needs ceil(h / dt) consecutive workable
        states.
    """
    ok = np.asarray(ok, dtype=bool)
    out = []
    # run length of workable states from each index onwards
    run = np.zeros(ok.size + 1, dtype=np.int64)
    for i in range(ok.size - 1, -1, -1):
        run[i] = run[i + 1] + 1 if ok[i] else 0
    for h in np.atleast_1d(hours):
        k = max(1, int(np.ceil(float(h) / dt_hours - 1e-9)))
        starts = ok.size - k + 1
        out.append(float(np.mean(run[:starts] >= k)) if starts > 0 else float("nan"))
    return np.asarray(out)


def spells(ok: ArrayLike, dt_hours: float) -> tuple[Array, Array]:
    """Durations of the workable and the unworkable spells of a series [h]."""
    ok = np.asarray(ok, dtype=bool)
    if ok.size == 0:
        return np.array([]), np.array([])
    edges = np.flatnonzero(np.diff(ok.astype(np.int8))) + 1
    bounds = np.concatenate([[0], edges, [ok.size]])
    lengths = np.diff(bounds) * dt_hours
    first = ok[0]
    kinds = np.array([(first if i % 2 == 0 else not first) for i in range(lengths.size)])
    return lengths[kinds], lengths[~kinds]
