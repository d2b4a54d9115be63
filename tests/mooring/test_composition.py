"""Multi-segment quasi-static lines (issue 15 item 1): against MoorPy's free-point solution,
against the single-segment catenary, exact quadrature and finite differences."""

from __future__ import annotations

import contextlib
import dataclasses
import io
import json
import math
import os

import numpy as np
import pytest
import yaml
from scipy.integrate import quad

from posmoor.mooring.catenary import solve_catenary
from posmoor.mooring.composition import line_details, solve_composition
from posmoor.mooring.layouts import layout_from_dict, load_layout
from posmoor.mooring.line_types import (
    LineComposition,
    PointLoad,
    Segment,
    polyester,
    spiral_strand_wire,
    studless_chain,
)
from posmoor.mooring.system import MooringError

os.environ.setdefault("PYTHONBREAKPOINT", "0")  # MoorPy's catenary has bare breakpoint() calls


def _no_friction(lt):
    # MoorPy 1.3 Line.staticSolve overwrites cb with the height of end A above the seabed, so
    # a line with its end on the seabed is solved without friction: compare frictionless.
    return dataclasses.replace(lt, seabed_friction=0.0)


CHAIN = _no_friction(studless_chain(0.084))
WIRE = _no_friction(spiral_strand_wire(0.090))
POLY_LINEAR = dataclasses.replace(polyester(0.160), load_strain=None)
SPAN, RISE, DEPTH = 1340.0, 185.0, 200.0


def moorpy_line(comp, x_f, z_f, depth, guess):
    """The composition as MoorPy lines between free points; fairlead tension and the coupled
    3x3 stiffness of the fairlead point (MoorPy z up; the line-plane x is MoorPy's x)."""
    mp = pytest.importorskip("moorpy")
    ms = mp.System(depth=depth, rho=1025.0, g=9.81)
    ms.addPoint(1, [0.0, 0.0, -depth])
    for k, s in enumerate(comp.segments):
        lt = s.line_type
        ms.lineTypes[f"t{k}"] = {
            "name": f"t{k}", "d_vol": lt.d_volume, "m": lt.mass_per_length, "EA": lt.ea,
            "w": lt.w, "MBL": lt.mbl, "material": lt.kind, "cost": 0.0, "Cd": 1.0,
            "CdAx": 0.0, "Ca": 1.0, "CaAx": 0.0, "input_d": lt.d, "input_type": lt.kind,
        }  # fmt: skip
    loads = {p.joint: p for p in comp.point_loads}
    for k in range(1, comp.n_segments):
        p = loads.get(k)
        # Start the free points near (not at) posmoor's joints: MoorPy finds its own equilibrium.
        r0 = [guess[0][k] + 3.0, 0.0, -depth + guess[1][k] + 2.0]
        ms.addPoint(0, r0, m=p.mass if p else 0.0, v=p.volume if p else 0.0)
    ms.addPoint(-1, [x_f, 0.0, -depth + z_f])
    for k, s in enumerate(comp.segments):
        ms.addLine(s.length, f"t{k}", nSegs=40, pointA=k + 1, pointB=k + 2)
    with contextlib.redirect_stdout(io.StringIO()):
        ms.initialize()
        assert ms.solveEquilibrium(tol=1e-9, maxIter=5000)
    fb = ms.lineList[-1].fB
    K = ms.getCoupledStiffnessA(lines_only=True)
    return -fb[0], -fb[2], np.array([[K[0, 0], K[0, 2]], [K[2, 0], K[2, 2]]])


CASES = {
    "chain-wire-chain": LineComposition(
        (Segment(CHAIN, 850.0), Segment(WIRE, 400.0), Segment(CHAIN, 120.0))
    ),
    "chain-polyester-clump": LineComposition(
        (Segment(CHAIN, 1000.0), Segment(POLY_LINEAR, 300.0), Segment(CHAIN, 80.0)),
        (PointLoad(1, 30e3, 30e3 / 7850.0, "clump"),),
    ),
}


@pytest.mark.filterwarnings("ignore::RuntimeWarning", "ignore::numpy.exceptions.RankWarning")
@pytest.mark.parametrize("name", sorted(CASES))
def test_against_moorpy_free_points(name):
    comp = CASES[name]
    r = solve_composition(comp, SPAN, RISE)
    assert r.touchdown_segment == 0  # joints suspended: MoorPy's free points are exact then
    h, v, K = moorpy_line(comp, SPAN, RISE, DEPTH, (r.joints_x, r.joints_z))
    assert math.hypot(h, v) == pytest.approx(r.t_f, rel=1e-6)
    assert h == pytest.approx(r.h_f, rel=1e-6)
    np.testing.assert_allclose(r.stiffness, K, rtol=1e-6)


