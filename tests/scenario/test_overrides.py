"""Malformed ``--set`` overrides: each refused naming the key path (issue 12 corpus)."""

import pytest

from posmoor.errors import ScenarioError
from posmoor.scenario.loader import load_scenario

CASES = [
    ("waves.hs", "--set"),
    ("=3", "empty part"),
    ("waves..hs=3", "empty part"),
    (".hs=3", "empty part"),
    ("waves.hs=true", "waves.hs"),
    ("waves.hs=[1", "waves.hs"),
    ("waves.hs=.nan", "waves.hs"),
    ("waves.hs=!!float abc", "waves.hs"),
    ("waves.hs=1e3", "waves.hs"),
    ("seed=1e30", "seed"),
    ("seed=99999999999999999999", "seed"),
    ("waves=3", "waves"),
    ("nosuch.key=1", "nosuch"),
    ("waves.hs.x=1", "'hs' is not a section"),
    ("duration=-1", "duration"),
    ("mooring.failures=[{line: 1}]", "mooring.failures"),
    ("waves.hss=3", "did you mean 'hs'"),
    ("name=", "name"),
    ("initial.position=[0, 0]", "initial.position"),
    ("wind.speed={a: 1}", "wind.speed"),
]


@pytest.mark.parametrize("item, needle", CASES, ids=[c[0] or "empty" for c in CASES])
def test_bad_override_names_the_key(item, needle):
    with pytest.raises(ScenarioError) as info:
        load_scenario("default", [item])
    assert needle in str(info.value), str(info.value)


def test_yaml_1_2_numbers_in_overrides_are_numbers():
    # PyYAML reads 1e-3 as text (YAML 1.1); posmoor reads it as the number an engineer means
    sc = load_scenario("default", ["dt=1e-1", "duration=2E3", "output.interval=null"])
    assert sc.dt == 0.1 and sc.duration == 2000.0
