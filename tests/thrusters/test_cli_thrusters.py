"""``posmoor thrusters``: help states the conventions; JSON and PNGs carry T(alpha) and the
capability envelope."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from typer.testing import CliRunner

from posmoor.cli.thrusters import app
from posmoor.thrusters.azimuth import cyberrig1_thrusters

runner = CliRunner()


def test_help_states_conventions() -> None:
    r = runner.invoke(app, ["--help"], terminal_width=200)
    assert r.exit_code == 0
    text = " ".join(r.output.split())
    for phrase in ("NED", "z down", "TOWARDS", "clockwise from North", "SI units"):
        assert phrase in text, phrase


def test_json_has_t_alpha_and_the_envelope(tmp_path) -> None:
    r = runner.invoke(app, ["cyberrig1", "--json", "--directions", "8", "-o", str(tmp_path)])
    assert r.exit_code == 0, r.output
    rep = json.loads(r.output)
    th = cyberrig1_thrusters()
    t = np.array(rep["configuration_matrix"]["T"])
    alpha = np.array([x.alpha0 for x in th])
    # errata 23: roll row -l_z sin(alpha) with l_z = +23 m
    np.testing.assert_allclose(t[3], -23.0 * np.sin(alpha), atol=1e-12)
    np.testing.assert_allclose(t[4], 23.0 * np.cos(alpha), atol=1e-12)
    cap = rep["capability"]
    c = th[0].thrust_capacity
    assert np.all(np.array(cap["intact_N"]) >= 8 * c * math.cos(math.pi / 64) * (1 - 1e-9))
    worst = np.array(cap["worst_single_failure_N"])
    assert np.all(worst < np.array(cap["intact_N"])) and np.all(worst <= 7 * c * (1 + 1e-9))
    assert 1 <= cap["worst_overall_thruster"] <= 8 and len(cap["direction_deg"]) == 8
    for name in ("thrusters_layout.png", "thrusters_capability.png"):
        assert (tmp_path / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_text_output_and_model_scale() -> None:
    r = runner.invoke(
        app, ["cyberrig1", "--no-envelope", "--no-plots", "--scale", "100"], terminal_width=200
    )
    assert r.exit_code == 0, r.output
    assert "8 thrusters, scale 100" in r.output and "roll [N m/N]" in r.output
    assert "(0.57, 0.4, 0.23) m" in r.output


@pytest.mark.parametrize(
    "args, words",
    [
        (["no-such-vessel"], "no built-in vessel"),
        (["cyberrig1", "--scale", "0.5"], "--scale = 0.5"),
    ],
)
def test_bad_input_exits_with_a_message(args, words) -> None:
    r = runner.invoke(app, args + ["--no-plots"], terminal_width=200)
    assert r.exit_code == 2 and words in " ".join(r.output.split())
