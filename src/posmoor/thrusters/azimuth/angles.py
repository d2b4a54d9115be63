"""Azimuth angle helpers: wrapping and forbidden sectors."""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

Array = NDArray[np.float64]


TWO_PI = 2.0 * math.pi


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
