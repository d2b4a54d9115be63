"""Synthetic results files (the variables ``posmoor check`` reads) for fast design tests."""

from __future__ import annotations

import warnings

import numpy as np
import pytest
import xarray as xr


def write_results(path, seed, duration=3 * 3600.0, dt=2.0, scenario="default"):
    """A results.nc with tensions from the north-sea spread at a slowly drifting rig position
    (the line tensions are the layout's quasi-static ones, so the data are consistent)."""
    from posmoor.mooring.layouts import load_layout
    from posmoor.scenario.loader import builtin_text

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        system = load_layout("north-sea")
    rng = np.random.default_rng(seed)
    t = np.arange(0.0, duration + dt, dt)
    x = (
        8.0
        + 3.0 * np.sin(2 * np.pi * t / 150.0 + rng.uniform(0, 6))
        + 0.5 * rng.normal(size=t.size)
    )
    eta = np.zeros((t.size, 6))
    eta[:, 0] = -x  # drifting south (load going to 180 deg)
    # Tensions on a coarse grid of offsets, interpolated (the exact catenary at every sample
    # would make the fixture slow).
    grid = np.linspace(x.min() - 1, x.max() + 1, 25)
    tf = np.array([[s.t_fair for s in system.line_states([-g, 0, 0, 0, 0, 0])] for g in grid])
    ta = np.array([[s.t_anchor for s in system.line_states([-g, 0, 0, 0, 0, 0])] for g in grid])
    tau = np.array([system.force([-g, 0, 0, 0, 0, 0]) for g in grid])
    f = lambda tab: np.stack([np.interp(x, grid, tab[:, j]) for j in range(tab.shape[1])], 1)  # noqa: E731
    ds = xr.Dataset(
        {
            "eta": (("time", "dof"), eta),
            "tau_mooring": (("time", "dof"), f(tau)),
            "line_tension_fairlead": (("time", "line"), f(tf)),
            "line_tension_anchor": (("time", "line"), f(ta)),
        },
        coords={"time": t, "line": np.arange(1, system.n_lines + 1)},
        attrs={"scenario": builtin_text(scenario), "seed": seed},
    )
    path.mkdir(parents=True, exist_ok=True)
    ds.to_netcdf(path / "results.nc", engine="h5netcdf")
    return path


@pytest.fixture(scope="session")
def synthetic_results(tmp_path_factory):
    base = tmp_path_factory.mktemp("results")
    return [write_results(base / f"s{k}", k) for k in (1, 2, 3)]
