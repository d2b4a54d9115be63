"""Fluid memory: state-space radiation models identified from A(omega), B(omega).

Cummins (1962): (M + A_inf) nu_dot + mu + ... = tau, mu(t) = int_0^t k(t - s) nu(s) ds, with
the retardation function k(t) = (2/pi) int_0^inf B(omega) cos(omega t) d omega (Ogilvie 1964)
and its transform K(j omega) = B(omega) + j omega (A(omega) - A_inf). Each DOF pair's K is
approximated by a stable, strictly proper rational function (Perez and Fossen 2008, 2009:
frequency-domain identification; re-derived here with a vector-fitting pole search), realised
as ``x_dot = Ar x + Br nu_j, mu_i = Cr x``.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from posmoor.hydro.database import HydroDatabase

Array = NDArray[np.float64]
CArray = NDArray[np.complex128]

DOF = ("surge", "sway", "heave", "roll", "pitch", "yaw")


class RadiationFitError(ValueError):
    """The database cannot be fitted (too few frequencies, no damping, bad options)."""


# -- the rational model in a real partial-fraction basis ------------------------------------
# Poles come in complex pairs p = s + j w (w > 0) or are real (w = 0). The real basis of a
# pair is phi1 = 1/(s-p) + 1/(s-p*), phi2 = j/(s-p) - j/(s-p*), which is the transfer
# function (sI - Ablk)^-1 b of Ablk = [[s, w], [-w, s]], b = [2, 0]; a real pole has
# phi = 1/(s - p), Ablk = [p], b = [1]. Real coefficients c then give a real realisation
# (Ablk, b, c), which is what the time-domain plant integrates.


def _basis(s: CArray, poles: CArray) -> CArray:
    """(ns, n) basis functions at the complex frequencies s, for poles with Im >= 0."""
    cols = []
    for p in poles:
        if p.imag == 0.0:
            cols.append(1.0 / (s - p.real))
        else:
            a, b = 1.0 / (s - p), 1.0 / (s - np.conj(p))
            cols.append(a + b)
            cols.append(1j * a - 1j * b)
    return np.stack(cols, axis=1)


def _basis_derivative_at_zero(poles: CArray) -> Array:
    """d phi / ds at s = 0 (real), per basis column."""
    out = []
    for p in poles:
        if p.imag == 0.0:
            out.append(-1.0 / p.real**2)
        else:
            a, b = -1.0 / p**2, -1.0 / np.conj(p) ** 2
            out.append((a + b).real)
            out.append((1j * a - 1j * b).real)
    return np.array(out)


def _realisation(poles: CArray, c: Array) -> tuple[Array, Array, Array]:
    """Real (A, B, C) of sum_k c_k phi_k (block-diagonal modal form)."""
    n = c.size
    A = np.zeros((n, n))
    B = np.zeros(n)
    k = 0
    for p in poles:
        if p.imag == 0.0:
            A[k, k] = p.real
            B[k] = 1.0
            k += 1
        else:
            A[k : k + 2, k : k + 2] = [[p.real, p.imag], [-p.imag, p.real]]
            B[k] = 2.0
            k += 2
    return A, B, c.copy()


def _real_stack(m: CArray) -> Array:
    return np.concatenate([m.real, m.imag], axis=0)


def _initial_poles(omega: Array, n: int) -> CArray:
    """n poles (n even: n/2 lightly damped pairs spread over the band; odd adds a real one)."""
    npair = n // 2
    beta = np.linspace(omega[0], omega[-1], npair) if npair > 1 else np.array([omega.mean()])
    poles = list(-beta / 100.0 + 1j * beta) if npair else []
    if n % 2:
        poles.append(complex(-omega.mean(), 0.0))
    return np.array(poles, dtype=complex)


def _relocate(s: CArray, f: CArray, w: Array, poles: CArray, e_term: bool) -> CArray:
    """One vector-fitting pole relocation (Gustavsen and Semlyen 1999).

    Solves sum c_k phi_k [+ s e] - f sum ct_k phi_k = f in least squares (weights w), then the
    new poles are the zeros of sigma = 1 + sum ct_k phi_k, eig(Ablk - b ct); unstable ones are
    reflected into the left half plane.
    """
    phi = _basis(s, poles)
    cols = [phi]
    if e_term:
        cols.append(s[:, None])
    cols.append(-f[:, None] * phi)
    M = np.concatenate(cols, axis=1) * w[:, None]
    rhs = f * w
    Mr, rr = _real_stack(M), _real_stack(rhs)
    scale = np.linalg.norm(Mr, axis=0)
    scale[scale == 0] = 1.0
    sol = np.linalg.lstsq(Mr / scale, rr, rcond=None)[0] / scale
    ct = sol[-phi.shape[1] :]
    A, b, _ = _realisation(poles, np.zeros(phi.shape[1]))
    z = np.linalg.eigvals(A - np.outer(b, ct))
    z = np.where(z.real > 0, -z.real + 1j * z.imag, z)
    # keep one of each conjugate pair (Im > 0) and the real ones; real parts strictly < 0
    z = z[z.imag >= -1e-12 * np.abs(z).max()]
    z = np.array([complex(v.real, 0.0) if abs(v.imag) < 1e-9 * abs(v) else v for v in z])
    z = np.where(z.real >= 0, -1e-6 * np.abs(z) - 1e-12 + 1j * z.imag, z)
    return np.sort_complex(z)


def _solve_residues(
    s: CArray,
    f: CArray,
    w: Array,
    poles: CArray,
    e_term: bool,
    passive_grid: Array | None,
    slope0: float | None,
    bound: tuple[Array, Array] | None = None,
) -> tuple[Array, float]:
    """Residues (and e) by constrained least squares with the poles fixed.

    Equalities: K(0) = 0 (no memory force at zero speed) and, when ``slope0`` is given,
    dK/ds(0) = slope0 = A(0) - A_inf (the low-frequency added mass kept by the fit).
    Inequalities: Re K(j omega_g) >= 0 on ``passive_grid`` (passivity of a diagonal term);
    ``bound = (omega_g, ub)``: |Re K(j omega_g)| <= ub (an off-diagonal term kept inside
    sqrt(B_ii B_jj), so that its 2 x 2 block of the damping matrix stays positive).
    Solved by quadprog (the QP is convex: least squares under linear constraints).
    """
    import quadprog

    phi = _basis(s, poles)
    cols = [phi] + ([s[:, None]] if e_term else [])
    M = np.concatenate(cols, axis=1) * w[:, None]
    Mr, rr = _real_stack(M), _real_stack(f * w)
    nvar = Mr.shape[1]
    scale = np.linalg.norm(Mr, axis=0)
    scale[scale == 0] = 1.0
    Ms = Mr / scale
    G = Ms.T @ Ms
    G += np.eye(nvar) * 1e-12 * np.trace(G) / nvar
    a = Ms.T @ rr
    eq = [np.concatenate([_basis(np.array([0j]), poles)[0].real, [0.0] * e_term])]
    beq = [0.0]
    if slope0 is not None:
        eq.append(np.concatenate([_basis_derivative_at_zero(poles), [1.0] * e_term]))
        beq.append(slope0)
    ineq, bineq = [], []
    if passive_grid is not None:
        pg = _basis(1j * passive_grid, poles).real  # Re of s e is 0 on the axis
        ineq = [np.concatenate([pg, np.zeros((pg.shape[0], int(e_term)))], axis=1)]
        bineq = [np.zeros(pg.shape[0])]
    if bound is not None:
        pg = _basis(1j * bound[0], poles).real
        pg = np.concatenate([pg, np.zeros((pg.shape[0], int(e_term)))], axis=1)
        ineq += [-pg, pg]
        bineq += [-bound[1], -bound[1]]
    Cm = np.concatenate([np.array(eq)] + ineq, axis=0) / scale
    bv = np.concatenate([np.array(beq)] + bineq)
    # quadprog wants C^T x >= b with the equalities first
    try:
        x = quadprog.solve_qp(G, a, Cm.T.copy(), bv, meq=len(eq))[0]
    except ValueError:
        warnings.warn(
            "radiation fit: the constraints are infeasible for these poles; "
            "fitted without the passivity bounds (checked afterwards)",
            stacklevel=3,
        )
        # infeasible or degenerate: drop the passivity rows, keep the equalities
        x = quadprog.solve_qp(G, a, Cm[: len(eq)].T.copy(), bv[: len(eq)], meq=len(eq))[0]
    x = x / scale
    return (x[:-1], float(x[-1])) if e_term else (x, 0.0)


@dataclass
class PairFit:
    """The rational fit of one DOF pair (0-based i, j; the model is used for (j, i) too).

    Attributes
    ----------
    i, j : int
        DOF indices (0-based).
    A, B, C : arrays
        Realisation: x_dot = A x + B nu_j, mu_i = C x. A (n, n) [1/s], B (n,), C (n,)
        [kg/s^2 or its rotational analogue, per unit state].
    error_A, error_B : float
        max |A_fit - A| / max |A| and max |B_fit - B| / max |B| over the fitted band.
    """

    i: int
    j: int
    A: Array
    B: Array
    C: Array
    error_A: float = 0.0
    error_B: float = 0.0

    @property
    def order(self) -> int:
        return self.B.size

    def transfer(self, omega: Array) -> CArray:
        """K(j omega) of this pair. [same units as B]"""
        s = 1j * np.asarray(omega, dtype=float)
        # modal form: K(s) = sum_k (C v_k)(v_k^-1 B) / (s - lambda_k), the poles are distinct
        lam, V = np.linalg.eig(self.A)
        r = (self.C @ V) * np.linalg.solve(V, self.B)
        return (r / (s[..., None] - lam)).sum(axis=-1)

    def impulse(self, t: Array) -> Array:
        """Retardation function k(t) = C exp(A t) B. [kg/s^2, ...]"""
        lam, V = np.linalg.eig(self.A)
        cv = self.C @ V
        vb = np.linalg.solve(V, self.B)
        return (np.exp(np.outer(np.asarray(t, dtype=float), lam)) @ (cv * vb)).real


@dataclass
class RadiationModel:
    """State-space fluid-memory model of all significant DOF pairs, with A_inf.

    Attributes
    ----------
    pairs : list of PairFit
        One per fitted pair i <= j (symmetric: used for (i, j) and (j, i)).
    added_mass_inf : (6, 6) array
        Infinite-frequency added mass the fit is made against. [kg, kg m, kg m^2]
    omega_range : (float, float)
        Frequencies the fit was made on. [rad/s]
    attrs : dict
        Provenance (A_inf source, tolerance, orders).
    """

    pairs: list[PairFit]
    added_mass_inf: Array
    omega_range: tuple[float, float]
    attrs: dict = field(default_factory=dict)

    @property
    def n_states(self) -> int:
        return sum(p.order * (1 if p.i == p.j else 2) for p in self.pairs)

    def transfer(self, omega: Array) -> CArray:
        """(nw, 6, 6) K(j omega) of the fitted model. [kg/s, kg m/s, kg m^2/s]"""
        w = np.atleast_1d(np.asarray(omega, dtype=float))
        K = np.zeros((w.size, 6, 6), dtype=complex)
        for p in self.pairs:
            k = p.transfer(w)
            K[:, p.i, p.j] = k
            K[:, p.j, p.i] = k
        return K

    def added_mass(self, omega: Array) -> Array:
        """A(omega) = A_inf + Im K(j omega) / omega of the model. [kg, kg m, kg m^2]"""
        w = np.atleast_1d(np.asarray(omega, dtype=float))
        return self.added_mass_inf + self.transfer(w).imag / w[:, None, None]

    def damping(self, omega: Array) -> Array:
        """B(omega) = Re K(j omega) of the model. [kg/s, kg m/s, kg m^2/s]"""
        return self.transfer(omega).real

    def impulse(self, t: Array) -> Array:
        """(nt, 6, 6) retardation functions k_ij(t) of the model."""
        t = np.atleast_1d(np.asarray(t, dtype=float))
        k = np.zeros((t.size, 6, 6))
        for p in self.pairs:
            h = p.impulse(t)
            k[:, p.i, p.j] = h
            k[:, p.j, p.i] = h
        return k

    def state_space(self) -> tuple[Array, Array, Array]:
        """The assembled model ``x_dot = Ar x + Br nu``, ``mu = Cr x`` (block diagonal).

        Returns
        -------
        Ar : (nx, nx) array [1/s]
        Br : (nx, 6) array
        Cr : (6, nx) array
            The radiation memory load on the rig is ``-mu`` (Cummins). [N, N m]
        """
        blocks = []
        for p in self.pairs:
            blocks.append((p.i, p.j, p))
            if p.i != p.j:
                blocks.append((p.j, p.i, p))
        nx = sum(p.order for _, _, p in blocks)
        Ar = np.zeros((nx, nx))
        Br = np.zeros((nx, 6))
        Cr = np.zeros((6, nx))
        k = 0
        for i, j, p in blocks:
            n = p.order
            Ar[k : k + n, k : k + n] = p.A
            Br[k : k + n, j] = p.B
            Cr[i, k : k + n] = p.C
            k += n
        return Ar, Br, Cr

    def sparse_state_space(self) -> tuple[Array, Array, Array, Array, NDArray, Array, NDArray]:
        """The model in the O(nx) form the compiled plant uses (the modal realisation has at
        most two entries per row of Ar, one input and one output per state).

        Returns
        -------
        diag, up, lo : (nx,) arrays
            Ar[k, k], Ar[k, k + 1], Ar[k, k - 1] (zero where out of range). [1/s]
        b : (nx,) array
            Input gain of state k.
        j_in : (nx,) int array
            DOF (0-based) whose velocity drives state k.
        c : (nx,) array
            Output gain of state k.
        i_out : (nx,) int array
            DOF (0-based) whose memory load state k feeds.

        Raises
        ------
        ValueError
            A realisation that is not in modal (block 2 x 2) form.
        """
        Ar, Br, Cr = self.state_space()
        nx = Ar.shape[0]
        diag = np.diagonal(Ar).copy()
        up = np.zeros(nx)
        lo = np.zeros(nx)
        up[:-1] = np.diagonal(Ar, 1)
        lo[1:] = np.diagonal(Ar, -1)
        rebuilt = np.diag(diag) + np.diag(up[:-1], 1) + np.diag(lo[1:], -1)
        if not np.array_equal(rebuilt, Ar) or np.any(np.count_nonzero(Br, axis=1) > 1):
            raise ValueError("radiation model is not in modal form; refit it")
        j_in = np.argmax(np.abs(Br), axis=1)
        i_out = np.argmax(np.abs(Cr), axis=0)
        return (
            diag,
            up,
            lo,
            Br[np.arange(nx), j_in].copy(),
            j_in.astype(np.int64),
            Cr[i_out, np.arange(nx)].copy(),
            i_out.astype(np.int64),
        )

    def max_real_pole(self) -> float:
        """Largest real part of the model's eigenvalues (< 0: asymptotically stable). [1/s]"""
        return max(float(np.linalg.eigvals(p.A).real.max()) for p in self.pairs)

    def passivity_margin(self, omega: Array) -> float:
        """Passivity check: min over omega of the smallest eigenvalue of the Hermitian part of
        K(j omega), made dimensionless by D H D with D = diag(1 / sqrt(max_omega Re K_ii))
        (>= 0: passive on that grid; the DOFs carry different units, so unscaled eigenvalues
        mean nothing)."""
        return hermitian_margin(self.transfer(omega))


