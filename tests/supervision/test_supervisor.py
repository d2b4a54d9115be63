"""Supervisor: rule validation, hysteresis, dwell time, override, events, bumpless transfer,
and the dwell-time bound of Hespanha and Morse."""

import math

import numpy as np
import pytest
from pydantic import ValidationError
from scipy.linalg import expm

from posmoor.supervision.config import SupervisorConfig
from posmoor.supervision.supervisor import (
    MODE_FLAGS,
    BumplessTransfer,
    Supervisor,
    dwell_time_bound,
)

STORM_RULES = [
    {"signal": "hs", "comparison": ">", "threshold": 3.0, "hysteresis": 0.5, "mode": "damping"},
    {"signal": "hs", "comparison": ">", "threshold": 6.0, "hysteresis": 0.5, "mode": "positioning"},
    {
        "signal": "hs",
        "comparison": ">",
        "threshold": 10.0,
        "hysteresis": 0.5,
        "mode": "reliability",
    },
    {
        "signal": "lines_broken",
        "comparison": ">=",
        "threshold": 1.0,
        "mode": "reliability",
        "immediate": True,
    },
]


def _storm(dwell=600.0):
    return SupervisorConfig(dwell_time=dwell, rules=STORM_RULES)


# -- validation ------------------------------------------------------------------------------


def test_unknown_mode_is_refused_with_the_field():
    with pytest.raises(ValidationError) as e:
        SupervisorConfig(
            rules=[{"signal": "hs", "comparison": ">", "threshold": 3, "mode": "dp-asist"}]
        )
    msg = str(e.value)
    assert "rules.0.mode" in msg and "dp-asist" in msg and "dp-assist" in msg


def test_unknown_signal_is_refused_with_did_you_mean():
    with pytest.raises(ValidationError) as e:
        SupervisorConfig(
            rules=[{"signal": "hss", "comparison": ">", "threshold": 3, "mode": "damping"}]
        )
    msg = str(e.value)
    assert "rules[0].signal = 'hss'" in msg and "did you mean 'hs'" in msg


@pytest.mark.parametrize(
    ("a", "b"),
    [
        ((">", 4.0), ("<", 5.0)),  # both true on (4, 5)
        ((">", 4.0), ("<=", 4.0)),  # they meet at 4: chatter on the boundary
        ((">", 4.0), (">", 4.0)),  # same threshold, different modes
    ],
)
def test_overlapping_thresholds_without_hysteresis_are_refused(a, b):
    rules = [
        {"signal": "hs", "comparison": a[0], "threshold": a[1], "mode": "positioning"},
        {"signal": "hs", "comparison": b[0], "threshold": b[1], "mode": "damping"},
    ]
    with pytest.raises(ValidationError) as e:
        SupervisorConfig(rules=rules)
    assert "rules[0] and rules[1]" in str(e.value) and "hysteresis" in str(e.value)
    rules[1]["hysteresis"] = 0.5
    SupervisorConfig(rules=rules)  # accepted once a release band separates them


def test_dwell_time_shorter_than_controller_sample_time_is_refused():
    cfg = SupervisorConfig(dwell_time=0.05, rules=STORM_RULES)
    with pytest.raises(ValueError, match=r"supervisor\.dwell_time = 0\.05 s .* 0\.1 s"):
        cfg.check_sample_time(0.1)
    cfg.check_sample_time(0.05)


def test_negative_hysteresis_is_refused():
    with pytest.raises(ValidationError, match="hysteresis"):
        SupervisorConfig(
            rules=[
                {
                    "signal": "hs",
                    "comparison": ">",
                    "threshold": 3,
                    "hysteresis": -1,
                    "mode": "damping",
                }
            ]
        )


# -- behaviour -------------------------------------------------------------------------------


def _run(sup, t, signals):
    modes = []
    for k, tk in enumerate(t):
        modes.append(sup.step(tk, np.array([signals[s][k] for s in sup.signals])))
    return np.array(modes)


