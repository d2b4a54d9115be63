"""Numba time loop of the process plant model (thesis eq. 2.32 with errata 7), RK4 fixed step.

The loop advances the 6-DOF rig between two instants at which a discrete block (sensor,
observer, controller, allocation) runs; the blocks' thrust is held over the chunk. Nothing
inside the loop allocates, and the wave loads are O(N) per stage in the number of
components N. Written by hand because no library integrates a marine plant with these load
models inside a compiled loop.

Wave loads: the excitation X_k and drift D_k of each component are interpolated at its
relative heading beta_k - psi once per step, with their derivatives in psi; the RK4 stages use
the first-order expansion in the yaw change (exact for X, whose interpolation is linear inside a
heading cell). Phases are exact at every stage.

Radiation: constant added mass (the vessel's M_A in ``mats``), or Cummins' equation (Cummins
1962; Perez and Fossen 2008) with A_inf in ``mats`` and the fitted state-space fluid memory
(:mod:`posmoor.hydro.radiation`) as extra plant states in :class:`PlantData` (``xr``).
Everything the loop needs is packed in one :class:`PlantData` structref (issue 10 item 5).
"""

from __future__ import annotations

import numpy as np
from numba import njit
from numba.core import types
from numba.experimental import structref

from posmoor.environment.wind import wind_load_kernel
from posmoor.hydro.loads import _heading_bracket
from posmoor.mooring.system import spread_force_kernel
from posmoor.mooring.table import spread_force_table
from posmoor.simulation.qtf_kernel import empty_arrays as _qtf_empty
from posmoor.simulation.qtf_kernel import slow_drift_qtf
from posmoor.vessel.kinematics import rzyx_entries

# Indices into the stacked matrix array ``mats`` (n, 6, 6).
I_MINV, I_MRB, I_MA, I_DL, I_DQ, I_G, I_GMO, I_DMO = range(8)
N_MATS = 8
# Indices into the scalar parameter vector ``sc``.
(
    S_WIND_DIR,
    S_AF,
    S_AL,
    S_HF,
    S_HL,
    S_LOA,
    S_RHO_AIR,
    S_CUR_SPEED,
    S_CUR_DIR,
    S_FIRST,
    S_SECOND,
    S_WIND_ON,
    S_QS,
    S_RAMP,
    S_WIND_MEAN,
    S_WIND_VAR,
) = range(16)
N_SC = 16
# Indices of the load records.
L_WAVE1, L_WAVE2, L_WIND, L_CURRENT, L_MOORING, L_EXT = range(6)
N_LOADS = 6
# Columns of a row of ``samples``: the global step, the state (12,), the catenary solve's
# non-converged line count, then one flag per line (1: its Newton solve did not converge),
# then the true fairlead tension of each line [N] (for in-chunk load-cell blocks).
C_STEP, C_X, C_NFAIL = 0, 1, 13
S_COLS = 14
# Rows of the per-component scratch ``wt`` (N, 6, 6): interpolated Re X, Im X and D at the
# step's relative heading, then their derivatives with respect to the rig's yaw psi.
W_XRE, W_XIM, W_D, W_SXRE, W_SXIM, W_SD = range(6)
N_W = 6

#: Field order of :class:`PlantData`: the plant's data, the quasi-static lines (the arrays of
#: :func:`mooring_lines`, shared), the held external load and the outputs (shared with the
#: caller's arrays), the kernel's own scratch arrays, then the fluid-memory model (rows diag,
#: up, lo, b, c of :meth:`~posmoor.hydro.radiation.RadiationModel.sparse_state_space`, its
#: input and output DOFs), its states ``xr`` and their stage input, derivative and RK4 slopes,
#: then the in-chunk samples of the state (see :func:`integrate`): ``samp`` (3,) int64 holds the
#: sample step ``m`` (0: none), the rows written in this chunk and whether the true line
#: tensions are solved at each sample; ``samples`` (rows, S_COLS + 2 lines) the rows; the full
#: QTF and the catenary tables (zero-size when off); last, the wave tables' heading cell kept
#: per component (``wcell`` (N, 6, 6), ``wkey`` (N, 2), :func:`prepare_waves_cached`).
FIELDS = (
    "mats", "MA_sym", "sc", "wind_half", "bound",
    "omega", "amp", "phase", "direction", "cosb", "sinb", "kappa", "headings", "Xre", "Xim",
    "Dr", "wind_angles", "wind_C",
    "anchors", "fairleads_body", "length", "ea", "w", "cb", "active", "hv", "t_fair",
    "t_anchor", "break_tension", "ballast",
    "tau_ext", "out_x", "out_loads", "out_zeta", "out_tens", "event",
    "wt", "cs", "cs_dt", "work", "rk", "loads",
    "rad", "rad_in", "rad_out", "xr", "xr_in", "xr_dot", "rk_r",
    "samp", "samples",
    "qtf_head", "qtf_re", "qtf_im", "qtf_cs",
    "qs_tabs", "qs_grids", "qs_tab_of_line",
    "wcell", "wkey",
)  # fmt: skip


@structref.register
class PlantDataType(types.StructRef):
    """The numba type of :class:`PlantData`."""

    def preprocess_fields(self, fields):
        return tuple((name, types.unliteral(typ)) for name, typ in fields)


class PlantData(structref.StructRefProxy):
    """Everything :func:`integrate` needs besides the state and the chunk: one numba structref.

    A structref rather than 31 positional arguments or a typed NamedTuple, for the reason
    measured on the lumped-mass kernels (:mod:`posmoor.mooring.lumped.packed`): numba unboxes
    every argument (and every field of a tuple) on every call, a structref proxy as one pointer,
    and ``cache=True`` keeps working (the type is registered at import). The per-chunk restart
    cost this saves is measured by ``benchmarks/bench_plant_kernel.py``. Arrays are shared,
    not copied: the engine's in-place updates (held thrust ``tau_ext``, broken lines
    ``active``, recorder rows) are seen by the kernel and the kernel's (line tensions, warm
    starts) by the engine. Built by :func:`pack`; fields in the order of :data:`FIELDS`.
    """


