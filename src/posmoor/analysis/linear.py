"""A linear state-space system, the hook by which observers and delays enter the linear
closed-loop model (:mod:`posmoor.control.stability`, :mod:`posmoor.analysis.delay`)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

Array = NDArray[np.float64]


@dataclass
class LinearSystem:
    """``x' = A x + B u``, ``y = C x + D u`` (the observer hook).

    For an observer, u = [y (12): eta, nu; tau (6): applied load] and y = [eta_hat, nu_hat].
    """

    A: Array
    B: Array
    C: Array
    D: Array