def test_storm_escalates_and_relaxes_with_dwell_and_no_chatter():
    """A 12-hour storm Hs 2 -> 12 -> 2 m with a noisy estimate around every threshold."""
    rng = np.random.default_rng(5)
    t = np.arange(0.0, 43200.0, 10.0)
    hs = 2.0 + 10.0 * np.sin(np.pi * t / t[-1]) ** 2 + 0.1 * rng.standard_normal(t.size)
    sup = Supervisor(_storm(dwell=600.0))
    modes = _run(sup, t, {"hs": hs, "lines_broken": np.zeros(t.size)})
    visited = [e.component for e in sup.events if e.kind == "mode-switch"]
    assert visited == ["damping", "positioning", "reliability", "positioning", "damping", "passive"]
    assert np.all(np.diff(sup.switch_times) >= 600.0)
    assert modes.max() == MODE_FLAGS["reliability"]
    # every switch says why, with the triggering value on the right side of its threshold
    for e in sup.events:
        assert "rules[" in e.message
        up = [r for r in STORM_RULES if r["mode"] == e.component and r["signal"] == "hs"]
        if up:  # the rule that asked for the new mode holds at the switch
            assert e.values["hs"] > up[0]["threshold"] - up[0]["hysteresis"]
    down = [e for e in sup.events if "released" in e.message]
    assert len(down) == 3  # reliability -> positioning -> damping -> passive


def test_without_dwell_and_hysteresis_the_noisy_estimate_would_chatter():
    rng = np.random.default_rng(5)
    t = np.arange(0.0, 3600.0, 10.0)
    hs = 3.0 + 0.2 * rng.standard_normal(t.size)
    rule = [{"signal": "hs", "comparison": ">", "threshold": 3.0, "mode": "damping"}]
    chatter = Supervisor(SupervisorConfig(dwell_time=10.0, rules=rule))
    _run(chatter, t, {"hs": hs})
    held = Supervisor(SupervisorConfig(dwell_time=10.0, rules=[dict(rule[0], hysteresis=0.8)]))
    _run(held, t, {"hs": hs})
    assert len(chatter.switch_times) > 50
    assert len(held.switch_times) == 1


def test_line_break_escalates_at_once_and_override_wins():
    sup = Supervisor(_storm(dwell=600.0))
    t = np.arange(0.0, 1200.0, 1.0)
    hs = np.full(t.size, 4.0)
    broken = (t >= 700.0).astype(float)
    _run(sup, t[:650], {"hs": hs[:650], "lines_broken": broken[:650]})
    assert sup.mode == "damping"  # switched at t = 0 -> may switch again from 600 s
    sup2 = Supervisor(_storm(dwell=600.0))
    _run(sup2, t[:100], {"hs": hs[:100], "lines_broken": broken[:100]})
    sup2.step(100.0, np.array([4.0, 1.0]))  # a line breaks 100 s after the last switch
    assert sup2.mode == "reliability"
    assert "immediate" in sup2.events[-1].message
    sup2.set_override(120.0, "dp-assist", "operator takes over")
    assert sup2.mode == "dp-assist"
    sup2.step(130.0, np.array([1.0, 0.0]))
    assert sup2.mode == "dp-assist"  # the rules are ignored while overridden
    sup2.set_override(140.0, None)
    sup2.step(800.0, np.array([1.0, 0.0]))
    assert sup2.mode == "passive"
    with pytest.raises(ValueError, match="override mode = 'dp'"):
        sup2.set_override(900.0, "dp")


def test_bumpless_transfer_bounds_the_thrust_rate_at_a_switch():
    rate = np.array([2.0e5, 2.0e5, 2.0e7])
    bt = BumplessTransfer(rate)
    dt = 0.1
    out = [bt.step(0.0, np.array([1e6, 0.0, 0.0]))]
    bt.switch()
    for k in range(1, 200):
        out.append(bt.step(k * dt, np.array([-1e6, 5e5, 1e7])).copy())
    out = np.array(out)
    assert np.all(np.abs(np.diff(out, axis=0)) <= rate * dt * (1 + 1e-12))
    assert np.allclose(out[-1], [-1e6, 5e5, 1e7])  # caught up after 10 s
    assert not bt.active
    assert np.allclose(bt.step(20.0, np.array([3e6, 0.0, 0.0])), [3e6, 0.0, 0.0])


