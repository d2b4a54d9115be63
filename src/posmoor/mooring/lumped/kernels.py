"""Compiled core of the lumped-mass lines (thesis eq. 2.13-2.20; Hall & Goupee 2015): nodal
forces, the RK2 sub-stepped advance, fairlead end forces and the energy."""

from __future__ import annotations

import math

import numpy as np
from numba import njit

# --------------------------------------------------------------------------------------------
# Numba core
# --------------------------------------------------------------------------------------------


@njit(cache=True, fastmath=True)
def lumped_forces(
    r, v, seg_length, ea, ba, mass, wet, diam, cdn, cdt, can, cat,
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
    seg_length : ndarray, shape (L,)
        Unstretched segment length l0. [m]
    ea, ba : ndarray, shape (L,)
        Axial stiffness [N] and internal (strain-rate) damping [N s].
    mass, wet : ndarray, shape (L,)
        Mass per unstretched length [kg/m] and submerged weight per unstretched length (eq. 2.15
        times 1+e) [N/m].
    diam : ndarray, shape (L,)
        Hydrodynamic (volume-equivalent) diameter D. [m]
    cdn, cdt, can, cat : ndarray, shape (L,)
        Normal and tangential drag and added-mass (eq. 2.17) coefficients, with MoorDyn's and
        MoorPy's definitions (Hall 2015, MoorDyn v2 line types ``Cd``, ``CdAx``): the normal
        drag acts on the projected area D per length, the axial drag on the surface pi D per
        length (eq. 2.16a/b with D and pi D).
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
        ``lumped_advance``). A velocity-regularised friction vanishes at rest, so on its own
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
        (about 270 1/s for chain with MoorDyn's c_b), so ``lumped_advance`` integrates them
        implicitly.
    segf : ndarray, shape (L, n, 8)
        Work: per segment the axial force vector, the stretched length and the chord vector.
    """
    n_lines, nn, _ = r.shape
    n = nn - 1
    for i in range(n_lines):
        l0 = seg_length[i]
        inv_l0 = 1.0 / l0
        area = 0.25 * math.pi * diam[i] * diam[i]
        half_cn = 0.5 * rho_w * cdn[i] * diam[i]
        half_ct = 0.5 * rho_w * cdt[i] * math.pi * diam[i]  # CdAx on the surface pi D
        # Node mass matrix with added mass (eq. 2.17 moved to the left-hand side):
        # M = a I + b q q^T, a = m + rho V Ca_n, b = rho V (Ca_t - Ca_n) per unit carried
        # length; its inverse is (I - b/(a+b) q q^T)/a (Sherman-Morrison), so no 3x3 solve is
        # needed, and a, b depend on the node only through its carried length (l0 or l0/2).
        a_unit = mass[i] + rho_w * area * can[i]
        b_unit = rho_w * area * (cat[i] - can[i])
        inv_a_int = 1.0 / (a_unit * l0)
        inv_a_end = 2.0 * inv_a_int
        beta = b_unit / (a_unit + b_unit)
        for k in range(n):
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
            # as in MoorDyn.
            tens = ea[i] * strain if strain > 0.0 else 0.0
            tens = (tens + ba[i] * ldot * inv_l0) * inv_ls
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
                lh += 0.5 * l0
                lsh += 0.5 * segf[i, k, 3]
            if k > 0:
                fx -= segf[i, k - 1, 0]
                fy -= segf[i, k - 1, 1]
                fz -= segf[i, k - 1, 2]
                qx += segf[i, k - 1, 4]
                qy += segf[i, k - 1, 5]
                qz += segf[i, k - 1, 6]
                lh += 0.5 * l0
                lsh += 0.5 * segf[i, k - 1, 3]
            qn = math.sqrt(qx * qx + qy * qy + qz * qz)
            inv_q = 1.0 / qn if qn > 1e-9 * l0 else 0.0
            qx *= inv_q
            qy *= inv_q
            qz *= inv_q
            # Gravity and buoyancy, eq. 2.15 (per unstretched length after the 1+e factor).
            fz += wet[i] * lh
            inv_a = inv_a_int if k < n else inv_a_end
            node_drag_seabed_acceleration(
                r, v, stick, current, free_end, fnet, acc, damp, i, k, n,
                fx, fy, fz, qx, qy, qz, lh, lsh, half_cn, half_ct, mass[i], relax,
                depth, cb * diam[i], kb * diam[i], mu[i], v_fric, beta, inv_a,
            )  # fmt: skip


@njit(cache=True, inline="always")
def node_drag_seabed_acceleration(
    r, v, stick, current, free_end, fnet, acc, damp, i, k, n,
    fx, fy, fz, qx, qy, qz, lh, lsh, half_cn, half_ct, mass_per_length, relax,
    depth, cb_d, kb_d, mu_i, v_fric, beta, inv_a,
):  # fmt: skip
    """Add node k's drag, relaxation and seabed loads; store its force, rates and acceleration.

    The part of the node loop (thesis eq. 2.13-2.19) the homogeneous (``lumped_forces``) and
    the composed-line kernels share: fx, fy, fz carry the tension, weight and point loads
    gathered so far [N]; (qx, qy, qz) is the node's unit tangent; lh and lsh its unstretched
    and stretched lengths [m]; cb_d and kb_d the seabed damping and stiffness per contact
    length (per area times D) [N s/m^2, N/m^2]; inv_a the inverse of the node's effective
    mass [1/kg] and beta its axial added-mass share [-]. Inlined at Numba's IR level
    (``inline="always"``), so each caller's own fastmath flags apply and results stay
    bit-identical to the former copies.
    """
    # Morison drag relative to the current, eq. 2.16a/b, over the stretched length
    # (f (1+e) ds of eq. 2.13).
    ux = current[0] - v[i, k, 0]
    uy = current[1] - v[i, k, 1]
    uz = current[2] - v[i, k, 2]
    uq = ux * qx + uy * qy + uz * qz
    upx = ux - uq * qx
    upy = uy - uq * qy
    upz = uz - uq * qz
    up = math.sqrt(upx * upx + upy * upy + upz * upz)
    cn = half_cn * lsh * up
    ct = half_ct * lsh * abs(uq) * uq
    fx += cn * upx + ct * qx
    fy += cn * upy + ct * qy
    fz += cn * upz + ct * qz
    m_node = mass_per_length * lh
    if relax > 0.0:
        fx -= relax * m_node * v[i, k, 0]
        fy -= relax * m_node * v[i, k, 1]
        fz -= relax * m_node * v[i, k, 2]
    # Seabed: vertical spring-damper on penetration (Hall & Goupee 2015), optional
    # regularised Coulomb friction opposing the horizontal sliding velocity. The spring
    # enters the acceleration; the damper and friction are returned as rates.
    bs = 0.0
    bd = 0.0
    bx = 0.0
    by = 0.0
    gz = 0.0
    gh = 0.0
    d_max = 0.0
    pen = r[i, k, 2] - depth
    if pen > 0.0:
        cz = cb_d * lh
        ks = kb_d * lh
        bs = -pen * ks
        bd = -cz * v[i, k, 2]
        gz = cz * (1.0 - beta * qz * qz) * inv_a
        if mu_i > 0.0:
            # Friction (MoorDyn v2, Housner et al. 2022): mu N against the sliding
            # velocity, linear below v_fric (taken implicitly, as a damping rate) ...
            vh = math.sqrt(v[i, k, 0] * v[i, k, 0] + v[i, k, 1] * v[i, k, 1])
            f_cap = mu_i * abs(bs + bd)
            ch = f_cap / max(vh, v_fric)
            bx = -ch * v[i, k, 0]
            by = -ch * v[i, k, 1]
            gh = ch * inv_a
            # ... plus the stick spring with what capacity is left (none when sliding
            # at v_fric or faster), explicit like the normal spring of the same k.
            d_max = max(f_cap - ch * vh, 0.0) / ks
            sx = stick[i, k, 0]
            sy = stick[i, k, 1]
            sd = math.sqrt(sx * sx + sy * sy)
            if sd > d_max:
                sx *= d_max / sd
                sy *= d_max / sd
            fx -= ks * sx
            fy -= ks * sy
    fnet[i, k, 0] = fx + bx
    fnet[i, k, 1] = fy + by
    fnet[i, k, 2] = fz + bs + bd
    damp[i, k, 0] = gz
    damp[i, k, 1] = gh
    damp[i, k, 2] = d_max
    if k == 0 or (k == n and not free_end[i]):
        acc[i, k, 0] = 0.0
        acc[i, k, 1] = 0.0
        acc[i, k, 2] = 0.0
        return
    fz += bs
    fq = (fx * qx + fy * qy + fz * qz) * beta
    acc[i, k, 0] = (fx - fq * qx) * inv_a
    acc[i, k, 1] = (fy - fq * qy) * inv_a
    acc[i, k, 2] = (fz - fq * qz) * inv_a


@njit(cache=True)
def _set_fairleads(r, v, free_end, fp0, fp1, fv0, fv1, s):
    # Prescribed fairlead kinematics, linear in time over the vessel step (s in [0, 1]).
    n = r.shape[1] - 1
    for i in range(r.shape[0]):
        if free_end[i]:
            continue
        for j in range(3):
            r[i, n, j] = fp0[i, j] + s * (fp1[i, j] - fp0[i, j])
            v[i, n, j] = fv0[i, j] + s * (fv1[i, j] - fv0[i, j])


@njit(cache=True)
def lumped_advance(
    r, v, dt_vessel, n_sub, fp0, fp1, fv0, fv1, free_end,
    seg_length, ea, ba, mass, wet, diam, cdn, cdt, can, cat,
    rho_w, depth, kb, cb, mu, v_fric, stick, current, relax,
    r_mid, v_mid, fnet, acc, damp, segf,
):  # fmt: skip
    """Advance all lines over one vessel step with ``n_sub`` IMEX midpoint (RK2) sub-steps.

    Explicit midpoint for every force except the seabed damper and friction, which are
    linear in the velocity with the rates g of ``lumped_forces`` and are taken implicitly:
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
        As for ``lumped_forces``.
    r_mid, v_mid, fnet, acc, damp, segf : ndarray
        Work arrays (shapes of r, r, r, r, (L, n+1, 3) and (L, n, 8)); ``fnet`` holds the node
        forces of the final state on return.
    """
    h = dt_vessel / n_sub
    hh = 0.5 * h
    n_lines, nn, _ = r.shape
    for s in range(n_sub):
        _set_fairleads(r, v, free_end, fp0, fp1, fv0, fv1, s / n_sub)
        lumped_forces(
            r, v, seg_length, ea, ba, mass, wet, diam, cdn, cdt, can, cat,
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
        lumped_forces(
            r_mid, v_mid, seg_length, ea, ba, mass, wet, diam, cdn, cdt, can, cat,
            rho_w, depth, kb, cb, mu, v_fric, stick, current, relax, free_end, fnet, acc, damp,
            segf,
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
    lumped_forces(
        r, v, seg_length, ea, ba, mass, wet, diam, cdn, cdt, can, cat,
        rho_w, depth, kb, cb, mu, v_fric, stick, current, relax, free_end, fnet, acc, damp, segf,
    )  # fmt: skip


@njit(cache=True)
def lumped_end_forces(
    r, fnet, fair_acc, seg_length, mass, diam, can, cat, rho_w, free_end, rig, t_fair, t_anchor
):  # fmt: skip
    """Forces on the rig and end tensions from the node forces of ``lumped_forces``.

    Parameters
    ----------
    r, fnet : ndarray, shape (L, n+1, 3)
        Node positions [m] and net node forces [N], NED.
    fair_acc : ndarray, shape (L, 3)
        Prescribed fairlead acceleration. [m/s^2]
    seg_length, mass, diam, can, cat, rho_w
        As for ``lumped_forces``.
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
        lh = 0.5 * seg_length[i]
        vol = 0.25 * math.pi * diam[i] ** 2 * lh
        a_n = mass[i] * lh + rho_w * vol * can[i]
        a_t = mass[i] * lh + rho_w * vol * cat[i]
        aq = fair_acc[i, 0] * qx + fair_acc[i, 1] * qy + fair_acc[i, 2] * qz
        rig[i, 0] = fnet[i, n, 0] - a_n * (fair_acc[i, 0] - aq * qx) - a_t * aq * qx
        rig[i, 1] = fnet[i, n, 1] - a_n * (fair_acc[i, 1] - aq * qy) - a_t * aq * qy
        rig[i, 2] = fnet[i, n, 2] - a_n * (fair_acc[i, 2] - aq * qz) - a_t * aq * qz


@njit(cache=True)
def lumped_energy(r, v, seg_length, ea, mass, wet, diam, can, cat, rho_w, depth, kb):
    """Kinetic, elastic and gravitational-buoyant (plus seabed spring) energy of each line.

    Kinetic energy uses the node mass matrix of ``lumped_forces`` (added mass included); the
    gravitational-buoyant potential is -w l z (NED z down). [J], shape (L, 4):
    kinetic, elastic, gravity-buoyancy, seabed.
    """
    n_lines, nn, _ = r.shape
    n = nn - 1
    out = np.zeros((n_lines, 4))
    for i in range(n_lines):
        l0 = seg_length[i]
        area = 0.25 * math.pi * diam[i] * diam[i]
        for k in range(n):
            ls = math.sqrt(
                (r[i, k + 1, 0] - r[i, k, 0]) ** 2
                + (r[i, k + 1, 1] - r[i, k, 1]) ** 2
                + (r[i, k + 1, 2] - r[i, k, 2]) ** 2
            )
            if ls > l0:
                out[i, 1] += 0.5 * ea[i] / l0 * (ls - l0) ** 2
        for k in range(nn):
            lh = l0 if 0 < k < n else 0.5 * l0
            ka = max(k - 1, 0)
            kb_ = min(k + 1, n)
            q = r[i, kb_] - r[i, ka]
            q = q / math.sqrt(q[0] ** 2 + q[1] ** 2 + q[2] ** 2)
            vq = v[i, k, 0] * q[0] + v[i, k, 1] * q[1] + v[i, k, 2] * q[2]
            v2 = v[i, k, 0] ** 2 + v[i, k, 1] ** 2 + v[i, k, 2] ** 2
            m = mass[i] * lh
            vol = area * lh
            out[i, 0] += 0.5 * (
                (m + rho_w * vol * can[i]) * (v2 - vq * vq) + (m + rho_w * vol * cat[i]) * vq * vq
            )
            out[i, 2] -= wet[i] * lh * r[i, k, 2]
            pen = r[i, k, 2] - depth
            if pen > 0.0:
                out[i, 3] += 0.5 * kb * diam[i] * lh * pen * pen
    return out
