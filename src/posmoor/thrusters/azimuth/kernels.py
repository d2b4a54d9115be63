"""Compiled kernels of the thruster bank: shaft dynamics with a local speed controller
(Smogeli et al. 2005, thesis eq. 2.28-2.29) and the rate-limited azimuth servo."""

from __future__ import annotations

import math

import numpy as np
from numba import njit
from numpy.typing import NDArray

from posmoor.thrusters.azimuth.angles import TWO_PI

Array = NDArray[np.float64]


# Column layout of the packed parameter array handed to the numba kernels; the last five
# are products of the others, formed once (``_derived_params``) instead of in every substep.
_P_D, _P_KTF, _P_KTR, _P_KQF, _P_KQR, _P_IS, _P_TM, _P_KF = range(8)
_P_NMAX, _P_PMAX, _P_QMAX, _P_RHO, _P_KP, _P_KI, _P_TFWD, _P_TREV, _P_WR = range(8, 17)
_P_CTF, _P_CTR, _P_CQF, _P_CQR, _P_CF = range(17, 22)  # KT rho D^4, KQ rho D^5, 2 pi k_f
_N_PARAMS = 22


@njit(cache=True)
def _derived_params(p: Array) -> None:
    """Fill the product columns of ``p`` (r, _N_PARAMS) in place, in the order of operations
    of eq. 2.29a-b as written (kt rho D^4 n|n|), so that results do not change."""
    for i in range(p.shape[0]):
        d, rho = p[i, _P_D], p[i, _P_RHO]
        p[i, _P_CTF] = p[i, _P_KTF] * rho * d**4
        p[i, _P_CTR] = p[i, _P_KTR] * rho * d**4
        p[i, _P_CQF] = p[i, _P_KQF] * rho * d**5
        p[i, _P_CQR] = p[i, _P_KQR] * rho * d**5
        p[i, _P_CF] = p[i, _P_KF] * TWO_PI


@njit(cache=True)
def _shaft_loads(n: float, p: Array) -> tuple[float, float, float]:
    """Propeller thrust T_a, load torque Q_a and friction Q_f at shaft speed n [rev/s].

    Thesis eq. 2.29a-b with the coefficient set chosen by the sign of n, so T_a and Q_a keep
    the sign of n (and P_a = 2 pi n Q_a >= 0 both ways); Q_f = k_f 2 pi n.
    """
    nn = abs(n) * n
    if n >= 0.0:
        return p[_P_CTF] * nn, p[_P_CQF] * nn, p[_P_CF] * n
    return p[_P_CTR] * nn, p[_P_CQR] * nn, p[_P_CF] * n


@njit(cache=True)
def _shaft_rhs(qm: float, n: float, qc: float, p: Array) -> tuple[float, float]:
    """Thesis eq. 2.28a-b with omega = 2 pi n: Q_m' = (Q_c - Q_m)/T_m, 2 pi I_s n' = ..."""
    nn = abs(n) * n
    qa = p[_P_CQF] * nn if n >= 0.0 else p[_P_CQR] * nn
    return (qc - qm) / p[_P_TM], (qm - qa - p[_P_CF] * n) / (TWO_PI * p[_P_IS])


@njit(cache=True)
def _torque_limit(n: float, p: Array) -> float:
    """Motor torque limit: the smaller of Q_max and P_max / |omega|. [N m]"""
    w = TWO_PI * abs(n)
    if w * p[_P_QMAX] > p[_P_PMAX]:
        return p[_P_PMAX] / w
    return p[_P_QMAX]


