"""Mooring report and the ``posmoor mooring`` command: numbers against the system model and
analytic checks, JSON for scripts, conventions in --help, plots, and errors."""

import json
import math
import os
import warnings

import numpy as np
import pytest
import typer
from typer.testing import CliRunner

from posmoor.cli import mooring as cli_mooring
from posmoor.mooring.layouts import load_layout
from posmoor.mooring.report import (
    mooring_report,
    offset_tension_figure,
    plot_offset_tension,
    plot_plan,
)
from posmoor.mooring.system import MooringWarning
from posmoor.vessel.calibrate import natural_modes
from posmoor.vessel.io import load_vessel

os.environ.setdefault("PYTHONBREAKPOINT", "0")
runner = CliRunner()


def quiet(name, **kw):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", MooringWarning)
        return load_layout(name, **kw)


@pytest.fixture(scope="module")
def ns_report():
    v = load_vessel("cyberrig1")
    system = quiet("north-sea")
    return system, v, mooring_report(system, M=v.M, G=v.G, load=[2e6, 0.0, 0.0])


def test_report_lines_and_stiffness(ns_report):
    system, _, rep = ns_report
    st = system.line_states(np.zeros(6))
    for ln, s in zip(rep.lines, st, strict=True):
        assert ln["pretension"] == pytest.approx(math.hypot(ln["h"], ln["v"]), rel=1e-12)
        assert ln["pretension"] == s.t_fair and ln["touchdown_length"] == s.laid_length
        assert ln["utilisation"] == pytest.approx(s.t_fair / 7.2075e6, rel=1e-4)
        assert ln["anchor_uplift"] <= 0.0  # north-sea anchors are never lifted at rest
    np.testing.assert_array_equal(rep.stiffness, system.stiffness())
    assert rep.warnings == []


def test_report_periods_are_the_moored_eigenperiods(ns_report):
    system, v, rep = ns_report
    modes = natural_modes(v.M, v.G + system.stiffness())
    assert rep.periods["surge"] == pytest.approx(modes[0].period, rel=1e-12)
    # Surge is nearly uncoupled: within 2 % of 2 pi sqrt(M11 / K11).
    K = system.stiffness()
    assert rep.periods["surge"] == pytest.approx(2 * np.pi * np.sqrt(v.M[0, 0] / K[0, 0]), rel=0.02)
    assert rep.periods["yaw"] == pytest.approx(2 * np.pi * np.sqrt(v.M[5, 5] / K[5, 5]), rel=0.02)


def test_report_cases_and_offsets(ns_report):
    system, _, rep = ns_report
    assert [c["broken"] for c in rep.cases] == [None, *range(1, 9)]
    eta = system.equilibrium(np.array([2e6, 0.0, 0.0]))
    assert rep.cases[0]["offset"] == pytest.approx(eta[0], rel=1e-9)
    # By the x-axis mirror symmetry of north-sea, the MBL offset towards 45 and 315 deg agree.
    off = {o["direction_deg"]: o["offset"] for o in rep.offset_at_mbl}
    assert off[45.0] == pytest.approx(off[315.0], rel=1e-6)
    assert off[0.0] == pytest.approx(off[180.0], rel=1e-6)
    d = rep.to_dict()
    json.dumps(d)  # plain types only
    assert d["stiffness_dofs"] == ["surge", "sway", "heave", "roll", "pitch", "yaw"]


