"""Control plant model (thesis section 2.4.8, eq. 2.33-2.37) and the nonlinear passive observer
of Fossen and Strand (1999) (thesis section 3.3, eq. 3.1, 3.14-3.16 with errata 17).

Observer state ``x`` (30,) = [xi (12), eta_hat (6), b_hat (6), nu_hat (6)]: xi = [xi_1, xi_2]
is the wave-filter state with the wave-frequency position estimate ``eta_wf_hat = xi_2``
(C_w = [0 I], eq. 2.35b).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit
from numpy.typing import NDArray

from posmoor.constants import DOF_NAMES
from posmoor.vessel.kinematics import J6, Jpsi, rzyx_entries

Array = NDArray[np.float64]
N_STATE = 30
S_XI, S_ETA, S_B, S_NU = slice(0, 12), slice(12, 18), slice(18, 24), slice(24, 30)


@dataclass(frozen=True)
class ControlPlantModel:
    """``M nu_dot = -D nu - G_hs eta - J_psi^T G_mo eta + J_psi^T b + tau`` (thesis eq. 2.36b).

    The restoring is split as in the plant (thesis eq. 2.22, 2.32): hydrostatics ``G_hs eta``
    in body axes, the linear mooring ``J_psi^T(psi) G_mo eta`` and the earth-fixed bias
    ``J_psi^T(psi) b`` rotated by yaw. For the small roll and pitch of a moored rig this is
    the thesis's ``J^T(Theta) G eta`` with ``G = G_hs + G_mo``.

    Attributes
    ----------
    M : (6, 6) array
        M_RB + M_A. [kg, kg m, kg m^2]
    D : (6, 6) array
        D_L + D_mo (linear damping of vessel and mooring). [N s/m, N m s/rad]
    G_hs, G_mo : (6, 6) arrays
        Hydrostatic and linear mooring stiffness. [N/m, N m/rad]
    """

    M: Array
    D: Array
    G_hs: Array
    G_mo: Array

    @property
    def G(self) -> Array:
        """G_hs + G_mo. [N/m, N m/rad]"""
        return self.G_hs + self.G_mo

    @property
    def Minv(self) -> Array:
        return np.linalg.inv(self.M)

    @classmethod
    def from_plant(cls, plant) -> ControlPlantModel:
        """Model from the engine's :class:`~posmoor.simulation.engine.Plant` (exact matrices)."""
        v = plant.vessel
        mo = plant.mooring
        G_mo = mo.G_mo if mo is not None else np.zeros((6, 6))
        D_mo = mo.D_mo if mo is not None else np.zeros((6, 6))
        return cls(M=v.M_RB + v.M_A, D=v.D_L + D_mo, G_hs=np.array(v.G), G_mo=np.array(G_mo))


@dataclass(frozen=True)
class PassiveGains:
    """Diagonal gains of the passive observer (thesis eq. 3.1), per DOF.

    Attributes
    ----------
    omega_o, lam, zeta_n, omega_c : (6,) arrays
        Wave-filter peak frequency [rad/s], wave-model damping lambda [-], notch damping
        zeta_n [-], cut-off frequency [rad/s] (eq. 3.14).
    K1 : (12, 6) array
        Wave-filter injection (eq. 3.15a/b, errata 17). [-, rad/s]
    K2 : (6,) array
        Position injection (eq. 3.15c). [1/s]
    K3 : (6,) array
        Bias injection. [N/(m s), N m/(rad s)]
    K4 : (6,) array
        Velocity (force) injection. [N/m, N m/rad]
    T_b : (6,) array
        Bias time constants (eq. 2.33). [s]
    """

    omega_o: Array
    lam: Array
    zeta_n: Array
    omega_c: Array
    K1: Array
    K2: Array
    K3: Array
    K4: Array
    T_b: Array

    @property
    def Aw(self) -> Array:
        """Wave model matrix (eq. 2.35a)."""
        A = np.zeros((12, 12))
        A[:6, 6:] = np.eye(6)
        A[6:, :6] = -np.diag(self.omega_o**2)
        A[6:, 6:] = -np.diag(2 * self.lam * self.omega_o)
        return A


