"""Passive observer and EKF against the facts they must show (posmoor issue 5)."""

import numpy as np
import pytest

from posmoor.constants import DOF_NAMES
from posmoor.navigation import (
    ControlPlantModel,
    ExtendedKalmanFilter,
    ObserverConfig,
    PassiveObserver,
    PassivityError,
    build_blocks,
    resolve_passive_gains,
)
from posmoor.navigation.blocks import ekf_noise
from posmoor.navigation.model import (
    bias_steady_state_ratio,
    error_phase_deg,
    full_error_matrix,
    npo_rhs,
)
from posmoor.sensors import PositionReference, PositionSensorConfig, SensorsConfig
from posmoor.signals import open_bus
from posmoor.simulation.engine import Simulation, build_plant
from posmoor.vessel.kinematics import Jpsi
from tests.navigation.helpers import calm, linear_default

LEVER = np.array([1, 1, 1, 40, 40, 40.0])  # rotation errors weighted as 40 m arcs


@pytest.fixture(scope="module")
def full():
    sc = linear_default()
    plant = build_plant(sc.model_copy(update={"duration": 10.0}), 10)
    model = ControlPlantModel.from_plant(plant)
    return sc, plant, model, resolve_passive_gains(ObserverConfig(), sc, model)


def test_tuning_rules_eq_3_15_errata_17(full):
    sc, _, model, g = full
    wo = 2 * np.pi / sc.waves.tp
    np.testing.assert_allclose(g.omega_o, wo)
    np.testing.assert_allclose(np.diag(g.K1[:6]), -2 * (1.0 - 0.1) * 1.5)  # w_c / w_o = 1.5
    np.testing.assert_allclose(np.diag(g.K1[6:]), 2 * wo * (1.0 - 0.1))  # K1[i+6]
    np.testing.assert_allclose(g.K2, 1.5 * wo)
    np.testing.assert_allclose(g.K3 / g.K4, 0.1 * wo)


def test_default_gains_are_passive_over_the_band(full):
    _, _, model, g = full
    w = np.logspace(-4, 1, 3000)
    for i, dof in enumerate(DOF_NAMES):
        ph = error_phase_deg(g, model, i, w)
        print(f"{dof}: error-dynamics phase {ph.min():.1f} .. {ph.max():.1f} deg")
        assert np.all(np.abs(ph) < 90.0), dof


def test_gains_breaking_eq_3_16_are_refused_naming_the_dof(full):
    sc, _, model, _ = full
    cfg = ObserverConfig(omega_b=[0.08, 0.08, 0.08, 0.08, 2.0, 0.08])
    with pytest.raises(PassivityError, match=r"pitch: K3/K4 = 2 rad/s is not below omega_o"):
        resolve_passive_gains(cfg, sc, model)
    cfg = ObserverConfig(omega_c=[0.5] + [1.2] * 5)
    with pytest.raises(ValueError, match=r"surge: omega_o = 0.8 rad/s is not below omega_c"):
        resolve_passive_gains(cfg, sc, model)


def _run(sc, blocks):
    sim = Simulation(sc, blocks=blocks)
    return sim, sim.run().dataset


