"""Slow estimates the supervisor's rules watch: the mean environmental load from the
observer's bias, and the line-tension margins."""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

Array = NDArray[np.float64]


def tension_margins(tension: Array, mbl: Array) -> Array:
    """Remaining capacity of each line, ``(MBL - T) / MBL``. [-]

    Parameters
    ----------
    tension : (n,) array
        Measured or estimated fairlead tensions (NaN: unknown, margin NaN). [N]
    mbl : (n,) array
        Minimum breaking load of each line, > 0. [N]

    Returns
    -------
    (n,) array
        1 for a slack line, 0 at the breaking load, negative beyond. [-]
    """
    mbl = np.asarray(mbl, dtype=float)
    if not np.all(mbl > 0.0):
        raise ValueError(f"mbl = {mbl.tolist()}: each entry must be > 0 [N]")
    return (mbl - np.asarray(tension, dtype=float)) / mbl


class MeanEnvironmentEstimator:
    """Mean environmental load: the observer's bias through a first-order low-pass.

    The passive observer's bias ``b`` (thesis eq. 2.33; earth-fixed axes rotated by yaw,
    see :mod:`posmoor.navigation.observers`) absorbs every slowly varying load the model
    lacks: mean wind, current and wave drift. Its mean over ``time_constant`` is the mean
    environmental load the mooring and thrusters must hold.

    Parameters
    ----------
    time_constant : float
        Low-pass time constant, > 0 (a few minutes: longer than the slow-drift periods). [s]
    """

    def __init__(self, time_constant: float = 600.0):
        if not time_constant > 0.0:
            raise ValueError(f"time_constant = {time_constant!r} is invalid: it must be > 0 s")
        self.time_constant = float(time_constant)
        self.mean: Array | None = None
        self._t: float | None = None
        self._k = 0

    def step(self, t: float, bias: Array) -> Array:
        """Update with the bias estimate at t.

        Parameters
        ----------
        t : float
            [s]
        bias : (6,) or (3,) array
            Observer bias; the horizontal [X, Y, N] are entries 0, 1, 5 of a 6-vector.
            [N, N, N m]

        Returns
        -------
        (4,) array
            [mean X, mean Y, mean N, horizontal magnitude] [N, N, N m, N]; the direction the
            mean load pushes the rig towards is ``atan2(Y, X)`` (clockwise from North).
        """
        b = np.asarray(bias, dtype=float)
        h = b[[0, 1, 5]] if b.size == 6 else b[:3]
        self._k += 1
        if self.mean is None:
            self.mean = h.copy()
        else:
            dt = t - self._t
            # growing-memory mean until the filter has seen one time constant
            a = max(1.0 / self._k, 1.0 - math.exp(-dt / self.time_constant))
            self.mean += a * (h - self.mean)
        self._t = t
        return np.array([*self.mean, math.hypot(self.mean[0], self.mean[1])])
