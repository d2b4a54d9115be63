"""Malformed layout files (and their inline line types): each refused naming the key."""

import copy
from importlib import resources

import pytest
import yaml

from posmoor.errors import LayoutError, ResourceLimitError, ScenarioError
from posmoor.mooring.layouts import load_layout
from posmoor.mooring.system import MooringError
from posmoor.scenario.loader import load_scenario

BASE = yaml.safe_load((resources.files("posmoor.mooring") / "data" / "north-sea.yaml").read_text())
DELETE = object()


CASES = [
    ("depth-true", {"depth": True}, "depth"),
    ("depth-negative", {"depth": -1.0}, "depth"),
    ("depth-missing", {"depth": DELETE}, "depth: required"),
    ("depth-above-fairleads", {"depth": 10.0}, "depth = 10.0"),
    ("azimuths-empty", {"azimuths_deg": []}, "azimuths_deg"),
    ("azimuths-text", {"azimuths_deg": ["north"] * 8}, "azimuths_deg[1]"),
    ("azimuths-missing", {"azimuths_deg": DELETE}, "azimuths_deg"),
    ("radius-zero", {"anchor_radius": 0.0}, "anchor_radius"),
    ("radius-nan", {"anchor_radius": float("nan")}, "anchor_radius"),
    ("kind-rope", {"line_type": {"kind": "rope", "d": 0.08}}, "line_type.kind"),
    ("d-one-metre", {"line_type": {"kind": "studless_chain", "d": 1.0}}, "line_type.d"),
    ("d-missing", {"line_type": {"kind": "studless_chain"}}, "line_type.d"),
    ("grade-R9", {"line_type": {"kind": "studless_chain", "d": 0.084, "grade": "R9"}}, "grade"),
    (
        "grade-on-wire",
        {"line_type": {"kind": "spiral_strand_wire", "d": 0.08, "grade": "R4"}},
        "grade",
    ),
    (
        "friction-negative",
        {"line_type": {"kind": "studless_chain", "d": 0.084, "seabed_friction": -1}},
        "seabed_friction",
    ),
    (
        "line-type-unknown-key",
        {"line_type": {"kind": "studless_chain", "d": 0.084, "mbl": 1e7}},
        "line_type.mbl",
    ),
    ("length-and-pretension", {"pretension": 1e6}, "exactly one"),
    ("neither", {"length": DELETE}, "exactly one"),
    ("length-count", {"length": [1365.0] * 3}, "3 values for 8 lines"),
    ("length-negative", {"length": -5.0}, "length"),
    (
        "fairleads-rows",
        {"fairlead_corners": DELETE, "fairleads_body": [[0, 0, 15]] * 3},
        "fairleads_body",
    ),
    ("no-fairleads", {"fairlead_corners": DELETE}, "fairlead"),
    ("corners-half-y", {"fairlead_corners": {"half_x": 59.0}}, "fairlead_corners.half_y"),
    ("fairlead-z-missing", {"fairlead_z": DELETE}, "fairlead_z"),
    ("misspelt-key", {"anchor_radus": 1400.0}, "did you mean 'anchor_radius'"),
    ("hull-half-three", {"hull_half": [1.0, 2.0, 3.0]}, "hull_half"),
    ("pretension-above-mbl", {"length": DELETE, "pretension": 1e9}, "pretension"),
]


@pytest.mark.parametrize("case", CASES, ids=lambda c: c[0])
def test_bad_layout_refused_naming_the_key(tmp_path, case):
    ident, changes, needle = case
    d = copy.deepcopy(BASE)
    for k, v in changes.items():
        if v is DELETE:
            d.pop(k)
        else:
            d[k] = v
    f = tmp_path / f"{ident}.yaml"
    f.write_text(yaml.safe_dump(d))
    with pytest.raises(MooringError) as info:
        load_layout(str(f))
    assert isinstance(info.value, LayoutError)
    assert needle in str(info.value), str(info.value)


@pytest.mark.parametrize(
    "text, cls, needle",
    [
        ("- 1\n- 2\n", LayoutError, "mapping"),
        ("", LayoutError, "empty"),
        ("depth: 1\ndepth: 2\n", LayoutError, "duplicate key 'depth'"),
        ("depth: !!float deep\n", LayoutError, "float"),
        ("a: " + "{b: " * 80 + "1" + "}" * 80, ResourceLimitError, "nesting"),
    ],
    ids=["list", "empty", "duplicate", "bad-tag", "deep"],
)
def test_bad_layout_text_refused(tmp_path, text, cls, needle):
    f = tmp_path / "l.yaml"
    f.write_text(text)
    with pytest.raises(cls) as info:
        load_layout(str(f))
    assert needle in str(info.value)


@pytest.mark.filterwarnings("ignore::posmoor.mooring.system.MooringWarning")
def test_builtin_layouts_follow_the_schema():
    assert load_layout("north-sea").n_lines == 8
    assert load_layout("thesis").n_lines == 4  # thesis Table B.3


def test_layout_path_is_relative_to_the_scenario_file(tmp_path, monkeypatch):
    (tmp_path / "case").mkdir()
    (tmp_path / "case" / "spread.yaml").write_text(yaml.safe_dump(BASE))
    (tmp_path / "case" / "s.yaml").write_text(
        yaml.safe_dump({"mooring": {"type": "quasi-static", "layout": "spread.yaml"}})
    )
    monkeypatch.chdir(tmp_path)  # not the scenario's folder
    sc = load_scenario("case/s.yaml")
    assert sc.mooring.layout == str(tmp_path.joinpath("case", "spread.yaml").relative_to(tmp_path))
    assert load_layout(sc.mooring.layout).n_lines == 8
    # a scenario that names a layout that is not there names the field
    (tmp_path / "case" / "t.yaml").write_text(
        yaml.safe_dump({"mooring": {"type": "quasi-static", "layout": "other.yaml"}})
    )
    from posmoor.scenario.validate import prepare

    with pytest.raises(ScenarioError, match="mooring.layout"):
        prepare(load_scenario("case/t.yaml"))
