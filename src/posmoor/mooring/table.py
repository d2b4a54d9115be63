"""Precomputed quasi-static catenary tables: fairlead and anchor forces of a line against its
fairlead's span and rise, by bicubic Hermite interpolation (``mooring.quasi_static: table``).

The time domain evaluates every quasi-static line at every RK4 stage; a warm-started Newton
solve of the elastic catenary (:func:`posmoor.mooring.catenary.catenary_kernel`) costs about
1 us, a table look-up a tenth of that. The table holds, on a uniform grid of span ``x_f`` and
rise ``z_f`` (line-plane convention of :mod:`posmoor.mooring.catenary`), the fairlead forces
H, V with their exact derivatives (the catenary's analytic stiffness); the cross derivatives
are central differences of those. The anchor force follows from the interpolated H, V as in
the catenary (Jonkman 2007: laid length L - V/w, H_A = max(H - C_B w L_B, 0) with seabed
contact, else H_A = H, V_A = V - w L), so its kink where friction takes H_A to zero is
exact rather than smoothed. Heavy lines only (w > 0); others are solved. Bicubic Hermite
interpolation of these (C1 across cells; Fritsch and Carlson 1980 for the cubic Hermite
basis) is the scheme MoorPy's and OrcaFlex's line look-up tables rely on in spirit (MoorPy
``Line.getLineTens`` tables; OrcaFlex "catenary lookup"). Outside the grid the exact
catenary is solved, so a table never gives a load it has not got. Written by hand: no
maintained library evaluates a bicubic Hermite patch inside a numba loop.
"""

from __future__ import annotations

import hashlib
import math

import numpy as np
from numba import njit
from numpy.typing import NDArray

from posmoor.mooring.catenary import catenary_kernel
from posmoor.mooring.spread_kernel import (
    add_line_pull,
    fairlead_geometry,
    load_to_body,
    solve_line,
)
from posmoor.vessel.kinematics import rzyx_entries

Array = NDArray[np.float64]

#: Newton tolerance and iteration limit of the exact solves (as the time-domain kernel's).
_TOL = 1e-10
_MAX_ITER = 100
#: Quantities tabulated per node, each as (f, f_u, f_v, f_uv) in unit-cell scaling.
Q_H, Q_V = range(2)
N_Q = 2
#: Default grid steps in span and rise. [m]
DX_DEFAULT = 1.0
DZ_DEFAULT = 0.5


@njit(cache=True)
def _build(x0, dx, nx, z0, dz, nz, length, ea, w, cb, out):
    """Exact catenary at every grid node: out[i, j, q, 0..2] = f, df/dx, df/dz of H and V
    (the analytic stiffness); returns the number of nodes that did not converge."""
    bad = 0
    for j in range(nz):
        z = z0 + j * dz
        h0 = 0.0
        v0 = 0.0
        for i in range(nx):
            x = x0 + i * dx
            r = catenary_kernel(x, z, length, ea, w, cb, True, h0, v0, _TOL, _MAX_ITER)
            h, v, ok = r[0], r[1], r[11]
            if not ok:
                bad += 1
                h0 = 0.0
                v0 = 0.0
            else:
                h0 = h
                v0 = v
            out[i, j, Q_H, 0] = h
            out[i, j, Q_H, 1] = r[6]
            out[i, j, Q_H, 2] = r[7]
            out[i, j, Q_V, 0] = v
            out[i, j, Q_V, 1] = r[8]
            out[i, j, Q_V, 2] = r[9]
    return bad


def _diff(a: Array, axis: int, step: float) -> Array:
    """Central differences (one-sided at the ends) of ``a`` along ``axis``. [per m]"""
    return np.gradient(a, step, axis=axis)


