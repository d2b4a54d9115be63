"""Optimal setpoint chasing (thesis eq. 3.45-3.50, errata 21) on the north-sea spread."""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest
from pydantic import ValidationError

import posmoor
from posmoor.guidance.setpoint_chasing import (
    SetpointChasingBlock,
    SetpointChasingConfig,
    chasing_objective,
    check_threshold,
    check_window,
    linearise_reliability,
    numerical_optimum,
    optimal_increment,
    polar_optimum,
    quasi_static_indices,
    steady_position,
    validate,
)
from posmoor.mooring.layouts import load_layout
from posmoor.signals import U_LOAD6, U_POS3, U_POS6, U_VEL6, Port, Signal, open_bus
from posmoor.simulation.engine import Simulation
from posmoor.vessel.kinematics import Rpsi

COV = 0.1  # breaking strength CoV [-]
ALLOW = 1.0e6  # dynamic part of the storm extreme, D_i = k sigma [N]
S_EX = 2.0e5  # scatter of the storm extreme [N]
F_ENV = np.array([-3.0e6, -1.0e6, 0.0])  # mean environmental load, NED [N, N, N m]


@pytest.fixture(scope="module")
def system():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return load_layout("north-sea")


@pytest.fixture(scope="module")
def kc(system):
    """A proportional positioning loop with half the mooring's stiffness. [N/m, N m/rad]"""
    return 0.5 * np.diag(system.stiffness()[np.ix_([0, 1, 5], [0, 1, 5])])


def _target(system):
    return float(np.nanmax(quasi_static_indices(system, np.zeros(3), COV, ALLOW, S_EX)))


@pytest.mark.parametrize("yaw", [False, True])
def test_closed_form_optimum_equals_numerical_optimum(system, kc, yaw):
    z0 = steady_position(system, F_ENV, np.zeros(3), kc)  # fixed setpoint at the centre
    lin = linearise_reliability(system, z0, COV, ALLOW, S_EX, yaw=yaw)
    obj = chasing_objective(lin, target=_target(system))
    dz = obj.stationary_point()
    dz_num = numerical_optimum(obj)
    print(f"yaw={yaw}: closed form {dz}, SLSQP/BFGS {dz_num}")
    assert np.linalg.norm(dz_num - dz) <= 1e-6 * np.linalg.norm(dz)
    # the quadratic form (A, b, c) is the line-by-line objective
    A, b, c = obj.quadratic()
    for trial in (dz, 0.3 * dz + 1.0, -dz):
        assert obj.value(trial) == pytest.approx(trial @ A @ trial + 2 * b @ trial + c, rel=1e-12)
    if not yaw:
        # the thesis' polar form, eq. 3.46 with eq. 3.49 corrected, is the same point
        dr, beta = polar_optimum(obj)
        np.testing.assert_allclose(dr * np.array([math.cos(beta), math.sin(beta)]), dz, rtol=1e-10)
    # inside a safety circle of 1 m around the operating point: the optimum is on the circle
    ctr = -z0[:2]
    dz_c = optimal_increment(obj, ctr, 1.0)
    dz_cn = numerical_optimum(obj, ctr, 1.0)
    assert np.hypot(*(dz_c[:2] - ctr)) == pytest.approx(1.0, rel=1e-9)
    assert np.linalg.norm(dz_cn - dz_c) <= 1e-6 * np.linalg.norm(dz_c)
    assert obj.value(dz_c) >= obj.value(dz)


def test_printed_k22_gives_another_point(system, kc):
    # errata 21: 3.49d as printed has c_N / sigma_N unsquared in the N-th term
    z0 = steady_position(system, F_ENV, np.zeros(3), kc)
    lin = linearise_reliability(system, z0, COV, ALLOW, S_EX)
    obj = chasing_objective(lin, target=_target(system))
    dz = obj.stationary_point()
    A, b, _ = obj.quadratic()
    c_s, b0 = lin.c / lin.scale, lin.beta0
    wrong = A.copy()
    bad = (c_s[-1] - c_s[-1] ** 2) * math.sin(b0[-1]) * math.cos(b0[-1])
    wrong[0, 1] += bad
    wrong[1, 0] += bad
    assert np.linalg.norm(-np.linalg.solve(wrong, b) - dz) > 0.1 * np.linalg.norm(dz)


