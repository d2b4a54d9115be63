"""Simulation results as an ``xarray.Dataset`` (conventions.md "Results"), summary and plots."""

from __future__ import annotations

import json
import os
from pathlib import Path

import numpy as np
import xarray as xr

from posmoor.constants import CONVENTIONS_HELP, DOF_NAMES

_UNITS6 = ["m", "m", "m", "rad", "rad", "rad"]
_VUNITS6 = ["m/s", "m/s", "m/s", "rad/s", "rad/s", "rad/s"]
_LOADS = [
    ("tau_wave1", "first-order wave load on the rig, body axes about CO"),
    ("tau_wave2", "slow-drift (second-order, Newman) wave load, body axes about CO"),
    ("tau_wind", "wind load, body axes about CO"),
    ("tau_current", "load added by the current to the still-water hydrodynamic load"),
    ("tau_mooring", "mooring load, body axes about CO"),
]


def make_dataset(
    scenario,
    t,
    x,
    loads,
    zeta,
    completed: bool = True,
    version: str = "",
    extra: dict | None = None,
    events: list | None = None,
) -> xr.Dataset:
    """Pack the engine's arrays into the results dataset.

    Parameters
    ----------
    scenario : Scenario
    t : (n,) array
        Time. [s]
    x : (n, 12) array
        [eta, nu] per row.
    loads : (n, 6, 6) array
        Load records in the order of :data:`posmoor.simulation.kernel` ``L_*``.
    zeta : (n,) array
        Wave elevation at the rig (positive up). [m]
    extra : dict, optional
        More variables, ``name -> (dims, data, attrs)`` (recorded block signals); dimensions
        ``thruster`` and ``line`` get coordinates 1..N (conventions.md: users count from 1).
    events : list of (t, text), optional
        Discrete events (line breaks, faults), stored as the ``events`` attribute (JSON).
    """
    import yaml

    dof = list(DOF_NAMES)
    data = {
        "eta": (
            ("time", "dof"),
            x[:, :6],
            {
                "units": "m (surge, sway, heave), rad (roll, pitch, yaw)",
                "long_name": "NED position and zyx Euler angles of the rig (eta)",
            },
        ),
        "nu": (
            ("time", "dof"),
            x[:, 6:],
            {
                "units": "m/s (u, v, w), rad/s (p, q, r)",
                "long_name": "body-frame velocities (nu)",
            },
        ),
        "wave_elevation": (
            ("time",),
            zeta,
            {
                "units": "m",
                "long_name": "wave elevation at the rig's position, positive up",
            },
        ),
    }
    # (loads applied by blocks, such as tau_thrusters, are recorded by the blocks themselves)
    for i, (name, long) in enumerate(_LOADS):
        data[name] = (
            ("time", "dof"),
            loads[:, i, :],
            {
                "units": "N (surge, sway, heave), N m (roll, pitch, yaw)",
                "long_name": long,
            },
        )
    coords = {
        "time": ("time", t, {"units": "s", "long_name": "simulated time"}),
        "dof": ("dof", dof, {"long_name": "degree of freedom"}),
    }
    for name, (dims, arr, attrs) in (extra or {}).items():
        data[name] = (dims, arr, attrs)
        for d, size in zip(dims, np.shape(arr), strict=True):
            if d in ("thruster", "line") and d not in coords:
                coords[d] = (d, np.arange(1, size + 1), {"long_name": f"{d} number"})
    ds = xr.Dataset(
        data,
        coords=coords,
        attrs={
            "title": f"posmoor simulation of scenario '{scenario.name}'",
            "scenario": yaml.safe_dump(scenario.model_dump(mode="json"), sort_keys=False),
            "seed": int(scenario.seed),
            "posmoor_version": version,
            "completed": "true" if completed else "false",
            "events": json.dumps([[float(te), str(txt)] for te, txt in (events or [])]),
            "conventions": CONVENTIONS_HELP,
        },
    )
    return ds


class Results:
    """Results of one run.

    Attributes
    ----------
    dataset : xarray.Dataset
        Time series per conventions.md.
    scenario : Scenario
    plant : Plant or None
        The resolved plant (vessel, database, mooring, wave realisation), when available.
    """

    def __init__(self, dataset: xr.Dataset, scenario=None, plant=None):
        self.dataset = dataset
        self.scenario = scenario
        self.plant = plant

    @property
    def completed(self) -> bool:
        return bool(self.dataset.attrs.get("completed", "true") == "true")

    def summary(self) -> dict:
        """Statistics per variable and DOF (mean, std, min, max; MPM where it applies)."""
        from posmoor.analysis.statistics import summary_statistics

        out = summary_statistics(self.dataset)
        out["_run"] = {
            "scenario": self.scenario.name if self.scenario is not None else "",
            "seed": int(self.dataset.attrs.get("seed", -1)),
            "duration_s": float(self.dataset.time.values[-1]) if self.dataset.time.size else 0.0,
            "completed": self.completed,
            "real_time_factor": float(self.dataset.attrs.get("real_time_factor", np.nan)),
            "posmoor_version": self.dataset.attrs.get("posmoor_version", ""),
        }
        if self.plant is not None:
            out["_run"]["natural_periods_s"] = self.plant.natural_periods
        th = getattr(self.scenario, "thrusters", None)
        if th is not None and "power" in self.dataset:
            from posmoor.thrusters.blocks import fuel_summary

            out["fuel"] = fuel_summary(self.dataset, th)
        return out

    def to_netcdf(self, path: str | os.PathLike) -> Path:
        """Write NetCDF4 (h5netcdf) atomically: a partial file never replaces a good one."""
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_name(path.name + ".part")
        # Lossless compression: a 3-hour run is ~4x smaller, at ~0.5 s of write time.
        enc = {v: {"zlib": True, "complevel": 4} for v in self.dataset.data_vars}
        self.dataset.to_netcdf(tmp, engine="h5netcdf", encoding=enc)
        os.replace(tmp, path)
        return path

    def write_summary(self, path: str | os.PathLike) -> Path:
        path = Path(path)
        tmp = path.with_name(path.name + ".part")
        tmp.write_text(json.dumps(self.summary(), indent=2, default=float))
        os.replace(tmp, path)
        return path

    def plot(self, outdir: str | os.PathLike) -> list[Path]:
        """Write the standard PNG plots (time series, footprint, response spectra)."""
        from posmoor.analysis.plots import plot_all

        ws = self.plant.wave_spectrum if self.plant is not None else None
        return plot_all(
            self.dataset,
            Path(outdir),
            wave_omega=None if ws is None else ws[0],
            wave_S=None if ws is None else ws[1],
        )

    def save(self, outdir: str | os.PathLike, plots: bool = True) -> dict:
        """Write ``results.nc``, ``summary.json`` and the plots into ``outdir``."""
        outdir = Path(outdir)
        outdir.mkdir(parents=True, exist_ok=True)
        files: dict[str, Path | list[Path]] = {
            "results": self.to_netcdf(outdir / "results.nc"),
            "summary": self.write_summary(outdir / "summary.json"),
        }
        if plots:
            files["plots"] = self.plot(outdir)
        return files


def open_results(path: str | os.PathLike) -> Results:
    """Open a ``results.nc`` written by posmoor."""
    with xr.open_dataset(path, engine="h5netcdf") as ds:
        return Results(ds.load())
