"""Wind feed-forward, thesis eq. 3.20: tau_wff = -K_wind tau_wind_hat (horizontal part).

The estimate uses the same coefficient model as the plant (thesis eq. 2.11,
:func:`posmoor.environment.wind.wind_load`), from a wind measurement or the scenario's mean.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from posmoor.environment.wind import wind_load

Array = NDArray[np.float64]


def wind_feedforward(
    speed: float,
    direction: float,
    psi: float,
    nu_h: Array,
    coeffs: dict,
    areas,
    rho_air: float,
    gain: float,
) -> Array:
    """Horizontal feed-forward force ``-K_wind [X_w, Y_w, N_w]`` in body axes. [N, N m]

    Only surge, sway and yaw are countered: the thrusters cannot cancel the wind heel
    moment. (A sway thrust at depth l_z opposing a wind force at height h above the
    waterline adds its roll moment to the wind's rather than cancelling it.)

    Parameters
    ----------
    speed : float
        Wind speed over ground at 10 m. [m/s]
    direction : float
        Going-to direction of the wind, clockwise from North (conventions.md). [rad]
    psi : float
        Heading of the rig. [rad]
    nu_h : (3,) array
        [u, v, r] of the rig, so that the relative wind is used as in the plant. [m/s, rad/s]
    coeffs : dict
        :func:`posmoor.environment.wind.load_wind_coefficients`.
    areas : WindAreas
        The vessel's wind areas (``plant.vessel.wind``).
    rho_air : float
        [kg/m^3]
    gain : float
        K_wind in [0, 1]. [-]
    """
    if areas is None or gain == 0.0 or speed <= 0.0:
        return np.zeros(3)
    u_w = speed * np.cos(direction - psi)
    v_w = speed * np.sin(direction - psi)
    tau = wind_load(
        nu_h[0] - u_w,
        nu_h[1] - v_w,
        coeffs,
        areas.frontal_area,
        areas.lateral_area,
        areas.frontal_height,
        areas.lateral_height,
        areas.length_overall,
        rho_air,
    )
    return -gain * np.array([tau[0], tau[1], tau[5]])