def tune_passive(omega_o, lam, zeta_n, omega_c, T_b, K4, K3) -> PassiveGains:
    """Gains from the tuning rules (thesis eq. 3.15 with errata 17).

    ``K1[i] = -2 (zeta_n - lambda) omega_c / omega_o``, ``K1[i+6] = 2 omega_o (zeta_n -
    lambda)``, ``K2 = omega_c``; K3, K4 and T_b are passed through (their choice is the
    passivity rule, :func:`check_passivity`). All arguments are (6,) arrays.
    """
    a = [
        np.asarray(v, dtype=float) * np.ones(6)
        for v in (omega_o, lam, zeta_n, omega_c, T_b, K4, K3)
    ]
    wo, la, zn, wc, Tb, k4, k3 = a
    K1 = np.zeros((12, 6))
    K1[:6] = np.diag(-2 * (zn - la) * wc / wo)
    K1[6:] = np.diag(2 * wo * (zn - la))
    return PassiveGains(
        omega_o=wo, lam=la, zeta_n=zn, omega_c=wc, K1=K1, K2=wc.copy(), K3=k3, K4=k4, T_b=Tb
    )


class PassivityError(ValueError):
    """Gains that break the passivity rule (thesis eq. 3.16) in one or more DOFs."""


def passivity_report(g: PassiveGains) -> list[dict]:
    """Per-DOF check of ``1/T_i < K3_i/K4_i < omega_o,i < omega_c,i`` (thesis eq. 3.16).

    Returns one dict per DOF: ``dof``, the four quantities, ``ok`` and ``reason`` (empty when
    the rule holds, else which inequality fails and by how much).
    """
    out = []
    for i, dof in enumerate(DOF_NAMES):
        inv_T = 1.0 / g.T_b[i]
        ratio = g.K3[i] / g.K4[i] if g.K4[i] > 0 else np.inf
        wo, wc = g.omega_o[i], g.omega_c[i]
        reasons = []
        if not inv_T < ratio:
            reasons.append(
                f"1/T = {inv_T:.4g} rad/s is not below K3/K4 = {ratio:.4g} rad/s "
                "(bias filter slower than the bias injection corner)"
            )
        if not ratio < wo:
            reasons.append(
                f"K3/K4 = {ratio:.4g} rad/s is not below omega_o = {wo:.4g} rad/s "
                "(bias estimation reaches into the wave band)"
            )
        if not wo < wc:
            reasons.append(f"omega_o = {wo:.4g} rad/s is not below omega_c = {wc:.4g} rad/s")
        if g.zeta_n[i] <= g.lam[i]:
            reasons.append(
                f"zeta_n = {g.zeta_n[i]:.4g} must exceed lambda = {g.lam[i]:.4g} "
                "(a notch, not a peak, eq. 3.14)"
            )
        out.append(
            {
                "dof": dof,
                "inv_T": inv_T,
                "K3_over_K4": ratio,
                "omega_o": wo,
                "omega_c": wc,
                "ok": not reasons,
                "reason": "; ".join(reasons),
            }
        )
    return out


def check_passivity(g: PassiveGains) -> None:
    """Raise :class:`PassivityError` naming every DOF that breaks thesis eq. 3.16."""
    bad = [r for r in passivity_report(g) if not r["ok"]]
    if bad:
        raise PassivityError(
            "observer gains break the passivity rule 1/T < K3/K4 < omega_o < omega_c "
            "(thesis eq. 3.16): " + " | ".join(f"{r['dof']}: {r['reason']}" for r in bad)
        )


def wrap_angle(a):
    """Angle to [-pi, pi) (yaw innovations)."""
    return (np.asarray(a) + np.pi) % (2 * np.pi) - np.pi