def test_plots_are_written(tmp_path):
    system = quiet("thesis")
    p1 = plot_offset_tension(system, tmp_path / "ot.png", n=9)
    p2 = plot_plan(system, tmp_path / "plan.png")
    for p in (p1, p2):
        assert p.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_offset_tension_curves_reach_mbl():
    # The north-sea lines reach MBL at 50-53 m along the axes (40 m on the diagonals): the
    # curves go past it, and each tension axes shows the MBL and the offsets at MBL.
    system = quiet("north-sea")
    fig = offset_tension_figure(system, n=9)
    surge_t, sway_t = fig.axes[3], fig.axes[4]
    assert fig.axes[5].get_xlabel() == "yaw [deg]"
    for ax, d in ((surge_t, 0.0), (sway_t, 90.0)):
        assert ax.get_ylabel() == "fairlead tension [kN]"
        o = system.offset_at_mbl(d)[0]
        assert 45.0 < o < 60.0
        lines = ax.get_lines()
        x = lines[0].get_xdata()
        assert x.max() >= o and x.min() <= -system.offset_at_mbl(d + 180.0)[0]
        peak = np.nanmax([ln.get_ydata() for ln in lines[: system.n_lines]])
        assert peak * 1e3 >= system.mbl.min()
        marks = [ln.get_xdata()[0] for ln in lines if ln.get_linestyle() == ":"]
        assert any(np.isclose(m, o) for m in marks)
    assert fig.axes[0].get_ylabel() == "restoring X [MN]"
    assert surge_t.get_xlabel() == "x offset (North) [m]"


# --- CLI ------------------------------------------------------------------------------------


def parent_app():
    # As the lead registers it in cli.py: the command joins the main app.
    app = typer.Typer()

    @app.command()
    def other() -> None:  # a second command, so that "mooring" is a sub-command
        pass

    app.registered_commands += cli_mooring.app.registered_commands
    return app


def test_help_states_conventions():
    r = runner.invoke(parent_app(), ["mooring", "--help"], terminal_width=200)
    assert r.exit_code == 0
    text = " ".join(r.output.split())
    for phrase in (
        "NED",
        "z down",
        "TOWARDS",
        "clockwise from North",
        "SI units",
        "fixed in earth (NED) axes",
    ):
        assert phrase in text, phrase


def test_cli_json_north_sea_with_load():
    r = runner.invoke(parent_app(), ["mooring", "north-sea", "--load", "2e6,0,0", "--json"])
    assert r.exit_code == 0, r.output
    d = json.loads(r.output)
    assert d["layout"] == "north-sea" and len(d["lines"]) == 8 and len(d["cases"]) == 9
    system = quiet("north-sea")
    eta = system.equilibrium(np.array([2e6, 0.0, 0.0]))
    assert d["cases"][0]["offset"] == pytest.approx(eta[0], rel=1e-9)
    assert d["lines"][0]["pretension"] == pytest.approx(
        system.line_states(np.zeros(6))[0].t_fair, rel=1e-12
    )
    assert d["warnings"] == []


def test_cli_thesis_text_warns_and_plots(tmp_path):
    r = runner.invoke(cli_mooring.app, ["thesis", "--plots", str(tmp_path)])
    assert r.exit_code == 0, r.output
    assert "WARNING: line 1 lifts its anchor" in r.output
    assert "reaches MBL" in r.output
    assert (tmp_path / "thesis-plan.png").exists()
    assert (tmp_path / "thesis-offset-tension.png").exists()


@pytest.mark.parametrize("args, message", [
    (["nowhere"], "layout='nowhere' is not a built-in layout"),
    (["north-sea", "--load", "1,2"], "give 3 (X,Y,N) or 6"),
    (["north-sea", "--dofs", "4"], "--dofs=4 must be 3 or 6"),
    (["thesis", "--fairlead-z", "-5"], "fairlead z=-5.0 m"),
])  # fmt: skip
def test_cli_errors(args, message):
    r = runner.invoke(cli_mooring.app, args)
    assert r.exit_code == 2
    assert message in " ".join(r.output.split())


def test_mooring_command_takes_a_scenario_for_its_layout():
    from typer.testing import CliRunner

    from posmoor.cli import app

    r = CliRunner().invoke(app, ["mooring", "default", "--json"])
    assert r.exit_code == 0, r.output
    import json

    d = json.loads(r.output)
    assert "north-sea" in json.dumps(d)[:2000]
