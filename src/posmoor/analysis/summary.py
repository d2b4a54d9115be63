"""Summary of a results dataset: statistics and both-sided extremes per DOF and line.

Start-up excluded; extremes by the Rayleigh most probable value (DNV-OS-E301 ch. 2 sec. 2)
and, for line tensions, a Weibull fit of peaks (thesis sec. 3.7.1); the sample extreme beside.
"""

from __future__ import annotations

from collections.abc import Iterable
from typing import Any

import numpy as np
import xarray as xr
from numpy.typing import NDArray

from posmoor.analysis.extremes import fit_weibull_series
from posmoor.analysis.statistics import most_probable_maximum_rayleigh, zero_upcrossing_period

#: Units of the summary per variable when the dataset does not say (``units`` attributes of
#: results files hold composite strings for 6-DOF variables).
_ROTATIONS = ("roll", "pitch", "yaw")
_RAD2DEG = 180.0 / np.pi
RAYLEIGH_METHOD = (
    "Rayleigh (narrow-band Gaussian): mean +/- sigma sqrt(2 ln N), N = duration / T_z "
    "counted from the record (DNV-OS-E301 ch. 2 sec. 2)"
)
WEIBULL_METHOD = (
    "Weibull 2-parameter maximum-likelihood fit of the mean-upcrossing peaks above the mean, "
    "mode of the largest of N = peak rate x duration peaks (thesis eq. 3.40-3.42)"
)
_KEYS = (
    "mean",
    "std",
    "min",
    "max",
    "tz",
    "mpm_max",
    "mpm_min",
    "extreme_mean_side",
    "sample_extreme_mean_side",
)


def _stats(t: np.ndarray, x: np.ndarray, duration: float, weibull: bool = False) -> dict[str, Any]:
    """Statistics and both-sided extremes of one series (see :func:`summary_statistics`)."""
    # An interrupted run may leave NaN padding; NaN is not valid JSON, so skip such samples.
    ok = np.isfinite(x)
    t, x = t[ok], x[ok]
    out: dict[str, Any] = dict.fromkeys(_KEYS)
    if x.size == 0:
        return out
    mean = float(np.mean(x))
    std = float(np.std(x))
    lo, hi = float(np.min(x)), float(np.max(x))
    out.update(mean=mean, std=std, min=lo, max=hi)
    # The side a mooring engineer checks: the one the mean offset points to (a zero mean: max).
    down = mean < 0.0
    out["sample_extreme_mean_side"] = lo if down else hi
    # A constant load (current, mean wind) has no maxima to speak of.
    if std > 0.0:
        tz = zero_upcrossing_period(t, x)
        out["tz"] = tz
        if tz is not None and duration > tz:
            r = most_probable_maximum_rayleigh(std, duration, tz)
            out["mpm_max"] = mean + r
            out["mpm_min"] = mean - r
            out["extreme_mean_side"] = out["mpm_min"] if down else out["mpm_max"]
            out["extreme_method"] = RAYLEIGH_METHOD
        if weibull and t.size > 2:
            try:
                fit = fit_weibull_series(x, float(t[1] - t[0]))
            except ValueError as err:  # too few peaks: say why instead of a number
                out["mpm_max_weibull"] = None
                out["weibull_note"] = str(err)
            else:
                out["mpm_max_weibull"] = float(fit.mpm(duration))
                out["weibull_shape"] = float(fit.shape)
                out["weibull_n_peaks"] = int(fit.n_peaks)
                out["weibull_method"] = WEIBULL_METHOD
    return out


def _in_degrees(stats: dict[str, Any]) -> dict[str, Any]:
    """The same statistics of an angle with its keys ending ``_deg`` (conventions.md)."""
    out: dict[str, Any] = {}
    for k, v in stats.items():
        if k == "units":
            out[k] = "deg"
        elif k == "tz" or isinstance(v, str) or k.startswith("weibull_n"):
            out[k] = v
        else:
            out[f"{k}_deg"] = None if v is None else float(v) * _RAD2DEG
    return out


def _unit(ds: xr.Dataset, name: str, label: str | None) -> str:
    """One unit string per summarised series (rotations of 6-DOF variables separately)."""
    rot = label in _ROTATIONS
    if name == "eta":
        return "rad" if rot else "m"
    if name == "nu":
        return "rad/s" if rot else "m/s"
    if name.startswith("tau_"):
        return "N m" if rot else "N"
    units = str(ds[name].attrs.get("units", ""))
    # A composite "m (surge, ...), rad (roll, ...)" string: keep the part for this label.
    if "," in units and label is not None:
        return units.split(",")[1 if rot else 0].split("(")[0].strip()
    return units


