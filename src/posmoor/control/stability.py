"""Linear closed-loop stability of the moored rig under PID and roll-pitch damping.

The plant (thesis eq. 3.29-3.30) is linearised about the working point (zero heading, zero
mean velocity): ``M nu' + (D_L + D_Q,eq + D_mo) nu + (G + G_mo) eta = B tau_h``, with B the
deep-thruster map (a horizontal thrust at depth l_z gives roll -l_z Y and pitch +l_z X,
errata 23). The controller is the PID linearised at e = 0 (the cubic term has no slope there)
plus the RPD law with its filtered acceleration feedback; a first-order thruster lag and a
linear observer can be added. Eigenvalues are named by the DOF that holds most of the mode's
energy; the RPD verdict checks the sign rule of :mod:`posmoor.control.rpd` numerically.

This is control design (issue 10: it moved here from ``posmoor.analysis.stability``); the
report of a whole scenario, which builds its plant, is
:func:`posmoor.simulation.stability.analyse_scenario`.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from posmoor.analysis.linear import LinearSystem
from posmoor.constants import DOF_NAMES
from posmoor.control.pid import H
from posmoor.control.rpd import damping_signs, deep_thruster_map

Array = NDArray[np.float64]

#: Equivalent linear damping of B2 |x'| x' at velocity amplitude U: (8 / 3 pi) U B2.
EQUIV_QUAD = 8.0 / (3.0 * np.pi)


@dataclass
class Mode:
    """One closed-loop eigenvalue (of a conjugate pair, the one with Im >= 0).

    Attributes
    ----------
    name : str
        Dominant DOF, with " (real)" for a non-oscillatory mode (integrator, lag, filter).
    dof : str
    eigenvalue : complex
        [1/s]
    damping_ratio : float
        ``-Re / |lambda|`` [-]; negative for a growing mode.
    natural_period : float
        ``2 pi / |lambda|`` [s].
    damped_period : float
        ``2 pi / Im`` [s], inf for a real mode.
    """

    name: str
    dof: str
    eigenvalue: complex
    damping_ratio: float
    natural_period: float
    damped_period: float

    def to_dict(self) -> dict:
        return {
            "name": self.name,
            "dof": self.dof,
            "real": float(self.eigenvalue.real),
            "imag": float(self.eigenvalue.imag),
            "damping_ratio": self.damping_ratio,
            "natural_period_s": self.natural_period,
            "damped_period_s": self.damped_period,
        }


@dataclass
class ClosedLoop:
    """The linear closed loop and its parts.

    Attributes
    ----------
    A : (n, n) array
        State matrix; states ``state_names``.
    M, D_total, G_total : (6, 6) arrays
        Mass and the total damping and restoring of thesis eq. 3.30 (vessel + mooring +
        controller, with the deep-thruster moments; D_total counts the RPD as ``-B D_rpd``
        on [p, q], so that ``M nu' + D_total nu + G_total eta = 0`` without integrator).
    K_energy : (6,) array
        Diagonal stiffness used to weigh potential energy when naming modes. [SI]
    """

    A: Array
    state_names: list[str]
    M: Array
    D_total: Array
    G_total: Array
    K_energy: Array
    modes: list[Mode] = field(default_factory=list)

    def mode(self, name: str) -> Mode:
        """The mode called ``name`` (e.g. "roll", "surge (real)")."""
        for m in self.modes:
            if m.name == name:
                return m
        raise KeyError(f"no mode {name!r}; modes: {[m.name for m in self.modes]}")

    @property
    def stable(self) -> bool:
        """Every eigenvalue strictly in the left half-plane."""
        return bool(np.all(np.linalg.eigvals(self.A).real < 0.0))


def equivalent_quadratic_damping(D_Q: Array, velocity_amplitude: Array | float) -> Array:
    """D_Q linearised for harmonic motion of the given velocity amplitude (Faltinsen 1990).

    ``D_eq = (8 / 3 pi) diag(U) D_Q``: equal energy dissipated per cycle. [N s/m, N m s/rad]
    """
    U = np.broadcast_to(np.asarray(velocity_amplitude, dtype=float), (6,))
    return EQUIV_QUAD * np.diag(U) @ np.asarray(D_Q, dtype=float)


def closed_loop(
    M: Array,
    D_L: Array,
    G: Array,
    G_mo: Array,
    D_mo: Array,
    l_z: float,
    Kp: Array,
    Kd: Array,
    Ki: Array,
    D_rpd: Array | None = None,
    K_acc: Array | None = None,
    acc_filter_time: float = 2.0,
    D_Q: Array | None = None,
    velocity_amplitude: Array | float = 0.0,
    thruster_time_constant: float = 0.0,
    observer: LinearSystem | None = None,
) -> ClosedLoop:
    """State-space A of the linearised rig, mooring, PID, RPD, thruster lag and observer.

    States: eta (6), nu (6), the PID integrator z (3), the differentiator filter [p_f, q_f]
    (2, with K_acc), the lagged thrust (3, with a time constant) and the observer's own.

    ``tau_h = -K_p eta_h - K_d nu_h - K_i z + D_rpd [p, q] + K_acc ([p, q] - pq_f) / T_f``,
    ``z' = eta_h``, applied as ``B tau_h`` (:func:`posmoor.control.rpd.deep_thruster_map`).

    Parameters
    ----------
    M, D_L, G, G_mo, D_mo : (6, 6) arrays
        [SI]
    l_z : float
        Thruster depth, z down. [m]
    Kp, Kd, Ki : (3, 3) arrays
        PID gains on surge, sway, yaw. [SI]
    D_rpd, K_acc : (3, 2) arrays or None
        [N s/rad], [N s^2/rad]
    acc_filter_time : float
        T_f of the filtered differentiator. [s]
    D_Q : (6, 6) array or None
        Quadratic damping, linearised with ``velocity_amplitude`` [m/s, rad/s].
    thruster_time_constant : float
        First-order lag of the delivered thrust; 0 for none. [s]
    observer : LinearSystem or None
        Maps [eta, nu, tau] to [eta_hat, nu_hat]; None: true states (thesis's assumption of
        exact LF estimates). Its D must not feed tau through (no algebraic loop).
    """
    B6 = deep_thruster_map(l_z)
    D = np.asarray(D_L, float) + np.asarray(D_mo, float)
    if D_Q is not None:
        D = D + equivalent_quadratic_damping(D_Q, velocity_amplitude)
    Kt = np.asarray(G, float) + np.asarray(G_mo, float)
    Minv = np.linalg.inv(M)
    D_rpd = np.zeros((3, 2)) if D_rpd is None else np.asarray(D_rpd, float)
    # Controller as a linear system from y = [eta, nu] (12) to tau_h (3).
    Sh = np.zeros((3, 6))
    Sh[[0, 1, 2], list(H)] = 1.0
    Spq = np.zeros((2, 6))
    Spq[[0, 1], [3, 4]] = 1.0
    Dc = np.hstack([-Kp @ Sh, -Kd @ Sh + D_rpd @ Spq])
    Ac_list, Bc_list, Cc_list, names_c = (
        [np.zeros((3, 3))],
        [np.hstack([Sh, np.zeros((3, 6))])],
        [-np.asarray(Ki, float)],
        ["z.x", "z.y", "z.psi"],
    )
    if K_acc is not None:
        Tf = acc_filter_time
        Ac_list.append(-np.eye(2) / Tf)
        Bc_list.append(np.hstack([np.zeros((2, 6)), Spq / Tf]))
        Cc_list.append(-np.asarray(K_acc, float) / Tf)
        Dc = Dc + np.hstack([np.zeros((3, 6)), np.asarray(K_acc, float) @ Spq / Tf])
        names_c += ["pf", "qf"]
    nc = sum(a.shape[0] for a in Ac_list)
    Ac = np.zeros((nc, nc))
    i = 0
    for a in Ac_list:
        Ac[i : i + a.shape[0], i : i + a.shape[0]] = a
        i += a.shape[0]
    Bc = np.vstack(Bc_list)
    Cc = np.hstack(Cc_list)
    # Plant.
    Ap = np.block([[np.zeros((6, 6)), np.eye(6)], [-Minv @ Kt, -Minv @ D]])
    Bp = np.vstack([np.zeros((6, 3)), Minv @ B6])
    names_p = [f"eta.{d}" for d in DOF_NAMES] + [f"nu.{d}" for d in DOF_NAMES]
    # Observer: y_hat = Co xo + Doy y + Dou tau6 with Dou = 0.
    if observer is None:
        Ao = np.zeros((0, 0))
        Boy = np.zeros((0, 12))
        Bou = np.zeros((0, 6))
        Co = np.zeros((12, 0))
        Doy = np.eye(12)
    else:
        Ao, Bo, Co, Do = observer.A, observer.B, observer.C, observer.D
        if np.any(Do[:, 12:] != 0.0):
            raise ValueError("observer.D feeds the thrust straight through: algebraic loop")
        Boy, Bou, Doy = Bo[:, :12], Bo[:, 12:], Do[:, :12]
    no = Ao.shape[0]
    lag = thruster_time_constant > 0.0
    nt = 3 if lag else 0
    n = 12 + nc + nt + no
    A = np.zeros((n, n))
    ip, ic, it, io = 0, 12, 12 + nc, 12 + nc + nt
    # tau_cmd = Cc xc + Dc (Co xo + Doy xp)
    cmd_p = Dc @ Doy
    cmd_c = Cc
    cmd_o = Dc @ Co
    # applied horizontal thrust u: the lag state, or the command itself
    u = np.zeros((3, n))
    if lag:
        u[:, it : it + 3] = np.eye(3)
    else:
        u[:, ip : ip + 12] = cmd_p
        u[:, ic : ic + nc] = cmd_c
        u[:, io : io + no] = cmd_o
    A[ip : ip + 12, ip : ip + 12] = Ap
    A[ip : ip + 12] += Bp @ u
    yhat = np.zeros((12, n))
    yhat[:, ip : ip + 12] = Doy
    yhat[:, io : io + no] = Co
    A[ic : ic + nc, ic : ic + nc] += Ac
    A[ic : ic + nc] += Bc @ yhat
    if lag:
        cmd = np.zeros((3, n))
        cmd[:, ip : ip + 12] = cmd_p
        cmd[:, ic : ic + nc] = cmd_c
        cmd[:, io : io + no] = cmd_o
        A[it : it + 3] = (cmd - u) / thruster_time_constant
    if no:
        A[io : io + no, io : io + no] += Ao
        A[io : io + no, ip : ip + 12] += Boy
        A[io : io + no] += Bou @ (B6 @ u)
    names = (
        names_p
        + names_c
        + (["thrust.X", "thrust.Y", "thrust.N"] if lag else [])
        + [f"observer.{k}" for k in range(no)]
    )
    # Thesis eq. 3.30: D_total and G_total, controller terms with the deep-thruster moments.
    D_total = D + B6 @ Kd @ Sh - B6 @ D_rpd @ Spq
    G_total = Kt + B6 @ Kp @ Sh
    K_energy = np.abs(np.diag(G_total))
    cl = ClosedLoop(A, names, np.asarray(M, float), D_total, G_total, K_energy)
    cl.modes = name_modes(A, cl.M, K_energy)
    return cl


def name_modes(A: Array, M: Array, K_energy: Array) -> list[Mode]:
    """Eigenvalues of A with their dominant DOF (kinetic + potential energy in the mode).

    Oscillatory modes are matched to DOFs one to one, greedily by energy fraction: with strong
    damping a roll mode can carry more sway energy than roll energy, and naming by the largest
    share alone would call two modes "sway". Real (overdamped or integrator) modes keep the
    name of their largest share, numbered when repeated.
    """
    lam, vec = np.linalg.eig(A)
    m = np.abs(np.diag(M))
    cand = []
    for k in np.argsort(-lam.real):
        lk = lam[k]
        if lk.imag < -1e-12 * max(1.0, abs(lk)):
            continue  # the conjugate is listed
        v = vec[:, k]
        energy = m * np.abs(v[6:12]) ** 2 + K_energy * np.abs(v[:6]) ** 2
        cand.append((lk, energy / max(float(energy.sum()), 1e-300)))
    osc = [i for i, (lk, _) in enumerate(cand) if abs(lk.imag) > 1e-9]
    dof_of: dict[int, int] = {}
    pairs = sorted(((cand[i][1][d], i, d) for i in osc for d in range(6)), reverse=True)
    used: set[int] = set()
    for _, i, d in pairs:
        if i not in dof_of and d not in used:
            dof_of[i] = d
            used.add(d)
    modes: list[Mode] = []
    seen: dict[str, int] = {}
    for i, (lk, frac) in enumerate(cand):
        is_osc = abs(lk.imag) > 1e-9
        dof = DOF_NAMES[dof_of.get(i, int(np.argmax(frac)))]
        name = dof if is_osc and i in dof_of else (f"{dof} (real)" if not is_osc else dof)
        if name in seen:
            seen[name] += 1
            name = f"{name} #{seen[name]}"
        else:
            seen[name] = 1
        mag = abs(lk)
        modes.append(
            Mode(
                name=name,
                dof=dof,
                eigenvalue=complex(lk),
                damping_ratio=float(-lk.real / mag) if mag > 0 else 0.0,
                natural_period=float(2 * np.pi / mag) if mag > 0 else float("inf"),
                damped_period=float(2 * np.pi / lk.imag) if is_osc else float("inf"),
            )
        )
    order = {d: i for i, d in enumerate(DOF_NAMES)}
    modes.sort(key=lambda md: (order[md.dof], md.name))
    return modes


def definiteness(Mx: Array) -> dict:
    """Eigenvalues of a matrix's symmetric part and whether it is positive (semi)definite."""
    S = 0.5 * (Mx + Mx.T)
    ev = np.linalg.eigvalsh(S)
    tol = 1e-12 * max(1.0, float(np.max(np.abs(ev))))
    return {
        "symmetric_part_eigenvalues": ev.tolist(),
        "positive_definite": bool(np.all(ev > tol)),
        "positive_semidefinite": bool(np.all(ev > -tol)),
        "symmetric": bool(np.allclose(Mx, Mx.T, rtol=1e-9, atol=tol)),
    }


@dataclass
class StabilityModel:
    """The numbers a closed loop is built from (one scenario and control design)."""

    M: Array
    D_L: Array
    D_Q: Array
    G: Array
    G_mo: Array
    D_mo: Array
    l_z: float
    Kp: Array
    Kd: Array
    Ki: Array
    D_rpd: Array
    K_acc: Array | None
    acc_filter_time: float
    roll_mode: tuple[float, float]
    pitch_mode: tuple[float, float]

    def build(
        self,
        D_rpd: Array | None = None,
        velocity_amplitude: Array | float = 0.0,
        thruster_time_constant: float = 0.0,
        observer: LinearSystem | None = None,
    ) -> ClosedLoop:
        """:func:`closed_loop` with these numbers (D_rpd replaced when given)."""
        return closed_loop(
            self.M,
            self.D_L,
            self.G,
            self.G_mo,
            self.D_mo,
            self.l_z,
            self.Kp,
            self.Kd,
            self.Ki,
            self.D_rpd if D_rpd is None else D_rpd,
            self.K_acc,
            self.acc_filter_time,
            self.D_Q,
            velocity_amplitude,
            thruster_time_constant,
            observer,
        )

    @classmethod
    def from_design(cls, design, vessel) -> StabilityModel:
        """From a :class:`posmoor.control.blocks.ControlDesign` and its vessel."""
        g = design.pid
        return cls(
            design.M,
            design.D,
            vessel.D_Q,
            design.G,
            design.G_mo,
            design.D_mo,
            design.l_z,
            g.Kp,
            g.Kd,
            g.Ki,
            design.D_rpd,
            design.K_acc,
            design.config.rpd.derivative_filter_time,
            design.roll_mode,
            design.pitch_mode,
        )


def _zeta_of(cl: ClosedLoop, dof: str) -> float:
    return cl.mode(dof).damping_ratio


def damping_sensitivity(
    model: StabilityModel, dof: str, unit: Array, D_rpd0: Array | None = None, **kw
) -> float:
    """d zeta / d s of the ``dof`` mode for ``D_rpd = D_rpd0 + s unit`` at s = 0. [1/unit]

    First-order eigenvalue perturbation of A (affine in D_rpd): ``lambda' = w^H A_1 v /
    (w^H v)`` with left and right eigenvectors w, v of the mode, and
    ``zeta = -Re lambda / |lambda|`` differentiated.
    """
    import scipy.linalg

    D0 = np.zeros((3, 2)) if D_rpd0 is None else np.asarray(D_rpd0, float)
    cl0 = model.build(D_rpd=D0, **kw)
    A1 = model.build(D_rpd=D0 + unit, **kw).A - cl0.A
    lam0 = cl0.mode(dof).eigenvalue
    lam, wl, vr = scipy.linalg.eig(cl0.A, left=True, right=True)
    k = int(np.argmin(np.abs(lam - lam0)))
    v, w = vr[:, k], wl[:, k]
    dl = (np.conj(w) @ A1 @ v) / (np.conj(w) @ v)
    mag = abs(lam0)
    dmag = (np.conj(lam0) * dl).real / mag
    return float(-(dl.real * mag - lam0.real * dmag) / mag**2)


def critical_scale(model: StabilityModel, D_dir: Array, s_max: float = 1e4, **kw) -> float:
    """Smallest s in (0, s_max] at which ``D_rpd = s D_dir`` makes the loop unstable (inf: none).

    Bisection on log s after a coarse log sweep (the instability of interest is a single
    crossing of the roll or pitch pair). [-]
    """
    grid = np.logspace(-3, np.log10(s_max), 60)
    prev = 0.0
    for s in grid:
        if not model.build(D_rpd=s * D_dir, **kw).stable:
            lo, hi = prev, s
            for _ in range(60):
                mid = np.sqrt(lo * hi) if lo > 0 else 0.5 * hi
                if model.build(D_rpd=mid * D_dir, **kw).stable:
                    lo = mid
                else:
                    hi = mid
                if hi - lo < 1e-6 * hi:
                    break
            return float(hi)
        prev = s
    return float("inf")


def rpd_verdict(model: StabilityModel, d_xq: float, d_yp: float, **kw) -> dict:
    """Which signs of d_xq and d_yp damp roll and pitch for this rig, with the margins.

    For each gain alone: the damping ratio of its mode at zero, at +|d| and -|d|; the slope
    dzeta/dd at zero (central difference) against the first-order prediction
    ``+l_z / (2 w m)`` (roll, d_yp) and ``-l_z / (2 w m)`` (pitch, d_xq); and the gain of the
    destabilising sign at which the loop goes unstable.

    Parameters
    ----------
    model : StabilityModel
    d_xq, d_yp : float
        Gain magnitudes to test (their signs are ignored). [N s/rad]
    **kw
        Passed to :meth:`StabilityModel.build` (velocity amplitude, lag, observer).
    """
    s_xq, s_yp = damping_signs(model.l_z)
    out: dict = {"thruster_depth_m": model.l_z, "sign_convention": "tau_rpd = +D_rpd [p, q]"}
    for gain, mag, dof, sgn, (w, m), pos in (
        ("d_yp", abs(d_yp), "roll", s_yp, model.roll_mode, (1, 0)),
        ("d_xq", abs(d_xq), "pitch", s_xq, model.pitch_mode, (0, 1)),
    ):
        unit = np.zeros((3, 2))
        unit[pos] = 1.0
        z0 = _zeta_of(model.build(D_rpd=0 * unit, **kw), dof)
        zp = _zeta_of(model.build(D_rpd=mag * unit, **kw), dof)
        zm = _zeta_of(model.build(D_rpd=-mag * unit, **kw), dof)
        h = max(mag, 1.0) * 1e-3
        slope = (
            _zeta_of(model.build(D_rpd=h * unit, **kw), dof)
            - _zeta_of(model.build(D_rpd=-h * unit, **kw), dof)
        ) / (2 * h)
        sens = damping_sensitivity(model, dof, unit, **kw)
        energy = (1.0 if dof == "roll" else -1.0) * model.l_z / (2 * w * m) if w > 0 else 0.0
        wrong = -sgn if sgn != 0 else 1.0
        crit = critical_scale(model, wrong * unit, s_max=1e14, **kw)
        out[gain] = {
            "mode": dof,
            "damping_sign": int(sgn),
            "zeta_at_zero": z0,
            "zeta_at_plus_gain": zp,
            "zeta_at_minus_gain": zm,
            "gain_tested": mag,
            "dzeta_per_gain": slope,
            "dzeta_per_gain_sensitivity": sens,
            "dzeta_per_gain_energy_estimate": energy,
            # the slope's sign is the damping sign for both gains (module docstring of rpd)
            "sign_as_predicted": bool(np.sign(slope) == np.sign(energy) == np.sign(sens) == sgn),
            "destabilising_gain": wrong * crit,
            "verdict": (
                f"{gain} {'>' if sgn > 0 else '<'} 0 damps {dof}; {gain} "
                f"{'<' if sgn > 0 else '>'} 0 removes damping at {abs(slope):.3g} per "
                f"N s/rad and makes the loop unstable at {gain} = {wrong * crit:.3g} "
                "N s/rad"
            ),
        }
    return out


def root_locus(model: StabilityModel, D_dir: Array, scales: Array, **kw) -> tuple[Array, Array]:
    """Eigenvalues of the loop for ``D_rpd = s D_dir``, s in ``scales``. Returns (s, lambdas)."""
    scales = np.asarray(scales, dtype=float)
    lams = np.array([np.linalg.eigvals(model.build(D_rpd=s * D_dir, **kw).A) for s in scales])
    return scales, lams


def plot_root_locus(model: StabilityModel, D_dir: Array, scales: Array, path, **kw):
    """PNG of the roll/pitch region of the root locus, coloured by the RPD gain scale s."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    s, lams = root_locus(model, D_dir, scales, **kw)
    fig = Figure(figsize=(8, 5.5), layout="constrained")
    FigureCanvasAgg(fig)
    ax = fig.add_subplot()
    wr = model.roll_mode[0]
    ss = np.repeat(s, lams.shape[1])
    ll = lams.ravel()
    keep = (np.abs(ll) > 0.3 * wr) & (np.abs(ll) < 3 * wr)
    sc = ax.scatter(ll.real[keep], ll.imag[keep], c=ss[keep], cmap="coolwarm", s=6)
    i0 = int(np.argmin(np.abs(s)))
    l0 = lams[i0][(np.abs(lams[i0]) > 0.3 * wr) & (np.abs(lams[i0]) < 3 * wr)]
    ax.plot(l0.real, l0.imag, "kx", ms=9, label="no RPD")
    ax.axvline(0.0, color="k", lw=0.8)
    ax.set_xlabel("Re lambda [1/s]")
    ax.set_ylabel("Im lambda [rad/s]")
    ax.set_title("Roll and pitch poles as the RPD gains are swept through zero (D_rpd = s D_dir)")
    fig.colorbar(sc, ax=ax, label="gain scale s [-] (s > 0: damping signs)")
    ax.legend(loc="upper left")
    fig.savefig(path, dpi=120)
    return path


def tracking_step_response(
    model: StabilityModel,
    step: Array,
    t: Array,
    ref_periods: Array,
    ref_zetas: Array,
    ref_filter_times: Array,
    **kw,
) -> tuple[Array, Array]:
    """Linear response of the rig and the reference model to a setpoint step at t = 0.

    The reference model (thesis eq. 3.51, without its limits) drives the linearised loop
    through ``tau_h = -K_p (eta_h - eta_d) - K_d (nu_h - v_d) - K_i z``, ``z' = eta_h -
    eta_d``. Everything starts at rest at the origin.

    Parameters
    ----------
    step : (3,) array
        Setpoint change [x, y, psi]. [m, m, rad]
    t : (n,) array
        Equally spaced times from 0. [s]
    ref_periods, ref_zetas, ref_filter_times : (3,) arrays
        Reference model per axis. [s, -, s]
    **kw
        :meth:`StabilityModel.build` options (velocity amplitude, thruster lag).

    Returns
    -------
    (eta, eta_d) : (n, 6) and (n, 3) arrays
        Rig position/attitude and the reference. [m, rad]
    """
    import scipy.linalg

    if kw.get("observer") is not None:
        raise ValueError("tracking_step_response: the observer hook is not supported here")
    cl = model.build(**kw)
    n = cl.A.shape[0]
    names = cl.state_names
    B6 = deep_thruster_map(model.l_z)
    Minv = np.linalg.inv(model.M)
    # inputs r = [eta_d (3), v_d (3)] into the loop
    Bu = np.zeros((n, 6))
    F = np.hstack([model.Kp, model.Kd])  # extra horizontal thrust K_p eta_d + K_d v_d
    if "thrust.X" in names:
        i = names.index("thrust.X")
        Bu[i : i + 3] = F / kw["thruster_time_constant"]
    else:
        Bu[6:12] = Minv @ B6 @ F
    iz = names.index("z.x")
    Bu[iz : iz + 3, 0:3] = -np.eye(3)
    w = 2 * np.pi / np.asarray(ref_periods, float)
    zr = np.asarray(ref_zetas, float)
    tf = np.asarray(ref_filter_times, float)
    # reference states [x_ref (3), eta_d (3), v_d (3)] and the constant setpoint
    Ar = np.zeros((9, 9))
    Ar[0:3, 0:3] = -np.diag(1 / tf)
    Ar[3:6, 6:9] = np.eye(3)
    Ar[6:9, 0:3] = np.diag(w**2)
    Ar[6:9, 3:6] = -np.diag(w**2)
    Ar[6:9, 6:9] = -np.diag(2 * zr * w)
    N = n + 9 + 1
    Abig = np.zeros((N, N))
    Abig[:n, :n] = cl.A
    Abig[:n, n + 3 : n + 9] = Bu
    Abig[n : n + 9, n : n + 9] = Ar
    # x_ref' gets eta_r / t_f; eta_r (one axis at a time) is the constant last state
    step = np.asarray(step, float)
    dt = float(t[1] - t[0])
    out = np.zeros((t.size, N))
    # the response is linear in the setpoint: run per axis with a unit step, then combine
    eta = np.zeros((t.size, 6))
    eta_d = np.zeros((t.size, 3))
    for j in range(3):
        if step[j] == 0.0:
            continue
        B1 = Abig.copy()
        B1[n : n + 3, N - 1] = 0.0
        B1[n + j, N - 1] = 1 / tf[j]
        Phi = scipy.linalg.expm(B1 * dt)
        x = np.zeros(N)
        x[-1] = 1.0
        for k in range(t.size):
            out[k] = x
            x = Phi @ x
        eta += step[j] * out[:, :6]
        eta_d += step[j] * out[:, n + 3 : n + 6]
    return eta, eta_d


def settling_time(t: Array, y: Array, final: float, tolerance: float) -> float:
    """Time after which |y - final| stays within ``tolerance`` (inf if it never does). [s]"""
    out = np.abs(np.asarray(y, float) - final) > tolerance
    if not np.any(out):
        return float(t[0])
    last = int(np.nonzero(out)[0][-1])
    return float(t[last + 1]) if last + 1 < len(t) else float("inf")
