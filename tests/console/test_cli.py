"""``posmoor console`` refuses bad input before serving, and writes results like ``run``."""

from __future__ import annotations

import socket

import pytest
import xarray as xr
from typer.testing import CliRunner

from posmoor.cli.app import app
from posmoor.cli.console import check_pace

runner = CliRunner()


def test_unknown_scenario():
    r = runner.invoke(app, ["console", "no-such-scenario", "--no-probe"])
    assert r.exit_code == 2
    assert "no-such-scenario" in r.output and "built-in: " in r.output


def test_non_loopback_without_token_refused():
    r = runner.invoke(app, ["console", "--host", "0.0.0.0", "--no-probe"])
    assert r.exit_code == 2 and "needs a token" in r.output


def test_port_in_use(tmp_path):
    s = socket.socket()
    s.bind(("127.0.0.1", 0))
    s.listen(1)
    port = s.getsockname()[1]
    try:
        r = runner.invoke(
            app,
            ["console", "--port", str(port), "--no-probe", "-o", str(tmp_path / "o")],
        )
    finally:
        s.close()
    assert r.exit_code == 2
    assert f"127.0.0.1:{port}" in r.output and "in use" in r.output and "--port" in r.output


def test_pace_check_names_the_speed_the_machine_holds():
    with pytest.raises(ValueError, match=r"at most 700x.*--speed 560 or less"):
        check_pace("thesis-study", 1000.0, 700.0)
    check_pace("thesis-study", 500.0, 700.0)  # within the margin: accepted
    check_pace("thesis-study", 0.0, 1.0)  # full speed is always possible


def test_a_speed_the_machine_cannot_hold_is_refused_with_the_speed_it_can(tmp_path):
    # thesis-study runs some hundred times real time here; a million times it cannot
    r = runner.invoke(
        app,
        ["console", "thesis-study", "--speed", "1000000", "--port", "0", "-o", str(tmp_path)],
    )
    assert r.exit_code == 2, r.output
    assert "cannot be paced" in r.output and "use --speed" in r.output


def test_console_run_to_the_end_writes_results_like_run(tmp_path):
    out = tmp_path / "out"
    r = runner.invoke(
        app,
        [
            "console",
            "thesis-study",
            "--duration",
            "20",
            "--speed",
            "0",
            "--port",
            "0",
            "--no-probe",
            "--no-plots",
            "-o",
            str(out),
        ],
    )
    assert r.exit_code == 0, r.output
    assert "posmoor console" in r.output and "127.0.0.1" not in r.output.split("at ")[0]
    ds = xr.open_dataset(out / "results.nc")
    try:
        assert "mode" in ds and float(ds["mode"].values[-1]) == 2.0
        assert int(ds["run_completed"].values) == 1  # ran to the end: completed
        assert ds.sizes.get("event", 0) == 0  # no operator action, no event
    finally:
        ds.close()