def startup_mask(ds: xr.Dataset, startup: float | None = None) -> NDArray[np.bool_]:
    """True for the samples inside the excluded start-up ``[t0, t0 + startup)``.

    Parameters
    ----------
    ds : xarray.Dataset
        Results with ``time`` [s].
    startup : float, optional
        Start-up duration. Default: the dataset attribute ``startup_s``, else 0. [s]
    """
    t = np.asarray(ds["time"].values, dtype=float)
    ts = float(ds.attrs.get("startup_s", 0.0)) if startup is None else float(startup)
    if t.size == 0 or ts <= 0.0:
        return np.zeros(t.size, dtype=bool)
    return t < t[0] + ts


def summary_statistics(
    ds: xr.Dataset,
    variables: Iterable[str] | None = None,
    duration: float | None = None,
    startup: float | None = None,
) -> dict[str, Any]:
    """JSON-safe summary of every time series in a results dataset, start-up excluded.

    Parameters
    ----------
    ds : xarray.Dataset
        Results with dimension ``time`` [s] (conventions.md, Results).
    variables : iterable of str, optional
        Names to summarise. Default: every data variable along ``time``, i.e. ``eta``,
        ``nu``, every ``tau_*``, ``wave_elevation``, line tensions and thrusts; plus the
        derived ``offset_horizontal`` (sqrt(x^2 + y^2) from the origin) when ``eta`` is there.
    duration : float, optional
        Duration the most probable extremes refer to. Default: the record length after the
        start-up. [s]
    startup : float, optional
        Start-up time excluded from every statistic. Default: the dataset attribute
        ``startup_s`` (set from the scenario's ``startup`` rule), else 0. [s]

    Returns
    -------
    dict
        ``{name: {label: stats}}`` for variables with a second dimension (labels are the
        coordinate values as str: ``"surge"``, ``"1"``), ``{name: stats}`` for 1-D ones.
        ``stats`` has ``units``; ``mean``, ``std``, ``min``, ``max`` (sample values) [unit];
        ``tz`` [s]; ``mpm_max`` and ``mpm_min``, the most probable largest and smallest
        values (Rayleigh, narrow band: mean +/- sigma sqrt(2 ln(duration / tz))) [unit];
        ``extreme_mean_side`` and ``sample_extreme_mean_side``, the estimate and the sample
        extreme on the side of the mean (below for a negative mean, else above), which is the
        one a mooring engineer checks; ``extreme_method`` names the estimate. Line tensions
        add ``mpm_max_weibull`` from a Weibull fit of their peaks (``weibull_method``), or
        ``weibull_note`` saying why there is none. Angles (rotations of ``eta``) are in
        degrees with every key ending ``_deg`` (conventions.md), as in the plots. Non-finite
        samples are skipped; only Python floats, int, str and None, so
        ``json.dumps(..., allow_nan=False)`` takes it as is.

    Notes
    -----
    The MPM of the smallest value uses the minima of the same Gaussian process, which are as
    many as its maxima and mirror them about the mean.
    """
    t_all = np.asarray(ds["time"].values, dtype=float)
    keep = ~startup_mask(ds, startup)
    t = t_all[keep]
    length = float(t[-1] - t[0]) if t.size else 0.0
    dur = length if duration is None else float(duration)
    names = [n for n in ds.data_vars if "time" in ds[n].dims] if variables is None else variables

    summary: dict[str, Any] = {}
    for name in names:
        name = str(name)
        da = ds[name].transpose("time", ...)
        tension = name.startswith("line_tension")
        if da.ndim == 1:
            st = _stats(t, np.asarray(da.values, dtype=float)[keep], dur, tension)
            summary[name] = {"units": _unit(ds, name, None), **st}
            continue
        if da.ndim != 2:
            continue
        dim = da.dims[1]
        labels = da[dim].values if dim in da.coords else np.arange(da.shape[1])
        per: dict[str, Any] = {}
        for j, label in enumerate(labels):
            lab = str(label)
            st = _stats(t, np.asarray(da.values[:, j], dtype=float)[keep], dur, tension)
            st = {"units": _unit(ds, name, lab), **st}
            per[lab] = _in_degrees(st) if name == "eta" and lab in _ROTATIONS else st
        summary[name] = per
    if variables is None and "eta" in ds and "dof" in ds["eta"].dims:
        x = np.asarray(ds["eta"].sel(dof="surge").values, dtype=float)[keep]
        y = np.asarray(ds["eta"].sel(dof="sway").values, dtype=float)[keep]
        # The magnitude is not Gaussian: its extreme comes from a Weibull fit of its peaks.
        st = _stats(t, np.hypot(x, y), dur, weibull=True)
        st["mpm_min"] = None  # a magnitude has no lower Gaussian tail
        summary["offset_horizontal"] = {
            "units": "m",
            "long_name": "horizontal offset from the origin, sqrt(x^2 + y^2)",
            **st,
        }
    return summary
