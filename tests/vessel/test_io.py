"""Vessel YAML files: built-in names, round trip, shorthand and errors at the boundary."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import yaml

from posmoor.vessel import list_vessels, load_vessel, save_vessel, vessel_to_dict
from posmoor.vessel.io import parse_matrix, vessel_from_dict

ROOT = Path(__file__).resolve().parents[2]
MATS = ("M_RB", "M_A", "D_L", "D_Q", "G")


def _minimal() -> dict:
    return {
        "name": "box",
        "mass": 1000.0,
        "matrices": {
            "M_RB": {"diag": [1000.0, 1000.0, 1000.0, 10.0, 10.0, 20.0]},
            "M_A": {"diag": [100.0] * 6, "offdiag": {"1,5": 3.0, "5,1": 3.5}},
            "D_L": [[0.0] * 6 for _ in range(6)],
            "G": {"diag": [0, 0, 1e4, 1e3, 1e3, 0]},
        },
    }


def test_builtin_vessels_are_listed_and_load():
    assert {"cyberrig1", "cyberrig1-thesis"} <= set(list_vessels())
    v = load_vessel("cyberrig1")
    assert v.name == "cyberrig1" and v.scale == 1.0 and v.rho == 1025.0
    assert v.mass == pytest.approx(73.1 * 1.025e6)
    assert all(getattr(v, m).shape == (6, 6) for m in MATS)
    assert v.hydro == "cyberrig1" and set(v.extras) == {"thrusters"}
    assert v.wind.length_overall == 118.5 and v.wind.frontal_area > 0
    assert "calibration" in v.source and "description" in v.source


def test_thesis_file_holds_appendix_d_scaled_entry_by_entry():
    v = load_vessel("cyberrig1-thesis")
    rr = 1.025
    assert v.M_RB[4, 4] == pytest.approx(1.2360 * rr * 1e10)  # lambda^5 (errata 12)
    assert v.M_A[0, 4] == pytest.approx(2.5461 * rr * 1e8)  # lambda^4, not Appendix D's ^3
    assert v.M_A[4, 0] == pytest.approx(2.5743 * rr * 1e8)
    assert v.M_A[1, 3] == pytest.approx(-2.5461 * rr * 1e8)
    assert v.D_L[5, 5] == pytest.approx(3.2798 * rr * 100**4.5)
    assert v.G[3, 3] == pytest.approx(162.2 * rr * 1e8)
    assert np.all(v.D_Q == 0) and np.all(v.r_g == 0)


def test_save_load_round_trip_is_exact(tmp_path):
    v = load_vessel("cyberrig1")
    path = save_vessel(v, tmp_path / "copy.yaml")
    w = load_vessel(path)
    for m in MATS:
        assert np.array_equal(getattr(w, m), getattr(v, m)), m
    assert w.wind == v.wind and w.source == v.source and w.mass == v.mass
    assert vessel_to_dict(w) == vessel_to_dict(v)


def test_shorthand_diag_and_one_based_offdiag():
    v = vessel_from_dict(_minimal())
    assert v.M_A[0, 4] == 3.0 and v.M_A[4, 0] == 3.5 and v.M_A[2, 2] == 100.0
    assert np.all(v.D_Q == 0)  # optional, zero when absent
    M = parse_matrix({"diag": [1, 2, 3, 4, 5, 6], "offdiag": {"2,4": -7}}, "X")
    assert M[1, 3] == -7.0 and np.count_nonzero(M) == 7


def test_missing_file_names_the_path():
    with pytest.raises(ValueError, match="nowhere.yaml.*does not exist"):
        load_vessel("/tmp/nowhere.yaml")
    with pytest.raises(ValueError, match="no built-in vessel.*cyberrig1"):
        load_vessel("no-such-rig")


@pytest.mark.parametrize(
    ("field", "value", "message"),
    [
        ("G", [[0.0] * 6] * 5, r"matrices\.G has shape \(5, 6\).*6 rows of 6"),
        ("G", {"diag": [1, 2, 3]}, r"matrices\.G\.diag.*6 numbers"),
        ("M_A", {"diag": [1] * 6, "offdiag": {"0,5": 1}}, r"'0,5'.*1 <= i, j <= 6"),
        ("M_A", {"diag": [1] * 6, "offdiag": {"3,3": 1}}, r"'3,3'.*i != j"),
        ("D_L", {"diag": [1] * 6, "full": 1}, r"matrices\.D_L.*allowed"),
        ("D_L", [["a"] * 6] * 6, r"matrices\.D_L.*allowed"),
    ],
)
def test_malformed_matrix_is_rejected_naming_field_value_and_rule(field, value, message):
    data = _minimal()
    data["matrices"][field] = value
    with pytest.raises(ValueError, match=message):
        vessel_from_dict(data, where="f.yaml")


def test_other_boundary_errors(tmp_path):
    data = _minimal()
    data["matrices"]["M_RB"]["diag"][0] = 999.0
    with pytest.raises(ValueError, match="does not equal mass"):
        vessel_from_dict(data)
    data = _minimal() | {"colour": "red"}
    with pytest.raises(ValueError, match="colour: unknown key"):
        vessel_from_dict(data)
    data = _minimal() | {"mass": -1.0}
    with pytest.raises(ValueError, match=r"mass = -1\.0: Input should be greater than 0"):
        vessel_from_dict(data)
    data = _minimal()
    del data["matrices"]["G"]
    with pytest.raises(ValueError, match=r"matrices\.G: required field is missing"):
        vessel_from_dict(data)
    p = tmp_path / "bad.yaml"
    p.write_text("name: [unclosed\n")
    with pytest.raises(ValueError, match="not valid YAML"):
        load_vessel(p)


def test_builtin_files_are_what_tools_make_vessels_generates():
    from posmoor.scenario.builtin_vessels import VESSEL_DIR, build

    for name, data in build().items():
        on_disk = yaml.safe_load((VESSEL_DIR / f"{name}.yaml").read_text(encoding="utf-8"))
        assert on_disk == data, name
