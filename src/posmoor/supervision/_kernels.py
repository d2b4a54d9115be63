"""Compiled per-step kernels of the detectors and the voter.

The detectors run at the plant's rate on a handful of channels; in NumPy their per-call
overhead (a few microseconds per array operation) would cost as much as a PID step, so the
arithmetic lives here and the classes keep only the events (rare) in Python.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

# voter result codes
NONE, JUMP, FREEZE, RANGE, DRIFT, READMIT = 0, 1, 2, 3, 4, 5


@njit(cache=True)
def _wrap(a):
    return (a + math.pi) % (2.0 * math.pi) - math.pi


@njit(cache=True)
def tension_step(
    t,
    dt,
    T,
    expected,
    have_expected,
    ratio,
    confirm,
    tau_ref,
    reference,
    low_since,
    broken,
    code,
    ref_out,
):
    """One step of the load-cell line-break test; code[i] = 1 for a new break. Returns the
    number of new breaks."""
    a = 1.0 - math.exp(-dt / tau_ref) if dt > 0.0 else 0.0
    n_new = 0
    for i in range(T.size):
        code[i] = 0
        Ti = T[i]
        if have_expected:
            ref = expected[i]
        else:
            if math.isnan(reference[i]) and math.isfinite(Ti):
                reference[i] = Ti
            if math.isfinite(Ti) and math.isnan(low_since[i]) and not broken[i]:
                reference[i] += a * (Ti - reference[i])
            ref = reference[i]
        ref_out[i] = ref
        if broken[i]:
            continue
        low = math.isfinite(Ti) and ratio * ref > Ti
        if not low:
            low_since[i] = np.nan
            continue
        if math.isnan(low_since[i]):
            low_since[i] = t
        if t - low_since[i] >= confirm - 1e-9:
            broken[i] = True
            code[i] = 1
            n_new += 1
    return n_new


@njit(cache=True)
def thruster_step(
    t,
    dt,
    n_cmd,
    n_meas,
    have_alpha,
    a_cmd,
    a_meas,
    have_thrust,
    th_cmd,
    th_meas,
    n_max,
    th_max,
    tau_n,
    rate,
    tol_n,
    tol_a,
    tol_t,
    confirm,
    n_exp,
    a_exp,
    bad_since,
    failed,
    code,
    e_n,
    e_a,
    e_t,
):
    """One step of the thruster monitor; code[i] = bitmask (1 speed, 2 azimuth, 4 thrust) of
    a newly failed thruster, 0 otherwise."""
    f = 1.0 - math.exp(-dt / tau_n) if dt > 0.0 else 0.0
    for i in range(n_cmd.size):
        code[i] = 0
        n_exp[i] += f * (n_cmd[i] - n_exp[i])
        e_n[i] = abs(n_meas[i] - n_exp[i]) / n_max[i]
        bits = 1 if e_n[i] > tol_n else 0
        e_a[i] = 0.0
        if have_alpha:
            da = _wrap(a_cmd[i] - a_exp[i])
            da = min(max(da, -rate * dt), rate * dt)
            a_exp[i] = _wrap(a_exp[i] + da)
            e_a[i] = abs(_wrap(a_meas[i] - a_exp[i]))
            if e_a[i] > tol_a:
                bits |= 2
        e_t[i] = 0.0
        if have_thrust:
            e_t[i] = abs(th_meas[i] - th_cmd[i]) / th_max[i]
            if e_t[i] > tol_t:
                bits |= 4
        if failed[i]:
            continue
        if bits == 0:
            bad_since[i] = np.nan
            continue
        if math.isnan(bad_since[i]):
            bad_since[i] = t
        if t - bad_since[i] >= confirm - 1e-9:
            failed[i] = True
            code[i] = bits


@njit(cache=True)
def vote_step(
    t,
    y,
    have_pred,
    pred,
    sigma,
    inv_var,
    median,
    pred_std,
    jump_gate,
    freeze_time,
    readmit_time,
    max_abs,
    k,
    h,
    last,
    changed_at,
    accepted,
    consistent_since,
    g_plus,
    g_minus,
    fused,
    weights,
    code,
    stat,
    innov,
):
    """One voting step (see SignalVoter); code[i] says what happened to reference i."""
    n, dim = y.shape
    ok = np.empty(n, dtype=np.bool_)
    for i in range(n):
        code[i] = NONE
        stat[i] = 0.0
        innov[i] = 0.0
        good = True
        for c in range(dim):
            if not math.isfinite(y[i, c]):
                good = False
        ok[i] = good
    # jump, freeze, range
    for i in range(n):
        if not ok[i]:
            continue
        finite = True
        moved = False
        s2 = 0.0
        peak = 0.0
        for c in range(dim):
            d = y[i, c] - last[i, c]
            if not math.isfinite(d):
                finite = False
            elif d != 0.0:
                moved = True
            s2 += d * d if math.isfinite(d) else 0.0
            peak = max(peak, abs(y[i, c]))
        if not finite or moved or math.isnan(changed_at[i]):
            changed_at[i] = t
        if not accepted[i]:
            continue
        jump = math.sqrt(s2) if finite else 0.0
        if jump > jump_gate[i]:
            code[i], stat[i] = JUMP, jump
        elif t - changed_at[i] >= freeze_time - 1e-9:
            code[i], stat[i] = FREEZE, t - changed_at[i]
        elif peak > max_abs:
            code[i], stat[i] = RANGE, peak
        if code[i] != NONE:
            accepted[i] = False
            consistent_since[i] = np.nan
            g_plus[i, :] = 0.0
            g_minus[i, :] = 0.0
    # drift against the leave-one-out arbiter, readmission
    m = np.empty(dim)
    buf = np.empty(n)
    for i in range(n):
        if not ok[i]:
            continue
        n_oth = 0
        for j in range(n):
            if j != i and ok[j] and accepted[j]:
                n_oth += 1
        if median and n_oth >= 2:
            sig = np.empty(n_oth)
            for c in range(dim):
                q = 0
                for j in range(n):
                    if j != i and ok[j] and accepted[j]:
                        buf[q] = y[j, c]
                        sig[q] = sigma[j]
                        q += 1
                m[c] = np.median(buf[:q])
            sm = np.median(sig)
        else:
            wsum = 0.0
            for c in range(dim):
                m[c] = 0.0
            for j in range(n):
                if j != i and ok[j] and accepted[j]:
                    wsum += inv_var[j]
                    for c in range(dim):
                        m[c] += inv_var[j] * y[j, c]
            if have_pred:
                wp = 1.0 / (pred_std * pred_std)
                wsum += wp
                for c in range(dim):
                    m[c] += wp * pred[c]
            if wsum == 0.0:
                continue
            for c in range(dim):
                m[c] /= wsum
            sm = 1.0 / math.sqrt(wsum)
        inv = 1.0 / math.sqrt(sigma[i] * sigma[i] + sm * sm)
        if accepted[i]:
            st = 0.0
            d2 = 0.0
            for c in range(dim):
                d = y[i, c] - m[c]
                d2 += d * d
                z = d * inv
                g_plus[i, c] = max(0.0, g_plus[i, c] + z - k)
                g_minus[i, c] = max(0.0, g_minus[i, c] - z - k)
                st = max(st, g_plus[i, c], g_minus[i, c])
            if st >= h:
                code[i], stat[i], innov[i] = DRIFT, st, math.sqrt(d2)
                accepted[i] = False
                consistent_since[i] = np.nan
                g_plus[i, :] = 0.0
                g_minus[i, :] = 0.0
        elif code[i] == NONE:
            live = t - changed_at[i] < freeze_time
            near = True
            for c in range(dim):
                if abs((y[i, c] - m[c]) * inv) > 3.0:
                    near = False
            if live and near:
                if math.isnan(consistent_since[i]):
                    consistent_since[i] = t
                elif t - consistent_since[i] >= readmit_time - 1e-9:
                    accepted[i] = True
                    code[i], stat[i] = READMIT, t - consistent_since[i]
            else:
                consistent_since[i] = np.nan
    # fused value
    wsum = 0.0
    for i in range(n):
        if ok[i]:
            for c in range(dim):
                last[i, c] = y[i, c]
        weights[i] = inv_var[i] if (ok[i] and accepted[i]) else 0.0
        wsum += weights[i]
    for c in range(dim):
        fused[c] = 0.0
    if wsum == 0.0:
        for c in range(dim):
            fused[c] = np.nan
        return
    for i in range(n):
        weights[i] /= wsum
        if weights[i] > 0.0:  # a reference without a fix (NaN row) must not poison the mean
            for c in range(dim):
                fused[c] += weights[i] * y[i, c]


@njit(cache=True)
def jonswap_unit(w, tp, gamma):
    """DNV-RP-C205 JONSWAP for Hs = 1 m, the formula of
    :func:`posmoor.environment.spectra.jonswap` (a test holds them equal), compiled for the
    sea-state fit. [m^2 s/rad]"""
    wp = 2.0 * math.pi / tp
    sigma = 0.07 if w <= wp else 0.09
    peak = math.exp(-0.5 * ((w - wp) / (sigma * wp)) ** 2)
    pm = 5.0 / 16.0 * wp**4 * w**-5 * math.exp(-1.25 * (w / wp) ** -4)
    return (1.0 - 0.287 * math.log(gamma)) * pm * gamma**peak


@njit(cache=True)
def seastate_misfit(tp, gamma, beta, wf, K, Cf, Wm, Pw, norm):
    """Best Hs^2 and relative misfit of the window-consistent model (SeaStateEstimator).

    ``G_fij = sum_m K_m S_1(wf_fm) C_fmij(beta)``, C linear on the periodic heading grid;
    ``a = max(Re<G W, P W> / |G W|^2, 0)``, misfit ``|P W - a G W|^2 / norm``.
    """
    nb, nf, nm, nd, _ = Cf.shape
    x = (beta % (2.0 * math.pi)) / (2.0 * math.pi) * nb
    j0 = int(math.floor(x)) % nb
    j1 = (j0 + 1) % nb
    u = x - math.floor(x)
    G = np.zeros((nf, nd, nd), dtype=np.complex128)
    for f in range(nf):
        for m in range(nm):
            s = K[m] * jonswap_unit(wf[f, m], tp, gamma)
            for i in range(nd):
                for j in range(nd):
                    G[f, i, j] += s * ((1.0 - u) * Cf[j0, f, m, i, j] + u * Cf[j1, f, m, i, j])
    gg = 0.0
    gp = 0.0
    for f in range(nf):
        for i in range(nd):
            for j in range(nd):
                g = G[f, i, j] * Wm[i, j]
                G[f, i, j] = g
                gg += g.real * g.real + g.imag * g.imag
                gp += g.real * Pw[f, i, j].real + g.imag * Pw[f, i, j].imag
    a = max(gp / gg, 0.0) if gg > 0.0 else 0.0
    r = 0.0
    for f in range(nf):
        for i in range(nd):
            for j in range(nd):
                d = Pw[f, i, j] - a * G[f, i, j]
                r += d.real * d.real + d.imag * d.imag
    return a, r / norm


@njit(cache=True)
def shaft_speed_cmd(thrust, ct_f, ct_r, t_f, t_r, n_max, out):
    """Commanded shaft speed of each thruster (eq. 2.29a inverted, see
    posmoor.supervision.fdi.commanded_shaft_speed) into ``out``. [rev/s]"""
    for i in range(thrust.size):
        T = min(max(thrust[i], -t_r[i]), t_f[i])
        ct = ct_f[i] if T >= 0.0 else ct_r[i]
        n = 0.0
        if ct > 0.0 and T != 0.0:
            n = math.copysign(math.sqrt(abs(T) / ct), T)
        out[i] = min(max(n, -n_max[i]), n_max[i])
