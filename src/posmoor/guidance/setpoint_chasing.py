"""Optimal setpoint chasing on a structural reliability criterion (thesis sec. 3.7, eq. 3.45-3.50).

Fang and Blanke (2011) and Fang et al. (2013): move the position (and heading) setpoint so that
the reliability indices of the lines (eq. 3.47, :mod:`posmoor.guidance.reliability`) meet their
target, from the tensions linearised about the present working point; errata 21 re-derived.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray
from pydantic import BaseModel, ConfigDict, Field, model_validator
from scipy import optimize

from posmoor.analysis.extremes import (
    MIN_PEAKS,
    STORM_DURATION,
    MovingWindowExtremes,
    extreme_by_gust_factor,
    gust_factor,
)
from posmoor.guidance.reliability import reliability_index
from posmoor.mooring.system import MooringSystem
from posmoor.signals import U_LOAD6, U_POS3, U_POS6, Bus, Port, Signal

Array = NDArray[np.float64]

__all__ = [
    "ChasingObjective",
    "LinearisedReliability",
    "SetpointChasingBlock",
    "SetpointChasingConfig",
    "chasing_objective",
    "check_threshold",
    "check_window",
    "intact_index",
    "linearise_reliability",
    "numerical_optimum",
    "optimal_increment",
    "polar_optimum",
    "quasi_static_indices",
    "steady_position",
    "validate",
]

#: Horizontal DOFs [x, y, psi] in a 6-vector (conventions.md order).
H = (0, 1, 5)


def _wrap(a: float) -> float:
    return float((a + math.pi) % (2.0 * math.pi) - math.pi)


# --------------------------------------------------------------------------------------------
# Configuration
# --------------------------------------------------------------------------------------------


class SetpointChasingConfig(BaseModel):
    """Setpoint chasing (thesis eq. 3.45-3.50) as a slow guidance block.

    The checks that need the mooring system (a threshold above the intact index) and the sea
    state (a statistics window shorter than ``MIN_PEAKS`` wave periods) are in
    :func:`check_threshold` and :func:`check_window`, called by the block's ``reset``; the
    window check (and sample_time against dt) also by :func:`validate`, before the run.
    """

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False, validate_assignment=True)

    sample_time: float = Field(
        1.0,
        gt=0.0,
        le=60.0,
        description="Sampling step of the tension, position and thrust statistics [s], in "
        "(0, 60]; a multiple of the scenario's dt",
    )
    update_interval: float = Field(
        60.0,
        gt=0.0,
        le=3600.0,
        description="Time between two setpoint updates [s], in (0, 3600]; a multiple of "
        "sample_time (slow against the moored periods of 100-200 s is the intent)",
    )
    window: float = Field(
        1200.0,
        gt=0.0,
        le=86400.0,
        description="Length of the moving statistics window [s], in (0, 86400]; at least "
        "MIN_PEAKS = 20 wave periods (checked against the sea state)",
    )
    threshold: float = Field(
        3.0,
        ge=0.0,
        le=50.0,
        description="Reliability threshold delta_s [-], in [0, 50]; must lie below the intact "
        "index of the spread (checked against the mooring system)",
    )
    target_index: float | None = Field(
        None,
        gt=0.0,
        le=50.0,
        description="Target index delta_c of eq. 3.48 [-], in (0, 50]; null: per update, the "
        "largest index an intact line has with the rig at the operating point",
    )
    weights: list[float] | None = Field(
        None, description="Weight alpha_i >= 0 of each line in eq. 3.48 [-]; null: all 1"
    )
    thrust_weight: float = Field(
        0.0,
        ge=0.0,
        le=1e6,
        description="Weight w_T of the squared mean thrust, scaled by thrust_scale, against "
        "the reliability shortfall [-], in [0, 1e6]; 0: reliability only",
    )
    thrust_scale: float = Field(
        1e6, gt=0.0, le=1e9, description="Thrust F_ref that makes the thrust term one [N]"
    )
    yaw_moment_arm: float = Field(
        50.0,
        gt=0.0,
        le=1000.0,
        description="Arm L_ref turning the yaw moment into a force in the thrust term [m]",
    )
    safety_radius: float = Field(
        20.0,
        gt=0.0,
        le=1000.0,
        description="Radius around the operating point the setpoint stays within [m], in "
        "(0, 1000] (the geometric task of thesis sec. 3.9)",
    )
    max_step: float = Field(
        2.0, gt=0.0, le=100.0, description="Largest setpoint move per update [m], in (0, 100]"
    )
    yaw: bool = Field(False, description="Chase the heading too (the extension after eq. 3.50)")
    max_yaw_offset_deg: float = Field(
        10.0,
        gt=0.0,
        le=90.0,
        description="Largest heading setpoint away from the operating heading [deg], (0, 90]",
    )
    max_yaw_step_deg: float = Field(
        1.0, gt=0.0, le=30.0, description="Largest heading move per update [deg], in (0, 30]"
    )
    operating_point: list[float] = Field(
        [0.0, 0.0],
        min_length=2,
        max_length=2,
        description="Operating point [x, y] (NED, e.g. above the wellhead) [m]",
    )
    operating_heading_deg: float = Field(
        0.0, ge=-360.0, le=360.0, description="Operating heading [deg]"
    )
    mbl_cov: float = Field(
        0.1,
        gt=0.0,
        le=0.5,
        description="Coefficient of variation of the breaking strength [-], in (0, 0.5]",
    )
    route: Literal["weibull", "gust"] = Field(
        "weibull",
        description="Storm extreme from the window: Weibull peaks and Gumbel (eq. 3.42-3.43) "
        "or the gust factor (eq. 3.44)",
    )
    storm_duration: float = Field(
        STORM_DURATION, gt=0.0, le=86400.0, description="Duration the extreme refers to [s]"
    )
    gust_factor: float = Field(
        3.7,
        ge=0.0,
        le=10.0,
        description="Gust factor k of eq. 3.44 used when the window holds fewer than "
        "MIN_CYCLES = 10 tension cycles to count (thesis: k = 3-4) [-], in [0, 10]",
    )
    update_mode: Literal["absolute", "incremental"] = Field(
        "absolute",
        description="absolute: setpoint = mean position + optimal increment (eq. 3.50 with "
        "eta_0 the working point), for a positioning loop with integral action; incremental: "
        "setpoint += optimal increment, which also works off the static offset of a loop "
        "without integral action, but integrates and so wants a slow update_interval",
    )

    follow_tolerance: float | None = Field(
        5.0,
        gt=0.0,
        le=1000.0,
        description="absolute mode: largest mean offset |mean position - setpoint| of the rig "
        "over the window for which the loop counts as following its setpoint [m], in "
        "(0, 1000]; beyond it the setpoint is not moved further from the rig (only back "
        "towards it); null: no check",
    )

    @model_validator(mode="after")
    def _check(self) -> SetpointChasingConfig:
        k = self.update_interval / self.sample_time
        if abs(k - round(k)) > 1e-9:
            raise ValueError(
                f"update_interval = {self.update_interval} s must be a whole multiple of "
                f"sample_time = {self.sample_time} s"
            )
        if self.window < self.update_interval:
            raise ValueError(
                f"window = {self.window} s is shorter than update_interval = "
                f"{self.update_interval} s; allowed: window >= update_interval"
            )
        if self.weights is not None and any(w < 0.0 for w in self.weights):
            raise ValueError(f"weights = {self.weights}: every alpha_i must be >= 0")
        if self.target_index is not None and self.target_index <= self.threshold:
            raise ValueError(
                f"target_index = {self.target_index} must exceed threshold = {self.threshold}"
            )
        return self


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


# --------------------------------------------------------------------------------------------
# Objective (eq. 3.48, errata 21) and its optimum (eq. 3.46, 3.49)
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class ChasingObjective:
    """The setpoint-chasing objective of eq. 3.48, re-derived (errata 21), with a thrust term.

    For an increment ``dz`` of the rig's mean position from the working point z0::

        L(dz) = sum_i alpha_i (delta_c,i - delta_i(dz))^2  +  w_T |W r(dz)|^2        (3.48)
        delta_i(dz) = delta0_i + grad_i . dz                                          (3.45)
        r(dz) = -(f_env + f_moor(z0)) + K dz

    The first sum is eq. 3.48a with the margin ``delta_m,i = delta_c,i - delta_i``: the
    weighted squared shortfall of each line's index from its target (the printed 3.48b,
    ``sum alpha_i (delta_c,i^2 - delta_i^2)``, misplaces the square). With the target at or
    above every index, the lines of lowest index have the largest shortfall and dominate, so
    minimising L raises the smallest index (the weights alpha_i can stress them more).
    ``r`` is the mean thrust (NED [X, Y, N]) that holds the rig against the mean
    environmental load f_env and the mooring, linearised with the stiffness K; ``W =
    diag(1, 1, 1 / L_ref) / F_ref``. With w_T = 0 this is Fang and Blanke's objective; w_T > 0
    trades reliability for thrust (the mooring carries more of the load).

    L is the quadratic ``dz^T A dz + 2 b^T dz + c`` with

        A = sum_i alpha_i grad_i grad_i^T + w_T K^T W^2 K
        b = -sum_i alpha_i e_i grad_i + w_T K^T W^2 r0,      e_i = delta_c,i - delta0_i

    and its stationary point ``dz* = -A^-1 b`` is the closed-form optimum. In 2 DOF with
    w_T = 0 and the polar form ``dz = dr [cos beta, sin beta]`` it is eq. 3.46 with the
    constants of eq. 3.49 (see :func:`polar_optimum`).

    Attributes
    ----------
    lin : LinearisedReliability
    target : (n,) array
        delta_c,i. [-]
    weights : (n,) array
        alpha_i (0 for broken lines). [-]
    r0 : (m,) array
        Mean thrust at the working point, NED. [N, N m]
    K : (m, m) array
        d r / d z: the NED mooring stiffness. [N/m, N/rad, N m/m, N m/rad]
    w_thrust : float
        w_T. [-]
    W : (m,) array
        Diagonal of W. [1/N, 1/(N m)]
    """

    lin: LinearisedReliability
    target: Array
    weights: Array
    r0: Array
    K: Array
    w_thrust: float
    W: Array

    @property
    def shortfall0(self) -> Array:
        """e_i = delta_c,i - delta0_i (0 for broken lines). [-]"""
        return np.where(self.lin.active, self.target - self.lin.delta0, 0.0)

    def value(self, dz: ArrayLike) -> float:
        """L(dz), evaluated line by line (not through A, b: an independent path). [-]"""
        dz = np.asarray(dz, dtype=float)
        g = self.lin.grad
        m = self.shortfall0 - g @ dz
        r = (self.r0 + self.K @ dz) * self.W
        return float(np.sum(self.weights * m * m) + self.w_thrust * (r @ r))

    def gradient(self, dz: ArrayLike) -> Array:
        """dL/d dz, line by line. [1/m, 1/rad]"""
        dz = np.asarray(dz, dtype=float)
        g = self.lin.grad
        m = self.shortfall0 - g @ dz
        r = (self.r0 + self.K @ dz) * self.W
        return -2.0 * (self.weights * m) @ g + 2.0 * self.w_thrust * self.K.T @ (self.W * r)

    def quadratic(self) -> tuple[Array, Array, float]:
        """(A, b, c) with L = dz^T A dz + 2 b^T dz + c."""
        g, a, e = self.lin.grad, self.weights, self.shortfall0
        W2 = self.W**2
        A = (g * a[:, None]).T @ g + self.w_thrust * self.K.T @ (W2[:, None] * self.K)
        b = -(a * e) @ g + self.w_thrust * self.K.T @ (W2 * self.r0)
        c = float(np.sum(a * e * e) + self.w_thrust * np.sum(W2 * self.r0**2))
        return A, b, c

    def stationary_point(self) -> Array:
        """Closed-form optimum dz* = -A^-1 b of the quadratic. [m, rad]"""
        A, b, _ = self.quadratic()
        return -np.linalg.solve(A, b)


def chasing_objective(
    lin: LinearisedReliability,
    *,
    target: ArrayLike | None = None,
    weights: ArrayLike | None = None,
    f_env: ArrayLike | None = None,
    system: MooringSystem | None = None,
    thrust_weight: float = 0.0,
    thrust_scale: float = 1e6,
    yaw_moment_arm: float = 50.0,
) -> ChasingObjective:
    """Build the objective of eq. 3.48 at a linearisation.

    Parameters
    ----------
    lin : LinearisedReliability
    target : float or (n,) array_like, optional
        delta_c; default the largest index of the intact lines at the working point.
    weights : (n,) array_like, optional
        alpha_i; default 1 (broken lines get 0 whatever is given).
    f_env : (3,) array_like, optional
        Mean environmental load [X, Y, N] in NED axes (needed with ``thrust_weight`` > 0).
        [N, N m]
    system : MooringSystem, optional
        For the mooring load and stiffness at the working point (thrust term).
    thrust_weight, thrust_scale, yaw_moment_arm : float
        w_T [-], F_ref [N], L_ref [m].

    Returns
    -------
    ChasingObjective
    """
    n, m = lin.grad.shape
    act = lin.active
    tgt = (
        np.full(n, np.nanmax(lin.delta0))
        if target is None
        else np.broadcast_to(np.asarray(target, float), (n,)).copy()
    )
    a = np.ones(n) if weights is None else np.asarray(weights, dtype=float).copy()
    if a.shape != (n,):
        raise ValueError(f"weights: {a.size} values for {n} lines; one alpha_i per line")
    a = np.where(act, a, 0.0)
    idx = [0, 1, 5][:m]
    W = (np.array([1.0, 1.0, 1.0 / yaw_moment_arm]) / thrust_scale)[:m]
    if thrust_weight > 0.0:
        if system is None or f_env is None:
            raise ValueError("thrust_weight > 0 needs the mooring system and f_env")
        f_moor = system.force_earth(lin.eta0, act)[idx]
        K = system.stiffness(lin.eta0, act)[np.ix_(idx, idx)]
        r0 = -(np.asarray(f_env, dtype=float)[:m] + f_moor)
    else:
        r0, K = np.zeros(m), np.zeros((m, m))
    return ChasingObjective(lin, tgt, a, r0, K, float(thrust_weight), W)


def polar_optimum(obj: ChasingObjective) -> tuple[float, float]:
    """The 2-DOF optimum in the thesis' polar form, eq. 3.46 with eq. 3.49 corrected.

    With ``c_i``, ``beta_i0`` of eq. 3.45 (:class:`LinearisedReliability`), ``sigma_i = s_i``
    and ``e_i = delta_c,i - delta_i`` (w_T = 0)::

        K11 = sum_i alpha_i c_i / sigma_i e_i cos beta_i0        (3.49a, bracket corrected)
        K12 = sum_i alpha_i c_i / sigma_i e_i sin beta_i0        (3.49b, bracket corrected)
        K21 = sum_i alpha_i c_i^2 / sigma_i^2 cos^2 beta_i0      (3.49c)
        K22 = sum_i alpha_i c_i^2 / sigma_i^2 sin beta_i0 cos beta_i0   (3.49d, squared c_N)
        K23 = sum_i alpha_i c_i^2 / sigma_i^2 sin^2 beta_i0      (3.49e)
        beta = atan2(K11 K23 - K12 K22, K21 K12 - K11 K22)       (3.46b, quadrant by atan2)
        dr = -(K11 sin beta + K12 cos beta)
             / (K21 sin^2 beta + 2 K22 sin beta cos beta + K23 cos^2 beta)   (3.46a)

    ``dL/d dr = 0`` at fixed beta gives 3.46a; the minus sign is there because delta falls as
    the tension rises (eq. 3.47): with it, dr > 0 along the 3.46b direction whenever the
    objective improves. The N-th terms the thesis writes apart are the same as the others.

    Returns
    -------
    (float, float)
        dr [m] and beta [rad] (NED, from the x-axis); ``dr [cos beta, sin beta]`` equals
        ``obj.stationary_point()`` for w_T = 0.
    """
    if obj.lin.grad.shape[1] != 2:
        raise ValueError("polar_optimum: the polar form is the 2-DOF (no yaw) case")
    if obj.w_thrust != 0.0:
        raise ValueError("polar_optimum: eq. 3.46 has no thrust term (thrust_weight = 0)")
    lin, a, e = obj.lin, obj.weights, obj.shortfall0
    c_s = np.where(lin.active, lin.c / lin.scale, 0.0)
    cb, sb = np.cos(lin.beta0), np.sin(lin.beta0)
    K11 = np.sum(a * c_s * e * cb)
    K12 = np.sum(a * c_s * e * sb)
    K21 = np.sum(a * c_s**2 * cb**2)
    K22 = np.sum(a * c_s**2 * sb * cb)
    K23 = np.sum(a * c_s**2 * sb**2)
    beta = math.atan2(K11 * K23 - K12 * K22, K21 * K12 - K11 * K22)
    s, c = math.sin(beta), math.cos(beta)
    dr = -(K11 * s + K12 * c) / (K21 * s * s + 2.0 * K22 * s * c + K23 * c * c)
    return float(dr), float(beta)


def optimal_increment(
    obj: ChasingObjective, center: ArrayLike | None = None, radius: float = math.inf
) -> Array:
    """Closed-form optimum of the quadratic objective with the position inside a circle.

    Minimise L(dz) subject to ``|dz_h - center| <= radius`` (dz_h the [x, y] part; a heading
    part is free). The heading is eliminated first (its optimum is linear in dz_h: Schur
    complement of A), which leaves a 2-D trust-region problem
    ``min y^T A_s y + 2 g^T y, |y| <= R`` in ``y = dz_h - center``; its solution is the
    stationary point if that lies inside, else ``y = -(A_s + lambda I)^-1 g`` with the one
    ``lambda > 0`` giving ``|y| = R`` (Moré and Sorensen 1983: ``|y(lambda)|`` falls
    monotonically for A_s positive definite), found by Brent's method.

    Parameters
    ----------
    obj : ChasingObjective
    center : (2,) array_like, optional
        Centre of the circle relative to the working point (the operating point minus z0). [m]
    radius : float
        Safety radius. [m]

    Returns
    -------
    (m,) ndarray
        dz. [m, rad]
    """
    A, b, _ = obj.quadratic()
    m = b.size
    ctr = np.zeros(2) if center is None else np.asarray(center, dtype=float)
    # Reduce the heading: for fixed dz_h, dL/dpsi = 0 gives psi = -(b_p + A_ph dz_h) / A_pp.
    if m == 3:
        App, Aph, bp = A[2, 2], A[2, :2], b[2]
        As = A[:2, :2] - np.outer(Aph, Aph) / App
        bs = b[:2] - Aph * bp / App
    else:
        As, bs = A, b
    g = bs + As @ ctr
    y = -np.linalg.solve(As, g)
    if np.hypot(*y) > radius:
        lam_min = float(np.linalg.eigvalsh(As)[0])
        f = lambda lam: float(np.hypot(*np.linalg.solve(As + lam * np.eye(2), g))) - radius
        hi = max(1.0, np.linalg.norm(g) / radius)
        while f(hi) > 0.0:
            hi *= 2.0
        lam = optimize.brentq(f, max(0.0, -lam_min) + 0.0, hi, xtol=1e-14 * hi, rtol=1e-15)
        y = -np.linalg.solve(As + lam * np.eye(2), g)
    dzh = ctr + y
    if m == 3:
        return np.array([dzh[0], dzh[1], -(bp + Aph @ dzh) / App])
    return dzh


def numerical_optimum(
    obj: ChasingObjective, center: ArrayLike | None = None, radius: float = math.inf
) -> Array:
    """The same optimum by a general-purpose minimiser (SLSQP), to check the closed form.

    Works on ``obj.value`` and ``obj.gradient`` (line by line, not through A and b), with the
    circle as an inequality constraint; the variables are scaled by the working point's index
    sensitivity so that the tolerances are relative. [m, rad]
    """
    m = obj.lin.grad.shape[1]
    ctr = np.zeros(2) if center is None else np.asarray(center, dtype=float)
    # Scale: one unit of u changes the most sensitive index by about 1.
    sc = 1.0 / np.maximum(np.max(np.abs(obj.lin.grad), axis=0), 1e-12)
    fun = lambda u: obj.value(u * sc)
    jac = lambda u: obj.gradient(u * sc) * sc
    cons = []
    if math.isfinite(radius):
        cons = [
            {
                "type": "ineq",
                "fun": lambda u: (radius**2 - np.sum((u[:2] * sc[:2] - ctr) ** 2)) / radius**2,
                "jac": lambda u: (
                    np.r_[-2.0 * (u[:2] * sc[:2] - ctr) * sc[:2], np.zeros(m - 2)] / radius**2
                ),
            }
        ]
    res = optimize.minimize(
        fun,
        np.zeros(m),
        jac=jac,
        method="SLSQP",
        constraints=cons,
        options={"ftol": 1e-16, "maxiter": 500},
    )
    # SLSQP stops on the objective's change; a BFGS polish on the exact gradient
    # (BFGS from its answer) brings the unconstrained point to machine-level agreement.
    if not cons:
        res = optimize.minimize(fun, res.x, jac=jac, method="BFGS", options={"gtol": 1e-13})
    return res.x * sc


# --------------------------------------------------------------------------------------------
# Static closed loop (for analysis and tests)
# --------------------------------------------------------------------------------------------


def steady_position(
    system: MooringSystem,
    f_env: ArrayLike,
    setpoint: ArrayLike,
    stiffness: ArrayLike | None = None,
    active: ArrayLike | None = None,
    tol: float = 1e-6,
) -> Array:
    """Mean rig position [x, y, psi] under a mean load with a positioning loop on a setpoint.

    ``stiffness`` None: a loop with integral action holds the rig at the setpoint. Otherwise
    the loop is a proportional (PD) one, ``f_thr = K_c (setpoint - z)`` in NED, and the rig
    sits where ``f_moor(z) + f_env + K_c (setpoint - z) = 0``; solved as a fixed point of
    ``MooringSystem.equilibrium`` under the load ``f_env + f_thr(z)`` (it contracts by
    ``K_c / (K_moor + K_c)`` per iteration).

    Parameters
    ----------
    system : MooringSystem
    f_env : (3,) array_like
        Mean environmental load [X, Y, N], NED. [N, N m]
    setpoint : (3,) array_like
        [x, y, psi]. [m, rad]
    stiffness : (3,) or (3, 3) array_like, optional
        K_c. [N/m, N/m, N m/rad]

    Returns
    -------
    (3,) ndarray
        [x, y, psi]. [m, rad]
    """
    sp = np.asarray(setpoint, dtype=float)
    if stiffness is None:
        return sp.copy()
    Kc = np.asarray(stiffness, dtype=float)
    Kc = np.diag(Kc) if Kc.ndim == 1 else Kc
    fe = np.asarray(f_env, dtype=float)
    act = None if active is None else np.asarray(active, dtype=bool)
    z = sp.copy()
    for _ in range(200):
        f_ned = fe + Kc @ (sp - z)
        # the load in body axes (the rotation by the heading is the chasing model's own)
        c, s = math.cos(z[2]), math.sin(z[2])
        body = np.array([c * f_ned[0] + s * f_ned[1], -s * f_ned[0] + c * f_ned[1], f_ned[2]])
        e = system.equilibrium(body, frame="body", active=act, eta0=_eta6(z), tol=1e-6)
        z_new = e[[0, 1, 5]]
        if np.max(np.abs(z_new - z)) < tol:
            return z_new
        z = z_new
    raise RuntimeError("steady_position: the fixed point did not converge (K_c too stiff?)")


# --------------------------------------------------------------------------------------------
# The block
# --------------------------------------------------------------------------------------------


class SetpointChasingBlock:
    """Slow guidance block: chases the setpoint on the lines' reliability (eq. 3.45-3.50).

    Every ``sample_time`` it pushes the true fairlead tensions ``line_tension`` (or a
    tension sensor's ``y_tension`` when one is in the loop), the rig's position
    (``position_input``: ``eta_hat``, or ``eta`` with ``control.feedback: true-state``) and
    the applied thrust ``tau_thrusters`` (one sample late, rotated to NED) into moving
    windows. Every ``update_interval`` it:

    1. estimates per line the storm extreme from the full window (:mod:`posmoor.analysis.
       extremes`) and keeps its dynamic part ``D_i = T_ex - mean`` and scatter ``sigma_ex``:
       route "weibull", Weibull peaks and Gumbel (eq. 3.42-3.43); when the window holds too
       few peaks (a moored rig's tension is dominated by its slow drift, 100-200 s, so a
       Weibull fit needs a window of some 20 surge periods) or with route "gust", the gust
       factor ``D = k sigma`` (eq. 3.44) with the Gaussian k and the Rayleigh scatter of
       ``storm_duration / T_z`` cycles, or the configured ``gust_factor`` and no scatter when
       the window holds fewer than ``MIN_CYCLES`` cycles; before the window is full and in a
       calm sea (sigma = 0): ``D = sigma_ex = 0``, the quasi-static index of the mean tension;
    2. takes the mean environmental load ``tau_env_mean`` ((6,) body axes, e.g.
       from an observer's bias or a wind/current model) when present, else estimates it from
       the window means as ``f_env = -(f_moor(mean position) + mean thrust)`` (the mean of
       the inertia and damping terms vanishes over a window in steady state);
    3. linearises the indices about the mean position and solves eq. 3.48 in closed form
       (:func:`optimal_increment`) within ``safety_radius`` of the operating point;
    4. moves the setpoint towards ``mean position + increment`` (``update_mode`` "absolute",
       eq. 3.50 with eta_0 the working point: for a loop with integral action, which puts the
       rig on its setpoint) or by the increment (``"incremental"``: eta_0 the present
       setpoint; a loop without integral action leaves a static offset, which the repeated
       increments work off), at most ``max_step`` [m] and ``max_yaw_step_deg`` per update,
       and keeps it in the safety circle around the operating point and the heading band.
       In "absolute" mode, when the window's mean position is more than
       ``follow_tolerance`` from the window's mean setpoint the loop is not following it
       (saturated thrusters, a ramped backstepping law): the setpoint is then only moved
       back towards the rig, never further away, so it does not walk out to the safety
       circle while the rig stays where it is.

    Writes ``setpoint`` (3,) [x, y, psi] and the same as ``eta_r`` (the
    reference model's input name, eq. 3.51c), ``reliability_index`` (n,) (NaN for a
    broken line), ``env_load_estimate`` (3,) NED [X, Y, N] and, for the backstepping
    block, ``line_tension_allowance`` (D_i) and ``line_index_scale`` (s_i) [N].

    Parameters
    ----------
    config : SetpointChasingConfig
    system : MooringSystem
        The catenary lines whose reliability is chased.
    wave_period : float or None
        Peak period Tp of the sea state (None: calm), for the window check. [s]
    position_input : str
        ``"eta_hat"`` (an observer's estimate) or ``"eta"`` (true state, when the scenario
        says ``control.feedback: true-state``).
    """

    name = "setpoint_chasing"
    STATE = (  # mutable state, for checkpoints
        "_tw", "_pw", "_fw", "_sw", "following", "_k", "setpoint", "allowance",
        "extreme_std", "delta", "f_env", "history",
    )  # fmt: skip

    def __init__(
        self,
        config: SetpointChasingConfig,
        system: MooringSystem | None,
        wave_period: float | None = None,
        position_input: str = "eta_hat",
    ):
        if system is None:
            raise ValueError("setpoint chasing needs catenary lines: mooring.layout is not set")
        self.config = config
        self.sample_time = float(config.sample_time)
        self.system = system
        self.wave_period = wave_period
        self.position_input = position_input
        self._every = int(round(config.update_interval / config.sample_time))
        n = system.n_lines
        h = lambda u, ln, rec=False: Signal((3,), ("dof_h",), u, ln, record=rec)  # noqa: E731
        line = lambda u, ln, rec=False: Signal((n,), ("line",), u, ln, record=rec)  # noqa: E731
        self.inputs = {
            position_input: Port((6,), U_POS6),
            # the tensions: a tension sensor's when there is one, else the true ones
            "y_tension": Port((n,), "N", optional=True),
            "line_tension": Port((n,), "N", optional=True),
            "line_active": Port((n,), "1", optional=True),
            "tau_thrusters": Port((6,), U_LOAD6, delayed=True, optional=True, default=0.0),
            # a slowly varying mean: last sample's value is as good (breaks a loop with the
            # block that estimates it from the setpoint's response)
            "tau_env_mean": Port((6,), U_LOAD6, delayed=True, optional=True),
        }
        self.outputs: dict[str, Signal] = {
            "setpoint": h(
                U_POS3, "setpoint from reliability-based chasing (thesis eq. 3.50)", True
            ),
            "reliability_index": line(
                "-", "reliability index of each line (thesis eq. 3.47)", True
            ),
            "eta_r": h(U_POS3, "setpoint handed to the reference model (eq. 3.51c)"),
            "env_load_estimate": h("N (X, Y), N m (N)", "mean environmental load, NED"),
            "line_tension_allowance": line("N", "dynamic tension allowance D_i"),
            "line_index_scale": line("N", "index scale s_i"),
        }
        self.setpoint = np.zeros(3)
        self.history: list[dict] = []

    # --- engine interface ---------------------------------------------------------------

    def reset(self, t0: float, bus: Bus) -> None:
        cfg = self.config
        n = self.system.n_lines
        if cfg.weights is not None and len(cfg.weights) != n:
            raise ValueError(
                f"weights = {cfg.weights}: {len(cfg.weights)} values for {n} lines; allowed: "
                f"one alpha_i >= 0 per line"
            )
        check_window(cfg.window, self.wave_period)  # also checked before the run by validate()
        self.op = np.array([*cfg.operating_point, math.radians(cfg.operating_heading_deg)])
        check_threshold(cfg.threshold, self.system, cfg.mbl_cov, operating_point=self.op)
        mk = lambda: MovingWindowExtremes(cfg.window, cfg.sample_time)  # noqa: E731
        self._tw = [mk() for _ in range(n)]
        self._pw = [mk() for _ in range(3)]  # x, y and unwrapped psi
        self._fw = [mk() for _ in range(3)]  # mean thrust X, Y (NED) and N
        self._sw = [mk() for _ in range(2)]  # setpoint x, y the loop was asked to follow
        self.following = True
        self._k = 0
        self._tension_input = next((k for k in ("y_tension", "line_tension") if k in bus), None)
        self._has_active = "line_active" in bus
        self._has_env = "tau_env_mean" in bus
        eta = bus[self.position_input]
        self.setpoint = self.op.copy()
        self.allowance = np.zeros(n)
        self.extreme_std = np.zeros(n)
        act = self._active(bus)
        self.delta = quasi_static_indices(self.system, eta, cfg.mbl_cov, active=act)
        self.f_env = np.zeros(3)
        self.history = []
        self._write(bus)

    def update(self, t: float, bus: Bus) -> None:
        eta = bus[self.position_input]
        if self._tension_input is not None:
            tens = bus[self._tension_input]
            for w, v in zip(self._tw, tens, strict=True):
                if np.isfinite(v):
                    w.push(v)
        psi = eta[5]
        if self._pw[2].n_samples:  # unwrap the heading against the window mean
            psi = self._pw[2].mean + _wrap(psi - self._pw[2].mean)
        for w, v in zip(self._pw, (eta[0], eta[1], psi), strict=True):
            w.push(v)
        tau = bus["tau_thrusters"]
        c, s = math.cos(eta[5]), math.sin(eta[5])
        f_ned = (c * tau[0] - s * tau[1], s * tau[0] + c * tau[1], tau[5])
        for w, v in zip(self._fw, f_ned, strict=True):
            w.push(v)
        for w, v in zip(self._sw, self.setpoint[:2], strict=True):
            w.push(v)
        self._k += 1
        if self._k % self._every == 0:
            self._chase(t, bus)
        self._write(bus)

    # --- internals ----------------------------------------------------------------------

    def _active(self, bus: Bus) -> NDArray[np.bool_]:
        act = self.system.active.copy()
        if self._has_active:
            act &= bus["line_active"] > 0.5
        return act

    def _statistics(self, act: NDArray[np.bool_]) -> None:
        """D_i and sigma_ex,i from the full windows (see the class notes for the fallbacks)."""
        cfg = self.config
        for i, w in enumerate(self._tw):
            self.allowance[i] = self.extreme_std[i] = 0.0
            if not act[i] or w.n_samples < w.capacity:
                continue
            if cfg.route == "weibull":
                try:
                    g = w.gumbel(cfg.storm_duration)
                    self.allowance[i] = max(g.mean - w.mean, 0.0)
                    self.extreme_std[i] = g.std
                    continue
                except ValueError:
                    pass  # too few peaks: the tension's slow drift dominates; gust factor
            sd = w.std
            if sd == 0.0:
                continue  # calm sea: the mean tension alone
            try:
                nn = cfg.storm_duration / w.tz()
                k = gust_factor(nn, "expected")
                self.extreme_std[i] = (
                    math.pi * sd / (math.sqrt(6.0) * math.sqrt(2.0 * math.log(nn)))
                )
            except ValueError:
                k = cfg.gust_factor  # fewer than MIN_CYCLES cycles: the configured k
            self.allowance[i] = float(extreme_by_gust_factor(0.0, sd, k))

    def _chase(self, t: float, bus: Bus) -> None:
        cfg, sysm = self.config, self.system
        act = self._active(bus)
        if not np.any(act):
            return
        self._statistics(act)
        z0 = np.array([w.mean for w in self._pw])
        yaw = cfg.yaw
        t_mean = np.array([w.mean if w.n_samples else np.nan for w in self._tw])
        t_mean = np.where(np.isfinite(t_mean) & act, t_mean, np.nan)
        lin = linearise_reliability(
            sysm,
            z0,
            cfg.mbl_cov,
            self.allowance,
            self.extreme_std,
            yaw=yaw,
            active=act,
            tension0=None if np.any(np.isnan(t_mean[act])) else np.where(act, t_mean, 0.0),
        )
        # Mean environmental load, NED [X, Y, N].
        if self._has_env:
            te = bus["tau_env_mean"][[0, 1, 5]]
            c, s = math.cos(z0[2]), math.sin(z0[2])
            self.f_env = np.array([c * te[0] - s * te[1], s * te[0] + c * te[1], te[2]])
        else:
            f_moor = sysm.force_earth(lin.eta0, act)[[0, 1, 5]]
            self.f_env = -(f_moor + np.array([w.mean for w in self._fw]))
        if cfg.target_index is not None:
            target = cfg.target_index
        else:
            intact = np.ones(sysm.n_lines, dtype=bool)
            target = float(
                np.nanmax(
                    quasi_static_indices(
                        sysm, self.op, cfg.mbl_cov, self.allowance, self.extreme_std, intact
                    )
                )
            )
        m = 3 if yaw else 2
        obj = chasing_objective(
            lin,
            target=target,
            weights=cfg.weights,
            f_env=self.f_env[:m],
            system=sysm,
            thrust_weight=cfg.thrust_weight,
            thrust_scale=cfg.thrust_scale,
            yaw_moment_arm=cfg.yaw_moment_arm,
        )
        dz = optimal_increment(obj, self.op[:2] - z0[:2], cfg.safety_radius)
        # absolute: move from the present setpoint towards z0 + dz; incremental: by dz
        if cfg.update_mode == "absolute":
            step = z0[:2] + dz[:2] - self.setpoint[:2]
        else:
            step = dz[:2].copy()
        nrm = float(np.hypot(*step))
        if nrm > cfg.max_step:
            step = step * (cfg.max_step / nrm)
        # absolute mode assumes the loop holds the rig on its setpoint; when the rig's mean
        # position is further than follow_tolerance from the mean of the setpoint over the
        # same window (what the loop was asked to follow; a following loop's lag behind a
        # moving setpoint does not count), the loop is not following (saturated thrusters, a
        # ramped law): the setpoint is not moved further from the rig (finding 4 of
        # docs/reliability-study.md), only back towards it.
        self.following = True
        if cfg.update_mode == "absolute" and cfg.follow_tolerance is not None:
            sp_mean = np.array([w.mean for w in self._sw])
            if float(np.hypot(*(z0[:2] - sp_mean))) > cfg.follow_tolerance:
                self.following = False
            lag = float(np.hypot(*(z0[:2] - self.setpoint[:2])))
            if not self.following:
                lag_new = float(np.hypot(*(z0[:2] - self.setpoint[:2] - step)))
                if lag_new >= lag:
                    step = np.zeros(2)
        sp = self.setpoint.copy()
        sp[:2] += step
        off = sp[:2] - self.op[:2]
        r = float(np.hypot(*off))
        if r > cfg.safety_radius:
            sp[:2] = self.op[:2] + off * (cfg.safety_radius / r)
        if yaw:
            dmax = math.radians(cfg.max_yaw_step_deg)
            dpsi = dz[2] if cfg.update_mode == "incremental" else _wrap(z0[2] + dz[2] - sp[2])
            sp[2] += float(np.clip(dpsi, -dmax, dmax))
            lim = math.radians(cfg.max_yaw_offset_deg)
            sp[2] = self.op[2] + float(np.clip(_wrap(sp[2] - self.op[2]), -lim, lim))
        self.setpoint = sp
        self.delta = np.where(act, lin.delta0, np.nan)
        self.history.append(
            {
                "t": t,
                "z0": z0,
                "dz": dz,
                "setpoint": sp.copy(),
                "following": self.following,
                "delta": self.delta.copy(),
                "f_env": self.f_env.copy(),
            }
        )
        if np.nanmin(self.delta) < cfg.threshold:
            k = int(np.nanargmin(self.delta))
            bus.events.append(
                (
                    t,
                    f"setpoint chasing: line {k + 1} reliability index "
                    f"{self.delta[k]:.3g} below threshold {cfg.threshold:g}",
                )
            )

    def _write(self, bus: Bus) -> None:
        bus["setpoint"] = self.setpoint
        bus["eta_r"] = self.setpoint
        bus["reliability_index"] = self.delta
        bus["env_load_estimate"] = self.f_env
        bus["line_tension_allowance"] = self.allowance
        s = np.sqrt((self.config.mbl_cov * self.system.mbl) ** 2 + self.extreme_std**2)
        bus["line_index_scale"] = s
