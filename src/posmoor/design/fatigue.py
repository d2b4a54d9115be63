"""Fatigue limit state of mooring lines: rainflow counting (the maintained ``rainflow``
package, ASTM E1049-85 four-point rule), T-N curves and Miner's sum (DNV-OS-E301 Ch.2 Sec.2
[4]), with the closed-form narrow-band (Rayleigh) damage as the reference."""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike

from posmoor.design.standards import SN_CURVES, TN_POLYESTER
from posmoor.mooring.line_types import LineType

__all__ = [
    "SECONDS_PER_YEAR",
    "cycles_to_failure",
    "miner_damage",
    "narrow_band_damage",
    "rainflow_ranges",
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


def cycles_to_failure(tension_range: ArrayLike, line_type: LineType) -> np.ndarray:
    """Cycles to failure of a line type at a tension range (T-N curve of its construction).

    Steel: ``N = a_D s^-m`` with s = range / A_nominal in MPa (DNV-OS-E301 Ch.2 Sec.2 [4.2.2];
    ``standards.SN_CURVES``); polyester: ``N = K R^-M``, R = range / MBL (API RP 2SK,
    ``standards.TN_POLYESTER``).

    Parameters
    ----------
    tension_range : array_like
        [N]
    line_type : LineType

    Returns
    -------
    ndarray
        Cycles to failure [-] (inf for a zero range).
    """
    r = np.asarray(tension_range, dtype=float)
    with np.errstate(divide="ignore"):
        if line_type.kind == "polyester":
            return TN_POLYESTER.k * (r / line_type.mbl) ** (-TN_POLYESTER.m)
        try:
            c = SN_CURVES[line_type.kind]
        except KeyError:
            raise ValueError(
                f"line type kind={line_type.kind!r} has no T-N curve; known: "
                f"{', '.join([*SN_CURVES, 'polyester'])}"
            ) from None
        area = c.area_factor * math.pi * line_type.d**2 / 4.0
        s_mpa = r / area / 1e6
        return c.a_d * s_mpa ** (-c.m)


def miner_damage(series: ArrayLike, line_type: LineType) -> float:
    """Miner's sum of one tension record: sum n_i / N(range_i) (DNV-OS-E301 Ch.2 Sec.2 [4.1]).

    Parameters
    ----------
    series : (n,) array_like
        Tension record. [N]
    line_type : LineType

    Returns
    -------
    float
        Damage accumulated over the record. [-]
    """
    r, c = rainflow_ranges(series)
    if r.size == 0:
        return 0.0
    return float(np.sum(c / cycles_to_failure(r, line_type)))


def narrow_band_damage(sigma: float, tz: float, duration: float, line_type: LineType) -> float:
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

    Returns
    -------
    float
        Damage. [-]
    """
    if line_type.kind == "polyester":
        a, m, scale = TN_POLYESTER.k, TN_POLYESTER.m, 1.0 / line_type.mbl
    else:
        c = SN_CURVES[line_type.kind]
        a, m = c.a_d, c.m
        scale = 1.0 / (c.area_factor * math.pi * line_type.d**2 / 4.0) / 1e6
    es = (2.0 * math.sqrt(2.0) * sigma * scale) ** m * math.gamma(1.0 + m / 2.0)
    return duration / tz * es / a