@pytest.mark.parametrize("kind", ["passive", "ekf"])
def test_error_decays_exponentially_from_any_initial_error(kind):
    sc = calm(duration=500.0, dt=0.5, output={"interval": 0.5})
    plant = build_plant(sc, 10)
    model = ControlPlantModel.from_plant(plant)
    cfg = ObserverConfig(kind=kind)
    g = resolve_passive_gains(cfg, sc, model, check=(kind == "passive"))
    rng = np.random.default_rng(11)
    x0 = np.zeros(30)
    x0[12:18] = rng.normal(0, 1, 6) * np.r_[5, 5, 1, 0.02, 0.02, 0.05]  # eta_hat
    x0[24:30] = rng.normal(0, 1, 6) * np.r_[0.1, 0.1, 0.05, 2e-3, 2e-3, 2e-3]  # nu_hat
    x0[18:24] = rng.normal(0, 1, 6) * np.diag(model.M) * 1e-3 / LEVER  # b_hat
    pos = PositionReference(PositionSensorConfig(), 0.5, sc.seed)
    if kind == "passive":
        obs = PassiveObserver(model, g, 0.5, x0=x0)
        A = np.zeros((30, 30))
        Minv = np.linalg.inv(model.M)
        for j in range(30):  # linearised observer at rest, y = 0: the error dynamics
            d = np.zeros(30)
            d[j] = 1e-6
            A[:, j] = (
                npo_rhs(d, np.zeros(6), np.ones(6), np.zeros(6), g, model, Minv, g.Aw)
                - npo_rhs(-d, np.zeros(6), np.ones(6), np.zeros(6), g, model, Minv, g.Aw)
            ) / 2e-6
        predicted = -np.linalg.eigvals(A).real.max()
    else:
        q = ekf_noise(cfg, SensorsConfig(), sc, model, g)
        obs = ExtendedKalmanFilter(model, g.omega_o, g.lam, g.T_b, *q, 0.5, x0=x0)
        predicted = None
    _, ds = _run(sc, [pos, obs])
    e = np.linalg.norm((ds.eta_hat.values - ds.eta.values) * LEVER, axis=1)
    t = ds.time.values
    # Fit the decay rate on the part of the record between 1e-2 and 1e-7 of the start.
    sel = (e < 1e-2 * e[0]) & (e > 1e-7 * e[0])
    rate = -np.polyfit(t[sel], np.log(e[sel]), 1)[0]
    print(
        f"{kind}: initial error {e[0]:.3g}, after {t[-1]:.0f} s {e[-1]:.3g}; measured "
        f"decay rate {rate:.4f} 1/s"
        + (f", slowest eigenvalue of the error dynamics {predicted:.4f} 1/s" if predicted else "")
    )
    assert e[-1] < 1e-6 * e[0]
    # exponential: the envelope of log e is a straight line (every 100 s block shrinks)
    blocks = [e[(t >= a) & (t < a + 100)].max() for a in range(0, 400, 100)]
    assert all(b2 < 0.5 * b1 for b1, b2 in zip(blocks, blocks[1:], strict=False))
    if predicted is not None:
        assert 0.7 * predicted < rate < 2.0 * predicted


def test_wave_filter_removes_20_db_at_the_tuned_frequency(full):
    """Pure first-order wave motion at omega_o in every DOF, straight into the observer."""
    sc, _, model, g = full
    h, wo = 0.2, g.omega_o[0]
    amp = np.r_[2.0, 2.0, 1.0, 0.02, 0.02, 0.01]
    obs = PassiveObserver(model, g, h, init_from_first_fix=False)
    bus = open_bus([obs], tau_thrusters=np.zeros(6))
    obs.reset(0.0, bus)
    n = int(1200 / h)
    eta_hat = np.empty((n, 6))
    t = np.arange(n) * h
    for k in range(n):
        bus["y_position"] = amp * np.sin(wo * t[k])
        obs.update(t[k], bus)
        eta_hat[k] = bus["eta_hat"]
    s = t > 600  # after the transients
    basis = np.c_[np.sin(wo * t[s]), np.cos(wo * t[s])]
    a_hat = np.linalg.norm(np.linalg.lstsq(basis, eta_hat[s], rcond=None)[0], axis=0)
    att = 20 * np.log10(a_hat / amp)
    print(
        "wave-frequency content of eta_hat relative to y [dB]:",
        dict(zip(DOF_NAMES, np.round(att, 1), strict=True)),
    )
    assert np.all(att < -20.0)


def _equilibrium_scenario(duration):
    """Current 0.8 m/s and a steady (gust-free) wind; the rig starts at its mean offset."""
    changes = dict(
        waves={"spectrum": "none"},
        current={"speed": 0.8},
        wind={"speed": 15.0, "gusts": False},
        dt=0.2,
        output={"interval": 1.0},
    )
    sc0 = linear_default(**changes, duration=2.0)
    ds0 = Simulation(sc0).run().dataset
    tau = (ds0.tau_current + ds0.tau_wind).values[0]
    plant = build_plant(sc0, 10)
    G = plant.vessel.G + plant.mooring.G_mo
    G[2, 2] = G[2, 2] or 1.0
    eta = np.linalg.solve(G + np.diag([0, 0, 0, 0, 0, 1e-6]), tau)
    init = {"position": list(eta[:3]), "angles_deg": list(np.rad2deg(eta[3:]))}
    return linear_default(**changes, duration=duration, initial=init)


