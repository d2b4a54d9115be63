"""Layouts: the built-in geometry and line properties, the pretension solver, bad input with
clear messages, and the loud diagnosis of the thesis spread (errata 15)."""

import dataclasses
import math
import os
import warnings

import numpy as np
import pytest

from posmoor.mooring.catenary import solve_catenary
from posmoor.mooring.layouts import (
    corner_fairleads,
    length_for_pretension,
    list_layouts,
    load_layout,
    spread,
)
from posmoor.mooring.line_types import LineComposition, studless_chain
from posmoor.mooring.system import MooringError, MooringSystem, MooringWarning

os.environ.setdefault("PYTHONBREAKPOINT", "0")

NS_AZ = [40, 50, 130, 140, 220, 230, 310, 320]


def caught(fn, *a, **kw):
    with warnings.catch_warnings(record=True) as w:
        warnings.simplefilter("always")
        out = fn(*a, **kw)
    return out, [str(x.message) for x in w if issubclass(x.category, MooringWarning)]


def test_builtin_layouts_listed():
    assert {"north-sea", "thesis"} <= set(list_layouts())


def test_north_sea_geometry_and_line_properties():
    s, msgs = caught(load_layout)  # the default
    assert s.name == "north-sea" and msgs == []  # a sound layout raises no warning
    assert s.n_lines == 8 and s.depth == 200.0
    az = np.degrees(np.arctan2(s.anchors[:, 1], s.anchors[:, 0])) % 360
    np.testing.assert_allclose(az, NS_AZ, atol=1e-12)
    np.testing.assert_allclose(np.hypot(s.anchors[:, 0], s.anchors[:, 1]), 1400.0)
    np.testing.assert_array_equal(s.anchors[:, 2], 200.0)
    # Each line to the column corner in its own quadrant, 15 m below the waterline.
    for a, f in zip(np.radians(NS_AZ), s.fairleads_body, strict=True):
        assert f[0] == math.copysign(59.0, math.cos(a)) and f[1] == math.copysign(47.5, math.sin(a))
        assert f[2] == 15.0
    np.testing.assert_array_equal(s.length, 1365.0)
    # 84 mm R4 studless chain = MoorPy's default line library (references.md formulas).
    lt = s.lines[0].segments[0].line_type
    moorpy = pytest.importorskip("moorpy")
    ms = moorpy.System(depth=200)
    ref = ms.setLineType(dnommm=84, material="chain", name="chain")
    assert lt.mass_per_length == pytest.approx(ref["m"], rel=1e-12)
    assert lt.ea == pytest.approx(ref["EA"], rel=1e-12)
    assert lt.w == pytest.approx(ref["w"], rel=1e-12)
    assert lt.d_volume == pytest.approx(ref["d_vol"], rel=1e-12)
    assert lt.mbl == pytest.approx(0.0274 * 84**2 * (44 - 0.08 * 84) * 1e3, rel=1e-12)


def test_thesis_geometry():
    s, _ = caught(load_layout, "thesis")
    assert s.n_lines == 4
    np.testing.assert_allclose(np.hypot(s.anchors[:, 0], s.anchors[:, 1]), 300.0)
    np.testing.assert_array_equal(s.fairleads_body[:, 2], 10.0)
    assert s.lines[0].segments[0].line_type.d == 0.080
    # errata 15: fairlead-anchor horizontal distance 224.8 m.
    st = s.line_states(np.zeros(6))
    assert st[0].span == pytest.approx(224.84, abs=0.01)
    s0, _ = caught(load_layout, "thesis", fairlead_z=3.0)
    np.testing.assert_array_equal(s0.fairleads_body[:, 2], 3.0)


def test_thesis_layout_is_diagnosed_loudly():
    _, msgs = caught(load_layout, "thesis")
    text = "\n".join(msgs)
    assert "nearly taut" in text
    assert "lifts its anchor" in text and "does not reach the seabed" in text
    mbl = [m for m in msgs if "reaches MBL" in m and "towards 0 deg" in m]
    assert len(mbl) == 1
    off = float(mbl[0].split(" at ")[1].split(" m offset")[0])
    assert off == pytest.approx(17.0, abs=0.5)  # errata 15: MBL at about 17 m surge
    # With the fairleads at the waterline the chord (300.9 m) exceeds the 300 m line.
    _, msgs0 = caught(load_layout, "thesis", fairlead_z=0.0)
    taut = [m for m in msgs0 if "taut at rest: chord" in m]
    assert len(taut) == 4 and "300.9 m" in taut[0]


