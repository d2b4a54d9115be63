"""Fused control samples: the reference model, the controller, the allocation and the
thruster bank of one sample time in one compiled call (issue 10 benchmark).

The wiring stays the truth: every block keeps its declared inputs and outputs, its state
(``STATE``) and its own ``update``. A :class:`ControlChain` is an execution plan the
scheduler (:func:`fuse_blocks`) puts in the place of consecutive blocks that share a sample
time and whose per-sample work is compiled: ``ReferenceModel`` (optional) ->
``PositionMooringController`` -> ``AllocationBlock`` (compiled QP) -> ``ThrusterBlock``. At
each sample it makes one call of :func:`chain_step`, which runs the blocks' own compiled
kernels (``reference_update``, ``controller_step``, ``packed.allocate_into``,
``_advance_bank``, ``thruster_load``) in wiring order on the same bus arrays and writes the
same outputs: the numbers are the same to the bit (``tests/simulation/test_chain.py``), but
the engine makes one Python call and one compiled call per control sample instead of four
of each (and no result objects). Whatever is not compiled is left to the blocks: a sample at
which a failure becomes due runs the blocks' own updates; blocks with an operator's mode,
trips, a thruster monitor's mask or an open-loop demand are never fused.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit
from numba.core import types
from numba.experimental import structref

from posmoor.control.blocks import PositionMooringController
from posmoor.control.kernels import controller_step
from posmoor.guidance.reference_model import ReferenceModel, reference_update
from posmoor.thrusters.allocation import QPAllocator
from posmoor.thrusters.allocation.packed import allocate_into
from posmoor.thrusters.azimuth.kernels import _advance_bank, _outputs
from posmoor.thrusters.blocks import AllocationBlock, ThrusterBlock, thruster_load

#: tolerance on event times against sample instants, as the thruster blocks' [s]
_T_EPS = 1e-9

#: field order of :class:`ChainData`: the reference model's (``rm_*``, dummies without
#: one), the controller's (``c_*``: inputs, constants and state of ``controller_step``, then
#: its bus outputs), the allocation's (``a_*``) and the thruster bank's (``t_*``) arrays
FIELDS = (
    "rm_on", "rm_eta_r", "rm_state", "rm_a_d", "rm_phi", "rm_par", "rm_n_sub", "rm_h",
    "rm_work", "rm_eta_d", "rm_nu_d", "rm_a_d_out",
    "c_eta", "c_nu", "c_eta_d", "c_nu_d", "c_rates", "c_wind_in", "c_residual", "c_sat",
    "c_flags", "c_mats", "c_B", "c_rpd", "c_vec", "c_par", "c_wind_angle", "c_wind_C",
    "c_wind_scale", "c_z", "c_rate_filter", "c_last_demand", "c_out", "c_pid", "c_rpd_out",
    "c_wff", "c_dem", "c_z_out",
    "a_measured", "a_dt", "a_cmd_factor", "a_thrust_cmd", "a_alpha_cmd", "a_residual",
    "a_shortfall",
    "t_cmd", "t_alpha_cmd", "t_positions", "t_tau", "t_thrust", "t_azimuth", "t_n",
    "t_power",
)  # fmt: skip


@structref.register
class ChainDataType(types.StructRef):
    """The numba type of :class:`ChainData`."""

    def preprocess_fields(self, fields):
        return tuple((name, types.unliteral(typ)) for name, typ in fields)


class ChainData(structref.StructRefProxy):
    """The arrays one :func:`chain_step` reads and writes (shared with the blocks and the
    bus, never copied), in the order of :data:`FIELDS`."""


structref.define_proxy(ChainData, ChainDataType, list(FIELDS))


@njit(cache=True)
def chain_step(c, qp, alpha, bank, h, nsub, advance):
    """One fused control sample, in the blocks' wiring order (module docstring).

    Parameters
    ----------
    c : ChainData
    qp : QPData
        The allocator's packed problem (``QPAllocator.packed_for``).
    alpha : (r,) ndarray
        The allocator's angles, updated in place. [rad]
    bank : BankData
        The thruster bank (``ThrusterBank.packed``), advanced in place.
    h : float
        Time since the bank's last update. [s]
    nsub : int
        Its substeps (``ThrusterBank.substeps``).
    advance : bool
        Advance the bank (``h`` above the event tolerance); else its outputs at its state.

    Returns
    -------
    int
        0, or the allocation's status (1 inconsistent constraints, 2 non-finite demand): the
        thrusters were then not updated.
    """
    if c.rm_on:  # ReferenceModel.update
        reference_update(
            c.rm_eta_r, c.rm_state, c.rm_a_d, c.rm_phi, c.rm_par, c.rm_n_sub, c.rm_h, c.rm_work
        )
        c.rm_eta_d[:] = c.rm_state[3:6]
        c.rm_nu_d[:] = c.rm_state[6:9]
        c.rm_a_d_out[:] = c.rm_a_d
    # PositionMooringController.update (the whole law: no mode input in a chain)
    out = c.c_out
    controller_step(
        c.c_eta, c.c_nu, c.c_eta_d, c.c_nu_d, c.c_rates, c.c_wind_in, c.c_residual, c.c_sat[0],
        c.c_flags, c.c_mats, c.c_B, c.c_rpd, c.c_vec, c.c_par, c.c_wind_angle, c.c_wind_C,
        c.c_wind_scale, c.c_z, c.c_rate_filter, c.c_last_demand, out,
    )  # fmt: skip
    c.c_pid[:] = out[0]
    c.c_rpd_out[:] = out[1]
    c.c_wff[:] = out[2]
    c.c_dem[:] = out[3]
    c.c_z_out[:] = c.c_z
    # AllocationBlock.update (the compiled QP's fast path)
    status, shortfall = allocate_into(
        qp, c.c_dem, alpha, c.a_measured, c.a_dt, False, c.a_cmd_factor, c.a_thrust_cmd,
        c.a_alpha_cmd, c.a_residual,
    )  # fmt: skip
    if status != 0:
        return status
    c.a_shortfall[0] = shortfall
    # ThrusterBlock.update: the bank under the commands held since its last update, then
    # the new commands taken
    if advance:
        o = _advance_bank(
            bank.qm, bank.n, bank.xi, bank.nd, c.t_cmd, True, bank.tripped, bank.p, h, nsub,
            bank.qc, bank.alpha, c.t_alpha_cmd, bank.rate, bank.frozen, bank.sectors,
            bank.nsec, bank.thrust_factor,
        )  # fmt: skip
    else:
        o = _outputs(bank.n, bank.qm, bank.alpha, bank.p, bank.thrust_factor)
    c.t_tau[:] = thruster_load(o[1], o[0], c.t_positions)
    c.t_thrust[:] = o[0]
    c.t_azimuth[:] = o[1]
    c.t_n[:] = o[2]
    c.t_power[:] = o[6]
    c.t_cmd[:] = c.a_thrust_cmd
    c.t_alpha_cmd[:] = c.a_alpha_cmd
    return 0


def _vec1(a: np.ndarray) -> np.ndarray:
    """A (1,) view of a 0-d bus array (the compiled step reads or writes through it)."""
    return _in(a.reshape(1))


def _in(a: np.ndarray) -> np.ndarray:
    """An input array for :class:`ChainData`: the array itself, or a copy of a read-only
    one (an optional input nobody produces: a constant), so that one compiled type of the
    struct serves every diagram."""
    return a if a.flags.writeable else a.copy()


def _fusable(blocks: list) -> bool:
    """Whether ``blocks`` (consecutive, one sample time) are a chain :func:`chain_step` runs."""
    *head, ctl, al, th = blocks
    if len(head) > 1 or (head and type(head[0]) is not ReferenceModel):
        return False
    if type(ctl) is not PositionMooringController or ctl._moded:
        return False
    if type(al) is not AllocationBlock or type(th) is not ThrusterBlock:
        return False
    if al.open_loop or not al._fast or al._trip_in or al._mask_in or not al._azimuth:
        return False
    if not isinstance(al.allocator, QPAllocator) or th._trip_in:
        return False
    if al.sample_time != th.sample_time:
        return False
    # the chain's controller writes the demand the allocation reads, and the allocation the
    # commands the thrusters take: the blocks' own bus arrays
    return al._b_demand is ctl._dst[3] and th._b_cmd[0] is al._b_out[0]


class ControlChain:
    """Consecutive compiled blocks of one sample time run as one (see the module docstring).

    Built after the blocks' ``reset`` (and a resume's restore), from the arrays they bound
    there. Not a block of the diagram: it declares nothing, and the blocks' states stay
    theirs.

    Parameters
    ----------
    blocks : list
        ``[ReferenceModel,] PositionMooringController, AllocationBlock, ThrusterBlock``, in
        wiring order (:func:`fuse_blocks` checks them).
    """

    def __init__(self, blocks: list):
        self.blocks = list(blocks)
        self.name = "+".join(b.name for b in self.blocks)
        *head, ctl, al, th = self.blocks
        self.sample_time = ctl.sample_time
        self._ctl, self._al, self._th = ctl, al, th
        self._updates = tuple(b.update for b in self.blocks)
        rm = head[0] if head else None
        if rm is not None:
            eta_d, nu_d, a_d = rm._dst
            rm_part = (1, _in(rm._eta_r), rm.state, rm.a_d, rm._phi, rm._par, int(rm.n_sub),
                       float(rm._h), rm._work, eta_d, nu_d, a_d)  # fmt: skip
        else:
            z3 = np.zeros(3)
            rm_part = (0, z3, np.zeros(9), z3.copy(), np.zeros((9, 12)), np.zeros((6, 3)), 1,
                       1.0, np.zeros(12), z3.copy(), z3.copy(), z3.copy())  # fmt: skip
        eta, nu, eta_d_in, nu_d_in, rates, _, residual = (_in(a) for a in ctl._in)
        c_part = (
            eta, nu, eta_d_in, nu_d_in, rates, ctl._wind_in, residual, _vec1(ctl._sat),
            ctl._flags, *ctl._const, ctl.pid_integral, ctl.rate_filter, ctl.last_demand,
            ctl._out, *ctl._dst, ctl._dst_z,
        )  # fmt: skip
        thrust_cmd, alpha_cmd, res = al._b_out
        a_part = (_in(al._b_azimuth), float(al.sample_time), al._cmd_factor, thrust_cmd, alpha_cmd,
                  res, _vec1(al._b_shortfall))  # fmt: skip
        tau, thrust, azimuth, n, power = th._b_out
        t_part = (th._cmd, th._alpha_cmd, th.positions, tau, thrust, azimuth, n, power)
        self._data = ChainData(*rm_part, *c_part, *a_part, *t_part)
        self._refresh()

    def _refresh(self) -> None:
        # the allocator's packed problem and angles, and the next failure time: after every
        # sample the blocks ran themselves (a failure may have changed the problem)
        al, th = self._al, self._th
        self._qp = al.allocator.packed_for(al.sample_time)
        self._alpha = al.allocator.alpha
        due = [f.time + f.detection_delay for _, f in al._pending]
        due += [f.time for _, f in th._pending]
        self._next_event = min(due) if due else math.inf

    def update(self, t: float, bus) -> None:
        """The blocks' sample at ``t`` (one compiled call unless a failure is due)."""
        if t >= self._next_event - _T_EPS:  # the blocks' own updates, failures and events
            for u in self._updates:
                u(t, bus)
            self._refresh()
            return
        ctl, th = self._ctl, self._th
        if ctl._wff_on:  # NumPy's arctan2, as the block (control/kernels.py: wind_in)
            eta, nu = ctl._in[0], ctl._in[1]
            ctl._relative_wind(nu, float(eta[5]))
        h = t - th._t_last
        advance = h > _T_EPS
        bank = th.bank
        nsub = bank.substeps(h) if advance else 1
        th._t_last = t
        status = chain_step(self._data, self._qp, self._alpha, bank.packed, h, nsub, advance)
        if status == 1:  # the allocation's own errors (QPAllocator.allocate_into)
            raise ValueError("allocation: constraints are inconsistent, no solution")
        if status == 2:
            raise ValueError(f"allocation: tau = {self._ctl._dst[3]!r}: must be finite")