def innovation(x: Array, y: Array, have: Array) -> Array:
    """``y~ = y - eta_hat - xi_2`` (eq. 3.1e), yaw wrapped, zero where ``have`` is 0."""
    yt = (y - x[S_ETA] - x[6:12]) * have
    yt[5] = wrap_angle(yt[5])
    return yt


def npo_rhs(
    x: Array,
    y: Array,
    have: Array,
    tau: Array,
    g: PassiveGains,
    m: ControlPlantModel,
    Minv: Array,
    Aw: Array,
) -> Array:
    """Time derivative of the passive observer state (thesis eq. 3.1a-d).

    The measurement ``y`` (NaN-free; 0 where ``have`` is 0) is held over a sample
    (zero-order hold) and the innovation is recomputed from the state at every stage: holding
    the innovation instead would make the injection an explicit Euler step, unstable for
    ``omega_c h`` above about 1. DOFs with ``have = 0`` get no injection (dead reckoning).
    """
    xi, eta, b, nu = x[S_XI], x[S_ETA], x[S_B], x[S_NU]
    y_tilde = innovation(x, y, have)
    Jp = Jpsi(eta[5])
    dx = np.empty(N_STATE)
    dx[S_XI] = Aw @ xi + g.K1 @ y_tilde  # eq. 3.1a
    dx[S_ETA] = J6(eta) @ nu + g.K2 * y_tilde  # eq. 3.1b
    dx[S_B] = -b / g.T_b + g.K3 * y_tilde  # eq. 3.1c
    f = (
        -m.D @ nu - m.G_hs @ eta - Jp.T @ (m.G_mo @ eta) + Jp.T @ b + tau + Jp.T @ (g.K4 * y_tilde)
    )  # eq. 3.1d
    dx[S_NU] = Minv @ f
    return dx


def rk4_step(f, x: Array, h: float, *args) -> Array:
    """One classical RK4 step of ``x_dot = f(x, *args)`` with the arguments held."""
    k1 = f(x, *args)
    k2 = f(x + 0.5 * h * k1, *args)
    k3 = f(x + 0.5 * h * k2, *args)
    k4 = f(x + h * k3, *args)
    return x + (h / 6.0) * (k1 + 2 * k2 + 2 * k3 + k4)


def npo_arrays(g: PassiveGains, m: ControlPlantModel, Minv: Array) -> tuple[Array, Array]:
    """The matrices and gain vectors :func:`npo_step` reads, as contiguous stacks.

    Returns ``mats`` (4, 6, 6) = [M^-1, D, G_hs, G_mo] and ``vecs`` (4, 6) = [K2, K3, K4, T_b].
    """
    mats = np.ascontiguousarray(np.stack([Minv, m.D, m.G_hs, m.G_mo]), dtype=np.float64)
    vecs = np.ascontiguousarray(np.stack([g.K2, g.K3, g.K4, g.T_b]), dtype=np.float64)
    return mats, vecs


