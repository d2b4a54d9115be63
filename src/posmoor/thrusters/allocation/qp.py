"""Quadratic-programming allocation for rotatable azimuths (extended-thrust form)."""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
import quadprog
from numpy.typing import ArrayLike, NDArray

from posmoor.thrusters.allocation import packed
from posmoor.thrusters.allocation.common import (
    AllocationResult,
    FailureMode,
    _check_dofs,
    _check_index,
    _demand,
    _FailureBook,
    _load_scales,
    _power_coefficients,
)
from posmoor.thrusters.allocation.kernels import (
    _NO_ANGLES,
    _QPGEN2,
    _loads,
    _note_thrust_sum,
    _qp_finish,
    _qp_setup,
)
from posmoor.thrusters.allocation.matrices import DOFS_3, extended_configuration_matrix
from posmoor.thrusters.allocation.packed import QPData
from posmoor.thrusters.azimuth import (
    ThrusterData,
    check_layout,
    slew_azimuths,
    wrap_pi,
)

Array = NDArray[np.float64]


class QPAllocator:
    """Quadratic-programming allocation for rotatable azimuths (extended-thrust form).

    Decision variables per working thruster are its horizontal thrust components
    (F_x, F_y); the angle follows as atan2(F_y, F_x) and the thrust as the norm, so the
    demand equality ``T_e f + s = tau`` is linear and exact (no linearisation of T(alpha)).
    Solved each call, nondimensionalised by F0 (largest capacity) and L0 (largest lever)::

        min  sum_i w_i (F_xi^2 + F_yi^2) + sum_j (q_j s_j^2 + l_j |s_j|)
        s.t. T_e f + s = tau                                   (controlled DOFs)
             v_k . F_i <= c_i cos(pi/N), k = 1..N               (inscribed N-gon of the disc)
             F_i in the wedge [lo_i, hi_i] around the present angle alpha_i:
                 u(lo_i) x F_i >= 0, F_i x u(hi_i) >= 0, u(mid_i) . F_i >= 0

    * Power: the quadratic cost on thrust is the proxy for the |T|^(3/2) law (both are
      minimised by spreading the load evenly; the quadratic keeps it a QP).
    * Rate limit, linearised: in one call the thrust direction may turn by at most
      min(azimuth_rate dt, pi/2) either way, which keeps the wedge convex; with ``dt=None``
      the azimuths are free (no wedge) unless a forbidden sector is next to them.
    * Forbidden sectors: the wedge is cut at the nearest sector edge on each side, so the
      thrust never points into one and the azimuth never has to cross one; a reversal past a
      sector therefore goes the long way round over several calls.
    * Slack: the L1 term makes the penalty exact. Whenever the demand is attainable with
      multipliers below l_j, the optimum has s = 0 exactly, so an active-set solver returns
      the demand to rounding (no polish step needed); beyond capacity the quadratic term
      shares the shortfall between the DOFs in proportion to 1 / q_j.
    * Idle azimuths: a thruster whose whole wedge points the wrong way gets zero thrust; it is
      then slewed at its rate limit towards the direction of T_e,i' lambda (lambda the demand
      multipliers, the direction in which it would help most), the long way round if a
      sector blocks the short one, so the linearisation cannot leave it stuck.
    * Frozen azimuth: F_i restricted to the line of the stuck angle (an equality), from the
      astern to the ahead capacity; stopped thrusters are left out of the problem.

    Solver: quadprog (Goldfarb-Idnani dual active set, dense). It is exact on the active set,
    needs no starting point (it starts from the unconstrained optimum) and takes ~10-20
    iterations here; the warm start of the allocation itself is the linearisation about the
    present angles, which the allocator carries from call to call.

    Parameters
    ----------
    thrusters : sequence of ThrusterData
    dofs : tuple of int
        (0, 1, 5) or (0, 1, 3, 4, 5).
    weights : (r,) array_like or None
        w_i, default 1.
    slack_weights : (m,) array_like or None
        Multipliers of q_j and l_j per controlled DOF (default 1): larger = kept longer when
        the demand is beyond capacity.
    n_polygon : int
        N, sides of the inscribed polygon; capacity loss at most 1 - cos(pi/N) (1.9 % at 16).
    slack_linear, slack_quadratic : float
        l and q of the nondimensional problem.
    thrust_sum_ratio : float or None
        kappa >= 1 of the thrust-sum bound (opt-in; None: no bound), see below. [-]
    thrust_sum_floor : float
        B_0 of the thrust-sum bound. [N]
    thrust_sum_rate : float or None
        R, the largest rise of the total thrust per second (with the bound; None: no rate
        term). [N/s]
    thrust_sum_max : float or None
        S_max, a cap on the total thrust (with the bound; None: no cap). [N]

    Notes
    -----
    **Thrust-sum bound** (``thrust_sum_ratio``). While the azimuths slew inside their
    rate-limit wedges, the equality ``T_e f + s = tau`` can often be met only by thrusts
    that largely cancel (internal forces): e.g. 2.8 MN of thrust for a 1 MN demand, whose
    power the |T|^(3/2) law and the shafts' lag turn into a peak. The bound adds one linear
    row (in the frame of Johansen & Fossen 2013, "Control allocation - a survey": limits on
    the extended thrust as linear constraints; docs/references.md)::

        sum_i u(mid_i) . F_i <= kappa T_min(tau) + B_0,
        T_min = max(|(X, Y)|, |N| / L_h)

    T_min is a lower bound of the total thrust any allocation needs for the demand
    (L_h the largest horizontal lever), so with kappa >= 1 an aligned bank still meets the
    demand; inside its wedge of half-width h, u(mid_i) . F_i >= |F_i| cos h, so the row
    bounds sum |F_i| <= (kappa T_min + B_0) / cos h. With ``thrust_sum_rate`` the budget
    is also at most S_prev + R dt, S_prev the last call's sum |F_i| (the total thrust rises by
    at most R per second: the shafts' acceleration power, the rest of a peak, is bounded
    too; it falls freely). With ``thrust_sum_max`` the budget is also at most S_max: a
    power cap, since a unit's bollard power c |F|^(3/2) <= (P_u / T_u) |F| below its capacity
    T_u (P_u its power there), so the thrusters' steady power is at most
    max_i(P_u / T_u) S_max / cos h however the azimuths stand. When the bound and the demand cannot
    both hold, the slack takes the part of the demand the budget cannot give (the exact L1
    penalty keeps s = 0 whenever it can), and the azimuths, left idle or partly used, turn
    towards the demand over the next calls. It binds only with a rate limit (``dt`` given:
    free azimuths have no wedge to bound |F| by); frozen thrusters are left out of the sum.
    """

    STATE = ("alpha", "_fail", "_bound")  # mutable state, for checkpoints
    STATE_REBUILD = "_build"  # derived data rebuilt from STATE

    def __init__(
        self,
        thrusters: Sequence[ThrusterData],
        dofs: Sequence[int] = DOFS_3,
        weights: ArrayLike | None = None,
        slack_weights: ArrayLike | None = None,
        n_polygon: int = 16,
        slack_linear: float = 1e4,
        slack_quadratic: float = 1e4,
        thrust_sum_ratio: float | None = None,
        thrust_sum_floor: float = 0.0,
        thrust_sum_rate: float | None = None,
        thrust_sum_max: float | None = None,
    ) -> None:
        check_layout(thrusters)
        self.thrusters = list(thrusters)
        r = len(self.thrusters)
        self.dofs = _check_dofs(dofs)
        m = len(self.dofs)
        w = np.ones(r) if weights is None else np.asarray(weights, dtype=np.float64).ravel()
        if w.shape != (r,) or not np.all(w > 0.0):
            raise ValueError(f"weights = {w!r}: must be {r} values > 0")
        sw = np.ones(m) if slack_weights is None else np.asarray(slack_weights, float).ravel()
        if sw.shape != (m,) or not np.all(sw > 0.0):
            raise ValueError(f"slack_weights = {sw!r}: must be {m} values > 0")
        if int(n_polygon) < 4:
            raise ValueError(f"n_polygon = {n_polygon!r}: must be >= 4")
        self.weights = w
        self.n_polygon = int(n_polygon)
        self.positions = np.array([t.position for t in self.thrusters])
        self.capacity = np.array([t.thrust_capacity for t in self.thrusters])
        self.reverse_capacity = np.array([t.reverse_capacity for t in self.thrusters])
        self.rate = np.array([t.azimuth_rate for t in self.thrusters])
        self._f0 = max(float(self.capacity.max()), 1.0)
        self._scales = _load_scales(self.positions, self._f0, self.dofs)
        self._q = slack_quadratic * sw
        self._l = slack_linear * sw
        self._power_coeff = _power_coefficients(self.thrusters)
        self._dof_idx = np.array(self.dofs, dtype=np.int64)
        self._te = extended_configuration_matrix(self.positions)[list(self.dofs)]
        self.alpha = wrap_pi([t.alpha0 for t in self.thrusters])
        n_s = max(1, max(len(t.forbidden_sectors) for t in self.thrusters))
        self._sector_arr = np.zeros((r, n_s, 2))
        self._nsec = np.zeros(r, dtype=np.int64)
        for i, t in enumerate(self.thrusters):
            for q, (a0, a1) in enumerate(t.forbidden_sectors):
                self._sector_arr[i, q] = (a0, (a1 - a0) % (2.0 * math.pi))
            self._nsec[i] = len(t.forbidden_sectors)
        if thrust_sum_ratio is not None and not (
            math.isfinite(thrust_sum_ratio) and thrust_sum_ratio >= 1.0
        ):
            raise ValueError(f"thrust_sum_ratio = {thrust_sum_ratio!r}: must be None or >= 1")
        if not (math.isfinite(thrust_sum_floor) and thrust_sum_floor >= 0.0):
            raise ValueError(f"thrust_sum_floor = {thrust_sum_floor!r} N: must be >= 0 N")
        if thrust_sum_rate is not None and not (
            thrust_sum_ratio is not None
            and math.isfinite(thrust_sum_rate)
            and thrust_sum_rate > 0.0
        ):
            raise ValueError(
                f"thrust_sum_rate = {thrust_sum_rate!r} N/s: must be None or > 0 N/s, and "
                "needs thrust_sum_ratio"
            )
        if thrust_sum_max is not None and not (
            thrust_sum_ratio is not None and math.isfinite(thrust_sum_max) and thrust_sum_max > 0.0
        ):
            raise ValueError(
                f"thrust_sum_max = {thrust_sum_max!r} N: must be None or > 0 N, and needs "
                "thrust_sum_ratio"
            )
        self.thrust_sum_max = thrust_sum_max
        self.thrust_sum_rate = thrust_sum_rate
        self.thrust_sum_ratio = thrust_sum_ratio
        self.thrust_sum_floor = float(thrust_sum_floor)
        lever_h = max(float(np.max(np.hypot(self.positions[:, 0], self.positions[:, 1]))), 1.0)
        # (ratio, floor / F0, 1 / (L_h F0), 1 / F0, R / F0 or -1, S_prev / F0, S_max / F0
        # or -1): see kernels._fill_thrust_sum; S_prev changes with every call (state)
        self._bound = (
            np.zeros(7)
            if thrust_sum_ratio is None
            else np.array(
                [
                    float(thrust_sum_ratio),
                    self.thrust_sum_floor / self._f0,
                    1.0 / (lever_h * self._f0),
                    1.0 / self._f0,
                    -1.0 if thrust_sum_rate is None else thrust_sum_rate / self._f0,
                    0.0,
                    -1.0 if thrust_sum_max is None else thrust_sum_max / self._f0,
                ]
            )
        )
        self._fail = _FailureBook(r)
        self._direct = _QPGEN2 is not None  # False: through quadprog.solve_qp
        self._build()

    # -- problem structure, rebuilt only when the failure state changes ---------------------
    def _build(self) -> None:
        f = self._fail
        work = np.flatnonzero(f.working)
        frozen = f.frozen[work]
        rot = work[~frozen]
        frz = work[frozen]
        self._work, self._rot, self._frz = work, rot, frz
        slot = {int(i): j for j, i in enumerate(work)}
        self._rot_slot = np.array([slot[int(i)] for i in rot], dtype=np.int64)
        self._frz_slot = np.array([slot[int(i)] for i in frz], dtype=np.int64)
        # quadprog minimises 1/2 x'Gx - a'x: G = 2 diag(cost), a = -linear cost
        g_diag = np.concatenate(
            [np.repeat(2.0 * self.weights[work], 2), 2.0 * self._q, 2.0 * self._q]
        )
        self._g_inv = np.diag(1.0 / np.sqrt(g_diag))  # R^-1 for factorized=True
        self._a = np.concatenate([np.zeros(2 * len(work)), -self._l, -self._l])
        # per-call constants, indexed once here rather than on every allocation
        self._rate_rot = self.rate[rot].copy()
        self._sector_rot = self._sector_arr[rot].copy()
        self._nsec_rot = self._nsec[rot].copy()
        inner = math.cos(math.pi / self.n_polygon)
        self._poly_b = -self.capacity[rot] * f.factor[rot] / self._f0 * inner
        self._sat_level = self.capacity * f.factor * math.cos(math.pi / self.n_polygon)
        self._layouts: dict[int, tuple] = {}
        self._packed: dict[int, QPData] = {}  # per layout, for the compiled call
        self._dt_last: float | None = -1.0  # dt of the last call (never negative): n_pk valid
        self._n_pk = 0

    def _polygon_rows(self, dt: float | None) -> int:
        """Rows per rotatable thruster's polygon: all N (0 = static rows), or the edges a
        wedge of half-width min(rate dt, pi/2) can overlap, at most floor(2h / arc) + 2."""
        n_poly = self.n_polygon
        if dt is None or self._rate_rot.size == 0:
            return 0
        half = min(float(self._rate_rot.max()) * dt, 0.5 * math.pi)
        n_pk = math.floor((2.0 * half + 2e-9) / (2.0 * math.pi / n_poly)) + 2
        return 0 if n_pk >= n_poly else n_pk

    def _layout(self, n_pk: int) -> tuple:
        """Constraint matrix (transposed: one row per constraint), its fixed right-hand
        side and the work arrays, for ``n_pk`` rows per polygon (0: the full static N-gon).

        Rows: demand equalities | frozen-line equalities | polygons | frozen bounds |
        wedges (3 per rotatable) | slack >= 0 | thrust-sum bound (when asked for).
        """
        if n_pk in self._layouts:
            return self._layouts[n_pk]
        f = self._fail
        work, rot, frz = self._work, self._rot, self._frz
        k = len(work)
        m = len(self.dofs)
        nv = 2 * k + 2 * m
        n_poly = self.n_polygon
        rows_poly = n_poly if n_pk == 0 else n_pk
        n_eq = m + len(frz)
        n_bound = 0 if self.thrust_sum_ratio is None else 1
        n_col = n_eq + rows_poly * len(rot) + 2 * len(frz) + 3 * len(rot) + 2 * m + n_bound
        c = np.zeros((nv, n_col))
        b = np.zeros(n_col)
        slot = {int(i): j for j, i in enumerate(work)}
        te_n = self._te / self._scales[:, None] * self._f0
        for j, i in enumerate(work):
            c[2 * j : 2 * j + 2, :m] = te_n[:, 2 * i : 2 * i + 2].T
        c[2 * k : 2 * k + m, :m] = np.eye(m)
        c[2 * k + m :, :m] = -np.eye(m)
        col = m
        for i in frz:
            j = slot[int(i)]
            a_f = f.frozen_angle[i]
            c[2 * j : 2 * j + 2, col] = (-math.sin(a_f), math.cos(a_f))  # u x F = 0
            col += 1
        # inscribed polygon with vertices at 2 pi k / N: edge normals midway between them
        th = (2.0 * np.arange(n_poly) + 1.0) * math.pi / n_poly
        normals = np.stack([np.cos(th), np.sin(th)])
        poly_col = col
        for q, i in enumerate(rot):
            j = slot[int(i)]
            if n_pk == 0:
                c[2 * j : 2 * j + 2, col : col + n_poly] = -normals
                b[col : col + n_poly] = self._poly_b[q]
            else:  # filled per call around the wedge; inactive until then
                b[col : col + n_pk] = -1.0
            col += rows_poly
        for i in frz:
            j = slot[int(i)]
            u = np.array([math.cos(f.frozen_angle[i]), math.sin(f.frozen_angle[i])])
            c[2 * j : 2 * j + 2, col] = -u
            b[col] = -self.capacity[i] * f.factor[i] / self._f0
            c[2 * j : 2 * j + 2, col + 1] = u
            b[col + 1] = -self.reverse_capacity[i] * f.factor[i] / self._f0
            col += 2
        wedge_col = col
        col += 3 * len(rot)
        c[2 * k :, col : col + 2 * m] = np.eye(2 * m)
        bound_col = col + 2 * m if n_bound else -1  # filled per call (_fill_thrust_sum)
        if n_bound:
            b[bound_col] = -1.0
        r_min = min(nv, n_col)
        # G, a, C, b copies, x, lagr, obj, qpgen2's work (2n + 2q + r(r+5)/2)
        n_fw = nv * nv + nv + n_col * nv + n_col + nv + n_col + 1
        n_fw += 2 * nv + 2 * n_col + r_min * (r_min + 5) // 2 + 1
        lay = (
            np.ascontiguousarray(c.T),
            b,
            n_eq,
            np.array([wedge_col, poly_col, n_pk, bound_col], dtype=np.int64),
            np.zeros(n_fw),
            np.zeros(n_col + 3, dtype=np.int32),
            -normals[0].copy(),
            -normals[1].copy(),
        )
        self._layouts[n_pk] = lay
        return lay

    def mark_failed(
        self,
        i: int,
        mode: FailureMode | str,
        *,
        angle: float | None = None,
        fraction: float | None = None,
    ) -> None:
        """Declare thruster ``i`` (0-based) failed; later allocations redistribute.

        Parameters
        ----------
        i : int
        mode : FailureMode or its value
            ``stopped``; ``frozen`` (stuck at ``angle``, default its present angle; it can
            still push ahead and astern along that line); ``thrust_loss`` (``fraction`` of its
            capacity lost, 1 = stopped).
        angle : float, optional
            [rad]
        fraction : float, optional
            [-]
        """
        i = _check_index(i, len(self.thrusters))
        self._fail.mark(i, mode, angle, fraction, float(self.alpha[i]))
        if self._fail.frozen[i]:
            self.alpha[i] = wrap_pi(self._fail.frozen_angle[i])
        self._build()

    def restore(self, i: int) -> None:
        """Undo every failure of thruster ``i``."""
        self._fail.restore(_check_index(i, len(self.thrusters)))
        self._build()

    def _turn_idle(
        self,
        idx: NDArray[np.int64],
        slots: NDArray[np.int64],
        lam: Array,
        alpha: Array,
        dt: float | None,
    ) -> None:
        """Turn idle azimuths towards where they would help, in place.

        A thruster whose whole reachable wedge points the wrong way gets zero thrust, and the
        local linearisation alone would leave it there for ever (e.g. when the short way to a
        useful angle is a forbidden sector). Its most useful direction is that of
        T_e,i' lambda, lambda the demand multipliers (the unconstrained KKT condition
        2 w_i F_i = T_e,i' lambda): slew towards it at the rate limit, the long way round if
        a sector blocks the short one, like the servo.
        """
        k = len(self._work)
        ct = self._layout(0)[0]  # the demand rows are the same in every layout
        g = (ct[: len(self.dofs), : 2 * k].T @ lam).reshape(k, 2)[slots]
        keep = np.hypot(g[:, 0], g[:, 1]) < 1e-12
        want = np.arctan2(g[:, 1], g[:, 0])
        move = idx[~keep]
        if move.size == 0:
            return
        a = alpha[move].copy()
        if dt is None:  # free azimuths: go all the way (if no sector is in the way)
            rate, step = np.full(move.size, 1.0), 2.0 * math.pi
        else:
            rate, step = self.rate[move], dt
        slew_azimuths(a, want[~keep], rate, step, self._sector_arr[move], self._nsec[move])
        alpha[move] = a

    def allocate(
        self,
        tau: ArrayLike,
        dt: float | None = None,
        alpha_present: ArrayLike | None = None,
    ) -> AllocationResult:
        """Allocate a demand.

        Parameters
        ----------
        tau : array_like
            Demand, 6 entries or one per controlled DOF. [N, N m]
        dt : float or None
            Time to the next allocation, for the azimuth rate limit; None = free azimuths
            (steady-state allocation, capability plots). [s]
        alpha_present : (r,) array_like or None
            Measured azimuth angles to linearise about; default the last allocated ones.
            [rad]

        Returns
        -------
        AllocationResult
        """
        if dt is not None and not (math.isfinite(dt) and dt >= 0.0):
            raise ValueError(f"dt = {dt!r}: must be None or >= 0 s")
        demand = _demand(tau, self.dofs)
        measured = _NO_ANGLES
        if alpha_present is not None:
            measured = np.asarray(alpha_present, dtype=np.float64).ravel()
            if measured.shape != self.alpha.shape:
                raise ValueError(
                    f"alpha_present has shape {measured.shape}, expected {self.alpha.shape}"
                )
        if dt != self._dt_last:  # the polygon rows depend on the rate-limit wedge only
            self._n_pk, self._dt_last = self._polygon_rows(dt), dt
        ct, b_tmpl, n_eq, layout, fw, iw, poly_nx, poly_ny = self._layout(self._n_pk)
        dt_f = 0.0 if dt is None else float(dt)
        f = self._fail
        alpha = self.alpha.copy()  # the linearisation angles, set up in place
        if self._direct:
            d = self._packed_data()
            ierr, iters, out = packed.solve(d, demand, alpha, measured, dt_f, dt is None)
            self.alpha = alpha
            if ierr == 1:
                raise ValueError("constraints are inconsistent, no solution")
        else:  # quadprog's public interface: the same routine, with its own copies
            b = np.empty_like(b_tmpl)
            _qp_setup(
                ct,
                b_tmpl,
                b,
                demand,
                self._dof_idx,
                self._scales,
                alpha,
                measured,
                f.frozen,
                layout,
                self._rot,
                self._rot_slot,
                self._rate_rot,
                dt_f,
                dt is None,
                self._sector_rot,
                self._nsec_rot,
                poly_nx,
                poly_ny,
                self._poly_b,
                self._bound,
            )
            self.alpha = alpha
            x, _, _, it, lagr, _ = quadprog.solve_qp(
                self._g_inv, self._a, ct.T, b, n_eq, factorized=True
            )
            iters = int(it[0])
            out = np.empty(5 * len(alpha) + 8 + 3 * len(self.dofs))
            _qp_finish(
                out,
                x,
                lagr,
                self._f0,
                self._scales,
                self._rot,
                self._rot_slot,
                self._frz,
                self._frz_slot,
                f.frozen_angle,
                alpha,
                self.positions,
                self._power_coeff,
                self._sat_level,
                demand,
                self._dof_idx,
            )
            if layout[3] >= 0:
                _note_thrust_sum(self._bound, out, self._rot, self._f0)
        return self._result(out, demand, dt, iters)

    def _packed_data(self) -> QPData:
        """The packed data of the present layout (built once per layout and failure state)."""
        f = self._fail
        ct, b_tmpl, n_eq, layout, fw, iw, poly_nx, poly_ny = self._layout(self._n_pk)
        d = self._packed.get(self._n_pk)
        if d is None:  # packed once per layout (see posmoor.thrusters.allocation.packed)
            d = self._packed[self._n_pk] = QPData(
                ct, b_tmpl, self._g_inv, self._a, n_eq, fw, iw, self._dof_idx, self._scales,
                f.frozen, layout, self._rot, self._rot_slot, self._rate_rot,
                self._sector_rot, self._nsec_rot, poly_nx, poly_ny, self._poly_b, self._f0,
                self._frz, self._frz_slot, f.frozen_angle, self.positions,
                self._power_coeff, self._sat_level, self._bound,
            )  # fmt: skip
        return d

    def packed_for(self, dt: float) -> QPData:
        """The packed data :func:`~posmoor.thrusters.allocation.packed.allocate_into` takes
        for calls ``dt`` [s] apart (the rate-limit wedge sets the polygon rows).

        Valid until the failure state changes (:meth:`mark_failed`, :meth:`restore`); the
        angles it allocates about are :attr:`alpha` (updated in place by the call).

        Raises
        ------
        ValueError
            ``dt`` is negative or not finite.
        """
        if dt != self._dt_last:  # the polygon rows depend on the rate-limit wedge only
            if not (math.isfinite(dt) and dt >= 0.0):
                raise ValueError(f"dt = {dt!r}: must be >= 0 s")
            self._n_pk, self._dt_last = self._polygon_rows(dt), dt
        return self._packed_data()

    @property
    def compiled(self) -> bool:
        """Whether :meth:`allocate_into` is available (quadprog exports ``qpgen2_``)."""
        return self._direct

    def allocate_into(
        self,
        tau: Array,
        dt: float,
        alpha_present: Array | None,
        cmd_factor: Array,
        thrust_out: Array,
        alpha_out: Array,
        residual_out: Array,
    ) -> float:
        """:meth:`allocate` for the loop: the same allocation, written into the caller's
        arrays in one compiled call (no result object; ``compiled`` must be true).

        Parameters
        ----------
        tau : (6,) ndarray
            Demand (only the controlled DOFs are read). [N, N m]
        dt : float
            Time to the next allocation, for the azimuth rate limit. [s]
        alpha_present : (r,) ndarray or None
            Measured azimuth angles to linearise about. [rad]
        cmd_factor : (r,) ndarray
            Remaining thrust share per propeller; ``thrust_out`` = planned thrust / it. [-]
        thrust_out, alpha_out : (r,) ndarray
            Written: commanded thrust [N] and azimuth [rad].
        residual_out : (6,) ndarray
            Written in the controlled DOFs: demand minus the commanded load. [N, N m]

        Returns
        -------
        float
            The shortfall (see :class:`AllocationResult`). [-]
        """
        measured = _NO_ANGLES if alpha_present is None else alpha_present
        if measured.shape[0] not in (0, self.alpha.shape[0]):
            raise ValueError(
                f"alpha_present has shape {measured.shape}, expected {self.alpha.shape}"
            )
        status, shortfall = packed.allocate_into(
            self.packed_for(dt), tau, self.alpha, measured, float(dt), False, cmd_factor,
            thrust_out, alpha_out, residual_out,
        )  # fmt: skip
        if status == 1:
            raise ValueError("constraints are inconsistent, no solution")
        if status == 2:
            raise ValueError(f"tau = {tau!r}: must be finite")
        return shortfall

    def _result(self, out: Array, demand: Array, dt: float | None, iters: int) -> AllocationResult:
        """The result from the packed output of ``_qp_finish`` (views into it)."""
        r, m = len(self.thrusters), len(self.dofs)
        o = 5 * r
        thrust, alpha = out[:r], out[r : 2 * r]
        if out[-1] > 0.0:  # idle azimuths: turn them, report the load at the new angles
            idle = out[o - r : o][self._rot] > 0.5
            lam = out[o + 6 + 2 * m : o + 6 + 3 * m]
            self._turn_idle(self._rot[idle], self._rot_slot[idle], lam, alpha, dt)
            produced, residual, power, saturated, shortfall = _loads(
                alpha,
                thrust,
                self.positions,
                self._power_coeff,
                self._sat_level,
                demand,
                self._dof_idx,
                self._scales,
            )
        else:
            produced, residual = out[o : o + 6], out[o + 6 : o + 6 + m]
            power, saturated = out[2 * r : 3 * r], out[3 * r : 4 * r] > 0.5
            shortfall = float(out[o + 6 + 3 * m])
        self.alpha = alpha.copy()
        return AllocationResult(
            thrust=thrust,
            alpha=alpha,
            tau_demand=demand,
            tau=produced,
            residual=residual,
            slack=out[o + 6 + m : o + 6 + 2 * m],
            shortfall=shortfall,
            power=power,
            saturated=saturated,
            dofs=self.dofs,
            iterations=iters,
        )