def hermitian_margin(K: CArray) -> float:
    """min eigenvalue of D (K + K^H)/2 D over the first axis, D as in
    :meth:`RadiationModel.passivity_margin`; works on data B (real) as well."""
    K = np.asarray(K)
    H = 0.5 * (K + np.conj(np.swapaxes(K, 1, 2)))
    d = np.abs(np.diagonal(H.real, axis1=1, axis2=2)).max(axis=0)
    d = np.where(d > 0, 1.0 / np.sqrt(np.where(d > 0, d, 1.0)), 0.0)
    Hs = H * d[None, :, None] * d[None, None, :]
    return float(np.linalg.eigvalsh(Hs).min())


def fit_pair(
    omega: Array,
    K: CArray,
    order: int,
    *,
    e_term: bool = False,
    passive: bool = True,
    slope0: float | None = None,
    bound: tuple[Array, Array] | None = None,
    iterations: int = 30,
) -> tuple[CArray, Array, float]:
    """Fit K(j omega) ~ sum_k c_k phi_k(j omega) [+ j omega e] with ``order`` stable poles.

    Parameters
    ----------
    omega : (nw,) array
        [rad/s]
    K : (nw,) complex array
        Data to fit. [kg/s, ...]
    order : int
        Number of poles (states).
    e_term : bool
        Fit a term s e as well (used to estimate A_inf: K0 = B + j omega A = K + s A_inf).
    passive : bool
        Enforce Re K(j omega) >= 0 on a dense grid (diagonal terms).
    slope0 : float or None
        Enforce dK/ds at 0 (A(0) - A_inf).
    bound : (omega_g, ub) or None
        Enforce |Re K(j omega_g)| <= ub (off-diagonal terms).
    iterations : int
        Vector-fitting pole relocations.

    Returns
    -------
    poles, residues, e
    """
    scale = float(np.abs(K).max())
    f = K / scale
    s = 1j * omega
    # Weight omega_max / omega: the error in A is Im(error)/omega, and the slow modes'
    # resonances (roll, pitch near 40 s) sit where B is tiny, so low frequencies must fit
    # in relative, not absolute, terms.
    w = omega.max() / omega
    poles = _initial_poles(omega, order)
    for _ in range(iterations):
        poles = _relocate(s, f, w, poles, e_term)
    grid = None
    if passive:
        grid = passivity_grid(omega)
    sb = None if bound is None else (bound[0], bound[1] / scale)
    c, e = _solve_residues(
        s, f, w, poles, e_term, grid, None if slope0 is None else slope0 / scale, sb
    )
    return poles, c * scale, e * scale


