"""Weighted pseudo-inverse allocation on fixed angles (Fossen 2021, ch. 11)."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import ArrayLike, NDArray

from posmoor.thrusters.allocation.common import (
    AllocationResult,
    FailureMode,
    _check_dofs,
    _check_index,
    _demand,
    _FailureBook,
    _load_scales,
    _power_coefficients,
)
from posmoor.thrusters.allocation.kernels import _loads
from posmoor.thrusters.allocation.matrices import DOFS_3, configuration_matrix
from posmoor.thrusters.azimuth import (
    ThrusterData,
    check_layout,
    wrap_pi,
)

Array = NDArray[np.float64]


class PseudoInverseAllocator:
    """Weighted pseudo-inverse on fixed angles: min f' W f subject to T(alpha) f = tau.

    ``f = W^-1/2 pinv(T W^-1/2) tau`` (Fossen 2021, ch. 11, with ``pinv`` so that a
    rank-deficient T, such as the 5-DOF one below, gives the least-squares demand). Limits
    are not enforced; ``saturated`` flags thrusters over their capacity.

    Parameters
    ----------
    positions : (r, 3) array_like
        Body frame, z down. [m]
    alpha_fixed : (r,) array_like
        The fixed angles. [rad]
    weights : (r,) array_like or None
        Cost per unit thrust squared (default 1). A thruster with ``THRUST_LOSS`` has its
        weight divided by the remaining capacity squared, so its share shrinks in proportion.
    dofs : tuple of int
        (0, 1, 5) or (0, 1, 3, 4, 5).
    capacity : (r,) array_like or None
        Forward thrust limit, only for ``saturated`` and the default force scale. [N]

    Notes
    -----
    With every thruster at the same depth l_z, the roll row of T is -l_z times the sway row
    and the pitch row l_z times the surge row: in 5 DOF, T has rank 3, and roll and pitch
    moments can only be had through the sway and surge forces that make them.
    """

    STATE = ("alpha", "_fail")  # mutable state, for checkpoints
    STATE_REBUILD = "_build"  # derived data rebuilt from STATE

    def __init__(
        self,
        positions: ArrayLike,
        alpha_fixed: ArrayLike,
        weights: ArrayLike | None = None,
        dofs: Sequence[int] = DOFS_3,
        capacity: ArrayLike | None = None,
    ) -> None:
        pos = np.asarray(positions, dtype=np.float64)
        if pos.ndim != 2 or pos.shape[1] != 3 or pos.shape[0] == 0:
            raise ValueError(f"positions: shape {pos.shape}: must be (r, 3) with r >= 1")
        check_layout([ThrusterData(position=tuple(p)) for p in pos])
        r = pos.shape[0]
        alpha = np.asarray(alpha_fixed, dtype=np.float64).ravel()
        if alpha.shape != (r,) or not np.all(np.isfinite(alpha)):
            raise ValueError(f"alpha_fixed = {alpha!r}: must be {r} finite angles [rad]")
        w = np.ones(r) if weights is None else np.asarray(weights, dtype=np.float64).ravel()
        if w.shape != (r,) or not np.all(w > 0.0):
            raise ValueError(f"weights = {w!r}: must be {r} values > 0")
        cap = np.full(r, np.inf) if capacity is None else np.asarray(capacity, float).ravel()
        if cap.shape != (r,) or np.any(cap < 0.0):
            raise ValueError(f"capacity = {cap!r}: must be {r} values >= 0 [N]")
        self.positions = pos
        self.alpha = wrap_pi(alpha)
        self.weights = w
        self.capacity = cap
        self.dofs = _check_dofs(dofs)
        self._dof_idx = np.array(self.dofs, dtype=np.int64)
        finite = cap[np.isfinite(cap)]
        self._scales = _load_scales(pos, float(finite.max()) if finite.size else 1e6, self.dofs)
        self._fail = _FailureBook(r)
        # the default 4 MW unit's coefficients when only positions are known
        self._power_coeff = _power_coefficients([ThrusterData(position=(0.0, 0.0, 0.0))] * r)
        self._build()

    @classmethod
    def from_thrusters(
        cls,
        thrusters: Sequence[ThrusterData],
        weights: ArrayLike | None = None,
        dofs: Sequence[int] = DOFS_3,
    ) -> PseudoInverseAllocator:
        """On the thrusters' installed angles ``alpha0``, with their capacities."""
        check_layout(thrusters)
        alloc = cls(
            [t.position for t in thrusters],
            [t.alpha0 for t in thrusters],
            weights,
            dofs,
            [t.thrust_capacity for t in thrusters],
        )
        alloc._power_coeff = _power_coefficients(thrusters)
        return alloc

    def _build(self) -> None:
        f = self._fail
        alpha = np.where(f.frozen, f.frozen_angle, self.alpha)
        self._alpha_now = wrap_pi(alpha)
        work = f.working
        t = configuration_matrix(self._alpha_now, self.positions)[list(self.dofs)]
        w_eff = self.weights / np.where(work, f.factor, 1.0) ** 2
        # scale rows so that pinv's rank decision does not mix N and N m
        tn = t[:, work] / self._scales[:, None]
        wi = 1.0 / np.sqrt(w_eff[work])
        self._gain = np.zeros((len(self.positions), len(self.dofs)))
        self._gain[work] = (
            wi[:, None] * np.linalg.pinv(tn * wi[None, :], rcond=1e-10) / self._scales[None, :]
        )

    def mark_failed(
        self,
        i: int,
        mode: FailureMode | str,
        *,
        angle: float | None = None,
        fraction: float | None = None,
    ) -> None:
        """Declare thruster ``i`` (0-based) failed and redistribute.

        Parameters
        ----------
        i : int
        mode : FailureMode or its value
            ``stopped`` (column dropped), ``frozen`` (stuck at ``angle``, default its fixed
            angle), ``thrust_loss`` (``fraction`` of capacity lost).
        """
        i = _check_index(i, len(self.positions))
        self._fail.mark(i, mode, angle, fraction, float(self.alpha[i]))
        self._build()

    def restore(self, i: int) -> None:
        """Undo every failure of thruster ``i``."""
        self._fail.restore(_check_index(i, len(self.positions)))
        self._build()

    def allocate(self, tau: ArrayLike) -> AllocationResult:
        """Thrusts for a demand ``tau`` (6 entries, or one per controlled DOF). [N, N m]"""
        demand = _demand(tau, self.dofs)
        thrust = self._gain @ demand[self._dof_idx]
        produced, residual, power, saturated, shortfall = _loads(
            self._alpha_now,
            thrust,
            self.positions,
            self._power_coeff,
            self.capacity * self._fail.factor,
            demand,
            self._dof_idx,
            self._scales,
        )
        return AllocationResult(
            thrust=thrust,
            alpha=self._alpha_now.copy(),
            tau_demand=demand,
            tau=produced,
            residual=residual,
            slack=None,
            shortfall=shortfall,
            power=power,
            saturated=saturated,
            dofs=self.dofs,
        )
