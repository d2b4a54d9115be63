"""Configuration matrices of azimuth thrusters: T(alpha) (thesis eq. 2.30-2.31) and the
angle-free extended-thrust form, and the controlled-DOF sets."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

Array = NDArray[np.float64]


DOFS_3 = (0, 1, 5)  # surge, sway, yaw
DOFS_5 = (0, 1, 3, 4, 5)  # surge, sway, roll, pitch, yaw (roll-pitch damping, thesis 3.6)


def configuration_matrix(alpha: ArrayLike, positions: ArrayLike) -> Array:
    """Actuator configuration matrix T(alpha), thesis eq. 2.31, in the z-down body frame.

    Column i is ``[F_i; r_i x F_i]`` for a unit horizontal thrust ``F_i = [cos a, sin a, 0]``
    at ``r_i = (l_x, l_y, l_z)``: ``[cos a, sin a, 0, -l_z sin a, l_z cos a,
    l_x sin a - l_y cos a]``. With l_z = +23 m (thrusters below the waterline, errata 23) a
    positive sway thrust gives a negative roll moment.

    Parameters
    ----------
    alpha : (r,) array_like
        Azimuth angles. [rad]
    positions : (r, 3) array_like
        Thruster positions about CO, body frame, z down. [m]

    Returns
    -------
    (6, r) ndarray
        Load per unit thrust: rows surge, sway, heave [N/N], roll, pitch, yaw [N m/N].
    """
    a = np.asarray(alpha, dtype=np.float64)
    p = np.asarray(positions, dtype=np.float64)
    c, s = np.cos(a), np.sin(a)
    lx, ly, lz = p[:, 0], p[:, 1], p[:, 2]
    t = np.empty((6, a.size))
    t[0] = c
    t[1] = s
    t[2] = 0.0
    t[3] = -lz * s
    t[4] = lz * c
    t[5] = lx * s - ly * c
    return t


def extended_configuration_matrix(positions: ArrayLike) -> Array:
    """Configuration matrix for the extended thrust [F_x1, F_y1, ..., F_xr, F_yr]. [(6, 2r)]

    Column 2i is the load of a unit surge force at r_i, ``[1, 0, 0, 0, l_z, -l_y]``; column
    2i+1 of a unit sway force, ``[0, 1, 0, -l_z, 0, l_x]``. It does not depend on the angles,
    so ``T(alpha) f = T_e [f cos(alpha); f sin(alpha)]`` holds exactly (the extended thrust
    formulation, Fossen 2021, ch. 11).
    """
    p = np.asarray(positions, dtype=np.float64)
    r = p.shape[0]
    te = np.zeros((6, 2 * r))
    te[0, 0::2] = 1.0
    te[4, 0::2] = p[:, 2]
    te[5, 0::2] = -p[:, 1]
    te[1, 1::2] = 1.0
    te[3, 1::2] = -p[:, 2]
    te[5, 1::2] = p[:, 0]
    return te
