"""The supervisory blocks' compiled updates (issue 13 benchmark) against the Python paths
they replace, on a hand-built bus: the supervisor's rules (every comparison, hysteresis,
immediate escalation, dwell, operator override), the tension margins (with missing
readings) and the load-cell detector (through breaks); equal bit for bit, events included."""

from __future__ import annotations

import numpy as np
import pytest

from posmoor.signals import Bus, Signal
from posmoor.supervision.blocks import LineBreakDetector, SupervisorBlock, TensionMargins
from posmoor.supervision.config import MODES, SupervisorConfig, TensionLineBreakConfig
from posmoor.supervision.detectors import TensionLineBreakDetector


def _bus(signals: dict[str, tuple]) -> Bus:
    return Bus({n: Signal(shape, ("x",) * len(shape), "1", n) for n, shape in signals.items()})


RULES = [
    {"signal": "hs", "comparison": ">", "threshold": 3.0, "hysteresis": 0.5, "mode": "damping"},
    {
        "signal": "hs",
        "comparison": ">=",
        "threshold": 6.0,
        "hysteresis": 0.5,
        "mode": "positioning",
    },  # fmt: skip
    {"signal": "offset", "comparison": ">", "threshold": 15.0, "mode": "positioning"},
    {
        "signal": "tension_margin_min",
        "comparison": "<",
        "threshold": 0.45,
        "hysteresis": 0.05,
        "mode": "dp-assist",
        "release_time": 20.0,  # an off-delay (storm rules), waits restarted by the walk
    },  # fmt: skip
    {
        "signal": "tension_margin_min",
        "comparison": "<=",
        "threshold": 0.2,
        "mode": "dp-assist",
        "immediate": True,
    },  # fmt: skip
    {
        "signal": "lines_broken",
        "comparison": ">=",
        "threshold": 1.0,
        "mode": "reliability",
        "immediate": True,
    },  # fmt: skip
    {
        "signal": "mean_env_load",
        "comparison": "<=",
        "threshold": 1e5,
        "hysteresis": 2e4,
        "mode": "passive",
        "release_time": 7.0,
    },  # fmt: skip
]
SIGNALS = ("hs", "offset", "tension_margin_min", "lines_broken", "mean_env_load")


def _signals(rng, n: int) -> np.ndarray:
    """Random walks through every rule's band (with NaN gaps and exact threshold hits)."""
    x = np.empty((n, len(SIGNALS)))
    x[:, 0] = np.clip(4.0 + np.cumsum(rng.normal(0.0, 0.4, n)), 0.5, 12.0)
    x[:, 1] = np.clip(10.0 + np.cumsum(rng.normal(0.0, 0.8, n)), 0.0, 30.0)
    x[:, 2] = np.clip(0.5 + np.cumsum(rng.normal(0.0, 0.03, n)), 0.05, 0.9)
    x[:, 3] = (rng.random(n) < 0.01).cumsum() % 2  # a break now and then, then repaired
    x[:, 4] = np.abs(2e5 + np.cumsum(rng.normal(0.0, 3e4, n)))
    x[rng.random((n, len(SIGNALS))) < 0.03] = np.nan  # no estimate yet / dropouts
    x[rng.integers(0, n, 20), 0] = 6.0  # on a threshold
    x[rng.integers(0, n, 20), 2] = 0.2
    return x


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_compiled_supervisor_equals_the_python_step(seed):
    cfg = SupervisorConfig(dwell_time=30.0, initial_mode="passive", rules=RULES)
    rng = np.random.default_rng(seed)
    x = _signals(rng, 3000)
    # the operator takes the mode now and then (supervisor_on 0, with or without a mode)
    on = np.ones(x.shape[0])
    op = np.full(x.shape[0], np.nan)
    for s in rng.integers(0, x.shape[0] - 60, 6):
        on[s : s + 40] = 0.0
        op[s : s + 20] = float(rng.integers(0, len(MODES)))
    runs = []
    for compiled in (True, False):
        blk = SupervisorBlock(cfg, 1.0)
        bus = _bus({**{s: () for s in SIGNALS}, "mode": (), "supervisor_on": (),
                    "operator_mode": ()})  # fmt: skip
        bus["supervisor_on"], bus["operator_mode"] = 1.0, np.nan
        blk.reset(0.0, bus)
        if not compiled:
            blk._rules = None  # the Python step at every update (the previous block)
        modes = []
        for k in range(x.shape[0]):
            for s, v in zip(SIGNALS, x[k], strict=True):
                bus[s] = v
            bus["supervisor_on"], bus["operator_mode"] = on[k], op[k]
            blk.update(float(k + 1), bus)
            modes.append((float(bus["mode"]), blk._t_switch[0], *blk._engaged, *blk._release_since))
        runs.append((np.array(modes), list(bus.events)))
    (m_c, ev_c), (m_p, ev_p) = runs
    assert len(ev_p) > 20  # the sequence exercises switches, escalations and overrides
    assert any("immediate escalation" in e for _, e in ev_p)
    assert any("override" in e for _, e in ev_p)
    assert np.isfinite(m_p[:, -len(RULES) :]).any()  # off-delays were waited out
    assert np.array_equal(m_c, m_p, equal_nan=True)
    assert ev_c == ev_p


