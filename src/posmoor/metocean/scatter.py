"""Scatter diagrams: probabilities of (Hs, Tp) bins, from a site model or a user's table."""

from __future__ import annotations

import csv
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import ArrayLike, NDArray

from posmoor.metocean.site import SiteModel

Array = NDArray[np.float64]


@dataclass(frozen=True)
class Scatter:
    """Probability of each (Hs, Tp) bin of 3-hour sea states.

    Attributes
    ----------
    hs_edges : (nh + 1,) array
        Bin edges of Hs [m]; the last bin holds everything above its lower edge.
    tp_edges : (nt + 1,) array
        Bin edges of Tp [s]; the first and last bins hold the tails.
    probability : (nh, nt) array
        Probability of each bin [-], summing to 1.
    """

    hs_edges: Array
    tp_edges: Array
    probability: Array

    def __post_init__(self) -> None:
        p = np.asarray(self.probability, dtype=float)
        nh, nt = len(self.hs_edges) - 1, len(self.tp_edges) - 1
        if p.shape != (nh, nt):
            raise ValueError(
                f"probability: shape {p.shape}, expected ({nh}, {nt}) from the bin edges"
            )
        if np.any(~np.isfinite(p)) or np.any(p < 0):
            raise ValueError("probability: every entry must be a finite number >= 0")
        s = float(p.sum())
        if abs(s - 1.0) > 1e-3:
            raise ValueError(
                f"probability: sums to {s:.6g}; a scatter diagram must sum to 1 (within "
                "0.001). Give probabilities, or counts with normalise=True"
            )
        for name, e in (("hs_edges", self.hs_edges), ("tp_edges", self.tp_edges)):
            if np.any(np.diff(e) <= 0):
                raise ValueError(f"{name}: must increase strictly")

    @property
    def hs(self) -> Array:
        """Bin centres of Hs [m]."""
        return 0.5 * (self.hs_edges[1:] + self.hs_edges[:-1])

    @property
    def tp(self) -> Array:
        """Bin centres of Tp [s]."""
        return 0.5 * (self.tp_edges[1:] + self.tp_edges[:-1])

    def states(self, min_probability: float = 0.0) -> list[tuple[float, float, float]]:
        """(Hs, Tp, probability) of each bin above ``min_probability``, most likely first."""
        out = [
            (float(self.hs[i]), float(self.tp[j]), float(self.probability[i, j]))
            for i in range(len(self.hs))
            for j in range(len(self.tp))
            if self.probability[i, j] > min_probability
        ]
        return sorted(out, key=lambda s: -s[2])


def scatter_from_site(
    site: SiteModel,
    hs_step: float = 1.0,
    tp_step: float = 1.0,
    hs_max: float | None = None,
    tp_max: float = 22.0,
    n_sub: int = 40,
) -> Scatter:
    """Scatter diagram of a site model at the chosen resolution.

    Each bin's probability is ``int_{h bin} f_H(h) [F_T|H(t2|h) - F_T|H(t1|h)] dh``: the Hs
    marginal of a row is exact (``F_H(h2) - F_H(h1)``), its split over Tp is the density-
    weighted mean of the conditional probabilities (Gauss-Legendre, ``n_sub`` points per
    bin). The last Hs bin and both outer Tp bins hold the tails, so the rows sum to 1.

    Parameters
    ----------
    hs_step, tp_step : float
        Bin widths [m], [s].
    hs_max : float, optional
        Lower edge of the last (open) Hs bin [m]; default the 100-year Hs rounded up.
    tp_max : float
        Upper edge of the Tp bins [s] (the last bin is open above).
    """
    if not (hs_step > 0 and tp_step > 0):
        raise ValueError(f"hs_step = {hs_step!r}, tp_step = {tp_step!r}: must be > 0")
    top = hs_max if hs_max is not None else np.ceil(site.hs_return_value(100.0) / hs_step)
    top = float(top * hs_step if hs_max is None else hs_max)
    hs_edges = np.arange(0.0, top + 0.5 * hs_step, hs_step)
    tp_edges = np.arange(0.0, tp_max + 0.5 * tp_step, tp_step)
    x, w = np.polynomial.legendre.leggauss(n_sub)
    nh, nt = len(hs_edges) - 1, len(tp_edges) - 1
    p = np.zeros((nh, nt))
    t_inner = tp_edges[1:-1]
    F_h = site.hs.cdf(hs_edges)
    F_h[-1] = 1.0
    for i in range(nh):
        a, b = hs_edges[i], hs_edges[i + 1]
        if i == nh - 1:
            b = float(site.hs.ppf(1.0 - 1e-12))  # the open last bin, to the far tail
        # the Hs marginal of the bin is exact (its CDF); only the Tp split is averaged over
        # the bin, with the Hs density as weight (a hybrid model's density jumps at eta:
        # the bin is split there so that the quadrature sees a smooth integrand)
        cuts = [a, b]
        eta = getattr(site.hs, "eta", 0.0)
        if site.hs.kind == "lonowe" and a < eta < b:
            cuts = [a, eta, b]
        split = np.zeros(nt)
        mass = 0.0
        for lo, hi in zip(cuts[:-1], cuts[1:], strict=True):
            h = 0.5 * (hi - lo) * x + 0.5 * (lo + hi)
            fh = site.hs.pdf(h) * 0.5 * (hi - lo) * w
            Ft = site.tp.cdf(t_inner[None, :], h[:, None])  # (n_sub, nt - 1)
            F = np.concatenate([np.zeros((n_sub, 1)), Ft, np.ones((n_sub, 1))], axis=1)
            split += fh @ np.diff(F, axis=1)
            mass += fh.sum()
        p[i] = (F_h[i + 1] - F_h[i]) * split / mass if mass > 0 else 0.0
    return Scatter(hs_edges, tp_edges, p / p.sum())


def scatter_from_table(
    hs_edges: ArrayLike, tp_edges: ArrayLike, values: ArrayLike, normalise: bool = False
) -> Scatter:
    """A user's scatter table (probabilities, or counts with ``normalise=True``)."""
    v = np.asarray(values, dtype=float)
    if normalise:
        if not np.all(np.isfinite(v)) or np.any(v < 0) or v.sum() <= 0:
            raise ValueError("values: counts must be finite, >= 0 and not all zero")
        v = v / v.sum()
    return Scatter(np.asarray(hs_edges, float), np.asarray(tp_edges, float), v)


def read_scatter_csv(path: str | Path, normalise: bool = False) -> Scatter:
    """Read a scatter table CSV.

    Layout: the first row holds one empty cell, then the Tp bin edges [s] (n + 1 values);
    each following row holds a lower Hs edge [m] and the n values of its Tp bins; the last row
    holds the top Hs edge alone.
    """
    rows = [r for r in csv.reader(Path(path).read_text().splitlines()) if any(c.strip() for c in r)]
    tp_edges = [float(c) for c in rows[0][1:] if c.strip()]
    hs_lo, vals = [], []
    for r in rows[1:]:
        cells = [c for c in r if c.strip()]
        if len(cells) == 1:
            hs_lo.append(float(cells[0]))
            break
        hs_lo.append(float(cells[0]))
        vals.append([float(c) for c in cells[1:]])
    return scatter_from_table(hs_lo, tp_edges, vals, normalise=normalise)
