"""Compiled per-sample step of the position-mooring controller (PID + RPD + wind FF).

One call of :func:`controller_step` does what the readable reference implementations
:class:`~posmoor.control.pid.NonlinearPID` (thesis eq. 3.17-3.19, errata 18),
:class:`~posmoor.control.rpd.RollPitchDamping` (eq. 3.22, 3.39) and
:func:`~posmoor.control.feedforward.wind_feedforward` (eq. 3.20, 2.11) do in one sample of
:class:`~posmoor.control.blocks.PositionMooringController`, in the same order and with the
same arithmetic (tests/control/test_kernels.py checks the two to 1e-12), on arrays prepared
once at build time: no allocation, dict or attribute look-up per sample. The Python classes
stay the documented reference; this is the loop's fast path (issue 10: a PID step costs
microseconds).

Packed arguments (built by :func:`pack_controller`):

* ``mats`` (4, 3, 3): K_p, K_p3, K_d, K_i [SI, thesis eq. 3.17].
* ``B`` (6, 3): :func:`~posmoor.control.rpd.deep_thruster_map` of the thruster depth.
* ``rpd`` (2, 3, 2): D_rpd [N s/rad], K_acc [N s^2/rad] (zeros when off).
* ``vec`` (2, 3): 1/K_i (0 where K_i = 0) [m s/N], back-calculation T_t [s].
* ``par`` (N_PAR,): the scalars indexed by the ``P_*`` constants below.
* ``wind_angle`` (n,), ``wind_C`` (6, n): the wind-coefficient table
  (:func:`~posmoor.environment.wind.load_wind_coefficients`); ``wind_scale`` (6,): the
  areas and levers of eq. 2.11 ``(A_F, A_L, A_F, A_L H_L, A_F H_F, A_L L_oa)`` [m^2, m^3].
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit
from numpy.typing import NDArray

from posmoor.vessel.kinematics import Rpsi

Array = NDArray[np.float64]

# par indices
P_DT = 0  # sample time [s]
P_AW = 1  # anti-windup: 0 none, 1 conditional, 2 back-calculation
P_RPD = 2  # 1: roll-pitch damping on
P_KACC = 3  # 1: acceleration feedback on
P_TF = 4  # derivative filter time T_f [s]
P_WFF = 5  # 1: wind feed-forward on (coefficients and areas given, gain > 0)
P_GAIN = 6  # K_wind [-]
P_RHO = 7  # air density [kg/m^3]
P_MEAN_SPEED = 8  # scenario mean wind speed [m/s]
P_MEAN_DIR = 9  # its going-to direction [rad]
P_FILTER_A = 10  # exp(-dt / T_f) [-]
N_PAR = 11

ANTI_WINDUP = {"none": 0.0, "conditional": 1.0, "back-calculation": 2.0}


@njit(cache=True)
def _wrap(a):
    """[-pi, pi) like :func:`posmoor.vessel.kinematics.wrap_angle`. [rad]"""
    return (a + np.pi) % (2.0 * np.pi) - np.pi


@njit(cache=True)
def controller_step(
    eta,
    nu,
    eta_d,
    nu_d,
    rates,
    wind_in,
    residual,
    saturated,
    flags,
    mats,
    B,
    rpd,
    vec,
    par,
    wind_angle,
    wind_C,
    wind_scale,
    z,
    rate_filter,
    last_demand,
    out,
):
    """One controller sample: outputs for this sample, then the integrator advanced.

    Parameters
    ----------
    eta, nu : (6,) arrays
        Fed-back position [m, rad] and body velocity [m/s, rad/s].
    eta_d, nu_d : (3,) arrays
        Desired [x, y, psi] [m, m, rad] and its NED rate [m/s, rad/s].
    rates : (6,) array
        The roll-pitch damping's rate source (p, q in entries 3, 4; NaN: no damping). [rad/s]
    wind_in : (4,) array
        [on, u_rw, v_rw, gamma_rw]: relative wind velocity in body axes [m/s] and the angle
        it comes from, clockwise from the bow [rad] (eq. 2.11), worked out by the block with
        NumPy's arctan2 (its SIMD arctan2 and libm's differ in the last bit); on = 0: no
        feed-forward this sample.
    residual : (6,) array
        Last allocation's demand minus delivered load. [N, N m]
    saturated : float
        Last allocation's saturation flag (0 or 1).
    flags : (3,) int array
        1 where the diagram connects y_wind, allocation_residual, allocation_saturated.
        [-]
    mats, B, rpd, vec, par, wind_angle, wind_C, wind_scale
        Constants, module docstring.
    z : (3,) array
        PID integrator state (thesis eq. 3.18c), advanced in place. [m s, m s, rad s]
    rate_filter : (3,) array
        [p_f, q_f, started] of the acceleration filter, advanced in place. [rad/s]
    last_demand : (6,) array
        Demand of the previous sample (for the saturation test), updated in place. [N, N m]
    out : (4, 6) array
        Written: tau_pid, tau_rpd, tau_wff, tau_demand, body axes about CO. [N, N m]
    """
    psi = eta[5]
    # -- PID force, thesis eq. 3.17-3.18 (errata 18), NonlinearPID.force ------------------
    # The small products go through np.dot (BLAS, as NumPy's @) with the operands laid out
    # as in the reference, so that the step is bit-identical to it: the closed loop amplifies
    # a last-bit difference to ~1e-11 over a few hundred seconds (golden results).
    dn = np.empty(3)
    dn[0] = eta[0] - eta_d[0]
    dn[1] = eta[1] - eta_d[1]
    dn[2] = _wrap(psi - eta_d[2])
    Rd = Rpsi(eta_d[2])
    R = Rpsi(psi)
    e = np.dot(Rd.T, dn)
    ReT = np.dot(R.T, Rd)
    eh = np.empty(3)
    eh[0], eh[1], eh[2] = nu[0], nu[1], nu[5]
    nu_t = eh - np.dot(R.T, nu_d)
    e3 = np.empty(3)
    for i in range(3):
        # NumPy's e**3 (SIMD pow) and libm's pow may differ in the last bit: only with a
        # cubic term (K_p3 != 0), which no built-in scenario has
        e3[i] = math.pow(e[i], 3.0)
    tau_pid = (
        -np.dot(ReT, np.dot(mats[0], e))
        - np.dot(ReT, np.dot(mats[1], e3))
        - np.dot(mats[2], nu_t)
        - np.dot(R.T, np.dot(mats[3], z))
    )
    # -- roll-pitch damping, eq. 3.22 / 3.39, RollPitchDamping.force ------------------------
    tau_rpd = np.zeros(3)
    if par[P_RPD] != 0.0:
        p = rates[3] if np.isfinite(rates[3]) else 0.0
        q = rates[4] if np.isfinite(rates[4]) else 0.0
        pq = np.empty(2)
        pq[0], pq[1] = p, q
        tau_rpd = np.dot(rpd[0], pq)
        if par[P_KACC] != 0.0:
            if rate_filter[2] == 0.0:
                rate_filter[0], rate_filter[1], rate_filter[2] = p, q, 1.0
            tf = par[P_TF]
            acc = np.empty(2)
            acc[0] = (p - rate_filter[0]) / tf
            acc[1] = (q - rate_filter[1]) / tf
            tau_rpd = tau_rpd + np.dot(rpd[1], acc)
            fa = par[P_FILTER_A]
            rate_filter[0] = fa * rate_filter[0] + (1.0 - fa) * p
            rate_filter[1] = fa * rate_filter[1] + (1.0 - fa) * q
    # -- wind feed-forward, eq. 3.20 with eq. 2.11 (wind_feedforward, wind_load) ------------
    tau_wff = np.zeros(3)
    if wind_in[0] != 0.0:
        u, v, gam = wind_in[1], wind_in[2], wind_in[3]
        qd = 0.5 * par[P_RHO] * (u**2 + v**2)
        g = par[P_GAIN]
        tau_wff[0] = -g * (qd * (np.interp(gam, wind_angle, wind_C[0]) * wind_scale[0]))
        tau_wff[1] = -g * (qd * (np.interp(gam, wind_angle, wind_C[1]) * wind_scale[1]))
        tau_wff[2] = -g * (qd * (np.interp(gam, wind_angle, wind_C[5]) * wind_scale[5]))
    # -- anti-windup information of the last allocation (one sample old) -------------------
    sat = flags[2] != 0 and saturated != 0.0
    back = flags[1] != 0
    if back and not sat:
        rn = math.sqrt(residual[0] ** 2 + residual[1] ** 2 + residual[5] ** 2)
        dmn = math.sqrt(last_demand[0] ** 2 + last_demand[1] ** 2 + last_demand[5] ** 2)
        sat = rn > 1e-6 * max(1.0, dmn)
    # -- integrator, NonlinearPID.integrate (forward Euler at the sample time) -------------
    zdot = dn.copy()
    mode = par[P_AW]
    if mode == 2.0 and back:
        rh = np.empty(3)
        rh[0], rh[1], rh[2] = residual[0], residual[1], residual[5]
        zdot = zdot + (vec[0] * np.dot(R, rh)) / vec[1]
    elif mode != 0.0 and sat:
        for i in range(3):
            if np.sign(zdot[i]) == np.sign(z[i]) and z[i] != 0.0:
                zdot[i] = 0.0
    dt = par[P_DT]
    for i in range(3):
        z[i] = z[i] + dt * zdot[i]
    # -- outputs in 6 DOF: roll and pitch moments at the thruster depth ---------------------
    out[0] = np.dot(B, tau_pid)
    out[1] = np.dot(B, tau_rpd)
    out[2] = np.dot(B, tau_wff)
    out[3] = np.dot(B, (tau_pid + tau_rpd) + tau_wff)
    last_demand[:] = out[3]


def pack_controller(
    gains,
    anti_windup: str,
    sample_time: float,
    B: Array,
    D_rpd: Array | None,
    K_acc: Array | None,
    filter_time: float,
    coeffs: dict | None,
    wind,
    wff_gain: float,
    air_density: float,
    mean_wind: tuple[float, float],
) -> tuple:
    """The constant arguments of :func:`controller_step`, computed once at build time.

    Returns ``(mats, B, rpd, vec, par, wind_angle, wind_C, wind_scale)``; units in the
    module docstring.
    """
    mats = np.ascontiguousarray(np.stack([gains.Kp, gains.Kp3, gains.Kd, gains.Ki]), float)
    ki = np.diag(gains.Ki)
    ki_inv = np.where(ki > 0.0, 1.0 / np.where(ki > 0.0, ki, 1.0), 0.0)
    vec = np.ascontiguousarray(
        np.stack([ki_inv, np.broadcast_to(np.asarray(gains.tracking_time, float), (3,))]),
        float,
    )
    rpd = np.zeros((2, 3, 2))
    if D_rpd is not None:
        rpd[0] = D_rpd
    if K_acc is not None:
        rpd[1] = K_acc
    par = np.zeros(N_PAR)
    par[P_DT] = sample_time
    par[P_AW] = ANTI_WINDUP[anti_windup]
    par[P_RPD] = 1.0 if D_rpd is not None else 0.0
    par[P_KACC] = 1.0 if (D_rpd is not None and K_acc is not None) else 0.0
    par[P_TF] = filter_time
    par[P_FILTER_A] = np.exp(-sample_time / filter_time) if filter_time > 0.0 else 0.0
    on = coeffs is not None and wind is not None and wff_gain > 0.0
    par[P_WFF] = 1.0 if on else 0.0
    par[P_GAIN] = wff_gain
    par[P_RHO] = air_density
    par[P_MEAN_SPEED], par[P_MEAN_DIR] = mean_wind
    if on:
        w_angle = np.ascontiguousarray(coeffs["angle"], float)
        w_C = np.ascontiguousarray(coeffs["C"], float)
        AF, AL = wind.frontal_area, wind.lateral_area
        HF, HL, Loa = wind.frontal_height, wind.lateral_height, wind.length_overall
        w_scale = np.array([AF, AL, AF, AL * HL, AF * HF, AL * Loa], dtype=float)
    else:
        w_angle, w_C, w_scale = np.array([0.0, 1.0]), np.zeros((6, 2)), np.zeros(6)
    return (mats, np.ascontiguousarray(B, float), rpd, vec, par, w_angle, w_C, w_scale)
