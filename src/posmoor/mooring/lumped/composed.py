"""Compiled core of lumped-mass lines made of a composition (issue 15 item 1): the kernels of
:mod:`posmoor.mooring.lumped.kernels` with per-element properties (each element takes the EA
or load-strain table, mass, diameter and Morison coefficients of the composition segment it
lies in) and point loads (clump weights, buoys) at the nodes.

Why a second set of kernels instead of per-element arrays in the first: the homogeneous
lines' kernels are compiled with ``fastmath``, and any change to their expressions changes
their rounding; the settled start of a dynamic run then stops one relaxation check earlier or
later and the golden results (1e-12) move by 1e-8. Homogeneous lines therefore keep their
kernels untouched; a line set with any multi-segment line runs on these. The seabed contact
and friction code is the same model as there (MoorDyn v2, Housner et al. 2022) evaluated with
the node's contact diameter; a change to one belongs in both.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit
from numba.core import types
from numba.experimental import structref

from posmoor.mooring.lumped.kernels import _set_fairleads, node_drag_seabed_acceleration

__all__ = [
    "ComposedData",
    "composed_advance",
    "composed_end_forces",
    "composed_energy",
    "composed_forces",
]


@njit(cache=True)
def _table_tension(strain, tab, n_rows):
    """Tension of a piecewise-linear load-strain table ``tab[:n_rows] = (strain, tension)``
    at ``strain`` > 0, extended beyond its last row with the last slope. [N]"""
    j = 1
    while j < n_rows - 1 and tab[j, 0] < strain:
        j += 1
    e0, t0 = tab[j - 1, 0], tab[j - 1, 1]
    e1, t1 = tab[j, 0], tab[j, 1]
    return t0 + (t1 - t0) * (strain - e0) / (e1 - e0)


@njit(cache=True, fastmath=True)
def composed_forces(
    r, v, seg_length, ea, ba, mass, wet, diam, cdn, cdt, can, cat, pnt, ls_tab, ls_n,
    rho_w, depth, kb, cb, mu, v_fric, stick, current, relax, free_end, fnet, acc, damp, segf,
):  # fmt: skip
    """Net force on every node and acceleration of every free node (thesis eq. 2.13-2.19).

    The cable PDE (2.19) discretised by lumped masses (Hall & Goupee 2015): segment k joins
    nodes k and k+1; its axial force is the Hooke term of eq. 2.19 (no compression) plus a
    Kelvin-Voigt term, ``(EA e + BA de/dt) t_k`` with strain e = l_k/l0 - 1; each node carries
    half of its adjacent segments' weight and hydrodynamic load.

    Parameters
    ----------
    r, v : ndarray, shape (L, n+1, 3)
        Node positions (NED) [m] and velocities [m/s], anchor first.
    seg_length : ndarray, shape (L, n)
        Unstretched length l0 of each segment (each element of the discretised line; a line
        composition gives its elements the properties of the composition's segment they lie
        in, so every per-element array below may vary along the line). [m]
    ea, ba : ndarray, shape (L, n)
        Axial stiffness [N] and internal (strain-rate) damping [N s].
    mass, wet : ndarray, shape (L, n)
        Mass per unstretched length [kg/m] and submerged weight per unstretched length (eq. 2.15
        times 1+e) [N/m].
    diam : ndarray, shape (L, n)
        Hydrodynamic (volume-equivalent) diameter D. [m]
    cdn, cdt, can, cat : ndarray, shape (L, n)
        Normal and tangential drag and added-mass (eq. 2.17) coefficients, with MoorDyn's and
        MoorPy's definitions (Hall 2015, MoorDyn v2 line types ``Cd``, ``CdAx``): the normal
        drag acts on the projected area D per length, the axial drag on the surface pi D per
        length (eq. 2.16a/b with D and pi D).
    pnt : ndarray, shape (L, n+1, 2)
        Point load at each node: mass [kg] and net weight, positive down [N] (a clump weight
        or a buoy at a joint of a composition, as a MoorDyn point with Ca = CdA = 0).
    ls_tab, ls_n : ndarray, shapes (L, n, K, 2) and (L, n)
        Load-strain table of each element, rows (strain [-], tension [N]) from (0, 0), and
        its number of rows; 0 rows: linear, EA e. Beyond the last row the last slope holds.
    rho_w, depth : float
        Water density [kg/m^3], seabed depth (NED z of the seabed) [m].
    kb, cb : float
        Seabed stiffness [Pa/m] and damping [Pa s/m] per contact area (D x half-segment length).
    mu : ndarray, shape (L,)
        Seabed (kinetic) friction coefficient of each line [-].
    v_fric : float
        Sliding speed at which friction saturates [m/s]: MoorDyn v2's linear-damping
        regularisation (Housner, Hall et al. 2022, NREL/CP-5000-82033: friction
        -mu N v / max(|v|, v_c), v_c = 1 / FricDamp, FricDamp 200 s/m by default).
    stick : ndarray, shape (L, n+1, 2)
        Horizontal deflection of each laid node from its stick point [m] (state, advanced by
        ``composed_advance``). A velocity-regularised friction vanishes at rest, so on its own
        it lets a laid line creep to the frictionless equilibrium; the stick spring (the
        seabed's normal stiffness per contact area, k_b D l, in shear) holds what friction
        holds at rest, up to the capacity mu N less the damping part of the friction.
    current : ndarray, shape (3,)
        Uniform current velocity, NED. [m/s]
    relax : float
        Mass-proportional relaxation damping used only to settle statics (0 in dynamics). [1/s]
    free_end : ndarray of bool, shape (L,)
        The fairlead node is free (a released line) instead of prescribed.
    fnet, acc : ndarray, shape (L, n+1, 3)
        Output: net force on each node (tension, damping, weight, drag, seabed) [N] and the
        acceleration [m/s^2] from all of it except the seabed damper and friction (zero on
        prescribed nodes).
    damp : ndarray, shape (L, n+1, 3)
        Output: the left-out seabed terms as damping rates [1/s], vertical (c_b D l times the
        vertical inverse mass) and horizontal (regularised friction mu N / max(|v_h|, v_fric)
        over the normal-direction mass): the full acceleration is acc - damp v; and the
        largest stick deflection the friction capacity left allows [m]. The rates are stiff
        (about 270 1/s for chain with MoorDyn's c_b), so ``composed_advance`` integrates them
        implicitly.
    segf : ndarray, shape (L, n, 8)
        Work: per segment the axial force vector, the stretched length and the chord vector.
    """
    n_lines, nn, _ = r.shape
    n = nn - 1
    for i in range(n_lines):
        for k in range(n):
            l0 = seg_length[i, k]
            inv_l0 = 1.0 / l0
            dx = r[i, k + 1, 0] - r[i, k, 0]
            dy = r[i, k + 1, 1] - r[i, k, 1]
            dz = r[i, k + 1, 2] - r[i, k, 2]
            ls = math.sqrt(dx * dx + dy * dy + dz * dz)
            # A slack line without bending stiffness may fold two nodes onto each other (after
            # a release, say): the segment then has no direction and carries no force.
            inv_ls = 1.0 / ls if ls > 1e-9 * l0 else 0.0
            # Stretch rate dl/dt = t . (v_{k+1} - v_k).
            ldot = (
                dx * (v[i, k + 1, 0] - v[i, k, 0])
                + dy * (v[i, k + 1, 1] - v[i, k, 1])
                + dz * (v[i, k + 1, 2] - v[i, k, 2])
            ) * inv_ls
            strain = ls * inv_l0 - 1.0
            # A cable cannot push (eq. 2.19 holds for e > 0 only); the damper acts either way,
            # as in MoorDyn. A fibre segment follows its load-strain table (DNV-OS-E301 Ch.2
            # Sec.2 [4.1]), else EA e.
            if strain <= 0.0:
                tens = 0.0
            elif ls_n[i, k] > 0:
                tens = _table_tension(strain, ls_tab[i, k], ls_n[i, k])
            else:
                tens = ea[i, k] * strain
            tens = (tens + ba[i, k] * ldot * inv_l0) * inv_ls
            segf[i, k, 0] = tens * dx
            segf[i, k, 1] = tens * dy
            segf[i, k, 2] = tens * dz
            segf[i, k, 3] = ls
            segf[i, k, 4] = dx
            segf[i, k, 5] = dy
            segf[i, k, 6] = dz
        for k in range(nn):
            fx = 0.0
            fy = 0.0
            fz = 0.0
            qx = 0.0
            qy = 0.0
            qz = 0.0
            lh = 0.0  # unstretched length carried by the node
            lsh = 0.0  # stretched length carried by the node
            # Tangent at the node: the chord of its neighbours (one segment at the ends).
            if k < n:
                fx += segf[i, k, 0]
                fy += segf[i, k, 1]
                fz += segf[i, k, 2]
                qx += segf[i, k, 4]
                qy += segf[i, k, 5]
                qz += segf[i, k, 6]
                lh += 0.5 * seg_length[i, k]
                lsh += 0.5 * segf[i, k, 3]
            if k > 0:
                fx -= segf[i, k - 1, 0]
                fy -= segf[i, k - 1, 1]
                fz -= segf[i, k - 1, 2]
                qx += segf[i, k - 1, 4]
                qy += segf[i, k - 1, 5]
                qz += segf[i, k - 1, 6]
                lh += 0.5 * seg_length[i, k - 1]
                lsh += 0.5 * segf[i, k - 1, 3]
            # Node properties per unit carried length: mass, submerged weight, contact
            # diameter, drag factors (normal on D, axial CdAx on pi D), and the node mass
            # matrix M = a I + b q q^T with a = m + rho V Ca_n, b = rho V (Ca_t - Ca_n) (eq.
            # 2.17 moved to the left-hand side), inverted as (I - beta q q^T) / a
            # (Sherman-Morrison, no 3x3 solve). A node inside one material without a point
            # load takes them from its element as the homogeneous kernel does; a joint of a
            # composition averages its two half segments and adds its point load (clump
            # weight or buoy).
            e = k if k < n else k - 1
            uniform = pnt[i, k, 0] == 0.0 and pnt[i, k, 1] == 0.0
            if uniform and 0 < k < n:
                uniform = (
                    seg_length[i, k - 1] == seg_length[i, k]
                    and mass[i, k - 1] == mass[i, k]
                    and wet[i, k - 1] == wet[i, k]
                    and diam[i, k - 1] == diam[i, k]
                    and cdn[i, k - 1] == cdn[i, k]
                    and cdt[i, k - 1] == cdt[i, k]
                    and can[i, k - 1] == can[i, k]
                    and cat[i, k - 1] == cat[i, k]
                )
            if uniform:
                l0 = seg_length[i, e]
                area = 0.25 * math.pi * diam[i, e] * diam[i, e]
                half_cn = 0.5 * rho_w * cdn[i, e] * diam[i, e]
                half_ct = 0.5 * rho_w * cdt[i, e] * math.pi * diam[i, e]
                a_unit = mass[i, e] + rho_w * area * can[i, e]
                b_unit = rho_w * area * (cat[i, e] - can[i, e])
                inv_a = 1.0 / (a_unit * l0)
                if k == n:
                    inv_a = 2.0 * inv_a
                beta = b_unit / (a_unit + b_unit)
                wet_k = wet[i, e]
                mass_k = mass[i, e]
                diam_k = diam[i, e]
                cb_d = cb * diam[i, e]
                kb_d = kb * diam[i, e]
            else:
                a_node = pnt[i, k, 0]
                b_node = 0.0
                m_sum = pnt[i, k, 0]
                w_sum = pnt[i, k, 1]
                cn_sum = 0.0
                ct_sum = 0.0
                d_sum = 0.0
                for j in (k - 1, k):
                    if j < 0 or j >= n:
                        continue
                    half = 0.5 * seg_length[i, j]
                    vol = 0.25 * math.pi * diam[i, j] * diam[i, j] * half
                    a_node += mass[i, j] * half + rho_w * vol * can[i, j]
                    b_node += rho_w * vol * (cat[i, j] - can[i, j])
                    m_sum += mass[i, j] * half
                    w_sum += wet[i, j] * half
                    cn_sum += 0.5 * rho_w * cdn[i, j] * diam[i, j] * segf[i, j, 3]
                    ct_sum += 0.5 * rho_w * cdt[i, j] * math.pi * diam[i, j] * segf[i, j, 3]
                    d_sum += diam[i, j] * half
                inv_a = 1.0 / a_node
                beta = b_node / (a_node + b_node)
                # per carried length (lh unstretched, 2 lsh stretched), as the forms below use
                wet_k = w_sum / lh
                mass_k = m_sum / lh
                diam_k = d_sum / lh
                half_cn = 0.5 * cn_sum / lsh
                half_ct = 0.5 * ct_sum / lsh
                cb_d = cb * diam_k
                kb_d = kb * diam_k
            qn = math.sqrt(qx * qx + qy * qy + qz * qz)
            inv_q = 1.0 / qn if qn > 1e-9 * lh else 0.0
            qx *= inv_q
            qy *= inv_q
            qz *= inv_q
            # Gravity and buoyancy, eq. 2.15 (per unstretched length after the 1+e factor),
            # with the point load's net weight.
            fz += wet_k * lh
            node_drag_seabed_acceleration(
                r, v, stick, current, free_end, fnet, acc, damp, i, k, n,
                fx, fy, fz, qx, qy, qz, lh, lsh, half_cn, half_ct, mass_k, relax,
                depth, cb_d, kb_d, mu[i], v_fric, beta, inv_a,
            )  # fmt: skip


@njit(cache=True)
def composed_advance(
    r, v, dt_vessel, n_sub, fp0, fp1, fv0, fv1, free_end,
    seg_length, ea, ba, mass, wet, diam, cdn, cdt, can, cat, pnt, ls_tab, ls_n,
    rho_w, depth, kb, cb, mu, v_fric, stick, current, relax,
    r_mid, v_mid, fnet, acc, damp, segf,
):  # fmt: skip
    """Advance all lines over one vessel step with ``n_sub`` IMEX midpoint (RK2) sub-steps.

    Explicit midpoint for every force except the seabed damper and friction, which are
    linear in the velocity with the rates g of ``composed_forces`` and are taken implicitly:
    backward Euler to the midpoint, trapezoidal over the step,

        v_m = (v + h/2 a(y)) / (1 + h/2 g(y)),      r_m = r + h/2 v,
        v+  = (v (1 - h/2 g_m) + h a(y_m)) / (1 + h/2 g_m),   r+ = r + h v_m.

    Second order in h, A-stable in the damper, and a node at rest on the seabed stays at rest
    (the damper force vanishes with v).

    Parameters
    ----------
    r, v : ndarray, shape (L, n+1, 3)
        State, updated in place (NED). [m], [m/s]
    dt_vessel : float
        Vessel step. [s]
    n_sub : int
        Sub-steps (the sub-step is ``dt_vessel / n_sub``).
    fp0, fp1, fv0, fv1 : ndarray, shape (L, 3)
        Fairlead positions [m] and velocities [m/s] at the start and end of the vessel step,
        interpolated linearly in between.
    free_end : ndarray of bool, shape (L,)
        Released lines (their fairlead node is integrated, not prescribed).
    seg_length ... relax
        As for ``composed_forces``.
    r_mid, v_mid, fnet, acc, damp, segf : ndarray
        Work arrays (shapes of r, r, r, r, (L, n+1, 3) and (L, n, 8)); ``fnet`` holds the node
        forces of the final state on return.
    """
    h = dt_vessel / n_sub
    hh = 0.5 * h
    n_lines, nn, _ = r.shape
    for s in range(n_sub):
        _set_fairleads(r, v, free_end, fp0, fp1, fv0, fv1, s / n_sub)
        composed_forces(
            r, v, seg_length, ea, ba, mass, wet, diam, cdn, cdt, can, cat, pnt, ls_tab, ls_n,
            rho_w, depth, kb, cb, mu, v_fric, stick, current, relax, free_end, fnet, acc, damp,
            segf,
        )  # fmt: skip
        for i in range(n_lines):
            for k in range(nn):
                dh = 1.0 / (1.0 + hh * damp[i, k, 1])
                dz = 1.0 / (1.0 + hh * damp[i, k, 0])
                r_mid[i, k, 0] = r[i, k, 0] + hh * v[i, k, 0]
                r_mid[i, k, 1] = r[i, k, 1] + hh * v[i, k, 1]
                r_mid[i, k, 2] = r[i, k, 2] + hh * v[i, k, 2]
                v_mid[i, k, 0] = (v[i, k, 0] + hh * acc[i, k, 0]) * dh
                v_mid[i, k, 1] = (v[i, k, 1] + hh * acc[i, k, 1]) * dh
                v_mid[i, k, 2] = (v[i, k, 2] + hh * acc[i, k, 2]) * dz
        _set_fairleads(r_mid, v_mid, free_end, fp0, fp1, fv0, fv1, (s + 0.5) / n_sub)
        composed_forces(
            r_mid, v_mid, seg_length, ea, ba, mass, wet, diam, cdn, cdt, can, cat, pnt, ls_tab,
            ls_n, rho_w, depth, kb, cb, mu, v_fric, stick, current, relax, free_end, fnet, acc,
            damp, segf,
        )  # fmt: skip
        for i in range(n_lines):
            for k in range(nn):
                gh = hh * damp[i, k, 1]
                gz = hh * damp[i, k, 0]
                r[i, k, 0] += h * v_mid[i, k, 0]
                r[i, k, 1] += h * v_mid[i, k, 1]
                r[i, k, 2] += h * v_mid[i, k, 2]
                v[i, k, 0] = (v[i, k, 0] * (1.0 - gh) + h * acc[i, k, 0]) / (1.0 + gh)
                v[i, k, 1] = (v[i, k, 1] * (1.0 - gh) + h * acc[i, k, 1]) / (1.0 + gh)
                v[i, k, 2] = (v[i, k, 2] * (1.0 - gz) + h * acc[i, k, 2]) / (1.0 + gz)
                # Stick deflection: the node's slide over the sub-step, capped at what the
                # midpoint friction capacity holds (the rest is slip); zero off the seabed.
                if r[i, k, 2] > depth and mu[i] > 0.0:
                    sx = stick[i, k, 0] + h * v_mid[i, k, 0]
                    sy = stick[i, k, 1] + h * v_mid[i, k, 1]
                    sd = math.sqrt(sx * sx + sy * sy)
                    d_max = damp[i, k, 2]
                    if sd > d_max:
                        sx *= d_max / sd
                        sy *= d_max / sd
                    stick[i, k, 0] = sx
                    stick[i, k, 1] = sy
                else:
                    stick[i, k, 0] = 0.0
                    stick[i, k, 1] = 0.0
    _set_fairleads(r, v, free_end, fp0, fp1, fv0, fv1, 1.0)
    composed_forces(
        r, v, seg_length, ea, ba, mass, wet, diam, cdn, cdt, can, cat, pnt, ls_tab, ls_n,
        rho_w, depth, kb, cb, mu, v_fric, stick, current, relax, free_end, fnet, acc, damp, segf,
    )  # fmt: skip


@njit(cache=True)
def composed_end_forces(
    r, fnet, fair_acc, seg_length, mass, diam, can, cat, pnt, rho_w, free_end, rig, t_fair,
    t_anchor,
):  # fmt: skip
    """Forces on the rig and end tensions from the node forces of ``composed_forces``.

    Parameters
    ----------
    r, fnet : ndarray, shape (L, n+1, 3)
        Node positions [m] and net node forces [N], NED.
    fair_acc : ndarray, shape (L, 3)
        Prescribed fairlead acceleration. [m/s^2]
    seg_length, mass, diam, can, cat, pnt, rho_w
        As for ``composed_forces`` (the top element's values and the fairlead node's point).
    free_end : ndarray of bool, shape (L,)
        Released lines (no force on the rig, zero fairlead tension).
    rig : ndarray, shape (L, 3)
        Output: force on the rig, the fairlead node force less the node inertia M a. [N]
    t_fair, t_anchor : ndarray, shape (L,)
        Output: magnitudes of the fairlead and anchor node forces. [N]
    """
    n = r.shape[1] - 1
    for i in range(r.shape[0]):
        t_anchor[i] = math.sqrt(fnet[i, 0, 0] ** 2 + fnet[i, 0, 1] ** 2 + fnet[i, 0, 2] ** 2)
        if free_end[i]:
            t_fair[i] = 0.0
            rig[i, 0] = rig[i, 1] = rig[i, 2] = 0.0
            continue
        t_fair[i] = math.sqrt(fnet[i, n, 0] ** 2 + fnet[i, n, 1] ** 2 + fnet[i, n, 2] ** 2)
        qx = r[i, n, 0] - r[i, n - 1, 0]
        qy = r[i, n, 1] - r[i, n - 1, 1]
        qz = r[i, n, 2] - r[i, n - 1, 2]
        qn = math.sqrt(qx * qx + qy * qy + qz * qz)
        qx /= qn
        qy /= qn
        qz /= qn
        lh = 0.5 * seg_length[i, n - 1]
        vol = 0.25 * math.pi * diam[i, n - 1] ** 2 * lh
        m_end = mass[i, n - 1] * lh + pnt[i, n, 0]
        a_n = m_end + rho_w * vol * can[i, n - 1]
        a_t = m_end + rho_w * vol * cat[i, n - 1]
        aq = fair_acc[i, 0] * qx + fair_acc[i, 1] * qy + fair_acc[i, 2] * qz
        rig[i, 0] = fnet[i, n, 0] - a_n * (fair_acc[i, 0] - aq * qx) - a_t * aq * qx
        rig[i, 1] = fnet[i, n, 1] - a_n * (fair_acc[i, 1] - aq * qy) - a_t * aq * qy
        rig[i, 2] = fnet[i, n, 2] - a_n * (fair_acc[i, 2] - aq * qz) - a_t * aq * qz


@njit(cache=True)
def composed_energy(r, v, seg_length, ea, mass, wet, diam, can, cat, pnt, ls_tab, ls_n, rho_w,
                  depth, kb):  # fmt: skip
    """Kinetic, elastic and gravitational-buoyant (plus seabed spring) energy of each line.

    Kinetic energy uses the node mass matrix of ``composed_forces`` (added mass and point
    masses included); the gravitational-buoyant potential is -w l z (NED z down), point loads
    included; the elastic energy of a load-strain table is its integral (trapezoidal, exact
    for the piecewise-linear table). [J], shape (L, 4): kinetic, elastic, gravity-buoyancy,
    seabed.
    """
    n_lines, nn, _ = r.shape
    n = nn - 1
    out = np.zeros((n_lines, 4))
    for i in range(n_lines):
        for k in range(n):
            l0 = seg_length[i, k]
            ls = math.sqrt(
                (r[i, k + 1, 0] - r[i, k, 0]) ** 2
                + (r[i, k + 1, 1] - r[i, k, 1]) ** 2
                + (r[i, k + 1, 2] - r[i, k, 2]) ** 2
            )
            e = ls / l0 - 1.0
            if e > 0.0 and ls_n[i, k] > 0:
                # integral of T de over the table's pieces up to e, times l0
                acc_w = 0.0
                e_prev, t_prev = 0.0, 0.0
                for j in range(1, ls_n[i, k]):
                    e_j = ls_tab[i, k, j, 0]
                    if e <= e_j:
                        break
                    acc_w += 0.5 * (t_prev + ls_tab[i, k, j, 1]) * (e_j - e_prev)
                    e_prev, t_prev = e_j, ls_tab[i, k, j, 1]
                t_e = _table_tension(e, ls_tab[i, k], ls_n[i, k])
                out[i, 1] += (acc_w + 0.5 * (t_prev + t_e) * (e - e_prev)) * l0
            elif e > 0.0:
                out[i, 1] += 0.5 * ea[i, k] / l0 * (ls - l0) ** 2
        for k in range(nn):
            ka = max(k - 1, 0)
            kb_ = min(k + 1, n)
            q = r[i, kb_] - r[i, ka]
            q = q / math.sqrt(q[0] ** 2 + q[1] ** 2 + q[2] ** 2)
            vq = v[i, k, 0] * q[0] + v[i, k, 1] * q[1] + v[i, k, 2] * q[2]
            v2 = v[i, k, 0] ** 2 + v[i, k, 1] ** 2 + v[i, k, 2] ** 2
            a_n = pnt[i, k, 0]
            a_t = pnt[i, k, 0]
            w_node = pnt[i, k, 1]
            dl = 0.0
            for j in (k - 1, k):
                if j < 0 or j >= n:
                    continue
                half = 0.5 * seg_length[i, j]
                vol = 0.25 * math.pi * diam[i, j] ** 2 * half
                a_n += mass[i, j] * half + rho_w * vol * can[i, j]
                a_t += mass[i, j] * half + rho_w * vol * cat[i, j]
                w_node += wet[i, j] * half
                dl += diam[i, j] * half
            out[i, 0] += 0.5 * (a_n * (v2 - vq * vq) + a_t * vq * vq)
            out[i, 2] -= w_node * r[i, k, 2]
            pen = r[i, k, 2] - depth
            if pen > 0.0:
                out[i, 3] += 0.5 * kb * dl * pen * pen
    return out


# --------------------------------------------------------------------------------------------
# Packed data (as posmoor.mooring.lumped.packed, with the per-element and point-load fields)
# --------------------------------------------------------------------------------------------

FIELDS = (
    "seg_length", "ea", "ba", "mass", "wet", "diam", "cdn", "cdt", "can", "cat",
    "pnt", "ls_tab", "ls_n", "rho_w", "depth", "kb", "cb", "mu", "v_fric", "stick", "current",
    "free_end", "r_mid", "v_mid", "fnet", "acc", "damp", "segf", "rig", "t_fair", "t_anchor",
)  # fmt: skip


@structref.register
class ComposedDataType(types.StructRef):
    """The numba type of :class:`ComposedData`."""

    def preprocess_fields(self, fields):
        return tuple((name, types.unliteral(typ)) for name, typ in fields)


class ComposedData(structref.StructRefProxy):
    """Per-element properties, point loads, seabed data, stick state and work arrays of a set
    of multi-segment lumped-mass lines, fields in the order of :data:`FIELDS` (parameters of
    :func:`composed_forces`; ``rig``, ``t_fair``, ``t_anchor`` the outputs of
    :func:`composed_end_forces`)."""


structref.define_proxy(ComposedData, ComposedDataType, list(FIELDS))


@njit(cache=True)
def forces(r, v, d, relax):
    """``composed_forces`` on packed data into ``d.fnet``, ``d.acc``, ``d.damp``."""
    composed_forces(
        r, v, d.seg_length, d.ea, d.ba, d.mass, d.wet, d.diam, d.cdn, d.cdt, d.can, d.cat,
        d.pnt, d.ls_tab, d.ls_n, d.rho_w, d.depth, d.kb, d.cb, d.mu, d.v_fric, d.stick,
        d.current, relax, d.free_end, d.fnet, d.acc, d.damp, d.segf,
    )  # fmt: skip


@njit(cache=True)
def advance(r, v, d, dt_vessel, n_sub, fp0, fp1, fv0, fv1, relax):
    """``composed_advance`` on packed data: (r, v) over one vessel step of ``dt_vessel`` [s]
    in ``n_sub`` sub-steps, the fairleads moving from (fp0, fv0) to (fp1, fv1)."""
    composed_advance(
        r, v, dt_vessel, n_sub, fp0, fp1, fv0, fv1, d.free_end,
        d.seg_length, d.ea, d.ba, d.mass, d.wet, d.diam, d.cdn, d.cdt, d.can, d.cat,
        d.pnt, d.ls_tab, d.ls_n, d.rho_w, d.depth, d.kb, d.cb, d.mu, d.v_fric, d.stick,
        d.current, relax, d.r_mid, d.v_mid, d.fnet, d.acc, d.damp, d.segf,
    )  # fmt: skip


@njit(cache=True)
def end_forces(r, d, fair_acc):
    """``composed_end_forces`` on packed data into ``d.rig``, ``d.t_fair``, ``d.t_anchor``."""
    composed_end_forces(
        r, d.fnet, fair_acc, d.seg_length, d.mass, d.diam, d.can, d.cat, d.pnt, d.rho_w,
        d.free_end, d.rig, d.t_fair, d.t_anchor,
    )  # fmt: skip
