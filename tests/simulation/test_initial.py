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
def test_equilibrium_is_the_mean_offset_of_a_3_hour_storm(default):
    # The long run (released from the origin today) settles about the static equilibrium:
    # its mean surge after the start-up lies within 2 % of it (issue 11, "must be shown").
    sc, _ = default
    res = posmoor.simulate(sc)
    eq = solve_static_equilibrium(sc, res.plant)
    ds = res.dataset
    keep = ds.time.values >= float(ds.attrs["startup_s"])
    mean = ds["eta"].values[keep].mean(axis=0)
    assert mean[0] == pytest.approx(eq.eta[0], rel=0.02)
    offset = np.hypot(*eq.eta[:2])
    assert np.hypot(*(mean[:2] - eq.eta[:2])) < 0.02 * offset
