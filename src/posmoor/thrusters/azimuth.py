"""Azimuth thrusters: data, shaft dynamics with a local speed controller, and azimuth servo.

Shaft model of Smogeli et al. (2005) as stated in thesis eq. 2.28-2.29; Appendix D layout.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
from numba import njit
from numpy.typing import ArrayLike, NDArray

from posmoor.constants import RHO_SEA

Array = NDArray[np.float64]

TWO_PI = 2.0 * math.pi

# Full-scale 4 MW azimuth thruster (references.md, Thrusters: Smogeli 2006 / MarPowSim).
D_4MW = 4.0  # propeller diameter [m]
KT0_4MW = 0.445  # bollard-pull thrust coefficient, forward [-]
KQ0_4MW = 0.0666  # bollard-pull torque coefficient, forward [-]
IS_4MW = 25e3  # shaft + propeller inertia including added mass [kg m^2]
PMAX_4MW = 4.0e6  # rated shaft power [W]


def _power_limited_speed(kq: float, rho: float, diameter: float, max_power: float) -> float:
    """Shaft speed at which the bollard load absorbs ``max_power``. [rev/s]

    From P = 2 pi n Q_a with Q_a = KQ rho D^5 n^2 (thesis eq. 2.28e, 2.29b):
    n = (P / (2 pi KQ rho D^5))^(1/3).
    """
    return (max_power / (TWO_PI * kq * rho * diameter**5)) ** (1.0 / 3.0)


# 2.088 rev/s (125 rpm) for the 4 MW unit; the rated speed is put 5 % above it so that the
# power limit, not the speed limit, is the one that binds in bollard pull.
_N_P_4MW = _power_limited_speed(KQ0_4MW, RHO_SEA, D_4MW, PMAX_4MW)
NMAX_4MW = 2.2  # [rev/s]
# Bollard torque at the power limit is KQ rho D^5 n_P^2 = 305 kN m; the motor is given a 15 %
# margin above it so that the speed loop can still accelerate the shaft at full load.
QMAX_4MW = 3.5e5  # [N m]


def wrap_pi(angle: ArrayLike) -> Array:
    """Wrap angles to [-pi, pi). [rad]"""
    return (np.asarray(angle, dtype=np.float64) + math.pi) % TWO_PI - math.pi


def _sector_length(start: float, end: float) -> float:
    """Length of the sector going from ``start`` in the positive sense to ``end``. [rad]"""
    return (end - start) % TWO_PI


def in_sector(angle: float, start: float, end: float, tol: float = 1e-12) -> bool:
    """True if ``angle`` lies strictly inside the sector ``start -> end`` (positive sense).

    The boundaries belong to the allowed region: a thruster may rest on a sector's edge.
    """
    length = _sector_length(start, end)
    offset = (angle - start) % TWO_PI
    return tol < offset < length - tol


@dataclass(frozen=True)
class ThrusterData:
    """One azimuth thruster: placement, propeller, shaft drive and azimuth servo.

    Defaults are the full-scale 4 MW unit of Smogeli (2006) as used in NTNU's MarPowSim
    (references.md): D = 4 m, KT0 = 0.445, KQ0 = 0.0666, I_s = 25e3 kg m^2, P_max = 4 MW. The
    remaining defaults are assumptions typical of such a unit and say so; replace them with the
    maker's data when it is known.

    Attributes
    ----------
    position : (3,) tuple of float
        Propeller hub in the body frame about CO, x forward, y starboard, z DOWN
        (conventions.md). CyberRig I thrusters 23 m below the waterline have z = +23
        (thesis-errata item 23; Appendix D writes -23 in its own convention). [m]
    alpha0 : float
        Installed / initial azimuth angle, from the body x-axis towards y (so positive turns
        the thrust from forward to starboard). [rad]
    diameter : float
        Propeller diameter D. [m]
    kt_forward, kq_forward : float
        Thrust and torque coefficients for n >= 0 (thesis eq. 2.29). [-]
    kt_reverse, kq_reverse : float
        The same for n < 0. Default 0.7 KT0 and 0.8 KQ0: an assumed, typical loss of a ducted
        fixed-pitch propeller running astern. [-]
    shaft_inertia : float
        I_s of thesis eq. 2.28b, propeller and shaft including hydrodynamic added inertia.
        [kg m^2]
    motor_time_constant : float
        T_m of thesis eq. 2.28a, the lag of the motor's torque loop. Default 0.1 s (assumed,
        a frequency-converter-fed electric motor). [s]
    friction_coefficient : float
        k_f of the linear shaft friction Q_f = k_f omega, omega = 2 pi n. Default 500 N m s/rad,
        about 2 % of the rated torque at rated speed (assumed). [N m s/rad]
    max_shaft_speed : float
        |n| limit. Default 2.2 rev/s, 5 % above the power-limited bollard speed
        (P_max / (2 pi KQ0 rho D^5))^(1/3) = 2.09 rev/s. [rev/s]
    max_power : float
        Rated shaft (motor) power; the motor torque is limited to P_max / |omega|. [W]
    max_torque : float
        Motor torque limit. Default 350 kN m, 15 % above the bollard torque at the power limit.
        [N m]
    azimuth_rate : float
        Slewing rate limit of the azimuth servo. Default 2 rpm = 0.209 rad/s (assumed, typical
        of large azimuth thrusters). [rad/s]
    forbidden_sectors : tuple of (start, end) pairs
        Angle sectors the thrust may never point into (e.g. thrust onto a pontoon), each going
        from ``start`` in the positive sense to ``end``. [rad]
    max_thrust : float or None
        Forward thrust available to the allocator. ``None`` derives the bollard thrust that the
        speed and power limits allow (``bollard_thrust_forward``); give a number to derate.
        [N]
    rho : float
        Water density at the propeller (1000 for the model basin). [kg/m^3]
    """

    position: tuple[float, float, float]
    alpha0: float = 0.0
    diameter: float = D_4MW
    kt_forward: float = KT0_4MW
    kq_forward: float = KQ0_4MW
    kt_reverse: float = 0.7 * KT0_4MW
    kq_reverse: float = 0.8 * KQ0_4MW
    shaft_inertia: float = IS_4MW
    motor_time_constant: float = 0.1
    friction_coefficient: float = 500.0
    max_shaft_speed: float = NMAX_4MW
    max_power: float = PMAX_4MW
    max_torque: float = QMAX_4MW
    azimuth_rate: float = 2.0 * TWO_PI / 60.0
    forbidden_sectors: tuple[tuple[float, float], ...] = field(default_factory=tuple)
    max_thrust: float | None = None
    rho: float = RHO_SEA

    def __post_init__(self) -> None:
        pos = tuple(float(v) for v in np.asarray(self.position, dtype=np.float64).ravel())
        if len(pos) != 3 or not all(math.isfinite(v) for v in pos):
            raise ValueError(
                f"ThrusterData.position = {self.position!r}: must be three finite numbers "
                "(x, y, z) in metres, body frame, z down"
            )
        object.__setattr__(self, "position", pos)
        positive = (
            "diameter",
            "kt_forward",
            "kq_forward",
            "shaft_inertia",
            "motor_time_constant",
            "max_shaft_speed",
            "max_power",
            "max_torque",
            "rho",
        )
        for name in positive:
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0.0):
                raise ValueError(f"ThrusterData.{name} = {value!r}: must be finite and > 0")
        for name in ("kt_reverse", "kq_reverse", "friction_coefficient", "azimuth_rate"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value >= 0.0):
                raise ValueError(f"ThrusterData.{name} = {value!r}: must be finite and >= 0")
        if self.max_thrust is not None and not (
            math.isfinite(self.max_thrust) and self.max_thrust >= 0.0
        ):
            raise ValueError(
                f"ThrusterData.max_thrust = {self.max_thrust!r}: must be None or finite and >= 0"
            )
        if not math.isfinite(self.alpha0):
            raise ValueError(f"ThrusterData.alpha0 = {self.alpha0!r}: must be finite")
        sectors = tuple((float(a), float(b)) for a, b in self.forbidden_sectors)
        for a, b in sectors:
            length = _sector_length(a, b)
            if not (math.isfinite(a) and math.isfinite(b)) or length <= 0.0:
                raise ValueError(
                    f"ThrusterData.forbidden_sectors = {self.forbidden_sectors!r}: sector "
                    f"({a}, {b}) must have finite ends and a length in (0, 2 pi)"
                )
            if in_sector(self.alpha0, a, b):
                raise ValueError(
                    f"ThrusterData.alpha0 = {self.alpha0!r} rad lies inside its own forbidden "
                    f"sector ({a}, {b}) rad"
                )
        object.__setattr__(self, "forbidden_sectors", sectors)

    @property
    def speed_limit_forward(self) -> float:
        """Largest steady forward shaft speed: the speed or the power limit. [rev/s]"""
        n_p = _power_limited_speed(self.kq_forward, self.rho, self.diameter, self.max_power)
        return min(self.max_shaft_speed, n_p)

    @property
    def speed_limit_reverse(self) -> float:
        """Largest steady astern shaft speed magnitude. [rev/s]"""
        if self.kq_reverse == 0.0:
            return self.max_shaft_speed
        n_p = _power_limited_speed(self.kq_reverse, self.rho, self.diameter, self.max_power)
        return min(self.max_shaft_speed, n_p)

    @property
    def bollard_thrust_forward(self) -> float:
        """KT0 rho D^4 n_lim^2 (thesis eq. 2.29a; friction neglected): 509 kN by default. [N]"""
        return self.kt_forward * self.rho * self.diameter**4 * self.speed_limit_forward**2

    @property
    def bollard_thrust_reverse(self) -> float:
        """Magnitude of the astern bollard thrust. [N]"""
        return self.kt_reverse * self.rho * self.diameter**4 * self.speed_limit_reverse**2

    @property
    def thrust_capacity(self) -> float:
        """Forward thrust the allocator may use: ``max_thrust`` or the bollard thrust. [N]"""
        return self.bollard_thrust_forward if self.max_thrust is None else self.max_thrust

    @property
    def reverse_capacity(self) -> float:
        """Astern thrust the allocator may use, scaled like ``thrust_capacity``. [N]"""
        ratio = self.thrust_capacity / self.bollard_thrust_forward
        return ratio * self.bollard_thrust_reverse


def propeller_power(thrust: ArrayLike, data: ThrusterData) -> Array:
    """Steady shaft power for a thrust, the |T|^(3/2) law of eq. 2.28e-2.29. [W]

    Eliminating n between T = KT rho D^4 n|n| and P = 2 pi n Q_a = 2 pi KQ rho D^5 |n|^3 gives
    P = 2 pi KQ / KT^(3/2) |T|^(3/2) / (sqrt(rho) D) (friction neglected).

    Parameters
    ----------
    thrust : array_like
        Thrust; negative is astern and uses the reverse coefficients. [N]
    data : ThrusterData

    Returns
    -------
    ndarray
        Shaft power, >= 0. [W]
    """
    t = np.asarray(thrust, dtype=np.float64)
    kt = np.where(t >= 0.0, data.kt_forward, data.kt_reverse)
    kq = np.where(t >= 0.0, data.kq_forward, data.kq_reverse)
    with np.errstate(divide="ignore", invalid="ignore"):
        p = TWO_PI * kq / kt**1.5 * np.abs(t) ** 1.5 / (math.sqrt(data.rho) * data.diameter)
    return np.where(t == 0.0, 0.0, p)


def check_layout(thrusters: Sequence[ThrusterData], min_distance: float | None = None) -> None:
    """Raise ``ValueError`` for a layout no allocator can use.

    Parameters
    ----------
    thrusters : sequence of ThrusterData
        Must be non-empty; no two propellers closer than ``min_distance``.
    min_distance : float or None
        Two hubs closer than this are taken as the same place (a data error). None: 1e-3 of
        the largest hub distance from CO (7 cm for the full-scale CyberRig I, 0.7 mm for the
        1:100 model), so the check holds at any Froude scale. [m]
    """
    if len(thrusters) == 0:
        raise ValueError("thrusters = []: at least one thruster is needed")
    pos = np.array([t.position for t in thrusters])
    if min_distance is None:
        min_distance = 1e-3 * max(float(np.linalg.norm(pos, axis=1).max()), 1e-6)
    for i in range(len(pos)):
        for j in range(i + 1, len(pos)):
            if np.linalg.norm(pos[i] - pos[j]) < min_distance:
                # numbering from 1 in anything a user reads (conventions.md)
                raise ValueError(
                    f"ThrusterData.position: thrusters {i + 1} and {j + 1} are at the same "
                    f"place {tuple(float(v) for v in pos[i])} m (closer than {min_distance:.3g} "
                    "m); allowed: distinct positions"
                )


def cyberrig1_thrusters(**overrides: object) -> list[ThrusterData]:
    """The eight azimuths of the CyberRig I, full scale (thesis Appendix D; errata 23).

    Positions x = [57, 52, -52, -57, -57, -52, 52, 57] m, y = [40, 45, 45, 40, -40, -45, -45,
    -40] m, z = +23 m (23 m below the waterline in the z-down body frame); installed angles
    [0, pi/2, pi/2, pi, pi, -pi/2, -pi/2, 0] rad. Each unit is the 4 MW default of
    :class:`ThrusterData`.

    Parameters
    ----------
    **overrides
        Any other ``ThrusterData`` field, applied to all eight (e.g. ``rho=1000.0``).
    """
    x = [57.0, 52.0, -52.0, -57.0, -57.0, -52.0, 52.0, 57.0]
    y = [40.0, 45.0, 45.0, 40.0, -40.0, -45.0, -45.0, -40.0]
    half = math.pi / 2.0
    alpha = [0.0, half, half, math.pi, math.pi, -half, -half, 0.0]
    return [
        ThrusterData(position=(xi, yi, 23.0), alpha0=ai, **overrides)  # type: ignore[arg-type]
        for xi, yi, ai in zip(x, y, alpha, strict=True)
    ]


# Column layout of the packed parameter array handed to the numba kernels; the last five
# are products of the others, formed once (``_derived_params``) instead of in every substep.
_P_D, _P_KTF, _P_KTR, _P_KQF, _P_KQR, _P_IS, _P_TM, _P_KF = range(8)
_P_NMAX, _P_PMAX, _P_QMAX, _P_RHO, _P_KP, _P_KI, _P_TFWD, _P_TREV, _P_WR = range(8, 17)
_P_CTF, _P_CTR, _P_CQF, _P_CQR, _P_CF = range(17, 22)  # KT rho D^4, KQ rho D^5, 2 pi k_f
_N_PARAMS = 22


@njit(cache=True)
def _derived_params(p: Array) -> None:
    """Fill the product columns of ``p`` (r, _N_PARAMS) in place, in the order of operations
    of eq. 2.29a-b as written (kt rho D^4 n|n|), so that results do not change."""
    for i in range(p.shape[0]):
        d, rho = p[i, _P_D], p[i, _P_RHO]
        p[i, _P_CTF] = p[i, _P_KTF] * rho * d**4
        p[i, _P_CTR] = p[i, _P_KTR] * rho * d**4
        p[i, _P_CQF] = p[i, _P_KQF] * rho * d**5
        p[i, _P_CQR] = p[i, _P_KQR] * rho * d**5
        p[i, _P_CF] = p[i, _P_KF] * TWO_PI


@njit(cache=True)
def _shaft_loads(n: float, p: Array) -> tuple[float, float, float]:
    """Propeller thrust T_a, load torque Q_a and friction Q_f at shaft speed n [rev/s].

    Thesis eq. 2.29a-b with the coefficient set chosen by the sign of n, so T_a and Q_a keep
    the sign of n (and P_a = 2 pi n Q_a >= 0 both ways); Q_f = k_f 2 pi n.
    """
    nn = abs(n) * n
    if n >= 0.0:
        return p[_P_CTF] * nn, p[_P_CQF] * nn, p[_P_CF] * n
    return p[_P_CTR] * nn, p[_P_CQR] * nn, p[_P_CF] * n


@njit(cache=True)
def _shaft_rhs(qm: float, n: float, qc: float, p: Array) -> tuple[float, float]:
    """Thesis eq. 2.28a-b with omega = 2 pi n: Q_m' = (Q_c - Q_m)/T_m, 2 pi I_s n' = ..."""
    nn = abs(n) * n
    qa = p[_P_CQF] * nn if n >= 0.0 else p[_P_CQR] * nn
    return (qc - qm) / p[_P_TM], (qm - qa - p[_P_CF] * n) / (TWO_PI * p[_P_IS])


@njit(cache=True)
def _torque_limit(n: float, p: Array) -> float:
    """Motor torque limit: the smaller of Q_max and P_max / |omega|. [N m]"""
    w = TWO_PI * abs(n)
    if w * p[_P_QMAX] > p[_P_PMAX]:
        return p[_P_PMAX] / w
    return p[_P_QMAX]


@njit(cache=True)
def _integrate_shafts(
    qm: Array,
    n: Array,
    xi: Array,
    nd: Array,
    cmd: Array,
    thrust_mode: bool,
    tripped: NDArray[np.bool_],
    p: Array,
    dt: float,
    nsub: int,
    qc_out: Array,
) -> None:
    """Advance every shaft by ``dt`` in ``nsub`` RK4 substeps, in place.

    In thrust mode the local speed controller runs once per substep (a digital controller
    at the substep rate, zero-order hold on Q_c):

    * n_ref = sign(T) sqrt(|T| / (KT rho D^4)) (eq. 2.29a inverted), limited to n_max;
    * a first-order speed ramp n_d' = omega_r (n_ref - n_d), as drives have, so that a large
      step does not wind the integrator up while the motor is torque-limited;
    * Q_c = Q_a(n_d) + Q_f(n_d) + 2 pi I_s n_d' + K_p (n_d - n) + x_i: feed-forward of the load
      torque and of the ramp's acceleration, plus PI on the speed error;
    * saturation at min(Q_max, P_max / |omega|), conditional integration as anti-windup.

    In torque mode ``cmd`` is Q_c itself. A ``tripped`` drive gives Q_c = 0 (the shaft runs
    down against its load). The command is held over ``dt``, so n_ref and the ramp's decay
    factor are formed once per call.
    """
    h = dt / nsub
    r = qm.shape[0]
    n_ref = np.zeros(r)
    decay = np.empty(r)
    for i in range(r):
        pi_ = p[i]
        decay[i] = math.exp(-pi_[_P_WR] * h)
        if thrust_mode and not tripped[i]:
            t_cmd = min(max(cmd[i], -pi_[_P_TREV]), pi_[_P_TFWD])
            fwd = t_cmd >= 0.0
            kt = pi_[_P_KTF] if fwd else pi_[_P_KTR]
            if kt > 0.0:
                ct = pi_[_P_CTF] if fwd else pi_[_P_CTR]
                n_ref[i] = math.copysign(math.sqrt(abs(t_cmd) / ct), t_cmd)
            n_ref[i] = min(max(n_ref[i], -pi_[_P_NMAX]), pi_[_P_NMAX])
    # substeps outside, thrusters inside: the r shafts are independent chains that the CPU
    # can overlap, where one shaft's RK4 stages wait on each other
    for _ in range(nsub):
        for i in range(r):
            pi_ = p[i]
            if tripped[i]:
                qc = 0.0
                xi[i] = 0.0
                nd[i] = n[i]
            elif thrust_mode:
                # exact discretisation of the ramp over the substep
                nd_new = n_ref[i] + (nd[i] - n_ref[i]) * decay[i]
                nd_dot = (nd_new - nd[i]) / h
                nd[i] = nd_new
                _, qa_ref, qf_ref = _shaft_loads(nd_new, pi_)
                err = nd_new - n[i]
                q_unsat = qa_ref + qf_ref + TWO_PI * pi_[_P_IS] * nd_dot + pi_[_P_KP] * err + xi[i]
                q_lim = _torque_limit(n[i], pi_)
                qc = min(max(q_unsat, -q_lim), q_lim)
                # integrate unless saturated in the direction the error pushes (anti-windup)
                if qc == q_unsat or err * (q_unsat - qc) < 0.0:
                    xi[i] += pi_[_P_KI] * err * h
            else:
                qc = cmd[i]
            q0, n0 = qm[i], n[i]
            k1q, k1n = _shaft_rhs(q0, n0, qc, pi_)
            k2q, k2n = _shaft_rhs(q0 + 0.5 * h * k1q, n0 + 0.5 * h * k1n, qc, pi_)
            k3q, k3n = _shaft_rhs(q0 + 0.5 * h * k2q, n0 + 0.5 * h * k2n, qc, pi_)
            k4q, k4n = _shaft_rhs(q0 + h * k3q, n0 + h * k3n, qc, pi_)
            qm[i] = q0 + h / 6.0 * (k1q + 2.0 * k2q + 2.0 * k3q + k4q)
            n[i] = n0 + h / 6.0 * (k1n + 2.0 * k2n + 2.0 * k3n + k4n)
            qc_out[i] = qc
            if not thrust_mode:
                nd[i] = n[i]


@njit(cache=True)
def _outputs(n: Array, qm: Array, alpha: Array, p: Array, thrust_factor: Array) -> Array:
    """Rows T_a (times the thrust factor), alpha, n, Q_m, Q_a, P_a = 2 pi n Q_a and
    2 pi n Q_m for every thruster (eq. 2.28e, 2.29), in one fresh array."""
    out = np.empty((7, n.shape[0]))
    for i in range(n.shape[0]):
        t_a, q_a, _ = _shaft_loads(n[i], p[i])
        out[0, i] = t_a * thrust_factor[i]
        out[1, i] = alpha[i]
        out[2, i] = n[i]
        out[3, i] = qm[i]
        out[4, i] = q_a
        out[5, i] = TWO_PI * n[i] * q_a
        out[6, i] = TWO_PI * n[i] * qm[i]
    return out


@njit(cache=True)
def _arc_hits_sector(a0: float, length: float, s0: float, s_len: float) -> bool:
    """True if the arc a0 -> a0 + length (positive sense) overlaps the open sector.

    Overlaps thinner than 1e-9 rad are rounding, not entry: a thruster resting on a sector's
    edge (the servo stops there) must still be free to turn away from it.
    """
    eps = 1e-9
    if length <= eps:
        return False
    return ((s0 - a0) % TWO_PI) < length - eps or ((a0 - s0) % TWO_PI) < s_len - eps


@njit(cache=True)
def slew_azimuths(
    alpha: Array,
    target: Array,
    rate: Array,
    dt: float,
    sectors: Array,
    nsec: Array,
) -> None:
    """Rate-limited azimuth servo that never crosses a forbidden sector, in place.

    The servo's own loop is far faster than its slew limit, so it is modelled as a tracker
    that moves by at most rate * dt per step. Of the two ways round it takes the shorter one
    that crosses no sector (the long way if the short one is blocked); a target inside a
    sector is replaced by the nearer edge of that sector.
    """
    for i in range(alpha.shape[0]):
        tgt = target[i]
        for k in range(nsec[i]):
            s0, s_len = sectors[i, k, 0], sectors[i, k, 1]
            off = (tgt - s0) % TWO_PI
            if 0.0 < off < s_len:
                tgt = s0 if off < 0.5 * s_len else s0 + s_len
        d_pos = (tgt - alpha[i]) % TWO_PI
        if d_pos == 0.0:
            continue
        d_neg = TWO_PI - d_pos
        pos_ok = True
        neg_ok = True
        for k in range(nsec[i]):
            s0, s_len = sectors[i, k, 0], sectors[i, k, 1]
            if _arc_hits_sector(alpha[i], d_pos, s0, s_len):
                pos_ok = False
            if _arc_hits_sector(tgt, d_neg, s0, s_len):
                neg_ok = False
        if pos_ok and (d_pos <= d_neg or not neg_ok):
            move = min(d_pos, rate[i] * dt)
        elif neg_ok:
            move = -min(d_neg, rate[i] * dt)
        else:
            move = 0.0  # target in a region cut off by sectors on both sides: hold
        a = alpha[i] + move
        alpha[i] = (a + math.pi) % TWO_PI - math.pi


@njit(cache=True)
def _advance_bank(
    qm: Array,
    n: Array,
    xi: Array,
    nd: Array,
    cmd: Array,
    thrust_mode: bool,
    tripped: NDArray[np.bool_],
    p: Array,
    dt: float,
    nsub: int,
    qc_out: Array,
    alpha: Array,
    alpha_cmd: Array,
    rate: Array,
    frozen: NDArray[np.bool_],
    sectors: Array,
    nsec: NDArray[np.int64],
    thrust_factor: Array,
) -> Array:
    """One bank step in one compiled call: shafts (``_integrate_shafts``), servos
    (``slew_azimuths``, a frozen azimuth at rate 0), then the packed ``_outputs``."""
    _integrate_shafts(qm, n, xi, nd, cmd, thrust_mode, tripped, p, dt, nsub, qc_out)
    rate_now = np.empty(rate.shape[0])
    for i in range(rate.shape[0]):
        rate_now[i] = 0.0 if frozen[i] else rate[i]
    slew_azimuths(alpha, alpha_cmd, rate_now, dt, sectors, nsec)
    return _outputs(n, qm, alpha, p, thrust_factor)


@dataclass
class BankOutput:
    """What a :class:`ThrusterBank` delivers after a step, one entry per thruster.

    Attributes
    ----------
    thrust : (r,) ndarray
        Propeller thrust T_a along the azimuth direction, negative astern. [N]
    alpha : (r,) ndarray
        Azimuth angles. [rad]
    n : (r,) ndarray
        Shaft speeds. [rev/s]
    Q_m, Q_a : (r,) ndarray
        Motor and propeller load torque. [N m]
    power : (r,) ndarray
        Propeller power P_a = 2 pi n Q_a (thesis eq. 2.28e). [W]
    motor_power : (r,) ndarray
        Motor shaft power 2 pi n Q_m, what the power plant supplies (before motor losses). [W]
    """

    thrust: Array
    alpha: Array
    n: Array
    Q_m: Array
    Q_a: Array
    power: Array
    motor_power: Array


class ThrusterBank:
    """All thrusters of a rig as one block with explicit state (Q_m, n, alpha per thruster).

    Each shaft follows thesis eq. 2.28-2.29 (Smogeli et al. 2005):
    ``Q_m' = (Q_c - Q_m) / T_m`` and ``2 pi I_s n' = Q_m - Q_a(n) - Q_f(n)`` with n in rev/s
    (omega = 2 pi n), ``T_a = KT rho D^4 |n| n``, ``Q_a = KQ rho D^5 |n| n``,
    ``Q_f = k_f omega``, ``P_a = 2 pi n Q_a``. A local speed controller turns the commanded
    thrust into Q_c; the azimuth servo is rate-limited and avoids forbidden sectors.

    The thesis gives n "in [RPM]" under eq. 2.29; KT and KQ are dimensionless only with n in
    rev/s, which is what is used here (and I_s omega' of eq. 2.28b becomes 2 pi I_s n').

    Parameters
    ----------
    thrusters : sequence of ThrusterData
    speed_bandwidth : float
        Closed-loop bandwidth of the shaft-speed PI. K_p = 2 pi I_s omega_b puts the loop's
        dominant pole near omega_b; K_i = K_p omega_b / 4 keeps about 14 degrees of phase for
        the integral action. [rad/s]
    ramp_bandwidth : float
        omega_r of the first-order speed ramp on n_ref (the thrust response time constant is
        about 1 / omega_r when no limit binds). [rad/s]
    max_substep : float
        Largest internal integration / controller step; at most T_m / 5 is used. [s]

    Notes
    -----
    The state is public (``Q_m``, ``n``, ``alpha``, ``xi`` the PI integrator, ``n_d`` the
    ramped speed reference) so that the engine can checkpoint and restore it; nothing else is
    kept between steps.
    """

    def __init__(
        self,
        thrusters: Sequence[ThrusterData],
        speed_bandwidth: float = 2.0,
        ramp_bandwidth: float = 1.0,
        max_substep: float = 0.01,
    ) -> None:
        check_layout(thrusters)
        if not (math.isfinite(speed_bandwidth) and speed_bandwidth > 0.0):
            raise ValueError(f"speed_bandwidth = {speed_bandwidth!r}: must be > 0 rad/s")
        if not (math.isfinite(ramp_bandwidth) and ramp_bandwidth > 0.0):
            raise ValueError(f"ramp_bandwidth = {ramp_bandwidth!r}: must be > 0 rad/s")
        if not (math.isfinite(max_substep) and max_substep > 0.0):
            raise ValueError(f"max_substep = {max_substep!r}: must be > 0 s")
        self.thrusters = list(thrusters)
        r = len(self.thrusters)
        p = np.empty((r, _N_PARAMS))
        for i, t in enumerate(self.thrusters):
            kp = TWO_PI * t.shaft_inertia * speed_bandwidth
            p[i, :_P_CTF] = (
                t.diameter,
                t.kt_forward,
                t.kt_reverse,
                t.kq_forward,
                t.kq_reverse,
                t.shaft_inertia,
                t.motor_time_constant,
                t.friction_coefficient,
                t.max_shaft_speed,
                t.max_power,
                t.max_torque,
                t.rho,
                kp,
                kp * speed_bandwidth / 4.0,
                t.bollard_thrust_forward,
                t.bollard_thrust_reverse,
                ramp_bandwidth,
            )
        _derived_params(p)
        self._p = p
        self._h_max = min(max_substep, 0.2 * float(p[:, _P_TM].min()))
        self._rate = np.array([t.azimuth_rate for t in self.thrusters])
        n_s = max(1, max(len(t.forbidden_sectors) for t in self.thrusters))
        self._sectors = np.zeros((r, n_s, 2))
        self._nsec = np.zeros(r, dtype=np.int64)
        for i, t in enumerate(self.thrusters):
            for k, (a, b) in enumerate(t.forbidden_sectors):
                self._sectors[i, k] = (a, _sector_length(a, b))
            self._nsec[i] = len(t.forbidden_sectors)
        self.Q_m = np.zeros(r)
        self.n = np.zeros(r)
        self.xi = np.zeros(r)
        self.n_d = np.zeros(r)
        self.alpha = wrap_pi([t.alpha0 for t in self.thrusters])
        self.Q_c = np.zeros(r)
        # injected failures (mark_failed)
        self.tripped = np.zeros(r, dtype=bool)
        self.frozen = np.zeros(r, dtype=bool)
        self.thrust_factor = np.ones(r)

    @property
    def size(self) -> int:
        """Number of thrusters r."""
        return self._p.shape[0]

    @property
    def positions(self) -> Array:
        """(r, 3) hub positions, body frame, z down. [m]"""
        return np.array([t.position for t in self.thrusters])

    def _vec(self, x: ArrayLike) -> Array:
        """A fresh float64 (r,) array from a scalar or an (r,) sequence."""
        a = np.array(x, dtype=np.float64)
        if a.shape == (self.size,):
            return a
        if a.ndim == 0:
            return np.full(self.size, float(a))
        raise ValueError(f"expected a scalar or {self.size} values, got shape {a.shape}")

    def set_steady(self, thrust: ArrayLike, alpha: ArrayLike | None = None) -> None:
        """Put every shaft in the steady state that delivers ``thrust`` [N] (no transient).

        Speeds come from inverting eq. 2.29a; the motor torque balances load plus friction, and
        the PI integrator starts at zero since the feed-forward carries the steady torque.
        """
        t = self._vec(thrust)
        p = self._p
        t = np.clip(t, -p[:, _P_TREV], p[:, _P_TFWD])
        kt = np.where(t >= 0.0, p[:, _P_KTF], p[:, _P_KTR])
        with np.errstate(divide="ignore", invalid="ignore"):
            n = np.sign(t) * np.sqrt(np.abs(t) / (kt * p[:, _P_RHO] * p[:, _P_D] ** 4))
        self.n = np.where(t == 0.0, 0.0, n)
        self.Q_m = np.array([sum(_shaft_loads(ni, p[i])[1:]) for i, ni in enumerate(self.n)])
        self.Q_c = self.Q_m.copy()
        self.xi = np.zeros(self.size)
        self.n_d = self.n.copy()
        if alpha is not None:
            self.alpha = wrap_pi(self._vec(alpha))

    def _cmd_vec(self, x: ArrayLike) -> Array:
        """``x`` as a float64 (r,) array; an array that already is one is used as it is (the
        kernels only read commands)."""
        if type(x) is np.ndarray and x.dtype == np.float64 and x.shape == (self.size,):
            return x
        return self._vec(x)

    def _advance(
        self, dt: float, cmd: Array, thrust_mode: bool, alpha_cmd: ArrayLike
    ) -> BankOutput:
        if not (math.isfinite(dt) and dt > 0.0):
            raise ValueError(f"dt = {dt!r}: must be > 0 s")
        nsub = max(1, math.ceil(dt / self._h_max - 1e-9))
        out = _advance_bank(
            self.Q_m,
            self.n,
            self.xi,
            self.n_d,
            cmd,
            thrust_mode,
            self.tripped,
            self._p,
            dt,
            nsub,
            self.Q_c,
            self.alpha,
            self._cmd_vec(alpha_cmd),
            self._rate,
            self.frozen,
            self._sectors,
            self._nsec,
            self.thrust_factor,
        )
        return BankOutput(out[0], out[1], out[2], out[3], out[4], out[5], out[6])

    def mark_failed(self, i: int, mode: str, *, fraction: float | None = None) -> None:
        """Inject a failure into thruster ``i`` (0-based), for fault simulations.

        Parameters
        ----------
        i : int
        mode : {"stopped", "frozen", "thrust_loss"}
            ``stopped``: the drive trips, Q_c = 0 and the shaft runs down; ``frozen``: the
            azimuth no longer turns; ``thrust_loss``: the propeller delivers only
            ``1 - fraction`` of its thrust (torque and power unchanged, as with a damaged or
            fouled propeller; conservative for the power plant).
        fraction : float, optional
            Thrust lost, in [0, 1]. [-]
        """
        if not 0 <= int(i) < self.size:
            raise ValueError(f"thruster index i = {i!r}: must be in 0..{self.size - 1}")
        if mode == "stopped":
            self.tripped[i] = True
        elif mode == "frozen":
            self.frozen[i] = True
        elif mode == "thrust_loss":
            if fraction is None or not 0.0 <= fraction <= 1.0:
                raise ValueError(f"fraction = {fraction!r}: the thrust lost must be in [0, 1]")
            self.thrust_factor[i] = 1.0 - fraction
        else:
            raise ValueError(f"mode = {mode!r}: must be 'stopped', 'frozen' or 'thrust_loss'")

    def restore(self, i: int) -> None:
        """Clear every failure of thruster ``i``."""
        self.tripped[i] = False
        self.frozen[i] = False
        self.thrust_factor[i] = 1.0

    def step(self, dt: float, thrust_cmd: ArrayLike, alpha_cmd: ArrayLike) -> BankOutput:
        """Advance all thrusters by ``dt`` under thrust and azimuth commands.

        Parameters
        ----------
        dt : float
            Step length; integrated internally in substeps of at most ``max_substep``. [s]
        thrust_cmd : (r,) array_like
            Commanded thrust, negative astern; clipped to the bollard limits. [N]
        alpha_cmd : (r,) array_like
            Commanded azimuth angles. [rad]

        Returns
        -------
        BankOutput
            The state at the end of the step.
        """
        return self._advance(dt, self._cmd_vec(thrust_cmd), True, alpha_cmd)

    def step_torque(self, dt: float, torque_cmd: ArrayLike, alpha_cmd: ArrayLike) -> BankOutput:
        """As :meth:`step`, but Q_c [N m] is given directly (open loop, no speed controller)."""
        return self._advance(dt, self._cmd_vec(torque_cmd), False, alpha_cmd)

    def output(self) -> BankOutput:
        """Thrust, torque and power at the present state (eq. 2.28e, 2.29)."""
        out = _outputs(self.n, self.Q_m, self.alpha, self._p, self.thrust_factor)
        return BankOutput(out[0], out[1], out[2], out[3], out[4], out[5], out[6])


def scale_thruster_data(
    data: ThrusterData, lam: float, rho_to: float | None = None
) -> ThrusterData:
    """A copy of one thruster at another Froude scale (and water density).

    Froude similarity (thesis eq. 2.39, :func:`posmoor.vessel.scaling.scale_factor`) with
    lam = L_to / L_from and rr = rho_to / rho_from: position and diameter x lam; shaft
    inertia x rr lam^5; motor time constant x lam^0.5; shaft speeds and the azimuth rate
    x lam^-0.5; torques x rr lam^4; power x rr lam^3.5; the friction coefficient
    [N m s/rad] x rr lam^4.5; a thrust limit x rr lam^3. KT, KQ, angles and sectors are
    unchanged, so T = KT rho D^4 n|n| scales as a force and P = 2 pi n Q as a power, and the
    shaft time constants as times: a scaled bank is Froude-similar to the original.

    Parameters
    ----------
    data : ThrusterData
    lam : float
        Length ratio L_to / L_from (0.01 takes full scale to the 1:100 model). [-]
    rho_to : float or None
        Water density of the result; None keeps ``data.rho``. [kg/m^3]

    Returns
    -------
    ThrusterData
    """
    from posmoor.vessel.scaling import scale_factor

    rho_to = data.rho if rho_to is None else float(rho_to)
    rr = rho_to / data.rho

    def f(kind: str) -> float:
        return scale_factor(kind, lam, rr)

    return dataclasses.replace(
        data,
        position=tuple(v * lam for v in data.position),
        diameter=data.diameter * lam,
        shaft_inertia=data.shaft_inertia * f("inertia"),
        motor_time_constant=data.motor_time_constant * f("time"),
        # N m s/rad: a moment times a time
        friction_coefficient=data.friction_coefficient * f("moment") * f("time"),
        max_shaft_speed=data.max_shaft_speed * f("frequency"),
        max_power=data.max_power * f("power"),
        max_torque=data.max_torque * f("moment"),
        azimuth_rate=data.azimuth_rate * f("angular_velocity"),
        max_thrust=None if data.max_thrust is None else data.max_thrust * f("force"),
        rho=rho_to,
    )