@njit(cache=True)
def _integrate_shafts(
    qm: Array,
    n: Array,
    xi: Array,
    nd: Array,
    cmd: Array,
    thrust_mode: bool,
    tripped: NDArray[np.bool_],
    p: Array,
    dt: float,
    nsub: int,
    qc_out: Array,
) -> None:
    """Advance every shaft by ``dt`` in ``nsub`` RK4 substeps, in place.

    In thrust mode the local speed controller runs once per substep (a digital controller
    at the substep rate, zero-order hold on Q_c):

    * n_ref = sign(T) sqrt(|T| / (KT rho D^4)) (eq. 2.29a inverted), limited to n_max;
    * a first-order speed ramp n_d' = omega_r (n_ref - n_d), as drives have, so that a large
      step does not wind the integrator up while the motor is torque-limited;
    * Q_c = Q_a(n_d) + Q_f(n_d) + 2 pi I_s n_d' + K_p (n_d - n) + x_i: feed-forward of the load
      torque and of the ramp's acceleration, plus PI on the speed error;
    * saturation at min(Q_max, P_max / |omega|), conditional integration as anti-windup.

    In torque mode ``cmd`` is Q_c itself. A ``tripped`` drive gives Q_c = 0 (the shaft runs
    down against its load). The command is held over ``dt``, so n_ref and the ramp's decay
    factor are formed once per call.
    """
    h = dt / nsub
    r = qm.shape[0]
    n_ref = np.zeros(r)
    decay = np.empty(r)
    for i in range(r):
        pi_ = p[i]
        decay[i] = math.exp(-pi_[_P_WR] * h)
        if thrust_mode and not tripped[i]:
            t_cmd = min(max(cmd[i], -pi_[_P_TREV]), pi_[_P_TFWD])
            fwd = t_cmd >= 0.0
            kt = pi_[_P_KTF] if fwd else pi_[_P_KTR]
            if kt > 0.0:
                ct = pi_[_P_CTF] if fwd else pi_[_P_CTR]
                n_ref[i] = math.copysign(math.sqrt(abs(t_cmd) / ct), t_cmd)
            n_ref[i] = min(max(n_ref[i], -pi_[_P_NMAX]), pi_[_P_NMAX])
    # substeps outside, thrusters inside: the r shafts are independent chains that the CPU
    # can overlap, where one shaft's RK4 stages wait on each other
    for _ in range(nsub):
        for i in range(r):
            pi_ = p[i]
            if tripped[i]:
                qc = 0.0
                xi[i] = 0.0
                nd[i] = n[i]
            elif thrust_mode:
                # exact discretisation of the ramp over the substep
                nd_new = n_ref[i] + (nd[i] - n_ref[i]) * decay[i]
                nd_dot = (nd_new - nd[i]) / h
                nd[i] = nd_new
                _, qa_ref, qf_ref = _shaft_loads(nd_new, pi_)
                err = nd_new - n[i]
                q_unsat = qa_ref + qf_ref + TWO_PI * pi_[_P_IS] * nd_dot + pi_[_P_KP] * err + xi[i]
                q_lim = _torque_limit(n[i], pi_)
                qc = min(max(q_unsat, -q_lim), q_lim)
                # integrate unless saturated in the direction the error pushes (anti-windup)
                if qc == q_unsat or err * (q_unsat - qc) < 0.0:
                    xi[i] += pi_[_P_KI] * err * h
            else:
                qc = cmd[i]
            q0, n0 = qm[i], n[i]
            k1q, k1n = _shaft_rhs(q0, n0, qc, pi_)
            k2q, k2n = _shaft_rhs(q0 + 0.5 * h * k1q, n0 + 0.5 * h * k1n, qc, pi_)
            k3q, k3n = _shaft_rhs(q0 + 0.5 * h * k2q, n0 + 0.5 * h * k2n, qc, pi_)
            k4q, k4n = _shaft_rhs(q0 + h * k3q, n0 + h * k3n, qc, pi_)
            qm[i] = q0 + h / 6.0 * (k1q + 2.0 * k2q + 2.0 * k3q + k4q)
            n[i] = n0 + h / 6.0 * (k1n + 2.0 * k2n + 2.0 * k3n + k4n)
            qc_out[i] = qc
            if not thrust_mode:
                nd[i] = n[i]


