"""The control laws one at a time: PID gain conversion and frames, anti-windup, RPD, wind FF."""

import numpy as np
import pytest

from posmoor.control.feedforward import wind_feedforward
from posmoor.control.pid import NonlinearPID, PIDGains, pid_gains_from_periods
from posmoor.control.rpd import (
    RollPitchDamping,
    damping_signs,
    deep_thruster_map,
    rpd_gains_from_damping,
)
from posmoor.environment.wind import load_wind_coefficients, wind_load
from posmoor.thrusters.allocation import configuration_matrix
from posmoor.thrusters.azimuth import cyberrig1_thrusters
from posmoor.vessel.io import load_vessel

M3 = np.diag([9.7e7, 9.7e7, 1.7e11])
D3 = np.diag([4.8e5, 5.0e5, 1.9e8])
G3 = np.diag([1.4e5, 1.5e5, 3.5e8])


def test_physical_gains_give_the_requested_period_and_damping():
    T, z = np.array([100.0, 80.0, 90.0]), np.array([0.7, 0.9, 0.8])
    g = pid_gains_from_periods(T, z, M3, D3, G3, 0.1, [20.0, None, 0.2])
    m, d, k = np.diag(M3), np.diag(D3), np.diag(G3)
    wn = np.sqrt((k + np.diag(g.Kp)) / m)
    assert np.allclose(2 * np.pi / wn, T)
    assert np.allclose((d + np.diag(g.Kd)) / (2 * wn * m), z)
    assert np.allclose(np.diag(g.Ki), 0.1 * np.diag(g.Kp) * wn)
    # the cubic term equals the linear one at the crossover offset
    assert g.Kp3[0, 0] * 20.0**3 == pytest.approx(g.Kp[0, 0] * 20.0)
    assert g.Kp3[1, 1] == 0.0


def test_period_longer_than_the_mooring_is_refused_and_overdamped_vessel_clips_kd():
    with pytest.raises(
        ValueError,
        match=r"control.pid.surge.period = 200.0 s is longer than "
        r"the moored surge period",
    ):
        pid_gains_from_periods([200.0, 80, 90], [0.7] * 3, M3, D3, G3)
    g = pid_gains_from_periods([100.0, 80, 90], [0.001, 0.7, 0.7], M3, D3, G3)
    assert g.Kd[0, 0] == 0.0  # the hull already damps more than asked: no negative K_d


def test_pid_errors_are_taken_in_the_desired_frame():
    # errata 18: e = R^T(psi_d)(eta_hat - eta_d). Heading 90 deg (bow east), rig 1 m north of
    # the setpoint: the restoring force points south, which is body +y (starboard) here
    g = PIDGains(np.diag([1e5, 2e5, 1e8]), np.zeros((3, 3)), np.zeros((3, 3)))
    pid = NonlinearPID(g)
    psi = np.pi / 2
    tau = pid.force(np.array([1.0, 0.0, psi]), np.zeros(3), np.array([0.0, 0.0, psi]), np.zeros(3))
    # and its size is the sway gain: north is the desired frame's -y axis
    assert np.allclose(tau, [0.0, 2e5, 0.0], atol=1e-6)
    # heading error wraps: 359 deg vs 1 deg is a -2 deg error, not 358
    tau = pid.force(
        np.array([0, 0, np.deg2rad(359.0)]),
        np.zeros(3),
        np.array([0, 0, np.deg2rad(1.0)]),
        np.zeros(3),
    )
    assert tau[2] == pytest.approx(1e8 * np.deg2rad(2.0))


def test_derivative_acts_on_the_velocity_error_in_body_axes():
    g = PIDGains(np.zeros((3, 3)), np.diag([1e7, 1e7, 1e9]), np.zeros((3, 3)))
    pid = NonlinearPID(g)
    # rig heading east, desired NED velocity 0.1 m/s north = body -y 0.1
    tau = pid.force(
        np.array([0, 0, np.pi / 2]),
        np.array([0.0, -0.1, 0.0]),
        np.array([0, 0, np.pi / 2]),
        np.array([0.1, 0.0, 0.0]),
    )
    assert np.allclose(tau, 0.0, atol=1e-6)


def test_conditional_integration_stops_growth_but_lets_the_integrator_unwind():
    g = PIDGains(np.eye(3), np.eye(3), np.eye(3))
    pid = NonlinearPID(g, "conditional")
    pid.integrate(10.0, np.array([1.0, 0, 0]), np.zeros(3))
    assert pid.z[0] == 10.0
    pid.integrate(10.0, np.array([1.0, 0, 0]), np.zeros(3), saturated=True)
    assert pid.z[0] == 10.0  # would grow: frozen
    pid.integrate(10.0, np.array([-1.0, 0, 0]), np.zeros(3), saturated=True)
    assert pid.z[0] == 0.0  # unwinds