def test_pretension_solver_round_trip():
    chain = studless_chain(0.084)
    span, rise = 1325.0, 185.0
    L = length_for_pretension(1.2e6, span, rise, chain)
    r = solve_catenary(span, rise, L, chain.ea, chain.w, chain.seabed_friction)
    assert r.t_f == pytest.approx(1.2e6, rel=1e-9)
    # A spread built from a pretension has that pretension in every line, and the length that
    # gives north-sea's own line 1 pretension is north-sea's 1365 m.
    ns, _ = caught(load_layout)
    t1 = ns.line_states(np.zeros(6))[0].t_fair
    fb = corner_fairleads(NS_AZ, 59.0, 47.5, 15.0)
    s, _ = caught(spread, NS_AZ, 1400.0, fb, chain, 200.0, pretension=t1)
    np.testing.assert_allclose([x.t_fair for x in s.line_states(np.zeros(6))], t1, rtol=1e-8)
    assert s.length[0] == pytest.approx(1365.0, rel=1e-9)
    with pytest.raises(MooringError, match="pretension=.*outside the reachable range"):
        length_for_pretension(1e5, span, rise, chain)  # below w * rise: cannot be reached


THESIS_FB = corner_fairleads([45, 135, 225, 315], 59.0, 47.5, 10.0)
CHAIN80 = studless_chain(0.080)


def test_line_shorter_than_chord_names_the_strain():
    with pytest.raises(MooringError) as e:
        spread([45, 135, 225, 315], 300.0, THESIS_FB, CHAIN80, 200.0, length=250.0)
    msg = str(e.value)
    a = 300.0 / math.sqrt(2.0)  # anchor 1 at 45 deg, fairlead at the (59, 47.5) corner
    chord = math.hypot(math.hypot(a - 59.0, a - 47.5), 190.0)
    assert "line 1" in msg and "shorter than the anchor-fairlead chord" in msg
    assert f"{chord:.6g}" in msg and f"{chord / 250 - 1:.4g}" in msg


def test_negative_length():
    with pytest.raises(MooringError, match=r"line 1: length=-300.0 m must be finite and > 0"):
        spread([45, 135, 225, 315], 300.0, THESIS_FB, CHAIN80, 200.0, length=-300.0)


def test_anchor_above_seabed():
    lines = [LineComposition.single(CHAIN80, 300.0)]
    with pytest.raises(
        MooringError,
        match=r"line 1: anchor z=190.0 m .* above the seabed.*"
        r"z = depth = 200.0 m",
    ):
        MooringSystem([[212.0, 212.0, 190.0]], [[59.0, 47.5, 10.0]], lines, 200.0)


def test_zero_ea():
    # The line type refuses it at construction...
    with pytest.raises(ValueError, match=r"LineType.ea=0.0 must be finite and > 0"):
        dataclasses.replace(CHAIN80, ea=0.0)
    # ...and the system checks again (a line type changed after construction).
    bad = dataclasses.replace(CHAIN80)
    object.__setattr__(bad, "ea", 0.0)
    with pytest.raises(MooringError, match=r"line 1: ea=0.0 N must be finite and > 0"):
        spread([45, 135, 225, 315], 300.0, THESIS_FB, bad, 200.0, length=300.0)


def test_fairlead_outside_hull():
    fb = THESIS_FB.copy()
    fb[2, 0] = -61.0
    with pytest.raises(
        MooringError,
        match=r"line 3: fairlead \(x, y\) = \(-61, -47.5\) m is "
        r"outside the hull plan \|x\| <= 59.25, \|y\| <= 47.75",
    ):
        spread([45, 135, 225, 315], 300.0, fb, CHAIN80, 200.0, length=300.0)
    # The hull plan is a parameter.
    s, _ = caught(
        spread, [45, 135, 225, 315], 300.0, fb, CHAIN80, 200.0, length=300.0, hull_half=(62.0, 50.0)
    )
    assert s.fairleads_body[2, 0] == -61.0


def test_other_bad_input():
    with pytest.raises(MooringError, match="give exactly one of length= or pretension="):
        spread([45], 300.0, THESIS_FB[:1], CHAIN80, 200.0)
    with pytest.raises(MooringError, match=r"azimuths_deg=.*on a body axis"):
        corner_fairleads([0, 90], 59.0, 47.5, 10.0)
    with pytest.raises(MooringError, match="layout='nowhere' is not a built-in layout"):
        load_layout("nowhere")
    with pytest.raises(MooringError, match=r"line_type.kind = 'rope': Input should be"):
        load_layout("thesis", line_type={"kind": "rope", "d": 0.08})
    with pytest.raises(MooringError, match=r"fairlead z=250.0 m .* seabed"):
        spread([45], 300.0, [[59.0, 47.5, 250.0]], CHAIN80, 200.0, length=300.0)
