"""Azimuth thruster data: the 4 MW reference unit (docs/references.md, Smogeli 2006), one
thruster's parameters, propeller power, layout checks, the CyberRig I set (thesis
Appendix D) and Froude scaling of a thruster."""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray

from posmoor.constants import RHO_SEA
from posmoor.thrusters.azimuth.angles import TWO_PI, _sector_length, in_sector

Array = NDArray[np.float64]


# Full-scale 4 MW azimuth thruster (docs/references.md, Thrusters: Smogeli 2006 / MarPowSim).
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


@dataclass(frozen=True)
class ThrusterData:
    """One azimuth thruster: placement, propeller, shaft drive and azimuth servo.

    Defaults are the full-scale 4 MW unit of Smogeli (2006) as used in NTNU's MarPowSim
    (docs/references.md): D = 4 m, KT0 = 0.445, KQ0 = 0.0666, I_s = 25e3 kg m^2, P_max = 4 MW. The
    remaining defaults are assumptions typical of such a unit and say so; replace them with the
    maker's data when it is known.

    Attributes
    ----------
    position : (3,) tuple of float
        Propeller hub in the body frame about CO, x forward, y starboard, z DOWN
        (docs/conventions.md). CyberRig I thrusters 23 m below the waterline have z = +23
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
                # numbering from 1 in anything a user reads (docs/conventions.md)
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
