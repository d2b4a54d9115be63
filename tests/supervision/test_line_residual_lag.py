"""The lag-matched mooring model of the line-break residual (issue 13, leeward breaks): the
observer's bias follows a change of the lines' load with a lag, so at a fast, large excursion
the unlagged model leaves lag x rate of change in the residual (the tails that false-alarmed);
with ``model_lag`` the residual is the environment again. Bad input refused with the field."""

from __future__ import annotations

import math

import numpy as np
import pytest
from pydantic import ValidationError
from scipy.signal import lfilter

from posmoor.scenario.loader import load_scenario
from posmoor.signals import open_bus
from posmoor.simulation.plant import build_plant
from posmoor.supervision.config import ModelResidualLineBreakConfig
from posmoor.supervision.line_residual import (
    DIAGONAL,
    LAG_MATCHED,
    LineLoadModel,
    ResidualLineBreakBlock,
)

H = [0, 1, 5]
LAG = [12.0, 8.0, 6.0]  # [s] per DOF
ORDER = 2
ENV = np.array([1.5e6, -4.0e5, 2.0e6])  # [N, N, N m] a steady environmental load


@pytest.fixture(scope="module")
def surge():
    """A fast 27 m surge and back (a wave group on the slow drift) with a yaw swing, at 1 s,
    and the bias an observer with that lag would hold: lag(G eta + sum F_i(eta)) + env."""
    sc = load_scenario("fault-line-break", [])
    plant = build_plant(sc, 10)
    G = np.asarray(plant.mooring.G_mo)
    model = LineLoadModel(plant.mooring_system)
    t = np.arange(0.0, 1801.0)
    eta = np.zeros((t.size, 6))
    pulse = np.exp(-0.5 * ((t - 1500.0) / 12.0) ** 2)
    eta[:, 0] = -9.0 - 27.0 * pulse
    eta[:, 1] = 2.0 + 3.0 * pulse
    eta[:, 5] = math.radians(1.7) * np.sin(2 * np.pi * (t - 1500.0) / 60.0) * pulse
    m = np.array([(G @ e)[H] + model.loads(e).sum(axis=0) for e in eta])
    lagged = m.copy()
    for c, tau in enumerate(LAG):  # the stages by scipy, independently of the block
        a = 1.0 - math.exp(-1.0 / tau)
        for _ in range(ORDER):
            x = lagged[:, c]
            lagged[:, c] = lfilter([a], [1.0, -(1.0 - a)], x - x[0]) + x[0]
    bias = np.zeros((t.size, 6))
    bias[:, H] = lagged + ENV
    return sc, plant, t, eta, bias


def _residuals(sc, plant, t, eta, bias, lag):
    cfg = sc.detection.line_break_residual.model_copy(
        update={"model_lag": lag, "model_lag_order": ORDER, "wave_drift": None}
    )
    blk = ResidualLineBreakBlock(cfg, plant.mooring_system, np.asarray(plant.mooring.G_mo))
    bus = open_bus([blk], eta_hat=np.zeros(6), bias_hat=np.zeros(6))
    blk.reset(0.0, bus)
    out = []
    for k, tk in enumerate(t):
        bus["eta_hat"], bus["bias_hat"] = eta[k], bias[k]
        blk.update(float(tk), bus)
        if tk >= cfg.start_time + cfg.sample_time and tk % cfg.sample_time == 0.0:
            out.append(np.array(bus["env_load_residual"]))
    return np.array(out)


def test_lag_matched_model_leaves_the_environment_through_a_fast_surge(surge):
    sc, plant, t, eta, bias = surge
    with_lag = _residuals(sc, plant, t, eta, bias, LAG)
    np.testing.assert_allclose(with_lag, np.tile(ENV, (len(with_lag), 1)), rtol=1e-9, atol=1.0)
    # the unlagged model: lag x rate of change of the catenaries' load, MN in the window means
    without = _residuals(sc, plant, t, eta, bias, None)
    err = np.abs(without - ENV).max(axis=0)
    assert err[0] > 1.0e6 and err[2] > 1.0e6
    # ... and nothing while the rig holds still (the lag changes only the transients)
    still = np.arange(len(without)) < 20  # windows ending before 1200 s, far from the surge
    np.testing.assert_allclose(without[still], with_lag[still], atol=1e3)


@pytest.mark.parametrize(
    "update, field",
    [
        ({"model_lag": [-1.0, 5.0, 5.0]}, "model_lag"),
        ({"model_lag": [5.0, 500.0, 5.0]}, "model_lag"),
        ({"model_lag": [5.0, 5.0]}, "model_lag"),
        ({"model_lag_order": 0}, "model_lag_order"),
    ],
)
def test_bad_lag_refused_with_the_field(update, field):
    with pytest.raises(ValidationError, match=field):
        ModelResidualLineBreakConfig(**update)


BREAK_AT = 1400.0


@pytest.fixture(scope="module")
def leeward_run():
    """Leeward line 4 breaks in the thesis sea: the study's record break-31-4 (seed 31, 1600 s:
    the duration sets the weather's realisation), the in-run detector inert (the record is what
    any detector setting would see until its first alarm)."""
    from posmoor.simulation.engine import Simulation

    sc = load_scenario(
        "fault-line-break",
        [
            f"duration={BREAK_AT + 200}",
            "seed=31",
            f"mooring.failures=[{{line: 4, time: {BREAK_AT}}}]",
            "output.interval=1.0",
            "detection.line_break_residual.mean_time_between_false_alarms=1e12",
        ],
    )
    return sc, build_plant(sc, 10), Simulation(sc).run().dataset


def _replayed(sc, plant, ds, update):
    from posmoor.supervision.line_residual import replay

    # the scenario's design (the record's in-run detector was made inert)
    base = load_scenario("fault-line-break", []).detection.line_break_residual
    cfg = base.model_copy(update=update)
    ev, stat = replay(
        cfg, plant.mooring_system, np.asarray(plant.mooring.G_mo), ds.time.values,
        ds.eta_hat.values, ds.bias_hat.values,
    )  # fmt: skip
    return [e for e in ev if e.kind == "detection"], stat


def test_leeward_break_detected_within_60_s_with_the_lag_matched_whitened_cusum(leeward_run):
    """The break the earlier diagonal design does not see within 60 s (it loses 0.5 MN
    against a 1.2 MN X std) is found in under 60 s, and nothing is found before it."""
    sc, plant, ds = leeward_run
    t = ds.time.values
    det, stat = _replayed(sc, plant, ds, LAG_MATCHED)
    assert det and 0.0 < det[0].time - BREAK_AT < 60.0
    assert det[0].component in ("line 4", "line 5")  # the leeward pair: isolation names which
    assert stat[t < BREAK_AT].max() < 0.5
    diag, _ = _replayed(sc, plant, ds, DIAGONAL)
    # same record, the earlier diagonal setting: not within 150 s (in this run it reached its
    # threshold at the record's last sample, 200 s after the break)
    assert not diag or diag[0].time - BREAK_AT >= 150.0
