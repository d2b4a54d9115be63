"""Variants on the same seed, the Table 4.4-like comparison and its files."""

import numpy as np
import pytest
from typer.testing import CliRunner

from posmoor.control.blocks import IdealActuator, build_blocks
from posmoor.control.config import ControlConfig
from posmoor.signals import U_LOAD6, Port, Signal
from posmoor.studies.compare import (
    comparison_table,
    markdown_table,
    parse_variant,
    run_variants,
    write_comparison,
)

SHORT = ["duration=300", "dt=0.4", "output.interval=0.8", "wind.gusts=false"]


def test_parse_variant_keeps_brackets_together():
    assert parse_variant("passive") == ("passive", [])
    assert parse_variant("off:initial.position=[10,0,0],current.speed=1.0") == (
        "off",
        ["initial.position=[10,0,0]", "current.speed=1.0"],
    )
    with pytest.raises(ValueError, match="not key=value"):
        parse_variant("x:current.speed")


class _PowerMeter:
    """Writes a made-up thruster power |X| * 1 m/s per thruster (for the table's columns)."""

    name = "power_meter"

    def __init__(self, dt):
        self.sample_time = dt
        self.inputs = {"tau_thrusters": Port((6,), U_LOAD6)}
        self.outputs = {"power": Signal((2,), ("thruster",), "W", "shaft power")}

    def reset(self, t0, bus):
        bus["power"] = np.zeros(2)

    def update(self, t, bus):
        bus["power"] = np.full(2, 0.5 * abs(bus["tau_thrusters"][0]))


def _factory(scenario, plant):
    # until the scenario carries a control section: PID on every run but the "passive" one
    if scenario.current.speed == 0.0:
        return []
    b = build_blocks(ControlConfig(mode="pid", feedback="true-state"), scenario, plant)
    return b + [IdealActuator(scenario.dt, 23.0), _PowerMeter(scenario.dt)]


def test_variants_share_the_seed_and_fill_the_table(tmp_path):
    res = run_variants(
        "default",
        ["passive:current.speed=0", "pid:current.speed=1.0"],
        SHORT,
        blocks_factory=_factory,
    )
    a, b = (r.dataset for r in res.values())
    # same seed: the same wave components (the rigs start at their own equilibria, so the
    # elevation at the rig differs), different motions afterwards
    assert a.attrs["seed"] == b.attrs["seed"]
    pa, pb = (r.plant for r in res.values())
    np.testing.assert_array_equal(pa.amp, pb.amp)
    np.testing.assert_array_equal(pa.phase, pb.phase)
    rows = comparison_table(res)
    assert [r["variant"] for r in rows] == ["passive", "pid"]
    assert np.isnan(rows[0]["power_mean"]) and rows[1]["power_mean"] > 0.0
    assert rows[1]["fuel"] > 0.0
    assert rows[0]["max_offset"] >= abs(rows[0]["surge_mean"])
    paths = write_comparison(rows, tmp_path, "test")
    md = paths["markdown"].read_text()
    assert "| Parameter | passive | pid | Unit |" in md and "| Surge std. dev. |" in md
    assert paths["csv"].read_text().splitlines()[0].startswith("variant,surge_mean [m]")
    assert paths["plot"].stat().st_size > 10_000
    assert markdown_table(rows).count("\n") == 2 + 14


def test_variants_may_not_change_the_seed():
    with pytest.raises(ValueError, match="variants share the scenario's seed"):
        run_variants("default", ["a:seed=3"], SHORT)


def test_compare_cli_writes_the_files(tmp_path):
    from posmoor.cli.control import app

    r = CliRunner().invoke(
        app,
        [
            "compare",
            "default",
            "--variant",
            "calm:waves.hs=1.0",
            "--variant",
            "storm",
            "--duration",
            "200",
            "--set",
            "dt=0.4",
            "-o",
            str(tmp_path),
        ],
    )
    assert r.exit_code == 0, r.output
    assert "Surge std. dev." in r.output
    assert (tmp_path / "comparison.csv").exists() and (tmp_path / "comparison.md").exists()
    r = CliRunner().invoke(app, ["compare", "default", "--variant", "x:nope=1"])
    assert r.exit_code == 2 and "nope" in r.output