def test_chased_setpoint_raises_the_smallest_index(system, kc):
    """Static: a PD loop on a fixed setpoint at the centre lets the load push the rig off;
    chasing (eq. 3.50, increments from where the rig is) raises the smallest index."""
    sp = np.zeros(3)
    z = steady_position(system, F_ENV, sp, kc)
    d_fixed = np.nanmin(quasi_static_indices(system, z, COV, ALLOW, S_EX))
    d_hist = [d_fixed]
    for _ in range(6):
        lin = linearise_reliability(system, z, COV, ALLOW, S_EX)
        obj = chasing_objective(lin, target=_target(system))
        dz = optimal_increment(obj, -z[:2], 20.0)
        # the linearised prediction improves the objective's value
        assert obj.value(dz) < obj.value(np.zeros(2))
        sp[:2] += dz
        z = steady_position(system, F_ENV, sp, kc)
        d_hist.append(np.nanmin(quasi_static_indices(system, z, COV, ALLOW, S_EX)))
    print("smallest index per update:", np.round(d_hist, 4), "rig at", z.round(3))
    assert np.all(np.diff(d_hist) > 0.0)
    assert d_hist[-1] > d_fixed + 0.5
    # and the rig is back near the operating point, which has the best balanced tensions
    assert np.hypot(*z[:2]) < 0.15 * np.hypot(*steady_position(system, F_ENV, np.zeros(3), kc)[:2])


def test_thrust_weight_lets_the_mooring_carry_more(system):
    # with the rig held at the centre (integral action), a thrust weight moves the optimum
    # downwind: less thrust, a lower but still better-than-passive smallest index
    lin = linearise_reliability(system, np.zeros(2), COV, ALLOW, S_EX)
    tgt = _target(system)
    dz0 = chasing_objective(lin, target=tgt).stationary_point()
    obj = chasing_objective(
        lin, target=tgt, f_env=F_ENV[:2], system=system, thrust_weight=1.0, thrust_scale=1e6
    )
    dz1 = obj.stationary_point()
    np.testing.assert_allclose(numerical_optimum(obj), dz1, rtol=1e-6)
    assert np.linalg.norm(dz0) < 0.1 and dz1 @ F_ENV[:2] > 0.0
    r0 = np.linalg.norm(obj.r0)
    r1 = np.linalg.norm(obj.r0 + obj.K @ dz1)
    assert r1 < r0


class _PDActuator:
    """Ideal actuator with a PD on the setpoint (the test's stand-in for the PID), and a
    constant NED environmental push; tells the chasing block the mean load (tau_env_mean)."""

    name = "pd_actuator"
    sample_time = 1.0

    def __init__(self, kp, kd, push):
        self.kp, self.kd, self.push = np.asarray(kp), np.asarray(kd), np.asarray(push)
        self.inputs = {
            "eta": Port((6,), U_POS6),
            "nu": Port((6,), U_VEL6),
            "setpoint": Port((3,), U_POS3),
        }
        self.outputs = {
            "tau_applied": Signal((6,), ("dof",), U_LOAD6, "applied load"),
            "tau_thrusters": Signal((6,), ("dof",), U_LOAD6, "applied load", record=False),
            "tau_env_mean": Signal((6,), ("dof",), U_LOAD6, "mean push", record=False),
        }

    def reset(self, t0, bus):
        bus["tau_thrusters"] = np.zeros(6)
        psi = float(bus["eta"][5])
        env = np.zeros(6)
        env[[0, 1, 5]] = Rpsi(psi).T @ self.push
        bus["tau_env_mean"] = env

    def update(self, t, bus):
        eta, nu = bus["eta"], bus["nu"]
        R = Rpsi(float(eta[5]))
        sp = bus["setpoint"]
        e = eta[[0, 1, 5]] - sp
        f_ned = -self.kp * e - self.kd * (R @ nu[[0, 1, 5]])
        tau = np.zeros(6)
        tau[[0, 1, 5]] = R.T @ (f_ned + self.push)
        bus["tau_thrusters"] = tau
        bus["tau_applied"] = tau


