"""Reliability of the lines as a function of the rig's position (thesis eq. 3.47), linearised
about the working point, and the checks of a chasing configuration against the scenario.

Part of :mod:`posmoor.guidance.setpoint_chasing` (split along its seams, issue 10 item 6).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from posmoor.analysis.extremes import (
    MIN_PEAKS,
)
from posmoor.guidance.setpoint_chasing.config import (
    SetpointChasingConfig,
)
from posmoor.mooring.reliability import reliability_index
from posmoor.mooring.system import MooringSystem

Array = NDArray[np.float64]

# --------------------------------------------------------------------------------------------
# Reliability of the lines as a function of the rig's position
# --------------------------------------------------------------------------------------------


def _eta6(z: ArrayLike) -> Array:
    z = np.asarray(z, dtype=float)
    if z.shape == (6,):
        return z.copy()
    e = np.zeros(6)
    e[[0, 1, 5][: z.size]] = z
    return e


def _tensions(system: MooringSystem, eta: Array, active: NDArray[np.bool_]) -> Array:
    return np.array([s.t_fair for s in system.line_states(eta, active)])


def quasi_static_indices(
    system: MooringSystem,
    eta: ArrayLike,
    mbl_cov: float,
    allowance: ArrayLike = 0.0,
    extreme_std: ArrayLike = 0.0,
    active: ArrayLike | None = None,
) -> Array:
    """Reliability index of every line with the rig held at ``eta`` (eq. 3.47 + scatter).

    ``delta_i = (T_c,i - T_i(eta) - D_i) / sqrt(sigma_c,i^2 + sigma_ex,i^2)``: the mean tension
    is the quasi-static one at ``eta``; the dynamic part of the storm extreme, ``D_i = T_ex,i
    - T_i`` (``k_i sigma_i`` of eq. 3.44, or the Gumbel mean above the record's mean), and the
    scatter ``sigma_ex,i`` come from the tension statistics and are held. Broken lines: NaN.

    Parameters
    ----------
    system : MooringSystem
    eta : (3,) or (6,) array_like
        Rig position [x, y, psi] or a full eta. [m, rad]
    mbl_cov : float
        Coefficient of variation of the breaking strength (mean = the lines' MBL). [-]
    allowance, extreme_std : array_like
        D_i and sigma_ex,i per line or shared. [N]
    active : (n,) bool array_like, optional
        Intact lines (default the system's).

    Returns
    -------
    (n,) ndarray
        delta_i. [-]
    """
    act = system.active if active is None else np.asarray(active, dtype=bool)
    t = _tensions(system, _eta6(eta), act)
    d = reliability_index(system.mbl, mbl_cov, t + np.asarray(allowance, float), extreme_std)
    return np.where(act, d, np.nan)


@dataclass(frozen=True)
class LinearisedReliability:
    """Line indices linearised about a working point, thesis eq. 3.45 in vector form.

    ``delta_i(z) = delta0_i + grad_i . (z - z0)``, with ``grad_i = -(dT_i/dz) / s_i`` and
    ``s_i = sqrt(sigma_c,i^2 + sigma_ex,i^2)`` held (eq. 3.47). In the thesis' polar notation
    the tension sensitivity is ``dT_i/d[x, y] = c_i [sin beta_i0, cos beta_i0]``, so that an
    increment ``dr [cos beta, sin beta]`` gives ``c_i dr sin(beta + beta_i0)`` (eq. 3.45b with
    ``cos(90 deg - beta - beta_i0)``; the printed 3.45c has the sign of beta_i0 flipped).

    Attributes
    ----------
    z0 : (m,) array
        Working point [x, y] or [x, y, psi]. [m, rad]
    eta0 : (6,) array
        The same as a full eta. [m, rad]
    delta0 : (n,) array
        Index per line at the working point (NaN for a broken line). [-]
    grad : (n, m) array
        d delta_i / dz (zero rows for broken lines). [1/m, 1/rad]
    tension0, dtension : (n,) and (n, m) arrays
        Quasi-static mean tension at z0 [N] and its gradient [N/m, N/rad].
    scale : (n,) array
        s_i. [N]
    active : (n,) bool array
    """

    z0: Array
    eta0: Array
    delta0: Array
    grad: Array
    tension0: Array
    dtension: Array
    scale: Array
    active: NDArray[np.bool_]

    @property
    def c(self) -> Array:
        """Tension sensitivity c_i = |dT_i/d[x, y]| of eq. 3.45. [N/m]"""
        return np.hypot(self.dtension[:, 0], self.dtension[:, 1])

    @property
    def beta0(self) -> Array:
        """Mooring force angle beta_i0 of eq. 3.45 (from the y axis, see the class). [rad]"""
        return np.arctan2(self.dtension[:, 0], self.dtension[:, 1])


def linearise_reliability(
    system: MooringSystem,
    z0: ArrayLike,
    mbl_cov: float,
    allowance: ArrayLike = 0.0,
    extreme_std: ArrayLike = 0.0,
    *,
    yaw: bool = False,
    active: ArrayLike | None = None,
    step: float = 0.05,
    yaw_step: float = 1e-4,
    tension0: ArrayLike | None = None,
) -> LinearisedReliability:
    """Linearise the line indices about a working point (thesis eq. 3.45).

    The gradient is a central difference of the quasi-static fairlead tensions
    (``MooringSystem.line_states``), second-order accurate: with a 0.05 m step on lines of
    1.4 km its error is about 1e-7 of the gradient.

    Parameters
    ----------
    system : MooringSystem
    z0 : (2,), (3,) or (6,) array_like
        Working point: [x, y], [x, y, psi] or eta (heave, roll, pitch taken as 0). [m, rad]
    mbl_cov : float
        Coefficient of variation of the breaking strength. [-]
    allowance, extreme_std : array_like
        Dynamic part D_i of the storm extreme and its scatter sigma_ex,i (held). [N]
    yaw : bool
        Also linearise in psi (m = 3) for the heading extension.
    active : (n,) bool array_like, optional
        Intact lines.
    step, yaw_step : float
        Difference steps. [m], [rad]
    tension0 : (n,) array_like, optional
        Measured mean tension at the working point (the window mean) to use instead of the
        quasi-static one; the gradient is always the model's. [N]

    Returns
    -------
    LinearisedReliability
    """
    z = np.asarray(z0, dtype=float)
    psi0 = float(z[2]) if z.size == 3 else (float(z[5]) if z.size == 6 else 0.0)
    eta0 = np.array([z[0], z[1], 0.0, 0.0, 0.0, psi0])
    act = system.active.copy() if active is None else np.asarray(active, dtype=bool)
    idx = [0, 1, 5] if yaw else [0, 1]
    steps = [step, step, yaw_step][: len(idx)]
    dT = np.zeros((system.n_lines, len(idx)))
    for j, (k, h) in enumerate(zip(idx, steps, strict=True)):
        ep, em = eta0.copy(), eta0.copy()
        ep[k] += h
        em[k] -= h
        dT[:, j] = (_tensions(system, ep, act) - _tensions(system, em, act)) / (2.0 * h)
    t0 = _tensions(system, eta0, act) if tension0 is None else np.asarray(tension0, float)
    mu = system.mbl
    s = np.sqrt(
        (mbl_cov * mu) ** 2 + np.broadcast_to(np.asarray(extreme_std, float), mu.shape) ** 2
    )
    delta0 = np.where(act, (mu - t0 - np.asarray(allowance, float)) / s, np.nan)
    grad = np.where(act[:, None], -dT / s[:, None], 0.0)
    return LinearisedReliability(eta0[idx], eta0, delta0, grad, t0, dT, s, act)


def intact_index(
    system: MooringSystem,
    mbl_cov: float,
    allowance: ArrayLike = 0.0,
    extreme_std: ArrayLike = 0.0,
    operating_point: ArrayLike = (0.0, 0.0, 0.0),
) -> tuple[float, int]:
    """Smallest index of the intact spread with the rig held at the operating point.

    Held there by the thrusters, the mean tensions are the pretensions whatever the mean load,
    so this is the best the chasing can aim at near the operating point; the load enters
    through the dynamic allowance D_i and sigma_ex,i of the sea state.

    Returns
    -------
    (float, int)
        delta [-] and the 0-based line that has it.
    """
    intact = np.ones(system.n_lines, dtype=bool)
    d = quasi_static_indices(system, operating_point, mbl_cov, allowance, extreme_std, intact)
    k = int(np.nanargmin(d))
    return float(d[k]), k


def check_threshold(
    threshold: float,
    system: MooringSystem,
    mbl_cov: float,
    allowance: ArrayLike = 0.0,
    extreme_std: ArrayLike = 0.0,
    operating_point: ArrayLike = (0.0, 0.0, 0.0),
    field: str = "threshold",
) -> float:
    """Raise ValueError when a reliability threshold is above the intact index (unreachable).

    Returns
    -------
    float
        The intact index (see :func:`intact_index`). [-]
    """
    d, k = intact_index(system, mbl_cov, allowance, extreme_std, operating_point)
    if not threshold < d:
        raise ValueError(
            f"{field} = {threshold}: above the intact reliability index {d:.4g} of the "
            f"'{system.name}' spread at the operating point (line {k + 1}, mbl_cov = "
            f"{mbl_cov}); no setpoint can meet it; allowed: {field} < {d:.4g}"
        )
    return d


def check_window(window: float, wave_period: float | None, field: str = "window") -> None:
    """Raise ValueError for a statistics window shorter than ``MIN_PEAKS`` wave periods.

    The same rule as ``analysis.extremes.fit_weibull_series``: a Weibull fit needs at least
    ``MIN_PEAKS`` = 20 peaks, one per wave cycle at best. ``wave_period`` None (calm sea):
    no check (the block then falls back to the mean tension).
    """
    if wave_period is None or not wave_period > 0.0:
        return
    need = MIN_PEAKS * wave_period
    if window < need:
        raise ValueError(
            f"{field} = {window} s holds {window / wave_period:.3g} wave periods of "
            f"{wave_period:g} s; a Weibull fit needs at least {MIN_PEAKS} peaks; allowed: "
            f"{field} >= {need:g} s"
        )


def validate(config: SetpointChasingConfig, scenario: object | None) -> None:
    """Checks of a chasing configuration against its scenario, before the run (ValueError).

    For the engine's block building, so that a bad value is reported when the scenario is
    built rather than from ``Simulation.run``: the statistics window must hold at least
    ``MIN_PEAKS`` wave periods of the scenario's sea state (:func:`check_window`; the message
    names ``setpoint_chasing.window``, its value and the allowed minimum), and the
    ``sample_time`` must be a whole multiple of the scenario's ``dt``. A calm sea (no
    spectrum or Hs = 0) has no window minimum.
    """
    if scenario is None:
        return
    waves = getattr(scenario, "waves", None)
    tp = None
    if waves is not None and waves.spectrum != "none" and waves.hs > 0.0:
        tp = float(waves.tp)
    check_window(config.window, tp, field="setpoint_chasing.window")
    dt = getattr(scenario, "dt", None)
    if dt:
        k = config.sample_time / dt
        if abs(k - round(k)) > 1e-9 or round(k) < 1:
            raise ValueError(
                f"setpoint_chasing.sample_time = {config.sample_time} s is not a whole "
                f"multiple of dt = {dt} s; allowed: a multiple >= {dt} s"
            )
