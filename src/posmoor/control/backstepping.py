"""Backstepping position-mooring law that keeps every line's reliability index above a threshold.

Designed from the outline of thesis sec. 3.9 (eq. 3.53-3.54; Berntsen, Aamo and Leira 2006;
errata 22): a barrier Lyapunov function on the line reliability margins, an adaptive estimate
of the environmental bias, and a ramp f(delta) in [0, 1] that blends the law in and out.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray
from pydantic import BaseModel, ConfigDict, Field, model_validator

from posmoor.control.rpd import deep_thruster_map
from posmoor.guidance.setpoint_chasing import check_threshold
from posmoor.mooring.system import MooringSystem
from posmoor.signals import U_ACC3, U_LOAD6, U_POS3, U_POS6, U_VEL3, U_VEL6, Bus, Port, Signal
from posmoor.thrusters.rig import thrust_capacity as rig_thrust_capacity
from posmoor.thrusters.rig import thruster_depth, vessel_thrusters
from posmoor.vessel.kinematics import Rpsi

Array = NDArray[np.float64]

__all__ = [
    "BacksteppingBlock",
    "BacksteppingConfig",
    "BacksteppingGains",
    "barrier",
    "barrier_gains",
    "lyapunov",
    "lyapunov_along",
    "ramp",
    "reliability_margins",
    "saturate",
    "thrust_capacity",
    "validate",
]

H = [0, 1, 5]  # surge, sway, yaw in a 6-vector
#: control.feedback -> the (position, velocity) signals the law feeds back
_FEEDBACK = {"observer": ("eta_hat", "nu_hat"), "true-state": ("eta", "nu")}


def _wrap(a: float) -> float:
    return float((a + math.pi) % (2.0 * math.pi) - math.pi)


class BacksteppingConfig(BaseModel):
    """Reliability-constrained backstepping law (thesis eq. 3.53-3.54), in physical form."""

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False, validate_assignment=True)

    sample_time: float = Field(
        1.0,
        gt=0.0,
        le=10.0,
        description="Controller sample time [s], in (0, 10]; a multiple of dt",
    )
    threshold: float = Field(
        3.0,
        ge=0.0,
        le=50.0,
        description="Reliability threshold delta_s every line must stay above [-], in [0, 50]; "
        "below the intact index of the spread (checked against the mooring system)",
    )
    mbl_cov: float = Field(
        0.1,
        gt=0.0,
        le=0.5,
        description="Coefficient of variation of the breaking strength [-], in (0, 0.5] (used "
        "when no setpoint-chasing block publishes the index scale)",
    )
    barrier_margin: float = Field(
        1.0,
        gt=0.0,
        le=20.0,
        description="Margin m_on = delta - delta_s below which the barrier acts [-], in (0, 20]",
    )
    barrier_length: float = Field(
        5.0,
        gt=0.0,
        le=1000.0,
        description="Barrier gain as a length L_b: kappa = P_surge L_b^2 [m], in (0, 1000]; "
        "the larger, the earlier the barrier stops a rig pulled towards low reliability",
    )
    ramp_full: float = Field(
        1.0,
        ge=0.0,
        le=20.0,
        description="Smallest margin at and below which the law is fully on, f = 1 [-], in "
        "[0, 20]; must be >= barrier_margin",
    )
    ramp_off: float = Field(
        3.0,
        gt=0.0,
        le=1e3,
        description="Smallest margin at and above which the law is off, f = 0 (passive "
        "mooring) [-], in (0, 1000]; > ramp_full",
    )
    periods: list[float] = Field(
        [120.0, 120.0, 100.0],
        min_length=3,
        max_length=3,
        description="Closed-loop natural periods, surge, sway, yaw [s], each in (1, 5000]",
    )
    damping_ratio: float = Field(
        0.8, gt=0.0, lt=1.0, description="Closed-loop damping ratio zeta [-], in (0, 1)"
    )
    bias_gain: float = Field(
        0.1,
        ge=0.0,
        le=10.0,
        description="Adaptation gain of the bias estimate as a fraction of P [-], in [0, 10]; "
        "0: the bias is bus['tau_env_mean'] (or zero) and is not adapted",
    )
    setpoint: list[float] = Field(
        [0.0, 0.0],
        min_length=2,
        max_length=2,
        description="Fallback [x, y] NED when no reference model or chasing block runs [m]",
    )
    heading_deg: float = Field(0.0, ge=-360.0, le=360.0, description="Fallback heading [deg]")
    thruster_depth: float | None = Field(
        None,
        ge=-100.0,
        le=200.0,
        description="l_z of the thrusters, z down [m]; null: the CyberRig I azimuths (23 m "
        "full scale, Froude-scaled)",
    )
    gradient_step: float = Field(
        0.05, gt=0.0, le=5.0, description="Difference step of the tension gradient [m]"
    )
    max_thrust: float | None = Field(
        None,
        gt=0.0,
        le=1e9,
        description="Horizontal thrust capacity |(X, Y)| the demand is saturated at [N]; "
        "null: the bollard pull of the CyberRig I's eight 4 MW azimuths all aligned, 4.07 MN "
        "full scale (posmoor.thrusters.azimuth.cyberrig1_thrusters), Froude-scaled",
    )
    max_yaw_moment: float | None = Field(
        None,
        gt=0.0,
        le=1e12,
        description="Yaw moment capacity the demand is saturated at [N m]; null: the same "
        "azimuths' bollard pull times their arms |(x, y)|, 2.8e8 N m full scale",
    )
    bias_limit: float | None = Field(
        None,
        gt=0.0,
        le=1e9,
        description="Bound b_max of the bias estimate's projection, |b_X|, |b_Y| <= b_max [N] "
        "(the yaw moment bounded by max_yaw_moment); null: max_thrust, beyond which a "
        "compensation could not be delivered anyway",
    )
    stats_blend_time: float = Field(
        60.0,
        ge=0.0,
        le=3600.0,
        description="Time over which a new line_tension_allowance / line_index_scale of the "
        "chasing block is blended in (rate limit) [s], in [0, 3600]; its update_interval "
        "(default 60 s) keeps the margins continuous; 0: taken at once",
    )

    @model_validator(mode="after")
    def _check(self) -> BacksteppingConfig:
        for name, t in zip(("surge", "sway", "yaw"), self.periods, strict=True):
            if not 1.0 < t <= 5000.0:
                raise ValueError(f"periods: the {name} period {t} s is outside (1, 5000] s")
        if self.ramp_full < self.barrier_margin:
            raise ValueError(
                f"ramp_full = {self.ramp_full} is below barrier_margin = {self.barrier_margin}: "
                "the barrier would act where the law is ramped down, and the Lyapunov argument "
                "fails; allowed: ramp_full >= barrier_margin"
            )
        if self.ramp_off <= self.ramp_full:
            raise ValueError(f"ramp_off = {self.ramp_off} must exceed ramp_full = {self.ramp_full}")
        return self


# --------------------------------------------------------------------------------------------
# Pure functions
# --------------------------------------------------------------------------------------------


def ramp(margin: float, full: float, off: float) -> float:
    """Ramp f of eq. 3.54 of the smallest margin: 1 at and below ``full``, 0 from ``off``.

    A C^1 smoothstep ``3 s^2 - 2 s^3`` with ``s = (off - m) / (off - full)`` in between, so
    the demand has no jump when the law comes in. [-]
    """
    if margin <= full:
        return 1.0
    if margin >= off:
        return 0.0
    s = (off - margin) / (off - full)
    return float(s * s * (3.0 - 2.0 * s))


def barrier(margin: ArrayLike, m_on: float) -> tuple[Array, Array]:
    """Barrier ``beta(m) = ln(m_on / m) - 1 + m / m_on`` for ``0 < m < m_on``, 0 beyond.

    ``beta >= 0``, ``beta(m_on) = beta'(m_on) = 0`` (C^1 at the edge), ``beta -> inf`` as
    ``m -> 0+``. A margin at or below zero (already violated) is floored at ``1e-3 m_on``.

    Returns
    -------
    (beta, dbeta/dm) : ndarrays
        [-], [-]
    """
    m = np.asarray(margin, dtype=float)
    on = np.isfinite(m) & (m < m_on)
    mm = np.where(on, np.maximum(m, 1e-3 * m_on), m_on)
    beta = np.where(on, np.log(m_on / mm) - 1.0 + mm / m_on, 0.0)
    dbeta = np.where(on, -1.0 / mm + 1.0 / m_on, 0.0)
    return beta, dbeta


def thrust_capacity(scale: float = 1.0, rho: float = 1025.0) -> tuple[float, float]:
    """Deprecated: the CyberRig I azimuths' capacity; use
    :func:`posmoor.thrusters.rig.thrust_capacity` with the rig's own thrusters.

    The bollard thrust of the eight 4 MW units summed (4.07 MN, 2.8e8 N m full scale),
    Froude-scaled to ``scale`` (force / scale^3, moment / scale^4). [N], [N m]
    """
    import warnings

    from posmoor.thrusters.azimuth import cyberrig1_thrusters

    warnings.warn(
        "posmoor.control.backstepping.thrust_capacity is deprecated (it always used the "
        "CyberRig I thrusters): use posmoor.thrusters.rig.thrust_capacity(thrusters)",
        DeprecationWarning,
        stacklevel=2,
    )
    th = cyberrig1_thrusters(rho=rho)
    f = sum(t.bollard_thrust_forward for t in th)
    n = sum(t.bollard_thrust_forward * math.hypot(t.position[0], t.position[1]) for t in th)
    return f / scale**3, n / scale**4


def saturate(tau: ArrayLike, max_force: float, max_moment: float) -> Array:
    """Clip a horizontal load [X, Y, N]: |(X, Y)| to ``max_force`` (direction kept), |N| to
    ``max_moment``. [N, N, N m]"""
    t = np.array(tau, dtype=float)
    nrm = math.hypot(t[0], t[1])
    if nrm > max_force:
        t[:2] *= max_force / nrm
    t[2] = float(np.clip(t[2], -max_moment, max_moment))
    return t


def validate(config: BacksteppingConfig, scenario: object | None = None) -> None:
    """Checks that need the scenario, for the engine's block building (raise ValueError).

    The law has no statistics window of its own (the chasing block's is checked by
    :func:`posmoor.guidance.setpoint_chasing.validate`); it checks that the sample time is a
    whole multiple of the scenario's dt and that ``stats_blend_time`` is not shorter than
    one sample.
    """
    dt = getattr(scenario, "dt", None)
    if dt:
        k = config.sample_time / dt
        if abs(k - round(k)) > 1e-9 or round(k) < 1:
            raise ValueError(
                f"backstepping.sample_time = {config.sample_time} s is not a whole multiple of "
                f"dt = {dt} s; allowed: a multiple >= {dt} s"
            )
    if 0.0 < config.stats_blend_time < config.sample_time:
        raise ValueError(
            f"backstepping.stats_blend_time = {config.stats_blend_time} s is shorter than one "
            f"sample; allowed: 0 or >= sample_time = {config.sample_time} s"
        )


def reliability_margins(
    system: MooringSystem,
    eta: ArrayLike,
    threshold: float,
    allowance: ArrayLike,
    scale: ArrayLike,
    active: ArrayLike | None = None,
    gradient: bool = False,
    step: float = 0.05,
) -> tuple[Array, Array | None]:
    """Margins ``m_i = delta_i(eta) - delta_s`` and optionally ``d m_i / d[x, y, psi]``.

    ``delta_i = (T_c,i - T_i(eta) - D_i) / s_i`` (eq. 3.47 with the dynamic allowance D_i and
    scale s_i held), T_i the quasi-static fairlead tension. Broken lines: NaN, zero gradient.

    Returns
    -------
    (n,) ndarray and (n, 3) ndarray or None
        [-], [1/m, 1/m, 1/rad]
    """
    e = np.asarray(eta, dtype=float)
    act = system.active if active is None else np.asarray(active, dtype=bool)
    s = np.asarray(scale, dtype=float)
    t = np.array([x.t_fair for x in system.line_states(e, act)])
    m = np.where(act, (system.mbl - t - np.asarray(allowance, float)) / s - threshold, np.nan)
    if not gradient:
        return m, None
    g = np.zeros((system.n_lines, 3))
    for j, (k, h) in enumerate(zip(H, (step, step, step * 1e-3), strict=True)):
        ep, em = e.copy(), e.copy()
        ep[k] += h
        em[k] -= h
        tp = np.array([x.t_fair for x in system.line_states(ep, act)])
        tm = np.array([x.t_fair for x in system.line_states(em, act)])
        g[:, j] = -(tp - tm) / (2.0 * h) / s
    return m, np.where(act[:, None], g, 0.0)


@dataclass(frozen=True)
class BacksteppingGains:
    """Gain matrices of the law (diagonal ones as (3,) arrays: surge, sway, yaw).

    Attributes
    ----------
    M : (3, 3) array
        Horizontal mass M_RB + M_A (symmetrised). [kg, kg m^2]
    P : (3,) array
        Position weight of V. [N/m, N/m, N m/rad]
    k1 : (3,) array
        Virtual-control gain K1. [1/s]
    K2 : (3,) array
        Velocity-error gain. [N s/m, N s/m, N m s/rad]
    kappa : float
        Barrier weight. [J]
    gamma : (3,) array
        Bias adaptation gain Gamma. [N/m, N/m, N m/rad]
    """

    M: Array
    P: Array
    k1: Array
    K2: Array
    kappa: float
    gamma: Array


def barrier_gains(config: BacksteppingConfig, M_h: Array) -> BacksteppingGains:
    """Gains from the closed-loop periods and damping ratio.

    Without barrier and bias error, per axis the loop is
    ``M x'' + (M k1 + K2) x' + (K2 k1 + P) x = 0``; with ``k1 = zeta w``, ``K2 = zeta w M``
    and ``P = M w^2 (1 - zeta^2)`` it has natural frequency w and damping ratio zeta.
    """
    w = 2.0 * np.pi / np.asarray(config.periods, dtype=float)
    z = config.damping_ratio
    m = np.diag(M_h)
    P = m * w**2 * (1.0 - z * z)
    return BacksteppingGains(
        M_h, P, z * w, z * w * m, float(P[0] * config.barrier_length**2), config.bias_gain * P
    )


def lyapunov(
    z1: ArrayLike,
    z2: ArrayLike,
    B: float,
    gains: BacksteppingGains,
    b_tilde: ArrayLike | None = None,
) -> float:
    """``V = 1/2 z1^T P z1 + B + 1/2 z2^T M z2 (+ 1/2 b~^T Gamma^-1 b~)``. [J]"""
    z1, z2 = np.asarray(z1, float), np.asarray(z2, float)
    v = 0.5 * float(z1 @ (gains.P * z1)) + float(B) + 0.5 * float(z2 @ gains.M @ z2)
    if b_tilde is not None and np.all(gains.gamma > 0.0):
        bt = np.asarray(b_tilde, float)
        v += 0.5 * float(bt @ (bt / gains.gamma))
    return v


# --------------------------------------------------------------------------------------------
# The law
# --------------------------------------------------------------------------------------------


class BacksteppingBlock:
    """Backstepping law with a reliability barrier (thesis eq. 3.53-3.54, errata 22).

    Model (3 DOF, body velocities ``nu = [u, v, r]``, Coriolis neglected at station-keeping
    speeds)::

        eta' = R(psi) nu,    M nu' + D(nu) nu + g(eta) = tau + R^T(psi) b

    with ``g(eta) = -tau_moor(eta)`` the quasi-static line load, ``D(nu) nu = D_L nu + D_Q
    |nu| nu`` and b the slowly varying environmental load in NED. Errors ``z1 = eta - eta_d``
    (heading wrapped) and ``z2 = nu - alpha``. Barrier ``B(eta) = kappa sum_i beta(m_i(eta))``
    on the margins ``m_i = delta_i - delta_s`` (:func:`barrier`, :func:`reliability_margins`),
    and ``w = P z1 + grad B``.

    Step 1, virtual control: ``alpha = R^T v_d``, ``v_d = eta_d' - K1 P^-1 w``.
    Step 2, eq. 3.53: ``tau = M zeta + D(nu) nu + g(eta) - R^T b_hat`` with
    ``zeta = alpha' - M^-1 (K2 z2 + R^T w)`` and ``b_hat' = f Gamma R z2``.
    Blended, eq. 3.54: ``tau_bar = f(m_min) tau`` with :func:`ramp` of the smallest margin.

    Lyapunov argument. With ``V = 1/2 z1^T P z1 + B + 1/2 z2^T M z2 + 1/2 b~^T Gamma^-1 b~``
    (``b~ = b - b_hat``, b constant) and f = 1, the closed loop ``M z2' = M(zeta - alpha') +
    R^T b~`` gives

        V' = z1^T P (R nu - eta_d') + grad B^T R nu + z2^T M z2' - b~^T Gamma^-1 b_hat'
           = -w^T K1 P^-1 w - z2^T K2 z2 + grad B^T eta_d'.

    For a setpoint at rest (eta_d' = 0: the chasing block moves it in rare small steps, the
    reference model settles in between) V' <= 0. Since ``ramp_full >= barrier_margin``,
    B > 0 only where f = 1; a trajectory that enters the band ``m_min < barrier_margin`` does
    so with B = 0 and finite V, and inside it V cannot grow, so B stays bounded and no
    margin reaches 0: every line keeps ``delta_i > delta_s``. V' = 0 needs z2 = 0 and
    w = 0, i.e. ``P z1 = -grad B``: where the setpoint is unsafe the rig stops short of it,
    at the point where the pull of the setpoint balances the push of the barrier (LaSalle).
    Outside the band (f < 1) the law fades into the passively stable mooring (f = 0) and no
    claim is made there; with the thesis' NPO in place of the true state the result becomes
    the GAS of the cascade (sec. 3.9.2). In discrete time (zero-order hold) and with the 6-DOF
    plant's couplings the decrease holds up to O(sample time) terms; ``alpha'`` uses the
    analytic derivatives except ``d grad B / dt``, a backward difference over one sample.

    Robustness (posmoor issue 7, docs/reliability-study.md findings 2-3):

    * Adaptation only at f = 1, where the error equation above holds (for 0 < f < 1 the
      delivered load is ``f tau`` and the ``b~`` cross term does not cancel, so adapting there
      winds the estimate up), and with projection onto the box ``|b_X|, |b_Y| <= b_max``,
      ``|b_N| <= max_yaw_moment`` (``bias_limit``). Gamma is diagonal and the box
      axis-aligned, so the clip is the projection in the ``Gamma^-1`` metric: for a true b in
      the box it never increases ``b~^T Gamma^-1 b~``, and V stays non-increasing.
    * The chasing block's D_i and s_i are blended in linearly over ``stats_blend_time`` (its
      update interval) instead of taken as they jump at an update, so the margins, B and grad B
      are continuous in time and the one-sample difference ``d grad B / dt`` stays finite;
      while a blend runs, V changes by the statistics' (bounded) rate, a disturbance term.
    * The barrier force ``grad B`` is capped at the thrust capacity (``max_thrust`` in (x, y),
      ``max_yaw_moment`` in yaw), instead of growing to ``kappa / (1e-3 m_on)`` on a violated
      margin, and the demand ``f tau`` is saturated at the same capacity (:func:`saturate`).
      Unsaturated (the normal case) the argument above is unchanged; saturated, the delivered
      load is the largest the azimuths give in the law's direction and no decrease is claimed.

    Reads ``eta_hat``/``nu_hat`` (6,) of an observer, or the true ``eta``/``nu`` with
    ``feedback = "true-state"``; ``eta_d``, ``nu_d``, ``a_d`` (3,) of the reference model when
    it is in the diagram, else ``setpoint`` (3,) of the chasing block, else the configured
    setpoint; ``line_active`` (the plant's truth), or ``line_active_detected`` of the
    recovery block when the scenario has ``detection.recovery``; ``line_tension_allowance``
    and ``line_index_scale`` (n,) [N] from the chasing block (else 0 and ``mbl_cov`` MBL);
    ``tau_env_mean`` ((6,) body axes) at reset as the bias' initial value (projected onto
    the bias box).
    Writes ``tau_demand`` (6,) [N, N m] body axes (roll and pitch from the thruster depth;
    ``f tau`` saturated at the capacity), ``tau_backstepping`` (the unramped, unsaturated
    law), ``backstepping_ramp`` f, ``reliability_margin`` (smallest m, with the blended D_i
    and s_i), ``lyapunov`` (V without the unknown b~ term) and ``bias_estimate`` (3,) NED.

    Parameters
    ----------
    config : BacksteppingConfig
    system : MooringSystem
        The catenary lines whose reliability the law protects.
    vessel : Vessel
        At the scenario's scale: mass, damping, and (when ``thrusters`` is None) the thruster
        data of its file.
    thrusters : list of ThrusterData, optional
        The rig's thrusters at the scenario's scale; they give the thruster depth and the
        thrust capacity unless the configuration sets them.
    feedback : str
        ``"observer"`` or ``"true-state"`` (scenario ``control.feedback``).
    """

    name = "backstepping"
    STATE = ("b_hat", "f", "_gradB_prev", "_stats", "_stats_from", "_stats_to", "_blend")

    def __init__(
        self,
        config: BacksteppingConfig,
        system: MooringSystem | None,
        vessel,
        thrusters=None,
        feedback: str = "observer",
    ):
        if system is None:
            raise ValueError("backstepping needs catenary lines: mooring.layout is not set")
        self.config = config
        self.sample_time = float(config.sample_time)
        self.system = system
        cfg = config
        v = vessel
        M = (v.M_RB + v.M_A)[np.ix_(H, H)]
        self.M = 0.5 * (M + M.T)
        self.D_L = v.D_L[np.ix_(H, H)]
        self.D_Q = v.D_Q[np.ix_(H, H)]
        self.gains = barrier_gains(cfg, self.M)
        need = cfg.thruster_depth is None or cfg.max_thrust is None or cfg.max_yaw_moment is None
        th = (vessel_thrusters(v) if thrusters is None else list(thrusters)) if need else []
        l_z = cfg.thruster_depth if cfg.thruster_depth is not None else thruster_depth(th)
        self.B6 = deep_thruster_map(l_z)
        f_cap, n_cap = rig_thrust_capacity(th) if need else (0.0, 0.0)
        self.max_force = float(cfg.max_thrust) if cfg.max_thrust is not None else f_cap
        self.max_moment = float(cfg.max_yaw_moment) if cfg.max_yaw_moment is not None else n_cap
        bmax = float(cfg.bias_limit) if cfg.bias_limit is not None else self.max_force
        self.bias_box = np.array([bmax, bmax, self.max_moment])
        self.eta_input, self.nu_input = _FEEDBACK[feedback]
        n = system.n_lines
        self.inputs = {
            self.eta_input: Port((6,), U_POS6),
            self.nu_input: Port((6,), U_VEL6),
            "eta_d": Port((3,), U_POS3, optional=True),
            "nu_d": Port((3,), U_VEL3, optional=True),
            "a_d": Port((3,), U_ACC3, optional=True),
            "setpoint": Port((3,), U_POS3, optional=True),
            "line_active": Port((n,), "1", optional=True),
            # the control system's mask after a detected break (detection.recovery), which
            # replaces the plant's true line_active (scheduled-break knowledge) when present
            "line_active_detected": Port((n,), "1", optional=True),
            "line_tension_allowance": Port((n,), "N", optional=True),
            "line_index_scale": Port((n,), "N", optional=True),
            "tau_env_mean": Port((6,), U_LOAD6, delayed=True, optional=True),  # at reset
        }
        u6 = U_LOAD6
        self.outputs = {
            "tau_demand": Signal((6,), ("dof",), u6, "backstepping demand f tau (eq. 3.54)"),
            "tau_backstepping": Signal((6,), ("dof",), u6, "unramped backstepping law (3.53)"),
            "backstepping_ramp": Signal((), (), "-", "ramp f(delta) of eq. 3.54"),
            "reliability_margin": Signal((), (), "-", "smallest index margin delta - delta_s"),
            "lyapunov": Signal((), (), "J", "Lyapunov function V (without the bias term)"),
            "bias_estimate": Signal(
                (3,), ("dof_h",), "N (X, Y), N m (N)", "estimated environmental load, NED"
            ),
        }

    def reset(self, t0: float, bus: Bus) -> None:
        cfg = self.config
        # The intact index at the mooring centre (the rig at rest, NED origin): the best the
        # spread offers; a threshold above it cannot be met anywhere near the centre.
        check_threshold(cfg.threshold, self.system, cfg.mbl_cov)
        self._ref = "eta_d" if "eta_d" in bus else ("setpoint" if "setpoint" in bus else None)
        self._active_input = next(
            (k for k in ("line_active_detected", "line_active") if k in bus), None
        )
        self._has_stats = "line_tension_allowance" in bus and "line_index_scale" in bus
        eta = bus[self.eta_input]
        self.b_hat = np.zeros(3)
        if "tau_env_mean" in bus:
            te = bus["tau_env_mean"][H]
            self.b_hat = np.clip(Rpsi(float(eta[5])) @ te, -self.bias_box, self.bias_box)
        self._gradB_prev: Array | None = None
        self._stats: Array | None = None  # blended [D; s] in use
        self._stats_from: Array | None = None
        self._stats_to: Array | None = None
        self._blend = 1.0
        self.f = 0.0
        for k in ("tau_demand", "tau_backstepping"):
            bus[k] = np.zeros(6)
        bus["backstepping_ramp"] = 0.0
        bus["bias_estimate"] = self.b_hat

    def _reference(self, bus: Bus) -> tuple[Array, Array, Array]:
        z3 = np.zeros(3)
        if self._ref == "eta_d":
            return bus["eta_d"], bus["nu_d"], bus["a_d"]
        if self._ref == "setpoint":
            return bus["setpoint"], z3, z3
        c = self.config
        return np.array([*c.setpoint, math.radians(c.heading_deg)]), z3, z3

    def evaluate(
        self,
        eta: Array,
        nu: Array,
        eta_d: Array,
        nu_d: Array,
        a_d: Array,
        active: NDArray[np.bool_],
        allowance: Array,
        scale: Array,
        gradB_prev: Array | None = None,
        h: float | None = None,
    ) -> dict:
        """The law's terms at one state, without changing the block's state (class notes).

        Returns
        -------
        dict
            ``tau`` (3,) body [N, N m], ``f``, ``m_min``, ``z1``, ``z2``, ``B``, ``gradB``,
            ``V`` (without the bias term).
        """
        cfg, G = self.config, self.gains
        eh, nh = eta[H], nu[H]
        z1 = eh - eta_d
        z1[2] = _wrap(z1[2])
        m, _ = reliability_margins(self.system, eta, cfg.threshold, allowance, scale, active)
        m_min = float(np.nanmin(m)) if np.any(np.isfinite(m)) else math.inf
        f = ramp(m_min, cfg.ramp_full, cfg.ramp_off)
        beta, dbeta = barrier(m, cfg.barrier_margin)
        B = G.kappa * float(np.sum(beta))
        if np.any(dbeta != 0.0):
            _, dm = reliability_margins(
                self.system,
                eta,
                cfg.threshold,
                allowance,
                scale,
                active,
                gradient=True,
                step=cfg.gradient_step,
            )
            gradB = G.kappa * (dbeta @ dm)
            # capped at the thrust capacity: a violated margin (floored at 1e-3 m_on) must not
            # turn into a demand of tens of MN (finding 2)
            gradB = saturate(gradB, self.max_force, self.max_moment)
        else:
            gradB = np.zeros(3)
        R = Rpsi(float(eh[2]))
        w = G.P * z1 + gradB
        v_d = nu_d - G.k1 * w / G.P
        alpha = R.T @ v_d
        z2 = nh - alpha
        # alpha' = R^T' v_d + R^T v_d',  R^T' = -S(r) R^T,  v_d' = a_d - K1 P^-1 (P z1' + B'')
        r = nh[2]
        S = np.array([[0.0, -r, 0.0], [r, 0.0, 0.0], [0.0, 0.0, 0.0]])
        z1dot = R @ nh - nu_d
        dgradB = np.zeros(3) if (gradB_prev is None or not h) else (gradB - gradB_prev) / h
        vdot = a_d - G.k1 * (G.P * z1dot + dgradB) / G.P
        alpha_dot = -S @ R.T @ v_d + R.T @ vdot
        zeta = alpha_dot - np.linalg.solve(self.M, G.K2 * z2 + R.T @ w)
        g = -self.system.force(eta, active)[H]
        damp = self.D_L @ nh + self.D_Q @ (np.abs(nh) * nh)
        tau = self.M @ zeta + damp + g - R.T @ self.b_hat
        V = lyapunov(z1, z2, B, G)
        return {
            "tau": tau,
            "tau_sat": saturate(f * tau, self.max_force, self.max_moment),
            "f": f,
            "m_min": m_min,
            "z1": z1,
            "z2": z2,
            "B": B,
            "gradB": gradB,
            "V": V,
            "R": R,
        }

    def _line_stats(self, bus: Bus) -> tuple[NDArray[np.bool_], Array, Array]:
        n = self.system.n_lines
        act = self.system.active.copy()
        if self._active_input is not None:
            act &= bus[self._active_input] > 0.5
        if self._has_stats:
            return act, bus["line_tension_allowance"], bus["line_index_scale"]
        return act, np.zeros(n), np.asarray(self.config.mbl_cov * self.system.mbl, float)

    def _blended(self, allowance: Array, scale: Array) -> tuple[Array, Array]:
        """D_i and s_i rate-limited: a new value is blended in over ``stats_blend_time``."""
        new = np.concatenate([allowance, scale])
        T = self.config.stats_blend_time
        if self._stats is None or T <= 0.0:
            self._stats = self._stats_from = self._stats_to = new.copy()
            self._blend = 1.0
        else:
            if not np.array_equal(new, self._stats_to):
                self._stats_from, self._stats_to, self._blend = self._stats.copy(), new, 0.0
            self._blend = min(1.0, self._blend + self.sample_time / T)
            self._stats = self._stats_from + self._blend * (self._stats_to - self._stats_from)
        n = allowance.size
        return self._stats[:n].copy(), self._stats[n:].copy()

    def update(self, t: float, bus: Bus) -> None:
        eta = bus[self.eta_input]
        nu = bus[self.nu_input]
        eta_d, nu_d, a_d = self._reference(bus)
        act, allowance, scale = self._line_stats(bus)
        allowance, scale = self._blended(allowance, scale)
        out = self.evaluate(
            eta, nu, eta_d, nu_d, a_d, act, allowance, scale, self._gradB_prev, self.sample_time
        )
        self._gradB_prev = out["gradB"]
        f = out["f"]
        # Adaptation only where the law is fully on (its error equation holds only at f = 1),
        # projected onto the bias box (class notes): no wind-up while ramped (finding 3).
        if f == 1.0:
            b = self.b_hat + self.sample_time * self.gains.gamma * (out["R"] @ out["z2"])
            self.b_hat = np.clip(b, -self.bias_box, self.bias_box)
        self.f = f
        bus["tau_backstepping"] = self.B6 @ out["tau"]
        bus["tau_demand"] = self.B6 @ out["tau_sat"]
        bus["backstepping_ramp"] = f
        bus["reliability_margin"] = out["m_min"]
        bus["lyapunov"] = out["V"]
        bus["bias_estimate"] = self.b_hat


def lyapunov_along(
    block: BacksteppingBlock,
    eta: ArrayLike,
    nu: ArrayLike,
    eta_d: ArrayLike,
    b_hat: ArrayLike | None = None,
    b_true: ArrayLike | None = None,
    allowance: ArrayLike | None = None,
    scale: ArrayLike | None = None,
    active: ArrayLike | None = None,
) -> Array:
    """V of the backstepping design along a trajectory (e.g. a simulation's results).

    Parameters
    ----------
    block : BacksteppingBlock
        A block after ``reset`` (for its gains and mooring system).
    eta, nu : (k, 6) array_like
        States along the trajectory. [m, rad], [m/s, rad/s]
    eta_d : (3,) or (k, 3) array_like
        Setpoint (held) or reference. [m, rad]
    b_hat, b_true : (k, 3) and (3,) array_like, optional
        Bias estimate along the trajectory and the true bias (NED): given both, V includes
        ``1/2 b~^T Gamma^-1 b~``. [N, N m]
    allowance, scale, active : (n,) array_like, optional
        Line statistics (default 0, ``mbl_cov`` MBL, the system's lines).

    Returns
    -------
    (k,) ndarray
        V. [J]

    Notes
    -----
    ``nu_d = a_d = 0`` (a setpoint at rest) and ``alpha`` without the ``d grad B/dt`` term,
    which does not enter V.
    """
    eta, nu = np.atleast_2d(np.asarray(eta, float)), np.atleast_2d(np.asarray(nu, float))
    k = eta.shape[0]
    ed = np.broadcast_to(np.asarray(eta_d, float), (k, 3))
    sysm = block.system
    act = sysm.active if active is None else np.asarray(active, bool)
    allw = np.zeros(sysm.n_lines) if allowance is None else np.asarray(allowance, float)
    scl = (block.config.mbl_cov * sysm.mbl) if scale is None else np.asarray(scale, float)
    z3 = np.zeros(3)
    out = np.empty(k)
    for j in range(k):
        r = block.evaluate(eta[j], nu[j], ed[j].copy(), z3, z3, act, allw, scl)
        bt = None
        if b_hat is not None and b_true is not None:
            bt = np.asarray(b_true, float) - np.asarray(b_hat, float)[j]
        out[j] = lyapunov(r["z1"], r["z2"], r["B"], block.gains, bt)
    return out
