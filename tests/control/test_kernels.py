"""The compiled controller step against the readable reference laws it replaces in the loop.

:func:`posmoor.control.kernels.controller_step` must do, sample by sample, exactly what
:class:`~posmoor.control.pid.NonlinearPID` (thesis eq. 3.17-3.19),
:class:`~posmoor.control.rpd.RollPitchDamping` (eq. 3.22, 3.39) and
:func:`~posmoor.control.feedforward.wind_feedforward` (eq. 3.20) do: same numbers (1e-12
relative; bit-identical in practice, the golden results depend on it), every branch
(anti-windup modes, acceleration feedback, wind sensor or mean wind, cubic stiffness).
"""

from __future__ import annotations

import numpy as np
import pytest

from posmoor.control.feedforward import wind_feedforward
from posmoor.control.kernels import controller_step, pack_controller
from posmoor.control.pid import NonlinearPID, PIDGains
from posmoor.control.rpd import RollPitchDamping, deep_thruster_map
from posmoor.environment.wind import load_wind_coefficients
from posmoor.vessel.io import load_vessel

H = [0, 1, 5]


def _gains(cubic: bool) -> PIDGains:
    kp3 = np.diag([2e3, 3e3, 4e6]) if cubic else np.zeros((3, 3))
    return PIDGains(
        np.diag([1e5, 2e5, 3e8]),
        np.diag([2e6, 3e6, 5e9]),
        np.diag([1e3, 2e3, 0.0]),  # no integral in yaw: 1/K_i must be 0 there
        kp3,
        np.array([10.0, 20.0, 30.0]),
    )


@pytest.mark.parametrize(
    ("anti_windup", "kacc", "cubic", "sensor"),
    [
        ("conditional", True, False, False),
        ("back-calculation", False, True, True),
        ("none", True, True, True),
        ("conditional", False, False, True),
    ],
)
def test_compiled_step_reproduces_the_reference_laws(anti_windup, kacc, cubic, sensor):
    rng = np.random.default_rng(7)
    dt, l_z, tf = 0.5, 23.0, 2.0
    gains = _gains(cubic)
    D = np.array([[0.0, -3e7], [4e7, 0.0], [0.0, 0.0]])
    K_acc = np.array([[0.0, -1e8], [2e8, 0.0], [0.0, 0.0]]) if kacc else None
    B = deep_thruster_map(l_z)
    wind = load_vessel("cyberrig1").wind
    coeffs = load_wind_coefficients(wind.coefficients)
    mean = (18.0, 0.7)
    const = pack_controller(gains, anti_windup, dt, B, D, K_acc, tf, coeffs, wind, 0.8, 1.226, mean)
    pid = NonlinearPID(gains, anti_windup)
    rpd = RollPitchDamping(D, K_acc, tf)
    z, rate_filter, last, out = np.zeros(3), np.zeros(3), np.zeros(6), np.zeros((4, 6))
    ref_last = np.zeros(6)
    for k in range(80):
        eta = rng.normal(size=6) * [8, 8, 0.5, 0.02, 0.02, 0.4]
        eta[5] += 3.0 * (k % 3 == 0)  # heading error across the wrap
        nu = rng.normal(size=6) * [0.3, 0.3, 0.1, 0.01, 0.01, 0.005]
        eta_d, nu_d = rng.normal(size=3) * [8, 8, 1.0], rng.normal(size=3) * 0.1
        rates = rng.normal(size=6) * 0.01
        if k % 7 == 0:
            rates[3] = np.nan  # a gyro without a sample: no damping from it
        y_wind = np.array([20.0 + rng.normal(), rng.normal()])
        if k % 5 == 0:
            y_wind[0] = np.nan  # sensor dropout: the mean wind
        residual = rng.normal(size=6) * (3e5 if k % 2 else 1e-3)
        # reference, as PositionMooringController did it with the Python laws
        tp = pid.force(eta[H], nu[H], eta_d, nu_d)
        pq = np.where(np.isfinite(rates[3:5]), rates[3:5], 0.0)
        tr = rpd.force(pq, dt)
        ok = sensor and np.all(np.isfinite(y_wind))
        speed, direction = (y_wind[0], y_wind[1]) if ok else mean
        tw = wind_feedforward(speed, direction, eta[5], nu[H], coeffs, wind, 1.226, 0.8)
        sat = bool(np.linalg.norm(residual[H]) > 1e-6 * max(1.0, np.linalg.norm(ref_last[H])))
        pid.integrate(dt, eta[H], eta_d, residual[H], sat)
        ref_last = B @ (tp + tr + tw)
        # compiled, with the relative wind the block works out
        u = nu[0] - speed * np.cos(direction - eta[5])
        v = nu[1] - speed * np.sin(direction - eta[5])
        gam = float(np.arctan2(v, u)) % (2 * np.pi)
        wind_in = np.array([1.0, u, v, gam])
        flags = np.array([int(sensor), 1, 0])
        controller_step(
            eta, nu, eta_d, nu_d, rates, wind_in, residual, 0.0, flags, *const,
            z, rate_filter, last, out,
        )  # fmt: skip
        for name, want, got in (
            ("tau_pid", B @ tp, out[0]),
            ("tau_rpd", B @ tr, out[1]),
            ("tau_wff", B @ tw, out[2]),
            ("tau_demand", ref_last, out[3]),
            ("z", pid.z, z),
        ):
            scale = max(np.max(np.abs(want)), 1e-300)
            np.testing.assert_allclose(got, want, rtol=0, atol=1e-12 * scale, err_msg=name)
    assert np.any(out[1] != 0.0) and np.any(out[2] != 0.0)  # every part was exercised


def test_pack_refuses_nothing_it_cannot_represent():
    # the integral gain's inverse is 0 where K_i = 0 (no back-calculation on that axis)
    const = pack_controller(
        _gains(False), "back-calculation", 1.0, deep_thruster_map(20.0), None, None, 2.0,
        None, None, 0.0, 1.226, (0.0, 0.0),
    )  # fmt: skip
    vec, par = const[3], const[4]
    np.testing.assert_array_equal(vec[0], [1e-3, 5e-4, 0.0])
    assert par[2] == 0.0 and par[5] == 0.0  # no RPD, no wind feed-forward
