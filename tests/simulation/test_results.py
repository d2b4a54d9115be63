"""results.nc follows CF-1.10, is self-contained, and reads back (issue 11 item 4)."""

from __future__ import annotations

import datetime as dt
import json
from pathlib import Path

import cf_xarray  # noqa: F401  (registers the .cf accessor)
import numpy as np
import pytest
import xarray as xr
from cf_xarray.units import units as ureg

import posmoor
from posmoor.simulation.results import STANDARD_NAMES, from_cf, open_results, to_cf


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    sc = posmoor.load_scenario(
        "line-break",
        ["duration=120", "output.interval=1.0", "mooring.failures=[{line: 1, time: 60.0}]"],
    )
    res = posmoor.simulate(sc)
    out = tmp_path_factory.mktemp("run")
    res.save(out, plots=False)
    return res, out


def test_results_file_is_cf_1_10(run):
    res, out = run
    with xr.open_dataset(out / "results.nc", engine="h5netcdf") as f:
        ds = f.load()
    assert ds.attrs["Conventions"] == "CF-1.10"
    for key in ("history", "source", "posmoor_version", "git_revision", "scenario"):
        assert key in ds.attrs
    dt.datetime.fromisoformat(ds.attrs["created"])
    # One unit per variable, and udunits/pint can parse it (cf-xarray's unit registry).
    for name, da in {**ds.data_vars, **ds.coords}.items():
        if da.dtype.kind not in "fiu" or "flag_values" in da.attrs:  # flags carry no unit
            continue
        assert "units" in da.attrs, name
        ureg.Unit(da.attrs["units"])  # raises on a composite or unknown unit
        assert "," not in da.attrs["units"], name
        assert da.attrs.get("long_name"), name
    # 6-DOF vectors are split: translations and rotations in their own units.
    assert ds["eta_surge"].attrs["units"] == "m"
    assert ds["eta_roll"].attrs["units"] == "rad"
    assert ureg.Unit(ds["tau_wind_yaw"].attrs["units"]) == ureg.Unit("N m")
    assert ureg.Quantity(1.0, ds["eta_pitch"].attrs["units"]).to(
        "degree"
    ).magnitude == pytest.approx(180.0 / np.pi)
    # Standard names where CF has one; cf-xarray finds them. The simulated time has no
    # calendar date, so it is a plain coordinate in seconds (not a CF time axis).
    assert ds.cf.standard_names["platform_roll"] == ["eta_roll"]
    assert set(STANDARD_NAMES.values()) <= set(ds.cf.standard_names)
    assert ds["time"].attrs["units"] == "s" and "standard_name" not in ds["time"].attrs
    # Booleans and events are data.
    assert int(ds["run_completed"]) == 1
    assert list(ds["run_completed"].attrs["flag_meanings"].split()) == ["interrupted", "completed"]
    assert ds["event_time"].values.tolist() == [60.0]
    assert "line 1 broke" in str(ds["event_description"].values[0])
    assert "events" not in ds.attrs and "completed" not in ds.attrs
    k = ds["in_startup"].values
    assert k.dtype == np.int8 and k[0] == 1 and k[-1] == 0
    assert float(ds.attrs["startup_s"]) == pytest.approx(res.startup)
    # Self-contained: the vessel and layout files are embedded.
    from importlib import resources

    layout = (resources.files("posmoor.mooring") / "data" / "north-sea.yaml").read_text()
    vessel = (resources.files("posmoor.scenario") / "vessels" / "cyberrig1.yaml").read_text()
    assert ds.attrs["layout_file"] == layout
    assert ds.attrs["vessel_file"] == vessel


def test_results_file_reads_back_with_eta_and_nu(run, tmp_path):
    res, out = run
    back = open_results(out / "results.nc")
    assert back.completed
    for name, da in res.dataset.data_vars.items():
        assert back.dataset[name].dims == da.dims, name
        np.testing.assert_array_equal(back.dataset[name].values, da.values, err_msg=name)
    assert list(back.eta.dof.values) == list(res.eta.dof.values)
    np.testing.assert_array_equal(back.nu.values, res.nu.values)
    assert json.loads(back.dataset.attrs["events"]) == json.loads(res.dataset.attrs["events"])
    assert back.startup == res.startup
    # A file of the earlier layout ((time, dof) variables, JSON events) still opens.
    old = res.dataset.copy()
    old.attrs = {k: v for k, v in old.attrs.items() if isinstance(v, str | int | float)}
    old.to_netcdf(tmp_path / "old.nc", engine="h5netcdf")
    legacy = open_results(tmp_path / "old.nc")
    np.testing.assert_array_equal(legacy.eta.values, res.eta.values)
    assert from_cf(to_cf(res.dataset))["eta"].attrs["units"].startswith("m (surge")


def test_results_file_passes_the_cf_checker(run, tmp_path):
    # The CF checker (cfchecker 4.1, udunits2) on the file posmoor run writes. It knows CF up
    # to 1.8: a copy says CF-1.8 (the file uses nothing of 1.9-1.10) and is checked against
    # those rules; the CF tables are local subsets, as the test runs offline (data/cf-tables.md).
    from cfchecker import cfchecks  # the test extra; needs libudunits2 (.ci/run installs it)

    _, out = run
    with xr.open_dataset(out / "results.nc", engine="h5netcdf", decode_times=False) as f:
        ds = f.load()
    assert ds.attrs["Conventions"] == "CF-1.10"
    ds.attrs["Conventions"] = "CF-1.8"
    path = tmp_path / "results-cf18.nc"
    ds.to_netcdf(path, engine="h5netcdf")
    data = Path(__file__).parent / "data"
    checker = cfchecks.CFChecker(
        cfStandardNamesXML=str(data / "cf-standard-names.xml"),
        cfAreaTypesXML=str(data / "cf-area-types.xml"),
        cfRegionNamesXML=str(data / "cf-regions.xml"),
        version=cfchecks.CFVersion((1, 8)),
        silent=True,
    )
    checker.checker(str(path))
    counts = checker.get_total_counts()
    messages = {
        name: {k: v for k, v in r.items() if v and k in ("FATAL", "ERROR", "WARN")}
        for name, r in checker.results["variables"].items()
    }
    messages["global"] = {
        k: v for k, v in checker.results["global"].items() if v and k in ("FATAL", "ERROR", "WARN")
    }
    assert counts["FATAL"] + counts["ERROR"] + counts["WARN"] == 0, {
        k: v for k, v in messages.items() if v
    }
    # it did check the variables (units through udunits2, standard names against the table)
    assert "eta_roll" in checker.results["variables"]


def test_offset_at_mbl_cached_per_layout_content():
    """The offset at MBL of the results' attributes is computed once per layout content: the
    cached value is the layout's own (eight directions, MooringSystem.offset_at_mbl), and a
    layout that differs (fairleads 5 m deeper) gets its own."""
    from posmoor.mooring.layouts import load_layout
    from posmoor.simulation.results import MBL_DIRECTIONS_DEG, offset_at_mbl_cached

    s = load_layout("north-sea")
    direct = min(s.offset_at_mbl(d)[0] for d in MBL_DIRECTIONS_DEG)
    assert offset_at_mbl_cached(s) == direct
    assert offset_at_mbl_cached(load_layout("north-sea")) == direct  # from the cache
    deeper = load_layout("north-sea", fairlead_z=20.0)
    assert offset_at_mbl_cached(deeper) == min(
        deeper.offset_at_mbl(d)[0] for d in MBL_DIRECTIONS_DEG
    )
    assert offset_at_mbl_cached(deeper) != direct
