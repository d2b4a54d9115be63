"""Fatigue limit state of mooring lines: rainflow counting (the maintained ``rainflow``
package, ASTM E1049-85 four-point rule), T-N curves and Miner's sum (DNV-OS-E301 Ch.2 Sec.2
[4]), with the closed-form narrow-band (Rayleigh) damage as the reference."""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike

from posmoor.design.standards import SN_CURVES, TN_POLYESTER, Standard
from posmoor.mooring.line_types import LineType

__all__ = [
    "SECONDS_PER_YEAR",
    "cycles_to_failure",
    "miner_damage",
    "narrow_band_damage",
    "rainflow_ranges",
    "tn_curve_label",
]

SECONDS_PER_YEAR = 365.25 * 86400.0


def rainflow_ranges(series: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
    """Tension ranges and their cycle counts (half cycles count 0.5), ASTM E1049-85 5.4.4.

    Rainflow counting is done by the ``rainflow`` package (maintained, ASTM E1049 rule); no
    binning, so the ranges are exact.

    Parameters
    ----------
    series : (n,) array_like
        Tension time series. [N]

    Returns
    -------
    (ranges, counts) : arrays
        Ranges [N] and counts [-].
    """
    import rainflow

    y = np.asarray(series, dtype=float)
    if y.ndim != 1 or y.size < 3 or not np.all(np.isfinite(y)):
        raise ValueError("series must be a finite 1-D tension record of at least 3 samples")
    rc = [(r, c) for r, c in rainflow.count_cycles(_turning_points(y)) if r > 0.0]
    if not rc:
        return np.zeros(0), np.zeros(0)
    r, c = np.array(rc).T
    return r, c


def _turning_points(y: np.ndarray) -> np.ndarray:
    """The record reduced to its end points and local extrema (plateaus collapsed).

    Rainflow counting depends only on the sequence of reversals, so this changes no count; it
    is done with NumPy because the package's own reversal scan is a Python loop (slow on
    hours of tension sampled at 5 Hz).
    """
    d = np.diff(y)
    keep = np.flatnonzero(d != 0.0)
    if keep.size == 0:
        return y[:2]
    z = np.concatenate((y[keep], y[-1:]))  # drop repeated values (plateaus)
    dz = np.diff(z)
    turn = np.flatnonzero(dz[:-1] * dz[1:] < 0.0) + 1
    return np.concatenate((z[:1], z[turn], z[-1:]))


def _curve(line_type: LineType, standard: Standard | None) -> tuple[float, float, float, str]:
    """``(a, m, scale, label)`` of the T-N curve N = a (scale range)^-m of a line type.

    DNV-OS-E301 (``standard`` None or DNV): steel in nominal stress range [MPa]
    (``standards.SN_CURVES``), polyester in range / MBL (``standards.TN_POLYESTER``);
    ISO 19901-7 and API RP 2SK: every kind in range / MBL (``Standard.tn``).
    """
    if standard is not None and standard.tn:
        c = standard.tn.get(line_type.kind)
        if c is None:
            raise ValueError(
                f"line type kind={line_type.kind!r} has no T-N curve in {standard.title}; "
                f"known: {', '.join(standard.tn)}"
            )
        return c.k, c.m, 1.0 / line_type.mbl, c.source + ("; check" if c.check else "")
    if line_type.kind == "polyester":
        t = TN_POLYESTER
        return t.k, t.m, 1.0 / line_type.mbl, t.source + ("; check" if t.check else "")
    try:
        c = SN_CURVES[line_type.kind]
    except KeyError:
        raise ValueError(
            f"line type kind={line_type.kind!r} has no T-N curve; known: "
            f"{', '.join([*SN_CURVES, 'polyester'])}"
        ) from None
    area = c.area_factor * math.pi * line_type.d**2 / 4.0
    return c.a_d, c.m, 1.0 / area / 1e6, c.source + ("; check" if c.check else "")


def tn_curve_label(line_type: LineType, standard: Standard | None = None) -> str:
    """The T-N curve a line type is checked with: its parameters and source."""
    a, m, _, src = _curve(line_type, standard)
    return f"{line_type.kind}: N = {a:g} S^-{m:g} ({src})"


def cycles_to_failure(
    tension_range: ArrayLike, line_type: LineType, standard: Standard | None = None
) -> np.ndarray:
    """Cycles to failure of a line type at a tension range (T-N curve of its construction).

    Steel: ``N = a_D s^-m`` with s = range / A_nominal in MPa (DNV-OS-E301 Ch.2 Sec.2 [4.2.2];
    ``standards.SN_CURVES``); polyester: ``N = K R^-M``, R = range / MBL (API RP 2SK,
    ``standards.TN_POLYESTER``); with an ISO 19901-7 or API RP 2SK ``standard`` every kind
    ``N = K R^-M`` (its ``tn`` curves).

    Parameters
    ----------
    tension_range : array_like
        [N]
    line_type : LineType
    standard : Standard, optional
        Factor set (default DNV-OS-E301).

    Returns
    -------
    ndarray
        Cycles to failure [-] (inf for a zero range).
    """
    r = np.asarray(tension_range, dtype=float)
    a, m, scale, _ = _curve(line_type, standard)
    with np.errstate(divide="ignore"):
        return a * (r * scale) ** (-m)


def miner_damage(series: ArrayLike, line_type: LineType, standard: Standard | None = None) -> float:
    """Miner's sum of one tension record: sum n_i / N(range_i) (DNV-OS-E301 Ch.2 Sec.2 [4.1]).

    Parameters
    ----------
    series : (n,) array_like
        Tension record. [N]
    line_type : LineType
    standard : Standard, optional
        Factor set whose T-N curves apply (default DNV-OS-E301).

    Returns
    -------
    float
        Damage accumulated over the record. [-]
    """
    r, c = rainflow_ranges(series)
    if r.size == 0:
        return 0.0
    return float(np.sum(c / cycles_to_failure(r, line_type, standard)))


def narrow_band_damage(
    sigma: float,
    tz: float,
    duration: float,
    line_type: LineType,
    standard: Standard | None = None,
) -> float:
    """Closed-form Miner damage of a narrow-band Gaussian tension process (Rayleigh ranges).

    For a T-N curve ``N = a S^-m`` (S the range in the curve's measure) and Rayleigh-distributed
    amplitudes of standard deviation sigma, ranges are S = 2 A and
    ``E[S^m] = (2 sqrt(2) sigma_s)^m Gamma(1 + m/2)``; the damage over a duration is
    ``D = (duration / T_z) E[S^m] / a`` (DNV-RP-C203 (2016) eq. D.? / Naess & Moan 2013 sec.
    10.4: the narrow-band approximation).

    Parameters
    ----------
    sigma : float
        Standard deviation of the tension. [N]
    tz : float
        Mean zero-upcrossing period. [s]
    duration : float
        [s]
    line_type : LineType
    standard : Standard, optional
        Factor set whose T-N curves apply (default DNV-OS-E301).

    Returns
    -------
    float
        Damage. [-]
    """
    a, m, scale, _ = _curve(line_type, standard)
    es = (2.0 * math.sqrt(2.0) * sigma * scale) ** m * math.gamma(1.0 + m / 2.0)
    return duration / tz * es / a
