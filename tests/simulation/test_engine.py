"""The engine against analytic and published facts: decays, Froude similarity, steady loads."""

from pathlib import Path

import numpy as np
import pytest

import posmoor
from posmoor.analysis.decay import decay_analysis
from posmoor.hydro.loads import wave_loads_kernel
from posmoor.signals import U_LOAD6, Signal
from posmoor.simulation.engine import Simulation, SimulationDiverged
from posmoor.simulation.scaling import scale_scenario

CALM = ["waves.spectrum=none", "wind.speed=0", "current.speed=0"]
# the thesis's linear slot, tuned to Table 4.3 x 10 (errata 13)
LINEAR = ["mooring={type: linear, natural_periods: {surge: 166.436, sway: 157.633, yaw: 139.242}}"]
MSS = Path(__file__).resolve().parents[2].parent / "shared" / "data" / "mss-wamit-semisub"


def _run(overrides, duration):
    return posmoor.simulate("default", duration=duration, overrides=overrides)


@pytest.mark.parametrize(
    "dof, start, period, zeta",
    # thesis Table 4.2 x sqrt(100): free-floating decay tests
    [
        ("heave", "initial.position=[0,0,2.0]", 21.994, 0.0152),
        ("roll", "initial.angles_deg=[3,0,0]", 38.488, 0.0597),
        ("pitch", "initial.angles_deg=[0,3,0]", 38.217, 0.0659),
    ],
)
def test_free_decay_matches_table_4_2(dof, start, period, zeta):
    res = _run(CALM + ["mooring.type=none", start, "dt=0.2", "output.interval=0.2"], 600.0)
    ds = res.dataset
    d = decay_analysis(ds.time.values, ds.eta.sel(dof=dof).values, mean=0.0)
    print(f"{dof}: T_d {d.T_d:.3f} s (Table 4.2 {period}), zeta {d.zeta_mean:.4f} ({zeta})")
    assert abs(d.T_d / period - 1) < 0.02
    assert abs(d.zeta_mean / zeta - 1) < 0.10


@pytest.mark.parametrize(
    "dof, start, period",
    # thesis Table 4.3 (errata 13) x sqrt(100): moored periods, the linear mooring slot
    [
        ("surge", "initial.position=[10,0,0]", 166.436),
        ("sway", "initial.position=[0,10,0]", 157.633),
        ("yaw", "initial.angles_deg=[0,0,3]", 139.242),
    ],
)
def test_moored_decay_periods_match_table_4_3(dof, start, period):
    res = _run(CALM + LINEAR + [start, "dt=0.5", "output.interval=0.5"], 1500.0)
    ds = res.dataset
    d = decay_analysis(ds.time.values, ds.eta.sel(dof=dof).values, mean=0.0)
    # the undamped period is the one the stiffness was tuned to; the decay shows T_d = T_0 /
    # sqrt(1 - zeta^2), a 0.2-0.5 % longer period at these damping levels
    print(f"{dof}: T_0 {d.T_0:.2f} s, T_d {d.T_d:.2f} s (Table 4.3 x 10: {period})")
    assert abs(d.T_0 / period - 1) < 0.02
    assert abs(d.T_d / period - 1) < 0.02


def test_same_seed_same_numbers_other_seed_different():
    a = _run(["wind.gusts=true"], 200.0).dataset
    b = _run(["wind.gusts=true"], 200.0).dataset
    c = posmoor.simulate("default", duration=200.0, seed=2).dataset
    np.testing.assert_array_equal(a.eta.values, b.eta.values)
    np.testing.assert_array_equal(a.wave_elevation.values, b.wave_elevation.values)
    assert np.max(np.abs(a.wave_elevation.values - c.wave_elevation.values)) > 0.1


def test_model_and_full_scale_runs_are_froude_similar():
    lam = 100.0
    full = posmoor.load_scenario("default", LINEAR + ["duration=400", "output.interval=0.4"])
    model = scale_scenario(full, 1 / lam)
    assert model.scale == lam and model.water_density == 1000.0
    a = posmoor.simulate(full).dataset
    b = posmoor.simulate(model).dataset
    np.testing.assert_allclose(b.time.values * lam**0.5, a.time.values, rtol=1e-12)
    for var, k in (("eta", [1, 1, 1, 0, 0, 0]), ("nu", [0.5, 0.5, 0.5, -0.5, -0.5, -0.5])):
        fa = a[var].values
        fb = b[var].values * lam ** np.array(k)
        err = np.max(np.abs(fb - fa), axis=0) / np.max(np.abs(fa), axis=0)
        print(var, "max relative deviation per DOF", err)
        assert np.all(err < 1e-9), err
    # forces scale with rho lambda^3, moments with rho lambda^4
    rr = 1025.0 / 1000.0
    for var in ("tau_wave1", "tau_wave2", "tau_wind", "tau_mooring"):
        fb = b[var].values * rr * lam ** np.array([3, 3, 3, 4, 4, 4])
        fa = a[var].values
        scale = np.max(np.abs(fa), axis=0)
        ok = scale > 0
        err = np.max(np.abs(fb - fa), axis=0)[ok] / scale[ok]
        assert np.all(err < 1e-9), (var, err)