@njit(cache=True)
def _npo_rhs_into(x, y, have, tau, Aw, K1, mats, vecs, yt, f, gm, dx):
    """:func:`npo_rhs` written into ``dx`` without allocating (yt, f, gm: (6,) scratch)."""
    Minv, D, G_hs, G_mo = mats[0], mats[1], mats[2], mats[3]
    for i in range(6):
        yt[i] = (y[i] - x[12 + i] - x[6 + i]) * have[i]
    yt[5] = (yt[5] + np.pi) % (2 * np.pi) - np.pi  # yaw innovation wrapped
    for i in range(12):  # eq. 3.1a
        s = 0.0
        for j in range(12):
            s += Aw[i, j] * x[j]
        r = 0.0
        for j in range(6):
            r += K1[i, j] * yt[j]
        dx[i] = s + r
    phi, theta, psi = x[15], x[16], x[17]
    r00, r01, r02, r10, r11, r12, r20, r21, r22 = rzyx_entries(phi, theta, psi)
    u, v, w, p, q, rr = x[24], x[25], x[26], x[27], x[28], x[29]
    cf, sf, ct, tt = np.cos(phi), np.sin(phi), np.cos(theta), np.tan(theta)
    dx[12] = r00 * u + r01 * v + r02 * w  # eq. 3.1b: J(Theta) nu
    dx[13] = r10 * u + r11 * v + r12 * w
    dx[14] = r20 * u + r21 * v + r22 * w
    dx[15] = p + sf * tt * q + cf * tt * rr
    dx[16] = cf * q - sf * rr
    dx[17] = sf / ct * q + cf / ct * rr
    for i in range(6):
        dx[12 + i] += vecs[0, i] * yt[i]
        dx[18 + i] = -x[18 + i] / vecs[3, i] + vecs[1, i] * yt[i]  # eq. 3.1c
    # eq. 3.1d: the yaw rotation acts on the mooring, the bias and the injection alike.
    c, s_ = np.cos(psi), np.sin(psi)
    for i in range(6):
        a = 0.0
        for j in range(6):
            a += G_mo[i, j] * x[12 + j]
        gm[i] = a
    for i in range(6):
        a = 0.0
        for j in range(6):
            a -= D[i, j] * x[24 + j] + G_hs[i, j] * x[12 + j]
        f[i] = a
    for k in (0, 3):
        # rows k, k + 1 of J_psi^T (load - G_mo eta), load = b + K4 y~
        l0 = x[18 + k] + vecs[2, k] * yt[k] - gm[k]
        l1 = x[19 + k] + vecs[2, k + 1] * yt[k + 1] - gm[k + 1]
        f[k] += c * l0 + s_ * l1
        f[k + 1] += -s_ * l0 + c * l1
    for k in (2, 5):
        f[k] += x[18 + k] + vecs[2, k] * yt[k] - gm[k]
    for i in range(6):
        f[i] += tau[i]
    for i in range(6):
        a = 0.0
        for j in range(6):
            a += Minv[i, j] * f[j]
        dx[24 + i] = a


@njit(cache=True)
def _rk4_into(x, ym, have, tau, h, Aw, K1, mats, vecs, work):
    """``x <- rk4_step(npo_rhs, x, h, ym, have, tau, ...)`` in place (work: (6, 30))."""
    k1, k2, k3, k4, xs, aux = work[0], work[1], work[2], work[3], work[4], work[5]
    yt, f, gm = aux[12:18], aux[18:24], aux[24:30]
    _npo_rhs_into(x, ym, have, tau, Aw, K1, mats, vecs, yt, f, gm, k1)
    for i in range(30):
        xs[i] = x[i] + 0.5 * h * k1[i]
    _npo_rhs_into(xs, ym, have, tau, Aw, K1, mats, vecs, yt, f, gm, k2)
    for i in range(30):
        xs[i] = x[i] + 0.5 * h * k2[i]
    _npo_rhs_into(xs, ym, have, tau, Aw, K1, mats, vecs, yt, f, gm, k3)
    for i in range(30):
        xs[i] = x[i] + h * k3[i]
    _npo_rhs_into(xs, ym, have, tau, Aw, K1, mats, vecs, yt, f, gm, k4)
    for i in range(30):
        x[i] = x[i] + (h / 6.0) * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i])


@njit(cache=True)
def npo_step(x, y, tau, h, Aw, K1, mats, vecs, work, out):
    """One RK4 step of the passive observer (eq. 3.1) in place on ``x``, compiled.

    The same step as ``rk4_step(npo_rhs, ...)`` followed by the yaw wrap, with the raw fix
    ``y`` (NaN: no fix in that DOF) held and the innovation recomputed at every stage.
    Before stepping, ``out`` (30,) gets the estimate for now: [eta_hat, nu_hat, nu_hat,
    b_hat, xi_2]. ``mats``, ``vecs`` from :func:`npo_arrays`; ``work`` is a (6, 30) scratch.
    """
    for i in range(6):
        out[i] = x[12 + i]
        out[6 + i] = x[24 + i]
        out[12 + i] = x[24 + i]
        out[18 + i] = x[18 + i]
        out[24 + i] = x[6 + i]
    ym, have = work[5, 0:6], work[5, 6:12]
    for i in range(6):
        if np.isfinite(y[i]):
            ym[i], have[i] = y[i], 1.0
        else:
            ym[i], have[i] = 0.0, 0.0
    _rk4_into(x, ym, have, tau, h, Aw, K1, mats, vecs, work)
    x[17] = (x[17] + np.pi) % (2 * np.pi) - np.pi


