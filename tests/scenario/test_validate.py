"""The stated behaviours of the one validation path that are warnings or acceptances."""

import warnings

import pytest
from typer.testing import CliRunner

from posmoor.cli import app
from posmoor.scenario.loader import load_scenario
from posmoor.scenario.models import SEED_MAX
from posmoor.scenario.validate import prepare

runner = CliRunner()
FAST = ["duration=100", "output.checkpoint_interval=100", "waves.n_components=16"]


def test_faults_after_the_end_are_warned():
    sc = load_scenario(
        "default",
        FAST
        + [
            "mooring.failures=[{line: 2, time: 500}]",
            "thrusters={failures: [{thruster: 1, time: 100, mode: stopped}]}",
            "sensors={position: {faults: [{kind: dropout, start: 150, end: 160}]}}",
        ],
    )
    w = prepare(sc).warnings
    assert any("mooring.failures[1].time = 500" in x and "never breaks" in x for x in w)
    assert any("thrusters.failures[1].time = 100" in x for x in w)
    assert any("sensors.position.faults[1].start = 150" in x for x in w)
    r = runner.invoke(
        app,
        ["scenario", "check", "default", "--json", "--set", FAST[0]]
        + ["--set", FAST[1], "--set", "mooring.failures=[{line: 2, time: 500}]"],
    )
    assert r.exit_code == 0 and "warning: mooring.failures[1].time = 500" in r.output


def test_no_layout_needed_without_lines_at_any_scale():
    sc = load_scenario(
        "model-tank",
        ["mooring={type: none, layout: north-sea}", "duration=50", "output.checkpoint_interval=50"],
    )
    prep = prepare(sc)
    assert prep.simulation.plant.mooring_system is None
    assert "not used with mooring.type none" in prep.warnings[0]


def test_unphysical_coefficients_only_when_asked():
    sc = load_scenario(
        "default",
        FAST + ["mooring={type: linear, stiffness: [1e5, 1e5, 0, 0, 0, 1e8],"
                " damping: [-1e5, 0, 0, 0, 0, 0], allow_unphysical: true}"],
    )  # fmt: skip
    assert sc.mooring.damping[0] == -1e5


def test_largest_seed_accepted():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        assert load_scenario("default", [f"seed={SEED_MAX}"]).seed == SEED_MAX


@pytest.mark.parametrize("value", ["true", "'5'", "[5]"])
def test_booleans_and_text_are_not_numbers(value):
    from posmoor.errors import ScenarioError

    with pytest.raises(ScenarioError, match="waves.hs"):
        load_scenario("default", [f"waves.hs={value}"])
