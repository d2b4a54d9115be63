"""Broken line without load cells (issue 13): the observer's bias against the mooring model,
wired as a block; detection and isolation times, no false alarm in harsh weather, bad input."""

from __future__ import annotations

import json

import numpy as np
import pytest

from posmoor.errors import ScenarioError
from posmoor.scenario.loader import load_scenario
from posmoor.simulation.engine import Simulation
from posmoor.simulation.plant import build_plant
from posmoor.supervision.config import MODES, ModelResidualLineBreakConfig
from posmoor.supervision.detectors import ResidualLineBreakDetector
from posmoor.supervision.line_residual import LineLoadModel, environmental_residual, replay

BREAK_AT = 1400.0  # after the 600 s start-up and the 600 s baseline warm-up
HARSH = ["waves.hs=9.5", "waves.tp=13.5", "wind.speed=25.0", "current.speed=0.8"]


def _events(ds):
    return json.loads(ds.attrs["events"])


def test_line_loads_sum_to_the_spread_load_of_the_python_model():
    """The compiled per-line loads (NED [X, Y, N]) add up to MooringSystem.force_earth and
    each is that of the system with only that line intact."""
    sc = load_scenario("fault-line-break", [])
    system = build_plant(sc, 10).mooring_system
    model = LineLoadModel(system)
    eta = np.array([-6.0, 3.0, 0.2, 0.01, -0.02, 0.05])
    f = model.loads(eta)
    np.testing.assert_allclose(
        f.sum(axis=0), system.force_earth(eta)[[0, 1, 5]], rtol=1e-8, atol=1.0
    )
    one = np.zeros(system.n_lines, dtype=bool)
    one[2] = True
    np.testing.assert_allclose(f[2], system.force_earth(eta, one)[[0, 1, 5]], rtol=1e-8, atol=1)
    # a line the model no longer counts contributes nothing
    assert np.all(model.loads(eta, ~one)[2] == 0.0)


def test_residual_is_the_environment_when_the_bias_holds_lines_and_environment():
    """b = R(tau_moor + tau_env) + G_mo eta (what the observer's bias converges to) gives
    e = tau_env exactly: the catenaries' nonlinearity is taken out."""
    sc = load_scenario("fault-line-break", [])
    plant = build_plant(sc, 10)
    model = LineLoadModel(plant.mooring_system)
    G = np.asarray(plant.mooring.G_mo)
    eta = np.array([-12.0, 4.0, 0.0, 0.0, 0.0, 0.03])
    env = np.array([1.5e6, -4.0e5, 2.0e6])
    f = model.loads(eta)
    b = np.zeros(6)
    b[[0, 1, 5]] = f.sum(axis=0) + env + (G @ eta)[[0, 1, 5]]
    np.testing.assert_allclose(environmental_residual(b, eta, G, f), env, atol=1e-6)


def test_large_signature_keeps_a_working_threshold():
    """A line whose signature is ~20 sigma: Siegmund's formula asks for h ~ 0, which alarmed
    on every sample; the floor H_MIN keeps zero residuals silent and still detects at once."""
    cfg = ModelResidualLineBreakConfig(warmup=0.0)
    forces = np.array([[1e6, 1e6, 2e7], [-1e6, 1e6, -2e7]])
    det = ResidualLineBreakDetector(cfg, forces)
    assert np.all(det.h_std >= det.H_MIN)
    for k in range(200):
        det.step(20.0 * k, np.zeros(3), forces)
    assert not det.broken.any() and not det.events
    t = 20.0 * 200
    det.step(t, -forces[1], forces)
    assert det.events[0].kind == "detection"
    assert det.broken[1] and det.events[-1].component == "line 2"


@pytest.fixture(scope="module")
def broken_run():
    sc = load_scenario(
        "fault-line-break",
        [
            f"duration={BREAK_AT + 100}",
            f"mooring.failures=[{{line: 1, time: {BREAK_AT}}}]",
            "output.interval=1.0",  # every residual evaluation recorded (the replay test)
        ],
    )
    return Simulation(sc).run().dataset


