"""MoorDyn files in and out (issue 15 item 2): the IEA-15 UMaine semi file against MoorPy
loading the same file, lossless round trips, MoorDyn running an exported file, bad input."""

from __future__ import annotations

import contextlib
import dataclasses
import io
import json
import math
import os
from pathlib import Path

import numpy as np
import pytest

from posmoor.mooring.layouts import load_layout
from posmoor.mooring.moordyn_io import FLIP, export_moordyn, load_moordyn, parse_moordyn
from posmoor.mooring.system import MOORPY_FLIP, MooringError

os.environ.setdefault("PYTHONBREAKPOINT", "0")  # MoorPy's catenary has bare breakpoint() calls
IEA = Path(__file__).parents[2] / ".." / "shared" / "data" / "iea15-umaine-semi"
IEA_FILE = IEA / "IEA-15-240-RWT-UMaineSemi_MoorDyn.dat"
pytestmark = pytest.mark.skipif(not IEA_FILE.is_file(), reason="../shared/data not present")


def test_iea15_against_moorpy_loading_the_same_file():
    mp = pytest.importorskip("moorpy")
    system = load_moordyn(IEA_FILE)
    assert system.n_lines == 3 and system.depth == 200.0
    # Frames: MoorDyn point 1 (Vessel, x=-58, z=-14 up) is body (-58, 0, +14) down.
    np.testing.assert_array_equal(system.fairleads_body[0], [-58.0, 0.0, 14.0])
    np.testing.assert_array_equal(system.anchors[1], [418.8, -725.383, 200.0])
    with contextlib.redirect_stdout(io.StringIO()):
        ms = mp.System(file=str(IEA_FILE), depth=200.0)
        ms.initialize()
        # MoorPy leaves Vessel points coupled but unattached: put them on one coupled body.
        ms.addBody(-1, np.zeros(6))
        body = ms.bodyList[-1]
        for p in ms.pointList:
            if p.type == -1:
                p.type = 1
                body.attachPoint(p.number, p.r.copy())
        ms.initialize()
    for ln in ms.lineList:
        ln.staticSolve(tol=1e-10)
    t_ref = [ln.TB for ln in ms.lineList]
    t = [s.t_fair for s in system.line_states(np.zeros(6))]
    np.testing.assert_allclose(t, t_ref, rtol=1e-6)
    F = np.diag(MOORPY_FLIP)
    K_ref = F @ ms.getCoupledStiffnessA(lines_only=True) @ F
    K = system.stiffness()
    np.testing.assert_allclose(K, K_ref, rtol=1e-6, atol=1e-6 * np.abs(K).max())


def _same_system(a, b, *, cdax_rtol=1e-15):
    np.testing.assert_array_equal(a.anchors, b.anchors)
    np.testing.assert_array_equal(a.fairleads_body, b.fairleads_body)
    assert a.depth == b.depth
    for ca, cb in zip(a.lines, b.lines, strict=True):
        assert ca.point_loads == cb.point_loads or [
            (p.joint, p.mass, p.volume) for p in ca.point_loads
        ] == [(p.joint, p.mass, p.volume) for p in cb.point_loads]
        for sa, sb in zip(ca.segments, cb.segments, strict=True):
            assert sa.length == sb.length
            la, lb = sa.line_type, sb.line_type
            assert la.cd_axial == pytest.approx(lb.cd_axial, rel=cdax_rtol, abs=0.0)
            assert dataclasses.replace(la, cd_axial=0.0, source="") == dataclasses.replace(
                lb, cd_axial=0.0, source=""
            )


@pytest.mark.parametrize("source", ["iea15", "north-sea", "north-sea-cpc"])
def test_round_trip_is_lossless(source, tmp_path):
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        first = load_moordyn(IEA_FILE) if source == "iea15" else load_layout(source)
    f1 = export_moordyn(first, tmp_path / "one.dat")
    second = load_moordyn(f1)
    _same_system(first, second)
    f2 = export_moordyn(second, tmp_path / "two.dat")
    third = load_moordyn(f2)
    _same_system(second, third, cdax_rtol=0.0)
    assert (
        f1.read_text().replace("one_", "two_").splitlines()[2:] == (f2.read_text().splitlines()[2:])
    )
    np.testing.assert_allclose(second.stiffness(), first.stiffness(), rtol=1e-12, atol=1e-3)


def test_moordyn_runs_the_exported_file(tmp_path):
    moordyn = pytest.importorskip("moordyn")
    from posmoor.mooring.moordyn_peer import _quiet

    system = load_moordyn(IEA_FILE)
    f = export_moordyn(system, tmp_path / "iea.dat", options={"threshIC": "1e-6"})
    with _quiet():
        m = moordyn.Create(str(f))
        x = np.concatenate([fb * FLIP for fb in system.fairleads_body])
        moordyn.Init(m, x, np.zeros_like(x))
        tens = []
        for i in range(moordyn.GetNumberPoints(m)):
            p = moordyn.GetPoint(m, i + 1)
            if moordyn.GetPointType(p) == moordyn.POINT_TYPE_COUPLED:
                tens.append(float(np.linalg.norm(moordyn.GetPointForce(p))))
        moordyn.Close(m)
    t = [s.t_fair for s in system.line_states(np.zeros(6))]
    # MoorDyn's dynamic-relaxation equilibrium (seabed springs, 50 segments) against the
    # elastic catenary.
    np.testing.assert_allclose(tens, t, rtol=1e-3)


