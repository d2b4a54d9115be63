"""Static equilibrium under the mean environment and the start-up rule (issue 11 item 1)."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import root

import posmoor
from posmoor.environment.wind import load_wind_coefficients, npd_variance, wind_load
from posmoor.simulation.engine import build_plant
from posmoor.simulation.initial import (
    STARTUP_PERIODS,
    mean_square_wind,
    ramp_duration,
    ramp_factor,
    solve_static_equilibrium,
    startup_duration,
    static_equilibrium,
)
from posmoor.vessel.kinematics import Rzyx


@pytest.fixture(scope="module")
def default():
    sc = posmoor.load_scenario("default")
    return sc, build_plant(sc, 2)


def test_equilibrium_solves_the_earth_frame_force_balance(default):
    # Independent residual in NED: the catenaries' NED load (MooringSystem.force_earth, not the
    # kernel), the hydrostatic restoring and ballast rotated from body axes, and the mean
    # environmental load fixed in NED; solved from scratch by SciPy.
    sc, plant = default
    eq = solve_static_equilibrium(sc, plant)
    system, G = plant.mooring_system, plant.vessel.G
    ballast = np.zeros(6)
    ballast[2:5] = -system.rest_load()[2:5]
    scale = np.array([1e6, 1e6, 1e6, 1e8, 1e8, 1e8])

    def balance(e):
        R = Rzyx(e[3], e[4], e[5])
        hyd = ballast - G @ e
        return (
            system.force_earth(e) + np.concatenate((R @ hyd[:3], R @ hyd[3:])) + eq.load_ned
        ) / scale

    sol = root(balance, np.zeros(6), method="hybr", tol=1e-13)
    assert np.max(np.abs(balance(sol.x))) < 1e-9
    np.testing.assert_allclose(eq.eta, sol.x, rtol=0, atol=1e-6)
    # The default storm pushes the rig about 7.5 m south (downwind, the mean offset).
    assert -8.0 < eq.eta[0] < -7.0
    # (the catenaries warm-start from their last call: equal to the solver's tolerance)
    np.testing.assert_allclose(static_equilibrium(sc, plant), eq.eta, rtol=0, atol=1e-9)


def test_mean_loads_are_the_peer_functions(default):
    sc, plant = default
    eq = solve_static_equilibrium(sc, plant)
    # Wind: the NumPy wind_load of thesis eq. 2.11 at the rms speed, rig at rest; the NPD
    # gusts add sigma_u^2 to U^2 (about 1.4 % at 15 m/s).
    u2 = mean_square_wind(sc)
    assert u2 / sc.wind.speed**2 == pytest.approx(1.0 + npd_variance(15.0) / 225.0)
    assert 1.005 < u2 / sc.wind.speed**2 < 1.03
    w = plant.vessel.wind
    a = np.deg2rad(sc.wind.direction_deg)
    ref = wind_load(
        -np.sqrt(u2) * np.cos(a),
        -np.sqrt(u2) * np.sin(a),
        load_wind_coefficients(w.coefficients),
        w.frontal_area,
        w.lateral_area,
        w.frontal_height,
        w.lateral_height,
        w.length_overall,
        sc.air_density,
    )
    np.testing.assert_allclose(eq.parts_body["wind"], ref, rtol=1e-12, atol=1e-6)
    # Current: quadratic drag of the hull dominates, so the load grows as speed squared.
    sc2 = posmoor.load_scenario("default", ["current.speed=1.0"])
    eq2 = solve_static_equilibrium(sc2, build_plant(sc2, 2))
    ratio = eq2.parts_body["current"][0] / eq.parts_body["current"][0]
    assert 2.0 < ratio <= 4.0 + 1e-9
    # Wave drift: zero without second-order loads, and pushes with the waves (south).
    assert eq.parts_body["wave_drift"][0] < 0.0
    sc3 = posmoor.load_scenario("default", ["waves.second_order=false"])
    eq3 = solve_static_equilibrium(sc3, build_plant(sc3, 2))
    assert np.all(eq3.parts_body["wave_drift"] == 0.0)


def test_a_holding_controller_keeps_the_setpoint_and_thrusters_take_the_load():
    sc = posmoor.load_scenario("thesis-study")
    plant = build_plant(sc, 2)
    eq = solve_static_equilibrium(sc, plant)
    assert eq.held
    ref = sc.control.reference
    np.testing.assert_allclose(
        eq.eta[[0, 1, 5]], [ref.setpoint[0], ref.setpoint[1], np.deg2rad(ref.heading_deg)]
    )
    # At the setpoint the lines pull little: the thrust balances the environment.
    R = Rzyx(*eq.eta[3:])
    env_body = R.T @ eq.load_ned[:3]
    lines = plant.mooring_system.force(eq.eta)[:2] if plant.mooring_system else np.zeros(2)
    np.testing.assert_allclose(eq.thrust[:2], -(env_body[:2] + lines), rtol=1e-6, atol=1.0)


def test_startup_rule_and_field():
    sc = posmoor.load_scenario("default")
    periods = {"surge": 150.0, "sway": 140.0, "heave": 20.0, "yaw": 120.0}
    assert startup_duration(sc, periods) == pytest.approx(STARTUP_PERIODS * 150.0)
    short = posmoor.load_scenario("default", ["duration=600"])
    assert startup_duration(short, periods) == pytest.approx(300.0)
    dp = {"surge": np.inf, "sway": np.inf, "heave": 20.0, "yaw": np.inf}
    assert startup_duration(sc, dp) == pytest.approx(60.0)
    given = posmoor.load_scenario("default", ["startup=100"])
    assert startup_duration(given, periods) == 100.0
    from posmoor.scenario.loader import ScenarioError

    with pytest.raises(ScenarioError, match="startup"):
        posmoor.load_scenario("default", ["duration=600", "startup=600"])


@pytest.mark.slow
def test_the_default_storm_starts_at_its_3_hour_mean_offset(default):
    # The run starts at rest at the static equilibrium, and that is the mean offset of the
    # 3-hour storm after the start-up: surge within 2 % (issue 11, "must be shown").
    sc, _ = default
    res = posmoor.simulate(sc)
    ds = res.dataset
    eq = solve_static_equilibrium(sc, res.plant)
    first = ds["eta"].values[0]
    np.testing.assert_allclose(first, eq.eta, rtol=0, atol=1e-9)
    np.testing.assert_array_equal(ds["nu"].values[0], 0.0)
    keep = ds.time.values >= float(ds.attrs["startup_s"])
    mean = ds["eta"].values[keep].mean(axis=0)
    assert first[0] == pytest.approx(mean[0], rel=0.02)
    offset = np.hypot(*mean[:2])
    assert np.hypot(*(mean[:2] - first[:2])) < 0.02 * offset


def test_a_run_starts_at_rest_at_the_equilibrium_and_ramps_the_waves_in():
    sc = posmoor.load_scenario("default", ["duration=200", "output.interval=1.0"])
    res = posmoor.simulate(sc)
    ds = res.dataset
    eq = solve_static_equilibrium(sc, res.plant)
    np.testing.assert_allclose(ds["eta"].values[0], eq.eta, rtol=0, atol=1e-9)
    np.testing.assert_array_equal(ds["nu"].values[0], 0.0)
    assert ds.attrs["initial_mode"] == "equilibrium"
    # default ramp: one period of the slowest moored mode, capped by the start-up
    ramp = ds.attrs["ramp_s"]
    T = max(res.plant.natural_periods[d] for d in ("surge", "sway", "yaw"))
    assert ramp == pytest.approx(min(T, res.startup))
    assert ramp <= res.startup
    # no first-order wave load at t = 0, the full one after the ramp
    w1 = np.abs(ds["tau_wave1"].values[:, 0])
    assert w1[0] == 0.0 and w1[ds.time.values > ramp].max() > 1e5
    # the slow drift starts at its mean, the equilibrium's wave drift (that one at heading 0,
    # the rig's equilibrium yaw is 1e-4 rad)
    drift = eq.parts_body["wave_drift"][:2]
    np.testing.assert_allclose(
        ds["tau_wave2"].values[0, :2], drift, rtol=0, atol=5e-4 * np.linalg.norm(drift)
    )


def test_ramp_in_the_kernel_scales_the_dynamic_loads_about_their_means(default):
    # The kernel's loads at one state with the ramp on, against the same call with it off:
    # first order times r, slow drift and gusts about their means (computed here apart).
    from posmoor.simulation import kernel as K

    sc, plant = default
    ramp, t = 200.0, 50.0
    r = ramp_factor(t, ramp)
    assert r == pytest.approx(0.5 * (1.0 - np.cos(np.pi * t / ramp)))
    x = np.zeros(12)
    x[:6] = [-7.0, -1.0, 0.0, 0.0, 0.0, 0.02]
    u = 17.0  # a gust of 2 m/s on the 15 m/s mean

    def loads(s, wind_u):
        out = np.zeros((K.N_LOADS, 6))
        K.record_state(t, x, wind_u, plant.pack(sc=s), out)
        return out

    off = plant.sc.copy()
    off[K.S_RAMP] = 0.0
    base = loads(off, u)
    on = off.copy()
    on[K.S_RAMP], on[K.S_WIND_MEAN], on[K.S_WIND_VAR] = ramp, 15.0, 3.0
    ramped = loads(on, u)
    np.testing.assert_allclose(ramped[K.L_WAVE1], r * base[K.L_WAVE1], rtol=1e-12, atol=1e-6)
    wt = np.zeros((plant.omega.size, K.N_W, 6))
    K.prepare_waves(x[5], plant.headings, plant.Xre, plant.Xim, plant.Dr, plant.direction, wt)
    mean = (plant.amp**2) @ wt[:, K.W_D, :]
    np.testing.assert_allclose(
        ramped[K.L_WAVE2], mean + r * (base[K.L_WAVE2] - mean), rtol=1e-10, atol=1e-6
    )
    u_r = np.sqrt(15.0**2 + (1.0 - r * r) * 3.0) + r * (u - 15.0)
    np.testing.assert_allclose(ramped[K.L_WIND], loads(off, u_r)[K.L_WIND], rtol=1e-12)
    assert abs(ramped[K.L_WIND][0] - base[K.L_WIND][0]) > 1e-3 * abs(base[K.L_WIND][0])
    # after the ramp, nothing changes
    assert ramp_factor(ramp, ramp) == 1.0 and ramp_factor(0.0, ramp) == 0.0
    assert ramp_factor(1.0, 0.0) == 1.0


def test_initial_mode_equilibrium_or_given():
    from posmoor.scenario.loader import ScenarioError

    assert posmoor.load_scenario("default").initial.resolved_mode == "equilibrium"
    given = posmoor.load_scenario("default", ["initial.position=[3,0,0]"])
    assert given.initial.resolved_mode == "given"
    assert ramp_duration(given, {"surge": 150.0}) == 0.0  # released as given, no ramp
    with pytest.raises(ScenarioError, match=r"initial.position = \[3.0, 0.0, 0.0\] is not used"):
        posmoor.load_scenario("default", ["initial.mode=equilibrium", "initial.position=[3,0,0]"])
    # the start survives a dump (scaling, a re-load, the scenario stored in results.nc)
    for sc in (posmoor.load_scenario("default"), given):
        again = posmoor.scenario.models.Scenario.model_validate(sc.model_dump())
        assert again.initial.resolved_mode == sc.initial.resolved_mode
    assert posmoor.load_scenario(given, ["duration=5"]).initial.resolved_mode == "given"
    assert posmoor.load_scenario("default", []).initial.resolved_mode == "equilibrium"
    # zeros written out are the default: the origin release needs initial.mode given
    zeros = posmoor.load_scenario("default", ["initial.position=[0,0,0]"])
    assert zeros.initial.resolved_mode == "equilibrium"
    with pytest.raises(ScenarioError, match="ramp = 400.0 s is longer than startup = 300.0 s"):
        posmoor.load_scenario("default", ["startup=300", "ramp=400"])
    with pytest.raises(ScenarioError, match="ramp = 500 s is longer than the start-up 300 s"):
        posmoor.simulate(posmoor.load_scenario("default", ["duration=600", "ramp=500"]))
    # a given state is kept: the run starts there
    res = posmoor.simulate(
        posmoor.load_scenario("default", ["duration=2", "initial.position=[3,0,0]"])
    )
    np.testing.assert_array_equal(res.dataset["eta"].values[0], [3, 0, 0, 0, 0, 0])


def test_observer_and_pid_start_converged():
    # thesis-study holds the setpoint: the demand at t = 0 is the equilibrium's mean thrust
    # (integrator filled), the observer's bias the load its model lacks there.
    sc = posmoor.load_scenario("thesis-study", ["duration=10", "output.interval=1.0"])
    res = posmoor.simulate(sc)
    ds = res.dataset
    eq = solve_static_equilibrium(sc, res.plant)
    H = [0, 1, 5]
    np.testing.assert_allclose(ds["tau_demand"].values[0, H], eq.thrust[H], rtol=1e-6, atol=1.0)
    np.testing.assert_allclose(ds["eta_hat"].values[0], eq.eta, atol=1e-12)
    # the bias stands for the environment the thrust balances (earth-fixed, heading 0)
    np.testing.assert_allclose(ds["bias_hat"].values[0, :2], -eq.thrust[:2], rtol=1e-3)