# -- dwell time ------------------------------------------------------------------------------


def test_dwell_time_bound_of_scalar_modes_is_the_analytic_value():
    # V_p = x^2/(2 a_p): 2 lambda0 = 2 a_min, mu = a_max/a_min -> ln(mu)/(2 a_min)
    b = dwell_time_bound([np.array([[-1.0]]), np.array([[-4.0]])])
    assert b == pytest.approx(math.log(4.0) / 2.0, rel=1e-10)


def test_fast_switching_destabilises_and_the_dwell_bound_restores_decay():
    """Two stable modes whose fast alternation is unstable (Liberzon 2003, sec. 3.1)."""
    A1 = np.array([[-0.1, 1.0], [-10.0, -0.1]])
    A2 = np.array([[-0.1, 10.0], [-1.0, -0.1]])
    tau = dwell_time_bound([A1, A2])

    def growth(period, n=40):
        E1, E2 = expm(A1 * period), expm(A2 * period)
        return max(
            np.linalg.norm(np.linalg.matrix_power(E2 @ E1, n) @ x0)
            for x0 in (np.array([1.0, 0.0]), np.array([0.0, 1.0]))
        )

    # switching on every quarter period of the oscillation pumps energy in
    assert growth(0.5 * np.pi / math.sqrt(10.0)) > 1e3
    for phase in (1.0, 1.3, 2.0):
        assert growth(phase * tau) < 1e-3


def test_events_serialise_to_plain_json():
    import json

    sup = Supervisor(_storm(dwell=10.0))
    sup.step(10.0, np.array([4.0, 0.0]))  # the initial mode holds from t0 = 0 for the dwell
    sup.step(12.0, np.array([7.0, 1.0]))  # a line break escalates at once
    d = json.loads(json.dumps([e.to_dict() for e in sup.events]))
    assert [e["component"] for e in d] == ["damping", "reliability"]
    assert d[1]["values"]["lines_broken"] == 1.0 and d[1]["kind"] == "mode-switch"


def test_the_documented_rule_set_is_valid():
    import re
    from pathlib import Path

    import yaml

    text = (Path(__file__).parents[2] / "docs" / "supervision.md").read_text()
    block = re.search(r"```yaml\n(supervisor:.*?)```", text, re.S).group(1)
    cfg = SupervisorConfig(**yaml.safe_load(block)["supervisor"])
    sup = Supervisor(cfg)
    assert sup.signals == (
        "hs",
        "offset",
        "reliability_index_min",
        "lines_broken",
        "tension_margin_min",
    )
    # a storm with a slack reliability index: reliability wins over positioning
    sup.step(700.0, np.array([7.0, 5.0, 2.5, 0.0, 0.6]))
    assert sup.mode == "reliability"


# -- off-delay (release_time) ----------------------------------------------------------------


def _margin_rule(release_time):
    rule = {
        "signal": "tension_margin_min",
        "comparison": "<",
        "threshold": 0.45,
        "hysteresis": 0.05,
        "mode": "dp-assist",
        "release_time": release_time,
    }
    return SupervisorConfig(
        initial_mode="positioning", default_mode="positioning", dwell_time=600.0, rules=[rule]
    )


def _peaky_margin(t):
    """A measured tension margin: wave-group peaks every 300 s that dip to 0.40 (tension at
    60 % of MBL) until 3000 s, between them 0.70; calm (0.80) afterwards."""
    m = np.where(t < 3000.0, 0.70, 0.80)
    m[(t < 3000.0) & (t % 300.0 < 4.0)] = 0.40
    return m


def test_without_off_delay_a_peaky_margin_releases_between_peaks():
    t = np.arange(0.0, 6000.0, 2.0)
    sup = Supervisor(_margin_rule(0.0))
    _run(sup, t, {"tension_margin_min": _peaky_margin(t)})
    # each dwell ends on a peak or in the trough after it: released at the first trough
    # sample (4 s after a peak), caught again by a later peak
    assert [e.component for e in sup.events] == [
        "dp-assist",
        "positioning",
        "dp-assist",
        "positioning",
    ]
    assert sup.switch_times == [600.0, 1204.0, 2100.0, 2704.0]


