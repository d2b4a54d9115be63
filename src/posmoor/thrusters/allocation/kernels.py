"""Compiled kernels of the QP allocation: constraint set-up, quadprog's ``qpgen2_`` called
from compiled code, unpacking of the solution and the loads it gives."""

from __future__ import annotations

import math
from importlib.metadata import PackageNotFoundError, version

import numpy as np
import quadprog
from numba import njit
from numpy.typing import NDArray

Array = NDArray[np.float64]


def _load_qpgen2() -> object | None:
    """quadprog's own solver routine ``qpgen2_``, for calls from compiled code, or None.

    ``quadprog.solve_qp`` copies every input, allocates the outputs and wraps them on each
    call, which costs more than the solve on this small problem. The same C routine is
    exported by the extension module; numba calls it by name once the module is loaded into
    LLVM's symbol table. None when this quadprog build does not export it with the
    signature of quadprog >= 0.1.10 (the allocator then calls ``solve_qp``).
    """
    try:
        import ctypes

        import llvmlite.binding as llvm
        from numba import types

        lib = ctypes.CDLL(quadprog.__file__)
        lib.qpgen2_  # noqa: B018 (raises AttributeError when it is not exported)
        ver = tuple(int(v) for v in version("quadprog").split(".")[:3])
        if ver < (0, 1, 10):  # older builds take the integers by reference
            return None
        llvm.load_library_permanently(quadprog.__file__)
    except (AttributeError, OSError, ValueError, ImportError, PackageNotFoundError):
        return None
    vp, ci = types.voidptr, types.intc
    # int qpgen2_(G, a, n, x, lagr, obj, C, b, q, meq, iact, nact, iter, work, factorized)
    sig = ci(vp, vp, ci, vp, vp, vp, vp, vp, ci, ci, vp, vp, vp, vp, ci)
    return types.ExternalFunction("qpgen2_", sig)


@njit(cache=True)
def _fill_wedges(
    ct: Array,
    b: Array,
    col0: int,
    slots: NDArray[np.int64],
    alpha: Array,
    rate: Array,
    dt: float,
    free: bool,
    sectors: Array,
    nsec: NDArray[np.int64],
    poly_col: int,
    n_pk: int,
    poly_nx: Array,
    poly_ny: Array,
    poly_b: Array,
) -> None:
    """Write the linearised rate-limit / sector wedge of every rotatable thruster, in place.

    ``ct`` is the constraint matrix transposed (one row per constraint). Wedge [lo, hi] =
    [a0 - h, a0 + h], h = min(rate dt, pi/2) (pi/2 when ``free`` and a sector is near), cut
    at the nearest sector edge on either side. Rows: u(lo) x F >= 0, F x u(hi) >= 0,
    u(mid) . F >= 0 (2-D cross products; the last removes the opposite ray of a narrow
    wedge). A free thruster with no sectors gets zero rows with b = -1 (0 >= -1, never
    active), so the structure of C never changes.

    With ``n_pk > 0`` the thruster's polygon is reduced to the ``n_pk`` rows starting at
    ``poly_col + n_pk q``: the edges whose arc overlaps the wedge, unused rows inactive. Inside
    a cone the polygon's boundary is made of the edges that span the cone's directions (the
    polygon is star-shaped about the origin), so the feasible set, and with it the optimum
    of the strictly convex QP, is the same as with all N edges.
    """
    two_pi = 2.0 * math.pi
    n_poly = poly_nx.shape[0]
    arc = two_pi / n_poly
    for q in range(slots.shape[0]):
        col = col0 + 3 * q
        rx, ry = 2 * slots[q], 2 * slots[q] + 1
        ns = nsec[q]
        if free and ns == 0:
            for e in range(3):
                ct[col + e, rx] = 0.0
                ct[col + e, ry] = 0.0
                b[col + e] = -1.0
            continue
        a0 = alpha[q]
        for e in range(ns):  # a measured angle inside a sector: use the nearer edge
            s0, s_len = sectors[q, e, 0], sectors[q, e, 1]
            off = (a0 - s0) % two_pi
            if 0.0 < off < s_len:
                a0 = s0 if off < 0.5 * s_len else s0 + s_len
        half = 0.5 * math.pi if free else min(rate[q] * dt, 0.5 * math.pi)
        lo, hi = a0 - half, a0 + half
        for e in range(ns):
            s0, s_len = sectors[q, e, 0], sectors[q, e, 1]
            # distances to the sector's edges; an angle resting on an edge is a rounding
            # error away from it, and "2 pi minus rounding" means zero, not a full turn
            d_hi = (s0 - a0) % two_pi
            d_lo = (a0 - s0 - s_len) % two_pi
            if d_hi > two_pi - 1e-9:
                d_hi = 0.0
            if d_lo > two_pi - 1e-9:
                d_lo = 0.0
            hi = min(hi, a0 + d_hi)
            lo = max(lo, a0 - d_lo)
        if hi - lo < 1e-9:  # a zero-width wedge makes two opposite active constraints
            lo, hi = lo - 5e-10, hi + 5e-10
        mid = 0.5 * (lo + hi)
        ct[col, rx], ct[col, ry] = -math.sin(lo), math.cos(lo)
        ct[col + 1, rx], ct[col + 1, ry] = math.sin(hi), -math.cos(hi)
        ct[col + 2, rx], ct[col + 2, ry] = math.cos(mid), math.sin(mid)
        b[col] = 0.0
        b[col + 1] = 0.0
        b[col + 2] = 0.0
        if n_pk > 0:
            # edge k spans [k, k + 1] arc; a margin of 1e-9 rad keeps a wedge ending on a
            # vertex clear of rounding
            k0 = math.floor((lo - 1e-9) / arc)
            k1 = math.floor((hi + 1e-9) / arc)
            pc = poly_col + n_pk * q
            for e in range(n_pk):
                k = k0 + e
                if k <= k1:
                    kk = k % n_poly
                    ct[pc + e, rx], ct[pc + e, ry] = poly_nx[kk], poly_ny[kk]
                    b[pc + e] = poly_b[q]
                else:
                    ct[pc + e, rx], ct[pc + e, ry] = 0.0, 0.0
                    b[pc + e] = -1.0


