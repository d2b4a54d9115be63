"""Bad control input is refused at the boundary with the field, the value and the rule."""

import pytest
from pydantic import ValidationError

from posmoor.control.blocks import PositionMooringController, build_blocks, design_control
from posmoor.control.config import (
    AxisPeriods,
    ControlConfig,
    PIDConfig,
    RawPIDGains,
    ReferenceAxis,
    ReferenceConfig,
    RPDConfig,
)
from posmoor.scenario.loader import ScenarioError, load_scenario
from posmoor.signals import WiringError, wire
from posmoor.simulation.assembly import providers
from posmoor.simulation.engine import build_plant
from posmoor.simulation.plant import PLANT_INPUTS, plant_signals

LINEAR = [
    "waves.spectrum=none",
    "mooring.type=linear",
    "mooring.layout=null",
    "mooring.natural_periods={surge: 166.4, sway: 157.6, yaw: 139.2}",
]


@pytest.fixture(scope="module")
def moored():
    sc = load_scenario("default", LINEAR)
    return sc, build_plant(sc, 1)


def test_negative_raw_gains_are_refused():
    with pytest.raises(
        ValidationError,
        match=r"control.pid.gains.kd = .*sway entry -1.0 is "
        r"negative",
    ):
        RawPIDGains(kp=[1e5, 1e5, 1e8], kd=[1e7, -1.0, 1e9])


def test_rpd_without_a_rate_source_is_refused():
    with pytest.raises(ValidationError, match="control.rpd.rate_source: mode 'pid\\+rpd' needs"):
        ControlConfig(mode="pid+rpd")
    ControlConfig(mode="pid+rpd", rpd=RPDConfig(rate_source="gyro"))


def test_rpd_rate_source_without_a_producer_is_refused_before_t0(moored):
    sc, plant = moored
    cfg = ControlConfig(
        mode="pid+rpd", feedback="true-state", rpd=RPDConfig(rate_source="observer")
    )
    ctl = PositionMooringController(design_control(cfg, sc, plant))
    assert set(ctl.inputs) >= {"eta", "nu", "nu_hat"}  # true feedback, observer rates
    with pytest.raises(WiringError, match=r"block 'controller' reads 'nu_hat', but no block"):
        wire([ctl], plant_signals(plant), PLANT_INPUTS, providers())


def test_reference_faster_than_the_closed_loop_is_refused():
    with pytest.raises(
        ValidationError,
        match=r"control.reference.sway.period = 50.0 s is "
        r"shorter than the closed-loop period",
    ):
        ControlConfig(mode="pid", reference=ReferenceConfig(sway=ReferenceAxis(period=50.0)))


def test_reference_much_slower_than_the_mooring_is_refused(moored):
    sc, plant = moored
    slow = ReferenceConfig(surge=ReferenceAxis(period=1500.0, filter_time=100.0))
    with pytest.raises(
        ScenarioError,
        match=r"control.reference.surge: period 1500.0 s .* more "
        r"than max_period_ratio = 10.0 times the longest "
        r"moored period 166 s",
    ):
        design_control(ControlConfig(mode="pid", reference=slow), sc, plant)
    ok = slow.model_copy(update={"max_period_ratio": 20.0})
    design_control(ControlConfig(mode="pid", reference=ok), sc, plant)


def test_pid_softer_than_the_mooring_and_dp_with_lines_are_refused(moored):
    sc, plant = moored
    slow = PIDConfig(surge=AxisPeriods(period=180.0))
    ref = ReferenceConfig(surge=ReferenceAxis(period=200.0))
    with pytest.raises(
        ScenarioError,
        match=r"control.pid.surge.period = 180.0 s is longer than "
        r"the moored surge period 16[0-9].[0-9] s",
    ):
        design_control(ControlConfig(mode="pid", pid=slow, reference=ref), sc, plant)
    with pytest.raises(ScenarioError, match="control.mode = 'dp' .* needs mooring.type = none"):
        design_control(ControlConfig(mode="dp"), sc, plant)


def test_rpd_gain_of_the_destabilising_sign_needs_an_explicit_yes(moored):
    sc, plant = moored
    bad = RPDConfig(rate_source="true", d_yp=-1e8)
    with pytest.raises(
        ScenarioError,
        match=r"control.rpd.d_yp = -1e\+08 N s/rad removes roll "
        r"damping for thrusters at l_z = 23 m",
    ):
        design_control(ControlConfig(mode="pid+rpd", rpd=bad), sc, plant)
    ok = bad.model_copy(update={"allow_destabilising": True})
    d = design_control(ControlConfig(mode="pid+rpd", rpd=ok), sc, plant)
    assert d.D_rpd[1, 0] == -1e8 and d.D_rpd[0, 1] < 0.0


def test_passive_builds_nothing_and_pid_builds_reference_then_controller(moored):
    sc, plant = moored
    assert build_blocks(ControlConfig(), sc, plant) == []
    blocks = build_blocks(ControlConfig(mode="pid"), sc, plant)
    assert [b.name for b in blocks] == ["reference_model", "controller"]
    # unknown keys are refused (extra = forbid)
    with pytest.raises(ValidationError, match="extra"):
        ControlConfig(mode="pid", gain=3)
