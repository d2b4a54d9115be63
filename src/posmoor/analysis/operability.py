"""Operability of a moored rig over a site's weather, from a batch of time-domain cases.

Each case (sea state x heading x control mode x seed) gives the maxima of the criteria
(offset, line utilisation, roll/pitch, thruster utilisation); the seeds' maxima are fitted
with a Gumbel law (:func:`posmoor.analysis.extremes.fit_gumbel`) and taken to the reference
duration (a 3-hour sea state) by the max-stability of the Gumbel law: the largest of n
independent Gumbel(u, 1/alpha) maxima is Gumbel(u + ln(n) / alpha, 1/alpha) (Coles 2001,
sec. 3.1.4; the consecutive short windows are taken as independent). A sea state passes when
every criterion's most probable 3-hour maximum is within its limit. The limiting Hs per
heading and mode interpolates the governing criterion's ratio to its limit in Hs; the
operability is the site's probability of Hs below that limit, weighted over the wave sectors.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal

import numpy as np
import xarray as xr
from pydantic import BaseModel, ConfigDict, Field

from posmoor.analysis.extremes import fit_gumbel

#: record variable of each criterion (posmoor.batch.extract) and the factor to its limit's unit
CRITERIA = {
    "offset": ("offset_max", 1.0, "m"),
    "line_utilisation": ("line_utilisation_max", 1.0, "-"),
    "roll_pitch_deg": ("roll_pitch_max", 180.0 / math.pi, "deg"),
    "thruster_utilisation": ("thruster_utilisation_max", 1.0, "-"),
}


class _M(BaseModel):
    model_config = ConfigDict(extra="forbid")


class Criteria(_M):
    """Operating limits (null: not checked)."""

    offset: float | None = Field(20.0, gt=0, description="Watch circle: largest offset [m]")
    line_utilisation: float | None = Field(
        0.5, gt=0, le=1.0, description="Largest fairlead tension / MBL [-]"
    )
    roll_pitch_deg: float | None = Field(4.0, gt=0, le=45.0, description="|roll|, |pitch| [deg]")
    thruster_utilisation: float | None = Field(
        0.95, gt=0, le=1.5, description="Largest |thrust| / capacity [-]"
    )


class Axes(_M):
    """Which plan axis is which."""

    sea_state: str = Field("sea_state", description="Axis of the sea states (Hs, Tp, ...)")
    heading: str = Field("heading", description="Axis of the wave directions")
    mode: str = Field("mode", description="Axis of the control modes")
    seed: str = Field("seed", description="Axis of the seeds")


class OperabilityConfig(_M):
    """The ``operability`` section of a plan."""

    site: str | dict[str, Any] = Field("north-sea", description="Built-in site or parameters")
    axes: Axes = Field(default_factory=Axes)
    criteria: Criteria = Field(default_factory=Criteria)
    reference_duration: float = Field(
        10800.0, gt=0, description="Duration the extremes are taken to [s] (a sea state)"
    )
    confidence: float = Field(0.9, gt=0, lt=1, description="Level of the Gumbel intervals [-]")
    use_upper_bound: bool = Field(
        False, description="Judge on the interval's upper end, not the most probable value"
    )
    rig_heading_deg: float = Field(0.0, description="Rig heading [deg] clockwise from North")
    symmetry: Literal["none", "port-starboard", "double"] = Field(
        "double", description="Rig symmetry used to map the site's sectors to the headings run"
    )
    windows_hours: list[float] = Field(
        default_factory=lambda: [6.0, 12.0, 24.0, 48.0, 72.0], description="Window lengths [h]"
    )
    series_years: float = Field(20.0, gt=0, le=1000, description="Synthetic series length [y]")
    series_seed: int = Field(0, ge=0, description="Seed of the synthetic series")
    hindcast: str | None = Field(None, description="Hindcast CSV instead of a synthetic series")


def _fold(rel: np.ndarray, symmetry: str) -> np.ndarray:
    """Relative wave direction folded by the rig's symmetry [deg]."""
    r = np.mod(rel, 360.0)
    if symmetry in ("port-starboard", "double"):
        r = np.minimum(r, 360.0 - r)  # [0, 180]
    if symmetry == "double":
        r = np.minimum(r, 180.0 - r)  # [0, 90]
    return r


def _axis_values(ds: xr.Dataset, axis: str, key: str) -> np.ndarray:
    """Numeric values of ``key`` along ``axis`` (a key axis or a grouped axis' coordinate)."""
    if axis == key and np.issubdtype(ds[axis].dtype, np.number):
        return np.asarray(ds[axis].values, dtype=float)
    name = f"{axis}:{key}"
    if name in ds.coords:
        return np.asarray(ds[name].values, dtype=float)
    raise ValueError(
        f"axis '{axis}' does not set {key}; the operability needs it (coordinates: "
        f"{', '.join(str(c) for c in ds.coords)})"
    )


