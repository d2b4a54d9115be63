"""Dynamic multi-segment lines (issue 15 item 1): the lumped-mass model with compositions
(per-segment EA, mass, diameter, Morison coefficients, polyester load-strain, clump weights
and buoys at the joints) against the quasi-static composition and against MoorDyn v2."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from posmoor.mooring.composition import solve_composition
from posmoor.mooring.line_types import (
    LineComposition,
    PointLoad,
    Segment,
    polyester,
    spiral_strand_wire,
    studless_chain,
)
from posmoor.mooring.lumped import LumpedMassLines
from posmoor.mooring.lumped.lines import element_counts


def _no_friction(lt):
    return dataclasses.replace(lt, seabed_friction=0.0)


CHAIN = _no_friction(studless_chain(0.084))
WIRE = _no_friction(spiral_strand_wire(0.090))
POLY = polyester(0.160)  # with its load-strain table
POLY_LINEAR = dataclasses.replace(POLY, load_strain=None)
SPAN, RISE, DEPTH = 1340.0, 185.0, 200.0
ANCHOR = np.array([[0.0, 0.0, DEPTH]])
FAIRLEAD = np.array([[SPAN, 0.0, DEPTH - RISE]])
CLUMP = PointLoad(1, 30e3, 30e3 / 7850.0, "clump")


def _cwc():
    return LineComposition((Segment(CHAIN, 850.0), Segment(WIRE, 400.0), Segment(CHAIN, 120.0)))


def _cpc(poly=POLY):
    return LineComposition(
        (Segment(CHAIN, 1000.0), Segment(poly, 300.0), Segment(CHAIN, 80.0)), (CLUMP,)
    )


@pytest.mark.parametrize("name", ["chain-wire-chain", "chain-polyester-clump"])
def test_settled_dynamic_line_equals_the_quasi_static_composition(name):
    """Static equilibrium of the lumped-mass line = the multi-segment catenary to 0.1 % (the
    polyester with its nonlinear load-strain table in both). Measured at 80 elements: 0.049 %
    / 0.047 % (fairlead / anchor, chain-wire-chain), 0.018 % / 0.011 % (chain-polyester);
    the error falls with the element length (second order, as for one segment)."""
    comp = _cwc() if name == "chain-wire-chain" else _cpc()
    ref = solve_composition(comp, SPAN, RISE)
    errors = []
    for n in (20, 80):
        lines = LumpedMassLines.from_compositions(ANCHOR, FAIRLEAD, [comp], n, DEPTH)
        assert lines.settle(duration=300.0) < 1e-6
        t_f, t_a = lines.tensions()
        errors.append((abs(t_f[0] / ref.t_f - 1.0), abs(t_a[0] / ref.t_a - 1.0)))
    assert max(errors[1]) < 1e-3
    assert errors[0][0] > 4.0 * errors[1][0]


def test_elements_carry_their_segments_materials_and_the_clump():
    lines = LumpedMassLines.from_compositions(ANCHOR, FAIRLEAD, [_cpc()], 20, DEPTH)
    counts = element_counts([1000.0, 300.0, 80.0], 20)
    assert counts == [15, 4, 1] and sum(counts) == 20
    np.testing.assert_allclose(lines.seg_length[0, :15], 1000.0 / 15)
    np.testing.assert_allclose(lines.ea[0, 15:19], POLY.ea)
    np.testing.assert_allclose(lines.mass_per_length[0, 19], CHAIN.mass_per_length)
    assert lines._ls_n[0, 15] == len(POLY.load_strain[0]) and lines._ls_n[0, 0] == 0
    # the clump sits at the chain-polyester joint, node 15
    assert lines.point_mass[0, 15] == 30e3 and np.count_nonzero(lines.point_mass) == 1
    assert lines.point_weight[0, 15] == pytest.approx(CLUMP.net_weight())


def test_suspended_line_carries_its_weight_and_the_clump_at_the_ends():
    """Vertical equilibrium of a line clear of the seabed: the end forces hold the weight of
    every segment in water plus the clump's (a conservation check on the point loads)."""
    comp = _cpc(POLY_LINEAR)
    anc = np.array([[0.0, 0.0, 1300.0]])
    fai = np.array([[400.0, 0.0, 15.0]])
    lines = LumpedMassLines.from_compositions(anc, fai, [comp], 40, 3000.0)
    lines.settle(duration=300.0)
    f = lines.node_forces()[0]
    # Internal tensions cancel in the sum of the node forces: the free nodes are at rest (net
    # force ~ 0) and the two held end nodes carry the whole weight, segments and clump.
    weight = comp.weight_in_water()
    assert np.max(np.abs(f[1:-1])) < 1e-6 * weight
    assert f[0, 2] + f[-1, 2] == pytest.approx(weight, rel=1e-7)
    assert abs(f[0, 1] + f[-1, 1]) < 1e-9 * weight
    assert lines.tensions()[0][0] == pytest.approx(solve_composition(comp, 400.0, 1285.0,
                                                   seabed=False).t_f, rel=2e-3)  # fmt: skip