structref.define_proxy(PlantData, PlantDataType, list(FIELDS))


@njit(cache=True, inline="always")
def _coriolis_times(M, nu, out):
    """out = C(nu) nu, C from M by Fossen (2021) eq. 3.46 (skew-symmetric parametrisation).

    With a = M11 v + M12 w, b = M21 v + M22 w: C(nu) nu = [w x a ; v x a + w x b].
    """
    a0 = a1 = a2 = b0 = b1 = b2 = 0.0
    for j in range(6):
        a0 += M[0, j] * nu[j]
        a1 += M[1, j] * nu[j]
        a2 += M[2, j] * nu[j]
        b0 += M[3, j] * nu[j]
        b1 += M[4, j] * nu[j]
        b2 += M[5, j] * nu[j]
    v0, v1, v2 = nu[0], nu[1], nu[2]
    w0, w1, w2 = nu[3], nu[4], nu[5]
    out[0] = w1 * a2 - w2 * a1
    out[1] = w2 * a0 - w0 * a2
    out[2] = w0 * a1 - w1 * a0
    out[3] = (v1 * a2 - v2 * a1) + (w1 * b2 - w2 * b1)
    out[4] = (v2 * a0 - v0 * a2) + (w2 * b0 - w0 * b2)
    out[5] = (v0 * a1 - v1 * a0) + (w0 * b1 - w1 * b0)


@njit(cache=True, inline="always")
def _hydro_load(MA_sym, DL, DQ, nu_r, tmp, out):
    """out = C_A(nu_r) nu_r + D_L nu_r + D_Q (|nu_r| nu_r) (thesis eq. 2.26 without inertia)."""
    _coriolis_times(MA_sym, nu_r, tmp)
    for i in range(6):
        s = tmp[i]
        for j in range(6):
            s += DL[i, j] * nu_r[j] + DQ[i, j] * abs(nu_r[j]) * nu_r[j]
        out[i] = s


@njit(cache=True)
def prepare_waves(psi, headings, Xre, Xim, Dr, direction, wt):
    """Interpolate X and D of every component at its relative heading beta_k - psi.

    Linear on the periodic heading grid, of the real and imaginary parts (not amplitude and
    phase) and of D; writes ``wt[k, W_*, dof]``. Consecutive components of one direction
    (all of them in a long-crested sea) share the heading bracket, found once for them.
    """
    two_pi = 2.0 * np.pi
    j0 = j1 = 0
    w = 0.0
    dh = 1.0
    last = np.nan
    for k in range(direction.size):
        if direction[k] != last:
            last = direction[k]
            j0, j1, w = _heading_bracket(headings, direction[k] - psi)
            # d/dpsi of a quantity interpolated at beta - psi is minus its slope in beta
            dh = headings[j1] - headings[j0] if j1 != j0 else 1.0
            if j1 < j0:
                dh += two_pi
        for i in range(6):
            a0, a1 = Xre[k, j0, i], Xre[k, j1, i]
            b0, b1 = Xim[k, j0, i], Xim[k, j1, i]
            c0, c1 = Dr[k, j0, i], Dr[k, j1, i]
            wt[k, W_XRE, i] = a0 + w * (a1 - a0)
            wt[k, W_XIM, i] = b0 + w * (b1 - b0)
            wt[k, W_SXRE, i] = -(a1 - a0) / dh
            wt[k, W_SXIM, i] = -(b1 - b0) / dh
            wt[k, W_D, i] = c0 + w * (c1 - c0)
            wt[k, W_SD, i] = -(c1 - c0) / dh


@njit(cache=True)
def prepare_waves_cached(psi, headings, Xre, Xim, Dr, direction, wt, cell, key):
    """:func:`prepare_waves` for the time loop: the same numbers, with each component's
    heading cell kept between steps.

    The slopes ``wt[k, W_S*]`` and the tables' values at the cell's lower end and their
    differences across it (``cell[k, 0:3]``, ``cell[k, 3:6]``, for X_re, X_im, D) change only
    when the bracket ``key[k] = (j0, j1)`` does (a cell is 360 / n_headings degrees of the
    rig's yaw); in between a step only interpolates in the kept cell, in the same operations.
    ``key`` starts at -1 (no cell kept).
    """
    two_pi = 2.0 * np.pi
    j0 = j1 = 0
    w = 0.0
    dh = 1.0
    last = np.nan
    for k in range(direction.size):
        if direction[k] != last:
            last = direction[k]
            j0, j1, w = _heading_bracket(headings, direction[k] - psi)
            dh = headings[j1] - headings[j0] if j1 != j0 else 1.0
            if j1 < j0:
                dh += two_pi
        if key[k, 0] != j0 or key[k, 1] != j1:
            key[k, 0] = j0
            key[k, 1] = j1
            for i in range(6):
                a0, b0, c0 = Xre[k, j0, i], Xim[k, j0, i], Dr[k, j0, i]
                da, db, dc = Xre[k, j1, i] - a0, Xim[k, j1, i] - b0, Dr[k, j1, i] - c0
                cell[k, 0, i] = a0
                cell[k, 1, i] = b0
                cell[k, 2, i] = c0
                cell[k, 3, i] = da
                cell[k, 4, i] = db
                cell[k, 5, i] = dc
                wt[k, W_SXRE, i] = -da / dh
                wt[k, W_SXIM, i] = -db / dh
                wt[k, W_SD, i] = -dc / dh
        for i in range(6):
            wt[k, W_XRE, i] = cell[k, 0, i] + w * cell[k, 3, i]
            wt[k, W_XIM, i] = cell[k, 1, i] + w * cell[k, 4, i]
            wt[k, W_D, i] = cell[k, 2, i] + w * cell[k, 5, i]


