"""The thruster bank: all thrusters of a rig as one block with explicit state."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from posmoor.thrusters.azimuth import packed
from posmoor.thrusters.azimuth.angles import TWO_PI, _sector_length, wrap_pi
from posmoor.thrusters.azimuth.data import ThrusterData, check_layout
from posmoor.thrusters.azimuth.kernels import (
    _N_PARAMS,
    _P_CTF,
    _P_D,
    _P_KTF,
    _P_KTR,
    _P_RHO,
    _P_TFWD,
    _P_TM,
    _P_TREV,
    _derived_params,
    _outputs,
    _shaft_loads,
)
from posmoor.thrusters.azimuth.packed import BankData

Array = NDArray[np.float64]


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


class _State:
    """A state array of the bank, shared with its packed kernel data: assigning to it fills
    the array in place (same shape and dtype), so the compiled step sees the new values."""

    def __set_name__(self, owner: type, name: str) -> None:
        self.slot = "_" + name + "_buf"

    def __get__(self, obj: object, objtype: type | None = None) -> NDArray:
        return getattr(obj, self.slot)

    def __set__(self, obj: object, value: ArrayLike) -> None:
        buf = getattr(obj, self.slot, None)
        if buf is None:
            setattr(obj, self.slot, np.ascontiguousarray(value))
            return
        new = np.asarray(value, dtype=buf.dtype)
        if new.shape != buf.shape:
            raise ValueError(f"{self.slot[1:-4]} has shape {new.shape}, expected {buf.shape}")
        buf[...] = new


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

    # for checkpoints (the descriptors fill the shared arrays in place)
    STATE = ("Q_m", "n", "xi", "n_d", "alpha", "Q_c", "tripped", "frozen", "thrust_factor")
    Q_m = _State()
    n = _State()
    xi = _State()
    n_d = _State()
    alpha = _State()
    Q_c = _State()
    tripped = _State()
    frozen = _State()
    thrust_factor = _State()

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
        # Packed for the compiled step (posmoor.thrusters.azimuth.packed); it shares the state
        # arrays above, which assignments to them therefore fill in place.
        self._data = BankData(
            self.Q_m, self.n, self.xi, self.n_d, self.Q_c, self.alpha, self.tripped,
            self.frozen, self.thrust_factor, self._p, self._rate, self._sectors, self._nsec,
        )  # fmt: skip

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
        nsub = self.substeps(dt)
        out = packed.advance(self._data, cmd, thrust_mode, self._cmd_vec(alpha_cmd), dt, nsub)
        return BankOutput(out[0], out[1], out[2], out[3], out[4], out[5], out[6])

    def substeps(self, dt: float) -> int:
        """Internal substeps of a step of ``dt`` [s] (each at most ``max_substep``).

        Raises
        ------
        ValueError
            ``dt`` is not a finite positive time.
        """
        if not (math.isfinite(dt) and dt > 0.0):
            raise ValueError(f"dt = {dt!r}: must be > 0 s")
        return max(1, math.ceil(dt / self._h_max - 1e-9))

    @property
    def packed(self) -> BankData:
        """The bank's packed state and constants (:mod:`~posmoor.thrusters.azimuth.packed`),
        shared with it: what a compiled caller advances in place."""
        return self._data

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
