"""Kinematics of a 6-DOF marine craft: zyx Euler angles (Fossen 2021, ch. 2; thesis eq. 2.3-2.5)."""

from __future__ import annotations

import numpy as np
from numba import njit
from numpy.typing import ArrayLike, NDArray

Array = NDArray[np.float64]


@njit(cache=True)
def Smtrx(a: Array) -> Array:
    """Skew-symmetric cross-product operator: ``Smtrx(a) @ b == np.cross(a, b)`` (Fossen 2.10)."""
    S = np.zeros((3, 3))
    S[0, 1] = -a[2]
    S[0, 2] = a[1]
    S[1, 0] = a[2]
    S[1, 2] = -a[0]
    S[2, 0] = -a[1]
    S[2, 1] = a[0]
    return S


@njit(cache=True)
def Rzyx(phi: float, theta: float, psi: float) -> Array:
    """Rotation matrix body -> NED for zyx Euler angles [rad] (Fossen eq. 2.18; thesis eq. 2.4a)."""
    cphi, sphi = np.cos(phi), np.sin(phi)
    cth, sth = np.cos(theta), np.sin(theta)
    cpsi, spsi = np.cos(psi), np.sin(psi)
    R = np.empty((3, 3))
    R[0, 0] = cpsi * cth
    R[0, 1] = -spsi * cphi + cpsi * sth * sphi
    R[0, 2] = spsi * sphi + cpsi * cphi * sth
    R[1, 0] = spsi * cth
    R[1, 1] = cpsi * cphi + sphi * sth * spsi
    R[1, 2] = -cpsi * sphi + sth * spsi * cphi
    R[2, 0] = -sth
    R[2, 1] = cth * sphi
    R[2, 2] = cth * cphi
    return R


@njit(cache=True)
def Tzyx(phi: float, theta: float) -> Array:
    """Euler-angle rate transformation, Theta_dot = T omega (Fossen eq. 2.29; thesis eq. 2.4b).

    Singular at theta = +-pi/2 (never reached by a moored rig).
    """
    cphi, sphi = np.cos(phi), np.sin(phi)
    cth, tth = np.cos(theta), np.tan(theta)
    T = np.empty((3, 3))
    T[0, 0] = 1.0
    T[0, 1] = sphi * tth
    T[0, 2] = cphi * tth
    T[1, 0] = 0.0
    T[1, 1] = cphi
    T[1, 2] = -sphi
    T[2, 0] = 0.0
    T[2, 1] = sphi / cth
    T[2, 2] = cphi / cth
    return T


@njit(cache=True)
def J6(eta: Array) -> Array:
    """6-DOF transformation J(Theta): ``eta_dot = J(Theta) nu`` (thesis eq. 2.3, errata 7)."""
    J = np.zeros((6, 6))
    J[:3, :3] = Rzyx(eta[3], eta[4], eta[5])
    J[3:, 3:] = Tzyx(eta[3], eta[4])
    return J


@njit(cache=True)
def Rpsi(psi: float) -> Array:
    """Horizontal rotation R(psi) for eta_h = [x, y, psi] (thesis eq. 2.5)."""
    c, s = np.cos(psi), np.sin(psi)
    R = np.zeros((3, 3))
    R[0, 0] = c
    R[0, 1] = -s
    R[1, 0] = s
    R[1, 1] = c
    R[2, 2] = 1.0
    return R


@njit(cache=True)
def Jpsi(psi: float) -> Array:
    """6x6 yaw-only rotation J(psi) used by the mooring model (thesis eq. 2.22)."""
    J = np.eye(6)
    c, s = np.cos(psi), np.sin(psi)
    J[0, 0] = c
    J[0, 1] = -s
    J[1, 0] = s
    J[1, 1] = c
    J[3, 3] = c
    J[3, 4] = -s
    J[4, 3] = s
    J[4, 4] = c
    return J


@njit(cache=True, inline="always")
def rzyx_entries(phi: float, theta: float, psi: float) -> tuple:
    """The nine entries of :func:`Rzyx` row by row, without allocating (for compiled loops)."""
    cf, sf = np.cos(phi), np.sin(phi)
    ct, st = np.cos(theta), np.sin(theta)
    cp, sp = np.cos(psi), np.sin(psi)
    return (
        cp * ct,
        -sp * cf + cp * st * sf,
        sp * sf + cp * cf * st,
        sp * ct,
        cp * cf + sf * st * sp,
        -cp * sf + st * sp * cf,
        -st,
        ct * sf,
        ct * cf,
    )


def wrap_angle(a: ArrayLike | float) -> NDArray[np.float64]:
    """Angle(s) wrapped into [-pi, pi). [rad]"""
    return (np.asarray(a, dtype=float) + np.pi) % (2.0 * np.pi) - np.pi
