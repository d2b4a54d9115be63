"""NPD wind, gust series, wind loads (thesis eq. 2.11) and current rotation, against hand values."""

import math

import numpy as np
import pytest
from scipy import integrate

from posmoor.environment.current import current_velocity_body, current_velocity_body_kernel
from posmoor.environment.wind import (
    load_wind_coefficients,
    npd_mean_speed,
    npd_spectrum,
    npd_variance,
    relative_wind_angle,
    wind_load,
    wind_load_kernel,
    wind_speed_series,
)

AREAS = dict(AF=4000.0, AL=4500.0, HF=32.0, HL=30.0, Loa=118.5)


def test_npd_spectrum_hand_values():
    # Hand calculation, U0 = 20 m/s, z = 10 m, f = 0.01 Hz: ft = 172*0.01*2^-0.75 = 1.02273,
    # 1 + ft^0.468 = 2.01057, S = 1280 / 2.01057^(5/1.404) = 106.42 m^2/s.
    assert npd_spectrum(0.01, 20.0, 10.0) == pytest.approx(106.42, rel=2e-4)
    # f -> 0: S(0) = 320 (U0/10)^2 (z/10)^0.45 = 1280 * 5^0.45 at z = 50 m.
    assert npd_spectrum(0.0, 20.0, 50.0) == pytest.approx(1280 * 5**0.45, rel=1e-12)


def test_npd_inertial_subrange_slope():
    # Kolmogorov: S ~ f^(-5/3) far above the spectral peak.
    f = np.array([1e3, 2e3])
    s = npd_spectrum(f, 15.0, 20.0)
    assert math.log(s[1] / s[0]) / math.log(2.0) == pytest.approx(-5 / 3, rel=0.01)


@pytest.mark.parametrize(("u10", "z"), [(10.0, 10.0), (20.0, 10.0), (30.0, 60.0)])
def test_npd_variance_closed_form(u10, z):
    num = integrate.quad(lambda f: npd_spectrum(f, u10, z), 0.0, np.inf, limit=500)[0]
    assert npd_variance(u10, z) == pytest.approx(num, rel=1e-7)


def test_npd_mean_profile_hand_values():
    assert npd_mean_speed(20.0, 10.0, 3600.0) == 20.0
    # C = 0.0573 sqrt(1 + 0.148*20) = 0.11403; U(50) = 20 (1 + C ln 5) = 23.670 m/s.
    assert npd_mean_speed(20.0, 50.0) == pytest.approx(23.670, abs=1e-3)
    # 1-min mean at 10 m: I_u = 0.06 (1 + 0.86) = 0.1116; 20 (1 + 0.41*0.1116 ln 60) = 23.747.
    assert npd_mean_speed(20.0, 10.0, 60.0) == pytest.approx(23.747, abs=1e-3)
    with pytest.raises(ValueError, match="t_avg"):
        npd_mean_speed(20.0, 10.0, 7200.0)


@pytest.mark.parametrize("seed", [0, 1])
def test_wind_series_mean_and_std(seed):
    u10, z = 20.0, 30.0
    t = np.arange(0.0, 3 * 3600.0, 0.5)
    u = wind_speed_series(t, u10, np.random.default_rng(seed), z=z)
    band = integrate.quad(lambda f: npd_spectrum(f, u10, z), 1 / 3600, 1.0, limit=500)[0]
    assert np.mean(u) == pytest.approx(npd_mean_speed(u10, z, 3600.0), rel=0.01)
    assert np.std(u) == pytest.approx(math.sqrt(band), rel=0.05)


def test_wind_series_reproducible():
    t = np.arange(0.0, 600.0, 0.5)
    a = wind_speed_series(t, 12.0, np.random.default_rng(7))
    b = wind_speed_series(t, 12.0, np.random.default_rng(7))
    c = wind_speed_series(t, 12.0, np.random.default_rng(8))
    np.testing.assert_array_equal(a, b)
    assert not np.array_equal(a, c)


def test_coefficient_table():
    c = load_wind_coefficients()
    assert c["angle"][0] == 0.0 and c["angle"][-1] == pytest.approx(2 * math.pi)
    assert c["C"].shape == (6, c["angle"].size)
    assert c["C_X"][0] < 0  # head wind pushes the rig aft
    np.testing.assert_allclose(c["C"][:, 0], c["C"][:, -1])  # periodic