def passivity_grid(omega: Array) -> Array:
    """Dense frequency grid on which passivity is enforced and checked. [rad/s]"""
    return np.geomspace(omega[0] / 20.0, omega[-1] * 20.0, 1500)


def estimate_added_mass_inf(db: HydroDatabase, order: int = 10) -> Array:
    """A_inf by the joint fit of K0(j omega) = B + j omega A = K_rad + j omega A_inf.

    The e term of a strictly proper rational fit plus s e is A_inf (Perez and Fossen 2009,
    "joint identification of infinite-frequency added mass and fluid-memory models").

    Returns
    -------
    (6, 6) array
        Symmetric. [kg, kg m, kg m^2]
    """
    A = 0.5 * (db.added_mass + np.swapaxes(db.added_mass, 1, 2))
    B = 0.5 * (db.damping + np.swapaxes(db.damping, 1, 2))
    out = np.zeros((6, 6))
    for i, j in _significant_pairs(A, B):
        K0 = B[:, i, j] + 1j * db.omega * A[:, i, j]
        _, _, e = fit_pair(db.omega, K0, order, e_term=True, passive=i == j)
        out[i, j] = out[j, i] = e
    return out


def _significant_pairs(A: Array, B: Array, rel: float = 1e-3) -> list[tuple[int, int]]:
    """DOF pairs i <= j whose damping or added-mass variation is not negligible."""
    bd = np.abs(np.diagonal(B, axis1=1, axis2=2)).max(axis=0)
    ad = np.ptp(np.diagonal(A, axis1=1, axis2=2), axis=0)
    pairs = []
    for i in range(6):
        for j in range(i, 6):
            bij = np.abs(B[:, i, j]).max()
            aij = np.ptp(A[:, i, j])
            if bij > rel * np.sqrt(bd[i] * bd[j]) or aij > rel * np.sqrt(ad[i] * ad[j]):
                pairs.append((i, j))
    return pairs