def fuse_blocks(blocks: list, steps: list[int], in_chunk: list[bool]) -> tuple[list, list, list]:
    """The scheduler's execution units: ``blocks`` with each fusable run replaced by a
    :class:`ControlChain`.

    A run is fused when its blocks are consecutive in wiring order, share one sample step,
    do not run on in-chunk samples and are a chain :func:`chain_step` does (optional
    reference model, position-mooring controller without a mode input, compiled QP
    allocation, thruster bank, neither with trips or a failure mask). Call after the blocks'
    ``reset`` (and restore).

    Returns
    -------
    (units, steps, in_chunk)
        The units in execution order and, per unit, its sample step and in-chunk flag.
    """
    units, u_steps, u_flags = [], [], []
    i, n = 0, len(blocks)
    while i < n:
        fused = False
        for size in (4, 3):
            run = blocks[i : i + size]
            if (
                len(run) == size
                and not any(in_chunk[i : i + size])
                and len(set(steps[i : i + size])) == 1
                and _fusable(run)
            ):
                units.append(ControlChain(run))
                u_steps.append(steps[i])
                u_flags.append(False)
                i += size
                fused = True
                break
        if not fused:
            units.append(blocks[i])
            u_steps.append(steps[i])
            u_flags.append(in_chunk[i])
            i += 1
    return units, u_steps, u_flags