def test_chasing_block_in_the_engine_raises_the_smallest_index(kc):
    sc = posmoor.load_scenario(
        "default",
        [
            "mooring={type: quasi-static, layout: north-sea}",
            "waves.spectrum=none",
            "wind.speed=0",
            "current.speed=0",
            "duration=1800",
            "dt=0.5",
            "output.interval=5",
        ],
    )
    sim0 = Simulation(sc, blocks=[])
    system = sim0.plant.mooring_system
    M = np.diag(sim0.plant.vessel.M_RB + sim0.plant.vessel.M_A)[[0, 1, 5]]
    kd = 2.0 * 0.8 * np.sqrt(M * (kc + np.diag(system.stiffness())[[0, 1, 5]]))
    cfg = SetpointChasingConfig(
        threshold=5.0,
        mbl_cov=COV,
        window=600.0,
        update_interval=60.0,
        max_step=3.0,
        safety_radius=25.0,
        update_mode="incremental",  # the PD has no integral action: work off its offset
    )
    chase = SetpointChasingBlock(cfg, system, position_input="eta")
    ds = Simulation(sc, blocks=[chase, _PDActuator(kc, kd, F_ENV)]).run().dataset
    # calm sea: no wave-frequency peaks, so the index is the quasi-static one of the mean
    z_fixed = steady_position(system, F_ENV, np.zeros(3), kc)
    d_fixed = np.nanmin(quasi_static_indices(system, z_fixed, COV))
    t_end = ds.line_tension_fairlead.values[-1]
    d_end = np.min((system.mbl - t_end) / (COV * system.mbl))
    rec = ds.reliability_index.values
    print(
        f"fixed setpoint: smallest index {d_fixed:.3f}; chased: {d_end:.3f}; setpoint "
        f"{ds.setpoint.values[-1].round(2)}; rig {ds.eta.values[-1, [0, 1, 5]].round(2)}"
    )
    assert d_end > d_fixed + 0.3
    assert np.nanmin(rec[-1]) == pytest.approx(d_end, abs=0.05)  # the block's own estimate
    assert ds.reliability_index.dims == ("time", "line")
    steps = np.hypot(*np.diff(ds.setpoint.values[:, :2], axis=0).T)
    assert steps.max() <= 3.0 + 1e-9  # max_step per update
    assert np.all(np.hypot(*ds.setpoint.values[:, :2].T) <= 25.0 + 1e-9)  # safety radius


def test_bad_input_is_rejected_with_the_field(system):
    with pytest.raises(ValidationError, match="safety_radius"):
        SetpointChasingConfig(safety_radius=0.0)
    with pytest.raises(ValidationError, match="extra"):
        SetpointChasingConfig(radius=10.0)
    with pytest.raises(ValidationError, match="finite"):
        SetpointChasingConfig(max_step=float("inf"))
    with pytest.raises(ValidationError, match="weights"):
        SetpointChasingConfig(weights=[1.0, -1.0])
    with pytest.raises(ValidationError, match="update_interval = 45.0 s must be a whole"):
        SetpointChasingConfig(sample_time=10.0, update_interval=45.0)
    with pytest.raises(ValidationError, match="target_index = 2.0 must exceed threshold"):
        SetpointChasingConfig(threshold=3.0, target_index=2.0)
    with pytest.raises(
        ValueError,
        match=r"threshold = 9.0: above the intact reliability index "
        r"8\.\d+ .*allowed: threshold < 8\.\d+",
    ):
        check_threshold(9.0, system, COV)
    # with the storm's dynamic allowance the intact index is lower still
    with pytest.raises(ValueError, match=r"allowed: threshold < 6\.\d+"):
        check_threshold(7.0, system, COV, ALLOW, S_EX)
    with pytest.raises(
        ValueError,
        match=r"window = 100.0 s holds 12.7 wave periods .* allowed: "
        r"window >= 157.08 s",
    ):
        check_window(100.0, 7.854)
    check_window(100.0, None)  # calm sea: nothing to check
    # through the block's reset, against the default storm (Tp 7.854 s)
    sc = posmoor.load_scenario("default", ["duration=10"])
    sim = Simulation(sc, blocks=[])
    sysm, tp = sim.plant.mooring_system, sc.waves.tp

    def reset(cfg):
        block = SetpointChasingBlock(cfg, sysm, tp, position_input="eta")
        block.reset(0.0, open_bus([block], eta=np.zeros(6)))

    with pytest.raises(ValueError, match=r"window = 120.0 s"):
        reset(SetpointChasingConfig(window=120.0, update_interval=60.0))
    with pytest.raises(ValueError, match=r"threshold = 8.9: above the intact"):
        reset(SetpointChasingConfig(threshold=8.9, mbl_cov=COV))
    with pytest.raises(ValueError, match="weights = .*3 values for 8 lines"):
        reset(SetpointChasingConfig(weights=[1, 1, 1]))
    with pytest.raises(ValueError, match="needs catenary lines"):
        SetpointChasingBlock(SetpointChasingConfig(), None)


