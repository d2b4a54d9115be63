"""The record a batch keeps of each case: the maxima and statistics operability needs.

A 3-hour case's time series is ~10 MB; a 1 000-case batch keeps instead a few hundred numbers
per case (the full series only when the plan asks, ``store_timeseries: true``).
"""

from __future__ import annotations

import numpy as np
import xarray as xr

from posmoor.constants import DOF_NAMES


def _thruster_capacity(scenario, plant) -> np.ndarray | None:
    th = getattr(scenario, "thrusters", None)
    if th is None or plant is None or not getattr(th, "enabled", True):
        return None
    from posmoor.thrusters.config import resolve_thrusters

    try:
        return np.array([t.thrust_capacity for t in resolve_thrusters(th, plant.vessel)])
    except Exception:  # noqa: BLE001 - a vessel without azimuth data: no utilisation
        return None


#: Averaging window of the thruster utilisation [s]: the allocator may drive one azimuth
#: near its capacity for a few seconds while it turns (seen at Hs 2 m); what limits position
#: keeping is thrust held for longer, so the utilisation is that of the 1-minute mean thrust.
THRUST_WINDOW = 60.0


def _moving_mean(x: np.ndarray, t: np.ndarray, window: float) -> np.ndarray:
    """Trailing moving mean over ``window`` seconds along axis 0 (uniform sampling)."""
    if t.size < 2:
        return x
    n = max(1, int(round(window / float(t[1] - t[0]))))
    if n >= x.shape[0]:
        return x.mean(axis=0, keepdims=True)
    c = np.cumsum(np.vstack([np.zeros((1,) + x.shape[1:]), x]), axis=0)
    return (c[n:] - c[:-n]) / n


def case_record(results, transient: float = 0.0) -> xr.Dataset:
    """Reduce one run to its batch record (no time dimension).

    Parameters
    ----------
    results : posmoor.simulation.results.Results
    transient : float
        Start of the record [s]: the first seconds, while the rig settles from its initial
        state onto its mean offset (and the controller's integrators fill), are left out.
        The run's own start-up (``startup_s``, the scenario's ``startup`` rule) is always
        left out: the record starts at the later of the two.

    Returns
    -------
    xarray.Dataset
        ``offset_max`` [m] (largest horizontal distance of CO from the mooring centre),
        ``offset_mean`` [m]; ``eta_mean``, ``eta_std``, ``eta_min``, ``eta_max`` per DOF [m,
        rad]; ``roll_pitch_max`` [rad] (largest |roll| or |pitch|); ``tension_max`` per line
        [N] and ``line_utilisation_max`` [-] (max fairlead tension / MBL over the lines);
        ``thruster_utilisation_max`` [-] (max of the 1-minute mean |thrust| / capacity,
        :data:`THRUST_WINDOW`), ``power_mean`` [W] and
        ``fuel_tonnes_per_day`` [t/day] when the run has thrusters (NaN otherwise);
        ``completed`` (1 when the run reached its duration).
    """
    from posmoor.analysis.summary import startup_mask

    ds = results.dataset
    keep = ~startup_mask(ds)
    if transient > 0.0:
        keep &= np.asarray(ds["time"].values) >= transient
    if not keep.all():
        ds = ds.isel(time=np.flatnonzero(keep))
        if ds.sizes["time"] < 2:
            raise ValueError(
                f"transient = {transient} s with the run's start-up "
                f"{float(results.dataset.attrs.get('startup_s', 0.0))} s leaves no record"
            )
    sc = results.scenario
    plant = results.plant
    eta = np.asarray(ds["eta"].values)
    r = np.hypot(eta[:, 0], eta[:, 1])
    data: dict = {
        "offset_max": ((), float(r.max()), {"units": "m", "long_name": "largest offset"}),
        "offset_mean": ((), float(r.mean()), {"units": "m", "long_name": "mean offset"}),
        "roll_pitch_max": (
            (),
            float(np.abs(eta[:, 3:5]).max()),
            {"units": "rad", "long_name": "largest |roll| or |pitch|"},
        ),
        "completed": ((), int(results.completed), {"long_name": "run reached its duration"}),
    }
    for stat, fn in (("mean", np.mean), ("std", np.std), ("min", np.min), ("max", np.max)):
        data[f"eta_{stat}"] = (
            ("dof",),
            fn(eta, axis=0),
            {"units": "m (surge, sway, heave), rad (roll, pitch, yaw)", "long_name": f"{stat}"},
        )
    nan = float("nan")
    util = nan
    if "line_tension_fairlead" in ds:
        t = np.asarray(ds["line_tension_fairlead"].values)
        tmax = np.nanmax(t, axis=0)
        data["tension_max"] = (
            ("line",),
            tmax,
            {"units": "N", "long_name": "largest fairlead tension per line"},
        )
        ms = getattr(plant, "mooring_system", None)
        if ms is not None:
            util = float(np.nanmax(tmax / np.asarray(ms.mbl, dtype=float)))
    data["line_utilisation_max"] = (
        (),
        util,
        {"units": "1", "long_name": "largest fairlead tension / MBL over the lines"},
    )
    tu, pm, fuel = nan, nan, nan
    cap = _thruster_capacity(sc, plant)
    if "thrust" in ds and cap is not None and cap.size == ds.sizes.get("thruster", -1):
        th = np.abs(np.asarray(ds["thrust"].values))
        tm = _moving_mean(th, np.asarray(ds["time"].values), THRUST_WINDOW)
        tu = float(np.nanmax(tm / cap))
    if "power" in ds:
        summ = results.summary().get("fuel", {})
        pm = float(summ.get("mean_power_full_scale_W", nan))
        fuel = float(summ.get("fuel_tonnes_per_day", nan))
    elif sc is not None and getattr(sc, "thrusters", None) is None:
        pm, fuel = 0.0, 0.0  # no thrusters in the loop: no propulsion power or fuel
    data["thruster_utilisation_max"] = (
        (),
        tu,
        {"units": "1", "long_name": "largest 1-minute mean |thrust| / thrust capacity"},
    )
    data["power_mean"] = ((), pm, {"units": "W", "long_name": "mean thruster power, full scale"})
    data["fuel_tonnes_per_day"] = (
        (),
        fuel,
        {"units": "t/day", "long_name": "mean fuel rate of the thrusters and hotel load"},
    )
    coords = {"dof": ("dof", list(DOF_NAMES))}
    if "line" in ds.coords:
        coords["line"] = ("line", np.asarray(ds["line"].values))
    if "mode" in ds and getattr(sc, "supervisor", None) is not None:
        data.update(_mode_record(ds, sc))
        from posmoor.supervision.config import MODES

        coords["supervisor_mode"] = ("supervisor_mode", list(MODES))
    return xr.Dataset(data, coords=coords)


