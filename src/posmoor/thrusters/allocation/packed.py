"""Packed data of the compiled QP allocation: one numba structref instead of 31 arguments.

A structref rather than a typed NamedTuple, for the reason measured on the lumped-mass kernels
(:mod:`posmoor.mooring.lumped.packed`, ``benchmarks/bench_kernel_packing.py``): numba types a
tuple argument field by field on every call, a structref proxy unboxes as one pointer, and
``cache=True`` works with it. One :class:`QPData` per constraint layout of a
:class:`~posmoor.thrusters.allocation.qp.QPAllocator` (built with the layout, rebuilt when a
failure changes the problem); it shares the allocator's arrays.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit
from numba.core import types
from numba.experimental import structref

from posmoor.thrusters.allocation.kernels import _loads, _qp_direct
from posmoor.thrusters.azimuth.kernels import slew_azimuths

#: field order of :class:`QPData` (the arguments of ``kernels._qp_direct`` less the per-call
#: demand, angles, measured angles, dt and free flag)
FIELDS = (
    "ct", "b_tmpl", "g_inv", "a_lin", "n_eq", "fw", "iw", "dof_idx", "scales", "frozen",
    "layout", "rot", "rot_slot", "rate_rot", "sector_rot", "nsec_rot", "poly_nx", "poly_ny",
    "poly_b", "f0", "frz", "frz_slot", "frozen_angle", "positions", "power_coeff",
    "sat_level", "bound",
)  # fmt: skip


@structref.register
class QPDataType(types.StructRef):
    """The numba type of :class:`QPData`."""

    def preprocess_fields(self, fields):
        return tuple((name, types.unliteral(typ)) for name, typ in fields)


class QPData(structref.StructRefProxy):
    """Constraint matrix and right-hand side, solver work arrays, scales, the rotatable and
    frozen thrusters' indices, rates [rad/s] and sectors, polygon rows, positions [m], power
    coefficients, saturation levels [N] and thrust-sum bound of one QP layout, in the order
    of :data:`FIELDS` (see ``kernels._qp_direct`` and ``QPAllocator._layout``)."""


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
            d.frozen_angle, d.positions, d.power_coeff, d.sat_level, d.bound,
        )  # fmt: skip

    @njit(cache=True)
    def allocate_into(
        d, demand, alpha, measured, dt, free, cmd_factor, thrust_out, alpha_out, residual_out
    ):
        """One allocation written straight into the caller's arrays (the loop's fast path).

        The same arithmetic as ``QPAllocator.allocate`` followed by ``QPAllocator._result``
        (set-up, ``qpgen2_``, unpacking, the idle azimuths' turn towards T_e,i' lambda at the
        rate limit, the loads at the final angles), without the result object: issue 10 found
        the Python around the compiled solve cost as much as the solve itself.

        Parameters
        ----------
        d : QPData
        demand : (6,) ndarray
            Demand; only the controlled DOFs (``d.dof_idx``) are read. [N, N m]
        alpha : (r,) ndarray
            The allocator's angles (the last allocated ones), replaced in place by the new
            ones. [rad]
        measured : (r,) or (0,) ndarray
            Measured azimuths to linearise about, or none. [rad]
        dt : float
            Time to the next allocation (rate limit), ignored when ``free``. [s]
        free : bool
            Free azimuths (``dt=None`` of ``allocate``).
        cmd_factor : (r,) ndarray
            Remaining share of each propeller's thrust: the command is the planned thrust
            divided by it (1 for a sound one; x / 1.0 is x exactly). [-]
        thrust_out, alpha_out : (r,) ndarray
            Commanded thrust [N] and azimuth [rad], written.
        residual_out : (6,) ndarray
            Demand minus the commanded load in the controlled DOFs, written there (the
            other entries are left as they are). [N, N m]

        Returns
        -------
        (int, float)
            Status (0 solved, 1 inconsistent constraints: ``alpha`` holds the linearisation
            angles, 2 non-finite demand: nothing done) and the shortfall [-].
        """
        dof_idx = d.dof_idx
        m = dof_idx.shape[0]
        acc = 0.0
        for j in range(m):
            acc += demand[dof_idx[j]]
        if not math.isfinite(acc):
            return 2, 0.0
        lin = alpha.copy()
        ierr, _, out = _qp_direct(
            d.ct, d.b_tmpl, d.g_inv, d.a_lin, d.n_eq, d.fw, d.iw, demand, dof_idx, d.scales,
            lin, measured, d.frozen, d.layout, d.rot, d.rot_slot, d.rate_rot, dt, free,
            d.sector_rot, d.nsec_rot, d.poly_nx, d.poly_ny, d.poly_b, d.f0, d.frz, d.frz_slot,
            d.frozen_angle, d.positions, d.power_coeff, d.sat_level, d.bound,
        )  # fmt: skip
        if ierr == 1:
            alpha[:] = lin
            return 1, 0.0
        r = alpha.shape[0]
        o = 5 * r
        thrust = out[:r]
        ang = out[r : 2 * r]
        if out[out.shape[0] - 1] > 0.0:
            # idle azimuths (QPAllocator._turn_idle): slew towards T_e,i' lambda
            rot, rot_slot, ct = d.rot, d.rot_slot, d.ct
            n_move = 0
            move = np.empty(rot.shape[0], dtype=np.int64)
            want = np.empty(rot.shape[0])
            for q in range(rot.shape[0]):
                if out[4 * r + rot[q]] <= 0.5:
                    continue
                c = 2 * rot_slot[q]
                gx, gy = 0.0, 0.0
                for j in range(m):
                    lam = out[o + 6 + 2 * m + j]
                    gx += ct[j, c] * lam
                    gy += ct[j, c + 1] * lam
                if math.hypot(gx, gy) < 1e-12:
                    continue
                move[n_move] = q
                want[n_move] = math.atan2(gy, gx)
                n_move += 1
            if n_move:
                a = np.empty(n_move)
                rate = np.empty(n_move)
                sec = np.empty((n_move, d.sector_rot.shape[1], 2))
                nsec = np.empty(n_move, dtype=np.int64)
                for e in range(n_move):
                    q = move[e]
                    a[e] = ang[rot[q]]
                    rate[e] = 1.0 if free else d.rate_rot[q]
                    sec[e] = d.sector_rot[q]
                    nsec[e] = d.nsec_rot[q]
                slew_azimuths(a, want[:n_move], rate, 2.0 * math.pi if free else dt, sec, nsec)
                for e in range(n_move):
                    ang[rot[move[e]]] = a[e]
            _, residual, _, _, shortfall = _loads(
                ang, thrust, d.positions, d.power_coeff, d.sat_level, demand, dof_idx, d.scales
            )
            for j in range(m):
                residual_out[dof_idx[j]] = residual[j]
        else:
            shortfall = out[o + 6 + 3 * m]
            for j in range(m):
                residual_out[dof_idx[j]] = out[o + 6 + j]
        for i in range(r):
            alpha[i] = ang[i]
            thrust_out[i] = thrust[i] / cmd_factor[i]
            alpha_out[i] = ang[i]
        return 0, shortfall

else:  # quadprog without qpgen2_: QPAllocator goes through quadprog.solve_qp
    solve = None
    allocate_into = None
