"""Scenarios for the observer tests: the default rig on the thesis's linear mooring slot."""

from __future__ import annotations

import posmoor
from posmoor.scenario.models import Scenario
from posmoor.simulation.scaling import scale_scenario

LINEAR = {"type": "linear", "natural_periods": {"surge": 166.4, "sway": 157.6, "yaw": 139.2}}


def linear_default(**changes) -> Scenario:
    """The default scenario on the linear mooring slot (thesis Table 4.3 x 10), with changes.

    ``changes`` are nested dicts merged into the scenario dump (``waves={"spectrum": "none"}``).
    """
    d = posmoor.load_scenario("default").model_dump()
    d["mooring"] = dict(LINEAR)
    for k, v in changes.items():
        if isinstance(v, dict) and isinstance(d.get(k), dict):
            d[k].update(v)
        else:
            d[k] = v
    return Scenario.model_validate(d)


def calm(**changes) -> Scenario:
    """No waves, wind or current (a noise-free linear plant at rest)."""
    base = {"waves": {"spectrum": "none"}, "wind": {"speed": 0.0}, "current": {"speed": 0.0}}
    for k, v in changes.items():
        if isinstance(v, dict) and k in base:
            base[k].update(v)
        else:
            base[k] = v
    return linear_default(**base)


def model_tank(duration: float = 200.0) -> Scenario:
    """The 1:100 scaled default (thesis Table B.2 sea: Hs 0.06 m, Tp 1.25 s, no wind/current)."""
    sc = scale_scenario(linear_default(), 0.01)
    d = sc.model_dump()
    d["waves"].update(hs=0.06, tp=1.25, omega_min=None, omega_max=None)
    d["wind"]["speed"] = 0.0
    d["current"]["speed"] = 0.0
    d["duration"] = duration
    return Scenario.model_validate(d)
