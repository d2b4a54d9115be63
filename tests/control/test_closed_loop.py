"""The laws in the loop (engine + IdealActuator, feedback: true-state) against the analysis."""

import numpy as np
import pytest

from posmoor.analysis.decay import decay_analysis
from posmoor.control.blocks import (
    IdealActuator,
    PositionMooringController,
    build_blocks,
    design_control,
)
from posmoor.control.config import (
    AxisPeriods,
    ControlConfig,
    PIDConfig,
    ReferenceConfig,
    RPDConfig,
    WindFFConfig,
)
from posmoor.control.stability import (
    StabilityModel,
    settling_time,
    tracking_step_response,
)
from posmoor.scenario.loader import load_scenario
from posmoor.simulation.engine import Simulation

CALM = ["waves.spectrum=none", "wind.speed=0", "current.speed=0"]
LINEAR = [
    "mooring.type=linear",
    "mooring.layout=null",
    "mooring.natural_periods={surge: 166.4, sway: 157.6, yaw: 139.2}",
]


def _run(overrides, make_blocks, duration, dt=0.5):
    sc = load_scenario(
        "default",
        CALM + LINEAR + overrides + [f"duration={duration}", f"dt={dt}", f"output.interval={dt}"],
    )
    plant = Simulation(sc).plant
    blocks = make_blocks(sc, plant)
    return Simulation(sc, blocks, plant=plant).run().dataset, blocks, plant


def _with_actuator(cfg, **act):
    def make(sc, plant):
        b = build_blocks(cfg, sc, plant)
        return b + [IdealActuator(sc.dt, b[-1].design.l_z, **act)]

    return make


def test_pid_follows_a_10_m_step_without_overshoot_and_settles_as_the_poles_predict():
    cfg = ControlConfig(
        feedback="true-state", mode="pid", reference=ReferenceConfig(setpoint=[10.0, 0.0])
    )
    ds, blocks, plant = _run([], _with_actuator(cfg), 2500.0)
    t = ds.time.values
    x = ds.eta.sel(dof="surge").values
    xd = ds.eta_d.values[:, 0]
    model = StabilityModel.from_design(blocks[1].design, plant.vessel)
    ref = cfg.reference
    eta_l, xd_l = tracking_step_response(
        model,
        [10.0, 0.0, 0.0],
        t,
        [ref.surge.period] * 3,
        [ref.surge.damping_ratio] * 3,
        [ref.surge.filter_time] * 3,
    )
    ts_lin = settling_time(t, eta_l[:, 0], 10.0, 0.2)
    ts_sim = settling_time(t, x, 10.0, 0.2)
    print(
        f"max x {x.max():.4f} m (reference {xd.max():.4f} m); 2 % settling {ts_sim:.0f} s, "
        f"linear prediction {ts_lin:.0f} s; max |x - x_lin| "
        f"{np.max(np.abs(x - eta_l[:, 0])):.3f} m"
    )
    assert xd.max() <= 10.0 + 1e-9  # the critically damped reference does not overshoot
    assert x.max() <= xd.max() + 0.01 * 10.0
    assert ts_sim <= 1.1 * ts_lin
    assert np.max(np.abs(x - eta_l[:, 0])) < 0.3
    # the block writes the reference at the end of its sample, recorded from its start
    assert np.max(np.abs(xd[:-1] - xd_l[1:, 0])) < 0.02


@pytest.mark.parametrize("integral_factor", [0.0, 0.1])
def test_surge_decay_under_pid_matches_the_linear_damping_ratio(integral_factor):
    ax = AxisPeriods(period=100.0, damping_ratio=0.2, integral_factor=integral_factor)
    cfg = ControlConfig(feedback="true-state", mode="pid", pid=PIDConfig(surge=ax, sway=ax))

    def make(sc, plant):
        d = design_control(cfg, sc, plant)
        return [PositionMooringController(d), IdealActuator(sc.dt, d.l_z)]

    ds, blocks, plant = _run(["initial.position=[2.0,0,0]"], make, 1200.0)
    d = decay_analysis(ds.time.values, ds.eta.sel(dof="surge").values)
    mode = StabilityModel.from_design(blocks[0].design, plant.vessel).build().mode("surge")
    print(
        f"K_i factor {integral_factor}: decay zeta {d.zeta_mean:.4f}, T_d {d.T_d:.1f} s; "
        f"linear zeta {mode.damping_ratio:.4f}, T_d {mode.damped_period:.1f} s"
    )
    assert abs(d.zeta_mean / mode.damping_ratio - 1) < 0.10
    assert abs(d.T_d / mode.damped_period - 1) < 0.02