def _mode_record(ds: xr.Dataset, scenario) -> dict:
    """Time in each supervisor mode, switches and fuel by mode over the record (issue 14).

    ``mode_time_fraction`` (supervisor_mode,) [-] and ``mode_time`` [s] (the run's time) of
    the recorded samples in each mode of :data:`posmoor.supervision.config.MODES`;
    ``mode_switches`` [-], changes of mode between consecutive samples of the record (a
    switch and back within one output interval is not seen); ``fuel_tonnes_per_day_by_mode``
    [t/day], each mode's share of the record's mean fuel rate: its time fraction times the
    mean rate while in it (:func:`posmoor.thrusters.blocks.fuel_summary` on the mode's
    samples), so the shares add up to the record's mean rate (the start-up and the plan's
    transient left out, where ``fuel_tonnes_per_day`` is over the run after its start-up).
    """
    from posmoor.supervision.config import MODES

    m = np.asarray(ds["mode"].values).astype(int)  # -1: no mode yet (NaN flag)
    t = np.asarray(ds["time"].values, dtype=float)
    dt = float(t[1] - t[0]) if t.size > 1 else 0.0
    frac = np.array([np.mean(m == i) if m.size else np.nan for i in range(len(MODES))])
    valid = m[m >= 0]
    switches = int(np.count_nonzero(np.diff(valid) != 0)) if valid.size > 1 else 0
    fuel = np.full(len(MODES), np.nan)
    th = getattr(scenario, "thrusters", None)
    if "power" in ds and th is not None:
        from posmoor.thrusters.blocks import fuel_summary

        for i in range(len(MODES)):
            sel = np.flatnonzero(m == i)
            if sel.size == 0:
                fuel[i] = 0.0
                continue
            rate = float(fuel_summary(ds.isel(time=sel), th).get("fuel_tonnes_per_day", np.nan))
            fuel[i] = frac[i] * rate
    dim = ("supervisor_mode",)
    return {
        "mode_time_fraction": (
            dim,
            frac,
            {"units": "1", "long_name": "fraction of the record in each supervisor mode"},
        ),
        "mode_time": (
            dim,
            frac * m.size * dt,
            {"units": "s", "long_name": "time of the record in each supervisor mode"},
        ),
        "mode_switches": (
            (),
            switches,
            {"units": "1", "long_name": "supervisor mode changes in the record"},
        ),
        "fuel_tonnes_per_day_by_mode": (
            dim,
            fuel,
            {
                "units": "t/day",
                "long_name": "each supervisor mode's share of the record's mean fuel rate",
            },
        ),
    }