def test_split_homogeneous_line_is_the_catenary_with_friction():
    chain = studless_chain(0.084)  # with its seabed friction 1.0
    comp = LineComposition((Segment(chain, 400.0), Segment(chain, 600.0), Segment(chain, 365.0)))
    for x_f in (1250.0, 1324.0, 1345.0):
        r = solve_composition(comp, x_f, RISE)
        c = solve_catenary(x_f, RISE, 1365.0, chain.ea, chain.w, chain.seabed_friction)
        assert r.h_f == pytest.approx(c.h_f, rel=1e-10)
        assert r.v_f == pytest.approx(c.v_f, rel=1e-10)
        assert r.h_a == pytest.approx(c.h_a, rel=1e-8, abs=1e-3)
        assert r.laid_length == pytest.approx(c.laid_length, rel=1e-10)
        np.testing.assert_allclose(r.stiffness, c.stiffness, rtol=1e-8)


def _fd_stiffness(comp, x, z, d=1e-3):
    K = np.zeros((2, 2))
    for j, (dx, dz) in enumerate(((d, 0.0), (0.0, d))):
        rp, rm = solve_composition(comp, x + dx, z + dz), solve_composition(comp, x - dx, z - dz)
        K[:, j] = [(rp.h_f - rm.h_f) / (2 * d), (rp.v_f - rm.v_f) / (2 * d)]
    return K


def test_friction_and_clump_stiffness_is_the_derivative():
    chain, wire = studless_chain(0.084), spiral_strand_wire(0.09)
    comp = LineComposition(
        (Segment(chain, 400.0), Segment(wire, 800.0), Segment(chain, 180.0)),
        (PointLoad(2, 8e3, 1.0),),
    )
    r = solve_composition(comp, SPAN, RISE)
    assert r.touchdown_segment == 1  # the wire touches down: laid wire and chain with friction
    np.testing.assert_allclose(r.stiffness, _fd_stiffness(comp, SPAN, RISE), rtol=1e-6)


def test_polyester_load_strain_curve():
    poly = polyester(0.160)
    chain = studless_chain(0.084)
    comp = LineComposition(
        (Segment(chain, 1000.0), Segment(poly, 300.0), Segment(chain, 80.0)),
        (PointLoad(1, 30e3, 30e3 / 7850.0),),
    )
    r = solve_composition(comp, SPAN, RISE)
    # Analytic stiffness of the quadrature model is its derivative.
    np.testing.assert_allclose(r.stiffness, _fd_stiffness(comp, SPAN, RISE), rtol=1e-5)
    # The polyester's geometry integrated independently (scipy quad of (1 + eps) cos, sin).
    k = 1
    h, v_top = r.h_f, math.sqrt(max(r.t_top[k] ** 2 - r.h_f**2, 0.0))
    w, length = poly.w, 300.0

    def t(s):
        return math.hypot(h, v_top - w * (length - s))

    dx = quad(lambda s: (1 + float(poly.strain_at_tension(t(s)))) * h / t(s), 0, length)[0]
    dz = quad(
        lambda s: (1 + float(poly.strain_at_tension(t(s)))) * (v_top - w * (length - s)) / t(s),
        0,
        length,
        limit=200,
    )[0]
    assert r.joints_x[2] - r.joints_x[1] == pytest.approx(dx, rel=1e-9)
    assert r.joints_z[2] - r.joints_z[1] == pytest.approx(dz, rel=1e-7)
    # A linear table reproduces the constant-EA line exactly.
    lin = dataclasses.replace(
        poly, load_strain=((0.0, 0.05, 0.1), (0.0, 0.05 * poly.ea, 0.1 * poly.ea))
    )
    const = dataclasses.replace(poly, load_strain=None)
    r1 = solve_composition(
        LineComposition((Segment(chain, 1000.0), Segment(lin, 300.0), Segment(chain, 80.0))),
        SPAN,
        RISE,
    )
    r2 = solve_composition(
        LineComposition((Segment(chain, 1000.0), Segment(const, 300.0), Segment(chain, 80.0))),
        SPAN,
        RISE,
    )
    assert r1.t_f == pytest.approx(r2.t_f, rel=1e-10)
    np.testing.assert_allclose(r1.stiffness, r2.stiffness, rtol=1e-8)