@dataclass
class Operability:
    """Results of :func:`evaluate`: an xarray dataset and the inputs used."""

    dataset: xr.Dataset
    site: Any
    config: OperabilityConfig
    series: Any = None

    def summary(self) -> dict:
        ds = self.dataset
        out: dict = {"site": self.site.name, "modes": {}}
        for m in ds["mode"].values:
            d = ds.sel(mode=m)
            out["modes"][str(m)] = {
                "operability": float(d["operability"]),
                "hours_per_year": float(d["hours_per_year"]),
                "hs_limit_m": {
                    f"{h:g}": float(v)
                    for h, v in zip(ds["heading"].values, d["hs_limit"].values, strict=True)
                },
                "window_probability": {
                    f"{w:g} h": float(v)
                    for w, v in zip(
                        ds["window"].values, d["window_probability"].values, strict=True
                    )
                },
                "fuel_tonnes_per_year": float(d["fuel_tonnes_per_year"]),
                **(
                    {"hotel_fuel_tonnes_per_year": float(d["hotel_fuel_tonnes_per_year"])}
                    if "hotel_fuel_tonnes_per_year" in d
                    else {}
                ),
                "cells": int(d["passed"].size),
                "judged_cells": int(d["judged"].sum()) if "judged" in d else int(d["passed"].size),
                "screened_cells": int(d["screened"].sum()) if "screened" in d else 0,
            }
            mo = out["modes"][str(m)]
            if "screen_checked" in d:
                mo["screen_checked_cells"] = int(d["screen_checked"].sum())
                mo["screen_check_agrees"] = int(d["screen_agrees"].sum())
            if (
                "supervisor_hours_per_year" in d
                and np.isfinite(d["supervisor_hours_per_year"]).all()
            ):
                mo["supervisor_modes"] = {
                    str(q): {
                        "hours_per_year": float(
                            d["supervisor_hours_per_year"].sel(supervisor_mode=q)
                        ),
                        "fuel_tonnes_per_year": float(
                            d["supervisor_fuel_tonnes_per_year"].sel(supervisor_mode=q)
                        ),
                        **(
                            {
                                "hotel_fuel_tonnes_per_year": float(
                                    d["supervisor_hotel_fuel_tonnes_per_year"].sel(
                                        supervisor_mode=q
                                    )
                                )
                            }
                            if "supervisor_hotel_fuel_tonnes_per_year" in d
                            else {}
                        ),
                    }
                    for q in ds["supervisor_mode"].values
                }
                mo["supervisor_switches_per_hour"] = float(d["supervisor_switches_per_hour"])
        return out


def _extreme(values: np.ndarray, n_windows: float, confidence: float) -> tuple[float, float, float]:
    """Most probable reference-duration maximum and its interval from the seeds' maxima."""
    v = values[np.isfinite(values)]
    if v.size == 0:
        return (np.nan, np.nan, np.nan)
    if v.size < 3 or np.std(v) == 0.0:
        m = float(v.max())  # too few seeds for a fit: the largest seen
        return (m, m, m)
    g = fit_gumbel(v, method="mle", confidence=confidence)
    shift = math.log(n_windows) / g.alpha if n_windows > 1 else 0.0
    return (g.u + shift, g.u_ci[0] + shift, g.u_ci[1] + shift)


def _screened_estimates(
    ds: xr.Dataset, order: tuple[str, ...], names: list[str], cfg: OperabilityConfig
) -> np.ndarray:
    """Screen maxima per criterion, sea state, heading and mode: the largest over the seeds.

    The ``screen_*`` moments of a store (:func:`posmoor.batch.screen.screen_record`) taken
    to the reference duration as most probable maxima (Rayleigh peaks); NaN where a case has
    none, and for the thruster utilisation (the screen is of the passive rig).
    """
    from posmoor.analysis.gaussian_maxima import stats_maxima

    keys = [f"screen_{k}_{q}" for k in ("offset", "roll_pitch", "tension") for q in _MOM_KEYS]
    missing = [k for k in keys + ["screen_mbl"] if k not in ds]
    if missing:
        raise ValueError(f"screened cases without their screen estimates ({', '.join(missing)})")
    stats = {k.removeprefix("screen_"): ds[k].transpose(*order, ...).values for k in keys}
    mx = stats_maxima(stats, ds["screen_mbl"].transpose(*order, ...).values, cfg.reference_duration)
    out = []
    for n in names:
        var, factor, _ = CRITERIA[n]
        if var in mx:
            v = np.asarray(mx[var], float) * factor
        else:
            v = np.full(np.shape(mx["offset_max"]), np.nan)
        with np.errstate(all="ignore"):
            fin = np.isfinite(v).any(axis=-1)
            out.append(np.where(fin, np.nanmax(np.where(np.isfinite(v), v, -np.inf), -1), np.nan))
    return np.asarray(out)


