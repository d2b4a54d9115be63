"""Roll-pitch damping with deep thrusters (thesis eq. 3.21-3.22, 3.25, 3.39; errata 20, 23).

Sign convention (posmoor): ``tau_rpd = [tau_x, tau_y, tau_n] = +D_rpd [p, q]`` with
``D_rpd = [[0, d_xq], [d_yp, 0], [0, 0]]``; the thesis writes ``-D_rpd`` (eq. 3.21), so its
gains are minus ours.

Which sign damps (energy argument, z-down body frame, thrusters at depth l_z > 0)
--------------------------------------------------------------------------------
A horizontal force F = [F_x, F_y, 0] at r = (l_x, l_y, l_z) has the moment r x F, whose roll
and pitch parts are ``K = -l_z F_y`` and ``M = +l_z F_x`` (errata 23,
:func:`posmoor.thrusters.allocation.configuration_matrix`). The RPD force therefore feeds the
rig the power

    P = nu^T tau_6 = d_yp (v p - l_z p^2) + d_xq (u q + l_z q^2).

At the roll and pitch natural periods (38 s for CyberRig I) the moored surge and sway
(periods 160 s) hardly move, so the cross terms v p and u q average to little and the sign
of P is set by the direct terms: roll loses energy when ``-l_z d_yp p^2 < 0``, i.e.
``d_yp > 0`` for l_z > 0; pitch loses energy when ``l_z d_xq q^2 < 0``, i.e. ``d_xq < 0``.
The roll moment from a sway force at depth, ``-l_z d_yp p``, must oppose p.
To first order the added modal damping ratio is

    dzeta_roll  = +l_z d_yp / (2 w_roll m_roll),
    dzeta_pitch = -l_z d_xq / (2 w_pitch m_pitch),

with m the modal inertias (:func:`rpd_gains_from_damping` inverts this). This energy
estimate keeps only the direct moment; in the closed loop the roll and pitch modes carry some
sway and surge, and for CyberRig I under the default PID the true slope is about 0.65 of it
(7.3e-11 per N s/rad), which is why the physical-form gains are set from the closed loop's
eigenvalue sensitivity (:func:`posmoor.control.stability.damping_sensitivity`). The wrong
signs take damping away at the same rate, and the mode goes unstable once they cancel the
hydrodynamic damping: about -7.8e8 N s/rad for d_yp and +8.6e8 N s/rad for d_xq at full scale.
In the thesis's sign, damping needs d_xq > 0 and d_yp < 0: eq. 4.3 has that (with gains so
small, 1e7 N s/rad, that they add about 0.0007 to the damping ratio), section 3.6.1's
``d_yp <= 0`` too, and Appendix D's ``-1e7 [0 1; 1 0; ...]`` has one of the two wrong.
The thesis's definiteness argument (eq. 3.27, eigenvalues of the non-symmetric D_rpd^5) is not
sufficient: the symmetric part of D_rpd^5 is indefinite whatever the signs (the force terms
-d_yp, -d_xq sit off the diagonal), so only the closed-loop eigenvalues decide;
:mod:`posmoor.control.stability` computes them and checks this sign numerically.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

Array = NDArray[np.float64]


def deep_thruster_map(l_z: float) -> Array:
    """(6, 3) map from a horizontal thrust [X, Y, N] at depth l_z to the 6-DOF load on the rig.

    ``[X, Y, 0, -l_z Y, l_z X, N]`` (r x F with r_z = l_z, z down; thesis eq. 3.25c-d with
    the sign of errata 23). The same for every thruster at that depth, whatever the
    allocation: T(alpha) of eight thrusters at one depth has rank 3 in 5 DOF.

    Parameters
    ----------
    l_z : float
        Depth of the thrusters below the waterline (origin CO), positive down. [m]
    """
    B = np.zeros((6, 3))
    B[0, 0] = 1.0
    B[1, 1] = 1.0
    B[5, 2] = 1.0
    B[3, 1] = -l_z
    B[4, 0] = l_z
    return B


def rpd_matrix(d_xq: float, d_yp: float) -> Array:
    """D_rpd (3, 2): ``[tau_x, tau_y, tau_n] = D_rpd [p, q]`` (posmoor sign, module docstring)."""
    return np.array([[0.0, d_xq], [d_yp, 0.0], [0.0, 0.0]])


def damping_signs(l_z: float) -> tuple[float, float]:
    """Signs of (d_xq, d_yp) that damp pitch and roll for thrusters at depth l_z. [-]"""
    s = float(np.sign(l_z)) if l_z != 0.0 else 0.0
    return -s, s


def rpd_gains_from_damping(
    added_roll: float,
    added_pitch: float,
    l_z: float,
    roll_mode: tuple[float, float],
    pitch_mode: tuple[float, float],
) -> tuple[float, float]:
    """d_xq, d_yp that add the given damping ratios to the pitch and roll modes.

    Inverts ``dzeta_roll = l_z d_yp / (2 w m)`` and ``dzeta_pitch = -l_z d_xq / (2 w m)``
    (module docstring), which picks the damping sign for either thruster depth.

    Parameters
    ----------
    added_roll, added_pitch : float
        Damping ratios to add. [-]
    l_z : float
        Thruster depth, z down. [m]
    roll_mode, pitch_mode : (float, float)
        (w_n [rad/s], modal inertia [kg m^2]) of the moored roll and pitch modes.

    Returns
    -------
    (d_xq, d_yp) : floats
        [N s/rad]
    """
    if l_z == 0.0:
        if added_roll or added_pitch:
            raise ValueError(
                "control.thruster_depth = 0: thrusters in the waterplane give no "
                "roll or pitch moment; roll-pitch damping cannot act"
            )
        return 0.0, 0.0
    w_r, m_r = roll_mode
    w_p, m_p = pitch_mode
    d_yp = 2.0 * added_roll * w_r * m_r / l_z
    d_xq = -2.0 * added_pitch * w_p * m_p / l_z
    return d_xq, d_yp


class RollPitchDamping:
    """The RPD law with optional acceleration feedback (thesis eq. 3.22, 3.39).

    ``tau_h = D_rpd [p, q] + K_acc [p_dot, q_dot]``, where the angular accelerations come
    from a filtered differentiator ``s / (T_f s + 1)`` on the rates (states p_f, q_f:
    ``p_f' = (p - p_f) / T_f``, ``p_dot ~ (p - p_f) / T_f``). In posmoor's sign, adding
    roll inertia needs K_acc[1, 0] = +dI/l_z (the moment -l_z K p_dot acts like inertia).

    Parameters
    ----------
    D_rpd : (3, 2) array
        [N s/rad]
    K_acc : (3, 2) array or None
        [N s^2/rad]
    filter_time : float
        T_f. [s]
    """

    STATE = ("pq_f",)  # mutable state, for checkpoints

    def __init__(self, D_rpd: Array, K_acc: Array | None = None, filter_time: float = 2.0):
        self.D_rpd = np.asarray(D_rpd, dtype=float)
        self.K_acc = None if K_acc is None else np.asarray(K_acc, dtype=float)
        self.filter_time = float(filter_time)
        self.pq_f: Array | None = None

    def reset(self, pq0: Array | None = None) -> None:
        self.pq_f = None if pq0 is None else np.asarray(pq0, dtype=float).copy()

    def force(self, pq: Array, dt: float) -> Array:
        """[tau_x, tau_y, tau_n] for the rates pq = [p, q] [rad/s]; advances the filter. [N, N m]"""
        pq = np.asarray(pq, dtype=float)
        tau = self.D_rpd @ pq
        if self.K_acc is not None:
            if self.pq_f is None:
                self.pq_f = pq.copy()
            acc = (pq - self.pq_f) / self.filter_time
            tau = tau + self.K_acc @ acc
            # exact discretisation of the first-order filter over the sample time
            a = np.exp(-dt / self.filter_time)
            self.pq_f = a * self.pq_f + (1.0 - a) * pq
        return tau