def test_absolute_mode_holds_the_setpoint_when_the_loop_does_not_follow():
    # finding 4: a loop that does not hold the rig (here none: kp = kd = 0, the rig sits where
    # the push leaves it on the mooring); absolute mode moves the setpoint away from the rig
    # regardless; with follow_tolerance it is not moved further from the rig
    sc = posmoor.load_scenario(
        "default",
        [
            "mooring={type: quasi-static, layout: north-sea}",
            "waves.spectrum=none",
            "wind.speed=0",
            "current.speed=0",
            "duration=1500",
            "dt=0.5",
            "output.interval=5",
        ],
    )
    r_max = {}
    system = Simulation(sc).plant.mooring_system
    for tol in (None, 5.0):
        cfg = SetpointChasingConfig(
            threshold=3.0,
            mbl_cov=COV,
            window=300.0,
            update_interval=60.0,
            max_step=3.0,
            safety_radius=25.0,
            follow_tolerance=tol,
        )
        chase = SetpointChasingBlock(cfg, system, position_input="eta")
        act = _PDActuator(np.zeros(3), np.zeros(3), F_ENV)
        ds = Simulation(sc, blocks=[chase, act]).run().dataset
        r = np.hypot(*ds.setpoint.values[:, :2].T)
        r_max[tol] = r.max()
        assert np.all(r <= 25.0 + 1e-9)  # safety circle around the operating point
        h = chase.history
        held = [k for k in range(1, len(h)) if not h[k]["following"]]
        lag = np.hypot(*(h[-1]["z0"][:2] - h[-1]["setpoint"][:2]))
        print(f"follow_tolerance {tol}: setpoint radius max {r.max():.2f} m, lag {lag:.1f} m")
        if tol is not None:
            assert len(held) >= 15  # not following for most of the run
            for k in held:  # never moved further from the rig's mean position
                z0 = h[k]["z0"][:2]
                before = np.hypot(*(z0 - h[k - 1]["setpoint"][:2]))
                assert np.hypot(*(z0 - h[k]["setpoint"][:2])) <= before + 1e-9
    assert r_max[5.0] < r_max[None] - 1.0


def test_validate_refuses_a_window_too_short_for_the_sea_state():
    sc = posmoor.load_scenario("storm-reliability", ["duration=10"])  # Tp 14 s
    validate(SetpointChasingConfig(), sc)  # 1200 s: 86 periods
    with pytest.raises(
        ValueError,
        match=r"setpoint_chasing.window = 120.0 s holds 8.57 wave periods .* allowed: "
        r"setpoint_chasing.window >= 280 s",
    ):
        validate(SetpointChasingConfig(window=120.0, update_interval=60.0), sc)
    calm = posmoor.load_scenario("storm-reliability", ["duration=10", "waves.hs=0"])
    validate(SetpointChasingConfig(window=120.0, update_interval=60.0), calm)
    with pytest.raises(ValueError, match=r"setpoint_chasing.sample_time = 0.3 s .* dt = 0.2"):
        validate(SetpointChasingConfig(sample_time=0.3, update_interval=60.0), sc)