def test_one_segment_composition_is_the_homogeneous_line():
    comp = LineComposition.single(CHAIN, 1370.0)
    a = LumpedMassLines.from_compositions(ANCHOR, FAIRLEAD, [comp], 20, DEPTH)
    b = LumpedMassLines.from_catenary(ANCHOR, FAIRLEAD, 1370.0, CHAIN, 20, DEPTH)
    np.testing.assert_allclose(a.r, b.r, atol=1e-6)
    np.testing.assert_allclose(a.ba, b.ba)
    a.settle()
    b.settle()
    np.testing.assert_allclose(a.tensions()[0], b.tensions()[0], rtol=1e-9)


def test_too_few_elements_for_the_composition_is_refused():
    with pytest.raises(ValueError, match=r"n_segments=2 is fewer than the 3 segments"):
        LumpedMassLines.from_compositions(ANCHOR, FAIRLEAD, [_cwc()], 2, DEPTH)


# ---- MoorDyn peer -------------------------------------------------------------------------


@pytest.mark.parametrize("name", ["chain-wire-chain", "chain-polyester-clump"])
def test_forced_surge_tension_extremes_match_moordyn(name):
    """x = 10 sin(2 pi t / 100) m after a 100 s ramp: fairlead tension max, min, mean and std
    within 2 % of MoorDyn v2 running the same lines as sublines joined by free points (the
    clump a point mass with its volume). MoorDyn takes no load-strain table here, so the
    polyester is linear (its quasi-static EA) in both. Measured: below 0.03 % on every
    statistic; the static states agree to 1e-7."""
    pytest.importorskip("moordyn")
    from posmoor.mooring import moordyn_peer

    comp = _cwc() if name == "chain-wire-chain" else _cpc(POLY_LINEAR)
    lines = LumpedMassLines.from_compositions(ANCHOR, FAIRLEAD, [comp], 20, DEPTH)
    lines.settle()
    peer = moordyn_peer.MoorDynPeer.from_lumped(lines, dt=0.005, ic_threshold=1e-9)
    peer.init()
    period, amp, ramp, dt_v, t_end = 100.0, 10.0, 100.0, 0.1, 400.0

    def fairlead(t):
        s = min(t / ramp, 1.0)
        g, dg = s * s * (3.0 - 2.0 * s), (6.0 * s * (1.0 - s) / ramp if t < ramp else 0.0)
        w = 2.0 * math.pi / period
        x, xd = amp * math.sin(w * t), amp * w * math.cos(w * t)
        return FAIRLEAD + [[g * x, 0.0, 0.0]], np.array([[g * xd + dg * x, 0.0, 0.0]])

    n = int(round(t_end / dt_v))
    ten = np.empty((n, 2))
    try:
        assert peer.fairlead_tensions()[0] == pytest.approx(lines.tensions()[0][0], rel=1e-5)
        for k in range(n):
            t = k * dt_v
            p0, v0 = fairlead(t)
            p1, v1 = fairlead(t + dt_v)
            lines.step(t, dt_v, p0, p1, v0, v1)
            peer.step(t, dt_v, p0, p1)
            ten[k] = lines.tensions()[0][0], peer.fairlead_tensions()[0]
    finally:
        peer.close()
    keep = np.arange(1, n + 1) * dt_v > ramp
    ours, theirs = ten[keep, 0], ten[keep, 1]
    assert np.std(theirs) > 2e5  # the motion really loads the line
    for stat in (np.max, np.min, np.mean, np.std):
        assert stat(ours) == pytest.approx(stat(theirs), rel=0.02), stat.__name__


# ---- in the time domain -------------------------------------------------------------------


def test_scenario_with_a_composed_layout_runs_on_dynamic_lines():
    """``mooring.type: dynamic`` with the chain-polyester layout: the run starts from the
    lumped-mass lines at rest, whose fairlead tensions are the quasi-static composition's
    (within the discretisation error at 20 elements and friction, 1.5 %)."""
    import posmoor
    from posmoor.mooring.layouts import load_layout

    sc = posmoor.load_scenario(
        "default",
        ["mooring.layout=north-sea-cpc", "mooring.type=dynamic", "mooring.segments=20",
         "waves.hs=2"],
    )  # fmt: skip
    res = posmoor.simulate(sc, duration=20.0, seed=1)
    t0 = res.dataset["line_tension_fairlead"].isel(time=0).values
    qs = np.array([s.t_fair for s in load_layout("north-sea-cpc").line_states(np.zeros(6))])
    np.testing.assert_allclose(t0, qs, rtol=0.015)
    assert np.all(np.isfinite(res.dataset["line_tension_fairlead"].values))


def test_too_few_elements_in_a_scenario_is_refused_naming_the_field():
    from posmoor.errors import ScenarioError
    from posmoor.scenario.loader import load_scenario
    from posmoor.simulation.plant import build_plant

    sc = load_scenario(
        "default", ["mooring.layout=north-sea-cwc", "mooring.type=dynamic", "mooring.segments=2"]
    )
    with pytest.raises(ScenarioError, match=r"mooring.segments = 2: .* up to 3 composition"):
        build_plant(sc, 50)
