"""Packed data of the compiled QP allocation: one numba structref instead of 31 arguments.

A structref rather than a typed NamedTuple, for the reason measured on the lumped-mass kernels
(:mod:`posmoor.mooring.lumped.packed`, ``benchmarks/bench_kernel_packing.py``): numba types a
tuple argument field by field on every call, a structref proxy unboxes as one pointer, and
``cache=True`` works with it. One :class:`QPData` per constraint layout of a
:class:`~posmoor.thrusters.allocation.qp.QPAllocator` (built with the layout, rebuilt when a
failure changes the problem); it shares the allocator's arrays.
"""

from __future__ import annotations

from numba import njit
from numba.core import types
from numba.experimental import structref

from posmoor.thrusters.allocation.kernels import _qp_direct

#: field order of :class:`QPData` (the arguments of ``kernels._qp_direct`` less the per-call
#: demand, angles, measured angles, dt and free flag)
FIELDS = (
    "ct", "b_tmpl", "g_inv", "a_lin", "n_eq", "fw", "iw", "dof_idx", "scales", "frozen",
    "layout", "rot", "rot_slot", "rate_rot", "sector_rot", "nsec_rot", "poly_nx", "poly_ny",
    "poly_b", "f0", "frz", "frz_slot", "frozen_angle", "positions", "power_coeff",
    "sat_level",
)  # fmt: skip


@structref.register
class QPDataType(types.StructRef):
    """The numba type of :class:`QPData`."""

    def preprocess_fields(self, fields):
        return tuple((name, types.unliteral(typ)) for name, typ in fields)


class QPData(structref.StructRefProxy):
    """Constraint matrix and right-hand side, solver work arrays, scales, the rotatable and
    frozen thrusters' indices, rates [rad/s] and sectors, polygon rows, positions [m], power
    coefficients and saturation levels [N] of one QP layout, in the order of :data:`FIELDS`
    (see ``kernels._qp_direct`` and ``QPAllocator._layout``)."""


structref.define_proxy(QPData, QPDataType, list(FIELDS))

if _qp_direct is not None:

    @njit(cache=True)
    def solve(d, demand, alpha, measured, dt, free):
        """``_qp_direct`` on packed data: one allocation of ``demand`` [N, N m] about the
        angles ``alpha`` [rad] (updated in place), for a call ``dt`` [s] ahead."""
        return _qp_direct(
            d.ct, d.b_tmpl, d.g_inv, d.a_lin, d.n_eq, d.fw, d.iw, demand, d.dof_idx, d.scales,
            alpha, measured, d.frozen, d.layout, d.rot, d.rot_slot, d.rate_rot, dt, free,
            d.sector_rot, d.nsec_rot, d.poly_nx, d.poly_ny, d.poly_b, d.f0, d.frz, d.frz_slot,
            d.frozen_angle, d.positions, d.power_coeff, d.sat_level,
        )  # fmt: skip

else:  # quadprog without qpgen2_: QPAllocator goes through quadprog.solve_qp
    solve = None