@pytest.mark.parametrize("anti_windup", ["conditional", "back-calculation"])
def test_no_integrator_runaway_after_200_s_of_saturated_thrust(anti_windup):
    def make(aw, limited):
        cfg = ControlConfig(feedback="true-state", mode="pid", pid=PIDConfig(anti_windup=aw))

        def f(sc, plant):
            d = design_control(cfg, sc, plant)
            return [
                PositionMooringController(d, setpoint=[10.0, 0.0, 0.0]),
                IdealActuator(
                    sc.dt,
                    d.l_z,
                    limits=[2e5, 2e5, 1e9] if limited else None,
                    saturation_window=(0.0, 200.0),
                ),
            ]

        return f

    out = {}
    for aw, limited in ((anti_windup, True), ("none", True), (anti_windup, False)):
        ds, blocks, _ = _run([], make(aw, limited), 2500.0)
        ki = blocks[0].design.pid.Ki[0, 0]
        tau_i = -ki * ds.pid_integral.values[:, 0]
        x = ds.eta.sel(dof="surge").values
        out[aw, limited] = (x.max(), tau_i[int(200 / 0.5)], tau_i[-1])
        print(
            f"{aw:17s} saturated={limited}: max x {x.max():.2f} m, integral force at 200 s "
            f"{tau_i[int(200 / 0.5)] / 1e6:.2f} MN, final {tau_i[-1] / 1e6:.2f} MN"
        )
    final = out[anti_windup, False][2]  # what the mooring needs at 10 m
    # without protection the integrator winds past the final need and the rig overshoots
    assert out["none", True][1] > 1.2 * final
    assert out["none", True][0] > 10.0 + 1.0
    # with it the integral force stays below the need and there is no overshoot
    assert out[anti_windup, True][1] < final
    assert out[anti_windup, True][0] < 10.0 + 0.1
    assert out[anti_windup, True][2] == pytest.approx(final, rel=0.01)


def _rpd_case(d_yp, allow=False, duration=300.0):
    rpd = RPDConfig(rate_source="true", d_yp=d_yp, d_xq=0.0, allow_destabilising=allow)
    cfg = ControlConfig(feedback="true-state", mode="pid+rpd", rpd=rpd)

    def make(sc, plant):
        d = design_control(cfg, sc, plant)
        return [PositionMooringController(d), IdealActuator(sc.dt, d.l_z)]

    ds, blocks, plant = _run(["initial.angles_deg=[2.0,0,0]"], make, duration, dt=0.25)
    model = StabilityModel.from_design(blocks[0].design, plant.vessel)
    return ds, model