@njit(cache=True, inline="always")
def _rotate_small(c, s, d):
    """(cos, sin) of (a + d) from c = cos a, s = sin a, for |d| <= 0.2 (Taylor to d^7).

    Truncation error below 3e-12; the RK4 stages use it to avoid two trig calls per component.
    """
    d2 = d * d
    cd = 1.0 - d2 * (0.5 - d2 * (1.0 / 24.0 - d2 / 720.0))
    sd = d * (1.0 - d2 * (1.0 / 6.0 - d2 * (1.0 / 120.0 - d2 / 5040.0)))
    return c * cd - s * sd, s * cd + c * sd


@njit(cache=True)
def eval_waves(t, x, y, psi, omega, amp, phase, cosb, sinb, kappa, wt, out1, out2, stage, cs):
    """First-order and Newman slow-drift loads (thesis eq. 2.10, errata 4), body axes.

    ``tau1_i = sum_k a_k Re{X_ki e^{i phi_k}}``;
    ``tau2_i = 2 (sum_j a_j s_ji sqrt|D_ji| cos phi_j)(sum_k a_k sqrt|D_ki| cos phi_k)``,
    with phi_k = omega_k t - kappa_k (x cos beta_k + y sin beta_k) + eps_k. O(N).

    ``stage`` 0 evaluates the phases exactly and stores cos, sin and the position in ``cs``
    (N + 1, 9); stages 1 (t + dt/2) and 2 (t + dt) rotate the stored phasors by the
    precomputed omega_k dt/2 or omega_k dt (``cs[k, 2:6]``) and by the small position
    increment, so the four RK4 stages cost two trig calls per component instead of eight.
    """
    n = omega.size
    if stage == 0:
        cs[n, 0] = x
        cs[n, 1] = y
        cs[n, 2] = psi
    dx = x - cs[n, 0]
    dy = y - cs[n, 1]
    dp = psi - cs[n, 2]
    # the sums in scalars (registers), per DOF in the order of the components, as the
    # arithmetic of the formula above: the same numbers as sums kept in arrays
    f0 = f1 = f2 = f3 = f4 = f5 = 0.0
    g0 = g1 = g2 = g3 = g4 = g5 = 0.0
    u0 = u1 = u2 = u3 = u4 = u5 = 0.0
    for k in range(n):
        if stage == 0:
            ph = omega[k] * t - kappa[k] * (x * cosb[k] + y * sinb[k]) + phase[k]
            c = np.cos(ph)
            sn = np.sin(ph)
            cs[k, 0] = c
            cs[k, 1] = sn
        else:
            rc = cs[k, 2] if stage == 1 else cs[k, 4]
            rs = cs[k, 3] if stage == 1 else cs[k, 5]
            c0 = cs[k, 0] * rc - cs[k, 1] * rs
            s0 = cs[k, 1] * rc + cs[k, 0] * rs
            d = -kappa[k] * (dx * cosb[k] + dy * sinb[k])
            if abs(d) <= 0.2:
                c, sn = _rotate_small(c0, s0, d)
            else:
                ph = omega[k] * t - kappa[k] * (x * cosb[k] + y * sinb[k]) + phase[k]
                c = np.cos(ph)
                sn = np.sin(ph)
        ac = amp[k] * c
        asn = amp[k] * sn
        # rows of w: W_XRE, W_XIM, W_D, W_SXRE, W_SXIM, W_SD (0..5). Newman: sqrt|D| is not
        # smooth where D changes sign, so it is taken exactly
        w = wt[k]
        f0 += (w[0, 0] + dp * w[3, 0]) * ac - (w[1, 0] + dp * w[4, 0]) * asn
        f1 += (w[0, 1] + dp * w[3, 1]) * ac - (w[1, 1] + dp * w[4, 1]) * asn
        f2 += (w[0, 2] + dp * w[3, 2]) * ac - (w[1, 2] + dp * w[4, 2]) * asn
        f3 += (w[0, 3] + dp * w[3, 3]) * ac - (w[1, 3] + dp * w[4, 3]) * asn
        f4 += (w[0, 4] + dp * w[3, 4]) * ac - (w[1, 4] + dp * w[4, 4]) * asn
        f5 += (w[0, 5] + dp * w[3, 5]) * ac - (w[1, 5] + dp * w[4, 5]) * asn
        d0 = w[2, 0] + dp * w[5, 0]
        d1 = w[2, 1] + dp * w[5, 1]
        d2 = w[2, 2] + dp * w[5, 2]
        d3 = w[2, 3] + dp * w[5, 3]
        d4 = w[2, 4] + dp * w[5, 4]
        d5 = w[2, 5] + dp * w[5, 5]
        r0 = np.sqrt(abs(d0)) * ac
        r1 = np.sqrt(abs(d1)) * ac
        r2 = np.sqrt(abs(d2)) * ac
        r3 = np.sqrt(abs(d3)) * ac
        r4 = np.sqrt(abs(d4)) * ac
        r5 = np.sqrt(abs(d5)) * ac
        g0 += r0 if d0 >= 0.0 else -r0
        g1 += r1 if d1 >= 0.0 else -r1
        g2 += r2 if d2 >= 0.0 else -r2
        g3 += r3 if d3 >= 0.0 else -r3
        g4 += r4 if d4 >= 0.0 else -r4
        g5 += r5 if d5 >= 0.0 else -r5
        u0 += r0
        u1 += r1
        u2 += r2
        u3 += r3
        u4 += r4
        u5 += r5
    uu = cs[n, 3:9]  # the unsigned Newman sums, per DOF
    uu[0], uu[1], uu[2], uu[3], uu[4], uu[5] = u0, u1, u2, u3, u4, u5
    out1[0], out1[1], out1[2], out1[3], out1[4], out1[5] = f0, f1, f2, f3, f4, f5
    out2[0], out2[1], out2[2] = g0 * (2.0 * u0), g1 * (2.0 * u1), g2 * (2.0 * u2)
    out2[3], out2[4], out2[5] = g3 * (2.0 * u3), g4 * (2.0 * u4), g5 * (2.0 * u5)