@njit(cache=True)
def npo_predict(x, tau, h, Aw, K1, mats, vecs, work):
    """RK4 step of the observer model without injection, in place, no yaw wrap (EKF)."""
    ym, have = work[5, 0:6], work[5, 6:12]
    ym[:] = 0.0
    have[:] = 0.0
    _rk4_into(x, ym, have, tau, h, Aw, K1, mats, vecs, work)


@njit(cache=True)
def npo_angle_columns(x, Aw, K1, mats, vecs, e, work, cols):
    """Central differences ``d f / d phi, theta, psi`` of the injection-free :func:`npo_rhs`.

    Writes ``cols`` (3, 30), row j the derivative by ``x[15 + j]`` with step ``e``.
    """
    xp, fp, fm, aux = work[0], work[1], work[2], work[5]
    ym, have, yt, f, gm = aux[0:6], aux[6:12], aux[12:18], aux[18:24], aux[24:30]
    ym[:] = 0.0
    have[:] = 0.0
    tau = np.zeros(6)
    for j in range(3):
        xp[:] = x
        xp[15 + j] += e
        _npo_rhs_into(xp, ym, have, tau, Aw, K1, mats, vecs, yt, f, gm, fp)
        xp[:] = x
        xp[15 + j] -= e
        _npo_rhs_into(xp, ym, have, tau, Aw, K1, mats, vecs, yt, f, gm, fm)
        for i in range(30):
            cols[j, i] = (fp[i] - fm[i]) / (2 * e)


# --- Linear, per-DOF analysis (decoupled model, J = I): Bode plots and error dynamics. ---


def dof_observer_ss(g: PassiveGains, m: ControlPlantModel, i: int):
    """Linear state space of the observer in DOF ``i`` (decoupled, small angles).

    States [xi_1, xi_2, eta_hat, b_hat, nu_hat], input y; returns (A, B, C) with outputs
    [eta_hat, nu_hat, xi_2]. The decoupling (diagonal M, D, G) is what the passivity proof
    assumes (thesis section 3.3.2).
    """
    M, D, G = m.M[i, i], m.D[i, i], m.G[i, i]
    wo, la = g.omega_o[i], g.lam[i]
    k11, k12 = g.K1[i, i], g.K1[i + 6, i]
    k2, k3, k4, Tb = g.K2[i], g.K3[i], g.K4[i], g.T_b[i]
    # y_tilde = y - eta_hat - xi_2 -> row c for the states, +1 for the input
    c = np.array([0.0, -1.0, -1.0, 0.0, 0.0])
    A = np.zeros((5, 5))
    A[0, 1] = 1.0
    A[1, 0], A[1, 1] = -(wo**2), -2 * la * wo
    A[0] += k11 * c
    A[1] += k12 * c
    A[2, 4] = 1.0
    A[2] += k2 * c
    A[3, 3] = -1.0 / Tb
    A[3] += k3 * c
    A[4, 2], A[4, 3], A[4, 4] = -G / M, 1.0 / M, -D / M
    A[4] += (k4 / M) * c
    B = np.array([k11, k12, k2, k3, k4 / M])
    C = np.zeros((3, 5))
    C[0, 2] = C[1, 4] = C[2, 1] = 1.0
    return A, B, C


