"""Redundant gyrocompasses (issue 13): per-unit noise and slow error, own streams, the
position sensors' fault model on the heading of the unit the fault names, bad input."""

import numpy as np
import pytest
from pydantic import ValidationError

from posmoor.sensors.config import GyrocompassConfig
from posmoor.sensors.gyrocompass import Gyrocompasses
from tests.sensors.test_sensors import _drive

H = 0.4  # [s]


def _heading(t):
    return np.array([0.0, 0.0, 0.0, 0.0, 0.0, 0.3 + 1e-3 * t])


def test_units_have_their_own_noise_and_streams():
    cfg = GyrocompassConfig(count=3, noise_std=[1e-3, 2e-3, 4e-3])
    y = _drive(Gyrocompasses(cfg, H, seed=5), 20000, H, eta_fn=_heading)
    t = np.arange(20000) * H
    err = y - (0.3 + 1e-3 * t)[:, None]
    np.testing.assert_allclose(err.std(axis=0), cfg.noise_std, rtol=0.03)
    # independent units: their errors are uncorrelated (|rho| < 4 / sqrt(n))
    rho = np.corrcoef(err.T)
    assert np.all(np.abs(rho[np.triu_indices(3, 1)]) < 4 / np.sqrt(20000))
    # adding a fourth unit does not change the first three's numbers (streams per unit)
    cfg4 = GyrocompassConfig(count=4, noise_std=[1e-3, 2e-3, 4e-3, 1e-3])
    y4 = _drive(Gyrocompasses(cfg4, H, seed=5), 200, H, eta_fn=_heading)
    np.testing.assert_array_equal(y4[:, :3], y[:200])


def test_a_fault_hits_the_unit_it_names_only():
    rate = 2e-4  # [rad/s]
    faults = [
        {"unit": 2, "kind": "drift", "start": 10.0, "end": 30.0, "rate": [0, 0, 0, 0, 0, rate]},
        {"unit": 3, "kind": "freeze", "start": 20.0, "end": 40.0},
        {"unit": 1, "kind": "jump", "start": 5.0, "end": 6.0, "offset": [0, 0, 0, 0, 0, 0.1]},
    ]
    base = dict(count=3, noise_std=[1e-3], bias_std=[5e-4], bias_time_constant=100.0)
    clean = _drive(Gyrocompasses(GyrocompassConfig(**base), H, 2), 150, H, eta_fn=_heading)
    cfg = GyrocompassConfig(**base, faults=faults)
    y = _drive(Gyrocompasses(cfg, H, 2), 150, H, eta_fn=_heading)
    t = np.arange(150) * H
    d = y - clean
    drift = (t >= 10.0) & (t < 30.0)
    np.testing.assert_allclose(d[drift, 1], rate * (t[drift] - 10.0), atol=1e-15)
    assert np.all(d[~drift, 1] == 0.0)
    frozen = (t >= 20.0) & (t < 40.0)
    assert np.all(y[frozen, 2] == clean[np.flatnonzero(frozen)[0] - 1, 2])
    jump = (t >= 5.0) & (t < 6.0)
    np.testing.assert_allclose(d[jump, 0], 0.1, atol=1e-15)
    assert np.all(d[~jump, 0] == 0.0)


def test_bad_gyrocompass_input_names_the_field():
    with pytest.raises(ValidationError, match=r"faults\[0\]\.unit = 3, but count = 2"):
        GyrocompassConfig(count=2, faults=[{"unit": 3, "kind": "dropout", "start": 0, "end": 1}])
    with pytest.raises(ValidationError, match=r"noise_std has 2 entries for count = 3"):
        GyrocompassConfig(count=3, noise_std=[1e-3, 1e-3])
    with pytest.raises(ValidationError, match=r"unit"):
        GyrocompassConfig(count=2, faults=[{"unit": 0, "kind": "dropout", "start": 0, "end": 1}])
