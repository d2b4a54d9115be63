"""Sensors: noise and drift statistics, latency, faults, seeding, wind, bad input."""

import numpy as np
import pytest
from pydantic import ValidationError

from posmoor.sensors import (
    Gyro,
    GyroConfig,
    PositionReference,
    PositionSensorConfig,
    SensorsConfig,
    WindSensor,
    WindSensorConfig,
)
from posmoor.sensors.base import GaussMarkov
from posmoor.sensors.config import resolve_sample_time
from posmoor.signals import open_bus


def _drive(block, n, h, eta_fn=lambda t: np.zeros(6), nu_fn=lambda t: np.zeros(6)):
    bus = open_bus([block])
    inputs = {"eta": eta_fn, "nu": nu_fn}
    block.reset(0.0, bus)
    key = next(iter(block.outputs))
    out = []
    for k in range(n):
        t = k * h
        for name in block.inputs:
            if name in inputs:  # optional inputs (an injected fault) keep their default
                bus[name] = inputs[name](t)
        block.update(t, bus)
        out.append(np.array(bus[key]))
    return np.array(out)


def test_position_noise_and_drift_statistics():
    cfg = PositionSensorConfig(noise_std=[0.5, 0.5, 0.2, 1e-3, 1e-3, 2e-3])
    y = _drive(PositionReference(cfg, 1.0, seed=7), 20000, 1.0)
    std = y.std(axis=0)
    print("position noise std", std)
    np.testing.assert_allclose(std, cfg.noise_std, rtol=0.03)
    # Gauss-Markov drift: stationary std and lag-1 correlation exp(-h/T)
    rng = np.random.default_rng(3)
    gm = GaussMarkov(np.array([2.0]), T=50.0, h=1.0, rng=rng)
    b = np.array([gm.step()[0] for _ in range(200000)])
    rho = np.corrcoef(b[:-1], b[1:])[0, 1]
    print(f"GM std {b.std():.3f} (2.0), lag-1 corr {rho:.4f} ({np.exp(-1 / 50):.4f})")
    assert abs(b.std() / 2.0 - 1) < 0.05
    assert abs(rho - np.exp(-1 / 50)) < 2e-3


def test_latency_is_a_delay_of_whole_samples():
    cfg = PositionSensorConfig(latency_samples=3)
    y = _drive(PositionReference(cfg, 0.5, seed=1), 20, 0.5, eta_fn=lambda t: np.full(6, t))
    np.testing.assert_allclose(y[3:, 0], np.arange(17) * 0.5)


def test_dropout_nan_freeze_hold_and_3dof():
    cfg = PositionSensorConfig(
        dofs="3dof",
        noise_std=[0.1] * 6,
        faults=[
            {"kind": "dropout", "start": 10, "end": 20},
            {"kind": "freeze", "start": 30, "end": 40},
        ],
    )
    y = _drive(PositionReference(cfg, 1.0, seed=1), 50, 1.0)
    assert np.all(np.isnan(y[:, [2, 3, 4]]))
    assert np.all(np.isnan(y[10:20]))
    assert np.all(np.isfinite(y[:10][:, [0, 1, 5]]))
    np.testing.assert_array_equal(y[30:40], np.repeat(y[29:30], 10, axis=0))
    assert not np.allclose(y[40], y[29])


def test_seed_splitting_keeps_streams_independent():
    cfg = PositionSensorConfig(noise_std=[1.0] * 6)
    a = _drive(PositionReference(cfg, 1.0, seed=1), 50, 1.0)
    b = _drive(PositionReference(cfg, 1.0, seed=1), 50, 1.0)
    c = _drive(PositionReference(cfg, 1.0, seed=2), 50, 1.0)
    np.testing.assert_array_equal(a, b)
    assert not np.allclose(a, c)
    g = _drive(Gyro(GyroConfig(enabled=True, noise_std=[1.0] * 3), 1.0, seed=1), 50, 1.0)
    assert not np.allclose(g[:, 3:], a[:, :3])  # its own stream, not the position's


def test_gyro_measures_rates_with_bias():
    cfg = GyroConfig(enabled=True, noise_std=[1e-3] * 3, bias_std=[1e-2] * 3)
    y = _drive(Gyro(cfg, 0.1, seed=4), 3000, 0.1, nu_fn=lambda t: np.r_[0, 0, 0, 0.05, 0, 0])
    assert np.all(np.isnan(y[:, :3]))
    e = y[:, 3:] - [0.05, 0, 0]
    assert np.all(np.abs(e.mean(axis=0)) < 0.05)  # the drift is bounded by its std
    assert np.std(np.diff(e, axis=0)) < 3e-3


def test_wind_sensor_reads_the_plant_wind():
    wind_half = np.linspace(10.0, 20.0, 41)
    sensor = WindSensor(WindSensorConfig(enabled=True), 0.5, 1, wind_half, 0.5, 190.0)
    y = _drive(sensor, 20, 0.5)
    np.testing.assert_allclose(y[:, 0], wind_half[0:40:2])
    np.testing.assert_allclose(y[:, 1], np.deg2rad(190.0))