def build_table(
    length: float,
    ea: float,
    w: float,
    cb: float,
    x_range: tuple[float, float],
    z_range: tuple[float, float],
    dx: float = DX_DEFAULT,
    dz: float = DZ_DEFAULT,
) -> tuple[Array, Array]:
    """Hermite table of one homogeneous line over a span and rise range.

    Parameters
    ----------
    length, ea, w, cb : float
        Unstretched length [m], axial stiffness [N], submerged weight [N/m], seabed friction
        coefficient [-] (the anchor on a flat seabed at its own level).
    x_range, z_range : (float, float)
        Span (anchor to fairlead, horizontal) and rise (fairlead above anchor) covered. [m]
    dx, dz : float
        Grid steps. [m]

    Returns
    -------
    (table, grid)
        ``table`` (nx, nz, N_Q, 4): per node and quantity (H, V) the value
        and its derivatives times the cell size, (f, f_x dx, f_z dz, f_xz dx dz) [N];
        ``grid`` (6,): x0, dx, nx, z0, dz, nz.

    Raises
    ------
    ValueError
        If a node's catenary does not converge (the range reaches past what the line can
        span) or the range is empty.
    """
    x_lo, x_hi = max(0.0, float(x_range[0])), float(x_range[1])
    z_lo, z_hi = max(0.0, float(z_range[0])), float(z_range[1])
    if not (x_hi > x_lo and z_hi > z_lo and dx > 0 and dz > 0):
        raise ValueError(
            f"catenary table: span {x_range} m, rise {z_range} m, steps {dx}, {dz} m; allowed: "
            "increasing ranges (span >= 0, rise >= 0) and positive steps"
        )
    nx = int(math.ceil((x_hi - x_lo) / dx)) + 1
    nz = int(math.ceil((z_hi - z_lo) / dz)) + 1
    raw = np.zeros((nx, nz, N_Q, 4))
    bad = _build(x_lo, dx, nx, z_lo, dz, nz, length, ea, w, cb, raw)
    if bad:
        raise ValueError(
            f"catenary table: {bad} of {nx * nz} nodes did not converge (span {x_lo:.6g}.."
            f"{x_lo + (nx - 1) * dx:.6g} m, rise {z_lo:.6g}..{z_lo + (nz - 1) * dz:.6g} m, "
            f"line length {length} m); allowed: a range the line can span"
        )
    for q in range(N_Q):
        # cross derivative: the mean of d(f_x)/dz and d(f_z)/dx (equal for a smooth f)
        raw[:, :, q, 3] = 0.5 * (_diff(raw[:, :, q, 1], 1, dz) + _diff(raw[:, :, q, 2], 0, dx))
    tab = raw.copy()
    tab[..., 1] *= dx
    tab[..., 2] *= dz
    tab[..., 3] *= dx * dz
    return tab, np.array([x_lo, dx, nx, z_lo, dz, nz], dtype=float)


@njit(cache=True, inline="always")
def _basis(u):
    """Cubic Hermite basis on [0, 1]: value at 0, value at 1, slope at 0, slope at 1."""
    u2 = u * u
    u3 = u2 * u
    return 2.0 * u3 - 3.0 * u2 + 1.0, -2.0 * u3 + 3.0 * u2, u3 - 2.0 * u2 + u, u3 - u2


@njit(cache=True, inline="always")
def _patch(tab, k, i, j, q, a0, a1, b0, b1, c0, c1, d0, d1):
    """Bicubic Hermite patch of quantity q in cell (i, j) of table k at the basis values."""
    return c0 * (
        a0 * tab[k, i, j, q, 0] + a1 * tab[k, i + 1, j, q, 0]
        + b0 * tab[k, i, j, q, 1] + b1 * tab[k, i + 1, j, q, 1]
    ) + c1 * (
        a0 * tab[k, i, j + 1, q, 0] + a1 * tab[k, i + 1, j + 1, q, 0]
        + b0 * tab[k, i, j + 1, q, 1] + b1 * tab[k, i + 1, j + 1, q, 1]
    ) + d0 * (
        a0 * tab[k, i, j, q, 2] + a1 * tab[k, i + 1, j, q, 2]
        + b0 * tab[k, i, j, q, 3] + b1 * tab[k, i + 1, j, q, 3]
    ) + d1 * (
        a0 * tab[k, i, j + 1, q, 2] + a1 * tab[k, i + 1, j + 1, q, 2]
        + b0 * tab[k, i, j + 1, q, 3] + b1 * tab[k, i + 1, j + 1, q, 3]
    )  # fmt: skip


@njit(cache=True)
def table_lookup(tabs, grids, k, x, z):
    """``(inside, H, V)`` of table ``k`` at span x, rise z [m, N]; inside False off the grid."""
    x0, dx, nx = grids[k, 0], grids[k, 1], grids[k, 2]
    z0, dz, nz = grids[k, 3], grids[k, 4], grids[k, 5]
    fu = (x - x0) / dx
    fv = (z - z0) / dz
    if not (fu >= 0.0 and fv >= 0.0 and fu <= nx - 1.0 and fv <= nz - 1.0):
        return False, 0.0, 0.0
    i = min(int(fu), int(nx) - 2)
    j = min(int(fv), int(nz) - 2)
    a0, a1, b0, b1 = _basis(fu - i)
    c0, c1, d0, d1 = _basis(fv - j)
    h = _patch(tabs, k, i, j, Q_H, a0, a1, b0, b1, c0, c1, d0, d1)
    v = _patch(tabs, k, i, j, Q_V, a0, a1, b0, b1, c0, c1, d0, d1)
    return True, h, v


