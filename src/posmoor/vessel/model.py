"""Rigid-body and hydrodynamic model of the rig (thesis eq. 2.24-2.27, 2.32; Fossen 2021 ch. 3)."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numba import njit
from numpy.typing import NDArray

from posmoor.vessel.kinematics import Smtrx

Array = NDArray[np.float64]


@dataclass
class WindAreas:
    """Projected wind areas and their centroid heights for thesis eq. 2.11.

    Attributes
    ----------
    frontal_area, lateral_area : float
        A_Fw, A_Lw. [m^2]
    frontal_height, lateral_height : float
        H_Fw, H_Lw: height of the area centroids above the waterline. [m]
    length_overall : float
        L_oa, the lever of the yaw coefficient. [m]
    coefficients : str
        Name of a built-in coefficient set or a path to a YAML table.
    """

    frontal_area: float
    lateral_area: float
    frontal_height: float
    lateral_height: float
    length_overall: float
    coefficients: str = "semisub-default"


@dataclass
class Vessel:
    """A rig's 6-DOF matrices, in posmoor's body frame about CO (docs/conventions.md).

    The process plant model (thesis eq. 2.32 with errata 7) is
    ``M_RB nu_dot + M_A nu_r_dot + C_RB(nu) nu + C_A(nu_r) nu_r + D_L nu_r
    + D_Q (|nu_r| * nu_r) + G eta = tau``.

    Attributes
    ----------
    name : str
    mass : float
        m. [kg]
    r_g : (3,) array
        Centre of gravity from CO, body frame. [m]
    M_RB, M_A, D_L, D_Q, G : (6, 6) arrays
        Rigid-body mass, (low-frequency) added mass, linear damping, quadratic damping
        coefficients (so that the damping load is ``-D_Q @ (abs(nu_r) * nu_r)``), hydrostatic
        restoring. [SI, entry (i, j) in the units of load i per state j]
    rho : float
        Water density the matrices are dimensional with. [kg/m^3]
    scale : float
        Froude scale lambda of this vessel relative to full scale (1 = full scale, 100 = 1:100).
    hydro : str or None
        Name of a built-in hydrodynamic database or a path to a NetCDF one.
    wind : WindAreas or None
    draught : float
        [m]
    extras : dict
        Slots for later blocks (thrusters, fairleads) as read from the vessel file.
    source : dict
        Where every number came from, and what calibration changed.
    """

    name: str
    mass: float
    r_g: Array
    M_RB: Array
    M_A: Array
    D_L: Array
    D_Q: Array
    G: Array
    rho: float = 1025.0
    scale: float = 1.0
    hydro: str | None = None
    wind: WindAreas | None = None
    draught: float = 0.0
    extras: dict = field(default_factory=dict)
    source: dict = field(default_factory=dict)

    @property
    def M(self) -> Array:
        """Total low-frequency mass M = M_RB + M_A."""
        return self.M_RB + self.M_A


@njit(cache=True)
def coriolis_rb(M_RB: Array, nu: Array) -> Array:
    """C_RB(nu) from M_RB by the velocity-independent parametrisation (Fossen 2021 eq. 3.46).

    Skew-symmetric for a symmetric M_RB, so it does no work (kinetic-energy conservation).
    """
    M11 = np.ascontiguousarray(M_RB[:3, :3])
    M12 = np.ascontiguousarray(M_RB[:3, 3:])
    M21 = np.ascontiguousarray(M_RB[3:, :3])
    M22 = np.ascontiguousarray(M_RB[3:, 3:])
    v1 = nu[:3].copy()
    v2 = nu[3:].copy()
    a = M11 @ v1 + M12 @ v2
    b = M21 @ v1 + M22 @ v2
    C = np.zeros((6, 6))
    C[:3, 3:] = -Smtrx(a)
    C[3:, :3] = -Smtrx(a)
    C[3:, 3:] = -Smtrx(b)
    return C


@njit(cache=True)
def coriolis_added(M_A: Array, nu_r: Array) -> Array:
    """C_A(nu_r) from the symmetric part of M_A (Fossen 2021 eq. 6.43), skew-symmetric."""
    Ms = 0.5 * (M_A + M_A.T)
    return coriolis_rb(Ms, nu_r)


def rigid_body_mass(mass: float, r_g: Array, inertia: Array) -> Array:
    """M_RB about CO from the mass, r_g and the inertia dyadic about CO (thesis eq. 2.25a).

    Parameters
    ----------
    mass : float
        [kg]
    r_g : (3,) array
        [m]
    inertia : (3, 3) array
        I_b about CO. [kg m^2]
    """
    S = Smtrx(np.asarray(r_g, dtype=float))
    M = np.zeros((6, 6))
    M[:3, :3] = mass * np.eye(3)
    M[:3, 3:] = -mass * S
    M[3:, :3] = mass * S
    M[3:, 3:] = inertia
    return M
