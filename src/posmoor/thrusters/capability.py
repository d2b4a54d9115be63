"""Thrust capability: the largest horizontal force the azimuths can hold in each direction
with zero yaw moment (a DP capability plot, cf. DNV-ST-0111), intact and after a failure."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from scipy.optimize import linprog

from posmoor.thrusters.allocation import extended_configuration_matrix
from posmoor.thrusters.azimuth import ThrusterData

Array = NDArray[np.float64]


@dataclass
class Envelope:
    """Attainable horizontal force against direction.

    Attributes
    ----------
    direction : (n,) ndarray
        Force direction in the body frame, from x (forward) towards y (starboard). [rad]
    intact : (n,) ndarray
        Largest force with every thruster working. [N]
    failed : (r, n) ndarray
        The same with thruster i (row i, 0-based) stopped. [N]
    worst : (n,) ndarray
        Pointwise worst single failure, ``failed.min(axis=0)``. [N]
    worst_thruster : (n,) ndarray of int
        The thruster (1-based) whose loss gives ``worst`` in each direction.
    n_polygon : int
        Sides of the inscribed polygon standing for each thruster's thrust disc.
    """

    direction: Array
    intact: Array
    failed: Array
    worst: Array
    worst_thruster: NDArray[np.int64]
    n_polygon: int

    @property
    def worst_overall(self) -> int:
        """The single thruster (1-based) whose loss leaves the smallest minimum force."""
        return int(np.argmin(self.failed.min(axis=1))) + 1


def max_force(
    thrusters: Sequence[ThrusterData],
    direction: float,
    working: Sequence[bool] | None = None,
    n_polygon: int = 64,
) -> float:
    """Largest force F in one body-frame direction with zero yaw moment, by linear programming.

    max F  s.t.  sum_i F_i = F [cos b, sin b],  sum_i (l_xi F_yi - l_yi F_xi) = 0,
    v_k . F_i <= c_i cos(pi / N)  (each thrust disc of radius c_i by its inscribed N-gon),

    in the extended thrust F_i = (F_xi, F_yi) (Fossen 2021 ch. 11), solved with HiGHS. The
    polygon makes the answer conservative by at most 1 - cos(pi / N) (0.12 % at N = 64).
    Forbidden sectors make the feasible set non-convex and are not taken into account here.

    Parameters
    ----------
    thrusters : sequence of ThrusterData
    direction : float
        From body x towards y. [rad]
    working : sequence of bool or None
        Which thrusters can push (default all).
    n_polygon : int
        N. [-]

    Returns
    -------
    float
        [N]
    """
    r = len(thrusters)
    work = np.ones(r, dtype=bool) if working is None else np.asarray(working, dtype=bool)
    idx = np.flatnonzero(work)
    k = idx.size
    if k == 0:
        return 0.0
    pos = np.array([t.position for t in thrusters])[idx]
    cap = np.array([t.thrust_capacity for t in thrusters])[idx]
    te = extended_configuration_matrix(pos)[[0, 1, 5]]
    nv = 2 * k + 1
    a_eq = np.zeros((3, nv))
    a_eq[:, : 2 * k] = te
    a_eq[0, -1] = -math.cos(direction)
    a_eq[1, -1] = -math.sin(direction)
    th = (2.0 * np.arange(n_polygon) + 1.0) * math.pi / n_polygon
    normals = np.column_stack([np.cos(th), np.sin(th)])
    a_ub = np.zeros((n_polygon * k, nv))
    b_ub = np.zeros(n_polygon * k)
    for j in range(k):
        a_ub[j * n_polygon : (j + 1) * n_polygon, 2 * j : 2 * j + 2] = normals
        b_ub[j * n_polygon : (j + 1) * n_polygon] = cap[j] * math.cos(math.pi / n_polygon)
    c = np.zeros(nv)
    c[-1] = -1.0
    bounds = [(None, None)] * (2 * k) + [(0.0, None)]
    res = linprog(
        c, A_ub=a_ub, b_ub=b_ub, A_eq=a_eq, b_eq=np.zeros(3), bounds=bounds, method="highs"
    )
    if res.status != 0:
        raise RuntimeError(f"capability LP failed in direction {direction} rad: {res.message}")
    return float(res.x[-1])


def capability_envelope(
    thrusters: Sequence[ThrusterData], n_directions: int = 72, n_polygon: int = 64
) -> Envelope:
    """Capability intact and with each single thruster stopped (the ALS case, docs/references.md).

    Parameters
    ----------
    thrusters : sequence of ThrusterData
    n_directions : int
        Directions evenly spaced over 360 degrees.
    n_polygon : int
        Polygon sides per thrust disc (see :func:`max_force`).
    """
    if int(n_directions) < 4:
        raise ValueError(f"n_directions = {n_directions!r}: must be >= 4")
    r = len(thrusters)
    beta = np.arange(int(n_directions)) * (2.0 * math.pi / int(n_directions))
    intact = np.array([max_force(thrusters, b, None, n_polygon) for b in beta])
    failed = np.empty((r, beta.size))
    for i in range(r):
        working = np.ones(r, dtype=bool)
        working[i] = False
        failed[i] = [max_force(thrusters, b, working, n_polygon) for b in beta]
    worst_i = np.argmin(failed, axis=0)
    return Envelope(
        direction=beta,
        intact=intact,
        failed=failed,
        worst=failed[worst_i, np.arange(beta.size)],
        worst_thruster=(worst_i + 1).astype(np.int64),
        n_polygon=int(n_polygon),
    )