@njit(cache=True)
def spread_force_table(
    eta, anchors, fairleads_body, length, ea, w, cb, active, hv, tau_out, t_fair_out,
    t_anchor_out, tabs, grids, tab_of_line,
):  # fmt: skip
    """:func:`posmoor.mooring.system.spread_force_kernel` with the lines' forces from their
    tables (``tabs[tab_of_line[i]]``, ``grids[...]``), the exact catenary outside a table.

    The geometry (fairlead at ``p + R(Theta) r_b``, Fossen 2021 eq. 2.18; span, rise, the
    line's pull ``[-H e, +V]`` in NED; ``tau = [R^T F; R^T M]``) is the exact kernel's own
    (the inlined helpers of :mod:`posmoor.mooring.spread_kernel`). ``hv`` gets the
    tabulated (H, V), the warm start of any later exact solve. Returns the number of exact
    solves that did not converge.
    """
    r = rzyx_entries(eta[3], eta[4], eta[5])
    sums = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    nfail = 0
    for i in range(anchors.shape[0]):
        if active[i] < 0.5:
            t_fair_out[i] = 0.0
            t_anchor_out[i] = 0.0
            continue
        ax, ay, az, dx, dy, x_f, z_f = fairlead_geometry(
            r, fairleads_body[i, 0], fairleads_body[i, 1], fairleads_body[i, 2], eta, anchors[i]
        )
        k = tab_of_line[i]
        inside = False
        h = v = 0.0
        if k >= 0:
            inside, h, v = table_lookup(tabs, grids, k, x_f, z_f)
        if inside:
            wl = w[i] * length[i]
            if v < wl:  # seabed contact: laid length L - V/w, friction C_B w per metre
                t_anchor_out[i] = max(h - cb[i] * (wl - v), 0.0)
            else:
                t_anchor_out[i] = math.sqrt(h * h + (v - wl) * (v - wl))
            hv[i, 0] = h
            hv[i, 1] = v
        else:
            h, v, h_a, v_a, failed = solve_line(i, x_f, z_f, length, ea, w, cb, hv)
            nfail += failed
            t_anchor_out[i] = math.sqrt(h_a * h_a + v_a * v_a)
        t_fair_out[i] = math.sqrt(h * h + v * v)
        sums = add_line_pull(sums, h, v, dx, dy, x_f, ax, ay, az)
    load_to_body(r, sums, tau_out)
    return nfail


#: Tables built in this process, by line and range content (:func:`spread_tables`).
_CACHE: dict[str, tuple[Array, Array]] = {}


def operating_range(arrays: dict, depth: float) -> tuple[Array, Array]:
    """Span and rise ranges (n, 2) each line's table covers: its rest span +- half the water
    depth of horizontal offset, its rest rise +- (a tenth of the depth + 0.3 of the fairlead's
    horizontal radius, for heave, roll and pitch), clipped at 0. [m]"""
    anc = arrays["anchors"]
    fb = arrays["fairleads_body"]
    x_rest = np.hypot(fb[:, 0] - anc[:, 0], fb[:, 1] - anc[:, 1])
    z_rest = anc[:, 2] - fb[:, 2]
    rad = np.hypot(fb[:, 0], fb[:, 1])
    r_h = 0.5 * depth
    r_z = 0.1 * depth + 0.3 * rad
    xr = np.stack([np.maximum(x_rest - r_h, 0.0), x_rest + r_h], axis=1)
    zr = np.stack([np.maximum(z_rest - r_z, 0.0), z_rest + r_z], axis=1)
    return xr, zr


def spread_tables(
    arrays: dict, depth: float, dx: float = DX_DEFAULT, dz: float = DZ_DEFAULT
) -> tuple[Array, Array, NDArray[np.int64]]:
    """Tables of a spread's lines (``MooringSystem.kernel_arrays``), one per distinct line
    and range, cached per process by their content (a batch worker builds them once).
    Lines that are not heavy (w <= 0) get no table (index -1: solved exactly).

    Returns
    -------
    (tabs, grids, tab_of_line)
        ``tabs`` (n_tables, nx, nz, N_Q, 4) (padded to the largest grid), ``grids``
        (n_tables, 6), ``tab_of_line`` (n_lines,) int64.
    """
    xr, zr = operating_range(arrays, depth)
    keys: list[str] = []
    built: dict[str, tuple[Array, Array]] = {}
    for i in range(arrays["length"].size):
        if not arrays["w"][i] > 0.0:
            keys.append("")
            continue
        spec = (
            float(arrays["length"][i]), float(arrays["ea"][i]), float(arrays["w"][i]),
            float(arrays["cb"][i]), float(xr[i, 0]), float(xr[i, 1]), float(zr[i, 0]),
            float(zr[i, 1]), float(dx), float(dz),
        )  # fmt: skip
        key = hashlib.sha256(repr(spec).encode()).hexdigest()
        keys.append(key)
        if key not in built:
            if key not in _CACHE:
                _CACHE[key] = build_table(*spec[:4], spec[4:6], spec[6:8], dx, dz)
            built[key] = _CACHE[key]
    order = list(built)
    nxm = max((t.shape[0] for t, _ in built.values()), default=2)
    nzm = max((t.shape[1] for t, _ in built.values()), default=2)
    tabs = np.zeros((len(order), nxm, nzm, N_Q, 4))
    grids = np.zeros((len(order), 6))
    for k, key in enumerate(order):
        t, g = built[key]
        tabs[k, : t.shape[0], : t.shape[1]] = t
        grids[k] = g
    tab_of_line = np.array([order.index(k) if k else -1 for k in keys], dtype=np.int64)
    return tabs, grids, tab_of_line