def _wind_body(speed, direction, psi):
    # Wind is a going-to NED vector like the current; relative wind for a rig at rest.
    uw, vw = current_velocity_body(speed, direction, psi)
    return 0.0 - uw, 0.0 - vw


def test_wind_load_signs():
    c = load_wind_coefficients()
    # Wind from the North (going to 180 deg) on a rig heading North: head wind.
    u_rw, v_rw = _wind_body(20.0, math.pi, 0.0)
    assert relative_wind_angle(u_rw, v_rw) == pytest.approx(0.0, abs=1e-12)
    tau = wind_load(u_rw, v_rw, c, **AREAS)
    assert tau[0] < 0 and abs(tau[1]) < 1e-6 * abs(tau[0])
    assert tau[4] > 0  # aft push on a high deck: bow up (M = -H_F X)
    # Wind from port (blowing to starboard): heading North, wind going East.
    u_rw, v_rw = _wind_body(20.0, math.pi / 2, 0.0)
    assert relative_wind_angle(u_rw, v_rw) == pytest.approx(1.5 * math.pi)
    tau = wind_load(u_rw, v_rw, c, **AREAS)
    assert tau[1] > 0 and tau[3] > 0  # pushed to starboard, heels to starboard
    assert tau[3] == pytest.approx(AREAS["HL"] * tau[1])


def test_wind_load_quadratic_and_head_value():
    c = load_wind_coefficients()
    rho = 1.226
    # Head wind 25 m/s: X = -1/2 rho V^2 c_x A_F with c_x = 1 from the table.
    tau = wind_load(25.0, 0.0, c, rho_air=rho, **AREAS)
    assert tau[0] == pytest.approx(-0.5 * rho * 25.0**2 * 1.0 * AREAS["AF"], rel=1e-12)
    rng = np.random.default_rng(1)
    u, v = rng.normal(0, 10, 20), rng.normal(0, 10, 20)
    np.testing.assert_allclose(
        wind_load(2 * u, 2 * v, c, **AREAS), 4 * wind_load(u, v, c, **AREAS), rtol=1e-12
    )


def test_wind_load_kernel_matches_vectorised():
    c = load_wind_coefficients()
    rng = np.random.default_rng(2)
    for u, v in rng.normal(0, 12, (25, 2)):
        k = wind_load_kernel(u, v, c["angle"], c["C"], *AREAS.values(), 1.226)
        np.testing.assert_allclose(k, wind_load(u, v, c, **AREAS), rtol=1e-12, atol=1e-9)


def test_current_rotation():
    # Going East, heading East: pure surge; heading North: current to starboard (+v).
    np.testing.assert_allclose(current_velocity_body(1.2, math.pi / 2, math.pi / 2), (1.2, 0.0))
    np.testing.assert_allclose(current_velocity_body(1.2, math.pi / 2, 0.0), (0.0, 1.2), atol=1e-15)
    psi = np.linspace(-3, 3, 7)
    u, v = current_velocity_body(0.8, 2.0, psi)
    np.testing.assert_allclose(np.hypot(u, v), 0.8)
    for p in psi:
        np.testing.assert_allclose(
            current_velocity_body_kernel(0.8, 2.0, p), current_velocity_body(0.8, 2.0, p)
        )


def test_wind_series_rotation_is_the_direct_sum():
    """The phasor-rotation sum (wind.gust_sum: rotation) is the same realisation as the
    direct sum over a 3-hour record (every 0.5 s; a simulation uses its half steps): within
    1e-10 m/s (the direct sum's own argument round-off at t = 3 h is ~1e-11 rad per
    harmonic)."""
    t = np.arange(21601) * 0.5
    a = wind_speed_series(t, 15.0, np.random.default_rng(3), method="rotation")
    b = wind_speed_series(t, 15.0, np.random.default_rng(3))
    assert np.abs(a - b).max() < 1e-10
    assert np.std(a) > 1.0  # gusts of the NPD spectrum's size, not a constant
    # unequal spacing is always summed directly
    tu = np.sort(np.random.default_rng(1).uniform(0.0, 600.0, 500))
    np.testing.assert_array_equal(
        wind_speed_series(tu, 12.0, np.random.default_rng(7), method="rotation"),
        wind_speed_series(tu, 12.0, np.random.default_rng(7)),
    )
    with pytest.raises(ValueError, match="method"):
        wind_speed_series(t[:10], 12.0, np.random.default_rng(7), method="fft")
