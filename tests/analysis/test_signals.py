"""Study measures moved into the package: band std, H1 transfer, band power, delay model."""

import math

import numpy as np
import pytest

from posmoor.analysis.delay import delay_ss, delayed_rates
from posmoor.analysis.signals import band_power, band_std, transfer_at
from posmoor.thrusters.azimuth import cyberrig1_thrusters, propeller_power
from posmoor.thrusters.power import equal_share_power

T = np.arange(0.0, 4000.0, 0.1)


def test_band_std_splits_two_sines_into_their_bands():
    """Amplitudes 2 and 0.5 at 0.3 and 1.2 rad/s: std A / sqrt(2) in each band, 0 between."""
    x = 2.0 * np.sin(0.3 * T) + 0.5 * np.sin(1.2 * T + 0.4)
    assert band_std(T, x, 0.2, 0.4) == pytest.approx(2.0 / math.sqrt(2), rel=0.02)
    assert band_std(T, x, 1.0, 1.4) == pytest.approx(0.5 / math.sqrt(2), rel=0.02)
    assert band_std(T, x, 0.5, 0.9) < 0.02


def test_transfer_at_recovers_gain_and_delay_of_a_linear_filter():
    """y(t) = 0.7 x(t - 1.5 s) for broadband x: |H| = 0.7 and lag omega tau in degrees."""
    rng = np.random.default_rng(3)
    x = rng.standard_normal(T.size)
    y = 0.7 * np.roll(x, 15)  # 15 samples = 1.5 s
    for k in (3, 6):  # on spectral lines of the 40 s segments (the estimate is read there)
        w = 2.0 * math.pi * k / 40.0
        gain, lag = transfer_at(T, x, y, w, t0=10.0)
        assert gain == pytest.approx(0.7, rel=0.03)
        assert lag == pytest.approx(math.degrees(w * 1.5), abs=2.0)


def test_band_power_of_a_load_in_phase_with_the_velocity():
    """F = a cos wt, v = b cos(wt - phi): mean power a b cos(phi) / 2 in the band (at its
    centre, where the zero-phase band-pass has gain 1)."""
    t = np.arange(0.0, 40000.0, 0.5)  # long: the filter's end transients average out
    w, a, b, phi = math.sqrt(0.1 * 0.25), 3.0e5, 0.02, 0.6  # band centre: filter gain 1
    f = a * np.cos(w * t) + 1e5 * np.sin(2.0 * t)  # plus a load outside the band
    v = b * np.cos(w * t - phi)
    assert band_power(t, f, v, 0.1, 0.25) == pytest.approx(a * b * math.cos(phi) / 2, rel=0.01)
    assert band_power(t, f, -v, 0.1, 0.25) < 0.0  # taking energy out of the mode


def test_delay_is_an_all_pass_with_the_pade_phase():
    tau, n = 1.5, 8
    A, B, C, D = delay_ss(tau, n)
    assert A.shape == (n, n) and np.all(np.linalg.eigvals(A).real < 0)
    for w in (0.1, 1.0, 3.0):
        h = (C @ np.linalg.solve(1j * w * np.eye(n) - A, B) + D)[0, 0]
        assert abs(h) == pytest.approx(1.0, abs=1e-12)
        want = -2 * n * math.atan(w * tau / (2 * n))  # the cascade's exact phase
        assert np.angle(h * np.exp(-1j * want)) == pytest.approx(0.0, abs=1e-9)
    assert -2 * n * math.atan(0.1 * tau / (2 * n)) == pytest.approx(-0.1 * tau, rel=1e-3)
    with pytest.raises(ValueError, match="tau"):
        delay_ss(0.0)


def test_delayed_rates_hook_delays_only_roll_and_pitch_rates():
    sys0 = delayed_rates(0.0, gain=0.8)
    assert sys0.A.shape == (0, 0)
    expect = np.zeros((12, 18))
    expect[:, :12] = np.eye(12)
    expect[9, 9] = expect[10, 10] = 0.8
    np.testing.assert_array_equal(sys0.D, expect)
    sys1 = delayed_rates(1.5, sections=4)
    assert sys1.A.shape == (8, 8)
    # steady state (s = 0): unit gain on every channel, p and q included
    dc = sys1.D - sys1.C @ np.linalg.solve(sys1.A, sys1.B)
    np.testing.assert_allclose(dc, np.hstack([np.eye(12), np.zeros((12, 6))]), atol=1e-12)


def test_equal_share_power_is_n_units_at_a_share_each():
    unit = cyberrig1_thrusters()[0]
    tau = np.array([[3.0e6, 4.0e6, 0.0], [0.0, 0.0, 1e7]])  # |F| = 5 MN, then a pure moment
    p = equal_share_power(tau, unit, 8)
    assert p[0] == pytest.approx(8 * float(propeller_power(5.0e6 / 8, unit)), rel=1e-12)
    assert p[1] == 0.0
    # the |T|^(3/2) law: sharing among more units takes less power, as n^(-1/2)
    assert equal_share_power(tau, unit, 2)[0] == pytest.approx(2.0 * p[0], rel=1e-12)