_QPGEN2 = _load_qpgen2()
_NO_ANGLES = np.zeros(0)  # alpha_present not given


@njit(cache=True)
def _qp_setup(
    ct: Array,
    b_tmpl: Array,
    b: Array,
    demand: Array,
    dof_idx: NDArray[np.int64],
    scales: Array,
    alpha: Array,
    measured: Array,
    frozen: NDArray[np.bool_],
    layout: NDArray[np.int64],
    rot: NDArray[np.int64],
    rot_slot: NDArray[np.int64],
    rate_rot: Array,
    dt: float,
    free: bool,
    sector_rot: Array,
    nsec_rot: NDArray[np.int64],
    poly_nx: Array,
    poly_ny: Array,
    poly_b: Array,
    bound: Array,
) -> None:
    """Linearisation angles, the constraint right-hand side ``b`` (demand, wedges,
    polygons, thrust-sum bound) and the rows of ``ct`` that move with the angles, in place.

    ``alpha`` takes the ``measured`` angles (when there are as many) except where a
    thruster is frozen, wrapped to [-pi, pi); ``layout`` = (wedge row, polygon row, rows
    per reduced polygon or 0, thrust-sum row or -1); ``bound`` = (ratio, floor / F0,
    1 / (L_h F0), 1 / F0) of the thrust-sum bound (see :func:`_fill_thrust_sum`).
    """
    r = alpha.shape[0]
    take = measured.shape[0] == r
    for i in range(r):
        a = measured[i] if take and not frozen[i] else alpha[i]
        alpha[i] = (a + math.pi) % (2.0 * math.pi) - math.pi
    b[:] = b_tmpl
    for j in range(dof_idx.shape[0]):
        b[j] = demand[dof_idx[j]] / scales[j]
    a_rot = np.empty(rot.shape[0])
    for q in range(rot.shape[0]):
        a_rot[q] = alpha[rot[q]]
    _fill_wedges(
        ct,
        b,
        layout[0],
        rot_slot,
        a_rot,
        rate_rot,
        dt,
        free,
        sector_rot,
        nsec_rot,
        layout[1],
        layout[2],
        poly_nx,
        poly_ny,
        poly_b,
    )
    if layout[3] >= 0:
        _fill_thrust_sum(ct, b, layout[3], layout[0], rot_slot, demand, bound, dt, free)


