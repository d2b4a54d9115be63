"""What both allocators share: the result, failure modes and book-keeping, demand and
scale helpers, the |T|^(3/2) power coefficients."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from enum import StrEnum

import numpy as np
from numpy.typing import ArrayLike, NDArray

from posmoor.thrusters.allocation.matrices import DOFS_3, DOFS_5
from posmoor.thrusters.azimuth import (
    ThrusterData,
    propeller_power,
)

Array = NDArray[np.float64]


class FailureMode(StrEnum):
    """How a thruster has failed (for ``mark_failed``)."""

    STOPPED = "stopped"  # no thrust at all
    FROZEN = "frozen"  # azimuth stuck; the propeller still runs, ahead and astern
    THRUST_LOSS = "thrust_loss"  # a fraction of its capacity is lost


@dataclass
class AllocationResult:
    """One allocation.

    Attributes
    ----------
    thrust : (r,) ndarray
        Thrust per thruster along its angle; negative astern. [N]
    alpha : (r,) ndarray
        Azimuth angle per thruster, in [-pi, pi). [rad]
    tau_demand : (6,) ndarray
        The demand, with zeros in the DOFs not controlled. [N, N m]
    tau : (6,) ndarray
        The load the thrusters produce, T(alpha) thrust (all six DOFs). [N, N m]
    residual : (m,) ndarray
        tau_demand - tau in the controlled DOFs. [N, N m]
    slack : (m,) ndarray or None
        The QP's slack s in ``T(alpha) f + s = tau_demand`` (None for the pseudo-inverse).
    shortfall : float
        Unmet share of the demand, ||residual|| / ||tau_demand|| over the controlled DOFs,
        with forces and moments made comparable by the allocator's scales (0 = met). [-]
    power : (r,) ndarray
        Steady shaft power estimate per thruster, the |T|^(3/2) law. [W]
    saturated : (r,) ndarray of bool
        Thrusters at their capacity: for the QP, on or beyond the inscribed circle of the
        polygon (cos(pi/N) of the capacity); for the unconstrained pseudo-inverse, at or
        over the capacity.
    dofs : tuple of int
        The controlled DOFs, indices into (surge, sway, heave, roll, pitch, yaw).
    iterations : int
        Active-set iterations of the QP solver (0 for the pseudo-inverse).
    """

    thrust: Array
    alpha: Array
    tau_demand: Array
    tau: Array
    residual: Array
    slack: Array | None
    shortfall: float
    power: Array
    saturated: NDArray[np.bool_]
    dofs: tuple[int, ...]
    iterations: int = 0

    @property
    def total_power(self) -> float:
        """Sum of ``power``. [W]"""
        return float(self.power.sum())


def _check_dofs(dofs: Sequence[int]) -> tuple[int, ...]:
    d = tuple(int(k) for k in dofs)
    if d not in (DOFS_3, DOFS_5):
        raise ValueError(
            f"dofs = {dofs!r}: must be {DOFS_3} (surge, sway, yaw) or {DOFS_5} (with roll, pitch)"
        )
    return d


def _demand(tau: ArrayLike, dofs: tuple[int, ...]) -> Array:
    """Demand as a 6-vector; accepts 6 entries or one per controlled DOF."""
    t = np.asarray(tau, dtype=np.float64).ravel()
    v = t.tolist()  # six Python floats are cheaper to place than numpy scalars
    full = [0.0] * 6
    if len(v) == 6:
        for k in dofs:
            full[k] = v[k]
    elif len(v) == len(dofs):
        for j, k in enumerate(dofs):
            full[k] = v[j]
    else:
        raise ValueError(f"tau has {t.size} entries: give 6 or {len(dofs)} (one per DOF {dofs})")
    if not math.isfinite(sum(full)):
        raise ValueError(f"tau = {t!r}: must be finite")
    return np.array(full)


def _load_scales(positions: Array, force_scale: float, dofs: tuple[int, ...]) -> Array:
    """Scales that make the controlled DOFs comparable: F0 for forces, F0 L0 for moments."""
    lever = max(float(np.max(np.linalg.norm(positions, axis=1))), 1.0)
    return np.array([force_scale if k < 3 else force_scale * lever for k in dofs])


def _check_index(i: int, r: int) -> int:
    if not (0 <= int(i) < r):
        raise ValueError(f"thruster index i = {i!r}: must be in 0..{r - 1} (0-based in code)")
    return int(i)


class _FailureBook:
    """Failure state shared by the allocators: stopped, frozen angle, capacity factor."""

    STATE = ("stopped", "frozen", "frozen_angle", "factor")  # mutable state, for checkpoints

    def __init__(self, r: int) -> None:
        self.stopped = np.zeros(r, dtype=bool)
        self.frozen = np.zeros(r, dtype=bool)
        self.frozen_angle = np.zeros(r)
        self.factor = np.ones(r)

    def mark(
        self,
        i: int,
        mode: FailureMode | str,
        angle: float | None,
        fraction: float | None,
        present_angle: float,
    ) -> None:
        mode = FailureMode(mode)
        if mode is FailureMode.STOPPED:
            self.stopped[i] = True
        elif mode is FailureMode.FROZEN:
            self.frozen[i] = True
            self.frozen_angle[i] = present_angle if angle is None else float(angle)
        else:
            if fraction is None or not (0.0 <= fraction <= 1.0):
                raise ValueError(f"fraction = {fraction!r}: the thrust lost must be in [0, 1]")
            self.factor[i] = 1.0 - float(fraction)

    def restore(self, i: int) -> None:
        self.stopped[i] = False
        self.frozen[i] = False
        self.factor[i] = 1.0

    @property
    def working(self) -> NDArray[np.bool_]:
        return ~self.stopped & (self.factor > 0.0)


def _power_coefficients(thrusters: Sequence[ThrusterData]) -> Array:
    """(2, r): P / |T|^(3/2) ahead (row 0) and astern (row 1), from ``propeller_power``."""
    return np.array([[float(propeller_power(s, t)) for t in thrusters] for s in (1.0, -1.0)])
