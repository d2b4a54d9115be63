"""Bad plans are refused before anything runs, each problem naming the field and the value."""

from __future__ import annotations

import pytest

import posmoor.batch as batch
from posmoor.batch import BatchError

SMALL = {
    "name": "small",
    "version": 1,
    "base": "default",
    "set": ["duration=20", "output.interval=1.0"],
    "product": {"waves.hs": [3.0, 5.0], "seed": [1, 2]},
}


def test_unknown_key_inside_a_grouped_axis_and_in_set_is_refused_once_with_its_case():
    bad = dict(SMALL, product={"sea_state": [{"waves.hs": 3.0, "waves.tpp": 9.0}], "seed": [1, 2]})
    with pytest.raises(BatchError) as e:
        batch.expand(*batch.load_plan(bad))
    assert len(e.value.problems) == 1  # the same bad key in two cases is reported once
    msg = e.value.problems[0]
    assert "sea_state=waves.hs=3.0,waves.tpp=9.0" in msg and "did you mean 'tp'" in msg
    with pytest.raises(BatchError, match="did you mean 'duration'"):
        batch.expand(*batch.load_plan(dict(SMALL, set=["duraton=20"])))


def test_empty_cases_list_is_refused():
    with pytest.raises(BatchError, match="cases: an empty list gives no case"):
        batch.load_plan(dict(SMALL, cases=[]))


@pytest.mark.parametrize(
    ("section", "expect"),
    [
        (
            {"criteria": {"ofset": 20.0}},
            "operability.criteria.ofset: unknown key (did you mean 'offset'?)",
        ),
        (
            {"criteria": {"offset": -1.0}},
            "operability.criteria.offset = -1.0: Input should be greater than 0",
        ),
        (
            {"site": "northsea"},
            "operability.site: site 'northsea' is not built in (did you mean 'north-sea'?)",
        ),
        (
            {"windows_hour": [6]},
            "operability.windows_hour: unknown key (did you mean 'windows_hours'?)",
        ),
        (
            {"site": {"hs": {"kind": "weibull3", "alpha": 2.0, "beta": 1.4}}},
            "operability.site: site: missing section 'tp'",
        ),
    ],
)
def test_a_bad_operability_section_is_refused_before_the_batch_runs(section, expect):
    with pytest.raises(BatchError) as e:
        batch.load_plan(dict(SMALL, operability=section))
    assert expect in str(e.value)


def test_operability_axes_must_be_axes_of_the_plan():
    plan = dict(SMALL, operability={"axes": {"sea_state": "waves.hs", "seed": "seed"}})
    with pytest.raises(BatchError) as e:
        batch.expand(*batch.load_plan(plan))
    probs = e.value.problems
    assert len(probs) == 2  # heading and mode
    assert "operability.axes.heading = 'heading': not an axis of the plan" in probs[0]
    assert "axes: waves.hs, seed" in probs[0]


def test_cli_operability_no_run_judges_only_the_cells_in_the_store(tmp_path):
    """A mode run at one sea state of two: judged there, its limit bounded by what ran."""
    import json

    import yaml
    from typer.testing import CliRunner

    from posmoor.cli import app

    states = [{"waves.hs": 2.0, "waves.tp": 8.8}, {"waves.hs": 4.0, "waves.tp": 10.5}]
    plan = {
        "name": "op-part",
        "base": "default",
        "set": ["duration=40", "output.interval=1.0"],
        "transient": 10.0,
        "product": {
            "sea_state": states,
            "heading": [{"label": "180", "waves.direction_deg": 180.0}],
            "mode": [{"label": "passive"}],
            "seed": [1, 2, 3],
        },
        "operability": {"criteria": {"offset": 20.0}, "series_years": 2},
    }
    part = dict(plan, name="op-part-low", product=dict(plan["product"], sea_state=states[:1]))
    part.pop("operability")
    store = tmp_path / "s"
    batch.run(part, store, serial=True, progress=False)
    pfile = tmp_path / "op.yaml"
    pfile.write_text(yaml.safe_dump(plan))
    r = CliRunner().invoke(
        app, ["operability", str(pfile), "--store", str(store), "--no-run", "--json"]
    )
    assert r.exit_code == 0, r.output
    rep = json.loads((store / "operability" / "operability.json").read_text())["modes"]
    assert rep["passive"]["judged_cells"] == 1 and rep["passive"]["cells"] == 2
    # Hs 2 m passes (offsets of a few metres): credited up to the largest state run, no more
    assert rep["passive"]["hs_limit_m"]["180"] == 2.0
    assert not list((store / "cases").glob("*.error.json"))
    assert len(list((store / "cases").glob("*.nc"))) == 3  # nothing more was run