def test_bias_converges_to_the_true_mean_load():
    sc = _equilibrium_scenario(600.0)
    sim = Simulation(sc)
    blocks = build_blocks(
        SensorsConfig(position={"sample_time": 1.0}), ObserverConfig(), sc, sim.plant
    )
    model = blocks[-1].model
    g = blocks[-1].gains
    Tc = {
        d: 1.0 / -np.linalg.eigvals(full_error_matrix(g, model, i)).real.max()
        for i, d in enumerate(DOF_NAMES)
    }
    _, ds = _run(sc, blocks)
    true = (ds.tau_current + ds.tau_wind).values
    psi = ds.eta.values[:, 5]
    b_body = np.array([Jpsi(p).T @ b for p, b in zip(psi, ds.bias_hat.values, strict=True)])
    t = ds.time.values
    ratio = bias_steady_state_ratio(g, model)
    for i in (0, 1):
        d = DOF_NAMES[i]
        after = t >= 5 * Tc[d]
        rel = np.abs(b_body[after, i] / true[after, i] - 1).max()
        print(
            f"{d}: true load {true[-1, i]:.4g} N, b_hat {b_body[-1, i]:.4g} N, max error "
            f"after 5 T_c = {5 * Tc[d]:.0f} s: {100 * rel:.3f} % (predicted steady shortfall "
            f"of the Markov bias model {100 * (1 - ratio[i]):.3f} %)"
        )
        assert rel < 0.02
        assert abs(b_body[-1, i] / true[-1, i] - ratio[i]) < 2e-3
    # the moments are tiny; their bias error must be small against the force scale x 40 m
    scale = np.abs(true[-1, :2]).max() * 40
    assert np.all(np.abs(b_body[-1, 3:] - true[-1, 3:]) < 0.02 * scale)


def test_ekf_bias_converges_too():
    sc = _equilibrium_scenario(800.0)
    sim = Simulation(sc)
    blocks = build_blocks(
        SensorsConfig(position={"sample_time": 1.0}), ObserverConfig(kind="ekf"), sc, sim.plant
    )
    _, ds = _run(sc, blocks)
    true = (ds.tau_current + ds.tau_wind).values[-1]
    b = ds.bias_hat.values[-1]
    print(f"EKF: true surge/sway load {true[:2]}, b_hat {b[:2]}")
    np.testing.assert_allclose(b[:2], true[:2], rtol=0.02)


def test_dropout_dead_reckoning_and_recovery():
    """30 s without position fixes under gusting wind and current (loads the model lacks)."""
    t0, t1 = 900.0, 930.0
    sc = linear_default(
        waves={"spectrum": "none"},
        current={"speed": 0.8},
        wind={"speed": 15.0, "gusts": True},
        duration=1100.0,
        dt=0.2,
        output={"interval": 1.0},
    )
    sens = SensorsConfig(
        position={
            "sample_time": 1.0,
            "noise_std": [0.05] * 3 + [1e-4] * 3,
            "faults": [{"kind": "dropout", "start": t0, "end": t1}],
        }
    )
    sim = Simulation(sc)
    blocks = build_blocks(sens, ObserverConfig(), sc, sim.plant)
    g, model = blocks[-1].gains, blocks[-1].model
    _, ds = _run(sc, blocks)
    t = ds.time.values
    e = ds.eta_hat.values - ds.eta.values
    env = (ds.tau_current + ds.tau_wind).values
    assert np.all(np.isnan(ds.y_position.values[(t >= t0) & (t < t1)]))
    k0 = int(np.searchsorted(t, t0))
    ev = ds.nu_hat.values[k0] - ds.nu.values[k0]
    win = (t >= t0) & (t <= t1)
    s = t[win] - t0
    for i in (0, 1):
        d = DOF_NAMES[i]
        # Dead-reckoning bound: initial position and velocity errors grow linearly, the
        # unmodelled load (true load minus the frozen bias estimate) as a constant push.
        dF = np.abs(env[win, i] - ds.bias_hat.values[k0, i]).max()
        bound = np.abs(e[k0, i]) + np.abs(ev[i]) * s + 0.5 * dF / model.M[i, i] * s**2
        got = np.abs(e[win, i])
        Tc = 1.0 / -np.linalg.eigvals(full_error_matrix(g, model, i)).real.max()
        before = np.abs(e[(t > t0 - 200) & (t < t0), i]).max()
        peak = got.max()
        post = t >= t1
        back = t[post][np.argmax(np.abs(e[post, i]) <= before)] - t1
        late = (t > t1 + back) & (t <= t1 + 3 * Tc)
        overshoot = np.abs(e[late, i]).max() if late.any() else 0.0
        settled = np.abs(e[t >= t1 + 5 * Tc, i]).max()
        print(
            f"{d}: error before {before:.3f} m, worst in dropout {peak:.3f} m (predicted "
            f"dead-reckoning bound {bound.max():.3f} m); back inside the pre-dropout band "
            f"{back:.1f} s after the fixes return (time constant {Tc:.1f} s), overshoot "
            f"{overshoot:.3f} m, after 5 time constants {settled:.3f} m"
        )
        assert np.all(got <= bound + 1e-9)
        assert back <= Tc
        assert settled <= 1.2 * before
