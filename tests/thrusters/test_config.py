"""Thruster configuration (pydantic) and the vessel's thruster data: validation with field
names and ranges, the generated vessel files, Froude scaling of the thruster data."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest
from pydantic import BaseModel

from posmoor.thrusters.azimuth import (
    ThrusterBank,
    cyberrig1_thrusters,
    scale_thruster_data,
)
from posmoor.thrusters.config import (
    ThrustersConfig,
    resolve_thrusters,
    scale_thrusters_config,
    thrusters_from_extras,
)
from posmoor.vessel.io import load_vessel
from posmoor.vessel.scaling import scale_vessel

VESSEL = load_vessel("cyberrig1")


def _walk(model: type[BaseModel], prefix: str = ""):
    for name, f in model.model_fields.items():
        yield prefix + name, f
        ann = f.annotation
        for sub in getattr(ann, "__args__", ()) + (ann,):
            if isinstance(sub, type) and issubclass(sub, BaseModel):
                yield from _walk(sub, prefix + name + ".")


def test_every_field_has_a_description_and_numbers_have_units_and_ranges() -> None:
    for name, f in _walk(ThrustersConfig):
        assert f.description, name
        ann = str(f.annotation)
        if ("float" in ann or "int" in ann) and "list" not in ann and "Literal" not in ann:
            assert "[" in f.description, (name, "unit in brackets")
            bounds = [m for m in f.metadata if hasattr(m, "ge") or hasattr(m, "gt")]
            upper = [m for m in f.metadata if hasattr(m, "le") or hasattr(m, "lt")]
            assert bounds and upper, (name, "range")
    assert ThrustersConfig.model_config["extra"] == "forbid"
    assert ThrustersConfig.model_config["allow_inf_nan"] is False


@pytest.mark.parametrize(
    "data, words",
    [
        ({"methd": "qp"}, ["methd", "Extra inputs are not permitted"]),
        ({"method": "lsq"}, ["method", "pseudo-inverse", "qp"]),
        ({"dofs": 4}, ["dofs", "3", "5"]),
        ({"allocation_sample_time": 0.0}, ["allocation_sample_time", "greater than 0"]),
        ({"thruster_sample_time": float("inf")}, ["thruster_sample_time", "finite"]),
        ({"demand": [1e6, 0, 0]}, ["demand", "at least 6"]),
        ({"weights": [1.0, -1.0]}, ["weights.1", "greater than 0"]),
        (
            {"failures": [{"thruster": 0, "time": 1.0, "mode": "stopped"}]},
            ["failures.0.thruster", "greater than or equal to 1", "0"],
        ),
        (
            {"failures": [{"thruster": 2, "time": 1.0, "mode": "thrust_loss"}]},
            ["thruster 2", "fraction in [0, 1]"],
        ),
        (
            {"failures": [{"thruster": 2, "time": 1.0, "mode": "thrust_loss", "fraction": 1.5}]},
            ["fraction", "less than or equal to 1", "1.5"],
        ),
        (
            {"forbidden_sectors": [{"thruster": 1, "start_deg": 10.0, "end_deg": 10.0}]},
            ["forbidden_sectors", "length 0", "(0, 360)"],
        ),
    ],
)
def test_bad_configuration_names_field_value_and_range(data: dict, words: list[str]) -> None:
    with pytest.raises(ValueError) as e:
        ThrustersConfig.model_validate(data)
    for w in words:
        assert w in str(e.value), (w, str(e.value))


@pytest.mark.parametrize(
    "data, words",
    [
        (
            {"failures": [{"thruster": 9, "time": 1.0, "mode": "stopped"}]},
            ["thrusters.failures[0].thruster = 9", "allowed: 1..8"],
        ),
        (
            {"forbidden_sectors": [{"thruster": 12, "start_deg": 30, "end_deg": 60}]},
            ["thrusters.forbidden_sectors[0].thruster = 12", "1..8"],
        ),
        # thruster 2 is installed at 90 deg
        (
            {"forbidden_sectors": [{"thruster": 2, "start_deg": 60, "end_deg": 120}]},
            ["forbidden_sectors[0] = (60.0, 120.0) deg", "thruster 2", "90 deg"],
        ),
        ({"weights": [1.0] * 7}, ["thrusters.weights has 7 values", "allowed: 8"]),
    ],
)
def test_configuration_checked_against_the_vessels_thrusters(data, words) -> None:
    with pytest.raises(ValueError) as e:
        resolve_thrusters(ThrustersConfig.model_validate(data), VESSEL)
    for w in words:
        assert w in str(e.value), (w, str(e.value))


def _extras(**change) -> dict:
    th = dict(VESSEL.extras["thrusters"])
    th["units"] = [dict(u) for u in th["units"]]
    th.update(change)
    return {"thrusters": th}


def test_bad_vessel_thruster_data_names_field_value_and_range() -> None:
    ex = _extras()
    ex["thrusters"]["units"][3]["position"] = list(ex["thrusters"]["units"][2]["position"])
    with pytest.raises(ValueError, match=r"thrusters 3 and 4 are at the same place"):
        thrusters_from_extras(ex)
    ex = _extras()
    ex["thrusters"]["units"][1]["max_thrust"] = -5.0
    with pytest.raises(ValueError, match=r"units\[1\] \(thruster 2\).*max_thrust = -5.0.*>= 0"):
        thrusters_from_extras(ex)
    with pytest.raises(ValueError, match=r"extras.thrusters.units = \[\].*at least one"):
        thrusters_from_extras(_extras(units=[]))
    with pytest.raises(ValueError, match=r"unknown keys \['diametre'\]"):
        thrusters_from_extras(_extras(unit={"diametre": 4.0}))
    with pytest.raises(ValueError, match=r"extras.thrusters = None.*no thruster data"):
        thrusters_from_extras({})


@pytest.mark.parametrize("name", ["cyberrig1", "cyberrig1-thesis"])
def test_vessel_files_carry_the_appendix_d_thrusters(name: str) -> None:
    v = load_vessel(name)
    th, scale = thrusters_from_extras(v.extras)
    assert scale == 1.0 and "source" in v.extras["thrusters"]
    # the file is the code's (to the 12 significant digits make_vessels writes)
    for a, b in zip(th, cyberrig1_thrusters(), strict=True):
        for key, val in a.__dict__.items():
            ref = b.__dict__[key]
            assert val == ref or val == pytest.approx(ref, rel=1e-11), key
    assert all(t.position[2] == 23.0 for t in th)  # 23 m below the waterline, errata 23
    assert th[0].thrust_capacity == pytest.approx(509e3, rel=2e-3)


def test_froude_scaled_thruster_data() -> None:
    full = cyberrig1_thrusters()[1]
    lam, rr = 0.01, 1000.0 / 1025.0
    m = scale_thruster_data(full, lam, 1000.0)
    assert m.position == pytest.approx([0.52, 0.45, 0.23])
    assert m.diameter == pytest.approx(0.04)
    assert m.thrust_capacity == pytest.approx(full.thrust_capacity * rr * lam**3, rel=1e-12)
    assert m.speed_limit_forward == pytest.approx(full.speed_limit_forward / lam**0.5)
    assert m.max_power == pytest.approx(full.max_power * rr * lam**3.5)
    assert m.azimuth_rate == pytest.approx(full.azimuth_rate * 10.0)
    assert m.alpha0 == full.alpha0 and m.kt_forward == full.kt_forward
    back = scale_thruster_data(m, 1 / lam, 1025.0)
    for a, b in zip(back.__dict__.values(), full.__dict__.values(), strict=True):
        np.testing.assert_allclose(a if a is not None else 0, b if b is not None else 0, rtol=1e-12)


def test_resolve_scales_to_the_vessel_scale_and_adds_sectors() -> None:
    model = scale_vessel(VESSEL, 0.01, 1000.0)  # extras are copied unscaled
    cfg = ThrustersConfig(forbidden_sectors=[{"thruster": 1, "start_deg": 30, "end_deg": 150}])
    th = resolve_thrusters(cfg, model)
    full = cyberrig1_thrusters()
    assert th[0].position == pytest.approx(tuple(0.01 * p for p in full[0].position))
    assert th[0].rho == 1000.0
    assert len(th[0].forbidden_sectors) == 1
    assert th[0].forbidden_sectors[0] == pytest.approx((math.radians(30), math.radians(150)))
    assert th[1].forbidden_sectors == ()


def test_scaled_bank_is_froude_similar() -> None:
    """A 1:100 bank driven by the scaled command answers with the scaled thrust, at the
    scaled times (the block scales the speed-loop bandwidths with sqrt(scale))."""
    from posmoor.thrusters.blocks import ThrusterBlock

    full = [replace(t, forbidden_sectors=()) for t in cyberrig1_thrusters()[:2]]
    lam, rr = 0.01, 1000.0 / 1025.0
    model = [scale_thruster_data(t, lam, 1000.0) for t in full]
    cfg = ThrustersConfig()
    banks: list[ThrusterBank] = [
        ThrusterBlock(cfg, full, 1.0)._make_bank(),
        ThrusterBlock(cfg, model, 100.0)._make_bank(),
    ]
    cmd = np.array([3e5, -2e5])
    for _ in range(40):
        a = banks[0].step(0.2, cmd, [0.3, 2.0])
        b = banks[1].step(0.02, cmd * rr * lam**3, [0.3, 2.0])
        np.testing.assert_allclose(b.thrust, a.thrust * rr * lam**3, rtol=1e-9, atol=1e-12)
        np.testing.assert_allclose(b.alpha, a.alpha, rtol=0, atol=1e-12)


def test_config_scaling_round_trip() -> None:
    cfg = ThrustersConfig(
        demand=[1e6, 2e5, 0, 0, 0, 3e7],
        demand_start=100.0,
        failures=[{"thruster": 1, "time": 500.0, "mode": "stopped", "detection_delay": 2.0}],
    )
    m = scale_thrusters_config(cfg, 0.01, 1000.0 / 1025.0)
    assert m.allocation_sample_time == pytest.approx(0.1)
    assert m.failures[0].time == pytest.approx(50.0)
    assert m.demand[0] == pytest.approx(1e6 * 1e-6 * 1000 / 1025)
    assert m.demand[5] == pytest.approx(3e7 * 1e-8 * 1000 / 1025)
    back = scale_thrusters_config(m, 100.0, 1025.0 / 1000.0)
    assert back.demand == pytest.approx(cfg.demand, rel=1e-12)
    assert back.failures[0].time == pytest.approx(500.0, rel=1e-12)
    assert back.allocation_sample_time == pytest.approx(1.0, rel=1e-12)
