"""The quasi-static spread as a MoorPy system, for checks against the peer code (Hall, MoorPy).

posmoor's conventions (NED, z down, y starboard; loads about CO in body axes) are converted
here, at the boundary, to MoorPy's (z up, y port).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

if TYPE_CHECKING:
    from posmoor.mooring.system import MooringSystem

Array = NDArray[np.float64]

__all__ = ["MOORPY_FLIP", "moorpy_set_position", "to_moorpy"]

MOORPY_FLIP = np.array([1.0, -1.0, -1.0, 1.0, -1.0, -1.0])
"""posmoor (NED, z down, y starboard) <-> MoorPy (z up, y port): y, z, pitch and yaw flip."""


def to_moorpy(
    system: MooringSystem, eta: Array | None = None, *, n_segs: int = 40, body_type: int = 0
):
    """The same spread as a ``moorpy.System`` with a free-floating body (for checks).

    Vectors convert with ``diag(1, -1, -1)`` (a half turn about x), 6-vectors and eta with
    ``MOORPY_FLIP``; the stiffness converts as ``F K_moorpy F`` with ``F = diag(MOORPY_FLIP)``.
    Broken lines are left out. MoorPy must be installed (set PYTHONBREAKPOINT=0: its catenary
    has bare ``breakpoint()`` calls).

    ``body_type`` 0 is a free-floating body (stiffness from ``getSystemStiffnessA(DOFtype=
    "free")``), -1 a coupled one (``getCoupledStiffnessA``); both give the same matrix here.

    Returns
    -------
    moorpy.System
        Initialised at ``eta`` (default at rest).
    """
    import contextlib
    import io

    import moorpy as mp

    flip3 = MOORPY_FLIP[:3]
    eta = np.zeros(6) if eta is None else np.asarray(eta, dtype=float)
    ms = mp.System(depth=system.depth, rho=1025.0, g=9.81)
    ms.addBody(body_type, eta * MOORPY_FLIP)
    body = ms.bodyList[0]
    for i, comp in enumerate(system.lines):
        if not system.active[i]:
            continue
        lt = comp.segments[0].line_type
        name = f"lt{i + 1}"
        ms.lineTypes[name] = {
            "name": name, "d_vol": lt.d_volume, "m": lt.mass_per_length, "EA": lt.ea,
            "w": lt.w, "MBL": lt.mbl, "material": lt.kind, "cost": 0.0,
            "Cd": lt.cd_normal, "CdAx": lt.cd_axial, "Ca": lt.ca_normal, "CaAx": lt.ca_axial,
            "input_d": lt.d, "input_type": lt.kind,
        }  # fmt: skip
        ms.addPoint(1, system.anchors[i] * flip3)
        anchor = len(ms.pointList)
        ms.addPoint(1, system.fairleads_body[i] * flip3)
        fair = len(ms.pointList)
        body.attachPoint(fair, system.fairleads_body[i] * flip3)
        ms.addLine(
            comp.length, name, nSegs=n_segs, pointA=anchor, pointB=fair, cb=lt.seabed_friction
        )
    with contextlib.redirect_stdout(io.StringIO()):
        ms.initialize()
    return ms


def moorpy_set_position(ms, eta: Array) -> None:
    """Move the MoorPy body to posmoor's ``eta`` and solve the lines (tight tolerance)."""
    body = ms.bodyList[0]
    body.setPosition(np.asarray(eta, dtype=float) * MOORPY_FLIP)
    for line in ms.lineList:
        line.staticSolve(tol=1e-8)
