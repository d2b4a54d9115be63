"""Offline reliability index of each mooring line from a results dataset's fairlead tensions.

Thesis eq. 3.47 with the extreme's scatter (:mod:`posmoor.mooring.reliability`) over a moving
window, by the same statistics as the online setpoint-chasing block, so that runs with and
without the block are compared on one measure (posmoor issue 7).
"""

from __future__ import annotations

import math
from typing import Literal

import numpy as np
import xarray as xr
from numpy.typing import ArrayLike

from posmoor.mooring.reliability import reliability_index as _index
from posmoor.stats.extremes import (
    STORM_DURATION,
    MovingWindowExtremes,
    extreme_by_gust_factor,
    gust_factor,
)

__all__ = ["reliability_index", "window_statistics"]


def window_statistics(
    window: MovingWindowExtremes,
    storm_duration: float = STORM_DURATION,
    route: Literal["weibull", "gust"] = "weibull",
    fallback_k: float = 3.7,
) -> tuple[float, float]:
    """Dynamic allowance D = T_ex - mean and extreme scatter sigma_ex of one full window.

    The route of ``SetpointChasingBlock._statistics``: Weibull peaks and the Gumbel law of the
    storm maximum (thesis eq. 3.42-3.43); with too few peaks (or route "gust") the Gaussian
    gust factor of ``storm_duration / T_z`` cycles (eq. 3.44) with the Rayleigh scatter of the
    largest peak; with fewer than ``MIN_CYCLES`` cycles ``fallback_k`` and no scatter; a
    constant record gives D = sigma_ex = 0.

    Returns
    -------
    (float, float)
        D [N] and sigma_ex [N].
    """
    if route == "weibull":
        try:
            g = window.gumbel(storm_duration)
            return max(g.mean - window.mean, 0.0), float(g.std)
        except ValueError:
            pass  # too few peaks: the slow drift dominates the tension; gust factor
    sd = window.std
    if sd == 0.0:
        return 0.0, 0.0
    try:
        nn = storm_duration / window.tz()
        k = gust_factor(nn, "expected")
        s_ex = math.pi * sd / (math.sqrt(6.0) * math.sqrt(2.0 * math.log(nn)))
    except ValueError:
        k, s_ex = fallback_k, 0.0
    return float(extreme_by_gust_factor(0.0, sd, k)), s_ex


def reliability_index(
    dataset: xr.Dataset,
    mbl: ArrayLike,
    mbl_cov: float = 0.1,
    window: float = 1200.0,
    update_interval: float = 60.0,
    sample_time: float = 1.0,
    storm_duration: float = STORM_DURATION,
    route: Literal["weibull", "gust"] = "weibull",
    fallback_k: float = 3.7,
    broken_below: float = 1.0,
) -> xr.DataArray:
    """Per-line reliability index over a moving window of the recorded fairlead tensions.

    At every ``update_interval`` once the first window is full, each line's last ``window``
    seconds of ``line_tension_fairlead``, sampled every ``sample_time``, give the window mean
    T, the dynamic allowance D and the scatter sigma_ex (:func:`window_statistics`), and

        delta_i = (T_c,i - T_i - D_i) / sqrt((cov T_c,i)^2 + sigma_ex,i^2)     (eq. 3.47 + scatter)

    (``mooring.reliability.reliability_index``), the index the chasing block computes online
    from the same window (with its defaults for the keyword values here). A window holding a
    sample of a broken line (tension below ``broken_below``) gives NaN for that line.

    Parameters
    ----------
    dataset : xarray.Dataset
        Results with ``line_tension_fairlead`` (time, line) [N] on a grid whose step divides
        ``sample_time``.
    mbl : array_like
        Mean breaking strength T_c per line (or one value). [N]
    mbl_cov : float
        Coefficient of variation of the breaking strength. [-]
    window, update_interval, sample_time : float
        Window length, time between two evaluations and sample step of the window. [s]
    storm_duration : float
        Duration the extreme refers to (3 h). [s]
    route : {"weibull", "gust"}
    fallback_k : float
        Gust factor when the window holds fewer than ``MIN_CYCLES`` cycles. [-]
    broken_below : float
        Tension at or below which a line counts as broken. [N]

    Returns
    -------
    xarray.DataArray
        ``reliability_index`` (time, line), time the end of each window. [-]
    """
    ten = dataset["line_tension_fairlead"]
    t = np.asarray(ten["time"].values, dtype=float)
    if t.size < 2:
        raise ValueError("dataset: fewer than 2 time samples of line_tension_fairlead")
    dt = float(t[1] - t[0])
    stride = sample_time / dt
    if abs(stride - round(stride)) > 1e-9 or round(stride) < 1:
        raise ValueError(
            f"sample_time = {sample_time} s is not a whole multiple of the results step {dt} s"
        )
    every = update_interval / sample_time
    if abs(every - round(every)) > 1e-9 or round(every) < 1:
        raise ValueError(
            f"update_interval = {update_interval} s is not a whole multiple of sample_time "
            f"= {sample_time} s"
        )
    stride, every = int(round(stride)), int(round(every))
    x = np.asarray(ten.values, dtype=float)[::stride]
    ts = t[::stride]
    n_lines = x.shape[1]
    mu = np.broadcast_to(np.asarray(mbl, dtype=float), (n_lines,))
    cap = int(round(window / sample_time))
    if cap > ts.size:
        raise ValueError(f"window = {window} s is longer than the record ({ts[-1] - ts[0]:g} s)")
    ends = np.arange(cap, ts.size + 1, every)  # exclusive end index of each window
    out = np.full((ends.size, n_lines), np.nan)
    for i in range(n_lines):
        xi = x[:, i]
        for j, e in enumerate(ends):
            seg = xi[e - cap : e]
            if not np.all(np.isfinite(seg)) or np.any(seg <= broken_below):
                continue
            w = MovingWindowExtremes(window, sample_time)
            w.push(seg)
            d_all, s_ex = window_statistics(w, storm_duration, route, fallback_k)
            out[j, i] = float(_index(mu[i], mbl_cov, w.mean + d_all, s_ex))
    return xr.DataArray(
        out,
        dims=("time", "line"),
        coords={"time": ts[ends - 1], "line": ten["line"].values},
        name="reliability_index",
        attrs={
            "units": "-",
            "long_name": f"offline reliability index of each line (thesis eq. 3.47 + scatter), "
            f"{window:g}-s moving window",
        },
    )
