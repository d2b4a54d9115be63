"""Packed data of the lumped-mass kernels: one numba structref instead of 30 arguments.

Why a structref and not a typed NamedTuple (issue 10 item 5; measured on this project's
2-core machine with ``benchmarks/bench_kernel_packing.py``, same kernel, same process): numba
types a tuple argument field by field on every call, so a NamedTuple of the 25 fields costs
more per call than the 34 positional arguments (1.2-1.6 times, 25-32 us against 20 us), while a
structref proxy carries its numba type and unboxes as one pointer (0.6-0.75 times, 12-15 us);
``cache=True`` works with it (the type is registered at import). The
struct holds the same array buffers as :class:`~posmoor.mooring.lumped.lines.LumpedMassLines`
(arrays are shared, not copied), so in-place updates of the state (stick deflections, released
lines, work arrays) are seen by both; its scalars are fixed when it is built.
"""

from __future__ import annotations

from numba import njit
from numba.core import types
from numba.experimental import structref

from posmoor.mooring.lumped.kernels import lumped_advance, lumped_end_forces, lumped_forces

#: field order of :class:`LineData` (the arguments of the kernels, less the per-call ones)
FIELDS = (
    "seg_length", "ea", "ba", "mass", "wet", "diam", "cdn", "cdt", "can", "cat",
    "rho_w", "depth", "kb", "cb", "mu", "v_fric", "stick", "current", "free_end",
    "r_mid", "v_mid", "fnet", "acc", "damp", "segf", "rig", "t_fair", "t_anchor",
)  # fmt: skip


@structref.register
class LineDataType(types.StructRef):
    """The numba type of :class:`LineData`."""

    def preprocess_fields(self, fields):
        return tuple((name, types.unliteral(typ)) for name, typ in fields)


class LineData(structref.StructRefProxy):
    """Properties, seabed data, stick state and work arrays of a set of lumped-mass lines.

    Fields as the parameters of :func:`~posmoor.mooring.lumped.kernels.lumped_forces` and
    :func:`~posmoor.mooring.lumped.kernels.lumped_advance` (see there, with units), in the
    order of :data:`FIELDS`, plus ``rig``, ``t_fair`` and ``t_anchor``, the outputs of
    :func:`~posmoor.mooring.lumped.kernels.lumped_end_forces`.
    """


structref.define_proxy(LineData, LineDataType, list(FIELDS))


@njit(cache=True)
def forces(r, v, d, relax):
    """``lumped_forces`` on packed data: node forces, accelerations and seabed rates of the
    state (r, v) into ``d.fnet``, ``d.acc``, ``d.damp``. [N], [m/s^2], [1/s]"""
    lumped_forces(
        r, v, d.seg_length, d.ea, d.ba, d.mass, d.wet, d.diam, d.cdn, d.cdt, d.can, d.cat,
        d.rho_w, d.depth, d.kb, d.cb, d.mu, d.v_fric, d.stick, d.current, relax, d.free_end,
        d.fnet, d.acc, d.damp, d.segf,
    )  # fmt: skip


@njit(cache=True)
def advance(r, v, d, dt_vessel, n_sub, fp0, fp1, fv0, fv1, relax):
    """``lumped_advance`` on packed data: (r, v) over one vessel step of ``dt_vessel`` [s] in
    ``n_sub`` sub-steps, the fairleads moving from (fp0, fv0) to (fp1, fv1) [m], [m/s]."""
    lumped_advance(
        r, v, dt_vessel, n_sub, fp0, fp1, fv0, fv1, d.free_end,
        d.seg_length, d.ea, d.ba, d.mass, d.wet, d.diam, d.cdn, d.cdt, d.can, d.cat,
        d.rho_w, d.depth, d.kb, d.cb, d.mu, d.v_fric, d.stick, d.current, relax,
        d.r_mid, d.v_mid, d.fnet, d.acc, d.damp, d.segf,
    )  # fmt: skip


@njit(cache=True)
def end_forces(r, d, fair_acc):
    """``lumped_end_forces`` on packed data: force on the rig and end tensions into
    ``d.rig``, ``d.t_fair``, ``d.t_anchor`` for the fairlead acceleration ``fair_acc``.
    [N], [m/s^2]"""
    lumped_end_forces(
        r, d.fnet, fair_acc, d.seg_length, d.mass, d.diam, d.can, d.cat, d.rho_w, d.free_end,
        d.rig, d.t_fair, d.t_anchor,
    )  # fmt: skip
