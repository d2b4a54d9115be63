"""Packed data of the thruster-bank kernel: one numba structref instead of 18 arguments.

A structref rather than a typed NamedTuple, for the reason measured on the lumped-mass kernels
(:mod:`posmoor.mooring.lumped.packed`, ``benchmarks/bench_kernel_packing.py``): numba types a
tuple argument field by field on every call, a structref proxy unboxes as one pointer, and
``cache=True`` works with it. The struct shares its arrays with the
:class:`~posmoor.thrusters.azimuth.bank.ThrusterBank` (state updated in place by both).
"""

from __future__ import annotations

from numba import njit
from numba.core import types
from numba.experimental import structref

from posmoor.thrusters.azimuth.kernels import _advance_bank

#: field order of :class:`BankData`
FIELDS = (
    "qm", "n", "xi", "nd", "qc", "alpha", "tripped", "frozen", "thrust_factor",
    "p", "rate", "sectors", "nsec",
)  # fmt: skip


@structref.register
class BankDataType(types.StructRef):
    """The numba type of :class:`BankData`."""

    def preprocess_fields(self, fields):
        return tuple((name, types.unliteral(typ)) for name, typ in fields)


class BankData(structref.StructRefProxy):
    """State (motor torque [N m], shaft speed [rev/s], speed-loop integral, ramped speed
    demand [rev/s], commanded torque [N m], azimuths [rad], failure flags and thrust factors)
    and constants (parameter table, azimuth rates [rad/s], forbidden sectors) of a bank, in
    the order of :data:`FIELDS` (the arguments of ``kernels._advance_bank``)."""


structref.define_proxy(BankData, BankDataType, list(FIELDS))


@njit(cache=True)
def advance(d, cmd, thrust_mode, alpha_cmd, dt, nsub):
    """``_advance_bank`` on packed data: one bank step of ``dt`` [s] in ``nsub`` sub-steps
    towards the commands (thrust [N] or shaft speed [rev/s]; azimuths [rad])."""
    return _advance_bank(
        d.qm, d.n, d.xi, d.nd, cmd, thrust_mode, d.tripped, d.p, dt, nsub, d.qc, d.alpha,
        alpha_cmd, d.rate, d.frozen, d.sectors, d.nsec, d.thrust_factor,
    )  # fmt: skip
