"""Recovery after a detected line break (issue 13): the observer, the PID and the residual
detector switch to the reduced mooring; opt-in; bad input refused."""

from __future__ import annotations

import json

import numpy as np
import pytest

from posmoor.errors import ScenarioError
from posmoor.scenario.loader import load_scenario
from posmoor.simulation.engine import Simulation
from posmoor.simulation.plant import build_plant
from posmoor.supervision.line_residual import DIAGONAL
from tests.stopping import stop_and_resume

BREAK_AT = 1400.0


@pytest.fixture(scope="module")
def recovered():
    sc = load_scenario(
        "fault-line-break",
        [f"duration={BREAK_AT + 100}", f"mooring.failures=[{{line: 1, time: {BREAK_AT}}}]"],
    )
    sim = Simulation(sc)
    return sc, sim, sim.run().dataset


def _block(sim, name):
    return next(b for b in sim.blocks if b.name == name)


def test_reduced_model_installed_at_the_isolation(recovered):
    sc, sim, ds = recovered
    ev = json.loads(ds.attrs["events"])
    t_alarm = next(t for t, m in ev if m.startswith("alarm line-break"))
    rec = [(t, m) for t, m in ev if m.startswith("recovery")]
    assert len(rec) == 1 and rec[0][0] == t_alarm and "without line 1" in rec[0][1]
    plant = build_plant(sc, 10)
    G0 = np.asarray(plant.mooring.G_mo)
    G1 = np.asarray(plant.mooring_system.with_broken(0).linearised().G_mo)
    # the reduced spread is softer: one of eight lines gone
    assert 0.8 * G0[0, 0] < G1[0, 0] < 0.95 * G0[0, 0]
    obs = _block(sim, "passive_observer")
    np.testing.assert_array_equal(obs.model.G_mo, G1)
    np.testing.assert_array_equal(obs._mats[3], G1)  # what the compiled step reads
    # the PID keeps its designed periods: K_p grew by the stiffness the mooring lost
    ctl = _block(sim, "controller").inner
    kp0 = np.diag(ctl.design.pid.Kp)
    kp1 = np.diag(ctl._const[0][0])
    H = [0, 1, 5]
    np.testing.assert_allclose(kp1, kp0 + np.diag(G0 - G1)[H], rtol=1e-12)
    det = _block(sim, "line_break_residual")
    np.testing.assert_array_equal(det.G_mo, G1)
    assert det._active.tolist() == [0.0] + [1.0] * 7


def test_recovery_is_opt_in_and_refused_without_a_detector():
    sc = load_scenario("fault-line-break", ["detection.recovery=false", "duration=10"])
    assert "recovery" not in [b.name for b in Simulation(sc).blocks]
    with pytest.raises(ScenarioError, match="needs a line-break detector"):
        Simulation(
            load_scenario(
                "fault-line-break", ["detection.line_break_residual=null", "supervisor=null"]
            )
        )


def _after_alarm(ds):
    ev = json.loads(ds.attrs["events"])
    t_alarm = next(t for t, m in ev if m.startswith("alarm line-break"))
    t = ds.time.values
    after = t >= t_alarm + 120.0  # the first excursion (peak ~50 s after the break) is over
    eta = ds.eta.values[after]
    tension = ds.line_tension_fairlead.values[after][:, 1:]  # the remaining lines 2..8
    return float(np.hypot(eta[:, 0], eta[:, 1]).max()), float(tension.max())


@pytest.mark.slow
def test_recovery_pays_worst_remaining_line_and_offset_lower():
    """Windward line 1 breaks in harsh weather (issue 13's claim; no load cells): reconfigured
    (the supervisor escalates on lines_broken, the models switch) against the same run in
    which nothing acts on the same alarm. After the first excursion, both the largest offset
    and the largest tension of the remaining lines are lower: without reconfiguration the
    supervisor falls back to passive or damping when its offset rule releases."""
    harsh = ["waves.hs=9.5", "waves.tp=13.5", "wind.speed=25.0", "current.speed=0.8"]
    ov = ["duration=3000", f"mooring.failures=[{{line: 1, time: {BREAK_AT}}}]", *harsh]
    with_ = Simulation(load_scenario("fault-line-break", ov)).run().dataset
    sc = load_scenario("fault-line-break", [*ov, "detection.recovery=false"])
    sc.supervisor.rules = [r for r in sc.supervisor.rules if r.signal != "lines_broken"]
    without = Simulation(sc).run().dataset
    off_w, t_w = _after_alarm(with_)
    off_n, t_n = _after_alarm(without)
    assert off_w < 0.8 * off_n
    assert t_w < 0.95 * t_n


#: the earlier diagonal setting (posmoor.supervision.line_residual.DIAGONAL: no model lag,
#: 20 s windows) beside the scenario's (lag-matched, the radar's slow drift), whose model_lag
#: stages and radar window are state too; its radar direction from a shorter window, so that
#: the residual starts at 200 s
DIAGONAL_OV = [
    f"detection.line_break_residual.{k}={'null' if v is None else v}" for k, v in DIAGONAL.items()
]
RADAR_OV = ["detection.sea_state_radar={window: 200.0, segment: 100.0, update_interval: 100.0}"]


@pytest.mark.slow
@pytest.mark.parametrize("setting", [DIAGONAL_OV, RADAR_OV], ids=["diagonal", "radar"])
def test_detection_isolation_and_recovery_resume(tmp_path, setting):
    """Stopped just after the detection and resumed: the window sums, CUSUM, change-time sums,
    the catenary warm start, the model lag's stages and the recovery's removed lines cross
    the checkpoint; the results equal the uninterrupted run's bit for bit. (Short start-up and
    warm-up; without the supervisor: the hybrid controller does not resume yet, see
    docs/supervision.md.)"""

    sc = load_scenario(
        "fault-line-break",
        [
            "duration=700",
            "output.checkpoint_interval=100",
            "mooring.failures=[{line: 1, time: 500}]",
            "supervisor=null",
            "detection.line_break_residual.start_time=200",
            "detection.line_break_residual.warmup=200",
            *setting,
        ],
    )
    ref = Simulation(sc).run()
    ev = json.loads(ref.dataset.attrs["events"])
    t_det = next(t for t, m in ev if m.startswith("detection"))
    t_rec = next(t for t, m in ev if m.startswith("recovery"))
    # between the detection and the recovery; when the isolation named the line at the
    # detection's own sample (the lag-matched settings), the checkpoint after it (600 s in
    # this run): the radar window, the lag stages, the baseline being learned afresh and the
    # installed recovery cross it
    split = t_rec - t_det > 2.0
    man, res = stop_and_resume(sc, tmp_path, t_det + 1.0)
    t_man = man["time_s"]
    assert (t_det < t_man <= t_rec) if split else (t_rec <= t_man < 700.0), t_man
    a, b = ref.dataset, res.dataset
    for v in a.data_vars:
        assert np.array_equal(a[v].values, b[v].values, equal_nan=True), v
    assert a.attrs["events"] == b.attrs["events"]