def test_line_break_without_load_cells_detected_within_60_s_and_isolated(broken_run):
    ds = broken_run
    assert "y_tension" not in ds  # no load cells on this rig
    ev = [(t, m) for t, m in _events(ds) if m.startswith(("alarm", "detection"))]
    assert all(t > BREAK_AT for t, _ in ev), ev  # nothing in the fault-free stretch before
    (t_det, m_det), (t_iso, m_iso) = ev
    assert m_det.startswith("detection") and m_iso.startswith("alarm")
    assert 0.0 < t_det - BREAK_AT < 60.0  # issue 13 target without load cells
    assert t_iso - BREAK_AT <= 60.0
    assert "line 1 broken" in m_iso and "(ambiguous" not in m_iso
    t = ds.time.values
    mask = ds.lines_broken_mask.values
    assert np.all(mask[t < t_iso] == 0) and mask[-1, 0] == 1 and mask[-1, 1:].sum() == 0
    # the supervisor escalates at the detection, before the isolation has named the line
    mode = ds["mode"].values
    assert np.all(mode[(t > t_det + 1e-6)] == MODES.index("dp-assist"))
    assert ds.line_break_statistic.values[t < BREAK_AT].max() < 1.0


def test_replay_of_the_recorded_estimates_gives_the_in_run_detection(broken_run):
    """replay() drives the block over the recorded eta_hat and bias_hat (and the radar's
    elevations and mean direction, for the scenario's wave_drift): the same window means and
    the same detection, to the last bit, up to the detection (after it the run's recovery
    changes the model, which a replay does not know)."""
    ds = broken_run
    sc = load_scenario("fault-line-break", [])
    plant = build_plant(sc, 10)
    t = ds.time.values
    ev, stat = replay(
        sc.detection.line_break_residual, plant.mooring_system, np.asarray(plant.mooring.G_mo),
        t, ds.eta_hat.values, ds.bias_hat.values, hydro=plant.hydro,
        wave_radar=ds.y_wave_radar.values, wave_direction=ds.wave_direction.values,
    )  # fmt: skip
    in_run = [t_ for t_, m in _events(ds) if m.startswith("detection")][0]
    assert ev[0].kind == "detection" and ev[0].component == "line 1"
    assert ev[0].time == pytest.approx(in_run, abs=1e-9)
    before = t <= in_run + 1e-9
    np.testing.assert_array_equal(stat[before], ds.line_break_statistic.values[before])


@pytest.mark.slow
def test_no_false_alarm_over_a_fault_free_stretch_of_harsh_weather():
    """Hs 9.5 m, Tp 13.5 s, wind 25 m/s, current 0.8 m/s: 1 h of detection without an alarm,
    and the statistic stays well below its threshold (design: one false alarm in 1000 h)."""
    sc = load_scenario("fault-line-break", ["duration=4800", "mooring.failures=[]", *HARSH])
    ds = Simulation(sc).run().dataset
    ev = [m for _, m in _events(ds) if m.startswith(("alarm", "detection"))]
    assert ev == []
    stat = ds.line_break_statistic.values
    assert np.nanmax(stat) < 0.5
    assert np.all(ds.lines_broken.values == 0)


def test_bad_input_refused_with_the_field():
    with pytest.raises(ScenarioError, match="needs an observer"):
        Simulation(
            load_scenario(
                "fault-line-break",
                ["observer.kind=none", "supervisor=null", "control.feedback=true-state"],
            )
        )
    with pytest.raises(ScenarioError, match="choose one line-break detector"):
        Simulation(
            load_scenario(
                "fault-line-break",
                ["sensors.tension.enabled=true", "detection.line_break_tension={}"],
            )
        )
    with pytest.raises(ScenarioError, match="update_interval"):
        load_scenario(
            "fault-line-break",
            ["detection.line_break_residual.update_interval=30.0"],
        )
    with pytest.raises(ScenarioError, match="not a whole multiple of dt"):
        Simulation(
            load_scenario("fault-line-break", ["detection.line_break_residual.start_time=600.1"])
        )
