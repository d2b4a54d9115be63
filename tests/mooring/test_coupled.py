"""Quasi-static lines in the time loop: decay periods from the analytic stiffness, line failure."""

import numpy as np
import pytest

import posmoor
from posmoor.analysis.decay import decay_analysis
from posmoor.simulation.engine import Signal, Simulation

QS = ["mooring={type: quasi-static, layout: north-sea}"]
CALM = ["waves.spectrum=none", "wind.speed=0", "current.speed=0"]


@pytest.mark.parametrize(
    "dof, start",
    [
        ("surge", "initial.position=[2,0,0]"),
        ("sway", "initial.position=[0,2,0]"),
        ("yaw", "initial.angles_deg=[0,0,0.5]"),
    ],
)
def test_moored_decay_period_from_analytic_stiffness(dof, start):
    sc = posmoor.load_scenario(
        "default", QS + CALM + [start, "duration=1500", "dt=0.5", "output.interval=0.5"]
    )
    sim = Simulation(sc)
    predicted = sim.plant.natural_periods[dof]  # from the analytic 6x6 line stiffness at rest
    ds = sim.run().dataset
    d = decay_analysis(ds.time.values, ds.eta.sel(dof=dof).values, mean=0.0)
    print(f"{dof}: decay T_0 {d.T_0:.2f} s, T_d {d.T_d:.2f} s; analytic {predicted:.2f} s")
    assert abs(d.T_0 / predicted - 1) < 0.02
    assert abs(d.T_d / predicted - 1) < 0.02


class _Push:
    name = "push"
    sample_time = 10.0

    def __init__(self, load):
        self.load = np.asarray(load, dtype=float)
        self.outputs = {"tau_thrusters": Signal((6,), ("dof",), "N, N m", "applied load")}

    def reset(self, t0, bus):
        bus["tau_thrusters"] = self.load.copy()

    def update(self, t, bus):
        bus["tau_thrusters"] = self.load.copy()


def _offset_load(system, target=20.0):
    """Surge force that holds the intact rig 20 m north (3-DOF statics)."""
    K = system.stiffness()[0, 0]
    F = K * target
    for _ in range(20):
        x = system.equilibrium(np.array([F, 0.0, 0.0]))[0]
        F *= target / x
    return F


def test_line_break_at_20_m_offset_drifts_to_the_static_equilibrium():
    sc0 = posmoor.load_scenario("default", QS + CALM)
    sim0 = Simulation(sc0)
    system, vessel = sim0.plant.mooring_system, sim0.plant.vessel
    F = _offset_load(system)
    load = np.array([F, 0, 0, 0, 0, 0])
    eta_i = system.equilibrium(load, G=vessel.G, dofs=6)
    assert abs(eta_i[0] - 20.0) < 0.05
    tens = np.array([s.t_fair for s in system.line_states(eta_i)])
    k = int(np.argmax(tens))  # the most loaded (windward) line
    active = np.ones(system.n_lines, bool)
    active[k] = False
    eta_b = system.equilibrium(load, G=vessel.G, dofs=6, active=active, eta0=eta_i)
    ini = [
        f"initial.position=[{eta_i[0]},{eta_i[1]},{eta_i[2]}]",
        f"initial.angles_deg=[{np.rad2deg(eta_i[3])},{np.rad2deg(eta_i[4])},"
        f"{np.rad2deg(eta_i[5])}]",
    ]
    sc = posmoor.load_scenario(
        "default",
        QS
        + CALM
        + ini
        + [
            "duration=5000",
            "dt=0.5",
            "output.interval=5.0",
            f"mooring.failures=[{{line: {k + 1}, time: 500}}]",
        ],
    )
    ds = Simulation(sc, blocks=[_Push(load)]).run().dataset
    before = ds.eta.sel(time=480.0).values
    after = ds.eta.isel(time=-1).values
    print("intact", eta_i[:2], "sim", before[:2], "| broken", eta_b[:2], "sim", after[:2])
    assert np.allclose(before[:2], eta_i[:2], atol=0.01 * 20)
    drift = np.hypot(*(eta_b[:2]))
    assert np.hypot(*(after[:2] - eta_b[:2])) < 0.02 * drift
    assert np.all(ds.line_tension_fairlead.sel(line=k + 1).values[ds.time.values > 500] == 0)
    assert f"line {k + 1} broke" in ds.attrs["events"]


def test_tension_limit_breaks_the_line_and_records_it():
    sc0 = posmoor.load_scenario("default", QS + CALM)
    t0 = Simulation(sc0).plant.mooring_system.line_states(np.zeros(6))[0].t_fair
    sc = posmoor.load_scenario(
        "default",
        QS
        + CALM
        + [
            "duration=100",
            "initial.position=[-5,-5,0]",
            f"mooring.failures=[{{line: 1, tension: {1.01 * t0}}}]",
        ],
    )
    ds = Simulation(sc).run().dataset
    assert "line 1 broke: fairlead tension" in ds.attrs["events"]
    assert ds.line_tension_fairlead.sel(line=1).values[-1] == 0.0


DYN = ["mooring={type: dynamic, layout: north-sea, segments: 20}"]


def test_dynamic_lines_hold_the_rig_where_the_catenaries_do():
    # A steady 1.5 MN push: the lumped-mass lines (drag-free once still) must settle at the
    # quasi-static equilibrium; 20 segments carry ~0.6 % of discretisation error in tension.
    # Both models use the layout's line type as it is, seabed friction included (the dynamic
    # lines start from the catenary with friction mobilised towards the anchors, as the
    # quasi-static lines assume).
    from posmoor.mooring.layouts import load_layout

    system = load_layout("north-sea")
    vessel = Simulation(posmoor.load_scenario("default", QS + CALM)).plant.vessel
    load = np.array([1.5e6, 0, 0, 0, 0, 0])
    eta = system.equilibrium(load, G=vessel.G, dofs=6)
    ini = [
        f"initial.position=[{eta[0]},{eta[1]},{eta[2]}]",
        f"initial.angles_deg=[{np.rad2deg(eta[3])},{np.rad2deg(eta[4])},0]",
    ]
    sc = posmoor.load_scenario(
        "default", DYN + CALM + ini + ["duration=900", "dt=0.5", "output.interval=5.0"]
    )
    ds = Simulation(sc, blocks=[_Push(load)]).run().dataset
    x = ds.eta.sel(dof="surge").values[ds.time.values > 600].mean()
    print(f"dynamic lines: surge {x:.3f} m, quasi-static equilibrium {eta[0]:.3f} m")
    assert abs(x / eta[0] - 1) < 0.02
    tq = np.array([s.t_fair for s in system.line_states(eta)])
    td = ds.line_tension_fairlead.values[ds.time.values > 600].mean(axis=0)
    assert np.max(np.abs(td / tq - 1)) < 0.02


def test_dynamic_line_release_stops_its_pull():
    sc = posmoor.load_scenario(
        "default",
        CALM
        + [
            "mooring={type: dynamic, layout: north-sea, segments: 10, "
            "failures: [{line: 2, time: 20}]}",
            "duration=60",
            "dt=0.5",
            "output.interval=1.0",
        ],
    )
    ds = Simulation(sc).run().dataset
    assert "line 2 broke" in ds.attrs["events"]
    assert np.all(ds.line_tension_fairlead.sel(line=2).values[ds.time.values > 21] == 0)
    assert ds.line_tension_fairlead.sel(line=1).values[-1] > 5e5
