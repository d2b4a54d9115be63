"""The bounded YAML reader: hostile files refused fast and small; a fuzz of every loader."""

import json
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from posmoor.errors import InputError, PosmoorError, ResourceLimitError, ScenarioError
from posmoor.safe_yaml import YamlLimits, load_yaml_text

SRC = str(Path(__file__).resolve().parents[1] / "src")

BOMB = (
    'a: &a ["lol","lol","lol","lol","lol","lol","lol","lol","lol"]\n'
    + "".join(
        f"{c}: &{c} [{','.join(['*' + p] * 9)}]\n"
        for p, c in zip("abcdefgh", "bcdefghi", strict=True)
    )
    + "waves: {hs: *i}\n"
)


def _measure(kind: str, tmp_path: Path) -> dict:
    """Load a hostile scenario in a fresh interpreter; its time and peak memory."""
    code = textwrap.dedent(
        f"""
        import json, resource, sys, time
        sys.path.insert(0, {SRC!r})
        from posmoor.errors import PosmoorError
        from posmoor.scenario.loader import load_scenario
        base = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
        t0 = time.perf_counter()
        try:
            load_scenario({str(tmp_path / "s.yaml")!r})
            out = "accepted"
        except PosmoorError as e:
            out = type(e).__name__ + ": " + str(e)
        dt = time.perf_counter() - t0
        peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
        print(json.dumps({{"error": out, "seconds": dt, "peak_mb": peak / 1024,
                           "growth_mb": (peak - base) / 1024}}))
        """
    )
    f = tmp_path / "s.yaml"
    if kind == "bomb":
        f.write_text(BOMB)
    elif kind == "deep":
        f.write_text("waves: " + "[" * 100_000 + "]" * 100_000 + "\n")
    elif kind == "big":
        with f.open("w") as fh:
            fh.write("name: big\ndescription:\n")
            line = "  - " + "9" * 60 + "\n"
            fh.write(line * (50 * 2**20 // len(line)))
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert r.returncode == 0, r.stderr
    return json.loads(r.stdout.strip().splitlines()[-1])


@pytest.mark.parametrize(
    "kind, needle",
    [("bomb", "aliases"), ("deep", "nesting deeper"), ("big", "MB; allowed: at most 10 MB")],
)
def test_hostile_files_refused_fast_and_small(tmp_path, kind, needle):
    m = _measure(kind, tmp_path)
    assert m["error"].startswith("ResourceLimitError") and needle in m["error"], m
    assert m["seconds"] < 5.0, m
    # memory the refusal itself takes (peak RSS after minus before; importing posmoor with
    # NumPy, SciPy and Numba costs ~200 MB of its own, measured apart)
    assert m["growth_mb"] < 200.0, m
    assert len(m["error"]) < 500  # the expanded value is never quoted


def test_limits_are_stated_and_overridable(monkeypatch):
    with pytest.raises(ResourceLimitError, match="POSMOOR_MAX_YAML_DEPTH"):
        load_yaml_text("a: " + "[" * 60 + "]" * 60, "t", ScenarioError)
    monkeypatch.setenv("POSMOOR_MAX_YAML_DEPTH", "100")
    assert load_yaml_text("a: " + "[" * 60 + "]" * 60, "t") is not None
    monkeypatch.setenv("POSMOOR_MAX_YAML_NODES", "10")
    with pytest.raises(ResourceLimitError, match="more than 10 values"):
        load_yaml_text("a: [1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11]", "t")
    monkeypatch.setenv("POSMOOR_MAX_YAML_NODES", "lots")
    with pytest.raises(InputError, match="POSMOOR_MAX_YAML_NODES"):
        YamlLimits.from_env()


def test_aliases_within_the_limit_and_merge_keys_still_work():
    d = load_yaml_text("base: &b {x: 1, y: 2}\nd: {<<: *b, x: 3}\nl: [*b, *b]\n", "t")
    assert d["d"] == {"x": 3, "y": 2} and d["l"][1] == {"x": 1, "y": 2}


def test_yaml_1_2_floats():
    assert load_yaml_text("a: 1e-6\nb: 2E3\nc: -1.5e3\nd: 7\n", "t") == {
        "a": 1e-6,
        "b": 2000.0,
        "c": -1500.0,
        "d": 7,
    }


# -- fuzz: whatever the text, only posmoor's error class escapes ----------------------------

_scalars = st.one_of(
    st.none(),
    st.booleans(),
    st.integers(min_value=-(2**70), max_value=2**70),
    st.floats(allow_nan=True, allow_infinity=True),
    st.text(max_size=20),
)
_values = st.recursive(
    _scalars,
    lambda kids: st.one_of(
        st.lists(kids, max_size=5), st.dictionaries(st.text(max_size=10), kids, max_size=5)
    ),
    max_leaves=20,
)
_KEYS = ["name", "vessel", "hydro", "scale", "water_depth", "duration", "dt", "seed", "waves",
         "wind", "current", "mooring", "initial", "output", "sensors", "observer", "control",
         "thrusters", "setpoint_chasing"]  # fmt: skip
_scenarios = st.dictionaries(st.sampled_from(_KEYS), _values, max_size=6)
_FUZZ = settings(
    max_examples=100,
    deadline=None,
    suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow],
)


def _only_posmoor_errors(fn, *args):
    try:
        fn(*args)
    except PosmoorError:
        pass


@_FUZZ
@given(text=st.text(max_size=200))
def test_fuzz_any_text_as_a_scenario(tmp_path, text):
    from posmoor.scenario.loader import load_scenario

    f = tmp_path / "f.yaml"
    f.write_text(text, encoding="utf-8")
    _only_posmoor_errors(load_scenario, str(f))


@_FUZZ
@given(data=_scenarios)
def test_fuzz_scenario_mappings(tmp_path, data):
    from posmoor.scenario.loader import load_scenario

    f = tmp_path / "f.yaml"
    f.write_text(yaml.safe_dump(data), encoding="utf-8")
    _only_posmoor_errors(load_scenario, str(f))


@_FUZZ
@given(data=st.dictionaries(st.text(max_size=12), _values, max_size=6), which=st.booleans())
def test_fuzz_layout_and_vessel_files(tmp_path, data, which):
    from posmoor.mooring.layouts import load_layout
    from posmoor.vessel.io import load_vessel

    f = tmp_path / "f.yaml"
    f.write_text(yaml.safe_dump(data), encoding="utf-8")
    _only_posmoor_errors(load_layout if which else load_vessel, str(f))


@_FUZZ
@given(items=st.lists(st.text(max_size=30), max_size=3))
def test_fuzz_set_overrides(items):
    from posmoor.scenario.loader import load_scenario

    _only_posmoor_errors(load_scenario, "model-tank", items)
