"""The reference model against its transfer function, its limits and the heading wrap."""

import numpy as np
import pytest
from scipy import signal

from posmoor.guidance.reference_model import ReferenceModel
from posmoor.signals import open_bus


def _run(model, bus, duration):
    out = []
    for k in range(int(round(duration / model.sample_time))):
        model.update(k * model.sample_time, bus)
        out.append(np.r_[bus["eta_d"], bus["nu_d"], bus["a_d"]])
    return np.array(out)


def _model(setpoint, period=150.0, zeta=1.0, tf=20.0, vmax=10.0, amax=10.0, ts=1.0):
    return ReferenceModel(
        setpoint,
        [period] * 3,
        [zeta] * 3,
        [tf] * 3,
        [vmax, vmax, 1.0],
        [amax, amax, 1.0],
        ts,
        position_input="eta",
    )


def test_unsaturated_step_follows_the_third_order_transfer_function():
    # thesis eq. 3.51: eta_d / eta_r = w^2 / ((t s + 1)(s^2 + 2 zeta w s + w^2))
    m = _model([10.0, 0.0, 0.0])
    bus = open_bus([m], eta=np.zeros(6))
    m.reset(0.0, bus)
    y = _run(m, bus, 1500.0)
    w, tf = 2 * np.pi / 150.0, 20.0
    sys = signal.lti([w**2], np.polymul([tf, 1.0], [1.0, 2 * w, w**2]))
    t = np.arange(0, y.shape[0] + 1) * 1.0
    _, ref = sys.step(T=t)
    ref = ref[1:]  # the block writes the state at the end of each sample
    err = np.max(np.abs(y[:, 0] - 10 * ref))
    print(f"max deviation from the transfer function: {err:.4f} m")
    assert err < 0.02
    assert y[:, 0].max() <= 10.0 + 1e-9  # critically damped: no overshoot
    assert abs(y[-1, 0] - 10.0) < 1e-3
    # nu_d is the rate of eta_d and a_d the rate of nu_d (trapezoidal over a 1 s sample)
    assert np.allclose(np.diff(y[:, 0]), 0.5 * (y[1:, 3] + y[:-1, 3]), atol=3e-4)
    assert np.allclose(np.diff(y[:, 3]), 0.5 * (y[1:, 6] + y[:-1, 6]), atol=5e-5)


def test_speed_and_acceleration_limits_hold_inside_the_model():
    m = _model([200.0, -100.0, 0.0], period=100.0, tf=5.0, vmax=0.3, amax=0.004)
    bus = open_bus([m], eta=np.zeros(6))
    m.reset(0.0, bus)
    y = _run(m, bus, 3000.0)
    assert np.max(np.abs(y[:, 3:5])) <= 0.3 + 1e-12
    assert np.max(np.abs(y[:, 6:8])) <= 0.004 + 1e-12
    assert np.isclose(np.max(np.abs(y[:, 3])), 0.3)  # the limit was reached
    assert np.allclose(y[-1, :2], [200.0, -100.0], atol=0.05)


def test_heading_turns_the_short_way_and_setpoint_chasing_overrides():
    m = _model([0.0, 0.0, np.deg2rad(350.0)])
    bus = open_bus([m], eta=np.array([0, 0, 0, 0, 0, np.deg2rad(10.0)]))
    m.reset(0.0, bus)
    y = _run(m, bus, 1500.0)
    psi = np.rad2deg(y[:, 2])
    assert psi.min() > -10.5 - 1e-6 and psi[-1] == pytest.approx(-10.0, abs=0.05)
    # a setpoint-chasing block's eta_r, when in the diagram, wins over the operator's setpoint
    here = np.array([0, 0, 0, 0, 0, y[-1, 2]])
    bus = open_bus([m], eta=here, eta_r=np.array([5.0, 0.0, y[-1, 2]]))
    m.reset(0.0, bus)
    y2 = _run(m, bus, 2000.0)
    assert y2[-1, 0] == pytest.approx(5.0, abs=0.01)


def test_compiled_sample_matches_the_reference_step_and_the_exact_step():
    # ReferenceModel.update is compiled; reference_step (limits) and the matrix exponential
    # of the linear model (no limit reached) are its readable reference: same numbers
    from posmoor.guidance.reference_model import reference_step
    from posmoor.vessel.kinematics import wrap_angle

    m = _model([60.0, -30.0, 3.0], period=100.0, tf=5.0, vmax=0.3, amax=0.004)
    bus = open_bus([m], eta=np.zeros(6))
    m.reset(0.0, bus)
    st = m.state.copy()
    phi = m._exact_step_matrix()
    limited = exact = 0
    for k in range(1500):
        if k == 700:
            m.setpoint[:] = [0.0, 0.0, -3.0]  # back, and the heading across the wrap
        eta_r = m.setpoint.copy()
        eta_r[2] = st[2] + float(wrap_angle(eta_r[2] - st[2]))
        new = phi @ np.concatenate([st, eta_r])

        def acc(x):
            return m.omega**2 * (x[0:3] - x[3:6]) - 2.0 * m.zeta * m.omega * x[6:9]

        a = acc(new)
        if (
            np.all(np.abs(new[6:9]) <= m.v_max)
            and np.all(np.abs(a) <= m.a_max)
            and np.all(np.abs(acc(st)) <= m.a_max)
        ):
            st[:], a_d, exact = new, a, exact + 1
        else:
            limited += 1
            for _ in range(m.n_sub):
                a_d = reference_step(
                    st, eta_r, m.sample_time / m.n_sub, m.omega, m.zeta, m.t_f, m.v_max, m.a_max
                )
        st[[2, 5]] -= st[5] - float(wrap_angle(st[5]))
        m.update(k * m.sample_time, bus)
        np.testing.assert_allclose(m.state, st, rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(bus["a_d"], a_d, rtol=1e-12, atol=1e-15)
    assert limited > 100 and exact > 100  # both paths were taken