def test_bad_input_names_the_field():
    with pytest.raises(ValidationError, match="noise_std"):
        PositionSensorConfig(noise_std=[0.1, -0.1, 0, 0, 0, 0])
    with pytest.raises(ValidationError, match="speed_noise_std"):
        SensorsConfig(wind={"speed_noise_std": -1.0})
    with pytest.raises(ValidationError, match="extra"):
        SensorsConfig(position={"nosie_std": [0.0] * 6})
    with pytest.raises(ValueError, match=r"sensors.gyro.sample_time = 0.1 s is shorter"):
        resolve_sample_time(0.1, 0.2, "sensors.gyro.sample_time")
    with pytest.raises(ValueError, match="whole multiple"):
        resolve_sample_time(0.3, 0.2, "sensors.position.sample_time")
    with pytest.raises(ValidationError, match="end"):
        PositionSensorConfig(faults=[{"start": 10, "end": 5}])


def test_tension_sensor_reads_the_lines_with_its_noise():
    import posmoor

    res = posmoor.simulate(
        "default",
        overrides=[
            "duration=600",
            "sensors={position: {enabled: false}, tension: {enabled: true, "
            "sample_time: 1.0, relative_noise_std: 0.01}}",
        ],
    )
    ds = res.dataset
    y = ds.y_tension.values[::5]
    true = ds.line_tension_fairlead.values[::5]
    rel = (y - true) / true
    assert ds.y_tension.dims == ("time", "line")
    # 1 % relative white noise: sample std within 10 % of 0.01, mean near zero
    assert abs(np.nanstd(rel) / 0.01 - 1) < 0.1 and abs(np.nanmean(rel)) < 2e-3


def test_tension_sensor_needs_lines():
    import pytest

    import posmoor
    from posmoor.scenario.loader import ScenarioError

    with pytest.raises(ScenarioError, match="needs a mooring with lines"):
        posmoor.simulate(
            "default",
            overrides=[
                "duration=10",
                "mooring={type: linear, natural_periods: {surge: 166, sway: 157, yaw: 139}}",
                "sensors={tension: {enabled: true}}",
            ],
        )


def test_block_draws_are_the_per_sample_stream():
    """NormalDraws hands out, row by row, the numbers one standard_normal(size) call per
    sample would give (across block refills), so the compiled sensors keep the streams."""
    from posmoor.sensors.base import NormalDraws

    a, b = np.random.default_rng(11), np.random.default_rng(11)
    d = NormalDraws(a, 3, block=7)
    got = np.array([d.take().copy() for _ in range(50)])
    want = np.array([b.standard_normal(3) for _ in range(50)])
    np.testing.assert_array_equal(got, want)


def test_compiled_sensor_samples_are_the_numpy_formula_bit_for_bit():
    """The gyro and the position reference (one compiled call per sample) give, sample by
    sample, what their NumPy model y = x + b + s n (Gauss-Markov b, white n) gives on the
    same seeded streams, for 6-DOF and 3-DOF references with drift."""
    from posmoor.seeding import rng_for

    n, h = 300, 0.4
    rng = np.random.default_rng(5)
    eta = rng.standard_normal((n, 6))
    for dofs in ("6dof", "3dof"):
        cfg = PositionSensorConfig(dofs=dofs, bias_std=[0.5, 0.4, 0.1, 1e-3, 1e-3, 2e-3])
        y = _drive(PositionReference(cfg, h, seed=4), n, h, eta_fn=lambda t: eta[round(t / h)])
        noise = rng_for(4, "sensors.position.noise")
        gm = GaussMarkov(np.asarray(cfg.bias_std), cfg.bias_time_constant, h,
                         rng_for(4, "sensors.position.bias"))  # fmt: skip
        mask = np.ones(6, bool) if dofs == "6dof" else np.isin(np.arange(6), (0, 1, 5))
        for k in range(n):
            v = np.asarray(cfg.noise_std) * noise.standard_normal(6)
            want = eta[k] + gm.step() + v
            want[~mask] = np.nan
            np.testing.assert_array_equal(y[k], want)
    gcfg = GyroConfig(bias_std=[1e-4, 2e-4, 3e-4])
    y = _drive(Gyro(gcfg, 0.2, seed=2), n, 0.2, nu_fn=lambda t: eta[round(t / 0.2)])
    noise = rng_for(2, "sensors.gyro.noise")
    gm = GaussMarkov(np.asarray(gcfg.bias_std), gcfg.bias_time_constant, 0.2,
                     rng_for(2, "sensors.gyro.bias"))  # fmt: skip
    for k in range(n):
        v = np.asarray(gcfg.noise_std) * noise.standard_normal(3)
        np.testing.assert_array_equal(y[k, 3:], eta[k, 3:] + gm.step() + v)
        assert np.all(np.isnan(y[k, :3]))
