"""Quasi-static spread mooring of a rig: 6-DOF line loads, analytic 6x6 stiffness, equilibrium.

Each line is the elastic catenary of :mod:`posmoor.mooring.catenary` (Jonkman 2007) between a
fixed anchor and a fairlead that moves with the rig, ``r_f = p + R(Theta) r_b`` (Fossen 2021
eq. 2.18). Loads are on the rig, in body axes about CO (docs/conventions.md); the stiffness is the
MoorPy form (Hall, ``Body.getStiffnessA``) derived below from each line's 2x2 stiffness.

The model is split along its seams (issue 10): this module holds the configuration and its
checks, the line solution, loads and stiffness (:class:`MooringSystem`, :class:`LineState`);
the compiled time-domain kernel is :mod:`posmoor.mooring.spread_kernel`; equilibrium, offset
curves, failure cases and diagnostics are :mod:`posmoor.mooring.statics` (mixed into
``MooringSystem``); the MoorPy peer conversion is :mod:`posmoor.mooring.moorpy_peer`; the
errors are :mod:`posmoor.mooring.errors`, the configuration checks
:mod:`posmoor.mooring.checks` and the line state :mod:`posmoor.mooring.line_state`. Their
public names are re-exported here.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from posmoor.mooring.catenary import catenary_kernel
from posmoor.mooring.checks import check_spread
from posmoor.mooring.composition import composition_kernel_tuple
from posmoor.mooring.errors import MooringError, MooringWarning
from posmoor.mooring.line_state import LineState
from posmoor.mooring.line_types import LineComposition
from posmoor.mooring.linear import LinearMooring
from posmoor.mooring.moorpy_peer import MOORPY_FLIP, moorpy_set_position, to_moorpy
from posmoor.mooring.spread_kernel import KERNEL_MAX_ITER, KERNEL_TOL, spread_force_kernel
from posmoor.mooring.statics import MooringStatics
from posmoor.vessel.kinematics import Rzyx, Smtrx, Tzyx

Array = NDArray[np.float64]

__all__ = [
    "KERNEL_MAX_ITER",
    "KERNEL_TOL",
    "MOORPY_FLIP",
    "LineState",
    "MooringError",
    "MooringSystem",
    "MooringWarning",
    "moorpy_set_position",
    "spread_force_kernel",
    "to_moorpy",
]


def _rot_small(dth: Array) -> Array:
    """Rotation matrix of the rotation vector ``dth`` (Rodrigues; Fossen 2021 eq. 2.83)."""
    a = float(np.linalg.norm(dth))
    S = Smtrx(np.asarray(dth, dtype=float))
    if a == 0.0:
        return np.eye(3)
    return np.eye(3) + math.sin(a) / a * S + (1.0 - math.cos(a)) / a**2 * (S @ S)


@dataclass
class MooringSystem(MooringStatics):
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
        check_spread(self)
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
