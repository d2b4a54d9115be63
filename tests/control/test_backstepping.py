"""Backstepping law with a reliability barrier (thesis eq. 3.53-3.54, errata 22) in the loop."""

from __future__ import annotations

import warnings

import numpy as np
import pytest
from pydantic import ValidationError

import posmoor
from posmoor.control.backstepping import (
    BacksteppingBlock,
    BacksteppingConfig,
    barrier,
    lyapunov_along,
    ramp,
    saturate,
    validate,
)
from posmoor.control.backstepping import thrust_capacity as cyberrig1_capacity
from posmoor.guidance.setpoint_chasing import quasi_static_indices
from posmoor.signals import U_LOAD6, U_POS6, Port, Signal, open_bus
from posmoor.simulation.engine import Simulation
from posmoor.thrusters.rig import thrust_capacity, vessel_thrusters
from posmoor.vessel.io import load_vessel
from posmoor.vessel.kinematics import Rpsi

QS = ["mooring={type: quasi-static, layout: north-sea}"]
CALM = ["waves.spectrum=none", "wind.speed=0", "current.speed=0"]
COV = 0.1  # breaking strength CoV of the tests [-]


class _PushActuator:
    """Ideal actuator plus a constant NED environmental push: tau = tau_demand + R^T f_env."""

    name = "push_actuator"

    def __init__(self, push, sample_time=1.0):
        self.push = np.asarray(push, dtype=float)
        self.sample_time = sample_time
        self.inputs = {"eta": Port((6,), U_POS6), "tau_demand": Port((6,), U_LOAD6)}
        self.outputs = {
            "tau_applied": Signal((6,), ("dof",), U_LOAD6, "applied load"),
            "tau_thrusters": Signal((6,), ("dof",), U_LOAD6, "applied load", record=False),
        }

    def reset(self, t0, bus):
        bus["tau_thrusters"] = np.zeros(6)

    def update(self, t, bus):
        tau = bus["tau_demand"].copy()
        tau[[0, 1, 5]] += Rpsi(float(bus["eta"][5])).T @ self.push
        bus["tau_thrusters"] = tau
        bus["tau_applied"] = tau


def _scenario(duration):
    return posmoor.load_scenario(
        "default", QS + CALM + [f"duration={duration}", "dt=0.5", "output.interval=2.0"]
    )


def _indices(ds, system):
    """Reliability index of every line from the simulated (true) fairlead tensions."""
    t = ds.line_tension_fairlead.values
    return (system.mbl - t) / (COV * system.mbl)


def test_ramp_and_barrier_shapes():
    m = np.linspace(-0.5, 4.0, 901)
    f = np.array([ramp(x, 1.0, 3.0) for x in m])
    assert np.all((f >= 0.0) & (f <= 1.0)) and np.all(np.diff(f) <= 0.0)
    assert ramp(1.0, 1.0, 3.0) == 1.0 and ramp(3.0, 1.0, 3.0) == 0.0
    # C^1 at both ends: one-sided slopes vanish
    h = 1e-6
    assert abs(ramp(1.0 + h, 1.0, 3.0) - 1.0) / h < 1e-5
    assert ramp(3.0 - h, 1.0, 3.0) / h < 1e-5
    b, db = barrier(np.array([0.01, 0.5, 1.0 - 1e-9, 1.0, 2.0, np.nan]), 1.0)
    assert b[0] > 3.0 and b[1] > 0.0 and np.all(b[3:] == 0.0)
    assert abs(b[2]) < 1e-12 and abs(db[2]) < 1e-6  # C^1 at m_on
    assert db[0] < db[1] < 0.0  # pushes harder the closer the threshold


