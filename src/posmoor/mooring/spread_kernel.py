"""Compiled load of a spread of homogeneous catenary lines (the time-domain hot loop).

Called by the engine inside its RK4 right-hand side (and by the line-residual detector); the
Python model of the same spread, with the checks, the stiffness and the statics, is
:class:`posmoor.mooring.system.MooringSystem`, whose ``kernel_arrays`` packs the arguments.
"""

from __future__ import annotations

import math

from numba import njit

from posmoor.mooring.catenary import catenary_kernel
from posmoor.vessel.kinematics import rzyx_entries

__all__ = [
    "KERNEL_MAX_ITER",
    "KERNEL_TOL",
    "add_line_pull",
    "fairlead_geometry",
    "load_to_body",
    "solve_line",
    "spread_force_kernel",
]

KERNEL_TOL = 1e-10
"""Catenary residual tolerance relative to the line length used by the kernel. [-]"""
KERNEL_MAX_ITER = 100
"""Newton iteration limit per catenary attempt in the kernel."""


@njit(cache=True, inline="always")
def fairlead_geometry(r, b0, b1, b2, eta, anchor):
    """Fairlead of one line: ``R(Theta) r_b`` and the catenary plane's span and rise.

    ``r`` holds the nine entries of R(Theta) (Fossen 2021 eq. 2.18, row by row), ``b`` the
    fairlead in body axes about CO [m], ``anchor`` the anchor in NED [m]. Returns ``ax, ay,
    az`` (R r_b) [m], ``dx, dy`` (fairlead minus anchor, horizontal) [m], the span ``x_f``
    [m] and the rise ``z_f = a_z - r_f,z`` (z down) [m]. Shared by the exact and the
    tabulated spread kernels (inlined: one geometry, no call cost).
    """
    r00, r01, r02, r10, r11, r12, r20, r21, r22 = r
    ax = r00 * b0 + r01 * b1 + r02 * b2
    ay = r10 * b0 + r11 * b1 + r12 * b2
    az = r20 * b0 + r21 * b1 + r22 * b2
    dx = eta[0] + ax - anchor[0]
    dy = eta[1] + ay - anchor[1]
    x_f = math.sqrt(dx * dx + dy * dy)
    z_f = anchor[2] - (eta[2] + az)
    return ax, ay, az, dx, dy, x_f, z_f


@njit(cache=True, inline="always")
def solve_line(i, x_f, z_f, length, ea, w, cb, hv):
    """Exact catenary of line ``i`` at span ``x_f`` and rise ``z_f`` [m], warm-started from
    and writing back its (H, V) in ``hv`` (zeroed when it does not converge, so the next
    call starts cold). Returns ``h, v, h_a, v_a`` [N] (fairlead and anchor components) and
    1 if the solve failed, else 0. Shared by the exact and the tabulated spread kernels."""
    res = catenary_kernel(
        x_f, z_f, length[i], ea[i], w[i], cb[i], True, hv[i, 0], hv[i, 1],
        KERNEL_TOL, KERNEL_MAX_ITER,
    )  # fmt: skip
    h, v, h_a, v_a, ok = res[0], res[1], res[2], res[3], res[11]
    if ok:
        hv[i, 0] = h
        hv[i, 1] = v
        return h, v, h_a, v_a, 0
    hv[i, 0] = 0.0
    hv[i, 1] = 0.0
    return h, v, h_a, v_a, 1


@njit(cache=True, inline="always")
def add_line_pull(sums, h, v, dx, dy, x_f, ax, ay, az):
    """Add one line's pull ``F = [-H e_x, -H e_y, +V]`` (NED) and its moment about CO,
    ``(R r_b) x F``, to the running sums ``(fx, fy, fz, mx, my, mz)`` [N, N m]; returns the
    new sums."""
    fx, fy, fz, mx, my, mz = sums
    if x_f > 0.0:
        ex = dx / x_f
        ey = dy / x_f
    else:
        ex = ey = 0.0
    gx = -h * ex
    gy = -h * ey
    gz = v
    fx += gx
    fy += gy
    fz += gz
    mx += ay * gz - az * gy
    my += az * gx - ax * gz
    mz += ax * gy - ay * gx
    return fx, fy, fz, mx, my, mz


@njit(cache=True, inline="always")
def load_to_body(r, sums, tau_out):
    """NED force and moment sums to the body-axes load ``tau = [R^T F; R^T M]`` (Fossen 2021
    eq. 2.18 inverse), written into ``tau_out`` [N, N m]."""
    r00, r01, r02, r10, r11, r12, r20, r21, r22 = r
    fx, fy, fz, mx, my, mz = sums
    tau_out[0] = r00 * fx + r10 * fy + r20 * fz
    tau_out[1] = r01 * fx + r11 * fy + r21 * fz
    tau_out[2] = r02 * fx + r12 * fy + r22 * fz
    tau_out[3] = r00 * mx + r10 * my + r20 * mz
    tau_out[4] = r01 * mx + r11 * my + r21 * mz
    tau_out[5] = r02 * mx + r12 * my + r22 * mz


@njit(cache=True)
def spread_force_kernel(
    eta, anchors, fairleads_body, length, ea, w, cb, active, hv, tau_out, t_fair_out, t_anchor_out
):
    """Load of a spread of homogeneous catenary lines on the rig; allocation-free.

    For line i the fairlead is at ``r_f = p + R(Theta) r_b`` (NED; Fossen 2021 eq. 2.18), the
    catenary plane runs from the anchor through the fairlead, with span
    ``x_f = |(r_f - a)_xy|`` and rise ``z_f = a_z - r_f,z`` (z down). The line pulls the
    fairlead with ``F = [-H e_x, -H e_y, +V]`` in NED (``e`` the unit horizontal vector from
    anchor to fairlead); the load on the rig is ``tau = [R^T sum F; R^T sum (R r_b) x F]``.

    Parameters
    ----------
    eta : (6,) array
        Rig position ``[x, y, z, phi, theta, psi]``. [m, rad]
    anchors : (n, 3) array
        Anchor positions in NED (on the seabed). [m]
    fairleads_body : (n, 3) array
        Fairlead positions in the body frame relative to CO. [m]
    length, ea, w, cb : (n,) arrays
        Unstretched length [m], axial stiffness [N], submerged weight [N/m], seabed friction
        coefficient [-] of each line.
    active : (n,) array
        1.0 for an intact line, 0.0 for a broken one (it does not pull; its tensions are 0).
    hv : (n, 2) array
        Warm start (H, V) of each line [N]; updated in place with the new solution (set to 0
        for a line that failed to converge, so the next call starts cold).
    tau_out : (6,) array
        Output: load on the rig, body axes about CO. [N, N m]
    t_fair_out, t_anchor_out : (n,) arrays
        Output: tension magnitude at the fairlead and at the anchor. [N]

    Returns
    -------
    int
        Number of lines whose catenary did not converge (0 in normal use).
    """
    # R(Theta) of Fossen (2021) eq. 2.18, entry by entry to stay allocation-free.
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
        h, v, h_a, v_a, failed = solve_line(i, x_f, z_f, length, ea, w, cb, hv)
        nfail += failed
        t_fair_out[i] = math.sqrt(h * h + v * v)
        t_anchor_out[i] = math.sqrt(h_a * h_a + v_a * v_a)
        sums = add_line_pull(sums, h, v, dx, dy, x_f, ax, ay, az)
    load_to_body(r, sums, tau_out)
    return nfail