def fit_radiation(
    db: HydroDatabase,
    *,
    tol: float = 0.02,
    max_order: int = 20,
    added_mass_inf: Array | None = None,
    omega_max: float | None = None,
    densify: int = 1,
) -> RadiationModel:
    """Identify the state-space fluid-memory model of every significant DOF pair.

    For each pair, K(j omega) = B + j omega (A - A_inf) is fitted with 2, 4, ... poles until
    both max |B_fit - B| <= tol max |B| and max |A_fit - A| <= tol max |A| on the database's
    frequencies (order selection); poles are stable by construction (reflected into the left
    half plane), K(0) = 0, the low-frequency added mass A(0) is kept when the database has it,
    and diagonal terms are constrained to Re K >= 0 on a dense grid (passivity).

    Parameters
    ----------
    db : HydroDatabase
    tol : float
        Relative tolerance of the order selection (0 < tol < 1).
    max_order : int
        Largest number of states per pair.
    added_mass_inf : (6, 6) array or None
        A_inf to fit against; default the database's (WAMIT PER = 0), else estimated by
        :func:`estimate_added_mass_inf`.
    omega_max : float or None
        Fit only frequencies up to this value. [rad/s]
    densify : int
        Points per interval of the tabulated frequencies (A and B by PCHIP in between).

    Returns
    -------
    RadiationModel

    Raises
    ------
    RadiationFitError
        Fewer than 6 frequencies, tol outside (0, 1), max_order < 2.
    """
    if not 0.0 < tol < 1.0:
        raise RadiationFitError(f"tol = {tol!r}; allowed: 0 < tol < 1")
    if densify < 1:
        raise RadiationFitError(f"densify = {densify!r}; allowed: >= 1")
    if max_order < 2:
        raise RadiationFitError(f"max_order = {max_order!r}; allowed: >= 2")
    sel = np.ones(db.omega.size, bool) if omega_max is None else db.omega <= omega_max
    omega = db.omega[sel]
    if omega.size < 6:
        raise RadiationFitError(
            f"{omega.size} frequencies in the fit band; at least 6 are needed (omega_max = "
            f"{omega_max!r} rad/s, database {db.omega[0]:.4g}..{db.omega[-1]:.4g} rad/s)"
        )
    # Fit (and judge the fit) on the tabulated frequencies plus `densify` - 1 points inside
    # each interval (shape-preserving cubic, PCHIP): a fit that only meets the data points
    # can put resonant bumps between them.
    omega = np.concatenate(
        [np.linspace(a, b, densify + 1)[:-1] for a, b in zip(omega[:-1], omega[1:], strict=True)]
        + [omega[-1:]]
    )
    from scipy.interpolate import PchipInterpolator

    A = PchipInterpolator(db.omega, db.added_mass, axis=0)(omega)
    B = PchipInterpolator(db.omega, db.damping, axis=0)(omega)
    A = 0.5 * (A + np.swapaxes(A, 1, 2))
    B = 0.5 * (B + np.swapaxes(B, 1, 2))
    attrs: dict = {"tol": tol, "max_order": max_order, "densify": densify}
    if added_mass_inf is not None:
        ainf = np.asarray(added_mass_inf, dtype=float)
        attrs["added_mass_inf_source"] = "given"
    elif db.added_mass_inf is not None:
        ainf = 0.5 * (db.added_mass_inf + db.added_mass_inf.T)
        attrs["added_mass_inf_source"] = "database"
    else:
        ainf = estimate_added_mass_inf(db)
        attrs["added_mass_inf_source"] = "estimated (joint fit of B + j omega A)"
    a0 = None
    if db.added_mass_zero is not None:
        a0 = 0.5 * (db.added_mass_zero + db.added_mass_zero.T)
    fits: dict[tuple[int, int], PairFit] = {}
    grid = passivity_grid(omega)
    # diagonal terms first: the off-diagonal ones are bounded by them
    for i, j in sorted(_significant_pairs(A, B), key=lambda ij: ij[0] != ij[1]):
        K = B[:, i, j] + 1j * omega * (A[:, i, j] - ainf[i, j])
        slope = None if a0 is None else float(a0[i, j] - ainf[i, j])
        bound = None
        if i != j:
            bii = fits[i, i].transfer(grid).real if (i, i) in fits else 0.0 * grid
            bjj = fits[j, j].transfer(grid).real if (j, j) in fits else 0.0 * grid
            # a small slack keeps the QP feasible where all terms vanish like omega^2
            ub = np.sqrt(np.clip(bii * bjj, 0.0, None))
            bound = (grid, ub + 1e-6 * ub.max())
            slope = None
        best = None
        for n in range(2, max_order + 1, 2):
            poles, c, _ = fit_pair(omega, K, n, passive=i == j, slope0=slope, bound=bound)
            Ab, Bb, Cb = _realisation(poles, c)
            pf = PairFit(i, j, Ab, Bb, Cb)
            Kf = pf.transfer(omega)
            pf.error_B = float(np.abs(Kf.real - B[:, i, j]).max() / np.abs(B[:, i, j]).max())
            Af = ainf[i, j] + Kf.imag / omega
            pf.error_A = float(np.abs(Af - A[:, i, j]).max() / np.abs(A[:, i, j]).max())
            if best is None or max(pf.error_A, pf.error_B) < max(best.error_A, best.error_B):
                best = pf
            if pf.error_A <= tol and pf.error_B <= tol:
                best = pf
                break
        fits[i, j] = best
    pairs = [fits[k] for k in sorted(fits)]
    attrs["orders"] = ", ".join(f"{DOF[p.i]}-{DOF[p.j]}:{p.order}" for p in pairs)
    return RadiationModel(pairs, ainf, (float(omega[0]), float(omega[-1])), attrs)