_MOM_KEYS = ("mean", "var", "m2")


def evaluate(
    ds: xr.Dataset,
    config: OperabilityConfig | dict,
    case_duration: float,
    hotel_fuel_tonnes_per_day: dict[str, float] | None = None,
) -> Operability:
    """Pass/fail per sea state, heading and mode; limiting Hs; operability; windows; fuel.

    Parameters
    ----------
    ds : xarray.Dataset
        :func:`posmoor.batch.open` of the plan's store.
    config : OperabilityConfig or dict
    case_duration : float
        Simulated duration of each case [s] (after any transient the record includes).
    hotel_fuel_tonnes_per_day : dict, optional
        Per plan mode, the fuel rate of its power plant with the hotel load alone (no thrust)
        [t/day], 0 for a mode with no power plant in the loop
        (:func:`posmoor.batch.hotel_fuel_per_day`). With it the result splits each mode's
        annual fuel into the hotel load's part (``hotel_fuel_tonnes_per_year``, and per
        supervisor mode) and the thrusters' extra fuel above it: the records' fuel counts
        the hotel load wherever a power plant is modelled, and none where there is none.
    """
    from posmoor.metocean import get_site, site_from_parameters, synthetic_series
    from posmoor.metocean.series import read_hindcast_csv, window_probability

    cfg = config if isinstance(config, OperabilityConfig) else OperabilityConfig(**config)
    ax = cfg.axes
    for a in (ax.sea_state, ax.heading, ax.mode, ax.seed):
        if a not in ds.dims:
            raise ValueError(
                f"operability.axes: '{a}' is not an axis of the plan ({list(ds.dims)})"
            )
    site = get_site(cfg.site) if isinstance(cfg.site, str) else site_from_parameters(cfg.site)
    hs = _axis_values(ds, ax.sea_state, "waves.hs")
    tp = _axis_values(ds, ax.sea_state, "waves.tp")
    heads = _axis_values(ds, ax.heading, "waves.direction_deg")
    modes = [str(m) for m in ds[ax.mode].values]
    order = (ax.sea_state, ax.heading, ax.mode, ax.seed)
    n_win = max(1.0, cfg.reference_duration / case_duration)
    names = [k for k, v in cfg.criteria.model_dump().items() if v is not None]
    ns, nh, nm = len(hs), len(heads), len(modes)
    est = np.full((len(names), ns, nh, nm, 3), np.nan)
    for c, name in enumerate(names):
        var, factor, _ = CRITERIA[name]
        if var not in ds:  # every case screened: no time-domain record in the store
            continue
        arr = ds[var].transpose(*order).values * factor
        for i in range(ns):
            for j in range(nh):
                for k in range(nm):
                    est[c, i, j, k] = _extreme(arr[i, j, k], n_win, cfg.confidence)
    status = ds["status"].transpose(*order).values
    # cells the plan's frequency-domain screen cleared (every seed screened, none run in time
    # domain): judged on the screen's most probable maxima over the reference duration
    # (posmoor.analysis.gaussian_maxima.stats_maxima), the largest over the seeds, with no interval
    screened = (status == 3).all(axis=-1)
    if screened.any():
        est[:, screened] = _screened_estimates(ds, order, names, cfg)[:, screened, None]
    limits = np.array([getattr(cfg.criteria, n) for n in names], dtype=float)
    judged = est[..., 2] if cfg.use_upper_bound else est[..., 0]
    ratio = judged / limits[:, None, None, None]
    gov = np.nanmax(np.where(np.isfinite(ratio), ratio, -np.inf), axis=0)
    done = np.isin(status, (1, 3)).all(axis=-1)
    passed = (gov <= 1.0) & done
    # a cell with a seed unfinished (status 0) is not judged: a plan may run a mode only at
    # the sea states that bracket its limit, and a store may be judged while it runs; a
    # failed case judges its cell failed
    judged = (status != 0).all(axis=-1)
    # limiting Hs per heading and mode, from the judged states sorted by Hs
    srt = np.argsort(hs)
    lim = np.zeros((nh, nm))
    for j in range(nh):
        for k in range(nm):
            jd = judged[srt, j, k]
            hj = hs[srt][jd]
            r = gov[srt, j, k][jd]
            ok = passed[srt, j, k][jd]
            fail = np.flatnonzero(~ok)
            if hj.size == 0:
                lim[j, k] = np.nan  # nothing run for this heading and mode
            elif fail.size == 0:
                lim[j, k] = hj[-1]  # all pass: credited up to the largest state run
            elif fail[0] == 0:
                # the smallest judged state fails: no workable weather credited when it is the
                # plan's smallest, undetermined (NaN) when smaller states were not run
                lim[j, k] = 0.0 if jd[0] else np.nan
            else:
                i0, i1 = fail[0] - 1, fail[0]
                h0, h1, r0, r1 = hj[i0], hj[i1], r[i0], r[i1]
                f = (1.0 - r0) / (r1 - r0) if np.isfinite(r1) and r1 > r0 else 0.0
                lim[j, k] = h0 + np.clip(f, 0.0, 1.0) * (h1 - h0)
    # operability per heading and mode, and weighted over the site's sectors
    op_head = site.hs.cdf(lim)
    rel = np.asarray(site.sectors_deg) - cfg.rig_heading_deg
    f_sec = _fold(rel, cfg.symmetry)
    f_run = _fold(heads - cfg.rig_heading_deg, cfg.symmetry)
    near = np.argmin(np.abs(f_sec[:, None] - f_run[None, :]), axis=1)  # sector -> heading run
    p_sec = np.asarray(site.sector_probability)
    op_mode = (p_sec[:, None] * op_head[near, :]).sum(axis=0)
    # weather windows from a series with persistence
    if cfg.hindcast:
        ser = read_hindcast_csv(cfg.hindcast)
    else:
        ser = synthetic_series(site, cfg.series_years, cfg.series_seed)
    f_ser = _fold(ser.direction_deg - cfg.rig_heading_deg, cfg.symmetry)
    near_ser = np.argmin(np.abs(f_ser[:, None] - f_run[None, :]), axis=1)
    winp = np.zeros((nm, len(cfg.windows_hours)))
    ser_op = np.zeros(nm)
    for k in range(nm):
        if not np.isfinite(lim[:, k]).all():  # a heading's limit undetermined
            ser_op[k], winp[k] = np.nan, np.nan
            continue
        ok = ser.hs <= lim[near_ser, k]
        ser_op[k] = ok.mean()
        winp[k] = window_probability(ok, ser.dt_hours, cfg.windows_hours)
    # annual fuel: mean over seeds, interpolated in Hs, weighted by the Hs marginal and sectors
    if "fuel_tonnes_per_day" in ds:
        fuel = ds["fuel_tonnes_per_day"].transpose(*order).values.copy()
    else:
        fuel = np.full(status.shape, np.nan)
    # the screen clears passive cases only (closed loop always runs): no propulsion fuel
    fuel[status == 3] = 0.0
    hq = np.linspace(0.0, site.hs_return_value(100.0), 400)
    w = np.diff(site.hs.cdf(np.concatenate([[0.0], 0.5 * (hq[1:] + hq[:-1]), [np.inf]])))

    def annual(x: np.ndarray) -> np.ndarray:
        """Year's mean of a per-case rate (sea state, heading, mode, seed): the seeds' mean
        interpolated in Hs over the states run (one not run takes the nearest run state's
        value: np.interp holds the end values), weighted by the Hs marginal and the sectors;
        NaN for a mode with a heading none of whose states has run."""
        with np.errstate(all="ignore"), warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)  # a cell not run: all seeds NaN
            xm = np.nanmean(np.where(np.isfinite(x), x, np.nan), axis=-1)
        yr = np.zeros(nm)
        for k in range(nm):
            per_head = np.zeros(nh)
            for j in range(nh):
                jd = judged[srt, j, k]
                if not jd.any():
                    per_head[j] = np.nan
                    continue
                per_head[j] = np.interp(hq, hs[srt][jd], np.nan_to_num(xm[srt, j, k][jd])) @ w
            yr[k] = (p_sec * per_head[near]).sum()
        return yr

    fuel_year = 365.25 * annual(fuel)
    hotel_rate = None
    if hotel_fuel_tonnes_per_day is not None:
        missing = [m for m in modes if m not in hotel_fuel_tonnes_per_day]
        if missing:
            raise ValueError(
                f"hotel_fuel_tonnes_per_day: no rate for the plan's modes {missing}; give one "
                "per mode (0 for a mode with no power plant)"
            )
        hotel_rate = np.array([float(hotel_fuel_tonnes_per_day[m]) for m in modes])
        # the hotel load alone over the year, on the same weights as the fuel (cells run)
        ran = np.where(np.isfinite(fuel), 1.0, np.nan)
        hotel_year = 365.25 * annual(hotel_rate[None, None, :, None] * ran)
    # the supervisor's modes (posmoor.batch.extract._mode_record): a mode of the plan whose
    # cases recorded them gets its year's hours and fuel per supervisor mode
    sup_vars = {}
    if "mode_time_fraction" in ds and "supervisor_mode" in ds.dims:
        sup_modes = [str(x) for x in ds["supervisor_mode"].values]
        has = np.isfinite(ds["mode_time_fraction"].transpose(*order, "supervisor_mode").values)
        has_mode = has.any(axis=(0, 1, 3, 4))  # per plan mode
        tf = ds["mode_time_fraction"].transpose(*order, "supervisor_mode").values
        fb = ds["fuel_tonnes_per_day_by_mode"].transpose(*order, "supervisor_mode").values
        sw = ds["mode_switches"].transpose(*order).values
        hours = np.full((nm, len(sup_modes)), np.nan)
        fuel_by = np.full((nm, len(sup_modes)), np.nan)
        for q in range(len(sup_modes)):
            hours[:, q] = 8766.0 * annual(tf[..., q])
            fuel_by[:, q] = 365.25 * annual(fb[..., q])
        hours[~has_mode] = np.nan
        fuel_by[~has_mode] = np.nan
        # switches per hour of the run's time, mean over the cells run
        with np.errstate(all="ignore"), warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)
            rec_h = float(case_duration) / 3600.0
            sw_h = np.array([np.nanmean(sw[:, :, k]) / rec_h for k in range(nm)])
        sw_h[~has_mode] = np.nan
        sup_vars = {}
        if hotel_rate is not None:  # the plant's hotel fuel for the hours in each mode
            sup_vars["supervisor_hotel_fuel_tonnes_per_year"] = (
                ("mode", "supervisor_mode"),
                hotel_rate[:, None] * hours / 24.0,
                {"units": "t", "long_name": "hotel load's fuel a year in each supervisor mode"},
            )
        sup_vars |= {
            "supervisor_hours_per_year": (
                ("mode", "supervisor_mode"),
                hours,
                {"units": "h", "long_name": "hours a year in each supervisor mode"},
            ),
            "supervisor_fuel_tonnes_per_year": (
                ("mode", "supervisor_mode"),
                fuel_by,
                {"units": "t", "long_name": "fuel a year burnt in each supervisor mode"},
            ),
            "supervisor_switches_per_hour": (
                ("mode",),
                sw_h,
                {"units": "1/h", "long_name": "mode switches per hour, mean over the cases"},
            ),
        }
    # the screen's check subset: decided cells run in time domain all the same
    if "screen_decision" in ds and "screen_check" in ds:
        dec = ds["screen_decision"].transpose(*order).values.astype(str)
        chk = ds["screen_check"].transpose(*order).values.astype(bool)
        checked = chk.all(axis=-1) & (status == 1).all(axis=-1)
        agrees = checked & (passed == (dec == "pass").all(axis=-1))
        sr = ds["screen_ratio"].transpose(*order).values
        with np.errstate(all="ignore"), warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)
            scr_ratio = np.nanmax(sr, axis=-1)
        sup_vars |= {
            "screen_checked": (
                ("sea_state", "heading", "mode"),
                checked,
                {"long_name": "decided by the screen and run in time domain to check it"},
            ),
            "screen_agrees": (
                ("sea_state", "heading", "mode"),
                agrees,
                {"long_name": "a checked cell whose time-domain verdict is the screen's"},
            ),
            "screen_ratio": (
                ("sea_state", "heading", "mode"),
                scr_ratio,
                {"units": "1", "long_name": "screened governing ratio, largest over seeds"},
            ),
        }
    cname = np.array(names)
    out = xr.Dataset(
        {
            "estimate": (
                ("criterion", "sea_state", "heading", "mode"),
                est[..., 0],
                {"long_name": "most probable reference-duration maximum (Gumbel over seeds)"},
            ),
            "estimate_lo": (("criterion", "sea_state", "heading", "mode"), est[..., 1]),
            "estimate_hi": (("criterion", "sea_state", "heading", "mode"), est[..., 2]),
            "limit": (("criterion",), limits),
            "ratio": (("criterion", "sea_state", "heading", "mode"), ratio),
            "governing_ratio": (("sea_state", "heading", "mode"), gov),
            "passed": (("sea_state", "heading", "mode"), passed),
            "judged": (
                ("sea_state", "heading", "mode"),
                judged,
                {"long_name": "cell run (time domain or screen); not run cells are not judged"},
            ),
            "screened": (
                ("sea_state", "heading", "mode"),
                screened,
                {"long_name": "judged by the frequency-domain screen, not time domain"},
            ),
            "hs_limit": (("heading", "mode"), lim, {"units": "m"}),
            "operability_heading": (("heading", "mode"), op_head, {"units": "1"}),
            "operability": (("mode",), op_mode, {"units": "1"}),
            "hours_per_year": (("mode",), op_mode * 8766.0, {"units": "h"}),
            "series_operability": (("mode",), ser_op, {"units": "1"}),
            "window_probability": (("mode", "window"), winp, {"units": "1"}),
            "fuel_tonnes_per_year": (("mode",), fuel_year, {"units": "t"}),
            **(
                {
                    "hotel_fuel_tonnes_per_year": (
                        ("mode",),
                        hotel_year,
                        {"units": "t", "long_name": "fuel a year of the hotel load alone"},
                    )
                }
                if hotel_rate is not None
                else {}
            ),
            **sup_vars,
        },
        coords={
            "criterion": cname,
            "sea_state": np.arange(ns),
            "hs": ("sea_state", hs, {"units": "m"}),
            "tp": ("sea_state", tp, {"units": "s"}),
            "heading": ("heading", heads, {"units": "deg", "long_name": "waves going to"}),
            "mode": modes,
            "window": ("window", np.asarray(cfg.windows_hours, float), {"units": "h"}),
            **(
                {"supervisor_mode": [str(x) for x in ds["supervisor_mode"].values]}
                if "supervisor_hours_per_year" in sup_vars
                else {}
            ),
        },
        attrs={
            "site": site.name,
            "site_reference": site.reference,
            "case_duration_s": float(case_duration),
            "reference_duration_s": float(cfg.reference_duration),
            "series_years": float(ser.years),
        },
    )
    return Operability(out, site, cfg, ser)