@njit(cache=True)
def _fill_thrust_sum(
    ct: Array,
    b: Array,
    col: int,
    wedge_col: int,
    slots: NDArray[np.int64],
    demand: Array,
    bound: Array,
    dt: float,
    free: bool,
) -> None:
    """The thrust-sum bound's row, in place: sum_q u(mid_q) . F_q <= B (nondimensional).

    B = min(ratio T_min + floor, S_prev + R dt, S_max) (the second term only with a rate
    R >= 0: ``bound[4]``, S_prev = ``bound[5]`` the last call's sum |F_i|; the third only
    with a cap S_max = ``bound[6]`` >= 0), T_min = max(|(X, Y)|, |N| / L_h) the least total
    thrust any allocation needs for the demand's horizontal force and yaw moment (a thrust
    F_i at lever r_i gives |F_i| of force and at most |F_i| L_h of moment, L_h the largest
    horizontal lever). Inside its wedge of half-width h a thrust is within h of u(mid), so
    u(mid) . F >= |F| cos h and the row bounds sum |F_i| <= B / cos h: a linear bound on
    the extended thrust's 1-norm, the internal (opposing) forces included. The wedge's third
    row holds u(mid); frozen thrusters are left out of the sum. With ``free`` (no rate
    limit: no wedge to bound |F| by) the row is left inactive (0 >= -1).
    """
    if free:
        for q in range(slots.shape[0]):
            ct[col, 2 * slots[q]] = 0.0
            ct[col, 2 * slots[q] + 1] = 0.0
        b[col] = -1.0
        return
    t_min = max(math.hypot(demand[0], demand[1]), abs(demand[5]) * bound[2] / bound[3])
    for q in range(slots.shape[0]):
        rx, ry = 2 * slots[q], 2 * slots[q] + 1
        ct[col, rx] = -ct[wedge_col + 3 * q + 2, rx]
        ct[col, ry] = -ct[wedge_col + 3 * q + 2, ry]
    budget = bound[0] * t_min * bound[3] + bound[1]
    if bound[4] >= 0.0:
        budget = min(budget, bound[5] + bound[4] * dt)
    if bound[6] >= 0.0:
        budget = min(budget, bound[6])
    b[col] = -budget


@njit(cache=True)
def _note_thrust_sum(bound: Array, out: Array, rot: NDArray[np.int64], f0: float) -> None:
    """Keep this call's sum |F_i| over the rotatable thrusters (nondimensional) in
    ``bound[5]``, the S_prev of the next call's rate term (``out`` of ``_qp_finish``)."""
    acc = 0.0
    for q in range(rot.shape[0]):
        acc += abs(out[rot[q]])
    bound[5] = acc / f0


@njit(cache=True)
def _qp_finish(
    out: Array,
    x: Array,
    lagr: Array,
    f0: float,
    scales: Array,
    rot: NDArray[np.int64],
    rot_slot: NDArray[np.int64],
    frz: NDArray[np.int64],
    frz_slot: NDArray[np.int64],
    frozen_angle: Array,
    alpha0: Array,
    positions: Array,
    power_coeff: Array,
    sat_level: Array,
    demand: Array,
    dof_idx: NDArray[np.int64],
) -> None:
    """Thrusts and angles from the solution, the slack and the loads, packed into ``out``.

    ``out`` (5r + 6 + 3m + 2): thrust, angle, power, saturated (1/0), idle (1/0) per
    thruster; the load T(alpha) f (6); residual, slack and demand multipliers per
    controlled DOF; the shortfall; the number of idle thrusters. One array is returned to
    Python instead of nine.
    """
    r = alpha0.shape[0]
    m = dof_idx.shape[0]
    thrust, alpha, busy = _unpack(x, f0, rot, rot_slot, frz, frz_slot, frozen_angle, alpha0)
    tau, residual, power, sat, shortfall = _loads(
        alpha, thrust, positions, power_coeff, sat_level, demand, dof_idx, scales
    )
    out[5 * r : 6 * r] = 0.0
    for i in range(r):
        out[i] = thrust[i]
        out[r + i] = alpha[i]
        out[2 * r + i] = power[i]
        out[3 * r + i] = 1.0 if sat[i] else 0.0
        out[4 * r + i] = 0.0
    n_idle = 0
    for q in range(busy.shape[0]):
        if not busy[q]:
            out[4 * r + rot[q]] = 1.0
            n_idle += 1
    o = 5 * r
    out[o : o + 6] = tau
    k2 = x.shape[0] - 2 * m
    for j in range(m):
        out[o + 6 + j] = residual[j]
        out[o + 6 + m + j] = (x[k2 + j] - x[k2 + m + j]) * scales[j]
        out[o + 6 + 2 * m + j] = lagr[j]
    out[o + 6 + 3 * m] = shortfall
    out[o + 7 + 3 * m] = n_idle


