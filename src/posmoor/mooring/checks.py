"""Checks of a quasi-static spread's configuration, before any line is solved.

Every failure is a :class:`posmoor.mooring.errors.MooringError` naming the line (1-based), the
field, its value and what is allowed (input-validation.md).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from posmoor.mooring.errors import MooringError

if TYPE_CHECKING:
    from posmoor.mooring.system import MooringSystem

__all__ = ["check_spread"]


def check_spread(system: MooringSystem) -> None:
    """Refuse a spread that cannot work: bad depth, shapes, line data, anchors or lengths.

    Parameters
    ----------
    system : MooringSystem
        The spread, with its arrays already converted (``__post_init__``).

    Raises
    ------
    MooringError
        The first problem found, with the line, the field, the value and what is allowed.
    """
    n = len(system.lines)
    if not (math.isfinite(system.depth) and system.depth > 0.0):
        raise MooringError(f"depth={system.depth!r} m must be finite and > 0")
    for arr, nm in ((system.anchors, "anchors"), (system.fairleads_body, "fairleads_body")):
        if arr.shape != (n, 3):
            raise MooringError(f"{nm} has shape {arr.shape}; it must be ({n}, 3) for {n} line(s)")
        if not np.all(np.isfinite(arr)):
            raise MooringError(f"{nm} must be finite")
    if system.active.shape != (n,):
        raise MooringError(f"active has shape {system.active.shape}; it must be ({n},)")
    for i, comp in enumerate(system.lines):
        lbl = f"line {i + 1}"
        # Multi-segment lines are solved by posmoor.mooring.composition (issue 15).
        for k, seg in enumerate(comp.segments):
            lt = seg.line_type
            sl = lbl if comp.is_homogeneous else f"{lbl} segment {k + 1}"
            if not (math.isfinite(lt.ea) and lt.ea > 0.0):
                raise MooringError(f"{sl}: ea={lt.ea!r} N must be finite and > 0")
            if comp.is_homogeneous and not (math.isfinite(lt.w) and lt.w > 0.0):
                raise MooringError(
                    f"{sl}: w={lt.w!r} N/m must be > 0 (a spread line must sink to the seabed)"
                )
            if not (lt.mbl > 0.0):
                raise MooringError(f"{sl}: mbl={lt.mbl!r} N must be > 0")
        if not comp.weight_in_water() > 0.0:
            raise MooringError(
                f"{lbl}: submerged weight {comp.weight_in_water():.6g} N must be > 0 "
                "(a spread line must sink to the seabed)"
            )
        za = float(system.anchors[i, 2])
        if abs(za - system.depth) > 1e-6 * system.depth:
            where = "above" if za < system.depth else "below"
            raise MooringError(
                f"{lbl}: anchor z={za!r} m (NED, down) is {where} the seabed; anchors must lie "
                f"on the seabed, z = depth = {system.depth!r} m"
            )
        zf = float(system.fairleads_body[i, 2])
        if not zf < system.depth:
            raise MooringError(
                f"{lbl}: fairlead z={zf!r} m (body, down) must be above the seabed "
                f"(< depth = {system.depth!r} m)"
            )
        chord = float(np.linalg.norm(system.fairleads_body[i] - system.anchors[i]))
        strain = chord / comp.length - 1.0
        smax = (
            system.max_strain
            if system.max_strain is not None
            else min(g.line_type.mbl / g.line_type.ea for g in comp.segments)
        )
        if strain > smax:
            raise MooringError(
                f"{lbl}: length={comp.length:.6g} m is shorter than the anchor-fairlead chord "
                f"{chord:.6g} m; spanning it needs a strain of {strain:.4g} "
                f"({100 * strain:.3g} %), above the allowed {smax:.4g} "
                + ("(max_strain)" if system.max_strain is not None else "(the strain at MBL)")
            )
