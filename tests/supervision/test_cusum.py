"""CUSUM: Siegmund's run lengths against published tables, the designed false-alarm rate on
long fault-free residuals, and the detection delay of a given change."""

import numpy as np
import pytest
from scipy.signal import lfilter

from posmoor.supervision.cusum import (
    Cusum,
    design_threshold,
    detection_delay,
    integral_time_scale,
    siegmund_arl,
)


@pytest.mark.parametrize(
    ("h", "shift", "arl_two_sided"),
    # Montgomery, Introduction to Statistical Quality Control (6th ed.), Table 9.3:
    # two-sided tabular CUSUM with k = 0.5 (Markov-chain values)
    [(4.0, 0.0, 168.0), (4.0, 1.0, 8.38), (5.0, 0.0, 465.0), (5.0, 1.0, 10.4)],
)
def test_siegmund_matches_published_run_lengths(h, shift, arl_two_sided):
    if shift == 0.0:
        arl = 0.5 * siegmund_arl(h, 0.5, 0.0)  # two sides share the false alarms
    else:
        arl = siegmund_arl(h, 0.5, shift)  # the far side never alarms
    assert arl == pytest.approx(arl_two_sided, rel=0.03)


def test_designed_false_alarm_rate_on_long_fault_free_residual():
    rng = np.random.default_rng(7)
    ts = 0.5  # [s]
    t_fa = 600.0  # [s] chosen short so that 1e6 samples hold ~830 false alarms
    h = design_threshold(2.0, t_fa, ts, two_sided=True)
    c = Cusum(sigma=3.0, shift=2.0, threshold=h, mean=10.0)
    x = 10.0 + 3.0 * rng.standard_normal(1_000_000)
    n_alarms = int(c.run(x).sum())
    measured = x.size * ts / n_alarms
    # Poisson count: 3.5 sigma band of sqrt(830) ~ 12 %; Siegmund is good to a few per cent
    assert measured == pytest.approx(t_fa, rel=0.15)


def test_no_false_alarm_in_24_hours_at_a_ten_year_design():
    rng = np.random.default_rng(11)
    ts = 1.0
    h = design_threshold(2.0, 3.15e8, ts, two_sided=True)
    c = Cusum(sigma=1.0, shift=2.0, threshold=h)
    for _ in range(5):  # 5 x 24 h: P(any alarm) ~ 5 * 86400 / 3.15e8 = 0.14 %
        assert not c.run(rng.standard_normal(86_400)).any()
        c.reset()


def test_detection_delay_of_a_mean_change():
    rng = np.random.default_rng(3)
    ts, shift = 1.0, 2.0
    h = design_threshold(shift, 3.15e8, ts, two_sided=True)
    delays = []
    for _ in range(400):
        c = Cusum(sigma=1.0, shift=shift, threshold=h)
        z = rng.standard_normal(200) + 2.0  # the change starts at sample 0
        delays.append(np.argmax(c.run(z)) + 1)
    expected = detection_delay(h, shift, 2.0, ts)
    assert np.mean(delays) == pytest.approx(expected, rel=0.05)
    assert 8.0 < expected < 14.0  # ~ h/(shift/2) + overshoot: a few tens of seconds at most


def test_step_and_run_agree_and_nan_is_ignored():
    rng = np.random.default_rng(0)
    x = rng.standard_normal(500) + np.r_[np.zeros(250), np.full(250, 1.5)]
    a = Cusum(1.0, 1.0, 4.0)
    b = Cusum(1.0, 1.0, 4.0)
    ra = a.run(x)
    rb = []
    for v in x:
        alarm = bool(b.step(v)[0])
        rb.append(alarm)
        if alarm:
            b.reset()
    assert np.array_equal(ra, np.array(rb))
    before = b.statistic.copy()
    b.step(np.nan)
    assert np.array_equal(b.statistic, before)


def _gauss_markov(rng, n, dt, tau):
    """Unit-variance first-order Gauss-Markov record (AR(1) filter of white noise)."""
    a = np.exp(-dt / tau)
    x, _ = lfilter([np.sqrt(1.0 - a * a)], [1.0, -a], rng.standard_normal(n), zi=[0.0])
    return x[1000:]  # drop the start-up transient


def test_integral_time_scale_of_a_gauss_markov_residual():
    x = _gauss_markov(np.random.default_rng(8), 400_000, 0.5, 20.0)
    assert integral_time_scale(x, 0.5) == pytest.approx(20.0, rel=0.15)


def test_sampling_a_correlated_residual_every_three_time_scales_keeps_the_design():
    """The white-sample design holds on a Gauss-Markov residual decimated to 3 tau."""
    rng = np.random.default_rng(9)
    dt, tau = 1.0, 5.0
    x = _gauss_markov(rng, 3_000_000, dt, tau)
    ts = 3.0 * integral_time_scale(x[:200_000], dt)
    step = max(1, int(round(ts / dt)))
    t_fa = 600.0 * step  # ~ 600 decimated samples between false alarms
    h = design_threshold(2.0, t_fa, step * dt, two_sided=True)
    alarms = Cusum(1.0, 2.0, h).run(x[::step]).sum()
    measured = x.size * dt / alarms
    # correlation exp(-3) between samples: the rate stays within 30 % of the design
    assert measured == pytest.approx(t_fa, rel=0.3)
    # while the undecimated record at the same per-sample design alarms far too often
    h1 = design_threshold(2.0, 600.0, dt, two_sided=True)
    fast = x.size * dt / Cusum(1.0, 2.0, h1).run(x).sum()
    assert fast < 0.2 * 600.0
