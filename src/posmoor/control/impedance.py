"""Frequency response of the linearised controller as a mechanical impedance on the rig.

The PID + RPD law of :mod:`posmoor.control.stability`'s model seen by the rig's equation of
motion: it enters the RAO (:func:`posmoor.analysis.rao.rao`, ``impedance_extra``) beside the
mooring's restoring and damping (Faltinsen 1990 ch. 3; Fossen 2021 sec. 5.3).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

CArray = NDArray[np.complex128]

__all__ = ["controller_impedance"]


def controller_impedance(model, omega: ArrayLike) -> CArray:
    """Z(omega) of the linearised PID + roll-pitch damping: tau_6 = -Z eta (per e^{i omega t}).

    From the controller of :func:`posmoor.control.stability.closed_loop` (true states):
    tau_h = -(K_p + i omega K_d + K_i / (i omega)) eta_h + (i omega D_rpd + (i omega)^2 K_acc
    / (1 + i omega T_f)) [phi, theta], applied through the deep-thruster map.

    Parameters
    ----------
    model : posmoor.control.stability.StabilityModel
    omega : array_like
        [rad/s], > 0.

    Returns
    -------
    (nw, 6, 6) complex array
        [N/m, N/rad, ...]
    """
    from posmoor.control.pid import H as HDOF
    from posmoor.control.rpd import deep_thruster_map

    w = np.atleast_1d(np.asarray(omega, float))
    s = 1j * w[:, None, None]
    B6 = deep_thruster_map(model.l_z)
    Sh = np.zeros((3, 6))
    Sh[[0, 1, 2], list(HDOF)] = 1.0
    Spq = np.zeros((2, 6))
    Spq[[0, 1], [3, 4]] = 1.0
    pid = (model.Kp + s * model.Kd + model.Ki / s) @ Sh
    rpd = s * model.D_rpd
    if model.K_acc is not None:
        rpd = rpd + s**2 * model.K_acc / (1.0 + s * model.acc_filter_time)
    return B6 @ (pid - rpd @ Spq)