@njit(cache=True, inline="always")
def _ramp(t, ramp):
    """Half-cosine ramp (1 - cos(pi t / T)) / 2 on [0, T] (:func:`posmoor.simulation.initial.
    ramp_factor`)."""
    return 0.5 * (1.0 - np.cos(np.pi * min(max(t / ramp, 0.0), 1.0)))


@njit(cache=True)
def _ramp_waves(t, ramp, psi, amp, wt, cs, tw1, tw2):
    """The start-up ramp of the wave loads (issue 11): first order times r, slow drift
    about its mean, ``tau2_mean + r (tau2 - tau2_mean)``, the mean ``sum_k a_k^2 D_k`` (the
    Newman sum's expectation) at the step's relative heading, so the mean drift is on from
    t = 0 like the equilibrium the run starts in. Only called while t < ramp."""
    r = _ramp(t, ramp)
    n = amp.size
    dp = psi - cs[n, 2]
    for i in range(6):
        m = 0.0
        for k in range(n):
            m += amp[k] * amp[k] * (wt[k, W_D, i] + dp * wt[k, W_SD, i])
        tw1[i] *= r
        tw2[i] = m + r * (tw2[i] - m)


@njit(cache=True)
def rhs(t, x, wind_u, d, xdot, record, stage):
    """State derivative of [eta, nu] (12,) at time t; fills ``d.loads`` when ``record``.

    ``wind_u`` is the wind speed at this instant [m/s]; ``d`` the packed plant
    (:class:`PlantData`): its ``wt`` holds the step's wave tables (:func:`prepare_waves`),
    ``work`` is a (16, 6) scratch array, ``cs`` and ``stage`` as in :func:`eval_waves`. The
    fluid-memory states at this stage are read from ``d.xr_in``, their derivative written to
    ``d.xr_dot`` (the memory is driven by the velocity relative to the current, like the rest
    of the hydrodynamics, thesis eq. 2.26).
    """
    sc = d.sc
    mats = d.mats
    MA_sym = d.MA_sym
    tau_ext = d.tau_ext
    loads = d.loads
    work = d.work
    omega = d.omega
    phi, theta, psi = x[3], x[4], x[5]
    cph, sph = np.cos(phi), np.sin(phi)
    cth, sth = np.cos(theta), np.sin(theta)
    cps, sps = np.cos(psi), np.sin(psi)
    # R(Theta), Fossen eq. 2.18 (thesis 2.4a)
    r00, r01, r02, r10, r11, r12, r20, r21, r22 = rzyx_entries(phi, theta, psi)

    nu_r = work[0]
    nucdot = work[1]
    tw1 = work[2]
    tw2 = work[3]
    tmoor = work[4]
    tmp = work[5]
    hyd = work[6]
    crb = work[7]
    f = work[8]
    ge = work[9]

    # Current constant in NED: v_c^b = R^T v_c^n, and d/dt v_c^b = -omega x v_c^b.
    vn0 = sc[S_CUR_SPEED] * np.cos(sc[S_CUR_DIR])
    vn1 = sc[S_CUR_SPEED] * np.sin(sc[S_CUR_DIR])
    vc0 = r00 * vn0 + r10 * vn1
    vc1 = r01 * vn0 + r11 * vn1
    vc2 = r02 * vn0 + r12 * vn1
    w0, w1, w2 = x[9], x[10], x[11]
    nu_r[0] = x[6] - vc0
    nu_r[1] = x[7] - vc1
    nu_r[2] = x[8] - vc2
    nu_r[3] = w0
    nu_r[4] = w1
    nu_r[5] = w2
    nucdot[0] = -(w1 * vc2 - w2 * vc1)
    nucdot[1] = -(w2 * vc0 - w0 * vc2)
    nucdot[2] = -(w0 * vc1 - w1 * vc0)
    nucdot[3] = 0.0
    nucdot[4] = 0.0
    nucdot[5] = 0.0

    # Waves at the rig's position (relative heading frozen over the step, module docstring).
    if omega.size > 0 and (sc[S_FIRST] > 0.5 or sc[S_SECOND] > 0.5):
        eval_waves(
            t,
            x[0],
            x[1],
            psi,
            omega,
            d.amp,
            d.phase,
            d.cosb,
            d.sinb,
            d.kappa,
            d.wt,
            tw1,
            tw2,
            stage,
            d.cs,
        )
        if sc[S_FIRST] < 0.5:
            tw1[:] = 0.0
        if sc[S_SECOND] < 0.5:
            tw2[:] = 0.0
        if sc[S_SECOND] > 0.5 and d.qtf_re.shape[0] > 0:
            # waves.slow_drift full-qtf: the O(N^2) pair sum replaces Newman's, ramp included
            r = _ramp(t, sc[S_RAMP]) if t < sc[S_RAMP] else 1.0
            slow_drift_qtf(
                t, x[0], x[1], psi, omega, d.amp, d.phase, d.cosb, d.sinb, d.kappa,
                d.qtf_head, d.qtf_re, d.qtf_im, d.qtf_cs, r, tw1, tw2,
            )  # fmt: skip
        elif t < sc[S_RAMP]:
            _ramp_waves(t, sc[S_RAMP], psi, d.amp, d.wt, d.cs, tw1, tw2)
    else:
        tw1[:] = 0.0
        tw2[:] = 0.0
    if t < sc[S_RAMP] and sc[S_WIND_VAR] > 0.0:
        # gusts ramped in about the mean, the mean square speed U^2 + sigma^2 kept
        r = _ramp(t, sc[S_RAMP])
        u_m = sc[S_WIND_MEAN]
        wind_u = np.sqrt(u_m * u_m + (1.0 - r * r) * sc[S_WIND_VAR]) + r * (wind_u - u_m)

    # Wind: velocity of the rig relative to the air, body axes (u_rw = u - u_w).
    if sc[S_WIND_ON] > 0.5:
        cw = np.cos(sc[S_WIND_DIR] - psi)
        sw = np.sin(sc[S_WIND_DIR] - psi)
        twind = wind_load_kernel(
            x[6] - wind_u * cw,
            x[7] - wind_u * sw,
            d.wind_angles,
            d.wind_C,
            sc[S_AF],
            sc[S_AL],
            sc[S_HF],
            sc[S_HL],
            sc[S_LOA],
            sc[S_RHO_AIR],
        )
    else:
        twind = work[10]
        twind[:] = 0.0

    # Linear mooring slot, thesis eq. 2.22b: -J(psi)^T G_mo eta - D_mo nu.
    Gmo = mats[I_GMO]
    Dmo = mats[I_DMO]
    for i in range(6):
        s = 0.0
        for j in range(6):
            s += Gmo[i, j] * x[j]
        ge[i] = s
    tmoor[0] = -(cps * ge[0] + sps * ge[1])
    tmoor[1] = -(-sps * ge[0] + cps * ge[1])
    tmoor[2] = -ge[2]
    tmoor[3] = -(cps * ge[3] + sps * ge[4])
    tmoor[4] = -(-sps * ge[3] + cps * ge[4])
    tmoor[5] = -ge[5]
    for i in range(6):
        s = 0.0
        for j in range(6):
            s += Dmo[i, j] * x[6 + j]
        tmoor[i] -= s
    # Quasi-static catenary lines (posmoor.mooring.system), warm-started from the last call.
    if sc[S_QS] > 0.5:
        tqs = work[12]
        _lines(x, d, tqs)
        for i in range(6):
            tmoor[i] += tqs[i]
            # ballast: heave, roll and pitch trimmed so the rig floats at eta = 0 with its
            # lines attached (their pull at rest is part of the rig's weight distribution)
            f[i] = d.ballast[i]
    else:
        for i in range(6):
            f[i] = 0.0

    # Hydrodynamics with the relative velocity (thesis eq. 2.26) and rigid-body Coriolis.
    _hydro_load(MA_sym, mats[I_DL], mats[I_DQ], nu_r, tmp, hyd)
    _coriolis_times(mats[I_MRB], x[6:], crb)
    MA = mats[I_MA]
    G = mats[I_G]
    for i in range(6):
        s = f[i] + tw1[i] + tw2[i] + twind[i] + tmoor[i] + tau_ext[i] - crb[i] - hyd[i]
        for j in range(6):
            s += MA[i, j] * nucdot[j] - G[i, j] * x[j]
        f[i] = s
    # Fluid memory (Cummins 1962): mu = Cr xr, xr_dot = Ar xr + Br nu_r, O(n states) in the
    # modal form (at most two entries per row of Ar, one input and one output per state).
    rad = d.rad
    xr = d.xr_in
    nx = xr.size
    for m in range(nx):
        xm = xr[m]
        f[d.rad_out[m]] -= rad[4, m] * xm
        a = rad[0, m] * xm + rad[3, m] * nu_r[d.rad_in[m]]
        if m + 1 < nx:
            a += rad[1, m] * xr[m + 1]
        if m > 0:
            a += rad[2, m] * xr[m - 1]
        d.xr_dot[m] = a
    Minv = mats[I_MINV]
    for i in range(6):
        s = 0.0
        for j in range(6):
            s += Minv[i, j] * f[j]
        xdot[6 + i] = s
    # eta_dot = J(Theta) nu (thesis eq. 2.3, errata 7)
    u, v, w = x[6], x[7], x[8]
    xdot[0] = r00 * u + r01 * v + r02 * w
    xdot[1] = r10 * u + r11 * v + r12 * w
    xdot[2] = r20 * u + r21 * v + r22 * w
    tth = sth / cth
    xdot[3] = w0 + sph * tth * w1 + cph * tth * w2
    xdot[4] = cph * w1 - sph * w2
    xdot[5] = (sph * w1 + cph * w2) / cth

    if record:
        # tau_current: what the current adds to the still-water hydrodynamic load.
        hyd0 = work[11]
        _hydro_load(MA_sym, mats[I_DL], mats[I_DQ], x[6:], tmp, hyd0)
        for i in range(6):
            mc = 0.0
            for j in range(6):
                mc += MA[i, j] * nucdot[j]
            loads[L_WAVE1, i] = tw1[i]
            loads[L_WAVE2, i] = tw2[i]
            loads[L_WIND, i] = twind[i]
            loads[L_CURRENT, i] = hyd0[i] - hyd[i] + mc
            loads[L_MOORING, i] = tmoor[i]
            loads[L_EXT, i] = tau_ext[i]


