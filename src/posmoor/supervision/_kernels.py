"""Compiled per-step kernels of the supervisory layer: the detectors, the voter, the
supervisor's rules, the tension margins and the sea-state estimator's samples and fit.

The detectors run at the plant's rate on a handful of channels; in NumPy their per-call
overhead (a few microseconds per array operation) would cost as much as a PID step, so the
arithmetic lives here and the classes keep only the events (rare) in Python. Each kernel
does the arithmetic of the Python code it replaced, in the same order where the results
must stay bit-identical (the rules, margins and detectors; tests hold them equal to the
Python paths); the sea-state fit's misfit is the same up to rounding (see
:func:`seastate_misfit_packed`).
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


@njit(cache=True)
def ramp_glr(t, d, ring, head, mu, a, sigma2, out):
    """One sample of the two-reference ramp GLR (see posmoor.supervision.voting.RampGLR).

    ``ring`` (N, 3) holds rows [t, d_north, d_east] (NaN: empty), ``head[0]`` the index of
    the newest row, ``mu`` (3,) [have, mu_north, mu_east] the pre-window mean of the
    difference (the first full window's mean, then an exponential mean of the rows leaving
    the window with weight ``mu_weight`` = ``out[4]`` on entry). ``out`` gets [g, t0,
    s_north, s_east]: the largest statistic over the onsets in the window, its onset and the
    slope estimate there. [-, s, m/s, m/s]
    """
    n = ring.shape[0]
    k = (int(head[0]) + 1) % n
    if math.isfinite(ring[k, 0]):  # the oldest row leaves the window
        if mu[0] == 0.0:
            s0 = 0.0
            s1 = 0.0
            for i in range(n):
                s0 += ring[i, 1]
                s1 += ring[i, 2]
            mu[0], mu[1], mu[2] = 1.0, s0 / n, s1 / n
        else:
            mu[1] += a * (ring[k, 1] - mu[1])
            mu[2] += a * (ring[k, 2] - mu[2])
    ring[k, 0], ring[k, 1], ring[k, 2] = t, d[0], d[1]
    head[0] = k
    out[0], out[1], out[2], out[3] = 0.0, np.nan, 0.0, 0.0
    if mu[0] == 0.0:
        return
    # onsets from the newest row backwards, with running sums over the rows after it
    # (times relative to t): A = sum r, B = sum tau r, C = count, D = sum tau, E = sum tau^2
    A0 = 0.0
    A1 = 0.0
    B0 = 0.0
    B1 = 0.0
    C = 0.0
    D = 0.0
    E = 0.0
    for m in range(n):
        j = (k - m) % n
        tj = ring[j, 0] - t
        if C >= 2.0:
            Q = E - 2.0 * tj * D + tj * tj * C
            if Q > 0.0:
                S0 = B0 - tj * A0
                S1 = B1 - tj * A1
                g = (S0 * S0 + S1 * S1) / (sigma2 * Q)
                if g > out[0]:
                    out[0], out[1], out[2], out[3] = g, ring[j, 0], S0 / Q, S1 / Q
        r0 = ring[j, 1] - mu[1]
        r1 = ring[j, 2] - mu[2]
        A0 += r0
        A1 += r1
        B0 += tj * r0
        B1 += tj * r1
        C += 1.0
        D += tj
        E += tj * tj


@njit(cache=True)
def _compensate(y0, y1, t_valid, t, have_p, pn, pe, hist, head, out, i):
    """``out[i] = y + p(t) - p(t_valid)``: a late fix moved to the present with the
    observer's predicted motion, p interpolated (as numpy.interp) in the ring ``hist`` of
    rows [t, p_north, p_east]; unchanged without a prediction covering ``t_valid``."""
    out[i, 0], out[i, 1] = y0, y1
    if not have_p or t - t_valid <= 1e-9:
        return
    nh = hist.shape[0]
    k = int(head[0])
    # oldest finite row: the ring fills in order, so its finite rows follow one another
    first = -1
    cnt = 0
    for m in range(nh):
        j = (k + 1 + m) % nh
        if math.isfinite(hist[j, 0]):
            if first < 0:
                first = m
            cnt += 1
    if cnt < 2 or t_valid < hist[(k + 1 + first) % nh, 0]:
        return
    a = (k + 1 + first) % nh
    for m in range(first, nh - 1):
        a = (k + 1 + m) % nh
        b = (a + 1) % nh
        if hist[b, 0] > t_valid or b == k:
            if t_valid >= hist[b, 0]:  # at or past the newest row
                out[i, 0] = y0 + pn - hist[b, 1]
                out[i, 1] = y1 + pe - hist[b, 2]
                return
            dx = hist[b, 0] - hist[a, 0]
            v0 = (hist[b, 1] - hist[a, 1]) / dx * (t_valid - hist[a, 0]) + hist[a, 1]
            v1 = (hist[b, 2] - hist[a, 2]) / dx * (t_valid - hist[a, 0]) + hist[a, 2]
            out[i, 0] = y0 + pn - v0
            out[i, 1] = y1 + pe - v1
            return


#: Order of the voter block's state arrays in its packed buffer (voter_update's ``so``).
VOTER_STATE = (
    "g_plus", "g_minus", "last", "changed_at", "consistent_since", "weights", "hist", "head",
    "t_seen", "vals", "glr_ring", "glr_head", "glr_mu", "glr_out", "iso_hist", "iso_head",
    "fused", "stat", "innov",
)  # fmt: skip
#: voter_update's ``par``: [median, prediction std, freeze time, readmit time, max abs,
#: CUSUM k, CUSUM h, GLR on, GLR baseline weight, GLR sigma^2, late gain]
#: voter_update's ``io`` (offsets in the bus buffer): [eta_hat, eta_wf_hat, y_position,
#: references_valid, reference_weights, references_disagree, then n sources, n times of
#: validity (-1: none)]


@njit(cache=True)
def _view(buf, so, j):
    return buf[so[j] : so[j + 1]]


@njit(cache=True)
def voter_update(t, bus, io, buf, so, accepted, before, code, sigma, inv_var, jump_gate, lat, par):
    """One update of the position voter block (PositionVoterBlock), read from and written to
    the bus buffer ``bus`` at the offsets ``io``, its state packed in ``buf`` (VOTER_STATE at
    offsets ``so``): the observer's prediction into its history, each reference's new fix
    (latency compensated), the vote (vote_step), the two-reference ramp GLR (ramp_glr) on a
    sample with both fixes, and the outputs (``y_position``: the primary's fix with the voted
    north and east). Returns bit flags: 1 the GLR statistic has reached its threshold
    (``glr_out[4]``), 2 an event code is set, 4 two references were in use."""
    n = sigma.size
    g_plus = _view(buf, so, 0).reshape((n, 2))
    g_minus = _view(buf, so, 1).reshape((n, 2))
    last = _view(buf, so, 2).reshape((n, 2))
    changed_at = _view(buf, so, 3)
    consistent_since = _view(buf, so, 4)
    weights = _view(buf, so, 5)
    hist = _view(buf, so, 6).reshape((-1, 3))
    head = _view(buf, so, 7)
    t_seen = _view(buf, so, 8)
    vals = _view(buf, so, 9).reshape((n, 2))
    glr_ring = _view(buf, so, 10).reshape((-1, 3))
    glr_head = _view(buf, so, 11)
    glr_mu = _view(buf, so, 12)
    glr_out = _view(buf, so, 13)
    iso_hist = _view(buf, so, 14).reshape((-1, 7))
    iso_head = _view(buf, so, 15)
    fused = _view(buf, so, 16)
    stat = _view(buf, so, 17)
    innov = _view(buf, so, 18)
    eh = io[0]
    ew = io[1]
    pn = bus[eh] + bus[ew]
    pe = bus[eh + 1] + bus[ew + 1]
    have_p = math.isfinite(pn) and math.isfinite(pe)
    if have_p:
        kk = (int(head[0]) + 1) % hist.shape[0]
        head[0] = kk
        hist[kk, 0], hist[kk, 1], hist[kk, 2] = t, pn, pe
    for i in range(n):
        y0 = bus[io[6 + i]]
        y1 = bus[io[6 + i] + 1]
        vals[i, 0] = np.nan
        vals[i, 1] = np.nan
        if io[6 + n + i] < 0:
            if math.isfinite(y0) and math.isfinite(y1):
                _compensate(y0, y1, t - lat[i], t, have_p, pn, pe, hist, head, vals, i)
            continue
        tv = bus[io[6 + n + i]]
        if math.isfinite(tv) and tv != t_seen[i]:
            t_seen[i] = tv
            _compensate(y0, y1, tv, t, have_p, pn, pe, hist, head, vals, i)
    any_acc = False
    for i in range(n):
        before[i] = accepted[i]
        any_acc = any_acc or accepted[i]
    use_p = have_p and n > 2 and not any_acc
    pred = np.empty(2)
    pred[0], pred[1] = pn, pe
    vote_step(
        t, vals, use_p, pred, sigma, inv_var, par[0] != 0.0, par[1], jump_gate, par[2],
        par[3], par[4], par[5], par[6], last, changed_at, accepted, consistent_since, g_plus,
        g_minus, fused, weights, code, stat, innov,
    )  # fmt: skip
    yo = io[2]
    p0 = io[6]
    for c in range(6):
        bus[yo + c] = bus[p0 + c]
    # only late fixes in use: their innovation y - p(t_valid) reaches the observer a latency
    # late; scaled by the late gain so that the delayed injection loop stays stable
    gain = par[10]
    late = have_p and gain != 1.0
    for i in range(n):
        if weights[i] > 0.0 and io[6 + n + i] < 0 and lat[i] <= 0.0:
            late = False
    if late and math.isfinite(fused[0]):
        fused[0] = pn + gain * (fused[0] - pn)
        fused[1] = pe + gain * (fused[1] - pe)
    bus[yo], bus[yo + 1] = fused[0], fused[1]
    alarm = False
    if par[7] != 0.0:
        r = (int(iso_head[0]) + 1) % iso_hist.shape[0]
        iso_head[0] = r
        iso_hist[r, 0] = t
        iso_hist[r, 1], iso_hist[r, 2] = vals[0, 0], vals[0, 1]
        iso_hist[r, 3], iso_hist[r, 4] = vals[1, 0], vals[1, 1]
        iso_hist[r, 5], iso_hist[r, 6] = bus[ew], bus[ew + 1]
        both = accepted[0] and accepted[1] and before[0] and before[1]
        fin = True
        for c in range(2):
            fin = fin and math.isfinite(vals[0, c]) and math.isfinite(vals[1, c])
        if both and fin:
            d = np.empty(2)
            d[0] = vals[0, 0] - vals[1, 0]
            d[1] = vals[0, 1] - vals[1, 1]
            ramp_glr(t, d, glr_ring, glr_head, glr_mu, par[8], par[9], glr_out)
            alarm = glr_out[0] >= glr_out[4]
    na = 0.0
    nb = 0
    flags = 1 if alarm else 0
    for i in range(n):
        na += 1.0 if accepted[i] else 0.0
        nb += 1 if before[i] else 0
        bus[io[4] + i] = weights[i]
        if code[i] != NONE:
            flags |= 2
    bus[io[3]] = na
    return flags | (4 if nb == 2 else 0)


# -- sea-state fit (SeaStateEstimator.fit): the misfit on packed Hermitian products and a
# compiled Nelder-Mead (issue 13 benchmark) ---------------------------------------------------


@njit(cache=True)
def dnv_gamma_unit(hs, tp):
    """:func:`posmoor.environment.spectra.dnv_gamma` compiled (the same formula). [-]"""
    k = tp / math.sqrt(hs)
    if k <= 3.6:
        return 5.0
    if k < 5.0:
        return math.exp(5.75 - 1.15 * k)
    return 1.0


@njit(cache=True)
def seastate_misfit_packed(tp, gamma, beta, wu, inv, Kw, Cp, Wp, Pp, mult, norm, S, G):
    """Best Hs^2 and relative misfit of the window-consistent model, on packed products.

    The window-consistent model of ``SeaStateEstimator._model`` (``G_fij = sum_m K_m
    S_1(wf_fm) C_fmij(beta)``, C linear on the periodic heading grid), ``a = max(Re<G W,
    P W> / |G W|^2, 0)`` and the misfit ``|P W - a G W|^2 / norm``, computed with two
    savings that leave it the same up to rounding:

    * ``S_1`` is evaluated once per distinct frequency ``wu`` (``wf_fm = wu[inv[f, m]]``:
      the smoothing offsets are quarter bins, so the 25 offsets of neighbouring bins
      coincide: 185 frequencies replace ``nf * nm`` = 1025 with the default segment);
    * the products ``conj(H_i) H_j`` are Hermitian (so are the measured cross-spectra), so
      only the real diagonal and the real and imaginary parts of the upper triangle are
      kept: ``Cp[b, f, m, p]``, ``p`` over the packed entries, each counted ``mult[p]``
      times (1 on the diagonal, 2 above it) in the sums.

    ``Wp``, ``Pp`` are the weights and the weighted measured spectra packed the same way;
    ``S`` (len(wu)) and ``G`` (nf, np) are scratch.
    """
    nb, nf, nm, q = Cp.shape
    x = (beta % (2.0 * math.pi)) / (2.0 * math.pi) * nb
    j0 = int(math.floor(x)) % nb
    j1 = (j0 + 1) % nb
    u = x - math.floor(x)
    for k in range(wu.size):
        S[k] = jonswap_unit(wu[k], tp, gamma)
    w0 = 1.0 - u
    gg = 0.0
    gp = 0.0
    for f in range(nf):
        for p in range(q):
            G[f, p] = 0.0
        for m in range(nm):
            s = Kw[m] * S[inv[f, m]]
            s0, s1 = s * w0, s * u
            for p in range(q):
                G[f, p] += s0 * Cp[j0, f, m, p] + s1 * Cp[j1, f, m, p]
        for p in range(q):
            g = G[f, p] * Wp[p]
            G[f, p] = g
            gg += mult[p] * g * g
            gp += mult[p] * g * Pp[f, p]
    a = max(gp / gg, 0.0) if gg > 0.0 else 0.0
    r = 0.0
    for f in range(nf):
        for p in range(q):
            d = Pp[f, p] - a * G[f, p]
            r += mult[p] * d * d
    return a, r / norm


@njit(cache=True)
def _fit_objective(tp, beta, hs_g, gamma_fix, tp_min, tp_max, wu, inv, Kw, Cp, Wp, Pp, mult,
                   norm, S, G):  # fmt: skip
    """The fit's objective: the misfit at (Tp, relative heading), gamma fixed or DNV's from
    (hs_g, Tp); 1e3 outside [tp_min, tp_max]."""
    if not tp_min <= tp <= tp_max:
        return 1e3
    g = gamma_fix if math.isfinite(gamma_fix) else dnv_gamma_unit(max(hs_g, 0.1), tp)
    return seastate_misfit_packed(tp, g, beta, wu, inv, Kw, Cp, Wp, Pp, mult, norm, S, G)[1]


@njit(cache=True)
def _sort_simplex(sim, fsim):
    # stable insertion sort by value (three vertices)
    n = fsim.size
    for i in range(1, n):
        f = fsim[i]
        x0, x1 = sim[i, 0], sim[i, 1]
        j = i - 1
        while j >= 0 and f < fsim[j]:
            fsim[j + 1] = fsim[j]
            sim[j + 1, 0], sim[j + 1, 1] = sim[j, 0], sim[j, 1]
            j -= 1
        fsim[j + 1] = f
        sim[j + 1, 0], sim[j + 1, 1] = x0, x1


@njit(cache=True)
def seastate_nelder_mead(sim0, hs_g, gamma_fix, tp_min, tp_max, xatol, fatol, max_eval, wu,
                         inv, Kw, Cp, Wp, Pp, mult, norm, out):  # fmt: skip
    """Nelder-Mead over (Tp, relative heading) of the sea-state fit, compiled.

    The simplex method of Nelder and Mead (1965) with the standard coefficients (reflection
    1, expansion 2, contraction 1/2, shrink 1/2) in the order of operations, acceptance
    tests, stopping test (every vertex within ``xatol`` of the best and every value within
    ``fatol``) and evaluation budget (``max_eval`` evaluations and iterations, 200 per
    parameter) of ``scipy.optimize.minimize(method="Nelder-Mead")`` from an initial simplex,
    which it replaces here: written out because the fit runs inside the simulation and
    SciPy's iteration costs more Python time than the compiled misfit it calls (a test
    holds the two equal). ``sim0`` (3, 2) is the initial simplex; ``out`` gets [Tp, beta,
    misfit, evaluations].
    """
    sim = sim0.copy()
    fsim = np.full(3, np.inf)
    S = np.empty(wu.size)
    G = np.empty((Pp.shape[0], Pp.shape[1]))
    nfev = 0
    for k in range(3):
        if nfev >= max_eval:
            break
        nfev += 1
        fsim[k] = _fit_objective(sim[k, 0], sim[k, 1], hs_g, gamma_fix, tp_min, tp_max, wu,
                                 inv, Kw, Cp, Wp, Pp, mult, norm, S, G)  # fmt: skip
    _sort_simplex(sim, fsim)
    it = 1
    xr = np.empty(2)
    xt = np.empty(2)
    while nfev < max_eval and it < max_eval:
        dx = 0.0
        df = 0.0
        for j in range(1, 3):
            df = max(df, abs(fsim[0] - fsim[j]))
            for c in range(2):
                dx = max(dx, abs(sim[j, c] - sim[0, c]))
        if dx <= xatol and df <= fatol:
            break
        xb0 = (sim[0, 0] + sim[1, 0]) / 2.0
        xb1 = (sim[0, 1] + sim[1, 1]) / 2.0
        w0, w1 = sim[2, 0], sim[2, 1]
        # one iteration; a budget run out part-way ends it (the vertices as they are)
        while True:
            xr[0], xr[1] = 2.0 * xb0 - w0, 2.0 * xb1 - w1
            if nfev >= max_eval:
                break
            nfev += 1
            fxr = _fit_objective(xr[0], xr[1], hs_g, gamma_fix, tp_min, tp_max, wu, inv, Kw,
                                 Cp, Wp, Pp, mult, norm, S, G)  # fmt: skip
            shrink = False
            if fxr < fsim[0]:
                xt[0], xt[1] = 3.0 * xb0 - 2.0 * w0, 3.0 * xb1 - 2.0 * w1  # expansion
                if nfev >= max_eval:
                    break
                nfev += 1
                fxe = _fit_objective(xt[0], xt[1], hs_g, gamma_fix, tp_min, tp_max, wu, inv,
                                     Kw, Cp, Wp, Pp, mult, norm, S, G)  # fmt: skip
                if fxe < fxr:
                    sim[2, 0], sim[2, 1], fsim[2] = xt[0], xt[1], fxe
                else:
                    sim[2, 0], sim[2, 1], fsim[2] = xr[0], xr[1], fxr
            elif fxr < fsim[1]:
                sim[2, 0], sim[2, 1], fsim[2] = xr[0], xr[1], fxr
            else:
                if fxr < fsim[2]:  # outside contraction
                    xt[0], xt[1] = 1.5 * xb0 - 0.5 * w0, 1.5 * xb1 - 0.5 * w1
                else:  # inside contraction
                    xt[0], xt[1] = 0.5 * xb0 + 0.5 * w0, 0.5 * xb1 + 0.5 * w1
                if nfev >= max_eval:
                    break
                nfev += 1
                fxc = _fit_objective(xt[0], xt[1], hs_g, gamma_fix, tp_min, tp_max, wu, inv,
                                     Kw, Cp, Wp, Pp, mult, norm, S, G)  # fmt: skip
                if fxr < fsim[2]:
                    ok = fxc <= fxr
                else:
                    ok = fxc < fsim[2]
                if ok:
                    sim[2, 0], sim[2, 1], fsim[2] = xt[0], xt[1], fxc
                else:
                    shrink = True
            if shrink:
                stop = False
                for j in range(1, 3):
                    sim[j, 0] = sim[0, 0] + 0.5 * (sim[j, 0] - sim[0, 0])
                    sim[j, 1] = sim[0, 1] + 0.5 * (sim[j, 1] - sim[0, 1])
                    if nfev >= max_eval:
                        stop = True
                        break
                    nfev += 1
                    fsim[j] = _fit_objective(sim[j, 0], sim[j, 1], hs_g, gamma_fix, tp_min,
                                             tp_max, wu, inv, Kw, Cp, Wp, Pp, mult, norm, S,
                                             G)  # fmt: skip
                if stop:
                    break
            it += 1
            break
        _sort_simplex(sim, fsim)
    out[0], out[1] = sim[0, 0], sim[0, 1]
    out[2] = min(fsim[0], min(fsim[1], fsim[2]))
    out[3] = nfev


# -- the supervisor's rules and the load-cell blocks on the bus (issue 13 benchmark) ----------

#: supervisor_rules' ``rules`` columns: [bus offset of the signal, comparison (0 ">",
#: 1 ">=", 2 "<", 3 "<="), threshold, hysteresis, mode flag, immediate (1/0), release time
#: (the rule's off-delay [s], 0: none)]
RULE_OPS = {">": 0, ">=": 1, "<": 2, "<=": 3}


@njit(cache=True)
def supervisor_rules(
    t, bus, rules, engaged, release_since, scratch, mode, t_switch, dwell, default_flag
):
    """The supervisor's rules on the bus buffer, and whether a switch is due.

    Each rule's state machine of ``posmoor.supervision.supervisor._RuleState.update`` on its
    signal ``bus[rules[r, 0]]`` (NaN keeps the state; engage on the comparison with the
    threshold, release beyond the hysteresis band once that has held for the rule's release
    time, tracked in ``release_since``: NaN while it does not hold), the requested mode (the
    highest flag among the engaged rules, ``default_flag`` when none) and the switch test of
    ``Supervisor.step`` (dwell time passed since ``t_switch[0]``, or an immediate rule
    escalating). Returns 0 when no switch happens: the rules' new states are then committed
    into ``engaged`` (1/0). Returns 1 when a switch is due, with nothing committed (the new
    states are in ``scratch``, columns 0 engaged, 1 release_since): the caller runs
    ``Supervisor.step`` for it, which makes the same decision and logs it.
    """
    best = -1.0
    best_i = -1
    imm = False
    for r in range(rules.shape[0]):
        x = bus[int(rules[r, 0])]
        e = engaged[r] != 0.0
        since = release_since[r]
        if math.isfinite(x):
            op = int(rules[r, 1])
            th = rules[r, 2]
            h = rules[r, 3]
            if not e:
                if op == 0:
                    e = x > th
                elif op == 1:
                    e = x >= th
                elif op == 2:
                    e = x < th
                else:
                    e = x <= th
            else:
                if op == 0:
                    hold = x > th - h if h > 0.0 else x > th
                elif op == 1:
                    hold = x > th - h if h > 0.0 else x >= th
                elif op == 2:
                    hold = x < th + h if h > 0.0 else x < th
                else:
                    hold = x < th + h if h > 0.0 else x <= th
                rt = rules[r, 6]
                if hold or rt <= 0.0:  # _RuleState.update's off-delay, step for step
                    e = hold
                    since = math.nan
                elif not math.isfinite(since):
                    since = t
                elif t - since >= rt - 1e-9:
                    e = False
                    since = math.nan
        scratch[r, 0] = 1.0 if e else 0.0
        scratch[r, 1] = since
        if e:
            rk = rules[r, 4]
            if rk > best:
                best, best_i, imm = rk, r, rules[r, 5] != 0.0
            elif rk == best and rules[r, 5] != 0.0:
                imm = True
    target = default_flag if best_i < 0 else best
    if target != mode[0]:
        dwell_ok = t - t_switch[0] >= dwell - 1e-9
        if dwell_ok or (imm and target > mode[0]):
            return 1
    for r in range(rules.shape[0]):
        engaged[r] = scratch[r, 0]
        release_since[r] = scratch[r, 1]
    return 0


@njit(cache=True)
def tension_margins_step(y, mbl, inv_mbl, bus, io):
    """The tension-margins block on the bus buffer: ``bus[io[0]]`` = the largest reading,
    ``bus[io[1]]`` = the smallest margin ``1 - max(T / MBL)`` when every reading is finite,
    else over the finite ones ``min((MBL - T) / MBL)`` (nothing written without any), the
    arithmetic of ``posmoor.supervision.blocks.TensionMargins`` before it was compiled."""
    n = y.size
    all_ok = True
    for i in range(n):
        if not math.isfinite(y[i]):
            all_ok = False
            break
    if all_ok:
        t_max = y[0]
        r_max = y[0] * inv_mbl[0]
        for i in range(1, n):
            t_max = max(t_max, y[i])
            r_max = max(r_max, y[i] * inv_mbl[i])
        bus[io[0]] = t_max
        bus[io[1]] = 1.0 - r_max
        return
    have = False
    t_max = 0.0
    m_min = 0.0
    for i in range(n):
        if math.isfinite(y[i]):
            m = (mbl[i] - y[i]) / mbl[i]
            if not have:
                t_max, m_min, have = y[i], m, True
            else:
                t_max = max(t_max, y[i])
                m_min = min(m_min, m)
    if have:
        bus[io[0]] = t_max
        bus[io[1]] = m_min


@njit(cache=True)
def seastate_sample(y, last, used, dofs, buf, psi, zeta, i):
    """One sample of the sea-state block (SeaStateBlock.update): the last finite fix of each
    DOF in ``used`` (the fitted DOFs and the heading, 5) kept in ``last``; once each has one,
    row ``i`` of the window gets ``last[dofs]``, the heading ``last[5]`` and no radar
    elevation (NaN). Returns False (nothing written) while a DOF has never had a fix."""
    complete = True
    for k in range(used.size):
        d = used[k]
        v = y[d]
        if math.isfinite(v):
            last[d] = v
        elif not math.isfinite(last[d]):
            complete = False
    if not complete:
        return False
    for c in range(dofs.size):
        buf[i, c] = last[dofs[c]]
    psi[i] = last[5]
    zeta[i] = np.nan
    return True
