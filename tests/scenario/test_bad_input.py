"""Malformed scenarios give one clear message naming the field; none gives a traceback."""

import pytest
import yaml
from typer.testing import CliRunner

from posmoor.cli import app
from posmoor.scenario.loader import builtin_text

runner = CliRunner()


def _default() -> dict:
    return yaml.safe_load(builtin_text("default"))


def _case(mutate):
    d = _default()
    mutate(d)
    return d


CASES = {
    "negative Hs": (lambda d: d["waves"].update(hs=-2.0), ["waves.hs", "-2.0", ">= 0"]),
    "Tp of 0.5 s": (lambda d: d["waves"].update(tp=0.5), ["waves.tp", "0.5", "at least"]),
    "unknown key": (lambda d: d.update(thrusters_on=True), ["thrusters_on", "unknown key"]),
    "misspelt key": (lambda d: d["waves"].update(hss=3.0), ["waves.hss", "did you mean 'hs'"]),
    "wrong type": (lambda d: d.update(seed=[1, 2]), ["seed", "[1, 2]", "integer"]),
    "missing vessel file": (
        lambda d: d.update(vessel="no/such/vessel.yaml"),
        ["vessel", "no/such/vessel.yaml"],
    ),
    "infinite value": (
        lambda d: d["current"].update(speed=float("inf")),
        ["current.speed", "inf", "finite"],
    ),
    "text for a number": (
        lambda d: d["wind"].update(speed="strong"),
        ["wind.speed", "'strong'", "number"],
    ),
    "zero duration": (lambda d: d.update(duration=0), ["duration", "0", "> 0"]),
    "dt too long": (
        lambda d: d.update(dt=3.0, output={"interval": None}),
        ["dt = 3.0", "tenth of the shortest natural"],
    ),
    "misspelt section": (lambda d: d.update(wnd={"speed": 3}), ["wnd", "did you mean 'wind'"]),
    "wrong spectrum": (
        lambda d: d["waves"].update(spectrum="jonswop"),
        ["waves.spectrum", "jonswop", "jonswap"],
    ),
}


@pytest.mark.parametrize("name", list(CASES))
def test_malformed_scenario_gets_clear_message(tmp_path, name):
    mutate, expected = CASES[name]
    f = tmp_path / "bad.yaml"
    f.write_text(yaml.safe_dump(_case(mutate)))
    r = runner.invoke(app, ["scenario", "check", str(f)])
    text = r.output
    assert r.exit_code == 2, text
    assert "Traceback" not in text
    assert r.exception is None or isinstance(r.exception, SystemExit)
    for piece in expected:
        assert piece in text, f"{piece!r} not in:\n{text}"


def test_every_problem_reported_once(tmp_path):
    d = _default()
    d["waves"]["hs"] = -1
    d["wind"]["speed"] = "x"
    d["durration"] = 5
    f = tmp_path / "bad.yaml"
    f.write_text(yaml.safe_dump(d))
    r = runner.invoke(app, ["scenario", "check", str(f)])
    assert "3 problem(s)" in r.output
    assert r.output.count("waves.hs") == 1


def test_not_yaml_and_missing_file(tmp_path):
    f = tmp_path / "broken.yaml"
    f.write_text("waves: [unclosed\n")
    r = runner.invoke(app, ["scenario", "check", str(f)])
    assert r.exit_code == 2 and "not valid YAML" in r.output and "line" in r.output
    r = runner.invoke(app, ["scenario", "check", str(tmp_path / "nope.yaml")])
    assert r.exit_code == 2 and "file not found" in r.output
    r = runner.invoke(app, ["run", "defualt"])
    assert r.exit_code == 2 and "did you mean 'default'" in r.output
