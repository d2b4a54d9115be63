"""Thrust energy of a record (posmoor.studies.runs) against hand calculations."""

from __future__ import annotations

import math

import numpy as np
import pytest
import xarray as xr

from posmoor.studies.runs import run_keeping_partial, thrust_energy
from posmoor.thrusters.azimuth import cyberrig1_thrusters

DOFS = ["surge", "sway", "heave", "roll", "pitch", "yaw"]


def test_constant_thrust_on_a_constant_velocity_for_one_hour():
    t = np.linspace(0.0, 3600.0, 3601)
    tau = np.zeros((t.size, 6))
    tau[:, 0], tau[:, 1] = 0.6e6, 0.8e6  # |[X, Y]| = 1 MN
    nu = np.zeros((t.size, 6))
    nu[:, 0] = 1.0  # 1 m/s surge: X u = 0.6 MW
    power = np.full((t.size, 8), 0.25e6)  # eight units at 0.25 MW: 2 MW
    ds = xr.Dataset(
        {
            "tau_thrusters": (("time", "dof"), tau),
            "nu": (("time", "dof"), nu),
            "power": (("time", "thruster"), power),
        },
        coords={"time": t, "dof": DOFS},
    )
    unit = cyberrig1_thrusters()[0]
    row = thrust_energy(ds, unit, 8)
    assert row["energy_mech"] == pytest.approx(0.6, rel=1e-12)  # 0.6 MW x 1 h [MWh]
    assert row["energy_recorded"] == pytest.approx(2.0, rel=1e-12)
    assert row["power_recorded_mean"] == pytest.approx(2.0, rel=1e-12)
    assert row["thrust_mean"] == pytest.approx(1.0, rel=1e-12)
    # Eight units share 1 MN: 125 kN each at the bollard |T|^1.5 law (thesis eq. 2.28e-2.29),
    # P = 2 pi KQ0 / KT0^1.5 T^1.5 / (sqrt(rho) D).
    p_unit = (
        2 * math.pi * unit.kq_forward / unit.kt_forward**1.5 * 125e3**1.5
        / (math.sqrt(unit.rho) * unit.diameter)
    )  # fmt: skip
    assert row["power_prop_mean"] == pytest.approx(8 * p_unit / 1e6, rel=1e-12)
    assert row["energy_prop"] == pytest.approx(8 * p_unit / 1e6, rel=1e-12)  # x 1 h


def test_no_thrust_record_gives_zero_energy():
    t = np.linspace(0.0, 10.0, 11)
    ds = xr.Dataset({"nu": (("time", "dof"), np.ones((11, 6)))}, coords={"time": t, "dof": DOFS})
    row = thrust_energy(ds, cyberrig1_thrusters()[0], 8)
    assert row == {
        "energy_mech": 0.0,
        "energy_prop": 0.0,
        "power_prop_mean": 0.0,
        "thrust_mean": 0.0,
    }


def test_a_completed_run_has_no_divergence_message():
    from posmoor.scenario.loader import load_scenario

    res, diverged = run_keeping_partial(load_scenario("default", ["duration=20"]))
    assert diverged is None
    assert float(res.dataset.time.values[-1]) == pytest.approx(20.0)
