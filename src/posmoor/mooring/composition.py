"""Quasi-static multi-segment mooring line: any sequence of chain, wire and polyester segments
with clump weights and buoys at the joints, seabed contact with friction on any segment, and
the exact (implicit-derivative) 2x2 fairlead stiffness.

Line-plane convention of :mod:`posmoor.mooring.catenary`: the anchor is the origin, ``x_f`` the
horizontal span to the fairlead, ``z_f`` the fairlead height above the anchor; ``H, V`` pull on
the fairlead (H towards the anchor, V down), ``H_A, V_A`` pull on the anchor (V_A > 0 uplift).

Model (Jonkman 2007 elastic catenary, extended segment by segment as in the free-point solution
of MoorPy, but with the joints eliminated analytically): the horizontal tension H is the same in
every suspended segment; the vertical tension falls by ``w_k L_k`` along segment k and jumps by
the net weight of a point load at each joint. Walking down from the fairlead, the line touches
the seabed where its vertical tension reaches zero; from there to the anchor it lies on the
seabed and the tension falls by ``C_B,k w_k`` per metre (Coulomb friction, Jonkman 2007
eq. 2-38 applied per laid piece; a clump weight lying on the seabed adds no friction). The span
and rise are sums of the segments' closed forms, so their Jacobian with respect to the fairlead
forces is a sum too, and the stiffness is its inverse (implicit function theorem).

A segment with a load-strain table (polyester) is integrated exactly: its stretch is
``int eps(T(s)) (H, V(s))/T ds`` by Gauss-Legendre quadrature between the kinks of the table
(DNV-OS-E301 Ch.2 Sec.2 [4.1]: the quasi-static analysis of fibre ropes uses the load-strain
characteristic); laid polyester is not allowed at rest (DNV-OS-E301 (2021) Ch.2 Sec.1 [1.1] /
Ch.2 Sec.2 [4.1.4] - check edition: fibre ropes shall not touch the seabed).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from posmoor.constants import GRAVITY, RHO_SEA
from posmoor.mooring.catenary import CatenaryConvergenceError, _eval_suspended, catenary_kernel
from posmoor.mooring.line_types import LineComposition

Array = NDArray[np.float64]

__all__ = ["CompositionResult", "solve_composition", "composition_kernel_tuple"]

_INEXTENSIBLE = 1e300  # EA that makes the elastic terms of _eval_suspended vanish
_GL_X, _GL_W = np.polynomial.legendre.leggauss(8)


@dataclass(frozen=True)
class CompositionResult:
    """Equilibrium of a multi-segment line (line-plane convention of the module docstring).

    Attributes
    ----------
    h_f, v_f : float
        Pull on the fairlead, horizontal (towards the anchor) and vertical (down). [N]
    h_a, v_a : float
        Pull on the anchor, horizontal (towards the fairlead) and vertical (up). [N]
    t_f, t_a : float
        Tension magnitude at the fairlead and at the anchor. [N]
    laid_length : float
        Unstretched length on the seabed. [m]
    touchdown_segment : int
        0-based index of the segment holding the touchdown point; -1 without seabed contact.
    touchdown_arc : float
        Unstretched arc length from the anchor to the touchdown point (0 without contact). [m]
    touchdown_x : float
        Horizontal distance from the anchor to the touchdown point. [m]
    t_top, t_bottom : (n,) arrays
        Tension at the upper (fairlead) and lower (anchor) end of each segment. [N]
    t_max : (n,) array
        Largest tension along each segment. [N]
    laid : (n,) array
        Unstretched length of each segment on the seabed. [m]
    joints_x, joints_z : (n+1,) arrays
        Joint positions, anchor first, fairlead last. [m]
    stiffness : (2, 2) array
        ``[[dH/dX, dH/dZ], [dV/dX, dV/dZ]]`` at the fairlead, anchor fixed. [N/m]
    iterations : int
        Newton iterations.
    """

    h_f: float
    v_f: float
    h_a: float
    v_a: float
    t_f: float
    t_a: float
    laid_length: float
    touchdown_segment: int
    touchdown_arc: float
    touchdown_x: float
    t_top: Array
    t_bottom: Array
    t_max: Array
    laid: Array
    joints_x: Array
    joints_z: Array
    stiffness: Array
    iterations: int

    @property
    def anchor_uplift(self) -> bool:
        """The line pulls the anchor upward (V_A > 0)."""
        return self.v_a > 0.0


class _Line:
    """Flat per-segment arrays of a composition (anchor first) for the evaluation loop."""

    def __init__(self, comp: LineComposition, rho_water: float, g: float) -> None:
        segs = comp.segments
        n = len(segs)
        self.n = n
        self.L = np.array([s.length for s in segs])
        self.ea = np.array([s.line_type.ea for s in segs])
        self.w = np.array([s.line_type.w for s in segs])
        self.cb = np.array([s.line_type.seabed_friction for s in segs])
        self.types = [s.line_type for s in segs]
        self.nonlinear = [s.line_type.is_nonlinear for s in segs]
        self.kinds = [s.line_type.kind for s in segs]
        # Net weight of the point loads at joint k (between segment k-1 and k). [N]
        self.pw = np.zeros(n + 1)
        for p in comp.point_loads:
            self.pw[p.joint] += p.net_weight(rho_water, g)
        # buoyant_below[k]: a buoyant segment among 0..k or a buoy at a joint 1..k (below
        # segment k's top joint): a touchdown inside segment k would leave it on the seabed.
        bb = np.zeros(n, dtype=bool)
        acc = False
        for k in range(n):
            acc = acc or self.w[k] < 0.0 or (k > 0 and self.pw[k] < 0.0)
            bb[k] = acc
        self.buoyant_below = bb


def _nonlinear_suspended(lt, h, v_top, length, w):
    """Span, rise and Jacobian of a suspended segment with a load-strain table.

    Inextensible catenary in closed form plus the exact elastic terms
    ``x_el = int eps(T) H/T ds``, ``z_el = int eps(T) V(s)/T ds`` (V(s) = V_top - w (L - s)),
    integrated by 8-point Gauss-Legendre between the arc lengths where T(s) crosses a node of
    the table (the integrand is smooth between them), and differentiated under the integral.
    """
    x, z, dxdh, dxdv, dzdh, dzdv = _eval_suspended(h, v_top, length, _INEXTENSIBLE, w)
    v_b = v_top - w * length
    # Break points in s: table tensions t > H give V = +-sqrt(t^2 - H^2); V = 0 is T's minimum.
    t_tab = np.asarray(lt.load_strain[1])
    vs = np.sqrt(np.maximum(t_tab[t_tab > h] ** 2 - h * h, 0.0))
    vcand = np.concatenate((vs, -vs, [0.0]))
    s_br = (vcand - v_b) / w if w != 0.0 else np.empty(0)
    s_br = s_br[(s_br > 0.0) & (s_br < length)]
    edges = np.unique(np.concatenate(([0.0, length], s_br)))
    a, b = edges[:-1], edges[1:]
    s = (0.5 * (b - a)[:, None] * _GL_X[None, :] + 0.5 * (a + b)[:, None]).ravel()
    wq = (0.5 * (b - a)[:, None] * _GL_W[None, :]).ravel()
    vq = v_b + w * s
    t = np.hypot(h, vq)
    eps = lt.strain_at_tension(t)
    deps = 1.0 / lt.tangent_ea(t)
    t2, t3 = t * t, t * t * t
    x += float(np.sum(wq * eps * h / t))
    z += float(np.sum(wq * eps * vq / t))
    dxdh += float(np.sum(wq * (deps * h * h / t2 + eps * vq * vq / t3)))
    dxdv += float(np.sum(wq * (deps * h * vq / t2 - eps * h * vq / t3)))
    dzdh += float(np.sum(wq * (deps * h * vq / t2 - eps * h * vq / t3)))
    dzdv += float(np.sum(wq * (deps * vq * vq / t2 + eps * h * h / t3)))
    return x, z, dxdh, dxdv, dzdh, dzdv


def _laid_piece(t_top, dt_dh, dt_dv, length, dl_dv, ea, c):
    """Stretch of a laid piece with tension t_top at its upper end, falling by c per metre.

    Returns the stretch [m], its derivatives with respect to H and V (chained through t_top
    and through the piece length when the touchdown point moves), the tension at its lower
    end and that tension's derivatives.
    """
    if c <= 0.0 or t_top >= c * length:
        t_bot = t_top - c * length
        stretch = (t_top * length - 0.5 * c * length * length) / ea
        ds_dt, ds_dl = length / ea, t_bot / ea
        db_dt, db_dl = 1.0, -c
    else:
        t_bot = 0.0
        stretch = t_top * t_top / (2.0 * c * ea)
        ds_dt, ds_dl = t_top / (c * ea), 0.0
        db_dt, db_dl = 0.0, 0.0
    return (
        stretch,
        ds_dt * dt_dh,
        ds_dt * dt_dv + ds_dl * dl_dv,
        t_bot,
        db_dt * dt_dh,
        db_dt * dt_dv + db_dl * dl_dv,
    )


def _evaluate(ln: _Line, h: float, v: float, contact: bool, detail: bool = False):
    """Span X, rise Z of the line for fairlead forces (H, V) and the Jacobian d(X, Z)/d(H, V).

    Walks from the fairlead (last segment) down to the anchor.
    """
    n = ln.n
    X = Z = 0.0
    jxh = jxv = jzh = jzv = 0.0
    vt = v  # vertical tension at the top of the current segment
    grounded = False
    # State of the laid part: tension at the current point and its derivatives.
    tl = dtl_h = dtl_v = 0.0
    t_top = np.zeros(n)
    t_bot = np.zeros(n)
    t_max = np.zeros(n)
    laid = np.zeros(n)
    dx_seg = np.zeros(n)
    dz_seg = np.zeros(n)
    sag = np.zeros(n)
    td_seg = -1
    td_xs = 0.0
    laid_total = 0.0
    for k in range(n - 1, -1, -1):
        L, ea, w, cb = ln.L[k], ln.ea[k], ln.w[k], ln.cb[k]
        if not grounded:
            can_touch = contact and w > 0.0 and not ln.buoyant_below[k]
            if can_touch and vt <= 0.0:
                # Touchdown at the joint above (a clump resting on the seabed).
                grounded = True
                td_seg = k
                tl, dtl_h, dtl_v = h, 1.0, 0.0
            elif can_touch and vt < w * L:
                # Touchdown inside this segment: suspended length V/w, the rest laid.
                ls = vt / w
                b = vt / h
                sb = math.sqrt(1.0 + b * b)
                # A fibre segment touching down is solved with its secant EA: it is refused at
                # rest (DNV-OS-E301: fibre ropes off the seabed) and only met during iteration
                # or at large offsets (reported as such).
                xs = ls * math.asinh(b) / b + h * ls / ea
                zs = ls * b / (sb + 1.0) + 0.5 * vt * ls / ea
                a11 = (math.asinh(b) - b / sb) / w + ls / ea
                a12 = 1.0 / (w * sb) + h / (w * ea)
                a21 = (1.0 / sb - 1.0) / w
                a22 = ls / (h * sb) + ls / ea
                lb = L - ls
                X += xs + lb
                Z += zs
                jxh += a11
                jxv += a12 - 1.0 / w
                jzh += a21
                jzv += a22
                st, sh, sv, tb, bh, bv = _laid_piece(h, 1.0, 0.0, lb, -1.0 / w, ea, cb * w)
                X += st
                jxh += sh
                jxv += sv
                grounded = True
                td_seg = k
                laid[k] = lb
                laid_total += lb
                t_top[k] = math.hypot(h, vt)
                t_bot[k] = tb
                t_max[k] = t_top[k]
                dx_seg[k] = xs + lb + st
                dz_seg[k] = zs
                td_xs = xs
                tl, dtl_h, dtl_v = tb, bh, bv
                vt = 0.0
                continue
            if not grounded:
                if ln.nonlinear[k]:
                    r = _nonlinear_suspended(ln.types[k], h, vt, L, w)
                else:
                    r = _eval_suspended(h, vt, L, ea, w)
                X += r[0]
                Z += r[1]
                jxh += r[2]
                jxv += r[3]
                jzh += r[4]
                jzv += r[5]
                vb = vt - w * L
                if w > 0.0 and vb < 0.0 < vt:
                    # Lowest point inside the segment (V = 0), below its lower joint by the
                    # inextensible sag H/w (sqrt(1 + (V_b/H)^2) - 1).
                    sag[k] = h / w * (math.sqrt(1.0 + (vb / h) ** 2) - 1.0)
                t_top[k] = math.hypot(h, vt)
                t_bot[k] = math.hypot(h, vb)
                t_max[k] = max(t_top[k], t_bot[k])
                dx_seg[k] = r[0]
                dz_seg[k] = r[1]
                vt = vb - ln.pw[k]  # across the joint below (net weight of its point load)
                continue
        # A whole segment on the seabed.
        st, sh, sv, tb, bh, bv = _laid_piece(tl, dtl_h, dtl_v, L, 0.0, ea, cb * w)
        X += L + st
        jxh += sh
        jxv += sv
        laid[k] = L
        laid_total += L
        t_top[k] = tl
        t_bot[k] = tb
        t_max[k] = tl
        dx_seg[k] = L + st
        tl, dtl_h, dtl_v = tb, bh, bv
    J = (jxh, jxv, jzh, jzv)
    if not detail:
        return X, Z, J
    if grounded:
        h_a, v_a = tl, 0.0
    else:
        h_a, v_a = h, vt  # vt is now V at the anchor
    return X, Z, J, {
        "h_a": h_a, "v_a": v_a, "t_top": t_top, "t_bot": t_bot, "t_max": t_max,
        "laid": laid, "laid_total": laid_total, "td_seg": td_seg,
        "dx_seg": dx_seg, "dz_seg": dz_seg, "td_xs": td_xs, "sag": sag,
    }  # fmt: skip


def _initial_guess(ln: _Line, x_f: float, z_f: float, contact: bool) -> tuple[float, float]:
    """(H, V) of the equivalent homogeneous line: total length, mean weight, series EA."""
    L = float(ln.L.sum())
    wt = float(np.sum(ln.w * ln.L) + ln.pw[1:].sum())
    w = wt / L
    ea = L / float(np.sum(ln.L / ln.ea))
    if abs(w) < 1e-9:
        w = 1e-9
    r = catenary_kernel(x_f, z_f, L, ea, w, float(ln.cb.mean()), contact, 0.0, 0.0, 1e-8, 200)
    h, v = r[0], r[1]
    if not (math.isfinite(h) and h > 0.0):
        h = max(abs(w) * L * 0.1, 1.0)
    if not math.isfinite(v):
        v = 0.5 * wt
    return h, v


def solve_composition(
    comp: LineComposition,
    x_f: float,
    z_f: float,
    *,
    seabed: bool = True,
    h0: float = 0.0,
    v0: float = 0.0,
    tol: float = 1e-10,
    max_iter: int = 200,
    rho_water: float = RHO_SEA,
    g: float = GRAVITY,
) -> CompositionResult:
    """Quasi-static equilibrium of a multi-segment line, anchor to fairlead.

    Parameters
    ----------
    comp : LineComposition
        Segments from the anchor to the fairlead, point loads at the joints.
    x_f : float
        Horizontal span from the anchor to the fairlead, > 0. [m]
    z_f : float
        Height of the fairlead above the anchor, > 0 with ``seabed``. [m]
    seabed : bool
        A flat seabed at the anchor's level that the line may rest and slide on.
    h0, v0 : float
        Warm start (fairlead forces) [N]; ``h0 <= 0`` starts from the equivalent homogeneous
        catenary.
    tol : float
        Residual tolerance on span and rise relative to the total length. [-]
    max_iter : int
        Newton iteration limit.
    rho_water, g : float
        Water density [kg/m^3] and gravity [m/s^2] for the point loads' net weight.

    Returns
    -------
    CompositionResult

    Raises
    ------
    ValueError
        For an input outside its valid range (named, with its value and the range).
    CatenaryConvergenceError
        If Newton fails from the warm and from the cold start.
    """
    for nm, val in (("x_f", x_f), ("z_f", z_f), ("h0", h0), ("v0", v0)):
        if not math.isfinite(val):
            raise ValueError(f"{nm}={val!r} must be a finite number")
    if x_f <= 0.0:
        raise ValueError(f"x_f={x_f!r} m must be > 0 for a multi-segment line")
    if seabed and z_f <= 0.0:
        raise ValueError(f"z_f={z_f!r} m must be > 0 (fairlead above the seabed)")
    ln = _Line(comp, rho_water, g)
    for k in range(ln.n):
        if ln.w[k] == 0.0:
            raise ValueError(f"segment {k + 1}: w=0 N/m (weightless) is not supported")
    contact = bool(seabed)
    L = float(ln.L.sum())
    tol_abs = tol * L
    starts = []
    if h0 > 0.0:
        starts.append((h0, v0))
    starts.append(_initial_guess(ln, x_f, z_f, contact))
    it_total = 0
    for hs, vs in starts:
        ok, h, v, it = _newton(ln, x_f, z_f, contact, hs, vs, tol_abs, max_iter)
        it_total += it
        if ok:
            break
    else:
        raise CatenaryConvergenceError(
            f"multi-segment line did not converge at span x_f={x_f!r} m, rise z_f={z_f!r} m "
            f"({ln.n} segments, total length {L:.6g} m)"
        )
    X, Z, J, d = _evaluate(ln, h, v, contact, detail=True)
    jxh, jxv, jzh, jzv = J
    det = jxh * jzv - jxv * jzh
    K = np.array([[jzv, -jxv], [-jzh, jxh]]) / det
    # Joint positions: from the fairlead down.
    jx = np.empty(ln.n + 1)
    jz = np.empty(ln.n + 1)
    jx[-1], jz[-1] = x_f, z_f
    for k in range(ln.n - 1, -1, -1):
        jx[k] = jx[k + 1] - d["dx_seg"][k]
        jz[k] = jz[k + 1] - d["dz_seg"][k]
    low = np.minimum(jz[:-1] - d["sag"], jz[:-1])
    if seabed and np.any(low < -1e-6 * L):
        k = int(np.argmin(low))
        raise ValueError(
            f"segment {k + 1} of the line dips {-low[k]:.3g} m below the seabed: a composition "
            "whose buoys or buoyant segments would lift a part resting on the seabed (lazy "
            "wave) is not supported by the quasi-static solver"
        )
    td = d["td_seg"]
    if td >= 0:
        arc = float(ln.L[:td].sum() + d["laid"][td])
        tdx = float(jx[td + 1] - d["td_xs"])
    else:
        arc, tdx = 0.0, 0.0
    return CompositionResult(
        h_f=h, v_f=v, h_a=float(d["h_a"]), v_a=float(d["v_a"]), t_f=math.hypot(h, v),
        t_a=math.hypot(d["h_a"], d["v_a"]), laid_length=float(d["laid_total"]),
        touchdown_segment=int(td), touchdown_arc=arc, touchdown_x=tdx,
        t_top=d["t_top"], t_bottom=d["t_bot"], t_max=d["t_max"], laid=d["laid"],
        joints_x=jx, joints_z=jz, stiffness=K, iterations=it_total,
    )  # fmt: skip


def _newton(ln, x_f, z_f, contact, h, v, tol_abs, max_iter):
    """Damped Newton on the span/rise residuals in (H, V), H > 0 (and V > 0 with contact)."""
    try:
        X, Z, J = _evaluate(ln, h, v, contact)
    except (ValueError, ZeroDivisionError, OverflowError):
        return False, h, v, 0
    ex, ez = X - x_f, Z - z_f
    merit = ex * ex + ez * ez
    it = 0
    while max(abs(ex), abs(ez)) > tol_abs and it < max_iter:
        it += 1
        jxh, jxv, jzh, jzv = J
        det = jxh * jzv - jxv * jzh
        if not (math.isfinite(det) and det != 0.0):
            return False, h, v, it
        dh = -(jzv * ex - jxv * ez) / det
        dv = -(-jzh * ex + jxh * ez) / det
        lam = 1.0
        for _ in range(50):
            hn = max(h + lam * dh, 0.1 * h)
            vn = v + lam * dv
            if contact and vn <= 0.0:
                vn = 0.1 * abs(v) + 1e-9
            try:
                Xn, Zn, Jn = _evaluate(ln, hn, vn, contact)
                exn, ezn = Xn - x_f, Zn - z_f
                mn = exn * exn + ezn * ezn
            except (ValueError, ZeroDivisionError, OverflowError):
                mn = math.inf
            if math.isfinite(mn) and mn < merit:
                break
            lam *= 0.5
        else:
            return False, h, v, it
        h, v, ex, ez, merit, J = hn, vn, exn, ezn, mn, Jn
    return max(abs(ex), abs(ez)) <= tol_abs, h, v, it


def composition_kernel_tuple(
    comp: LineComposition, x_f: float, z_f: float, h0: float = 0.0, v0: float = 0.0
) -> tuple:
    """The result in the layout of :func:`posmoor.mooring.catenary.catenary_kernel`.

    ``(H, V, H_A, V_A, laid_length, regime, dH/dX, dH/dZ, dV/dX, dV/dZ, iterations, ok)``
    with the regime code 2 (touchdown) or 1 (suspended), so that ``MooringSystem`` treats a
    composition like a homogeneous line.
    """
    try:
        r = solve_composition(comp, x_f, z_f, h0=h0, v0=v0)
    except CatenaryConvergenceError:
        return (0.0, 0.0, 0.0, 0.0, 0.0, 1, 0.0, 0.0, 0.0, 0.0, 0, False)
    K = r.stiffness
    reg = 2 if r.touchdown_segment >= 0 else 1
    return (
        r.h_f, r.v_f, r.h_a, r.v_a, r.laid_length, reg,
        K[0, 0], K[0, 1], K[1, 0], K[1, 1], r.iterations, True,
    )  # fmt: skip


def line_details(system, eta: Array | None = None) -> list[dict | None]:
    """Per-segment state of every line of a ``MooringSystem`` with the rig at ``eta``.

    Returns
    -------
    list of dict or None
        Per line (None for a broken one): ``segments`` (per segment, numbered from 1:
        ``kind``, ``name``, ``length`` [m], ``t_top``, ``t_bottom``, ``t_max`` [N],
        ``utilisation`` t_max/MBL, ``laid`` [m]), ``touchdown_segment`` (1-based, None
        without seabed contact), ``touchdown_arc`` (unstretched, from the anchor) [m],
        ``touchdown_distance`` (horizontal, from the anchor) [m], ``fibre_on_seabed``.
    """
    from posmoor.vessel.kinematics import Rzyx

    eta = np.zeros(6) if eta is None else np.asarray(eta, dtype=float)
    R = Rzyx(eta[3], eta[4], eta[5])
    out: list[dict | None] = []
    for i, comp in enumerate(system.lines):
        if not system.active[i]:
            out.append(None)
            continue
        rf = eta[:3] + R @ system.fairleads_body[i]
        d = rf - system.anchors[i]
        r = solve_composition(comp, math.hypot(d[0], d[1]), system.anchors[i, 2] - rf[2])
        segs = []
        fibre = False
        for k, sg in enumerate(comp.segments):
            lt = sg.line_type
            fibre = fibre or (lt.kind == "polyester" and r.laid[k] > 0.0)
            segs.append({
                "segment": k + 1, "kind": lt.kind, "name": lt.name, "length": sg.length,
                "t_top": float(r.t_top[k]), "t_bottom": float(r.t_bottom[k]),
                "t_max": float(r.t_max[k]), "mbl": lt.mbl,
                "utilisation": float(r.t_max[k] / lt.mbl), "laid": float(r.laid[k]),
            })  # fmt: skip
        td = r.touchdown_segment
        out.append({
            "segments": segs,
            "point_loads": [
                {"joint": p.joint, "mass": p.mass, "volume": p.volume, "name": p.name}
                for p in comp.point_loads
            ],
            "touchdown_segment": td + 1 if td >= 0 else None,
            "touchdown_arc": r.touchdown_arc if td >= 0 else None,
            "touchdown_distance": r.touchdown_x if td >= 0 else None,
            "fibre_on_seabed": fibre,
        })  # fmt: skip
    return out


def check_fibre_off_seabed(system) -> None:
    """Refuse a layout whose polyester segments touch the seabed at rest.

    DNV-OS-E301 (2021) Ch.2 Sec.2 [4.1] and ISO 19901-7 (2013) 9.4.4 (check clause): fibre
    ropes shall not be in contact with the seabed (soil ingress and abrasion), so a design with
    polyester on the seabed at rest is an input error, not a warning.

    Raises
    ------
    ValueError
        Naming the line, the segment and the laid length.
    """
    for i, det in enumerate(line_details(system)):
        if det is None:
            continue
        for sg in det["segments"]:
            if sg["kind"] == "polyester" and sg["laid"] > 0.0:
                raise ValueError(
                    f"line {i + 1} segment {sg['segment']} ({sg['name']}): {sg['laid']:.1f} m of "
                    "polyester lies on the seabed at rest; fibre ropes must stay clear of the "
                    "seabed (DNV-OS-E301 Ch.2 Sec.2 [4.1]): lengthen the ground chain or "
                    "shorten the line"
                )
