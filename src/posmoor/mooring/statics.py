"""Statics of a quasi-static spread mooring: equilibrium, offsets, failure cases, diagnostics.

The analyses built on :class:`posmoor.mooring.system.MooringSystem`'s line loads and analytic
stiffness (thesis sec. 2.3 and 3.7; DNV-OS-E301 ch. 2 sec. 2 for the one-line-broken cases),
kept apart from the model itself. ``MooringStatics`` is a mixin: its methods use the model's
``force``, ``stiffness_body``, ``line_states``, ``mbl``, ``active``, ``depth`` and ``lines``.
"""

from __future__ import annotations

import math
import warnings
from typing import Literal

import numpy as np
from numpy.typing import NDArray

from posmoor.mooring.errors import MooringWarning
from posmoor.vessel.kinematics import Rzyx, Smtrx, Tzyx

Array = NDArray[np.float64]

__all__ = ["MooringStatics"]


class MooringStatics:
    """Equilibrium, offset curves, offset to MBL, failure cases and layout diagnostics.

    Mixed into :class:`posmoor.mooring.system.MooringSystem`; see there for the model.
    """

    # Provided by MooringSystem, with force(), stiffness_body() and line_states().
    active: NDArray[np.bool_]
    depth: float
    name: str
    lines: tuple
    mbl: Array
    n_lines: int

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