@njit(cache=True, inline="always")
def _lines(x, d, tau):
    """Load of the quasi-static lines at state ``x`` into ``tau`` (6,), tensions into
    ``d.t_fair``, ``d.t_anchor``: the exact catenaries (warm-started Newton solves), or their
    tables with ``mooring.quasi_static: table`` (:mod:`posmoor.mooring.table`). Returns the
    count of solves that did not converge."""
    if d.qs_tab_of_line.size > 0:
        return spread_force_table(
            x[:6], d.anchors, d.fairleads_body, d.length, d.ea, d.w, d.cb, d.active, d.hv,
            tau, d.t_fair, d.t_anchor, d.qs_tabs, d.qs_grids, d.qs_tab_of_line,
        )  # fmt: skip
    return spread_force_kernel(
        x[:6], d.anchors, d.fairleads_body, d.length, d.ea, d.w, d.cb, d.active, d.hv,
        tau, d.t_fair, d.t_anchor,
    )  # fmt: skip


@njit(cache=True)
def wave_elevation_at(t, x, y, omega, amp, phase, cosb, sinb, kappa):
    """Wave elevation (positive up) at NED point (x, y). [m]"""
    s = 0.0
    for k in range(omega.size):
        s += amp[k] * np.cos(omega[k] * t - kappa[k] * (x * cosb[k] + y * sinb[k]) + phase[k])
    return s