def plot(result: Operability, outdir: str | Path) -> list[Path]:
    """Operability polar per mode, scatter with pass/fail, limiting Hs per heading, fuel."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from posmoor.metocean import scatter_from_site

    outdir = Path(outdir)
    outdir.mkdir(parents=True, exist_ok=True)
    ds, site, cfg = result.dataset, result.site, result.config
    modes = [str(m) for m in ds["mode"].values]
    heads = ds["heading"].values
    files = []
    # polar: operability per wave direction (all 360 deg through the rig's symmetry)
    theta = np.arange(0.0, 361.0, 5.0)
    f_run = _fold(heads - cfg.rig_heading_deg, cfg.symmetry)
    near = np.argmin(np.abs(_fold(theta - cfg.rig_heading_deg, cfg.symmetry)[:, None] - f_run), 1)
    fig = plt.figure(figsize=(5.5, 5.5))
    axp = fig.add_subplot(projection="polar")
    axp.set_theta_zero_location("N")
    axp.set_theta_direction(-1)
    for m in modes:
        op = ds["operability_heading"].sel(mode=m).values[near]
        axp.plot(
            np.radians(theta),
            100 * op,
            label=f"{m}: {100 * float(ds.operability.sel(mode=m)):.2f} %",
        )
    lo = 100 * float(ds["operability_heading"].min())
    axp.set_rlim(max(0.0, np.floor(lo) - 1.0), 100.0)  # the differences sit near 100 %
    axp.set_title("Operability [%] by wave direction (going to, from North)", fontsize=9)
    axp.legend(loc="lower left", fontsize=8, bbox_to_anchor=(-0.1, -0.12))
    files.append(outdir / "operability_polar.png")
    fig.savefig(files[-1], dpi=110, bbox_inches="tight")
    plt.close(fig)
    # scatter diagram with the simulated states' pass/fail (worst heading) and Hs limits
    sc = scatter_from_site(site, 1.0, 1.0)
    fig, axs = plt.subplots(
        1, len(modes), figsize=(5 * len(modes), 4.5), sharey=True, squeeze=False
    )
    for a, m in zip(axs[0], modes, strict=True):
        pm = np.ma.masked_less(100 * sc.probability, 1e-4)
        im = a.pcolormesh(
            sc.tp_edges, sc.hs_edges, pm, cmap="Blues", norm=matplotlib.colors.LogNorm()
        )
        dm = ds.sel(mode=m)
        jd = dm["judged"] if "judged" in ds else xr.ones_like(dm["passed"])
        # pass: every heading run passes; states with no heading run are not drawn
        worst = (dm["passed"] | ~jd).all("heading").values
        run = jd.any("heading").values
        if "screened" in ds:  # judged by the frequency-domain screen at every heading
            scr = dm["screened"].all("heading").values
        else:
            scr = np.zeros_like(worst)
        part = "" if bool(jd.all()) else " run"
        for sel, mk, col, lab in (
            (run & worst & ~scr, "o", "tab:green", f"pass (all headings{part})"),
            (run & ~worst & ~scr, "x", "tab:red", "fail (a heading)"),
            (run & worst & scr, "s", "none", "pass, screened (FD)"),
            (run & ~worst & scr, "D", "none", "fail, screened (FD)"),
        ):
            if not sel.any():
                continue
            x, y = ds.tp.values[sel], ds.hs.values[sel]
            if col == "none":  # hollow: the screen's verdict
                edge = "tab:green" if lab.startswith("pass") else "tab:red"
                a.scatter(x, y, marker=mk, facecolors="none", edgecolors=edge, label=lab)
            else:
                a.scatter(x, y, marker=mk, c=col, label=lab)
        for h in heads:
            lim_h = float(ds.hs_limit.sel(mode=m, heading=h))
            if np.isfinite(lim_h):
                a.axhline(lim_h, lw=0.8, ls="--", color="k")
        a.set_title(f"{m}: limiting Hs per heading (dashed)", fontsize=9)
        a.set_xlabel("Tp [s]")
        a.set_xlim(2, 22)
        a.legend(fontsize=7, loc="upper left")
    axs[0][0].set_ylabel("Hs [m]")
    fig.colorbar(im, ax=axs[0].tolist(), label="probability [%]")
    files.append(outdir / "scatter_pass_fail.png")
    fig.savefig(files[-1], dpi=110, bbox_inches="tight")
    plt.close(fig)
    # limiting Hs per heading
    fig, a = plt.subplots(figsize=(5.5, 3.8))
    for m in modes:
        a.plot(heads, ds["hs_limit"].sel(mode=m).values, "o-", label=m)
    a.set_xlabel("wave direction, going to [deg]")
    a.set_ylabel("limiting Hs [m]")
    a.grid(alpha=0.3)
    a.legend()
    files.append(outdir / "limiting_hs.png")
    fig.savefig(files[-1], dpi=110, bbox_inches="tight")
    plt.close(fig)
    # annual fuel per mode, and the supervisor's by its modes
    summ = result.summary()
    files.append(plot_fuel(summ, outdir / "annual_fuel.png"))
    sup = [m for m, d in summ["modes"].items() if "supervisor_modes" in d]
    if len(sup) == 1:
        files.append(plot_supervisor_fuel(summ, outdir / "supervisor_fuel_by_mode.png"))
    return files


#: colour and hatch of the hotel load's part of a fuel bar
_HOTEL_STYLE = {"color": "0.85", "hatch": "//", "edgecolor": "0.45", "linewidth": 0.5}


def _fuel_parts(entry: dict) -> tuple[float, float | None]:
    """(fuel a year, its hotel load's part or None if not split) of a summary entry [t]."""
    total = float(entry["fuel_tonnes_per_year"])
    hotel = entry.get("hotel_fuel_tonnes_per_year")
    return total, None if hotel is None else float(hotel)


def plot_fuel(summary: dict, path: str | Path) -> Path:
    """Annual fuel per mode of :meth:`Operability.summary`, hotel load and thrusters apart.

    Each bar is the fuel a year [t] the mode's records count. With the hotel load's part in
    the summary (``evaluate(..., hotel_fuel_tonnes_per_day=...)``) the bar is split into the
    hotel load alone (hatched: what the generators burn with no thrust) and the thrusters'
    extra fuel above it, the supervisor's by the supervisor mode it was burnt in; a mode
    with no power plant in its loop (passive mooring) counts no fuel at all, and says so.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    path = Path(path)
    modes = list(summary["modes"])
    fig, a = plt.subplots(figsize=(6.0, 4.0))
    split = all("hotel_fuel_tonnes_per_year" in d for d in summary["modes"].values())
    sup_names: list[str] = []
    for d in summary["modes"].values():
        for q in d.get("supervisor_modes", {}):
            if q not in sup_names:
                sup_names.append(q)
    colours = dict(
        zip(
            sup_names, plt.get_cmap("viridis")(np.linspace(0.15, 0.85, len(sup_names))), strict=True
        )
    )
    top = 0.0
    for k, m in enumerate(modes):
        d = summary["modes"][m]
        total, hotel = _fuel_parts(d)
        top = max(top, total)
        bottom = 0.0
        if split and hotel is not None and hotel > 0.0:
            a.bar(k, hotel, width=0.6, label="hotel load alone (no thrust)", **_HOTEL_STYLE)
            bottom = hotel
        sm = d.get("supervisor_modes")
        if sm and split and all("hotel_fuel_tonnes_per_year" in v for v in sm.values()):
            for q, v in sm.items():  # the thrusters' extra fuel in each supervisor mode
                extra = float(v["fuel_tonnes_per_year"]) - float(v["hotel_fuel_tonnes_per_year"])
                if extra <= 1e-3 * total:  # none to see: no thrust in that mode (passive)
                    continue
                a.bar(
                    k, extra, bottom=bottom, width=0.6, color=colours[q], label=f"thrusters, in {q}"
                )
                bottom += extra
        elif sm and not split:
            for q, v in sm.items():
                f = float(v["fuel_tonnes_per_year"])
                if f <= 0.0:
                    continue
                a.bar(k, f, bottom=bottom, width=0.6, color=colours[q], label=f"in {q}")
                bottom += f
        elif total - bottom > 0.0:
            lab = "thrusters" if split else "fuel"
            a.bar(k, total - bottom, bottom=bottom, width=0.6, color="tab:orange", label=lab)
        note = f"{total:,.0f} t".replace(",", "\u2009")
        if total <= 0.0:
            note = "0 t: no power plant\nin the model (hotel\nload not counted)"
        a.annotate(note, (k, total), xytext=(0, 3), textcoords="offset points",
                   ha="center", va="bottom", fontsize=7)  # fmt: skip
    h, lab = a.get_legend_handles_labels()
    keep = dict(zip(lab, h, strict=True))  # one legend entry per label
    if keep:
        a.legend(keep.values(), keep.keys(), fontsize=7, loc="upper left")
    a.set_xticks(np.arange(len(modes)), modes)
    a.set_xlim(-0.75, len(modes) - 0.25)
    a.set_ylim(0.0, 1.3 * top if top > 0 else 1.0)
    a.set_ylabel("fuel burnt a year [t]")
    title = (
        "Annual fuel: hotel load (hatched) and the thrusters' extra"
        if split
        else ("Annual fuel of the records (thrusters and hotel load where a plant is modelled)")
    )
    a.set_title(title, fontsize=9)
    fig.savefig(path, dpi=110, bbox_inches="tight")
    plt.close(fig)
    return path


def plot_supervisor_fuel(summary: dict, path: str | Path) -> Path:
    """The supervisor's year by its modes: hours in each and the fuel burnt there [t].

    One bar per supervisor mode the year spends time in, split (when the summary has it)
    into the hotel load alone (hatched) and the thrusters' extra fuel; each labelled with
    its hours a year.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    path = Path(path)
    ((name, d),) = [(m, v) for m, v in summary["modes"].items() if "supervisor_modes" in v]
    sm = {q: v for q, v in d["supervisor_modes"].items() if v["hours_per_year"] > 0.5}
    fig, a = plt.subplots(figsize=(6.0, 4.0))
    x = np.arange(len(sm))
    split = all("hotel_fuel_tonnes_per_year" in v for v in sm.values())
    top = 0.0
    for k, v in enumerate(sm.values()):
        total = float(v["fuel_tonnes_per_year"])
        top = max(top, total)
        if split:
            hotel = float(v["hotel_fuel_tonnes_per_year"])
            a.bar(k, hotel, width=0.6, label="hotel load alone (no thrust)", **_HOTEL_STYLE)
            a.bar(k, total - hotel, bottom=hotel, width=0.6, color="tab:orange",
                  label="thrusters' extra fuel")  # fmt: skip
        else:
            a.bar(k, total, width=0.6, color="tab:orange", label="fuel")
        a.annotate(f"{total:,.0f} t\n{v['hours_per_year']:,.0f} h/year".replace(",", "\u2009"),
                   (k, total), xytext=(0, 3), textcoords="offset points", ha="center",
                   va="bottom", fontsize=7)  # fmt: skip
    h, lab = a.get_legend_handles_labels()
    keep = dict(zip(lab, h, strict=True))
    a.legend(keep.values(), keep.keys(), fontsize=7, loc="upper right")
    a.set_xticks(x, [f"in {q}" for q in sm])
    a.set_xlim(-0.75, len(sm) - 0.25)
    a.set_ylim(0.0, 1.3 * top if top > 0 else 1.0)
    a.set_ylabel("fuel burnt a year [t]")
    sw = d.get("supervisor_switches_per_hour")
    tail = f", {sw:.2f} switches/h" if sw is not None and np.isfinite(sw) else ""
    fuel = f"{float(d['fuel_tonnes_per_year']):,.0f}".replace(",", "\u2009")
    a.set_title(f"{name}: {fuel} t a year by its mode{tail}", fontsize=9)
    fig.savefig(path, dpi=110, bbox_inches="tight")
    plt.close(fig)
    return path


def site_plan(
    site,
    hs_values: list[float],
    headings_deg: list[float],
    seeds: list[int],
    modes: dict[str, dict],
    base: str,
    duration: float,
    name: str = "operability",
) -> dict:
    """A plan over a site's sea states: Tp the median given Hs, wind and current from the site.

    Wind and current go with the waves (collinear, the worst case for a spread mooring).
    """
    if getattr(site, "period", "tp") != "tp":
        raise ValueError(
            f"site '{site.name}': its period law is of {site.period}, a sea state's spectrum "
            "needs Tp; give a Hs-Tp model for a plan"
        )
    states = []
    for h in hs_values:
        tp = float(site.tp.median(h))
        states.append(
            {
                "waves.hs": float(h),
                "waves.tp": round(tp, 2),
                "waves.gamma": None,
                "wind.speed": round(float(site.wind_current.wind_speed(h)), 2),
                "current.speed": round(float(site.wind_current.current_speed(h)), 3),
            }
        )
    heads = [
        {"waves.direction_deg": d, "wind.direction_deg": d, "current.direction_deg": d}
        for d in headings_deg
    ]
    return {
        "name": name,
        "version": 1,
        "base": base,
        "set": [f"duration={duration}"],
        "product": {
            "sea_state": states,
            "heading": heads,
            "mode": [modes[m] for m in modes],
            "seed": list(seeds),
        },
        "operability": {"site": site.name},
    }
