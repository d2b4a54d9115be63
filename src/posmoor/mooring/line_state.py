"""Quasi-static state of one mooring line at one rig position (what ``line_states`` returns)."""

from __future__ import annotations

import math
from dataclasses import dataclass

__all__ = ["LineState"]


@dataclass(frozen=True)
class LineState:
    """Quasi-static state of one line at one rig position.

    Attributes
    ----------
    h, v : float
        Horizontal (towards the anchor) and vertical (downward) pull on the fairlead. [N]
    h_a, v_a : float
        Horizontal pull on the anchor (towards the fairlead) and its vertical component,
        upward positive (``v_a > 0`` is anchor uplift). [N]
    t_fair, t_anchor : float
        Tension magnitude at the fairlead and at the anchor. [N]
    laid_length : float
        Unstretched length resting on the seabed (touchdown point to anchor). [m]
    span, rise : float
        Horizontal anchor-fairlead distance and fairlead height above the anchor. [m]
    chord : float
        Straight anchor-fairlead distance. [m]
    regime : int
        :class:`posmoor.mooring.catenary.Regime` code.
    active : bool
        False for a broken line (all forces zero).
    """

    h: float
    v: float
    h_a: float
    v_a: float
    t_fair: float
    t_anchor: float
    laid_length: float
    span: float
    rise: float
    chord: float
    regime: int
    active: bool

    @property
    def uplift_angle_deg(self) -> float:
        """Angle of the line above the seabed at the anchor. [deg]"""
        return math.degrees(math.atan2(max(self.v_a, 0.0), self.h_a)) if self.t_anchor else 0.0