@njit(cache=True, inline="always")
def _elevation_from_phasors(amp, cs):
    """:func:`wave_elevation_at` at the rig from the phasors the step's first RK4 stage
    stored (``eval_waves``, stage 0: ``cs[k, 0] = cos phi_k``, the same phase expression at
    the same t, x, y), without another cosine per component. [m]"""
    s = 0.0
    for k in range(amp.size):
        s += amp[k] * cs[k, 0]
    return s


@njit(cache=True)
def _sample(k, x, d, samp, samples, qs):
    """One in-chunk sample of the state at global step ``k`` (before the step), and, when
    ``samp[2]``, the true line tensions' catenary solve the engine does before a block
    update (it warm-starts the step's own solve, so it is done here exactly as there)."""
    j = samp[1]
    if j >= samples.shape[0]:
        return
    samples[j, C_STEP] = k
    for i in range(12):
        samples[j, C_X + i] = x[i]
    samples[j, C_NFAIL] = 0.0
    if qs and samp[2] > 0:
        # rk[4] is the stage state, written before it is read in every step: free here
        nf = _lines(x, d, d.rk[4, :6])
        samples[j, C_NFAIL] = nf
        n_lines = d.active.size
        for i in range(n_lines):
            bad = d.active[i] > 0.5 and d.hv[i, 0] == 0.0 and d.hv[i, 1] == 0.0
            samples[j, S_COLS + i] = 1.0 if bad else 0.0
            samples[j, S_COLS + n_lines + i] = d.t_fair[i]  # what a load cell reads there
    samp[1] = j + 1


@njit(cache=True)
def chunk_samples(d):
    """``(samp, samples)`` of a packed plant: the kernel's own arrays, not copies (a
    structref proxy has no Python attributes)."""
    return d.samp, d.samples


