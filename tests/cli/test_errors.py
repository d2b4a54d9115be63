"""Malformed command-line arguments: a posmoor error naming the option, never a traceback."""

import os
from pathlib import Path

import numpy as np
import pytest
import xarray as xr
from typer.testing import CliRunner

from posmoor.cli import app
from posmoor.scenario.loader import load_scenario
from posmoor.scenario.validate import default_output_dir, safe_name
from posmoor.simulation.engine import Simulation

runner = CliRunner()
FAST = ["--set", "duration=100", "--set", "output.checkpoint_interval=100"]


class _Integrated(Exception):
    pass


@pytest.fixture
def no_run(monkeypatch):
    """Stop a run at the start of the time loop (the corpus validates, never integrates)."""

    def boom(self, *a, **k):
        raise _Integrated("BOOM: integration started")

    monkeypatch.setattr(Simulation, "run", boom)


def _files(tmp_path):
    (tmp_path / "a-file").write_text("x")
    (tmp_path / "done").mkdir()
    (tmp_path / "done" / "results.nc").write_text("x")
    xr.Dataset({"a": ("t", np.zeros(2))}).to_netcdf(tmp_path / "other.nc", engine="h5netcdf")
    (tmp_path / "scn").mkdir()


# (id, arguments with {tmp} for the test folder, text the error must hold)
CASES = [
    ("run-output-is-file", ["run", "default", "-o", "{tmp}/a-file"], "is a file"),
    ("run-output-under-file", ["run", "default", "-o", "{tmp}/a-file/out"], "is a file"),
    ("run-output-holds-results", ["run", "default", "-o", "{tmp}/done"], "--overwrite"),
    ("run-output-too-long", ["run", "default", "-o", "{tmp}/" + "x" * 300], "too long"),
    ("run-unknown-scenario", ["run", "defualt"], "did you mean 'default'"),
    ("run-folder-as-scenario", ["run", "{tmp}/scn"], "is a folder"),
    ("run-bad-set", ["run", "default", "--set", "waves.hs"], "--set"),
    ("run-too-many-steps", ["run", "default", "--set", "dt=1e-5"], "--allow-long"),
    ("check-folder", ["scenario", "check", "{tmp}/scn"], "is a folder"),
    ("check-output-is-file", ["scenario", "check", "default", "-o", "{tmp}/a-file"], "is a file"),
    ("check-too-many-steps", ["scenario", "check", "default", "--set", "dt=1e-5"], "--allow-long"),
    ("show-unknown", ["scenario", "show", "nope"], "not built in"),
    ("plot-text-file", ["plot", "{tmp}/a-file"], "not a NetCDF file"),
    ("plot-folder", ["plot", "{tmp}/scn"], "is a folder"),
    ("plot-missing", ["plot", "{tmp}/none.nc"], "not found"),
    ("plot-not-results", ["plot", "{tmp}/other.nc"], "not a posmoor results file"),
    ("mooring-load-huge", ["mooring", "--load", "1e12,0,0"], "MBL"),
    ("mooring-load-text", ["mooring", "--load", "abc"], "--load"),
    ("mooring-load-two", ["mooring", "--load", "1,2"], "has 2 numbers"),
    ("mooring-load-nan", ["mooring", "--load", "nan,0,0"], "finite"),
    ("mooring-layout-unknown", ["mooring", "baltic"], "not a built-in layout"),
    ("mooring-dofs", ["mooring", "--dofs", "4"], "--dofs"),
    ("compare-variant-no-name", ["compare", "default", "--variant", "a control.mode=pid"], "name:"),
    ("compare-variant-empty-name", ["compare", "default", "--variant", ":x=1"], "name:"),
    ("stability-bad-scenario", ["stability", "nope"], "neither a file"),
    ("hydro-build-hint", ["hydro", "build", "-o", "{tmp}/h.nc"], "posmoor[hydro]"),
    ("units-survive", ["scenario", "check", "default", "--set", "waves.hs=-1"], "Hs [m]"),
]


@pytest.mark.parametrize("case", CASES, ids=lambda c: c[0])
def test_bad_arguments_give_one_clear_error(tmp_path, no_run, case):
    ident, args, needle = case
    if ident == "hydro-build-hint":
        pytest.importorskip("posmoor")  # capytaine absent is the case under test
        try:
            import capytaine  # noqa: F401

            pytest.skip("capytaine is installed")
        except ImportError:
            pass
    _files(tmp_path)
    r = runner.invoke(app, [a.replace("{tmp}", str(tmp_path)) for a in args])
    assert r.exit_code == 2, r.output
    assert "Traceback" not in r.output and "internal error" not in r.output
    assert r.output.startswith("error:")
    assert needle in r.output, r.output


def test_overwrite_and_allow_long_let_the_run_start(tmp_path, no_run, monkeypatch):
    _files(tmp_path)
    lin = ["--set", "mooring={type: linear, natural_periods: {surge: 166, sway: 157, yaw: 139}}"]
    r = runner.invoke(
        app, ["run", "default", *FAST, *lin, "-o", str(tmp_path / "done"), "--overwrite"]
    )
    assert r.exit_code == 70 and "BOOM" in r.output
    monkeypatch.setenv("POSMOOR_MAX_STEPS", "100")  # 500 steps: beyond it
    r = runner.invoke(app, ["scenario", "check", "default", *FAST, *lin])
    assert r.exit_code == 2 and "500 plant steps" in r.output and "--allow-long" in r.output
    r = runner.invoke(app, ["scenario", "check", "default", *FAST, *lin, "--allow-long"])
    assert r.exit_code == 0, r.output


def test_version():
    r = runner.invoke(app, ["--version"])
    assert r.exit_code == 0 and r.output.startswith("posmoor ")


def test_stability_writes_no_file_unasked(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    r = runner.invoke(app, ["stability", "model-tank-rpd", "--json"])
    assert r.exit_code == 0, r.output
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("name", ["x/../../../escaped", "../up", "/abs/path", "..", "a b:c*?"])
def test_default_output_folder_from_a_sanitised_name(tmp_path, monkeypatch, no_run, name):
    monkeypatch.chdir(tmp_path)
    sc = load_scenario("default", [f"name={name!r}"])
    out = default_output_dir(sc)
    assert out.parent == Path(".") and "/" not in out.name and ".." not in out.name
    assert (tmp_path / out).resolve().parent == tmp_path.resolve()
    assert safe_name(name) and os.sep not in safe_name(name)