if _QPGEN2 is not None:

    @njit(cache=True)
    def _qp_direct(
        ct: Array,
        b_tmpl: Array,
        g_inv: Array,
        a_lin: Array,
        n_eq: int,
        fw: Array,
        iw: NDArray[np.int32],
        demand: Array,
        dof_idx: NDArray[np.int64],
        scales: Array,
        alpha: Array,
        measured: Array,
        frozen: NDArray[np.bool_],
        layout: NDArray[np.int64],
        rot: NDArray[np.int64],
        rot_slot: NDArray[np.int64],
        rate_rot: Array,
        dt: float,
        free: bool,
        sector_rot: Array,
        nsec_rot: NDArray[np.int64],
        poly_nx: Array,
        poly_ny: Array,
        poly_b: Array,
        f0: float,
        frz: NDArray[np.int64],
        frz_slot: NDArray[np.int64],
        frozen_angle: Array,
        positions: Array,
        power_coeff: Array,
        sat_level: Array,
        bound: Array,
    ) -> tuple[int, int, Array]:
        """One allocation in compiled code: set up, ``qpgen2_`` (quadprog's Goldfarb-Idnani
        routine, on copies of G, a, C and b as ``solve_qp`` makes), unpack, loads.

        ``fw`` and ``iw`` are the work arrays preallocated by ``QPAllocator._layout``;
        ``alpha`` is updated in place (see ``_qp_setup``). Returns (error code of
        ``qpgen2_``, its iterations, the packed result of ``_qp_finish``).
        """
        nv, q = g_inv.shape[0], b_tmpl.shape[0]
        o_a = nv * nv
        o_c = o_a + nv
        o_b = o_c + q * nv
        o_x = o_b + q
        o_l = o_x + nv
        o_o = o_l + q
        o_w = o_o + 1
        g_w, a_w, c_w = fw[:o_a], fw[o_a:o_c], fw[o_c:o_b]
        b_w, x, lagr = fw[o_b:o_x], fw[o_x:o_l], fw[o_l:o_o]
        _qp_setup(
            ct,
            b_tmpl,
            b_w,
            demand,
            dof_idx,
            scales,
            alpha,
            measured,
            frozen,
            layout,
            rot,
            rot_slot,
            rate_rot,
            dt,
            free,
            sector_rot,
            nsec_rot,
            poly_nx,
            poly_ny,
            poly_b,
            bound,
        )
        g_w[:] = g_inv.ravel()
        a_w[:] = a_lin
        c_w[:] = ct.ravel()
        ierr = _QPGEN2(
            g_w.ctypes,
            a_w.ctypes,
            nv,
            x.ctypes,
            lagr.ctypes,
            fw[o_o:o_w].ctypes,
            c_w.ctypes,
            b_w.ctypes,
            q,
            n_eq,
            iw[:q].ctypes,
            iw[q : q + 1].ctypes,
            iw[q + 1 : q + 3].ctypes,
            fw[o_w:].ctypes,
            1,
        )
        r, m = alpha.shape[0], dof_idx.shape[0]
        out = np.empty(5 * r + 8 + 3 * m)
        _qp_finish(
            out,
            x,
            lagr,
            f0,
            scales,
            rot,
            rot_slot,
            frz,
            frz_slot,
            frozen_angle,
            alpha,
            positions,
            power_coeff,
            sat_level,
            demand,
            dof_idx,
        )
        if layout[3] >= 0 and ierr != 1:
            _note_thrust_sum(bound, out, rot, f0)
        return ierr, int(iw[q + 1]), out