def test_compiled_tension_margins_equal_the_numpy_path():
    mbl = np.array([7.0e6, 7.2e6, 6.9e6, 7.1e6])
    rng = np.random.default_rng(4)
    y = rng.uniform(0.5e6, 6.5e6, (400, mbl.size))
    y[rng.random(y.shape) < 0.1] = np.nan  # missing readings
    y[5] = np.nan  # none at all: the outputs hold
    out = []
    for compiled in (True, False):
        blk = TensionMargins(mbl, 2.0)
        bus = _bus({"y_tension": (mbl.size,), "tension_max": (), "tension_margin_min": ()})
        blk.reset(0.0, bus)
        if not compiled:
            blk._io = None
        rows = []
        for k in range(y.shape[0]):
            bus["y_tension"] = y[k]
            blk.update(2.0 * k, bus)
            rows.append((float(bus["tension_max"]), float(bus["tension_margin_min"])))
        out.append(np.array(rows))
    assert blk._io is None and np.all(np.isfinite(out[0][10:]))
    assert np.array_equal(out[0], out[1])
    # and the margin is the definition's, (MBL - T) / MBL at the largest loaded line
    k = 7
    assert out[0][k, 1] == pytest.approx(np.nanmin((mbl - y[k]) / mbl), rel=1e-14)


def test_load_cell_block_equals_the_detector_through_breaks():
    cfg = TensionLineBreakConfig(confirm_time=0.4)
    n, h = 8, 0.4
    rng = np.random.default_rng(5)
    t = np.arange(1, 3001) * h
    T = 1.2e6 * (1.0 + 0.05 * rng.standard_normal((t.size, n)))
    T[t >= 500.0, 2] = 2e4  # line 3 breaks
    T[t >= 800.0, 6] = rng.normal(0.0, 1e4, (t >= 800.0).sum())  # line 7 at the fairlead
    T[rng.random(T.shape) < 0.02] = np.nan
    blk = LineBreakDetector(cfg, n, h)
    bus = _bus({"y_tension": (n,), "lines_broken_mask": (n,), "lines_broken": ()})
    blk.reset(0.0, bus)
    ref = TensionLineBreakDetector(cfg, n)
    for k, tk in enumerate(t):
        bus["y_tension"] = T[k]
        blk.update(float(tk), bus)
        b = ref.step(float(tk), T[k])
        assert np.array_equal(bus["lines_broken_mask"], b)
        assert float(bus["lines_broken"]) == b.sum()
    assert np.array_equal(blk._reference, ref.reference, equal_nan=True)
    assert np.array_equal(blk._low_since, ref.low_since, equal_nan=True)
    alarms = [e for _, e in bus.events]
    assert len(alarms) == 2 == len(ref.events)
    for text, ev in zip(alarms, ref.events, strict=True):
        assert ev.message in text