def test_rpd_sign_damps_or_destabilises_roll_exactly_as_the_analysis_predicts():
    cfg = ControlConfig(feedback="true-state", mode="pid+rpd", rpd=RPDConfig(rate_source="true"))
    sc = load_scenario("default", CALM + LINEAR)
    from posmoor.simulation.engine import build_plant

    plant = build_plant(sc, 1)
    g = design_control(cfg, sc, plant).D_rpd[1, 0]
    assert g > 0.0  # the physical form picks the damping sign for l_z = +23 m
    zetas = {}
    for name, gain in (("damping sign", g), ("flipped", -g)):
        ds, model = _rpd_case(gain, allow=True)
        d = decay_analysis(ds.time.values, ds.eta.sel(dof="roll").values)
        lin = model.build().mode("roll").damping_ratio
        zetas[name] = (d.zeta_mean, lin)
        print(f"d_yp {gain:+.3g}: roll decay zeta {d.zeta_mean:.4f}, linear {lin:.4f}")
        assert abs(d.zeta_mean - lin) < 0.1 * lin + 0.002
    _, model0 = _rpd_case(0.0, duration=10.0)
    z0 = model0.build().mode("roll").damping_ratio
    assert zetas["damping sign"][0] > z0 + 0.03 > zetas["flipped"][0] + 0.06
    # beyond the critical gain of the wrong sign the roll mode grows, as predicted
    from posmoor.control.stability import critical_scale

    unit = np.zeros((3, 2))
    unit[1, 0] = -1.0
    crit = critical_scale(model0, unit, s_max=1e13)
    ds, model = _rpd_case(-1.3 * crit, allow=True, duration=400.0)
    lam = model.build().mode("roll").eigenvalue
    roll = ds.eta.sel(dof="roll").values
    n = roll.size // 4
    grow = np.max(np.abs(roll[-n:])) / np.max(np.abs(roll[:n]))
    t_span = ds.time.values[-n] - ds.time.values[0]
    print(
        f"critical d_yp {-crit:.3g} N s/rad; at 1.3x: Re lambda {lam.real:+.5f} 1/s, "
        f"roll envelope x{grow:.2f} over the run"
    )
    assert lam.real > 0.0 and grow > 1.5
    assert np.log(grow) / t_span == pytest.approx(lam.real, rel=0.35)


@pytest.mark.parametrize("lag", [5.0, 10.0])
def test_thruster_lag_changes_roll_damping_as_the_analysis_predicts(lag):
    # a lag T turns d_yp p into about d_yp (p - T p_dot): the p_dot part takes roll inertia
    # away (raising zeta) while the phase lag cuts the damping; the analysis has both
    cfg = ControlConfig(feedback="true-state", mode="pid+rpd", rpd=RPDConfig(rate_source="true"))

    def make(sc, plant):
        d = design_control(cfg, sc, plant)
        return [PositionMooringController(d), IdealActuator(sc.dt, d.l_z, time_constant=lag)]

    ds, blocks, plant = _run(["initial.angles_deg=[2.0,0,0]"], make, 300.0, dt=0.25)
    dec = decay_analysis(ds.time.values, ds.eta.sel(dof="roll").values)
    model = StabilityModel.from_design(blocks[0].design, plant.vessel)
    lin = model.build(thruster_time_constant=lag).mode("roll").damping_ratio
    print(
        f"lag {lag} s: roll decay zeta {dec.zeta_mean:.4f}, linear {lin:.4f} (no lag "
        f"{model.build().mode('roll').damping_ratio:.4f})"
    )
    assert dec.zeta_mean == pytest.approx(lin, rel=0.05)


def test_wind_feedforward_carries_the_mean_wind_instead_of_the_integrator():
    wind = ["wind.speed=20", "wind.gusts=false", "wind.direction_deg=200"]
    res = {}
    for k in (0.0, 1.0):
        cfg = ControlConfig(
            feedback="true-state", mode="pid", wind_feedforward=WindFFConfig(gain=k)
        )
        ds, blocks, _ = _run(wind, _with_actuator(cfg), 3000.0)
        res[k] = ds
    ds = res[1.0]
    w = ds.tau_wind.values[-1][[0, 1, 5]]
    ff = ds.tau_wff.values[-1][[0, 1, 5]]
    print(f"mean wind load {w / 1e3} kN(m); feed-forward {ff / 1e3}")
    assert np.allclose(ff, -w, rtol=1e-3, atol=1.0)
    z_ff = np.abs(res[1.0].pid_integral.values[-1][:2]).max()
    z_no = np.abs(res[0.0].pid_integral.values[-1][:2]).max()
    assert z_ff < 0.05 * z_no


def test_dp_mode_holds_position_without_lines():
    cfg = ControlConfig(
        feedback="true-state", mode="dp", reference=ReferenceConfig(setpoint=[5.0, -5.0])
    )
    ds, blocks, plant = _run(
        ["mooring.type=none", "mooring.natural_periods=null"], _with_actuator(cfg), 1500.0
    )
    assert plant.mooring is None
    xy = ds.eta.sel(dof=["surge", "sway"]).values[-1]
    assert np.allclose(xy, [5.0, -5.0], atol=0.1)
    assert StabilityModel.from_design(blocks[1].design, plant.vessel).build().stable
