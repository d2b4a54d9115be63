"""Catenary tables (mooring.quasi_static: table) against the exact catenary and MoorPy, and
a table-driven time domain against the exact-catenary run."""

import contextlib
import io
import os

import numpy as np
import pytest

from posmoor.mooring import table as T
from posmoor.mooring.catenary import Regime, catenary_kernel
from posmoor.mooring.layouts import load_layout

os.environ.setdefault("PYTHONBREAKPOINT", "0")  # MoorPy's catenary has bare breakpoint() calls


@pytest.fixture(scope="module")
def north_sea():
    s = load_layout("north-sea")
    a = s.kernel_arrays()
    return s, a, T.spread_tables(a, s.depth)


def _exact(x, z, line):
    r = catenary_kernel(x, z, *line, True, 0.0, 0.0, 1e-12, 200)
    assert r[11]
    return r


def _anchor_tension(h, v, length, w, cb):
    # what spread_force_table computes from the interpolated H, V
    wl = w * length
    return max(h - cb * (wl - v), 0.0) if v < wl else float(np.hypot(h, v - wl))


def test_table_matches_exact_catenary_over_operating_range(north_sea):
    """H, V and the anchor tension within 3e-5 of the fairlead tension at 3000 random
    spans and rises of the north-sea table's range (+-100 m offset, +-34 m rise): suspended,
    touchdown and zero-anchor-tension touchdown lines, up to 4.7 MBL."""
    s, a, (tabs, grids, tab_of_line) = north_sea
    (xr, zr) = (r[0] for r in T.operating_range(a, s.depth))
    line = tuple(float(a[k][0]) for k in ("length", "ea", "w", "cb"))
    rng = np.random.default_rng(3)
    regimes = set()
    worst = 0.0
    for x, z in zip(rng.uniform(*xr, 3000), rng.uniform(*zr, 3000), strict=True):
        r = _exact(x, z, line)
        inside, h, v = T.table_lookup(tabs, grids, int(tab_of_line[0]), x, z)
        assert inside
        tf = np.hypot(r[0], r[1])
        ta = _anchor_tension(h, v, line[0], line[2], line[3])
        err = max(abs(h - r[0]), abs(v - r[1]), abs(ta - np.hypot(r[2], r[3]))) / tf
        worst = max(worst, err)
        regimes.add(int(r[5]))
    assert {Regime.SUSPENDED, Regime.TOUCHDOWN, Regime.TOUCHDOWN_ZERO_ANCHOR} <= regimes
    assert worst < 3e-5


def test_table_through_slack_and_off_grid():
    """Across the kink where the line goes slack (hanging, H = 0) the Hermite patch stays
    within 1e-4 of the tension; off the grid the lookup says so (the exact solve takes over)."""
    line = (1365.0, 603970306.7328, 1203.84, 1.0)
    tab, grid = T.build_table(*line, (1100.0, 1260.0), (170.0, 200.0))
    tabs, grids = tab[None], grid[None]
    regimes = set()
    worst = 0.0
    for x in np.linspace(1100.0, 1260.0, 321):
        for z in np.linspace(170.0, 200.0, 31):
            r = _exact(x, z, line)
            _, h, v = T.table_lookup(tabs, grids, 0, x, z)
            worst = max(worst, max(abs(h - r[0]), abs(v - r[1])) / np.hypot(r[0], r[1]))
            regimes.add(int(r[5]))
    assert Regime.HANGING in regimes and Regime.TOUCHDOWN_ZERO_ANCHOR in regimes
    assert worst < 1e-4
    assert not T.table_lookup(tabs, grids, 0, 1300.0, 185.0)[0]
    assert not T.table_lookup(tabs, grids, 0, 1200.0, 169.0)[0]


def test_table_against_moorpy(north_sea):
    """The tabulated fairlead forces against MoorPy's catenary (a peer code) at rest and at
    +-20 m span, +-5 m rise: within 1e-4 of the tension."""
    moorpy_catenary = pytest.importorskip("moorpy.Catenary").catenary
    s, a, (tabs, grids, tab_of_line) = north_sea
    line = tuple(float(a[k][0]) for k in ("length", "ea", "w", "cb"))
    x0 = float(np.hypot(*(a["fairleads_body"][0, :2] - a["anchors"][0, :2])))
    z0 = float(a["anchors"][0, 2] - a["fairleads_body"][0, 2])
    for dx in (-20.0, 0.0, 20.0):
        for dz in (-5.0, 0.0, 5.0):
            with contextlib.redirect_stdout(io.StringIO()):
                fah, fav, fbh, fbv, info = moorpy_catenary(
                    x0 + dx, z0 + dz, line[0], line[1], line[2], CB=line[3], Tol=1e-10,
                    MaxIter=200,
                )  # fmt: skip
            _, h, v = T.table_lookup(tabs, grids, int(tab_of_line[0]), x0 + dx, z0 + dz)
            tf = np.hypot(fbh, fbv)
            assert abs(h + fbh) < 1e-4 * tf and abs(v + fbv) < 1e-4 * tf


def test_tables_shared_per_line_and_cached(north_sea):
    """One table per distinct line and range (the eight north-sea lines have three fairlead
    geometries), built once per process: a second call returns the cached arrays' values."""
    s, a, (tabs, grids, tab_of_line) = north_sea
    assert tabs.shape[0] == len(set(tab_of_line.tolist())) < a["length"].size
    again = T.spread_tables(a, s.depth)
    np.testing.assert_array_equal(again[0], tabs)


def test_table_range_refused_with_field_and_range():
    with pytest.raises(ValueError, match="span"):
        T.build_table(1365.0, 6e8, 1200.0, 1.0, (1200.0, 1100.0), (170.0, 200.0))


@pytest.fixture(scope="module")
def runs():
    import posmoor

    out = {}
    for mode in ("exact", "table"):
        sc = posmoor.load_scenario(
            "default", ["duration=600", "output.interval=1.0", f"mooring.quasi_static={mode}"]
        )
        out[mode] = posmoor.simulate(sc).dataset
    return out


def test_table_run_matches_exact_run(runs):
    """600 s of the default storm (surge std 2-3 m, tensions 2-4 MN): offsets within 1 mm
    and fairlead tensions within 1e-4 of their range of the exact-catenary run."""
    a, b = runs["exact"], runs["table"]
    assert float(np.abs(a["eta"] - b["eta"]).sel(dof=["surge", "sway"]).max()) < 1e-3
    ta, tb = a["line_tension_fairlead"].values, b["line_tension_fairlead"].values
    assert np.abs(ta - tb).max() < 1e-4 * np.ptp(ta)
    assert float(a["eta"].sel(dof="surge").std()) > 0.5  # the rig moves: the check bites