def error_ss(g: PassiveGains, m: ControlPlantModel, i: int):
    """Error dynamics of DOF ``i`` (thesis eq. 3.5b, 3.3): input nu_tilde, output z_tilde.

    States [xi_1~, xi_2~, eta~, b~]; ``z~ = K4 y~ + G eta~ - b~`` with ``y~ = eta~ + xi_2~``.
    Returns (A0, B0, C0, D0). The full error system is this in negative feedback with
    ``1 / (M s + D)`` (eq. 3.5a).
    """
    G = m.G[i, i]
    wo, la = g.omega_o[i], g.lam[i]
    k11, k12 = g.K1[i, i], g.K1[i + 6, i]
    k2, k3, k4, Tb = g.K2[i], g.K3[i], g.K4[i], g.T_b[i]
    c = np.array([0.0, 1.0, 1.0, 0.0])  # y~ in terms of the error states
    A = np.zeros((4, 4))
    A[0, 1] = 1.0
    A[1, 0], A[1, 1] = -(wo**2), -2 * la * wo
    A[0] -= k11 * c
    A[1] -= k12 * c
    A[2] -= k2 * c
    A[3, 3] = -1.0 / Tb
    A[3] -= k3 * c
    B = np.array([0.0, 0.0, 1.0, 0.0])
    C = k4 * c + np.array([0.0, 0.0, G, -1.0])
    return A, B, C, 0.0


def full_error_matrix(g: PassiveGains, m: ControlPlantModel, i: int) -> Array:
    """Closed error system of DOF ``i``: states [xi~ (2), eta~, b~, nu~] (5, 5)."""
    A0, B0, C0, _ = error_ss(g, m, i)
    M, D = m.M[i, i], m.D[i, i]
    A = np.zeros((5, 5))
    A[:4, :4] = A0
    A[:4, 4] = B0
    A[4, :4] = -C0 / M
    A[4, 4] = -D / M
    return A


def freq_response(A, B, C, w: Array, Dff: float = 0.0) -> Array:
    """``C (j w I - A)^-1 B + D`` for every frequency in ``w`` [rad/s] (SISO, complex)."""
    n = A.shape[0]
    Bc = np.asarray(B, dtype=complex).reshape(n)
    out = np.empty(w.size, dtype=complex)
    I = np.eye(n)
    c = np.asarray(C, dtype=float).reshape(n)
    for k, wk in enumerate(w):
        out[k] = c @ np.linalg.solve(1j * wk * I - A, Bc) + Dff
    return out


def error_phase_deg(g: PassiveGains, m: ControlPlantModel, i: int, w: Array) -> Array:
    """Phase of h_i(j w) = z~/nu~ (thesis eq. 3.12, Fig. 4.3) [deg], in (-180, 180]."""
    return np.rad2deg(np.angle(freq_response(*error_ss(g, m, i)[:3], w)))


def wave_filter_response(g: PassiveGains, m: ControlPlantModel, i: int, w: Array) -> Array:
    """Transfer function y -> eta_hat (the low-frequency estimate) of DOF ``i`` (complex)."""
    A, B, C = dof_observer_ss(g, m, i)
    return freq_response(A, B, C[0], w)


def rate_response(g: PassiveGains, m: ControlPlantModel, i: int, w: Array) -> Array:
    """Transfer function from the true rate nu (with y = eta = nu / s) to nu_hat (complex)."""
    A, B, C = dof_observer_ss(g, m, i)
    return freq_response(A, B, C[1], w) / (1j * w)


def bias_steady_state_ratio(g: PassiveGains, m: ControlPlantModel) -> Array:
    """Steady-state ``b_hat / b`` per DOF under a constant load (decoupled, small angles).

    With a finite bias time constant the steady state keeps an innovation
    ``y~ = b_hat / (T_b K3)`` (eq. 3.1c), hence a velocity estimate ``nu_hat = -K2 y~`` and
    ``b_hat / b = T_b K3 / (T_b K3 + K4 + D K2 + G (1 - K1[i]))``, from eq. 3.1a-d at rest.
    The shortfall, about ``1 / (T_b K3 / K4)``, is the price of the Markov bias model.
    """
    D, G = np.diag(m.D), np.diag(m.G)
    k11 = np.diag(g.K1[:6])
    tk3 = g.T_b * g.K3
    return tk3 / (tk3 + g.K4 + D * g.K2 + G * (1 - k11))