@njit(cache=True)
def integrate(x, t0, k0, n_steps, dt, stride, d):
    """Advance the state ``x`` (12,) in place by ``n_steps`` RK4 steps from global step ``k0``.

    ``d`` is the packed plant (:class:`PlantData`, built by :func:`pack`). Rows of its outputs
    are written for every global step that is a multiple of ``stride``, at row
    ``k // stride``; ``d.wind_half`` holds the wind speed at every half step. Returns -1 when
    all went well, the local step at which the state left ``d.bound`` or was not finite (``x``
    is then the last good state), or ``-2 - s`` when a line's fairlead tension exceeded its
    break threshold at local step ``s`` (the line is marked broken, ``d.event`` holds the line
    index and tension; the caller resumes from that step). Line tensions are recorded in
    ``d.out_tens`` (rows, lines, [fairlead, anchor]). Nothing is allocated: the scratch arrays
    live in ``d``, and the phasor rotations of a time step are kept for the next call.

    In-chunk samples: with ``d.samp[0] = m > 0``, the state at every step ``k`` inside the
    chunk (not its first) with ``k % m == 0`` is appended to ``d.samples`` (``d.samp[1]``
    counts the rows; the caller resets it), so that a block that reads only the plant's state
    (a rate gyro at the plant step) runs on it after the chunk instead of cutting the chunk
    at every one of its samples (issue 10).
    """
    sc = d.sc
    omega = d.omega
    rk = d.rk
    k1 = rk[0]
    k2 = rk[1]
    k3 = rk[2]
    k4 = rk[3]
    xs = rk[4]
    cs = d.cs
    if d.cs_dt[0] != dt:
        for k in range(omega.size):
            cs[k, 2] = np.cos(0.5 * omega[k] * dt)
            cs[k, 3] = np.sin(0.5 * omega[k] * dt)
            cs[k, 4] = np.cos(omega[k] * dt)
            cs[k, 5] = np.sin(omega[k] * dt)
        d.cs_dt[0] = dt
    waves_on = omega.size > 0 and (sc[S_FIRST] > 0.5 or sc[S_SECOND] > 0.5)
    qs = sc[S_QS] > 0.5
    wind_half = d.wind_half
    out_x = d.out_x
    xr = d.xr
    xr_in = d.xr_in
    xr_dot = d.xr_dot
    rk_r = d.rk_r
    nx = xr.size
    samp = d.samp
    m_s = samp[0]
    samples = d.samples
    # the time of a step counts from the last chunk start, or from the last in-chunk sample
    # (where the chunk would have been cut without samples): t is then the same to the last
    # bit as with a restart there, so samples do not move results
    tb = t0
    kb = k0
    for s in range(n_steps):
        k = k0 + s
        if m_s > 0 and s > 0 and k % m_s == 0:
            _sample(k, x, d, samp, samples, qs)
            tb = k * dt
            kb = k
        t = tb + (k - kb) * dt
        if waves_on:
            prepare_waves_cached(
                x[5], d.headings, d.Xre, d.Xim, d.Dr, d.direction, d.wt, d.wcell, d.wkey
            )
        rec = (k % stride) == 0
        for m in range(nx):
            xr_in[m] = xr[m]
        rhs(t, x, wind_half[2 * k], d, k1, rec, 0)
        for m in range(nx):
            rk_r[0, m] = xr_dot[m]
        if qs:
            brk = d.break_tension
            active = d.active
            for i in range(brk.size):
                if active[i] > 0.5 and d.t_fair[i] > brk[i]:
                    active[i] = 0.0
                    d.event[0] = i
                    d.event[1] = d.t_fair[i]
                    return -2 - s
        if rec:
            row = k // stride
            if row < out_x.shape[0]:
                out_x[row, :] = x
                d.out_loads[row, :, :] = d.loads
                if waves_on:  # the step's own phasors, cos phi_k exact at stage 0
                    d.out_zeta[row] = _elevation_from_phasors(d.amp, cs)
                else:
                    d.out_zeta[row] = wave_elevation_at(
                        t, x[0], x[1], omega, d.amp, d.phase, d.cosb, d.sinb, d.kappa
                    )
                if qs:
                    for i in range(d.t_fair.size):
                        d.out_tens[row, i, 0] = d.t_fair[i]
                        d.out_tens[row, i, 1] = d.t_anchor[i]
        for i in range(12):
            xs[i] = x[i] + 0.5 * dt * k1[i]
        for m in range(nx):
            xr_in[m] = xr[m] + 0.5 * dt * rk_r[0, m]
        rhs(t + 0.5 * dt, xs, wind_half[2 * k + 1], d, k2, False, 1)
        for m in range(nx):
            rk_r[1, m] = xr_dot[m]
        for i in range(12):
            xs[i] = x[i] + 0.5 * dt * k2[i]
        for m in range(nx):
            xr_in[m] = xr[m] + 0.5 * dt * rk_r[1, m]
        rhs(t + 0.5 * dt, xs, wind_half[2 * k + 1], d, k3, False, 1)
        for m in range(nx):
            rk_r[2, m] = xr_dot[m]
        for i in range(12):
            xs[i] = x[i] + dt * k3[i]
        for m in range(nx):
            xr_in[m] = xr[m] + dt * rk_r[2, m]
        rhs(t + dt, xs, wind_half[2 * k + 2], d, k4, False, 2)
        ok = True
        for i in range(12):
            xn = x[i] + dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])
            if not np.isfinite(xn) or abs(xn) > d.bound[i]:
                ok = False
            xs[i] = xn
        for m in range(nx):
            xn = xr[m] + dt / 6.0 * (rk_r[0, m] + 2.0 * rk_r[1, m] + 2.0 * rk_r[2, m] + xr_dot[m])
            if not np.isfinite(xn):
                ok = False
            rk_r[3, m] = xn
        if not ok:
            return s
        for i in range(12):
            x[i] = xs[i]
        for m in range(nx):
            xr[m] = rk_r[3, m]
    return -1


@njit(cache=True)
def record_state(t, x, wind_u, d, loads):
    """Loads (into ``loads`` (N_LOADS, 6)) and wave elevation [m] at one instant (for the
    final sample of a run); uses the scratch arrays of ``d``."""
    if d.omega.size > 0:  # the loop's cached tables stay consistent with d.wt
        prepare_waves_cached(
            x[5], d.headings, d.Xre, d.Xim, d.Dr, d.direction, d.wt, d.wcell, d.wkey
        )
    d.xr_in[:] = d.xr
    rhs(t, x, wind_u, d, d.rk[4], True, 0)
    loads[:, :] = d.loads
    return wave_elevation_at(t, x[0], x[1], d.omega, d.amp, d.phase, d.cosb, d.sinb, d.kappa)


def mooring_lines(arrays: dict | None, break_tension=None, ballast=None):
    """The tuple of line arrays the kernel takes (``ml``), from ``MooringSystem.kernel_arrays``.

    Order: anchors, fairleads_body, length, ea, w, cb, active, hv, t_fair, t_anchor,
    break_tension, ballast (6,) [N, N m] (minus the lines' heave, roll, pitch load at rest).
    ``None`` gives an empty spread (no quasi-static lines).
    """
    if arrays is None:
        z = np.zeros(0)
        return (
            np.zeros((0, 3)),
            np.zeros((0, 3)),
            z,
            z.copy(),
            z.copy(),
            z.copy(),
            z.copy(),
            np.zeros((0, 2)),
            z.copy(),
            z.copy(),
            z.copy(),
            np.zeros(6),
        )
    n = arrays["length"].size
    brk = np.full(n, np.inf) if break_tension is None else np.asarray(break_tension, float)
    return (
        arrays["anchors"],
        arrays["fairleads_body"],
        arrays["length"],
        arrays["ea"],
        arrays["w"],
        arrays["cb"],
        arrays["active"].copy(),
        arrays["hv"].copy(),
        np.zeros(n),
        np.zeros(n),
        np.ascontiguousarray(brk),
        np.zeros(6) if ballast is None else np.asarray(ballast, dtype=float),
    )


