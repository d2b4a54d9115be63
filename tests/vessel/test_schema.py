"""Malformed vessel files: each refused with a VesselError naming the key (issue 11 item 6)."""

import copy
from importlib import resources

import pytest
import yaml

from posmoor.errors import ResourceLimitError, VesselError
from posmoor.vessel.io import load_vessel

BASE = yaml.safe_load(
    (resources.files("posmoor.scenario") / "vessels" / "cyberrig1.yaml").read_text()
)
DELETE = object()


def _set(d, path, value):
    parts = path.split(".")
    for p in parts[:-1]:
        d = d[p]
    if value is DELETE:
        del d[parts[-1]]
    else:
        d[parts[-1]] = value


CASES = [
    ("mass-true", {"mass": True}, "mass"),
    ("mass-negative", {"mass": -1.0}, "mass"),
    ("mass-text", {"mass": "heavy"}, "mass"),
    ("mass-missing", {"mass": DELETE}, "mass"),
    ("name-missing", {"name": DELETE}, "name"),
    ("misspelt-key", {"mas": 1.0}, "did you mean 'mass'"),
    ("unknown-key", {"colour": "red"}, "colour"),
    ("rho-10", {"rho": 10.0}, "rho"),
    ("scale-half", {"scale": 0.5}, "scale"),
    ("draught-negative", {"draught": -1.0}, "draught"),
    ("r_g-two", {"r_g": [0.0, 0.0]}, "r_g"),
    ("r_g-text", {"r_g": ["a", 0, 0]}, "r_g[1]"),
    ("hydro-number", {"hydro": 3}, "hydro"),
    ("matrices-missing", {"matrices": DELETE}, "matrices"),
    ("matrices-list", {"matrices": [1, 2]}, "matrices"),
    ("G-missing", {"matrices.G": DELETE}, "matrices.G"),
    ("matrix-unknown", {"matrices.M_X": {"diag": [1.0] * 6}}, "matrices.M_X"),
    ("G-five", {"matrices.G": {"diag": [1.0] * 5}}, "matrices.G"),
    ("D_L-negative", {"matrices.D_L": {"diag": [-1e6] + [0.0] * 5}}, "matrices.D_L[1,1]"),
    (
        "M_A-negative",
        {"matrices.M_A": {"diag": [1e6, 1e6, -1e6, 1e6, 1e6, 1e6]}},
        "matrices.M_A[3,3]",
    ),
    ("wind-list", {"wind": [1, 2]}, "wind"),
    ("wind-area-negative", {"wind.frontal_area": -5.0}, "wind.frontal_area"),
    ("wind-unknown", {"wind.frontal_areas": 5.0}, "did you mean 'frontal_area'"),
    ("wind-missing-key", {"wind.length_overall": DELETE}, "wind.length_overall"),
    ("extras-list", {"extras": [1]}, "extras"),
    ("allow-unphysical-text", {"allow_unphysical": "maybe"}, "allow_unphysical"),
]


@pytest.mark.parametrize("case", CASES, ids=lambda c: c[0])
def test_bad_vessel_refused_naming_the_key(tmp_path, case):
    ident, changes, needle = case
    d = copy.deepcopy(BASE)
    for path, value in changes.items():
        _set(d, path, value)
    f = tmp_path / f"{ident}.yaml"
    f.write_text(yaml.safe_dump(d))
    with pytest.raises(VesselError) as info:
        load_vessel(f)
    assert needle in str(info.value), str(info.value)


TEXTS = [
    ("empty", "", VesselError, "empty"),
    ("comment-only", "# x\n", VesselError, "empty"),
    ("list-top", "- 1\n", VesselError, "mapping"),
    ("duplicate-key", "name: a\nmass: 1\nmass: 2\n", VesselError, "duplicate key 'mass'"),
    ("bad-tag", "name: a\nmass: !!float heavy\n", VesselError, "float"),
    ("deep", "name: " + "[" * 100 + "]" * 100, ResourceLimitError, "nesting"),
]


@pytest.mark.parametrize("case", TEXTS, ids=lambda c: c[0])
def test_bad_vessel_text_refused(tmp_path, case):
    ident, text, cls, needle = case
    f = tmp_path / f"{ident}.yaml"
    f.write_text(text)
    with pytest.raises(cls) as info:
        load_vessel(f)
    assert needle in str(info.value)


def test_not_utf8_and_folder_refused(tmp_path):
    f = tmp_path / "latin1.yaml"
    f.write_bytes("name: Ægir\n".encode("latin-1"))
    with pytest.raises(VesselError, match="not UTF-8.*line 1"):
        load_vessel(f)
    d = tmp_path / "folder.yaml"
    d.mkdir()
    with pytest.raises(VesselError, match="is a folder"):
        load_vessel(d)


def test_negative_damping_accepted_only_when_asked(tmp_path):
    d = copy.deepcopy(BASE)
    d["matrices"]["D_L"] = {"diag": [-1e6] + [0.0] * 5}
    d["allow_unphysical"] = True
    f = tmp_path / "v.yaml"
    f.write_text(yaml.safe_dump(d))
    assert load_vessel(f).D_L[0, 0] == -1e6


def test_hydro_path_is_relative_to_the_vessel_file(tmp_path):
    sub = tmp_path / "rig"
    sub.mkdir()
    d = copy.deepcopy(BASE) | {"hydro": "db/rig.nc"}
    (sub / "v.yaml").write_text(yaml.safe_dump(d))
    assert load_vessel(sub / "v.yaml").hydro == str(sub / "db" / "rig.nc")


def test_wind_coefficient_file_missing_keys_named(tmp_path):
    from posmoor.environment.wind import load_wind_coefficients

    f = tmp_path / "w.yaml"
    f.write_text("name: x\nangle_deg: [0, 360]\nangle_deg: [0, 180]\n")
    with pytest.raises(VesselError, match="duplicate key 'angle_deg'"):
        load_wind_coefficients(f)
    f.write_text("name: x\nangle_deg: [0, 360]\n")
    with pytest.raises(VesselError, match="keys C_X, C_Y, C_Z, C_K, C_M, C_N are missing"):
        load_wind_coefficients(f)