else:  # QPAllocator then goes through quadprog.solve_qp
    _qp_direct = None


@njit(cache=True)
def _unpack(
    x: Array,
    f0: float,
    rot: NDArray[np.int64],
    rot_slot: NDArray[np.int64],
    frz: NDArray[np.int64],
    frz_slot: NDArray[np.int64],
    frozen_angle: Array,
    alpha0: Array,
) -> tuple[Array, Array, NDArray[np.bool_]]:
    """Thrust and angle per thruster from the QP's (F_x, F_y); flags the busy rotatable ones.

    A rotatable thruster's thrust is |F| along atan2(F_y, F_x); one left idle keeps its angle
    (atan2 of rounding noise is arbitrary). A frozen one gives the signed projection on its
    stuck direction. Stopped thrusters stay at zero.
    """
    r = alpha0.shape[0]
    thrust = np.zeros(r)
    alpha = alpha0.copy()
    busy = np.ones(rot.shape[0], dtype=np.bool_)
    for q in range(rot.shape[0]):
        fx, fy = x[2 * rot_slot[q]] * f0, x[2 * rot_slot[q] + 1] * f0
        mag = math.hypot(fx, fy)
        thrust[rot[q]] = mag
        if mag > 1e-12 * f0:
            alpha[rot[q]] = math.atan2(fy, fx)
        else:
            busy[q] = False
    for q in range(frz.shape[0]):
        fx, fy = x[2 * frz_slot[q]] * f0, x[2 * frz_slot[q] + 1] * f0
        a_f = frozen_angle[frz[q]]
        thrust[frz[q]] = fx * math.cos(a_f) + fy * math.sin(a_f)
        alpha[frz[q]] = a_f
    for i in range(r):
        alpha[i] = (alpha[i] + math.pi) % (2.0 * math.pi) - math.pi
    return thrust, alpha, busy


@njit(cache=True)
def _loads(
    alpha: Array,
    thrust: Array,
    positions: Array,
    power_coeff: Array,
    sat_level: Array,
    demand: Array,
    dof_idx: NDArray[np.int64],
    scales: Array,
) -> tuple[Array, Array, Array, NDArray[np.bool_], float]:
    """T(alpha) f by eq. 2.31 column by column, the residual in the controlled DOFs, the
    |T|^(3/2) power, saturation flags and the scaled shortfall ||residual|| / ||demand||."""
    tau = np.zeros(6)
    r = thrust.shape[0]
    power = np.empty(r)
    sat = np.empty(r, dtype=np.bool_)
    for i in range(r):
        ca, sa, t = math.cos(alpha[i]), math.sin(alpha[i]), thrust[i]
        lx, ly, lz = positions[i, 0], positions[i, 1], positions[i, 2]
        tau[0] += ca * t
        tau[1] += sa * t
        tau[3] += -lz * sa * t
        tau[4] += lz * ca * t
        tau[5] += (lx * sa - ly * ca) * t
        coeff = power_coeff[0, i] if t >= 0.0 else power_coeff[1, i]
        power[i] = coeff * abs(t) ** 1.5
        sat[i] = abs(t) >= sat_level[i] * (1.0 - 1e-9)
    m = dof_idx.shape[0]
    residual = np.empty(m)
    rn, dn = 0.0, 0.0
    for j in range(m):
        residual[j] = demand[dof_idx[j]] - tau[dof_idx[j]]
        rn += (residual[j] / scales[j]) ** 2
        dn += (demand[dof_idx[j]] / scales[j]) ** 2
    shortfall = 0.0 if dn == 0.0 else math.sqrt(rn / dn)
    return tau, residual, power, sat, shortfall