@njit(cache=True)
def _outputs(n: Array, qm: Array, alpha: Array, p: Array, thrust_factor: Array) -> Array:
    """Rows T_a (times the thrust factor), alpha, n, Q_m, Q_a, P_a = 2 pi n Q_a and
    2 pi n Q_m for every thruster (eq. 2.28e, 2.29), in one fresh array."""
    out = np.empty((7, n.shape[0]))
    for i in range(n.shape[0]):
        t_a, q_a, _ = _shaft_loads(n[i], p[i])
        out[0, i] = t_a * thrust_factor[i]
        out[1, i] = alpha[i]
        out[2, i] = n[i]
        out[3, i] = qm[i]
        out[4, i] = q_a
        out[5, i] = TWO_PI * n[i] * q_a
        out[6, i] = TWO_PI * n[i] * qm[i]
    return out


@njit(cache=True)
def _arc_hits_sector(a0: float, length: float, s0: float, s_len: float) -> bool:
    """True if the arc a0 -> a0 + length (positive sense) overlaps the open sector.

    Overlaps thinner than 1e-9 rad are rounding, not entry: a thruster resting on a sector's
    edge (the servo stops there) must still be free to turn away from it.
    """
    eps = 1e-9
    if length <= eps:
        return False
    return ((s0 - a0) % TWO_PI) < length - eps or ((a0 - s0) % TWO_PI) < s_len - eps


@njit(cache=True)
def slew_azimuths(
    alpha: Array,
    target: Array,
    rate: Array,
    dt: float,
    sectors: Array,
    nsec: Array,
) -> None:
    """Rate-limited azimuth servo that never crosses a forbidden sector, in place.

    The servo's own loop is far faster than its slew limit, so it is modelled as a tracker
    that moves by at most rate * dt per step. Of the two ways round it takes the shorter one
    that crosses no sector (the long way if the short one is blocked); a target inside a
    sector is replaced by the nearer edge of that sector.
    """
    for i in range(alpha.shape[0]):
        tgt = target[i]
        for k in range(nsec[i]):
            s0, s_len = sectors[i, k, 0], sectors[i, k, 1]
            off = (tgt - s0) % TWO_PI
            if 0.0 < off < s_len:
                tgt = s0 if off < 0.5 * s_len else s0 + s_len
        d_pos = (tgt - alpha[i]) % TWO_PI
        if d_pos == 0.0:
            continue
        d_neg = TWO_PI - d_pos
        pos_ok = True
        neg_ok = True
        for k in range(nsec[i]):
            s0, s_len = sectors[i, k, 0], sectors[i, k, 1]
            if _arc_hits_sector(alpha[i], d_pos, s0, s_len):
                pos_ok = False
            if _arc_hits_sector(tgt, d_neg, s0, s_len):
                neg_ok = False
        if pos_ok and (d_pos <= d_neg or not neg_ok):
            move = min(d_pos, rate[i] * dt)
        elif neg_ok:
            move = -min(d_neg, rate[i] * dt)
        else:
            move = 0.0  # target in a region cut off by sectors on both sides: hold
        a = alpha[i] + move
        alpha[i] = (a + math.pi) % TWO_PI - math.pi


@njit(cache=True)
def _advance_bank(
    qm: Array,
    n: Array,
    xi: Array,
    nd: Array,
    cmd: Array,
    thrust_mode: bool,
    tripped: NDArray[np.bool_],
    p: Array,
    dt: float,
    nsub: int,
    qc_out: Array,
    alpha: Array,
    alpha_cmd: Array,
    rate: Array,
    frozen: NDArray[np.bool_],
    sectors: Array,
    nsec: NDArray[np.int64],
    thrust_factor: Array,
) -> Array:
    """One bank step in one compiled call: shafts (``_integrate_shafts``), servos
    (``slew_azimuths``, a frozen azimuth at rate 0), then the packed ``_outputs``."""
    _integrate_shafts(qm, n, xi, nd, cmd, thrust_mode, tripped, p, dt, nsub, qc_out)
    rate_now = np.empty(rate.shape[0])
    for i in range(rate.shape[0]):
        rate_now[i] = 0.0 if frozen[i] else rate[i]
    slew_azimuths(alpha, alpha_cmd, rate_now, dt, sectors, nsec)
    return _outputs(n, qm, alpha, p, thrust_factor)
