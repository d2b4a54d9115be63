"""Quasi-static spread mooring of a rig: 6-DOF line loads, analytic 6x6 stiffness, equilibrium.

Each line is the elastic catenary of :mod:`posmoor.mooring.catenary` (Jonkman 2007) between a
fixed anchor and a fairlead that moves with the rig, ``r_f = p + R(Theta) r_b`` (Fossen 2021
eq. 2.18). Loads are on the rig, in body axes about CO (docs/conventions.md); the stiffness is the
MoorPy form (Hall, ``Body.getStiffnessA``) derived below from each line's 2x2 stiffness.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, field
from typing import Literal

import numpy as np
from numba import njit
from numpy.typing import NDArray

from posmoor.errors import LayoutError
from posmoor.mooring.catenary import catenary_kernel
from posmoor.mooring.composition import composition_kernel_tuple
from posmoor.mooring.line_types import LineComposition
from posmoor.mooring.linear import LinearMooring
from posmoor.vessel.kinematics import Rzyx, Smtrx, Tzyx, rzyx_entries

Array = NDArray[np.float64]

__all__ = [
    "KERNEL_MAX_ITER",
    "KERNEL_TOL",
    "LineState",
    "MooringError",
    "MooringSystem",
    "MooringWarning",
    "spread_force_kernel",
]

KERNEL_TOL = 1e-10
"""Catenary residual tolerance relative to the line length used by the kernel. [-]"""
KERNEL_MAX_ITER = 100
"""Newton iteration limit per catenary attempt in the kernel."""


class MooringWarning(UserWarning):
    """A layout that works but is outside good practice (taut, anchor uplift, MBL close)."""


class MooringError(LayoutError):
    """A layout that cannot work (the message names the field, its value and what is allowed)."""


# --------------------------------------------------------------------------------------------
# Numba kernel (called by the engine inside its RK4 right-hand side)
# --------------------------------------------------------------------------------------------


@njit(cache=True)
def spread_force_kernel(
    eta, anchors, fairleads_body, length, ea, w, cb, active, hv, tau_out, t_fair_out, t_anchor_out
):
    """Load of a spread of homogeneous catenary lines on the rig; allocation-free.

    For line i the fairlead is at ``r_f = p + R(Theta) r_b`` (NED; Fossen 2021 eq. 2.18), the
    catenary plane runs from the anchor through the fairlead, with span
    ``x_f = |(r_f - a)_xy|`` and rise ``z_f = a_z - r_f,z`` (z down). The line pulls the
    fairlead with ``F = [-H e_x, -H e_y, +V]`` in NED (``e`` the unit horizontal vector from
    anchor to fairlead); the load on the rig is ``tau = [R^T sum F; R^T sum (R r_b) x F]``.

    Parameters
    ----------
    eta : (6,) array
        Rig position ``[x, y, z, phi, theta, psi]``. [m, rad]
    anchors : (n, 3) array
        Anchor positions in NED (on the seabed). [m]
    fairleads_body : (n, 3) array
        Fairlead positions in the body frame relative to CO. [m]
    length, ea, w, cb : (n,) arrays
        Unstretched length [m], axial stiffness [N], submerged weight [N/m], seabed friction
        coefficient [-] of each line.
    active : (n,) array
        1.0 for an intact line, 0.0 for a broken one (it does not pull; its tensions are 0).
    hv : (n, 2) array
        Warm start (H, V) of each line [N]; updated in place with the new solution (set to 0
        for a line that failed to converge, so the next call starts cold).
    tau_out : (6,) array
        Output: load on the rig, body axes about CO. [N, N m]
    t_fair_out, t_anchor_out : (n,) arrays
        Output: tension magnitude at the fairlead and at the anchor. [N]

    Returns
    -------
    int
        Number of lines whose catenary did not converge (0 in normal use).
    """
    # R(Theta) of Fossen (2021) eq. 2.18, entry by entry to stay allocation-free.
    r00, r01, r02, r10, r11, r12, r20, r21, r22 = rzyx_entries(eta[3], eta[4], eta[5])
    fx = fy = fz = mx = my = mz = 0.0
    nfail = 0
    for i in range(anchors.shape[0]):
        if active[i] < 0.5:
            t_fair_out[i] = 0.0
            t_anchor_out[i] = 0.0
            continue
        b0, b1, b2 = fairleads_body[i, 0], fairleads_body[i, 1], fairleads_body[i, 2]
        ax = r00 * b0 + r01 * b1 + r02 * b2
        ay = r10 * b0 + r11 * b1 + r12 * b2
        az = r20 * b0 + r21 * b1 + r22 * b2
        dx = eta[0] + ax - anchors[i, 0]
        dy = eta[1] + ay - anchors[i, 1]
        x_f = math.sqrt(dx * dx + dy * dy)
        z_f = anchors[i, 2] - (eta[2] + az)
        r = catenary_kernel(
            x_f, z_f, length[i], ea[i], w[i], cb[i], True, hv[i, 0], hv[i, 1],
            KERNEL_TOL, KERNEL_MAX_ITER,
        )  # fmt: skip
        h, v, h_a, v_a, ok = r[0], r[1], r[2], r[3], r[11]
        if ok:
            hv[i, 0] = h
            hv[i, 1] = v
        else:
            nfail += 1
            hv[i, 0] = 0.0
            hv[i, 1] = 0.0
        t_fair_out[i] = math.sqrt(h * h + v * v)
        t_anchor_out[i] = math.sqrt(h_a * h_a + v_a * v_a)
        if x_f > 0.0:
            ex = dx / x_f
            ey = dy / x_f
        else:
            ex = ey = 0.0
        gx = -h * ex
        gy = -h * ey
        gz = v
        fx += gx
        fy += gy
        fz += gz
        mx += ay * gz - az * gy
        my += az * gx - ax * gz
        mz += ax * gy - ay * gx
    # Body axes: tau = R^T [F; M] (Fossen 2021 eq. 2.18 inverse).
    tau_out[0] = r00 * fx + r10 * fy + r20 * fz
    tau_out[1] = r01 * fx + r11 * fy + r21 * fz
    tau_out[2] = r02 * fx + r12 * fy + r22 * fz
    tau_out[3] = r00 * mx + r10 * my + r20 * mz
    tau_out[4] = r01 * mx + r11 * my + r21 * mz
    tau_out[5] = r02 * mx + r12 * my + r22 * mz
    return nfail


# --------------------------------------------------------------------------------------------
# Python model
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class LineState:
    """Quasi-static state of one line at one rig position.

    Attributes
    ----------
    h, v : float
        Horizontal (towards the anchor) and vertical (downward) pull on the fairlead. [N]
    h_a, v_a : float
        Horizontal pull on the anchor (towards the fairlead) and its vertical component,
        upward positive (``v_a > 0`` is anchor uplift). [N]
    t_fair, t_anchor : float
        Tension magnitude at the fairlead and at the anchor. [N]
    laid_length : float
        Unstretched length resting on the seabed (touchdown point to anchor). [m]
    span, rise : float
        Horizontal anchor-fairlead distance and fairlead height above the anchor. [m]
    chord : float
        Straight anchor-fairlead distance. [m]
    regime : int
        :class:`posmoor.mooring.catenary.Regime` code.
    active : bool
        False for a broken line (all forces zero).
    """

    h: float
    v: float
    h_a: float
    v_a: float
    t_fair: float
    t_anchor: float
    laid_length: float
    span: float
    rise: float
    chord: float
    regime: int
    active: bool

    @property
    def uplift_angle_deg(self) -> float:
        """Angle of the line above the seabed at the anchor. [deg]"""
        return math.degrees(math.atan2(max(self.v_a, 0.0), self.h_a)) if self.t_anchor else 0.0


def _rot_small(dth: Array) -> Array:
    """Rotation matrix of the rotation vector ``dth`` (Rodrigues; Fossen 2021 eq. 2.83)."""
    a = float(np.linalg.norm(dth))
    S = Smtrx(np.asarray(dth, dtype=float))
    if a == 0.0:
        return np.eye(3)
    return np.eye(3) + math.sin(a) / a * S + (1.0 - math.cos(a)) / a**2 * (S @ S)


@dataclass
class MooringSystem:
    """A spread of anchored catenary lines attached to the rig.

    Parameters
    ----------
    anchors : (n, 3) array
        Anchor positions, NED, on the seabed (z equal to ``depth``). [m]
    fairleads_body : (n, 3) array
        Fairlead positions in the body frame about CO (z down: +15 is 15 m below the
        waterline). [m]
    lines : sequence of LineComposition
        Line from anchor to fairlead (one homogeneous segment each: the kernel's model).
    depth : float
        Water depth at the anchors. [m]
    name : str
        Layout name for reports.
    active : (n,) array of bool, optional
        False marks a broken line. Default: all intact.
    max_strain : float, optional
        Largest chord strain accepted for a taut line at rest; default: the strain at which
        the line reaches its MBL (a tauter line breaks at rest). [-]

    Notes
    -----
    The stiffness ``K = -d[F; M]/d[p; delta]`` (NED, about CO, ``delta`` a small rotation
    about the NED axes, ``R -> Rot(delta) R``) is assembled from each fairlead's 3x3 stiffness
    ``K3`` (from the catenary's analytic dH/dX, dH/dZ, dV/dX, dV/dZ rotated into the line's
    vertical plane, plus the string term ``H/x_f`` across it) and its arm ``r = R r_b``:
    with ``S(.)`` the cross-product matrix, ``dr = -S(r) delta``, ``dF = -K3 (dp - S(r) delta)``,
    ``dM = dr x F + r x dF = S(F) S(r) delta + S(r) dF``, so

        K_tt = K3,  K_tr = -K3 S(r),  K_rt = S(r) K3,  K_rr = -S(r) K3 S(r) - S(F) S(r),

    summed over the lines; ``-S(F) S(r)`` is the geometric term of the moment arm's rotation
    (an outward pull H at radius r adds H r of yaw stiffness).
    This is MoorPy's ``Body.getStiffnessA`` (with MoorPy's ``getH(r) = -S(r)``).
    """

    anchors: Array
    fairleads_body: Array
    lines: tuple[LineComposition, ...]
    depth: float
    name: str = ""
    active: NDArray[np.bool_] | None = None
    max_strain: float | None = None
    _hv_rest: Array = field(init=False, repr=False)

    def __post_init__(self) -> None:
        self.anchors = np.array(self.anchors, dtype=float, ndmin=2)
        self.fairleads_body = np.array(self.fairleads_body, dtype=float, ndmin=2)
        self.lines = tuple(self.lines)
        n = len(self.lines)
        if self.active is None:
            self.active = np.ones(n, dtype=bool)
        self.active = np.asarray(self.active, dtype=bool).copy()
        self._validate()
        self._hv_rest = np.zeros((n, 2))
        # Rest solution: the deterministic warm start of every later Python-side evaluation.
        states = self.line_states(np.zeros(6), _warm=False)
        self._hv_rest = np.array([[s.h, s.v] for s in states])

    # --- properties ---------------------------------------------------------------------

    @property
    def n_lines(self) -> int:
        return len(self.lines)

    @property
    def length(self) -> Array:
        """Unstretched length of each line. [m]"""
        return np.array([c.length for c in self.lines])

    @property
    def ea(self) -> Array:
        """Axial stiffness of each line. [N]"""
        return np.array([c.segments[0].line_type.ea for c in self.lines])

    @property
    def w(self) -> Array:
        """Submerged weight per length of each line. [N/m]"""
        return np.array([c.segments[0].line_type.w for c in self.lines])

    @property
    def cb(self) -> Array:
        """Seabed friction coefficient of each line. [-]"""
        return np.array([c.segments[0].line_type.seabed_friction for c in self.lines])

    @property
    def mbl(self) -> Array:
        """Minimum breaking load of each line (its weakest segment). [N]"""
        return np.array([min(s.line_type.mbl for s in c.segments) for c in self.lines])

    def _validate(self) -> None:
        n = len(self.lines)
        if not (math.isfinite(self.depth) and self.depth > 0.0):
            raise MooringError(f"depth={self.depth!r} m must be finite and > 0")
        for arr, nm in ((self.anchors, "anchors"), (self.fairleads_body, "fairleads_body")):
            if arr.shape != (n, 3):
                raise MooringError(
                    f"{nm} has shape {arr.shape}; it must be ({n}, 3) for {n} line(s)"
                )
            if not np.all(np.isfinite(arr)):
                raise MooringError(f"{nm} must be finite")
        if self.active.shape != (n,):
            raise MooringError(f"active has shape {self.active.shape}; it must be ({n},)")
        for i, comp in enumerate(self.lines):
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
            za = float(self.anchors[i, 2])
            if abs(za - self.depth) > 1e-6 * self.depth:
                where = "above" if za < self.depth else "below"
                raise MooringError(
                    f"{lbl}: anchor z={za!r} m (NED, down) is {where} the seabed; anchors must lie "
                    f"on the seabed, z = depth = {self.depth!r} m"
                )
            zf = float(self.fairleads_body[i, 2])
            if not zf < self.depth:
                raise MooringError(
                    f"{lbl}: fairlead z={zf!r} m (body, down) must be above the seabed "
                    f"(< depth = {self.depth!r} m)"
                )
            chord = float(np.linalg.norm(self.fairleads_body[i] - self.anchors[i]))
            strain = chord / comp.length - 1.0
            smax = (
                self.max_strain
                if self.max_strain is not None
                else min(g.line_type.mbl / g.line_type.ea for g in comp.segments)
            )
            if strain > smax:
                raise MooringError(
                    f"{lbl}: length={comp.length:.6g} m is shorter than the anchor-fairlead chord "
                    f"{chord:.6g} m; spanning it needs a strain of {strain:.4g} "
                    f"({100 * strain:.3g} %), above the allowed {smax:.4g} "
                    + ("(max_strain)" if self.max_strain is not None else "(the strain at MBL)")
                )

    # --- per-line solution --------------------------------------------------------------

    def _solve_lines(
        self, p: Array, R: Array, active: NDArray[np.bool_] | None = None, _warm: bool = True
    ):
        """Per-line NED force, arm, 3x3 fairlead stiffness and raw catenary results."""
        act = self.active if active is None else active
        n = self.n_lines
        arm = (R @ self.fairleads_body.T).T
        F = np.zeros((n, 3))
        K3 = np.zeros((n, 3, 3))
        raw = []
        L, EA, W, CB = self.length, self.ea, self.w, self.cb
        for i in range(n):
            rf = p + arm[i]
            d = rf - self.anchors[i]
            x_f = math.hypot(d[0], d[1])
            z_f = self.anchors[i, 2] - rf[2]
            if not act[i]:
                raw.append(None)
                continue
            h0, v0 = self._hv_rest[i] if _warm else (0.0, 0.0)
            if not self.lines[i].is_homogeneous:
                r = composition_kernel_tuple(self.lines[i], x_f, z_f, h0, v0)
                if not r[11]:
                    raise RuntimeError(
                        f"line {i + 1}: multi-segment line did not converge at span {x_f!r} m, "
                        f"rise {z_f!r} m"
                    )
            else:
                r = catenary_kernel(
                    x_f, z_f, L[i], EA[i], W[i], CB[i], True, h0, v0, KERNEL_TOL, KERNEL_MAX_ITER
                )
            if not r[11]:
                r = catenary_kernel(
                    x_f, z_f, L[i], EA[i], W[i], CB[i], True, 0.0, 0.0, KERNEL_TOL, KERNEL_MAX_ITER
                )
                if not r[11]:
                    raise RuntimeError(
                        f"line {i + 1}: catenary did not converge at span {x_f!r} m, rise {z_f!r} m"
                    )
            h, v, k_hx, k_hz, k_vx, k_vz = r[0], r[1], r[6], r[7], r[8], r[9]
            e = np.array([d[0], d[1]]) / x_f if x_f > 0.0 else np.zeros(2)
            F[i] = (-h * e[0], -h * e[1], v)
            # K3 = -dF/dr_f: d x_f = e . dr_h, d z_f = -dr_z, de = (I - e e^T) dr_h / x_f.
            Kh = k_hx * np.outer(e, e)
            if x_f > 0.0:
                Kh += h / x_f * (np.eye(2) - np.outer(e, e))
            K3[i, :2, :2] = Kh
            K3[i, :2, 2] = -k_hz * e
            K3[i, 2, :2] = -k_vx * e
            K3[i, 2, 2] = k_vz
            raw.append((r, x_f, z_f))
        return arm, F, K3, raw

    def line_states(
        self, eta: Array, active: NDArray[np.bool_] | None = None, _warm: bool = True
    ) -> list[LineState]:
        """Quasi-static state of every line with the rig at ``eta``.

        Parameters
        ----------
        eta : (6,) array
            Rig position ``[x, y, z, phi, theta, psi]``. [m, rad]
        active : (n,) bool array, optional
            Intact lines (default: the system's ``active``).

        Returns
        -------
        list of LineState
        """
        eta = np.asarray(eta, dtype=float)
        R = Rzyx(eta[3], eta[4], eta[5])
        arm, F, K3, raw = self._solve_lines(eta[:3], R, active, _warm)
        out = []
        for i, item in enumerate(raw):
            rf = eta[:3] + arm[i]
            d = rf - self.anchors[i]
            span, rise = math.hypot(d[0], d[1]), self.anchors[i, 2] - rf[2]
            chord = math.hypot(span, rise)
            if item is None:
                out.append(LineState(0, 0, 0, 0, 0, 0, 0, span, rise, chord, -1, False))
                continue
            r = item[0]
            h, v, h_a, v_a, laid, reg = r[:6]
            out.append(LineState(
                float(h), float(v), float(h_a), float(v_a), math.hypot(h, v),
                math.hypot(h_a, v_a), float(laid), span, rise, chord, int(reg), True,
            ))  # fmt: skip
        return out

    # --- loads and stiffness --------------------------------------------------------------

    def _earth(self, p: Array, R: Array, active=None) -> tuple[Array, Array]:
        arm, F, K3, _ = self._solve_lines(p, R, active)
        Ft = F.sum(axis=0)
        Mt = np.cross(arm, F).sum(axis=0)
        K = np.zeros((6, 6))
        for i in range(self.n_lines):
            S = Smtrx(arm[i])
            K[:3, :3] += K3[i]
            K[:3, 3:] += -K3[i] @ S
            K[3:, :3] += S @ K3[i]
            K[3:, 3:] += -S @ K3[i] @ S - Smtrx(F[i]) @ S
        return np.concatenate((Ft, Mt)), K

    def force_earth(self, eta: Array, active: NDArray[np.bool_] | None = None) -> Array:
        """Line load on the rig in NED axes about CO, ``[F; M]``. [N, N m]"""
        eta = np.asarray(eta, dtype=float)
        return self._earth(eta[:3], Rzyx(eta[3], eta[4], eta[5]), active)[0]

    def force(self, eta: Array, active: NDArray[np.bool_] | None = None) -> Array:
        """Line load on the rig in body axes about CO (docs/conventions.md). [N, N m]

        ``tau = [R^T F; R^T M]`` with F, M the NED force and moment (see ``force_earth``).
        """
        eta = np.asarray(eta, dtype=float)
        R = Rzyx(eta[3], eta[4], eta[5])
        f = self._earth(eta[:3], R, active)[0]
        return np.concatenate((R.T @ f[:3], R.T @ f[3:]))

    def stiffness(self, eta: Array | None = None, active: NDArray[np.bool_] | None = None) -> Array:
        """Analytic 6x6 stiffness ``-d[F; M]/d[p; delta]`` in NED axes about CO.

        Parameters
        ----------
        eta : (6,) array, optional
            Rig position (default: at rest). [m, rad]
        active : (n,) bool array, optional
            Intact lines.

        Returns
        -------
        (6, 6) array
            Columns: NED translations and small rotations about the NED axes (see the class
            notes for the derivation); equal to MoorPy's ``getCoupledStiffnessA`` after the
            frame change diag(1, -1, -1, 1, -1, -1). [N/m, N/rad, N m/m, N m/rad]
        """
        eta = np.zeros(6) if eta is None else np.asarray(eta, dtype=float)
        return self._earth(eta[:3], Rzyx(eta[3], eta[4], eta[5]), active)[1]

    def stiffness_body(
        self, eta: Array | None = None, active: NDArray[np.bool_] | None = None
    ) -> Array:
        """Jacobian ``-d tau/d eta`` of the body-axes load with respect to eta (Euler angles).

        From ``tau = blockdiag(R^T, R^T) [F; M]``, ``d(R^T) v = R^T S(v) d omega`` and
        ``d omega = R T(Theta)^-1 d Theta`` (Fossen 2021 eq. 2.29):

            -d tau/d eta = blockdiag(R^T, R^T) (K - [[0, S(F)], [0, S(M)]]) blockdiag(I, R T^-1).

        Returns
        -------
        (6, 6) array
            [N/m, N/rad, N m/m, N m/rad]
        """
        eta = np.zeros(6) if eta is None else np.asarray(eta, dtype=float)
        R = Rzyx(eta[3], eta[4], eta[5])
        f, K = self._earth(eta[:3], R, active)
        Kf = K.copy()
        Kf[:3, 3:] -= Smtrx(f[:3])
        Kf[3:, 3:] -= Smtrx(f[3:])
        A = np.zeros((6, 6))
        A[:3, :3] = R.T
        A[3:, 3:] = R.T
        B = np.eye(6)
        B[3:, 3:] = R @ np.linalg.inv(Tzyx(eta[3], eta[4]))
        return A @ Kf @ B

    def force_rotated(self, p: Array, R: Array) -> Array:
        """NED ``[F; M]`` with the rig at position p [m] and attitude matrix R (for checks)."""
        return self._earth(np.asarray(p, dtype=float), np.asarray(R, dtype=float))[0]

    def linearised(self, eta0: Array | None = None, d_mo: Array | None = None) -> LinearMooring:
        """Linear mooring of thesis eq. 2.22-2.23 about a working point.

        ``G_mo`` is the earth-fixed analytic stiffness (``stiffness``) at ``eta0``.
        ``D_mo`` defaults to zero: a quasi-static catenary carries no damping, and the drag
        damping of the lines depends on the motion amplitude and frequency (it belongs to the
        lumped-mass model, or to a user-given matrix). [N s/m, N m s/rad]
        """
        G_mo = self.stiffness(eta0)
        D_mo = np.zeros((6, 6)) if d_mo is None else np.asarray(d_mo, dtype=float)
        return LinearMooring(G_mo=G_mo, D_mo=D_mo)

    # --- equilibrium -----------------------------------------------------------------------

    def rest_load(self) -> Array:
        """Body load at rest; its heave, roll and pitch parts are taken by ballast. [N, N m]"""
        return self.force(np.zeros(6))

    def equilibrium(
        self,
        load: Array,
        *,
        frame: Literal["earth", "body"] = "earth",
        G: Array | None = None,
        dofs: int = 3,
        active: NDArray[np.bool_] | None = None,
        eta0: Array | None = None,
        tol: float = 1e-3,
        max_iter: int = 100,
    ) -> Array:
        """Static equilibrium of the moored rig under a mean load, fixed in earth or body axes.

        3 DOF: ``tau_moor,h(x, y, psi) + load_h = 0`` with heave, roll, pitch held at 0.
        6 DOF: ``tau_moor(eta) - tau_ballast + load - G eta = 0``, with ``tau_ballast`` the
        heave, roll and pitch part of the intact rest load (the rig is ballasted to its draft
        with the mooring attached) and G the hydrostatic restoring (thesis eq. 2.26).
        An earth-fixed load ``[F_n; M_n]`` (wind, current and mean wave drift from fixed
        directions) acts on the rig as ``[R^T F_n; R^T M_n]``: it turns in body axes as the rig
        yaws. Newton with the analytic Jacobian (``stiffness_body`` plus the derivative of that
        rotation, ``d(R^T) v = R^T S(v) d omega``) and step halving.

        Parameters
        ----------
        load : (6,) or (3,) array
            Mean load on the rig about CO; 3 entries are ``[X, Y, N]``. [N, N m]
        frame : {"earth", "body"}
            Axes the load is fixed in: ``"earth"`` (default; NED, as environmental loads from
            fixed directions are) or ``"body"`` (turns with the rig, e.g. a thrust).
        G : (6, 6) array
            Hydrostatic restoring (required for 6 DOF). [N/m, N, N m]
        dofs : {3, 6}
        active : (n,) bool array, optional
            Intact lines (e.g. one broken).
        eta0 : (6,) array, optional
            Start.
        tol : float
            Residual tolerance on forces [N] (moments: ``tol`` times 100 m). [N]

        Returns
        -------
        (6,) array
            Equilibrium eta. [m, rad]
        """
        load = np.asarray(load, dtype=float)
        if load.shape == (3,):
            load = np.array([load[0], load[1], 0.0, 0.0, 0.0, load[2]])
        if dofs not in (3, 6):
            raise ValueError(f"dofs={dofs!r} must be 3 or 6")
        if frame not in ("earth", "body"):
            raise ValueError(f"frame={frame!r} must be 'earth' or 'body'")
        if dofs == 6 and G is None:
            raise ValueError("dofs=6 needs the hydrostatic restoring matrix G")
        idx = [0, 1, 5] if dofs == 3 else list(range(6))
        ballast = np.zeros(6)
        Gm = np.zeros((6, 6)) if G is None else np.asarray(G, dtype=float)
        if dofs == 6:
            ballast[2:5] = self.rest_load()[2:5]
        scale = np.array([1.0, 1.0, 1.0, 100.0, 100.0, 100.0])[idx]
        eta = np.zeros(6) if eta0 is None else np.asarray(eta0, dtype=float).copy()
        earth = frame == "earth"

        def load_body(e):
            if not earth:
                return load
            R = Rzyx(e[3], e[4], e[5])
            return np.concatenate((R.T @ load[:3], R.T @ load[3:]))

        def resid(e):
            r = self.force(e, active) - ballast + load_body(e) - (Gm @ e if dofs == 6 else 0.0)
            return r[idx]

        r = resid(eta)
        for _ in range(max_iter):
            if np.max(np.abs(r) / scale) <= tol:
                return eta
            J = self.stiffness_body(eta, active) + (Gm if dofs == 6 else 0.0)
            if earth:
                # -d(R^T v)/d Theta = -R^T S(v) R T^-1 for a fixed NED vector v
                R = Rzyx(eta[3], eta[4], eta[5])
                B = R @ np.linalg.inv(Tzyx(eta[3], eta[4]))
                J[:3, 3:] -= R.T @ Smtrx(load[:3]) @ B
                J[3:, 3:] -= R.T @ Smtrx(load[3:]) @ B
            step = np.linalg.solve(J[np.ix_(idx, idx)], r)
            lam = 1.0
            m0 = np.linalg.norm(r / scale)
            for _ in range(30):
                trial = eta.copy()
                trial[idx] += lam * step
                try:
                    rt = resid(trial)
                except (RuntimeError, ValueError):
                    rt = None
                if rt is not None and np.linalg.norm(rt / scale) < m0:
                    break
                lam *= 0.5
            if rt is None:
                break
            eta, r = trial, rt
        raise RuntimeError(
            f"mooring equilibrium did not converge under the {frame}-fixed load "
            f"{load.tolist()} (residual {np.max(np.abs(r) / scale):.3g} N)"
        )

    # --- offsets ---------------------------------------------------------------------------

    def offset_curve(
        self, offsets: Array, direction_deg: float | None = 0.0, *, yaw: bool = False
    ) -> dict[str, Array]:
        """Restoring load and line tensions along a prescribed offset, other DOFs at rest.

        Parameters
        ----------
        offsets : (m,) array
            Horizontal offsets [m] along ``direction_deg`` (clockwise from North / the rig's
            x-axis: 0 surge, 90 sway), or yaw angles [rad] with ``yaw=True``.
        direction_deg : float
            Offset direction. [deg]
        yaw : bool
            Rotate about the vertical through CO instead of translating.

        Returns
        -------
        dict
            ``offsets``; ``force`` (m, 6) body-axes load [N, N m]; ``t_fair``, ``t_anchor``
            (m, n) tensions [N]; ``eta`` (m, 6).
        """
        offsets = np.asarray(offsets, dtype=float)
        a = math.radians(direction_deg or 0.0)
        eta = np.zeros((offsets.size, 6))
        if yaw:
            eta[:, 5] = offsets
        else:
            eta[:, 0] = offsets * math.cos(a)
            eta[:, 1] = offsets * math.sin(a)
        force = np.empty((offsets.size, 6))
        tf = np.empty((offsets.size, self.n_lines))
        ta = np.empty_like(tf)
        for k in range(offsets.size):
            force[k] = self.force(eta[k])
            st = self.line_states(eta[k])
            tf[k] = [s.t_fair for s in st]
            ta[k] = [s.t_anchor for s in st]
        return {"offsets": offsets, "eta": eta, "force": force, "t_fair": tf, "t_anchor": ta}

    def offset_at_mbl(
        self,
        direction_deg: float,
        *,
        max_offset: float | None = None,
        active: NDArray[np.bool_] | None = None,
    ) -> tuple[float, int]:
        """Smallest horizontal offset (other DOFs at rest) at which a line reaches its MBL.

        Returns
        -------
        (float, int)
            Offset [m] (``inf`` if not reached within ``max_offset``, default the water
            depth) and the 0-based index of the line that reaches MBL (-1 if none).
        """
        from scipy.optimize import brentq

        mbl = self.mbl
        a = math.radians(direction_deg)
        max_offset = self.depth if max_offset is None else max_offset

        def util(s):
            e = np.array([s * math.cos(a), s * math.sin(a), 0, 0, 0, 0])
            t = np.array([st.t_fair for st in self.line_states(e, active)])
            u = t / mbl
            return float(u.max() - 1.0), int(u.argmax())

        if util(0.0)[0] >= 0.0:
            return 0.0, util(0.0)[1]
        step = max(0.5, 0.01 * self.depth)
        lo = 0.0
        while lo < max_offset:
            hi = min(lo + step, max_offset)
            try:
                u_hi = util(hi)[0]
            except (RuntimeError, ValueError):
                # Beyond the strain at which a catenary still converges: MBL is passed.
                u_hi = 1.0
            if u_hi >= 0.0:
                s = brentq(lambda x: util(x)[0], lo, hi, xtol=1e-6)
                return float(s), util(s)[1]
            lo = hi
        return math.inf, -1

    # --- kernel interface ------------------------------------------------------------------

    def kernel_arrays(self) -> dict[str, Array]:
        """Contiguous arrays for :func:`spread_force_kernel`, warm start at rest.

        Keys: ``anchors``, ``fairleads_body``, ``length``, ``ea``, ``w``, ``cb``, ``active``
        (float 1/0), ``hv``.
        """
        for i, comp in enumerate(self.lines):
            if not comp.is_homogeneous:
                raise MooringError(
                    f"line {i + 1}: {comp.n_segments} segments / {len(comp.point_loads)} point "
                    "loads; the compiled quasi-static kernel of the time domain takes one "
                    "homogeneous segment per line; simulate multi-segment lines with "
                    "mooring.type: dynamic (lumped-mass lines) or solve them statically "
                    "(posmoor mooring, posmoor check)"
                )
        c = np.ascontiguousarray
        return {
            "anchors": c(self.anchors, dtype=float),
            "fairleads_body": c(self.fairleads_body, dtype=float),
            "length": c(self.length),
            "ea": c(self.ea),
            "w": c(self.w),
            "cb": c(self.cb),
            "active": self.active.astype(float),
            "hv": self._hv_rest.copy(),
        }

    def with_broken(self, *broken: int) -> MooringSystem:
        """A copy with the given lines (0-based) broken."""
        act = self.active.copy()
        for i in broken:
            act[i] = False
        return MooringSystem(
            self.anchors,
            self.fairleads_body,
            self.lines,
            self.depth,
            self.name,
            act,
            self.max_strain,
        )

    # --- failure ---------------------------------------------------------------------------

    def failure_cases(self, load: Array, *, G: Array | None = None, dofs: int = 3) -> list[dict]:
        """Intact and each one-line-broken static case under a mean load.

        Returns
        -------
        list of dict
            One per case (``broken`` = None, then 1..n as users number lines): ``eta`` [m,
            rad], ``offset`` horizontal [m], ``yaw_deg``, ``t_max`` [N], ``line_max``
            (1-based), ``utilisation`` T_max/MBL, ``tensions`` [N].
        """
        out = []
        cases: list[int | None] = [None, *range(self.n_lines)]
        prev = None
        for b in cases:
            act = self.active.copy()
            if b is not None:
                if not act[b]:
                    continue
                act[b] = False
            eta = self.equilibrium(
                load, G=G, dofs=dofs, active=act, eta0=None if prev is None else prev
            )
            if b is None:
                prev = eta
            st = self.line_states(eta, act)
            t = np.array([s.t_fair for s in st])
            u = t / self.mbl
            k = int(np.argmax(u))
            out.append({
                "broken": None if b is None else b + 1,
                "eta": eta,
                "offset": float(math.hypot(eta[0], eta[1])),
                "yaw_deg": math.degrees(eta[5]),
                "t_max": float(t[k]),
                "line_max": k + 1,
                "utilisation": float(u[k]),
                "tensions": t,
            })  # fmt: skip
        return out

    # --- diagnostics -----------------------------------------------------------------------

    def diagnostics(
        self,
        *,
        slack_margin: float = 0.05,
        mbl_offset: float | None = None,
        directions_deg: tuple[float, ...] = (0.0, 90.0, 180.0, 270.0),
    ) -> list[str]:
        """Warnings about a layout that works but is outside good practice.

        Parameters
        ----------
        slack_margin : float
            A line clear of the seabed whose unstretched length exceeds its rest chord by less
            than this fraction is reported as nearly taut (a line longer than its chord is
            always reported as taut). [-]
        mbl_offset : float, optional
            A line that reaches MBL within this horizontal offset is reported; default 10 % of
            the water depth. [m]
        directions_deg : tuple of float
            Offset directions checked for MBL. [deg]

        Returns
        -------
        list of str
            One message per finding, with the numbers.
        """
        msgs = []
        mbl_offset = 0.1 * self.depth if mbl_offset is None else mbl_offset
        st = self.line_states(np.zeros(6))
        mbl = self.mbl
        for i, s in enumerate(st):
            if not s.active:
                continue
            lbl = f"line {i + 1}"
            L = self.lines[i].length
            slack = L / s.chord - 1.0
            if slack <= 0.0:
                msgs.append(
                    f"{lbl} is taut at rest: chord {s.chord:.1f} m >= unstretched length "
                    f"{L:.1f} m (stretch {-100 * slack:.2f} %), pretension {s.t_fair / 1e3:.0f} kN"
                )
            elif slack < slack_margin and s.laid_length <= 0.0:
                msgs.append(
                    f"{lbl} is nearly taut at rest: length {L:.1f} m only {100 * slack:.2f} % "
                    f"longer than the chord {s.chord:.1f} m (< {100 * slack_margin:.0f} %), "
                    f"pretension {s.t_fair / 1e3:.0f} kN"
                )
            if s.laid_length <= 0.0:
                msgs.append(
                    f"{lbl} does not reach the seabed at rest: no length on the seabed, the line "
                    f"leaves the anchor at {s.uplift_angle_deg:.1f} deg"
                )
            if s.v_a > 0.0:
                msgs.append(
                    f"{lbl} lifts its anchor at rest: vertical anchor load {s.v_a / 1e3:.0f} kN "
                    f"upward (uplift angle {s.uplift_angle_deg:.1f} deg); a drag anchor fails"
                )
            if s.t_fair >= 0.5 * mbl[i]:
                msgs.append(
                    f"{lbl} pretension {s.t_fair / 1e3:.0f} kN is {100 * s.t_fair / mbl[i]:.0f} % "
                    f"of MBL {mbl[i] / 1e3:.0f} kN"
                )
        for d in directions_deg:
            off, k = self.offset_at_mbl(d, max_offset=mbl_offset)
            if math.isfinite(off):
                msgs.append(
                    f"line {k + 1} reaches MBL {mbl[k] / 1e3:.0f} kN at {off:.1f} m offset "
                    f"towards {d:.0f} deg (within {mbl_offset:.0f} m = "
                    f"{100 * mbl_offset / self.depth:.0f} % of the water depth)"
                )
        return msgs

    def warn(self, **kwargs) -> list[str]:
        """Issue :class:`MooringWarning` for every ``diagnostics`` finding; return them."""
        msgs = self.diagnostics(**kwargs)
        for m in msgs:
            warnings.warn(f"mooring layout {self.name!r}: {m}", MooringWarning, stacklevel=2)
        return msgs


# --------------------------------------------------------------------------------------------
# Peer model (MoorPy) at the boundary
# --------------------------------------------------------------------------------------------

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
