"""Thrusters in the simulation loop: static offsets against the mooring stiffness, T(alpha) f
= tau_thrusters, the errata-23 roll/pitch signs, failure redistribution, rate limits and
forbidden sectors, Froude similarity of a model-scale run."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from posmoor.scenario.loader import load_scenario
from posmoor.signals import U_LOAD6, Signal
from posmoor.simulation.engine import Simulation
from posmoor.simulation.scaling import scale_scenario
from posmoor.thrusters.allocation import configuration_matrix
from posmoor.thrusters.azimuth import wrap_pi
from posmoor.thrusters.blocks import build_blocks, fuel_summary
from posmoor.thrusters.config import ThrustersConfig, scale_thrusters_config

CALM = ["waves.spectrum=none", "wind.speed=0", "current.speed=0"]
# the linear slot (thesis Table 4.3 x 10), whose stiffness G_mo gives the static offsets
LINEAR = ["mooring={type: linear, natural_periods: {surge: 166.4, sway: 157.6, yaw: 139.2}}"]
FX, FY = 1.0e6, 3.0e5  # [N]
T_FAIL = 500.0  # [s]


def _run(overrides: list[str], config: ThrustersConfig, before: list | None = None):
    sc = load_scenario("default", CALM + LINEAR + overrides)
    before = list(before or [])
    controlled = any("tau_demand" in b.outputs for b in before)
    sim = Simulation(sc, blocks=before + build_blocks(config, sc, open_loop=not controlled))
    return sim, sim.run().dataset


@pytest.fixture(scope="module")
def held():
    """1 MN surge + 0.3 MN sway open loop, ramped over one surge period (so that the ramp
    leaves almost no transient), thruster 1 stopped at 500 s."""
    cfg = ThrustersConfig(
        demand=[FX, FY, 0, 0, 0, 0],
        demand_ramp=166.4,
        failures=[{"thruster": 1, "time": T_FAIL, "mode": "stopped"}],
    )
    sim, ds = _run(["duration=1500", "output.interval=1.0"], cfg)
    return sim, ds, cfg


def test_static_offset_is_demand_over_mooring_stiffness(held) -> None:
    sim, ds, _ = held
    g = sim.plant.mooring.G_mo
    t = ds.time.values
    for dof, force, k in (("surge", FX, g[0, 0]), ("sway", FY, g[1, 1])):
        x = ds.eta.sel(dof=dof).values
        static = force / k
        # before the failure the ramp's transient still rings at a few % (zeta ~ 0.07: a
        # 400 s decay time): its mean over one moored period is the static offset
        period = sim.plant.natural_periods[dof]
        w = (t >= T_FAIL - period) & (t < T_FAIL)
        print(
            f"{dof}: static {static:.4f} m; mean over one period before the failure "
            f"{x[w].mean():.4f} m"
        )
        assert abs(x[w].mean() / static - 1.0) < 0.01
        # ... and long after it, every sample
        w = t >= 1100.0
        dev = np.abs(x[w] / static - 1.0)
        print(f"{dof}: worst deviation over [1100, 1500] s {100 * dev.max():.2f} %")
        assert dev.max() < 0.01


def test_recorded_thrust_satisfies_t_alpha_f_equals_tau_thrusters(held) -> None:
    sim, ds, _ = held
    pos = np.array([th.position for th in sim.blocks[1].thrusters])
    alpha, f, tau = ds.azimuth.values, ds.thrust.values, ds.tau_thrusters.values
    assert ds.thrust.dims == ("time", "thruster") and list(ds.thruster.values) == list(range(1, 9))
    assert ds.tau_demand.dims == ("time", "dof") and ds.allocation_residual.dims == ("time", "dof")
    for k in range(0, len(ds.time), 7):
        np.testing.assert_allclose(
            configuration_matrix(alpha[k], pos) @ f[k], tau[k], rtol=1e-12, atol=1e-3
        )
    for name in ("thrust", "azimuth", "shaft_speed", "power"):
        assert ds[name].attrs["units"] and np.all(np.isfinite(ds[name].values))


def test_roll_and_pitch_moments_have_the_errata_23_signs(held) -> None:
    """Thrusters 23 m below the waterline: +sway thrust -> negative roll, +surge -> +pitch."""
    sim, ds, _ = held
    tau = ds.tau_thrusters.sel(time=slice(1100, 1500)).mean("time").values
    assert tau[3] < 0 and tau[3] == pytest.approx(-23.0 * FY, rel=1e-3)
    assert tau[4] > 0 and tau[4] == pytest.approx(23.0 * FX, rel=1e-3)
    g = sim.plant.vessel.G
    eta = ds.eta.sel(time=slice(1100, 1500)).mean("time").values
    assert eta[3] < 0 and eta[3] == pytest.approx(tau[3] / g[3, 3], rel=0.03)
    assert eta[4] > 0 and eta[4] == pytest.approx(tau[4] / g[4, 4], rel=0.03)


def test_thruster_failure_is_redistributed_and_recorded(held) -> None:
    sim, ds, cfg = held
    events = json.loads(ds.attrs["events"])
    assert [T_FAIL, "thruster 1 failed (stopped): drive tripped, shaft running down"] in events
    noticed = [t for t, e in events if e.startswith("allocation: failure of thruster 1")]
    assert noticed == [T_FAIL + cfg.allocation_sample_time]
    f = ds.thrust.values
    before = f[ds.time.values == T_FAIL - 10][0]
    after = f[-1]
    assert abs(after[0]) < 1e3  # the tripped shaft has run down
    assert np.all(after[1:] > before[1:])  # the other seven carry its share
    np.testing.assert_allclose(
        ds.tau_thrusters.values[-1][[0, 1, 5]], [FX, FY, 0], rtol=1e-3, atol=1e3
    )
    assert np.max(np.abs(ds.allocation_residual.values[-1])) < 1.0
    # the offset dips little while the shaft runs down, and recovers
    x = ds.eta.sel(dof="surge").values
    static = FX / sim.plant.mooring.G_mo[0, 0]
    after_fail = ds.time.values >= T_FAIL
    assert x[after_fail].min() > 0.97 * static
    assert abs(x[-1] / static - 1) < 0.01
    s = fuel_summary(ds, cfg)
    assert 0 < s["mean_power_W"] < 8 * 4e6 and s["fuel_tonnes_per_day"] > 0


class _Reverser:
    """A controller stand-in: +1 MN surge, reversed to -1 MN at t = 100 s."""

    name = "reverser"
    sample_time = 1.0
    inputs: dict = {}
    outputs = {"tau_demand": Signal((6,), ("dof",), U_LOAD6, "reversing demand")}

    def reset(self, t0: float, bus: dict) -> None:
        bus["tau_demand"] = np.array([1e6, 0, 0, 0, 0, 0])

    def update(self, t: float, bus: dict) -> None:
        bus["tau_demand"] = np.array([1e6 if t < 100.0 else -1e6, 0, 0, 0, 0, 0])


def test_reversal_respects_rate_limit_and_forbidden_sectors() -> None:
    sectors = [(1, 20.0, 160.0), (8, -160.0, -20.0), (4, -60.0, 60.0)]
    cfg = ThrustersConfig(
        thruster_sample_time=0.2,
        forbidden_sectors=[{"thruster": i, "start_deg": a, "end_deg": b} for i, a, b in sectors],
    )
    sim, ds = _run(["duration=200", "output.interval=0.2"], cfg, before=[_Reverser()])
    th = sim.blocks[-1].thrusters
    rate = np.array([t.azimuth_rate for t in th])
    a = ds.azimuth.values
    t = ds.time.values
    step = np.abs(wrap_pi(np.diff(a, axis=0)))
    assert np.all(step <= rate * np.diff(t)[:, None] * (1 + 1e-9))
    for i, lo, hi in sectors:
        s0, length = math.radians(lo), (math.radians(hi) - math.radians(lo)) % (2 * math.pi)
        off = (a[:, i - 1] - s0) % (2 * math.pi)
        assert np.all((off <= 1e-9) | (off >= length - 1e-9)), f"thruster {i} entered its sector"
    # a reversal: every working azimuth ends up pushing aft, and the demand is met again
    assert np.all(np.cos(a[-1]) < -0.9)
    assert ds.tau_thrusters.values[-1][0] == pytest.approx(-1e6, rel=2e-3)
    # ... and it takes time, because the azimuths slew at 2 rpm
    fx = ds.tau_thrusters.sel(dof="surge").values
    met = t[(t > 100.0) & (fx < -0.99e6)][0]
    assert met - 100.0 > 0.5 * math.pi / rate.max()
    assert ds.allocation_shortfall.sel(time=slice(100, 104)).max() > 0.5


def test_model_scale_run_is_froude_similar() -> None:
    lam, rr = 100.0, 1025.0 / 1000.0
    cfg = ThrustersConfig(demand=[FX, -FY, 0, 0, 0, 2e7], demand_ramp=50.0)
    full = load_scenario("default", CALM + LINEAR + ["duration=300", "output.interval=1.0"])
    model = scale_scenario(full, 1 / lam)
    a = Simulation(full, blocks=build_blocks(cfg, full)).run().dataset
    mcfg = scale_thrusters_config(cfg, 1 / lam, 1 / rr)
    b = Simulation(model, blocks=build_blocks(mcfg, model)).run().dataset
    np.testing.assert_allclose(b.time.values * lam**0.5, a.time.values, rtol=1e-12)
    fa, fb = a.eta.values, b.eta.values * lam ** np.array([1, 1, 1, 0, 0, 0])
    err = np.max(np.abs(fb - fa), axis=0) / np.max(np.abs(fa), axis=0)
    assert np.all(err < 1e-6), err
    np.testing.assert_allclose(
        b.thrust.values * rr * lam**3,
        a.thrust.values,
        rtol=1e-6,
        atol=1e-6 * np.abs(a.thrust.values).max(),
    )
    np.testing.assert_allclose(
        b.power.values * rr * lam**3.5,
        a.power.values,
        rtol=1e-6,
        atol=1e-6 * np.abs(a.power.values).max(),
    )
