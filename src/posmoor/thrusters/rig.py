"""A rig's own thrusters, from its vessel data: depth and capacity for the control laws.

The control laws need two numbers of the thruster installation: the depth l_z of the
azimuths (their horizontal thrust gives roll and pitch moments, errata 23) and the horizontal
thrust and yaw moment they can deliver. Both come from the scenario's vessel file
(``extras.thrusters``), never from a CyberRig I constant, so that a user's rig gets its own.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

from posmoor.thrusters.azimuth import ThrusterData, scale_thruster_data
from posmoor.thrusters.config import thrusters_from_extras


def vessel_thrusters(vessel: Any) -> list[ThrusterData]:
    """The vessel's thrusters at the vessel's (scenario's) scale and water density.

    Parameters
    ----------
    vessel : posmoor.vessel.model.Vessel
        Possibly Froude-scaled; its ``extras.thrusters`` are at their own ``scale``.

    Raises
    ------
    ValueError
        The vessel file has no (valid) ``extras.thrusters``; the message names the vessel.
    """
    extras = getattr(vessel, "extras", None) or {}
    if "thrusters" not in extras:
        raise ValueError(
            f"vessel {vessel.name!r} has no thruster data (extras.thrusters in its file)"
        )
    base, data_scale = thrusters_from_extras(extras, where=f"vessel {vessel.name!r}")
    lam = data_scale / float(vessel.scale)
    if lam != 1.0 or base[0].rho != vessel.rho:
        base = [scale_thruster_data(t, lam, vessel.rho) for t in base]
    return base


def thruster_depth(thrusters: Sequence[ThrusterData]) -> float:
    """Mean depth l_z of the thrusters below the waterline, z down (errata 23). [m]"""
    if not thrusters:
        raise ValueError("no thrusters: the thruster depth is undefined")
    return sum(float(t.position[2]) for t in thrusters) / len(thrusters)


def thrust_capacity(thrusters: Sequence[ThrusterData]) -> tuple[float, float]:
    """Horizontal thrust and yaw moment capacity of a thruster set. [N], [N m]

    The forward capacity of every unit summed: all aligned for the force, all tangential for
    the moment (capacity times the arm |(x, y)| about CO).
    """
    f = sum(t.thrust_capacity for t in thrusters)
    n = sum(t.thrust_capacity * math.hypot(t.position[0], t.position[1]) for t in thrusters)
    return float(f), float(n)