def test_scenario_and_cli_take_a_moordyn_file():
    from typer.testing import CliRunner

    from posmoor.cli.app import app
    from posmoor.scenario.loader import load_scenario
    from posmoor.simulation.plant import _load_layout

    res = CliRunner().invoke(app, ["mooring", "import", str(IEA_FILE), "--json"])
    assert res.exit_code == 0, res.output
    rep = json.loads(res.stdout)
    assert [ln["azimuth_deg"] for ln in rep["lines"]] == pytest.approx([180.0, 300.0, 60.0])
    sc = load_scenario("default", [f"mooring.layout={IEA_FILE}"])
    assert _load_layout(sc).n_lines == 3


def _iea_text():
    return IEA_FILE.read_text()


@pytest.mark.parametrize(
    "edit, match",
    [
        (("3.0e6    kbot", "3.0e6    kbot\n1   WaveKin  - waves"), r"option WaveKin=1 is not"),
        (("3.0e6    kbot", "3.0e6    kbot\n2.0  SeabedSlope  - x"), r"option SeabedSlope=2\.0"),
        (("0.333  685.00  3.27E+09  -1.0      0", "0.333  685.00  3.27E+09  -1.0  1e4"), r"EI="),
        (("1   Vessel  -58.000", "1   Body1  -58.000"), r"point 1 has attachment 'body1'"),
    ],
)
def test_unsupported_input_is_named(edit, match):
    text = _iea_text().replace(*edit)
    with pytest.raises(MooringError, match=match):
        from posmoor.mooring.moordyn_io import to_system

        to_system(parse_moordyn(text))


def test_segments_that_do_not_connect_are_named():
    from posmoor.mooring.moordyn_io import to_system

    # Line 1 now ends at a free point 7 that no other line continues.
    text = (
        _iea_text()
        .replace(
            "6   Fixed   418.800 -725.383 -200.000    0    0    0    0",
            "6   Fixed   418.800 -725.383 -200.000    0    0    0    0\n"
            "7   Free    -400.0   0.0  -150.0    0    0    0    0",
        )
        .replace(
            "1     main       2         1     850.00", "1     main       2         7     850.00"
        )
    )
    with pytest.raises(MooringError, match=r"segments do not connect: line 1 ends at free point 7"):
        to_system(parse_moordyn(text))
    assert math.isfinite(load_moordyn(IEA_FILE).depth)


V1_IEA = """--------------------- MoorDyn Input File ------------------------------------
IEA-15 UMaine semi mooring in the MoorDyn v1 layout (same numbers as the v2 file)
----------------------- LINE DICTIONARY -------------------------------------
LineType  Diam  MassDenInAir  EA  BA/-zeta  Can  Cat  Cdn  Cdt
(-)  (m)  (kg/m)  (N)  (Pa-s/-)  (-)  (-)  (-)  (-)
main  0.333  685.00  3.27E+09  -1.0  0.82  0.27  2.0  0.4
----------------------- NODE PROPERTIES -------------------------------------
Node  Type  X  Y  Z  M  V  FX  FY  FZ  CdA  CA
(-)  (-)  (m)  (m)  (m)  (kg)  (m^3)  (kN)  (kN)  (kN)  (m^2)  (-)
1   Vessel  -58.000    0.000 -14.000  0  0  0  0  0  0  0
2   Fixed  -837.600    0.000 -200.000  0  0  0  0  0  0  0
3   Vessel   29.000   50.229 -14.000  0  0  0  0  0  0  0
4   Fixed   418.800  725.383 -200.000  0  0  0  0  0  0  0
5   Vessel   29.000  -50.229 -14.000  0  0  0  0  0  0  0
6   Fixed   418.800 -725.383 -200.000  0  0  0  0  0  0  0
----------------------- LINE PROPERTIES -------------------------------------
Line  LineType  UnstrLen  NumSegs  NodeAnch  NodeFair  Flags/Outputs
(-)  (-)  (m)  (-)  (-)  (-)  (-)
1  main  850.0  50  2  1  -
2  main  850.0  50  4  3  -
3  main  850.0  50  6  5  -
----------------------- SOLVER OPTIONS --------------------------------------
0.001  dtM
3.0e6  kbot
3.0e5  cbot
----------------------- OUTPUTS ---------------------------------------------
FairTen1
END
"""


def test_v1_file_reads_like_the_v2_file():
    from posmoor.mooring.moordyn_io import to_system

    model = parse_moordyn(V1_IEA)
    assert model.version == 1
    _same_system(to_system(model), load_moordyn(IEA_FILE), cdax_rtol=1e-15)