def test_builtin_composition_layouts_and_system_stiffness():
    for name in ("north-sea-cwc", "north-sea-cpc"):
        sys_ = load_layout(name)
        assert sys_.lines[0].n_segments == 3
        K = sys_.stiffness()
        # Analytic 6x6 stiffness against central differences of the NED force.
        d = 1e-3
        for j in (0, 1, 5):
            e = np.zeros(6)
            e[j] = d
            fd = -(sys_.force_earth(e) - sys_.force_earth(-e)) / (2 * d)
            np.testing.assert_allclose(K[:, j], fd, rtol=1e-5, atol=1e-6 * np.abs(K).max())
        det = line_details(sys_)
        assert det[0]["touchdown_segment"] == 1
        assert det[0]["fibre_on_seabed"] is False
    with pytest.raises(MooringError, match="mooring.type: dynamic"):
        load_layout("north-sea-cwc").kernel_arrays()


def _layout(segments, point_loads=None):
    d = yaml.safe_load(
        load_layout.__globals__["_data_dir"]().joinpath("north-sea.yaml").read_text()
    )
    d.pop("line_type")
    d.pop("length")
    d["line_composition"] = {"segments": segments}
    if point_loads is not None:
        d["line_composition"]["point_loads"] = point_loads
    return d


def test_polyester_on_the_seabed_is_refused():
    d = _layout([
        {"kind": "studless_chain", "d": 0.084, "length": 400.0},
        {"kind": "polyester", "d": 0.16, "length": 900.0},
        {"kind": "studless_chain", "d": 0.084, "length": 70.0},
    ])  # fmt: skip
    with pytest.raises(MooringError, match=r"line 1 segment 2 .*polyester lies on the seabed"):
        layout_from_dict(d)


@pytest.mark.parametrize(
    "point_loads, match",
    [
        ([{"after_segment": 3, "mass": 1e4}], r"after_segment ?=? ?3.*interior joint 1\.\.2"),
        ([{"after_segment": 1, "mass": -5.0}], r"mass.*-5"),
    ],
)
def test_bad_compositions_are_named(point_loads, match):
    segs = [
        {"kind": "studless_chain", "d": 0.084, "length": 832.0},
        {"kind": "spiral_strand_wire", "d": 0.09, "length": 430.0},
        {"kind": "studless_chain", "d": 0.084, "length": 90.0},
    ]
    with pytest.raises(MooringError, match=match):
        layout_from_dict(_layout(segs, point_loads))
    with pytest.raises(MooringError, match=r"segments.*length.*-1"):
        layout_from_dict(_layout([segs[0], {**segs[1], "length": -1}, segs[2]]))


def test_cli_reports_segments_and_touchdown():
    from typer.testing import CliRunner

    from posmoor.cli.app import app

    res = CliRunner().invoke(app, ["mooring", "north-sea-cwc", "--json"])
    assert res.exit_code == 0, res.output
    rep = json.loads(res.stdout)
    ln = rep["lines"][0]
    assert [s["kind"] for s in ln["segments"]] == [
        "studless_chain", "spiral_strand_wire", "studless_chain"
    ]  # fmt: skip
    # Tension rises from the anchor end to the fairlead, joint to joint.
    assert ln["segments"][0]["t_top"] == pytest.approx(ln["segments"][1]["t_bottom"])
    assert ln["segments"][2]["t_top"] == pytest.approx(ln["pretension"], rel=1e-9)
    assert ln["touchdown_segment"] == 1
    assert 0.0 < ln["touchdown_distance"] < 832.0


def test_quasi_static_time_domain_run_on_a_composition_is_refused_naming_the_field():
    # the compiled quasi-static kernel takes homogeneous lines: the run's plant refuses a
    # composition before t = 0 and points to mooring.type: dynamic
    from posmoor.errors import ScenarioError
    from posmoor.scenario.loader import load_scenario
    from posmoor.simulation.plant import build_plant

    sc = load_scenario("default", ["duration=10", "mooring.layout=north-sea-cwc"])
    with pytest.raises(
        ScenarioError, match=r"mooring.layout = 'north-sea-cwc'.*segments.*mooring.type: dynamic"
    ):
        build_plant(sc, 50)
