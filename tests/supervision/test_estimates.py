"""Mean environmental load from the observer's bias, and tension margins."""

import math

import numpy as np
import pytest

from posmoor.supervision.estimates import MeanEnvironmentEstimator, tension_margins


def test_tension_margins():
    m = tension_margins(np.array([0.0, 3.6e6, 7.2e6, np.nan]), np.full(4, 7.2e6))
    assert m[:3].tolist() == [1.0, 0.5, 0.0] and np.isnan(m[3])
    with pytest.raises(ValueError, match="mbl"):
        tension_margins(np.ones(2), np.array([1.0, 0.0]))


def test_mean_load_of_a_noisy_bias_and_its_first_order_response():
    rng = np.random.default_rng(0)
    est = MeanEnvironmentEstimator(time_constant=300.0)
    load = np.array([-2.0e6, 1.0e6, 0.0, 0.0, 0.0, 5.0e6])
    t = np.arange(0.0, 7200.0, 1.0)
    for tk in t:
        out = est.step(tk, load + rng.normal(0.0, 3e5, 6))
    # white noise of 0.3 MN averaged over ~2 tau = 600 samples: std ~ 0.3/sqrt(600) MN
    assert out[:3] == pytest.approx(load[[0, 1, 5]], abs=5 * 3e5 / math.sqrt(600))
    assert out[3] == pytest.approx(math.hypot(-2.0e6, 1.0e6), rel=0.02)
    # a step of the load: after one time constant 63 % of it is seen (first-order low-pass)
    step = np.array([1.0e6, 0.0, 0.0])
    base = est.mean.copy()
    for tk in np.arange(7200.0, 7500.0 + 1e-9, 1.0):
        est.step(tk, base + step)
    assert (est.mean - base)[0] / 1.0e6 == pytest.approx(1.0 - math.exp(-1.0), abs=0.01)