def test_off_delay_holds_the_rule_until_the_peaks_have_passed():
    t = np.arange(0.0, 6000.0, 2.0)
    margin = _peaky_margin(t)
    sup = Supervisor(_margin_rule(1200.0))
    _run(sup, t, {"tension_margin_min": margin})
    assert [e.component for e in sup.events] == ["dp-assist", "positioning"]
    # released at the first sample from which the margin has been >= 0.5 (threshold +
    # hysteresis) at every sample for 1200 s: the last sample below is 2702 s
    last_low = float(t[margin < 0.5].max())
    assert last_low == 2702.0
    assert sup.switch_times == [600.0, last_low + 2.0 + 1200.0]
    assert "rules[0] (tension_margin_min < 0.45 -> dp-assist) released" in sup.events[-1].message


def test_a_value_back_inside_the_band_restarts_the_off_delay():
    sup = Supervisor(_margin_rule(100.0))
    sup.step(600.0, np.array([0.40]))  # engages; dwell from t0 = 0 has passed: dp-assist
    assert sup.mode == "dp-assist"
    for tk in np.arange(1300.0, 1380.0, 2.0):  # 80 s above the band...
        sup.step(tk, np.array([0.60]))
    sup.step(1380.0, np.array([0.48]))  # ...back inside it (not yet released: 0.48 < 0.5)
    for tk in np.arange(1382.0, 1481.0, 2.0):  # 98 s above the band: still waiting
        sup.step(tk, np.array([0.60]))
    assert sup.mode == "dp-assist"
    sup.step(1482.0, np.array([0.60]))  # 100 s since 1382 s: released
    assert sup.mode == "positioning"


def test_negative_release_time_is_refused_with_the_field():
    with pytest.raises(ValidationError) as e:
        _margin_rule(-1.0)
    assert "release_time" in str(e.value)


def test_the_off_delay_wait_crosses_a_block_restore():
    """The supervisor block keeps the off-delay's start in STATE (run --resume)."""
    from posmoor.signals import Bus, Signal
    from posmoor.supervision.blocks import SupervisorBlock

    def block_and_bus():
        names = ("tension_margin_min", "supervisor_on", "operator_mode", "mode")
        bus = Bus({n: Signal((), (), "1", n) for n in names})  # the block runs on the bus buffer
        bus["tension_margin_min"], bus["supervisor_on"], bus["operator_mode"] = np.nan, 1.0, np.nan
        b = SupervisorBlock(_margin_rule(300.0), 2.0)
        b.reset(0.0, bus)
        return b, bus

    t = np.arange(0.0, 3000.0, 2.0)
    margin = np.where((t > 600.0) & (t < 1000.0), 0.40, 0.70)
    ref, bus = block_and_bus()
    modes = []
    for tk, m in zip(t, margin, strict=True):
        bus["tension_margin_min"] = m
        ref.update(tk, bus)
        modes.append(float(bus["mode"]))
    cut = int(np.searchsorted(t, 1100.0))  # inside the off-delay's wait
    first, bus1 = block_and_bus()
    for tk, m in zip(t[:cut], margin[:cut], strict=True):
        bus1["tension_margin_min"] = m
        first.update(tk, bus1)
    second, bus2 = block_and_bus()
    for name in SupervisorBlock.STATE:
        getattr(second, name)[...] = getattr(first, name)
    resumed = []
    for tk, m in zip(t[cut:], margin[cut:], strict=True):
        bus2["tension_margin_min"] = m
        second.update(tk, bus2)
        resumed.append(float(bus2["mode"]))
    assert resumed == modes[cut:]
    # released 300 s after the margin came back (first sample >= 0.5 at 1000 s)
    k = int(np.flatnonzero(np.diff(modes))[-1]) + 1
    assert t[k] == pytest.approx(1300.0)