def pack(
    *,
    mats,
    MA_sym,
    sc,
    wind_half,
    bound,
    ml,
    waves=None,
    wind=None,
    tau_ext=None,
    out_x=None,
    out_loads=None,
    out_zeta=None,
    out_tens=None,
    event=None,
    radiation=None,
    sample_every: int = 0,
    sample_rows: int = 0,
    sample_lines: bool = False,
    qtf=None,
    qs_table=None,
) -> PlantData:
    """The :class:`PlantData` of a plant, its outputs and fresh scratch arrays.

    Parameters
    ----------
    mats : (N_MATS, 6, 6) array
        Stacked matrices, rows ``I_*``. [SI]
    MA_sym : (6, 6) array
        Symmetric part of the added mass. [kg, kg m, kg m^2]
    sc : (N_SC,) array
        Scalar parameters, slots ``S_*``.
    wind_half : array
        Wind speed at every half time step. [m/s]
    bound : (12,) array
        Divergence bounds of the state. [m, rad, m/s, rad/s]
    ml : tuple
        Quasi-static lines, :func:`mooring_lines` (its arrays are shared, not copied).
    waves : tuple, optional
        ``(omega, amp, phase, direction, kappa, headings, Xre, Xim, Dr)`` of the wave
        components and their load tables (:mod:`posmoor.hydro.loads`); none by default.
    wind : tuple, optional
        ``(angles, C)`` of the wind coefficients; none by default.
    tau_ext : (6,) array, optional
        Held external load on the rig, body axes [N, N m]; shared (zeros by default).
    out_x, out_loads, out_zeta, out_tens, event : arrays, optional
        Output rows (n_out, 12), (n_out, N_LOADS, 6), (n_out,), (n_out, lines, 2) and the
        line-break event (2,); shared (one row by default).
    radiation : tuple, optional
        ``(rad, j_in, i_out)`` of the fluid-memory model: ``rad`` (5, nx) the rows diag, up,
        lo, b, c and ``j_in``, ``i_out`` (nx,) the 0-based input and output DOFs of
        :meth:`~posmoor.hydro.radiation.RadiationModel.sparse_state_space`; none by default.
        Its states start at zero (the rig at rest before t = 0).
    sample_every : int
        ``m`` of the in-chunk samples (:func:`integrate`); 0: none. [steps]
    sample_rows : int
        Rows of ``samples``: at least the samples one chunk can hold.
    sample_lines : bool
        Solve the true line tensions at each sample as the engine does before an update.
    qtf : tuple, optional
        ``(head, tre, tim)`` of :func:`posmoor.simulation.qtf_kernel.qtf_arrays`: the slow
        drift from the full QTF instead of Newman's (``waves.slow_drift: full-qtf``); none
        (zero-size arrays) by default.
    qs_table : tuple, optional
        ``(tabs, grids, tab_of_line)`` of :func:`posmoor.mooring.table.spread_tables`: the
        quasi-static lines' forces from tables (``mooring.quasi_static: table``); none (the
        exact catenaries) by default.
    """
    c = np.ascontiguousarray
    if waves is None:
        z = np.zeros(0)
        e3 = np.zeros((0, 1, 6))
        waves = (z, z, z, z, z, np.zeros(1), e3, e3, e3)
    omega, amp, phase, direction, kappa, headings, Xre, Xim, Dr = (c(a, dtype=float) for a in waves)
    if wind is None:
        wind = (np.array([0.0, 2 * np.pi]), np.zeros((6, 2)))
    n_lines = ml[2].size
    if out_x is None:
        out_x = np.zeros((1, 12))
        out_loads = np.zeros((1, N_LOADS, 6))
        out_zeta = np.zeros(1)
    if out_tens is None:
        out_tens = np.zeros((out_x.shape[0], n_lines, 2))
    n = omega.size
    if radiation is None:
        radiation = (np.zeros((5, 0)), np.zeros(0, np.int64), np.zeros(0, np.int64))
    rad = c(radiation[0], dtype=float)
    nx = rad.shape[1]
    return PlantData(
        c(mats, dtype=float),
        c(MA_sym, dtype=float),
        c(sc, dtype=float),
        c(wind_half, dtype=float),
        c(bound, dtype=float),
        omega,
        amp,
        phase,
        direction,
        np.cos(direction),
        np.sin(direction),
        kappa,
        headings,
        Xre,
        Xim,
        Dr,
        c(wind[0], dtype=float),
        c(wind[1], dtype=float),
        *ml,
        np.zeros(6) if tau_ext is None else tau_ext,
        out_x,
        out_loads,
        out_zeta,
        out_tens,
        np.zeros(2) if event is None else event,
        np.zeros((n, N_W, 6)),
        np.zeros((n + 1, 9)),
        np.full(1, np.nan),
        np.zeros((16, 6)),
        np.zeros((5, 12)),
        np.zeros((N_LOADS, 6)),
        rad,
        c(radiation[1], dtype=np.int64),
        c(radiation[2], dtype=np.int64),
        np.zeros(nx),
        np.zeros(nx),
        np.zeros(nx),
        np.zeros((5, nx)),
        np.array([int(sample_every), 0, int(bool(sample_lines))], dtype=np.int64),
        np.zeros((int(sample_rows) if sample_every else 0, S_COLS + 2 * n_lines)),
        *_qtf_pack(qtf, n),
        *_table_pack(qs_table),
        np.zeros((n, N_W, 6)),
        np.full((n, 2), -1, dtype=np.int64),
    )


def _table_pack(qs_table):
    """The PlantData fields of the catenary tables (zero-size: the exact catenaries)."""
    if qs_table is None:
        return np.zeros((0, 2, 2, 2, 4)), np.zeros((0, 6)), np.zeros(0, np.int64)
    c = np.ascontiguousarray
    return (
        c(qs_table[0], dtype=float),
        c(qs_table[1], dtype=float),
        c(qs_table[2], dtype=np.int64),
    )


def _qtf_pack(qtf, n):
    """The PlantData fields of the full QTF (zero-size without one) and their scratch."""
    if qtf is None:
        return _qtf_empty()
    c = np.ascontiguousarray
    return (
        c(qtf[0], dtype=float),
        c(qtf[1], dtype=float),
        c(qtf[2], dtype=float),
        np.zeros((n + 2, 6)),
    )