def test_back_calculation_pulls_the_integral_force_towards_what_is_delivered():
    g = PIDGains(
        np.zeros((3, 3)), np.zeros((3, 3)), np.diag([2.0, 2.0, 2.0]), tracking_time=np.full(3, 5.0)
    )
    pid = NonlinearPID(g, "back-calculation")
    pid.z = np.array([-100.0, 0.0, 0.0])  # integral force +200 N in surge (heading 0)
    # 50 N of the demand was not delivered: tau_I falls by 50/T_t per second
    tau0 = pid.force(np.zeros(3), np.zeros(3), np.zeros(3), np.zeros(3))[0]
    pid.integrate(1.0, np.zeros(3), np.zeros(3), residual_h=np.array([50.0, 0, 0]))
    tau1 = pid.force(np.zeros(3), np.zeros(3), np.zeros(3), np.zeros(3))[0]
    assert tau0 - tau1 == pytest.approx(50.0 / 5.0)


def test_deep_thruster_map_is_what_any_allocation_of_the_cyberrig_azimuths_produces():
    th = cyberrig1_thrusters()
    pos = np.array([t.position for t in th])
    rng = np.random.default_rng(3)
    B = deep_thruster_map(23.0)
    for _ in range(5):
        alpha, f = rng.uniform(-np.pi, np.pi, 8), rng.uniform(-5e5, 5e5, 8)
        tau = configuration_matrix(alpha, pos) @ f
        assert np.allclose(B @ tau[[0, 1, 5]], tau, rtol=1e-12, atol=1e-6)
    # rank 3 in 5 DOF (surge, sway, roll, pitch, yaw): roll and pitch are not free
    T5 = configuration_matrix(rng.uniform(-np.pi, np.pi, 8), pos)[[0, 1, 3, 4, 5]]
    assert np.linalg.matrix_rank(T5) == 3
    # errata 23: a positive sway force at depth gives a negative roll moment
    assert B[3, 1] == -23.0 and B[4, 0] == 23.0


def test_rpd_gain_signs_follow_the_thruster_depth():
    assert damping_signs(23.0) == (-1.0, 1.0)  # d_xq < 0, d_yp > 0 damp (tau = +D [p, q])
    assert damping_signs(-23.0) == (1.0, -1.0)
    d_xq, d_yp = rpd_gains_from_damping(0.05, 0.04, 23.0, (0.16, 6e11), (0.16, 6e11))
    # the roll moment -l_z d_yp p opposes p, the pitch moment +l_z d_xq q opposes q
    assert -23.0 * d_yp < 0 and 23.0 * d_xq < 0
    assert 23.0 * d_yp / (2 * 0.16 * 6e11) == pytest.approx(0.05)
    with pytest.raises(ValueError, match="thruster_depth = 0"):
        rpd_gains_from_damping(0.05, 0.05, 0.0, (0.16, 6e11), (0.16, 6e11))


def test_acceleration_feedback_differentiates_the_rates():
    law = RollPitchDamping(
        np.zeros((3, 2)), np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 0.0]]), filter_time=2.0
    )
    law.reset()
    a, dt = 1e-4, 0.1
    for k in range(400):
        tau = law.force(np.array([a * k * dt, 0.0]), dt)
    # s/(T s + 1) of a ramp tends to its slope (the sample delay costs a * dt / T)
    assert tau[1] == pytest.approx(a, rel=0.03)


def test_wind_feedforward_cancels_the_coefficient_model_of_the_plant():
    v = load_vessel("cyberrig1")
    c = load_wind_coefficients(v.wind.coefficients)
    w = v.wind
    speed, direction, psi = 15.0, np.deg2rad(190.0), np.deg2rad(5.0)
    ff = wind_feedforward(speed, direction, psi, np.zeros(3), c, w, 1.226, 1.0)
    load = wind_load(
        -speed * np.cos(direction - psi),
        -speed * np.sin(direction - psi),
        c,
        w.frontal_area,
        w.lateral_area,
        w.frontal_height,
        w.lateral_height,
        w.length_overall,
        1.226,
    )
    assert np.allclose(ff, -load[[0, 1, 5]])
    assert np.allclose(
        wind_feedforward(speed, direction, psi, np.zeros(3), c, w, 1.226, 0.4), 0.4 * ff
    )
    assert np.all(wind_feedforward(0.0, direction, psi, np.zeros(3), c, w, 1.226, 1.0) == 0)
