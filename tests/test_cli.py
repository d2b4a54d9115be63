"""The command line: the quick-start run writes its files; every --help states the conventions."""

import json

import pytest
import xarray as xr
from typer.testing import CliRunner

import posmoor
from posmoor.cli import app

runner = CliRunner()

COMMANDS = [
    [],
    ["run"],
    ["plot"],
    ["scenario"],
    ["scenario", "list"],
    ["scenario", "show"],
    ["scenario", "check"],
    ["hydro"],
    ["hydro", "build"],
    ["mooring"],
    ["thrusters"],
    ["observer"],
    ["stability"],
    ["compare"],
]


@pytest.mark.parametrize("cmd", COMMANDS, ids=lambda c: " ".join(c) or "posmoor")
def test_help_states_conventions(cmd):
    r = runner.invoke(app, cmd + ["--help"], terminal_width=200)
    assert r.exit_code == 0
    text = " ".join(r.output.split())
    for phrase in (
        "NED",
        "z down",
        "TOWARDS",
        "clockwise from North",
        "SI units",
        "eta=[x,y,z,phi,theta,psi]",
    ):
        assert phrase in text, (cmd, phrase)


def test_run_writes_results_summary_and_plots(tmp_path):
    out = tmp_path / "demo"
    r = runner.invoke(
        app,
        [
            "run",
            "default",
            "-o",
            str(out),
            "--duration",
            "120",
            "--seed",
            "3",
            "--set",
            "waves.hs=4",
        ],
    )
    assert r.exit_code == 0, r.output
    raw = xr.open_dataset(out / "results.nc", engine="h5netcdf")
    assert raw.attrs["Conventions"] == "CF-1.10" and "eta_surge" in raw  # per-DOF in the file
    raw.close()
    ds = posmoor.open_results(out / "results.nc").dataset
    assert ds.attrs["seed"] == 3 and float(ds.time[-1]) == 120.0
    for v in ("eta", "nu", "tau_wave1", "tau_wave2", "tau_wind", "tau_current", "tau_mooring"):
        assert ds[v].dims == ("time", "dof") and "units" in ds[v].attrs
    assert list(ds.dof.values) == ["surge", "sway", "heave", "roll", "pitch", "yaw"]
    s = json.loads((out / "summary.json").read_text())
    # statistics exclude the start-up (recorded in the file and in the summary)
    assert s["_run"]["startup_s"] == ds.attrs["startup_s"] > 0
    surge = ds.eta.sel(dof="surge").values[ds.time.values >= ds.attrs["startup_s"]]
    assert abs(s["eta"]["surge"]["mean"] - surge.mean()) < 1e-12
    assert abs(s["eta"]["surge"]["max"] - surge.max()) < 1e-12
    for png in ("timeseries.png", "footprint.png", "response_spectra.png"):
        assert (out / png).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    r = runner.invoke(app, ["plot", str(out / "results.nc"), "-o", str(tmp_path / "p")])
    assert r.exit_code == 0 and (tmp_path / "p" / "footprint.png").exists()


def test_scenario_list_show_check():
    r = runner.invoke(app, ["scenario", "list"])
    assert r.exit_code == 0 and "default" in r.output
    r = runner.invoke(app, ["scenario", "show", "default"])
    assert r.exit_code == 0 and "waves:" in r.output
    r = runner.invoke(app, ["scenario", "check", "default", "--json"])
    assert r.exit_code == 0
    info = json.loads(r.output)
    periods = info["natural periods [s] (coupled, undamped, with the mooring)"]
    # the north-sea spread (its analytic stiffness at rest) and the calibrated vessel
    assert 140 < periods["surge"] < 160 and abs(periods["roll"] - 38.5) < 0.6
    assert abs(info["waves"]["Hm0 = 4 sqrt(m0) [m]"] - 5.0) < 0.1