def test_current_alone_gives_the_analytic_static_offset():
    # Current going north at 0.8 m/s: equilibrium D_L u_c + D_Q u_c^2 = G_mo x (surge).
    res = _run(
        LINEAR
        + ["waves.spectrum=none", "wind.speed=0", "current.speed=0.8", "current.direction_deg=0"],
        3000.0,
    )
    sim_v = res.plant.vessel
    k = res.plant.mooring.G_mo[0, 0]
    uc = 0.8
    x_eq = (sim_v.D_L[0, 0] * uc + sim_v.D_Q[0, 0] * uc * abs(uc)) / k
    x_end = res.dataset.eta.sel(dof="surge").values[-1]
    assert abs(x_end / x_eq - 1) < 1e-3, (x_end, x_eq)
    assert abs(res.dataset.eta.sel(dof="sway").values[-1]) < 1e-6


def test_recorded_wave_loads_equal_the_reference_kernel():
    res = _run(["ramp=0"], 300.0)  # the full loads from t = 0 (no start-up ramp)
    ds, p = res.dataset, res.plant
    out1, out2 = np.zeros(6), np.zeros(6)
    for i in (0, 100, 400, 700):
        t = float(ds.time[i])
        x, y, _, _, _, psi = ds.eta.values[i]
        wave_loads_kernel(
            t,
            x,
            y,
            psi,
            p.omega,
            p.amp,
            p.phase,
            p.direction,
            p.kappa,
            p.headings,
            p.Xre,
            p.Xim,
            p.Dr,
            out1,
            out2,
        )
        np.testing.assert_allclose(
            ds.tau_wave1.values[i], out1, rtol=1e-9, atol=1e-9 * np.abs(out1).max()
        )
        np.testing.assert_allclose(
            ds.tau_wave2.values[i], out2, rtol=1e-9, atol=1e-9 * np.abs(out2).max()
        )


def test_divergence_is_diagnosed():
    with pytest.raises(SimulationDiverged) as e:
        _run(
            CALM
            + [
                "mooring={type: linear, stiffness: [-2e6, 1e5, 0, 0, 0, 1e8], "
                "allow_unphysical: true}",
                "initial.position=[1,0,0]",
            ],
            3000.0,
        )
    msg = str(e.value)
    assert "unstable in a mode dominated by surge" in msg
    assert "t = " in msg and "likely cause" in msg


class _Interrupt:
    name = "interrupt"
    sample_time = 10.0

    def reset(self, t0, bus):
        pass

    def update(self, t, bus):
        if t >= 100.0:
            raise KeyboardInterrupt


def test_interrupted_run_keeps_what_it_computed(tmp_path):
    sc = posmoor.load_scenario("default", ["duration=600", "output.interval=1.0"])
    seen = []
    res = Simulation(sc, blocks=[_Interrupt()]).run(checkpoint=seen.append)
    assert not res.completed
    t = res.dataset.time.values
    assert 99.0 <= t[-1] <= 100.0 and np.all(np.isfinite(res.dataset.eta.values))
    path = res.to_netcdf(tmp_path / "partial.nc")
    assert posmoor.open_results(path).dataset.attrs["completed"] == "false"


class _ConstantThrust:
    """A block that pushes north with a fixed force and records it."""

    name = "push"
    sample_time = 1.0

    def __init__(self, force):
        self.force = force
        self.outputs = {"tau_thrusters": Signal((6,), ("dof",), U_LOAD6, "applied thrust")}

    def reset(self, t0, bus):
        bus["tau_thrusters"] = np.zeros(6)

    def update(self, t, bus):
        bus["tau_thrusters"] = np.array([self.force if t >= 10.0 else 0.0, 0, 0, 0, 0, 0])
        if t == 10.0:
            bus.events.append((t, "thrust on"))


def test_block_thrust_gives_static_offset_and_is_recorded():
    sc = posmoor.load_scenario("default", CALM + LINEAR + ["duration=3000", "output.interval=1.0"])
    sim = Simulation(sc, blocks=[_ConstantThrust(1e6)])
    ds = sim.run().dataset
    k = sim.plant.mooring.G_mo[0, 0]
    assert abs(ds.eta.sel(dof="surge").values[-1] / (1e6 / k) - 1) < 1e-3
    rec = ds.tau_thrusters.sel(dof="surge").values
    assert rec[5] == 0.0 and rec[10] == 1e6 and rec[-1] == 1e6
    assert "thrust on" in ds.attrs["events"]