def retardation_from_damping(db: HydroDatabase, t: Array, n_fine: int = 4000) -> Array:
    """k(t) = (2/pi) int_0^omega_max B(omega) cos(omega t) d omega (Ogilvie 1964).

    B is taken linear between the tabulated frequencies and from B(0) = 0 to the first; the
    integral is truncated at the last frequency (no tail). Used to check a fit.

    Returns
    -------
    (nt, 6, 6) array
    """
    t = np.atleast_1d(np.asarray(t, dtype=float))
    w = np.linspace(0.0, db.omega[-1], n_fine)
    B = db.damping_at(w)
    B = 0.5 * (B + np.swapaxes(B, 1, 2))
    c = np.cos(np.outer(t, w))  # (nt, nw)
    wt = np.full(w.size, w[1] - w[0])
    wt[[0, -1]] *= 0.5
    return (2.0 / np.pi) * np.einsum("tw,w,wij->tij", c, wt, B)


# -- NetCDF storage -------------------------------------------------------------------------


def to_variables(model: RadiationModel) -> dict:
    """xarray variables of the model (``radiation_*``, padded to the largest order)."""
    npair = len(model.pairs)
    nmax = max(p.order for p in model.pairs)
    Ap = np.zeros((npair, nmax, nmax))
    Bp = np.zeros((npair, nmax))
    Cp = np.zeros((npair, nmax))
    for k, p in enumerate(model.pairs):
        n = p.order
        Ap[k, :n, :n], Bp[k, :n], Cp[k, :n] = p.A, p.B, p.C
    d = ("radiation_pair",)
    return {
        "radiation_A": (d + ("radiation_state", "radiation_state_j"), Ap, {"units": "1/s"}),
        "radiation_B": (d + ("radiation_state",), Bp, {}),
        "radiation_C": (d + ("radiation_state",), Cp, {"units": "SI (K per unit state)"}),
        "radiation_order": (d, np.array([p.order for p in model.pairs]), {}),
        "radiation_i": (
            d,
            np.array([p.i + 1 for p in model.pairs]),
            {"long_name": "DOF i, 1-based"},
        ),
        "radiation_j": (
            d,
            np.array([p.j + 1 for p in model.pairs]),
            {"long_name": "DOF j, 1-based"},
        ),
        "radiation_error_A": (d, np.array([p.error_A for p in model.pairs]), {}),
        "radiation_error_B": (d, np.array([p.error_B for p in model.pairs]), {}),
        "radiation_added_mass_inf": (
            ("dof_i", "dof_j"),
            model.added_mass_inf,
            {"units": "SI (kg, kg m, kg m2)"},
        ),
    }


def from_dataset(ds) -> RadiationModel | None:
    """The model stored by :func:`to_variables`, or None."""
    if "radiation_A" not in ds:
        return None
    pairs = []
    for k in range(ds.sizes["radiation_pair"]):
        n = int(ds["radiation_order"].values[k])
        pairs.append(
            PairFit(
                int(ds["radiation_i"].values[k]) - 1,
                int(ds["radiation_j"].values[k]) - 1,
                ds["radiation_A"].values[k, :n, :n].copy(),
                ds["radiation_B"].values[k, :n].copy(),
                ds["radiation_C"].values[k, :n].copy(),
                float(ds["radiation_error_A"].values[k]),
                float(ds["radiation_error_B"].values[k]),
            )
        )
    a = ds.attrs
    rng = (float(a.get("radiation_omega_min", 0.0)), float(a.get("radiation_omega_max", 0.0)))
    attrs = {
        k[len("radiation_attr_") :]: v for k, v in a.items() if k.startswith("radiation_attr_")
    }
    return RadiationModel(pairs, ds["radiation_added_mass_inf"].values.copy(), rng, attrs)
