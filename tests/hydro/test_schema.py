"""Hydro files that are not databases, and databases of another hull, are refused (issue 11)."""

import numpy as np
import pytest
import xarray as xr
import yaml

from posmoor.errors import HydroFileError, ScenarioError
from posmoor.hydro import load_database
from posmoor.hydro.database import save, to_dataset
from posmoor.scenario.loader import load_scenario
from posmoor.scenario.validate import prepare


@pytest.fixture(scope="module")
def db():
    return load_database("cyberrig1")


def _write(ds, path):
    ds.to_netcdf(path, engine="h5netcdf")
    return str(path)


def test_text_file_named_nc(tmp_path):
    f = tmp_path / "x.nc"
    f.write_text("not netcdf")
    with pytest.raises(HydroFileError, match="not a NetCDF-4 file"):
        load_database(f)


def test_netcdf_that_is_not_a_database(tmp_path):
    f = _write(xr.Dataset({"eta_x": ("time", np.zeros(4))}), tmp_path / "results.nc")
    with pytest.raises(HydroFileError, match="not a posmoor hydrodynamic database.*added_mass"):
        load_database(f)


def test_wrong_dims(tmp_path, db):
    ds = to_dataset(db)
    ds["restoring"] = (("omega", "dof_j"), np.zeros((ds.sizes["omega"], 6)))
    with pytest.raises(HydroFileError, match="'restoring' has dims"):
        load_database(_write(ds, tmp_path / "d.nc"))


def test_decreasing_frequencies(tmp_path, db):
    ds = to_dataset(db).assign_coords(omega=to_dataset(db).omega.values[::-1])
    with pytest.raises(HydroFileError, match="omega: allowed: strictly increasing"):
        load_database(_write(ds, tmp_path / "d.nc"))


def test_non_finite_values(tmp_path, db):
    ds = to_dataset(db)
    a = ds["added_mass"].values.copy()
    a[0, 0, 0] = np.nan
    ds["added_mass"] = (ds["added_mass"].dims, a)
    with pytest.raises(HydroFileError, match="'added_mass' holds non-finite"):
        load_database(_write(ds, tmp_path / "d.nc"))


def _scenario(tmp_path, hydro):
    f = tmp_path / "s.yaml"
    f.write_text(
        yaml.safe_dump(
            {
                "hydro": hydro,
                "duration": 100.0,
                "output": {"checkpoint_interval": 100.0},
                "waves": {"n_components": 16},
            }
        )
    )
    return load_scenario(str(f))


def test_scenario_naming_a_non_database_names_the_field(tmp_path):
    _write(xr.Dataset({"a": ("t", np.zeros(2))}), tmp_path / "other.nc")
    with pytest.raises(ScenarioError, match="hydro = .*other.nc.*not a posmoor hydrodynamic"):
        prepare(_scenario(tmp_path, "other.nc"))  # relative to the scenario file


def _other_hull(tmp_path, db, factor):
    other = load_database("cyberrig1")
    other.restoring = db.restoring * factor
    other.displaced_volume = db.displaced_volume * factor
    save(other, tmp_path / "other-hull.nc")


def test_database_of_another_hull_refused_with_both_numbers(tmp_path, db):
    _other_hull(tmp_path, db, 1.3)
    with pytest.raises(ScenarioError) as info:
        prepare(_scenario(tmp_path, "other-hull.nc"))
    msg = str(info.value)
    rho_v = 1.3 * db.rho * db.displaced_volume
    assert f"{rho_v:.5g} kg" in msg and "7.4928e+07 kg" in msg  # database and vessel
    assert "waterplane area" in msg and "hydro_consistency: warn" in msg


def test_consistency_warn_accepts_with_a_warning(tmp_path, db):
    _other_hull(tmp_path, db, 1.3)
    prep = prepare(_scenario(tmp_path, {"database": "other-hull.nc", "consistency": "warn"}))
    assert any("displacement" in w for w in prep.warnings)


def test_the_shipped_database_agrees_with_the_vessel(db):
    # displacement 0.08 %, heave restoring 0.01 % (what the 2 % tolerance is set against)
    sc = load_scenario("default", ["duration=100", "output.checkpoint_interval=100"])
    assert prepare(sc).warnings == []
