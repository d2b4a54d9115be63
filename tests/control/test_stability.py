"""Closed-loop linear analysis: eigenvalues, the RPD sign verdict, definiteness, hooks, CLI."""

import json

import numpy as np
import pytest
from typer.testing import CliRunner

from posmoor.analysis.linear import LinearSystem
from posmoor.control.blocks import design_control
from posmoor.control.config import ControlConfig, RPDConfig
from posmoor.control.rpd import deep_thruster_map, rpd_matrix
from posmoor.control.stability import (
    StabilityModel,
    critical_scale,
    definiteness,
)
from posmoor.scenario.loader import load_scenario
from posmoor.simulation.engine import build_plant
from posmoor.simulation.stability import analyse_scenario

LINEAR = [
    "mooring.type=linear",
    "mooring.layout=null",
    "mooring.natural_periods={surge: 166.4, sway: 157.6, yaw: 139.2}",
]


def _model(overrides=(), **rpd):
    sc = load_scenario("default", ["waves.spectrum=none", *overrides])
    plant = build_plant(sc, 1)
    cfg = ControlConfig(mode="pid+rpd", rpd=RPDConfig(rate_source="true", **rpd))
    d = design_control(cfg, sc, plant)
    return StabilityModel.from_design(d, plant.vessel), plant


@pytest.mark.parametrize("overrides", [(), tuple(LINEAR)], ids=["north-sea lines", "linear"])
def test_default_gains_give_a_stable_loop(overrides):
    model, _ = _model(overrides)
    cl = model.build()
    lam = np.linalg.eigvals(cl.A)
    print("max Re lambda", lam.real.max(), [(m.name, round(m.damping_ratio, 4)) for m in cl.modes])
    assert np.all(lam.real < 0.0)
    names = {m.name for m in cl.modes}
    assert {"surge", "sway", "heave", "roll", "pitch", "yaw"} <= names
    assert cl.mode("roll").damping_ratio > 0.09 and cl.mode("pitch").damping_ratio > 0.09


def test_model_scale_analysis_uses_the_froude_scaled_default_design():
    rep, _ = analyse_scenario(load_scenario("model-tank"))
    assert rep["stable"] and rep["thruster_depth_m"] == pytest.approx(0.23)
    roll = next(m for m in rep["modes_without_rpd"] if m["name"] == "roll")
    full, _ = analyse_scenario(load_scenario("default", LINEAR))
    roll_full = next(m for m in full["modes_without_rpd"] if m["name"] == "roll")
    # Froude: periods / 10 at 1:100, damping ratios unchanged
    assert roll["natural_period_s"] == pytest.approx(roll_full["natural_period_s"] / 10, rel=0.01)
    assert roll["damping_ratio"] == pytest.approx(roll_full["damping_ratio"], rel=0.02)


def test_open_loop_modes_are_the_plant_natural_periods():
    model, plant = _model(LINEAR)
    z = np.zeros((3, 3))
    open_loop = StabilityModel(
        model.M,
        model.D_L,
        model.D_Q,
        model.G,
        model.G_mo,
        model.D_mo,
        model.l_z,
        z,
        z,
        z,
        np.zeros((3, 2)),
        None,
        1.0,
        model.roll_mode,
        model.pitch_mode,
    ).build()
    for dof in ("surge", "sway", "heave", "roll", "pitch", "yaw"):
        assert open_loop.mode(dof).natural_period == pytest.approx(
            plant.natural_periods[dof], rel=2e-3
        )


def test_flipping_the_rpd_signs_removes_the_damping_the_analysis_predicts():
    model, _ = _model(LINEAR)
    D = model.D_rpd
    assert D[1, 0] > 0 and D[0, 1] < 0  # posmoor sign: tau = +D_rpd [p, q], l_z = +23 m
    z_on = model.build()
    z_off = model.build(D_rpd=0 * D)
    z_flip = model.build(D_rpd=-D)
    for dof in ("roll", "pitch"):
        on, off, flip = (c.mode(dof).damping_ratio for c in (z_on, z_off, z_flip))
        print(f"{dof}: zeta {off:.4f} without RPD, {on:.4f} with, {flip:.4f} flipped")
        assert on > off + 0.045 and flip < off - 0.045
        # zeta is linear in the gain: flipping mirrors the change about zero
        assert (off - flip) == pytest.approx(on - off, rel=0.05)
    # at 1.3x the default magnitude the flipped law destabilises the loop
    assert not model.build(D_rpd=-1.3 * D).stable and model.build(D_rpd=1.3 * D).stable


def test_verdict_signs_slopes_and_critical_gains():
    model, _ = _model(LINEAR)
    rep, _ = analyse_scenario(load_scenario("default", LINEAR))
    v = rep["rpd"]
    assert v["d_yp"]["damping_sign"] == 1 and v["d_xq"]["damping_sign"] == -1
    for g in ("d_yp", "d_xq"):
        r = v[g]
        assert r["sign_as_predicted"]
        assert r["dzeta_per_gain"] == pytest.approx(r["dzeta_per_gain_sensitivity"], rel=1e-3)
        # the energy estimate (direct moment only) has the sign and the order of magnitude
        assert 0.4 < r["dzeta_per_gain"] / r["dzeta_per_gain_energy_estimate"] < 1.0
        # the loop crosses into instability at the reported gain of the wrong sign
        crit = r["destabilising_gain"]
        assert np.sign(crit) == -r["damping_sign"]
        unit = np.zeros((3, 2))
        unit[(1, 0) if g == "d_yp" else (0, 1)] = 1.0
        assert model.build(D_rpd=0.99 * crit * unit).stable
        assert not model.build(D_rpd=1.01 * crit * unit).stable
    print(v["d_yp"]["verdict"])
    print(v["d_xq"]["verdict"])