def test_barrier_holds_the_threshold_and_lyapunov_function_decreases():
    # Operator setpoint 30 m south and a 3 MN push south: at the setpoint the windward lines
    # would be below the threshold, so the barrier must stop the rig short of it.
    threshold, setpoint, push = 7.0, np.array([-30.0, 0.0, 0.0]), np.array([-3e6, 0.0, 0.0])
    sc = _scenario(1200)
    sim = Simulation(sc, blocks=[])
    system = sim.plant.mooring_system
    d_sp = np.nanmin(quasi_static_indices(system, setpoint, COV))
    assert d_sp < threshold - 0.5
    # ramp fully on over the whole run (the Lyapunov argument's region), bias unknown; the
    # capacity lifted: the decrease of V is the claim of the unsaturated law (the 30-m step
    # of the setpoint asks for 8-10 MN in the first 30 s, twice the azimuths' 4.07 MN)
    cfg = BacksteppingConfig(
        threshold=threshold,
        mbl_cov=COV,
        setpoint=list(setpoint[:2]),
        ramp_full=2.0,
        ramp_off=3.0,
        sample_time=1.0,
        max_thrust=1e9,
        max_yaw_moment=1e12,
    )
    bs = _block(cfg, sim)
    ds = Simulation(sc, blocks=[bs, _PushActuator(push)]).run().dataset
    assert np.all(ds.backstepping_ramp.values == 1.0)
    delta = _indices(ds, system)
    print(
        f"smallest index over the run {delta.min():.3f} (threshold {threshold}); "
        f"at the setpoint {d_sp:.3f}; final x {ds.eta.values[-1, 0]:.2f} m"
    )
    assert delta.min() > threshold
    assert ds.reliability_margin.values.min() > 0.0
    # the rig stopped short of the setpoint, where the barrier balances the setpoint's pull
    x_end = ds.eta.values[-1, 0]
    assert -30.0 + 5.0 < x_end < -10.0
    # V with the bias-error term (the true push is known here) along the trajectory
    V = lyapunov_along(bs, ds.eta.values, ds.nu.values, setpoint, ds.bias_estimate.values, push)
    dV = np.diff(V)
    print(f"V from {V[0]:.4g} J to {V[-1]:.4g} J; largest rise {dV.max() / V[0]:.2e} of V0")
    assert V[-1] < 0.05 * V[0]
    assert dV.max() <= 1e-6 * V[0]
    # the estimate of the environmental push approaches the true one (slowly: bias_gain 0.1
    # puts the adaptation a decade below the loop, like an integral action)
    err = np.abs(ds.bias_estimate.values[:, 0] - push[0])
    assert err[-1] < 0.25 * abs(push[0]) and np.all(np.diff(err[len(err) // 4 :]) < 0.0)


def test_ramp_brings_the_law_in_from_passive_mooring():
    # Setpoint at the mooring centre, 4 MN push south: passively the rig drifts to where the
    # windward lines are below the threshold; the law must come in before that.
    threshold, push = 6.5, np.array([-5.5e6, 0.0, 0.0])
    sc = _scenario(1200)
    sim = Simulation(sc, blocks=[])
    system = sim.plant.mooring_system
    eta_passive = system.equilibrium(push)
    assert np.nanmin(quasi_static_indices(system, eta_passive, COV)) < threshold
    # the rig at rest has a margin of about 1.9: the law starts off (f = 0); the capacity
    # lifted (ideal actuator): the 5.5 MN push needs up to 16 MN when the law comes in, and
    # with the azimuths' 4.07 MN the rig is pushed to index 6.0 (see the saturation test)
    cfg = BacksteppingConfig(
        threshold=threshold,
        mbl_cov=COV,
        sample_time=1.0,
        barrier_margin=0.5,
        ramp_full=0.5,
        ramp_off=1.5,
        max_thrust=1e9,
        max_yaw_moment=1e12,
    )
    ds = Simulation(sc, blocks=[_block(cfg, sim), _PushActuator(push)]).run().dataset
    f = ds.backstepping_ramp.values
    delta = _indices(ds, system)
    print(
        f"passive index {np.nanmin(quasi_static_indices(system, eta_passive, COV)):.3f}; "
        f"ramp f from {f[0]:.2f} to {f[-1]:.2f} (max {f.max():.2f}); smallest index "
        f"{delta.min():.3f}; final x {ds.eta.values[-1, 0]:.2f} m (passive "
        f"{eta_passive[0]:.2f} m)"
    )
    assert f[0] == 0.0 and f.max() > 0.0 and np.all((f >= 0.0) & (f <= 1.0))
    assert delta.min() > threshold


def test_bad_input_is_rejected_with_the_field():
    with pytest.raises(ValidationError, match="ramp_full"):
        BacksteppingConfig(barrier_margin=2.0, ramp_full=1.0)
    with pytest.raises(ValidationError, match="ramp_off"):
        BacksteppingConfig(ramp_full=2.0, ramp_off=2.0)
    with pytest.raises(ValidationError, match="sway period 0.5 s"):
        BacksteppingConfig(periods=[100.0, 0.5, 100.0])
    with pytest.raises(ValidationError, match="damping_ratio"):
        BacksteppingConfig(damping_ratio=1.0)
    with pytest.raises(ValidationError, match="extra"):
        BacksteppingConfig(gain=1.0)
    with pytest.raises(ValidationError, match="finite"):
        BacksteppingConfig(threshold=float("nan"))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        with pytest.raises(
            ValueError,
            match=r"threshold = 9\.5: above the intact reliability "
            r"index 8\.\d+ .* allowed: threshold < 8\.\d+",
        ):
            _reset_block(BacksteppingConfig(threshold=9.5, mbl_cov=COV))
    with pytest.raises(ValueError, match="backstepping needs catenary lines"):
        BacksteppingBlock(BacksteppingConfig(), None, None)


def _block(cfg, sim):
    """The law on the scenario's lines and vessel, fed back the true state."""
    p = sim.plant
    return BacksteppingBlock(cfg, p.mooring_system, p.vessel, feedback="true-state")


def _reset_block(cfg, eta=None):
    """A block reset on a bus of the calm scenario's plant (no engine run)."""
    sim = Simulation(_scenario(10), blocks=[])
    e = np.zeros(6) if eta is None else np.asarray(eta, float)
    bs = _block(cfg, sim)
    sysm = sim.plant.mooring_system
    bus = open_bus(
        [bs],
        eta=e,
        nu=np.zeros(6),
        line_tension_allowance=np.zeros(sysm.n_lines),
        line_index_scale=COV * sysm.mbl,
    )
    bs.reset(0.0, bus)
    return bs, bus


def test_capacity_and_saturation():
    f, n = thrust_capacity(vessel_thrusters(load_vessel("cyberrig1")))
    # eight 4 MW azimuths, bollard pull about 509 kN each (Smogeli's KT0/KQ0, D 4 m)
    assert f == pytest.approx(4.07e6, rel=5e-3) and n == pytest.approx(2.82e8, rel=1e-2)
    with pytest.warns(DeprecationWarning, match="CyberRig I"):
        f_old, n_old = cyberrig1_capacity()
        f50, _ = cyberrig1_capacity(50.0)
    assert (f_old, n_old) == (f, n)
    assert f50 == pytest.approx(f / 50.0**3)
    t = saturate([3e6, 4e6, 5e8], 2.5e6, 1e8)
    np.testing.assert_allclose(t, [1.5e6, 2e6, 1e8])  # direction kept, yaw clipped
    np.testing.assert_allclose(saturate([1e5, 0.0, -1.0], 2.5e6, 1e8), [1e5, 0.0, -1.0])


def test_allowance_jump_is_blended_and_demand_stays_within_capacity():
    # finding 2: the chasing block's allowance jumps at an update so that the margin drops
    # from about 3 to below zero with no change in tension; the law blends it in over one
    # update interval and its demand never exceeds the thrust capacity
    cfg = BacksteppingConfig(threshold=3.0, mbl_cov=COV, bias_gain=0.0)
    bs, bus = _reset_block(cfg, eta=[-20.0, 0, 0, 0, 0, 0])
    sysm = bs.system
    n = sysm.n_lines
    scale = COV * sysm.mbl
    t0 = np.array([x.t_fair for x in sysm.line_states(bus["eta"], sysm.active)])
    m_tension = (sysm.mbl - t0) / scale - 3.0
    d_lo = np.clip((m_tension - 3.1) * scale, 0.0, None)  # margin 3.1 on the worst line
    d_hi = np.clip((m_tension + 0.2) * scale, 0.0, None)  # margin -0.2: violated
    bus["line_tension_allowance"], bus["line_index_scale"] = d_lo, scale
    margins, demand = [], []
    for k in range(130):
        if k == 10:
            bus["line_tension_allowance"] = d_hi  # the jump at a chasing update
        bs.update(float(k), bus)
        margins.append(float(bus["reliability_margin"]))
        demand.append(bus["tau_demand"][[0, 1, 5]].copy())
    margins, demand = np.array(margins), np.array(demand)
    print(f"margin {margins[9]:.3f} -> {margins[11]:.3f} -> {margins[-1]:.3f}")
    assert margins[9] == pytest.approx(3.1, abs=1e-6)
    # rate-limited: one sample moves the margin by 1/60 of the jump, continuous in time
    assert np.max(np.abs(np.diff(margins))) <= 3.3 / 60.0 + 1e-6
    assert margins[69] == pytest.approx(-0.2, abs=1e-6) and margins[-1] == margins[69]
    f_cap, n_cap = bs.max_force, bs.max_moment
    assert np.all(np.hypot(demand[:, 0], demand[:, 1]) <= f_cap * (1 + 1e-12))
    assert np.all(np.abs(demand[:, 2]) <= n_cap * (1 + 1e-12))
    assert np.all(np.isfinite(demand))
    assert len(d_lo) == n


def test_bias_adapts_only_fully_on_and_stays_in_its_box():
    # finding 3: no adaptation while 0 < f < 1; at f = 1 the estimate is projected onto
    # |b_X|, |b_Y| <= bias_limit
    cfg = BacksteppingConfig(
        threshold=3.0, mbl_cov=COV, bias_gain=10.0, bias_limit=1e6, setpoint=[20.0, 0.0]
    )
    bs, bus = _reset_block(cfg)
    sysm = bs.system
    scale = COV * sysm.mbl
    t0 = np.array([x.t_fair for x in sysm.line_states(bus["eta"], sysm.active)])
    m_tension = (sysm.mbl - t0) / scale - 3.0
    bus["line_index_scale"] = scale
    # smallest margin 2: 0 < f < 1, the rig moving, 20 m from its setpoint
    bus["line_tension_allowance"] = np.clip((m_tension - 2.0) * scale, 0.0, None)
    bus["nu"] = np.array([0.5, 0.0, 0, 0, 0, 0.0])
    for k in range(30):
        bs.update(float(k), bus)
    assert 0.0 < bus["backstepping_ramp"] < 1.0
    np.testing.assert_array_equal(bus["bias_estimate"], np.zeros(3))
    # fully on (smallest margin 0.9): adaptation, bounded by the box
    bus["line_tension_allowance"] = np.clip((m_tension - 0.9) * scale, 0.0, None)
    for k in range(30, 400):
        bs.update(float(k), bus)
    assert bus["backstepping_ramp"] == 1.0
    b = bus["bias_estimate"]
    print(f"bias estimate {b}")
    assert np.all(np.abs(b[:2]) <= 1e6) and np.max(np.abs(b[:2])) == pytest.approx(1e6)


def test_validate_against_the_scenario():
    sc = _scenario(10)
    validate(BacksteppingConfig(), sc)
    with pytest.raises(ValueError, match=r"backstepping.sample_time = 0.3 s .* dt = 0.5 s"):
        validate(BacksteppingConfig(sample_time=0.3), sc)
    with pytest.raises(ValueError, match=r"stats_blend_time = 0.5 s .* sample_time = 1.0"):
        validate(BacksteppingConfig(stats_blend_time=0.5), sc)
