"""Nonlinear horizontal PID for position mooring (thesis eq. 3.17-3.19, errata 18; Sørensen 2011).

The law acts in the horizontal plane [x, y, psi] on body-frame errors, with a cubic stiffness
for large offsets, an integrator protected against windup, and derivative action on the
velocity error. Gains come in physical form (period, damping ratio) or as raw matrices.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from posmoor.vessel.kinematics import (
    Rpsi,
    wrap_angle,  # noqa: F401  (re-exported)
)

Array = NDArray[np.float64]

H = (0, 1, 5)  # surge, sway, yaw: the horizontal DOFs in a 6-vector


@dataclass
class PIDGains:
    """Diagonal gain matrices of thesis eq. 3.17 and the anti-windup tracking times.

    Attributes
    ----------
    Kp, Kd, Ki, Kp3 : (3, 3) arrays
        [N/m, N m/rad], [N s/m, N m s/rad], [N/(m s), N m/(rad s)], [N/m^3, N m/rad^3]
        in the order surge, sway, yaw.
    tracking_time : (3,) array
        Back-calculation time constant T_t per axis. [s]
    omega_n : (3,) array or None
        Design natural frequencies when the physical form was used. [rad/s]
    """

    Kp: Array
    Kd: Array
    Ki: Array
    Kp3: Array = field(default_factory=lambda: np.zeros((3, 3)))
    tracking_time: Array = field(default_factory=lambda: np.full(3, 10.0))
    omega_n: Array | None = None


def pid_gains_from_periods(
    periods: Array,
    zetas: Array,
    M_h: Array,
    D_h: Array,
    G_mo_h: Array,
    integral_factor: Array | float = 0.1,
    cubic_crossover: list[float | None] | None = None,
    tracking_time: float | None = None,
    names: tuple[str, str, str] = ("surge", "sway", "yaw"),
) -> PIDGains:
    """PID gains that give each horizontal DOF a closed-loop period and damping ratio.

    Per DOF i, decoupled: ``M_ii x'' + (D_ii + K_d) x' + (G_mo,ii + K_p) x = 0`` has
    ``w_n^2 = (G_mo,ii + K_p) / M_ii`` and ``2 zeta w_n = (D_ii + K_d) / M_ii``, so

    * ``K_p = M_ii w_n^2 - G_mo,ii`` (the mooring already provides part of the stiffness),
    * ``K_d = max(0, 2 zeta w_n M_ii - D_ii)`` (the vessel and lines already damp),
    * ``K_i = f K_p w_n`` with f = 0.1 by default: the integral zero sits a decade below w_n,
      so it removes the mean offset (current, drift) without eating the phase margin,
    * ``K_p3 = K_p / e_c^2``: the cubic term equals the linear one at the offset e_c.

    Parameters
    ----------
    periods, zetas : (3,) array
        Design period T_n [s] and damping ratio [-] per DOF (surge, sway, yaw).
    M_h, D_h, G_mo_h : (3, 3) arrays
        Mass M_RB + M_A [kg, kg m^2], linear damping D_L + D_mo [N s/m, N m s/rad] and the
        linear mooring stiffness [N/m, N m/rad] restricted to surge, sway, yaw (diagonals
        used; the surge-pitch and sway-roll couplings are left to the stability analysis).
    integral_factor : float or (3,) array
        f. [-]
    cubic_crossover : list of 3 floats or None
        e_c per DOF [m, m, rad]; None: no cubic term.
    tracking_time : float, optional
        Back-calculation T_t [s]; default 1/w_n per axis (between the derivative and the
        integral time, Åström and Hägglund 2006, sec. 3.5).

    Raises
    ------
    ValueError
        When a period is not shorter than the moored one (K_p would be negative: the PID
        cannot make the rig softer than its mooring).
    """
    T = np.asarray(periods, dtype=float)
    z = np.asarray(zetas, dtype=float)
    wn = 2.0 * np.pi / T
    m = np.diag(np.asarray(M_h, dtype=float))
    d = np.diag(np.asarray(D_h, dtype=float))
    g = np.diag(np.asarray(G_mo_h, dtype=float))
    kp = m * wn**2 - g
    for i, name in enumerate(names):
        if kp[i] < 0.0:
            t_moor = 2.0 * np.pi * np.sqrt(m[i] / g[i])
            raise ValueError(
                f"control.pid.{name}.period = {T[i]} s is longer than the moored {name} period "
                f"{t_moor:.1f} s: K_p = M w_n^2 - G_mo = {kp[i]:.3g} would be negative; "
                f"allowed: period < {t_moor:.1f} s"
            )
    kd = np.maximum(0.0, 2.0 * z * wn * m - d)
    ki = np.broadcast_to(np.asarray(integral_factor, dtype=float), (3,)) * kp * wn
    kp3 = np.zeros(3)
    for i, ec in enumerate(cubic_crossover or [None] * 3):
        if ec is not None:
            kp3[i] = kp[i] / ec**2
    tt = np.full(3, tracking_time) if tracking_time is not None else 1.0 / wn
    return PIDGains(np.diag(kp), np.diag(kd), np.diag(ki), np.diag(kp3), tt, wn)


def horizontal_error(eta_h: Array, eta_d: Array) -> Array:
    """``eta_h - eta_d`` in NED with the heading difference wrapped to [-pi, pi). [m, m, rad]"""
    dn = np.asarray(eta_h, dtype=float) - np.asarray(eta_d, dtype=float)
    dn[2] = float(wrap_angle(dn[2]))
    return dn


class NonlinearPID:
    """Thesis eq. 3.17 with errata 18, and anti-windup.

    ``tau = -R_e^T K_p e - R_e^T K_p3 e^3 - K_d nu_tilde - R^T(psi) K_i z`` with
    ``e = R^T(psi_d)(eta_hat - eta_d)``, ``R_e = R^T(psi_d) R(psi)``,
    ``nu_tilde = nu_hat - R^T(psi) eta_d_dot`` and ``z_dot = eta_hat - eta_d``. The thesis
    writes ``R^T(psi_d)`` in nu_tilde (eq. 3.18b); ``R^T(psi)`` is the exact body-frame
    desired velocity, and the two agree to first order in the heading error.

    Anti-windup (the integral force is ``tau_I = -R^T K_i z``):

    * back-calculation: ``z_dot += R(psi) K_i^-1 r / T_t`` with r the horizontal part of
      ``bus["allocation_residual"]`` (demand minus what the thrusters give), so tau_I is
      pulled back towards what the thrusters can deliver with time constant T_t, and the
      integrator cannot run away while thrust is saturated;
    * conditional integration: while saturated, a component of z is frozen if integrating it
      would grow |z| (it may still unwind).

    Parameters
    ----------
    gains : PIDGains
    anti_windup : {"conditional", "back-calculation", "none"}
    """

    STATE = ("z",)  # mutable state, for checkpoints

    def __init__(self, gains: PIDGains, anti_windup: str = "conditional"):
        self.gains = gains
        self.anti_windup = anti_windup
        self.z = np.zeros(3)
        ki = np.diag(gains.Ki)
        self._ki_inv = np.where(ki > 0.0, 1.0 / np.where(ki > 0.0, ki, 1.0), 0.0)

    def reset(self) -> None:
        self.z[:] = 0.0

    def force(self, eta_h: Array, nu_h: Array, eta_d: Array, eta_d_dot: Array) -> Array:
        """The PID force [X, Y, N] in body axes for the present integrator state. [N, N m]"""
        g = self.gains
        psi = float(eta_h[2])
        Rd = Rpsi(float(eta_d[2]))
        R = Rpsi(psi)
        e = Rd.T @ horizontal_error(eta_h, eta_d)  # thesis eq. 3.18a (errata 18)
        ReT = R.T @ Rd  # R_e^T = R^T(psi) R(psi_d), thesis eq. 3.18d
        nu_t = np.asarray(nu_h, dtype=float) - R.T @ np.asarray(eta_d_dot, dtype=float)
        return -ReT @ (g.Kp @ e) - ReT @ (g.Kp3 @ e**3) - g.Kd @ nu_t - R.T @ (g.Ki @ self.z)

    def integrate(
        self,
        dt: float,
        eta_h: Array,
        eta_d: Array,
        residual_h: Array | None = None,
        saturated: bool = False,
    ) -> None:
        """Advance z over dt (forward Euler at the sample time) with anti-windup.

        Parameters
        ----------
        dt : float
            [s]
        residual_h : (3,) array or None
            Demand minus delivered [X, Y, N] of the last allocation. [N, N m]
        saturated : bool
            The allocation reported saturation (used when no residual is available).
        """
        zdot = horizontal_error(eta_h, eta_d)  # thesis eq. 3.18c (errata 18)
        if self.anti_windup == "back-calculation" and residual_h is not None:
            R = Rpsi(float(eta_h[2]))
            corr = self._ki_inv * (R @ np.asarray(residual_h, dtype=float))
            zdot = zdot + corr / self.gains.tracking_time
        elif self.anti_windup != "none" and saturated:
            grow = np.sign(zdot) == np.sign(self.z)
            zdot = np.where(grow & (self.z != 0.0), 0.0, zdot)
        self.z = self.z + dt * zdot
