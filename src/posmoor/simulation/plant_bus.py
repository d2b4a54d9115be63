"""The plant's signals onto the bus before a block update, in one compiled call (issue 10).

Before every update the engine puts ``t``, ``eta``, ``nu`` and, when a block reads them, the
quasi-static lines' true fairlead tensions and activity flags on the bus. In Python that is
five array writes and a catenary solve called with twelve arguments, once per chunk;
:func:`to_bus` does the same writes and calls the same
:func:`~posmoor.mooring.system.spread_force_kernel` on the same arrays (its warm start
included), so the numbers are the same to the bit, from one :class:`PlantBus` structref
bound once per run.
"""

from __future__ import annotations

import numpy as np
from numba import njit
from numba.core import types
from numba.experimental import structref

from posmoor.mooring.system import spread_force_kernel

#: field order of :class:`PlantBus`: the bus's ``t`` (as (1,)), ``eta``, ``nu``,
#: ``line_tension``, ``line_active`` (empty without lines), whether the lines are solved,
#: then the kernel's line arrays (``Plant.ml``: anchors .. warm start) and its outputs
FIELDS = (
    "b_t", "b_eta", "b_nu", "b_tens", "b_act", "lines",
    "anchors", "fairleads", "length", "ea", "w", "cb", "active", "hv",
    "tau", "t_fair", "t_anchor",
)  # fmt: skip


@structref.register
class PlantBusType(types.StructRef):
    """The numba type of :class:`PlantBus`."""

    def preprocess_fields(self, fields):
        return tuple((name, types.unliteral(typ)) for name, typ in fields)


class PlantBus(structref.StructRefProxy):
    """The arrays :func:`to_bus` writes and reads (the bus's and the plant's, never copied),
    in the order of :data:`FIELDS`."""


structref.define_proxy(PlantBus, PlantBusType, list(FIELDS))


def plant_bus(bus, ml: tuple, lines: bool) -> PlantBus:
    """The :class:`PlantBus` of a run: ``bus`` the wired bus, ``ml`` the plant's quasi-static
    line arrays (``Plant.ml``: their first ten entries), ``lines`` whether a block reads the
    true line tensions."""
    z = np.zeros(0)
    if lines:
        line_part = (bus["line_tension"], bus["line_active"], 1, *ml[:8], np.zeros(6), ml[8], ml[9])
    else:
        z2 = np.zeros((0, 3))
        line_part = (z, z.copy(), 0, z2, z2.copy(), z.copy(), z.copy(), z.copy(), z.copy(),
                     z.copy(), np.zeros((0, 2)), np.zeros(6), z.copy(), z.copy())  # fmt: skip
    return PlantBus(bus["t"].reshape(1), bus["eta"], bus["nu"], *line_part)


@njit(cache=True)
def to_bus(d, x, t):
    """``t`` [s] and the state ``x`` (12,) onto the bus and, with lines, their true fairlead
    tensions [N] and activity at ``x``. Returns the number of lines whose catenary did not
    converge (the engine reports them)."""
    d.b_t[0] = t
    for i in range(6):
        d.b_eta[i] = x[i]
        d.b_nu[i] = x[6 + i]
    if not d.lines:
        return 0
    nf = spread_force_kernel(
        x[:6], d.anchors, d.fairleads, d.length, d.ea, d.w, d.cb, d.active, d.hv, d.tau,
        d.t_fair, d.t_anchor,
    )  # fmt: skip
    d.b_tens[:] = d.t_fair
    d.b_act[:] = d.active
    return nf
