"""The wiring step (issue 10): a bad block diagram is refused before t = 0, with the message
naming the block, the signal and what could provide it; the bus holds one array per signal."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import posmoor
from posmoor.errors import ScenarioError
from posmoor.signals import (
    U_LOAD6,
    U_POS6,
    Bus,
    Port,
    Signal,
    WiringError,
    open_bus,
    signal_table,
    wire,
)
from posmoor.simulation.engine import Simulation

DATA = Path(__file__).parent / "data"
CALM = ["waves.spectrum=none", "wind.speed=0", "current.speed=0", "duration=20"]


class _Block:
    """A do-nothing block with declared ports (the diagram is what is tested)."""

    sample_time = 1.0

    def __init__(self, name, inputs=None, outputs=None):
        self.name = name
        self.inputs = dict(inputs or {})
        self.outputs = dict(outputs or {})
        self.calls = 0

    def reset(self, t0, bus):
        for n in self.outputs:
            bus[n] = np.zeros(self.outputs[n].shape)

    def update(self, t, bus):
        self.calls += 1


def _sig(shape=(6,), units=U_LOAD6):
    return Signal(shape, ("dof",), units, "test signal")


PLANT = {"eta": _sig(units=U_POS6)}


def test_input_without_producer_names_the_block_the_signal_and_the_providers():
    ctl = _Block("controller", {"eta_hat": Port((6,), U_POS6)})
    with pytest.raises(WiringError) as err:
        wire([ctl], PLANT, providers={"eta_hat": "an observer (observer.kind: passive)"})
    msg = str(err.value)
    assert "block 'controller' reads 'eta_hat', but no block produces it" in msg
    assert "could be provided by an observer (observer.kind: passive)" in msg


def test_misspelt_signal_gets_a_did_you_mean():
    prod = _Block("allocation", outputs={"allocation_residual": _sig()})
    ctl = _Block("controller", {"allocation_residul": Port((6,), U_LOAD6)})
    with pytest.raises(WiringError, match=r"did you mean 'allocation_residual'\?"):
        wire([prod, ctl], PLANT)
    # on the bus itself too: an undeclared name is refused, never created
    bus = wire([prod], PLANT).bus
    with pytest.raises(KeyError, match=r"did you mean 'allocation_residual'"):
        bus["allocation_residul"] = np.zeros(6)


def test_units_shapes_and_second_producers_are_refused():
    a = _Block("a", outputs={"tau_demand": _sig()})
    with pytest.raises(WiringError, match=r"reads 'tau_demand' in units 'N'.*writes it in"):
        wire([a, _Block("b", {"tau_demand": Port((6,), "N")})], PLANT)
    with pytest.raises(WiringError, match=r"reads 'tau_demand' with shape \(3,\)"):
        wire([a, _Block("b", {"tau_demand": Port((3,), U_LOAD6)})], PLANT)
    with pytest.raises(WiringError, match=r"'tau_demand' has two producers: block 'a' and"):
        wire([a, _Block("c", outputs={"tau_demand": _sig()})], PLANT)


def test_algebraic_loop_is_refused_unless_a_declared_delay_breaks_it():
    ctl = _Block(
        "controller",
        {"allocation_residual": Port((6,), U_LOAD6)},
        {"tau_demand": _sig()},
    )
    alloc = _Block(
        "allocation", {"tau_demand": Port((6,), U_LOAD6)}, {"allocation_residual": _sig()}
    )
    with pytest.raises(WiringError, match=r"algebraic loop between blocks 'controller', "):
        wire([ctl, alloc], PLANT)
    # the residual used one sample late: the loop is broken, the controller runs first
    ctl.inputs["allocation_residual"] = Port((6,), U_LOAD6, delayed=True)
    w = wire([alloc, ctl], PLANT)
    assert [b.name for b in w.order] == ["controller", "allocation"]
    assert "allocation (delayed)" not in signal_table(w)
    assert "controller (delayed)" in signal_table(w)


def test_optional_input_reads_its_default_and_is_not_on_the_bus():
    obs = _Block("observer", {"tau_thrusters": Port((6,), U_LOAD6, optional=True, default=0.0)})
    w = wire([obs], PLANT)
    assert w.defaults == {"tau_thrusters": ["observer"]}
    assert "tau_thrusters" not in w.bus
    np.testing.assert_array_equal(w.bus["tau_thrusters"], np.zeros(6))
    with pytest.raises(ValueError):  # read-only: nobody may write a signal it did not declare
        w.bus["tau_thrusters"][0] = 1.0


def test_bus_arrays_are_preallocated_and_written_in_place():
    bus = Bus({"x": _sig()})
    a = bus["x"]
    assert np.all(np.isnan(a))
    bus["x"] = np.arange(6.0)
    assert bus["x"] is a and a[5] == 5.0


def test_controller_without_observer_or_true_state_feedback_is_refused_before_t0():
    sc = posmoor.load_scenario("storm-reliability", CALM + ["control.feedback=observer"])
    with pytest.raises(ScenarioError) as err:
        Simulation(sc)
    msg = str(err.value)
    assert "blocks 'reference_model', 'controller' read 'eta_hat', but no block produces" in msg
    assert "block 'controller' reads 'nu_hat', but no block produces it" in msg
    assert "observer.kind: passive or ekf" in msg and "control.feedback: true-state" in msg
    # said explicitly, the true state is fed back
    sim = Simulation(posmoor.load_scenario("storm-reliability", CALM))
    ctl = next(b for b in sim.blocks if b.name == "controller")
    assert sim.wiring.producers["eta"] == "plant" and "eta" in ctl.inputs
    assert sc.control.feedback == "observer"


def test_scenario_blocks_are_wired_in_the_order_of_the_diagram():
    sim = Simulation(posmoor.load_scenario("thesis-study", CALM))
    names = [b.name for b in sim.blocks]
    assert names.index("passive_observer") < names.index("controller")
    assert names.index("controller") < names.index("allocation") < names.index("thrusters")
    w = sim.wiring
    assert w.producers["eta_hat"] == "passive_observer"
    assert w.producers["tau_demand"] == "controller"
    assert w.producers["tau_thrusters"] == "thrusters"
    # the residual and the thrust are read one sample late by the controller and observer
    assert sim.blocks[names.index("controller")].inputs["allocation_residual"].delayed
    assert sim.blocks[names.index("passive_observer")].inputs["tau_thrusters"].delayed


def test_open_bus_declares_the_outside_inputs():
    blk = _Block("sensor", {"eta": Port((6,), U_POS6), "y_wind": Port((2,), "x", optional=True)})
    bus = open_bus([blk], eta=np.ones(6))
    assert "eta" in bus and "y_wind" not in bus
    np.testing.assert_array_equal(bus["eta"], np.ones(6))


def test_a_user_rig_gets_its_own_thrust_capacity_and_rpd_moment_arms():
    from posmoor.control.rpd import deep_thruster_map
    from posmoor.thrusters.rig import thrust_capacity, thruster_depth, vessel_thrusters
    from posmoor.vessel.io import load_vessel

    path = DATA / "four-azimuth-rig.yaml"
    v = load_vessel(str(path))
    th = vessel_thrusters(v)
    assert len(th) == 4 and thruster_depth(th) == 15.0
    f, n = thrust_capacity(th)
    assert f == pytest.approx(4 * 300e3) and n == pytest.approx(4 * 300e3 * 50.0)
    # in a scenario: the PID's roll/pitch arms and the backstepping capacity are the rig's
    base = [f"vessel={path}", "control.feedback=true-state"] + CALM
    sim = Simulation(posmoor.load_scenario("storm-reliability", base))
    ctl = next(b for b in sim.blocks if b.name == "controller")
    assert ctl.design.l_z == 15.0
    np.testing.assert_allclose(ctl.B, deep_thruster_map(15.0))
    assert ctl.B[3, 1] == -15.0 and ctl.B[4, 0] == 15.0  # sway -> roll, surge -> pitch
    bs = Simulation(
        posmoor.load_scenario("storm-reliability", base + ["control.mode=backstepping"])
    )
    law = next(b for b in bs.blocks if b.name == "backstepping")
    assert (law.max_force, law.max_moment) == pytest.approx((f, n))
    np.testing.assert_allclose(law.B6, deep_thruster_map(15.0))
    # and the CyberRig I's own numbers differ
    cr = vessel_thrusters(load_vessel("cyberrig1"))
    assert thruster_depth(cr) == 23.0 and thrust_capacity(cr)[0] > 3 * f