def test_thesis_definiteness_argument_is_not_enough_but_the_default_loop_meets_it():
    # eq. 3.27 looks at the eigenvalues of the non-symmetric D_rpd^5; its symmetric part is
    # indefinite for any nonzero gains, because the forces sit off the diagonal
    B = deep_thruster_map(23.0)
    for d_xq, d_yp in ((-1e8, 1e8), (1e8, -1e8), (1e8, 1e8)):
        Drpd5 = np.zeros((6, 6))
        Drpd5[:, [3, 4]] = -B @ rpd_matrix(d_xq, d_yp)
        assert not definiteness(Drpd5)["positive_semidefinite"]
    model, _ = _model(LINEAR)
    cl = model.build()
    assert definiteness(cl.D_total)["positive_definite"]
    g = definiteness(cl.G_total)
    assert g["positive_definite"] and not g["symmetric"]  # thruster moments: circulatory


def test_observer_hook_and_thruster_lag():
    model, _ = _model(LINEAR)
    base = np.sort_complex(np.linalg.eigvals(model.build().A))
    ident = LinearSystem(
        np.zeros((0, 0)),
        np.zeros((0, 18)),
        np.zeros((12, 0)),
        np.hstack([np.eye(12), np.zeros((12, 6))]),
    )
    same = np.sort_complex(np.linalg.eigvals(model.build(observer=ident).A))
    assert np.allclose(base, same)
    # a first-order filter on the estimates (5 s) adds 12 poles near -1/5
    T = 5.0
    lp = LinearSystem(
        -np.eye(12) / T,
        np.hstack([np.eye(12) / T, np.zeros((12, 6))]),
        np.eye(12),
        np.zeros((12, 18)),
    )
    cl = model.build(observer=lp)
    assert cl.A.shape[0] == base.size + 12 and cl.stable
    # a first-order thruster lag adds three states; a very short one leaves the loop's poles
    lag = model.build(thruster_time_constant=3.0)
    assert lag.A.shape[0] == base.size + 3 and lag.stable
    lam = np.linalg.eigvals(model.build(thruster_time_constant=1e-3).A)
    slow = np.sort_complex(lam[np.abs(lam) < 10.0])
    assert np.allclose(slow, base, rtol=1e-2, atol=1e-5)


def test_acceleration_feedback_acts_as_the_mass_it_stands_for():
    # with a fast differentiator, tau = B K_acc [p_dot, q_dot] is the mass M - B K_acc S_pq
    model, _ = _model(
        LINEAR,
        acceleration_feedback=True,
        roll_added_inertia=0.2,
        pitch_added_inertia=0.1,
        derivative_filter_time=0.05,
    )
    S = np.zeros((2, 6))
    S[[0, 1], [3, 4]] = 1.0
    B = deep_thruster_map(model.l_z)
    M_eq = model.M - B @ model.K_acc @ S
    assert M_eq[3, 3] == pytest.approx(1.2 * model.M[3, 3], rel=0.05)  # roll inertia +20 %
    equiv = StabilityModel(**{**model.__dict__, "M": M_eq, "K_acc": None}).build()
    cl = model.build()
    w0 = abs(StabilityModel(**{**model.__dict__, "K_acc": None}).build().mode("roll").eigenvalue)
    for dof in ("roll", "pitch"):
        assert cl.mode(dof).eigenvalue == pytest.approx(equiv.mode(dof).eigenvalue, rel=0.01)
    print(f"roll |lambda| {w0:.4f} -> {abs(cl.mode('roll').eigenvalue):.4f} rad/s")
    assert abs(cl.mode("roll").eigenvalue) < w0  # heavier roll: lower frequency


def test_stability_cli_prints_json_and_writes_the_root_locus(tmp_path):
    from posmoor.cli.control import app

    png = tmp_path / "locus.png"
    r = CliRunner().invoke(app, ["stability", "default", "--json", "--plot", str(png)])
    assert r.exit_code == 0, r.output
    rep = json.loads(r.output)
    assert rep["stable"] and png.stat().st_size > 10_000
    assert rep["rpd"]["d_yp"]["destabilising_gain"] < 0 < rep["rpd"]["d_xq"]["destabilising_gain"]
    r = CliRunner().invoke(app, ["stability", "default", "--plot", str(png)])
    assert r.exit_code == 0 and "d_yp > 0 damps roll" in r.output
    unit = np.zeros((3, 2))
    unit[1, 0] = -1.0
    assert critical_scale(_model()[0], unit, s_max=1e13) == pytest.approx(
        -rep["rpd"]["d_yp"]["destabilising_gain"], rel=1e-4
    )


def test_old_module_name_still_works_with_a_deprecation_warning():
    import importlib
    import sys

    sys.modules.pop("posmoor.analysis.stability", None)
    with pytest.warns(DeprecationWarning, match="posmoor.control.stability"):
        old = importlib.import_module("posmoor.analysis.stability")
    assert old.StabilityModel is StabilityModel and old.analyse_scenario is analyse_scenario
    assert old.LinearSystem is LinearSystem
