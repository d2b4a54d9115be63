"""Sea-state estimation from the rig's wave-frequency motions (the wave-buoy analogy) and
from a wave radar's elevation record.

Method (Nielsen 2006, parametric form of Tannuri, Sparano, Simos and Da Cruz 2003,
re-derived). For linear wave-frequency motions y_i of a rig in a sea with directional
spectrum ``E(omega, theta) = S(omega) D(theta)``, the one-sided cross-spectra of the motions
are ``Phi_ij(omega) = int conj(H_i(omega, beta)) H_j(omega, beta) E(omega, theta) dtheta``
with ``beta = theta - psi`` the relative heading and H the motion transfer function (RAO).
With a JONSWAP ``S = Hs^2 S_1(omega; Tp, gamma)`` and a long-crested or cos-2s ``D``
around a mean direction, ``Phi = Hs^2 G(Tp, theta_m)``: for given (Tp, theta_m) the best Hs^2
is the linear least-squares solution, so the search runs over two parameters (a grid, then
Nelder-Mead). Each DOF is normalised by its measured band energy so that heave (m) and roll
and pitch (rad) weigh alike; the complex cross-spectra (co- and quadrature) resolve the
direction's sign, which auto-spectra alone leave ambiguous.

Latency: an estimate at time t uses the motions of ``[t - window, t]`` (Welch cross-spectra
with Hann segments). For a slowly changing sea it describes the sea at ``t - window/2``, and
it is refreshed every ``update_interval``, so its age is between window/2 and
window/2 + update_interval; a step change shows fully one window later.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from scipy.optimize import minimize_scalar
from scipy.signal import welch

from posmoor.constants import DOF_NAMES
from posmoor.environment.spectra import dnv_gamma, jonswap
from posmoor.environment.waves import cos2s_pdf
from posmoor.supervision import _kernels as K
from posmoor.supervision.config import SeaStateConfig

Array = NDArray[np.float64]
CArray = NDArray[np.complex128]


@dataclass
class RaoTable:
    """Motion transfer functions of the rig on a frequency and relative-heading grid.

    Attributes
    ----------
    omega : (nw,) array
        [rad/s]
    heading : (nb,) array
        Relative propagation heading, increasing in [0, 2 pi) (conventions.md). [rad]
    H : (nw, nb, 6) complex array
        Motion per unit wave amplitude at CO: ``eta_i = Re{a H_i exp(i (omega t + eps))}`` for
        the elevation ``a cos(omega t + eps)`` at CO. [m/m, rad/m]
    """

    omega: Array
    heading: Array
    H: CArray

    def at(self, omega: Array, heading: float) -> CArray:
        """H interpolated (linear, real and imaginary parts) at omega and one heading."""
        h = self.heading
        b = float(np.mod(heading, 2.0 * np.pi))
        hh = np.concatenate([h, [h[0] + 2.0 * np.pi]])
        Hh = np.concatenate([self.H, self.H[:, :1]], axis=1)
        j1 = int(np.clip(np.searchsorted(hh, b, side="right"), 1, hh.size - 1))
        w = (b - hh[j1 - 1]) / (hh[j1] - hh[j1 - 1])
        Hb = (1.0 - w) * Hh[:, j1 - 1] + w * Hh[:, j1]
        re = np.stack([np.interp(omega, self.omega, Hb[:, i].real) for i in range(6)], axis=-1)
        im = np.stack([np.interp(omega, self.omega, Hb[:, i].imag) for i in range(6)], axis=-1)
        return re + 1j * im


def motion_rao(
    vessel,
    db,
    omega: Array | None = None,
    stiffness: Array | None = None,
    frequency_dependent: bool = False,
) -> RaoTable:
    """Linear frequency-domain motion RAOs of the moored rig (Faltinsen 1990 eq. 3.1-3.2).

    ``H(omega, beta) = [-omega^2 (M_RB + A) + i omega (B + D_L) + G + K]^-1 X(omega, beta)``.

    Parameters
    ----------
    vessel : posmoor.vessel.model.Vessel
        M_RB, M_A, D_L, G about CO.
    db : posmoor.hydro.HydroDatabase
        Excitation X per unit amplitude (and A(omega), B(omega)).
    omega : (nw,) array, optional
        Frequencies; default the database's. [rad/s]
    stiffness : (6, 6) array, optional
        Mooring stiffness at the working point (linearised catenaries). [N/m, N, N m]
    frequency_dependent : bool, optional
        False (default): the constant added mass and linear damping of posmoor's process plant
        (so the RAOs are those of the simulated rig); True: A(omega) and B(omega) + D_L.

    Returns
    -------
    RaoTable
    """
    w = np.asarray(db.omega if omega is None else omega, dtype=float)
    K = np.zeros((6, 6)) if stiffness is None else np.asarray(stiffness, dtype=float)
    H = np.empty((w.size, db.heading.size, 6), dtype=complex)
    for i, wi in enumerate(w):
        if frequency_dependent:
            A = db.added_mass_at(wi)
            B = db.damping_at(wi) + vessel.D_L
        else:
            A, B = vessel.M_A, vessel.D_L
        Z = -(wi**2) * (vessel.M_RB + A) + 1j * wi * B + vessel.G + K
        X = db.excitation_at(np.full(db.heading.size, wi), db.heading)  # (nb, 6)
        H[i] = np.linalg.solve(Z, X.T).T
    return RaoTable(omega=w, heading=np.asarray(db.heading, dtype=float), H=H)


def linear_response(
    rao: RaoTable, waves, psi: float, t: Array, dofs: tuple[int, ...] = (2, 3, 4)
) -> Array:
    """Wave-frequency motions by linear superposition of the wave components.

    ``y_i(t) = sum_k a_k Re{H_i(omega_k, theta_k - psi) exp(i (omega_k t + eps_k))}`` at CO.

    Parameters
    ----------
    rao : RaoTable
    waves : posmoor.environment.waves.WaveComponents
    psi : float
        Rig heading. [rad]
    t : (N,) array
        [s]
    dofs : tuple of int
        DOF indices to return (0-based, surge..yaw).

    Returns
    -------
    (N, len(dofs)) array
        [m, rad]
    """
    t = np.asarray(t, dtype=float)
    out = np.zeros((t.size, len(dofs)))
    for k in range(waves.n):
        Hk = rao.at(np.array([waves.omega[k]]), waves.direction[k] - psi)[0]
        ph = np.exp(1j * (waves.omega[k] * t + waves.phase[k]))
        for c, d in enumerate(dofs):
            out[:, c] += waves.amplitude[k] * (Hk[d] * ph).real
    return out


def elevation_spectrum(
    zeta: Array, sample_time: float, segment: float, omega_min: float
) -> tuple[Array, Array, float]:
    """Welch spectrum of a wave elevation record and its Hm0 = 4 sqrt(m0).

    Returns
    -------
    omega : array
        [rad/s]
    S : array
        One-sided spectral density per rad/s. [m^2 s/rad]
    hm0 : float
        From the bins above omega_min. [m]
    """
    f, p = welch(zeta, fs=1.0 / sample_time, nperseg=int(round(segment / sample_time)))
    w = 2.0 * np.pi * f
    S = p / (2.0 * np.pi)
    band = w >= omega_min
    m0 = float(np.sum(S[band]) * (w[1] - w[0]))
    return w, S, 4.0 * math.sqrt(max(m0, 0.0))


class SeaStateEstimator:
    """Windowed sea-state estimator: Hs, Tp and mean direction from motions (and radar).

    Feed one sample per ``sample_time`` with :meth:`step`; every ``update_interval`` once the
    window is full it re-estimates (see the module docstring for the method and latency).

    Parameters
    ----------
    config : SeaStateConfig
    rao : RaoTable
        The rig's motion RAOs (:func:`motion_rao`).

    Attributes
    ----------
    estimate : (4,) array
        [Hs [m], Tp [s], mean going-to direction clockwise from North [rad], fit residual
        (0 perfect, 1 nothing explained) [-]]; NaN until the first full window.
    t_estimate : float
        Time of the last estimate. [s]
    """

    #: mutable state (restored in place by run --resume)
    STATE = ("buf", "psi", "zeta", "count", "estimate", "t_estimate")

    def __init__(self, config: SeaStateConfig, rao: RaoTable):
        self.config = c = config
        self.rao = rao
        self.dofs = tuple(DOF_NAMES.index(d) for d in c.dofs)
        self.nbuf = int(round(c.window / c.sample_time))
        self.nseg = int(round(c.segment / c.sample_time))
        self.buf = np.zeros((self.nbuf, len(self.dofs)))
        self.psi = np.zeros(self.nbuf)
        self.zeta = np.full(self.nbuf, np.nan)
        self.count = 0
        self.estimate = np.full(4, np.nan)
        self.t_estimate = -math.inf
        # Welch bins in the band and the RAOs there on a direction grid
        f = np.fft.rfftfreq(self.nseg, d=c.sample_time)
        w = 2.0 * np.pi * f
        self.band = (w >= c.omega_min) & (w <= c.omega_max)
        self.omega = w[self.band]
        self._hann = np.hanning(self.nseg + 1)[:-1]
        tt = np.column_stack([np.ones(self.nseg), np.arange(self.nseg, dtype=float)])
        self._detrend = tt @ np.linalg.pinv(tt)  # projection on a straight line
        # one-sided density per rad/s: 2 / (fs sum w^2) per Hz, divided by 2 pi (the band
        # never holds the zero or Nyquist bin, which would not be doubled)
        self._psd_scale = 2.0 * c.sample_time / np.sum(self._hann**2) / (2.0 * np.pi)
        nb = int(round(360.0 / c.heading_step_deg))
        self.beta_grid = np.arange(nb) * 2.0 * np.pi / nb
        # The expected Welch estimate is the true cross-spectrum seen through the Hann
        # window's spectral kernel |W(d omega)|^2 (Bendat and Piersol 2010, sec. 11.5); the RAOs
        # of a rig change fast near resonances, so the model is smoothed the same way (else
        # the fitted Tp is biased low by ~2 % and Hs high by ~6 %).
        dw = 2.0 * np.pi / (self.nseg * c.sample_time)
        d = np.linspace(-3.0, 3.0, 25) * dw
        hann = np.hanning(self.nseg + 1)[:-1]
        n = np.arange(self.nseg) * c.sample_time
        K = np.abs(np.exp(-1j * np.outer(d, n)) @ hann) ** 2
        self._K = K / K.sum()
        self._wf = np.maximum(self.omega[:, None] + d[None, :], 1e-3)  # (nf, nm)
        Hg = np.stack([rao.at(self._wf.ravel(), b)[:, self.dofs] for b in self.beta_grid])
        Hg = Hg.reshape(nb, *self._wf.shape, len(self.dofs))
        C = np.conj(Hg)[..., :, None] * Hg[..., None, :]  # (nb, nf, nm, nd, nd)
        if c.spreading_s is not None:
            # circular convolution of the long-crested kernel with cos-2s, on the same grid
            dth = self.beta_grid[1] - self.beta_grid[0]
            wts = cos2s_pdf(self.beta_grid, c.spreading_s) * dth
            wts /= wts.sum()
            Cs = np.zeros_like(C)
            for j, wj in enumerate(wts):
                if wj > 1e-6:
                    Cs += wj * np.roll(C, -j, axis=0)
            C = Cs
        self._Cf = C
        self._C = np.einsum("m,bfmij->bfij", self._K, C)  # smoothed RAO products
        self._pack_tables()

    def _pack_tables(self) -> None:
        """The compiled fit's tables (``_kernels.seastate_misfit_packed``): the RAO products
        packed as Hermitian (the real diagonal, then the real and imaginary parts of each
        upper pair i < j, counted twice), and the distinct frequencies of the smoothing grid
        (the offsets are quarter bins, so neighbouring bins share most of them: 185 of 1025
        with the default segment)."""
        nd = len(self.dofs)
        self._pairs = [(i, j) for i in range(nd) for j in range(i + 1, nd)]
        self._mult = np.array([1.0] * nd + [2.0] * (2 * len(self._pairs)))
        self._Cp = np.ascontiguousarray(self._pack(self._Cf))
        dw = 2.0 * np.pi / (self.nseg * self.config.sample_time)
        pos = np.rint(self._wf / (0.25 * dw)).astype(np.int64)
        _, first, inv = np.unique(pos, return_index=True, return_inverse=True)
        wu = self._wf.ravel()[first]
        inv = inv.reshape(self._wf.shape)
        if np.max(np.abs(wu[inv] - self._wf)) > 1e-12 * float(np.max(self._wf)):
            wu, inv = self._wf.ravel().copy(), np.arange(self._wf.size).reshape(self._wf.shape)
        self._wu = np.ascontiguousarray(wu)
        self._inv = np.ascontiguousarray(inv, dtype=np.int64)
        self._Kw = np.ascontiguousarray(self._K)
        # the coarse grid's Tp values and unit spectra at the bin centres (gamma 3.3 or the
        # fixed one), the same for every window
        c = self.config
        gamma0 = 3.3 if c.gamma is None else c.gamma
        tps = np.arange(c.tp_min, c.tp_max + 1e-9, 0.5)
        S = np.stack([jonswap(self.omega, 1.0, tp, gamma0) for tp in tps])  # (ntp, nf)
        self._coarse = (tps, S)

    def _pack(self, A: CArray) -> Array:
        """Hermitian (..., nd, nd) -> real (..., nd + 2 n_pairs): the diagonal's real part,
        then the real and imaginary parts of each upper entry (i < j) in ``_pairs`` order."""
        nd = len(self.dofs)
        out = np.empty((*A.shape[:-2], nd + 2 * len(self._pairs)))
        for i in range(nd):
            out[..., i] = A[..., i, i].real
        for k, (i, j) in enumerate(self._pairs):
            out[..., nd + 2 * k] = A[..., i, j].real
            out[..., nd + 2 * k + 1] = A[..., i, j].imag
        return out

    def _kernel_fine(self, beta: float) -> CArray:
        """conj(H_i) H_j at a relative mean heading, fine grid. (nf, nm, nd, nd)"""
        nb = self.beta_grid.size
        x = np.mod(beta, 2.0 * np.pi) / (2.0 * np.pi) * nb
        j0 = int(math.floor(x)) % nb
        w = x - math.floor(x)
        return (1.0 - w) * self._Cf[j0] + w * self._Cf[(j0 + 1) % nb]

    def _kernel(self, beta: float) -> CArray:
        """Window-smoothed conj(H_i) H_j at a relative mean heading. (nf, nd, nd)"""
        nb = self.beta_grid.size
        x = np.mod(beta, 2.0 * np.pi) / (2.0 * np.pi) * nb
        j0 = int(math.floor(x)) % nb
        w = x - math.floor(x)
        return (1.0 - w) * self._C[j0] + w * self._C[(j0 + 1) % nb]

    def _model(self, tp: float, gamma: float, beta: float | None = None) -> CArray:
        """Expected Welch cross-spectra per unit Hs^2: (nf, nd, nd), or (nb, nf, nd, nd) on
        the direction grid when beta is None."""
        S1 = self._K * jonswap(self._wf, 1.0, tp, gamma)  # (nf, nm)
        if beta is None:
            return np.einsum("fm,bfmij->bfij", S1, self._Cf)
        return np.einsum("fm,fmij->fij", S1, self._kernel_fine(beta))

    def measured_cross_spectra(self, y: Array) -> CArray:
        """Welch cross-spectra of the motions in the band, per rad/s. (nf, nd, nd)

        Hann segments of ``segment`` with 50 % overlap, each detrended linearly; one-sided,
        ``P_ij = conj(Y_i) Y_j`` averaged (the convention of ``scipy.signal.csd``, which the
        tests check it against). Written out because csd would run once per DOF pair with
        its own per-segment least-squares detrend, ten times slower.
        """
        n = self.nseg
        x = np.asarray(y, dtype=float)
        starts = np.arange(0, x.shape[0] - n + 1, n // 2)
        seg = np.stack([x[s0 : s0 + n] for s0 in starts])  # (ns, n, nd)
        seg = seg - self._detrend @ seg  # remove each segment's least-squares line
        X = np.fft.rfft(seg * self._hann[None, :, None], axis=1)[:, self.band]  # (ns, nf, nd)
        P = np.einsum("sfi,sfj->fij", np.conj(X), X) / starts.size
        return P * self._psd_scale

    def fit(self, P: CArray, spectrum: Array | None = None) -> tuple[float, float, float, float]:
        """Fit (Hs, Tp, relative mean heading) to measured cross-spectra.

        Parameters
        ----------
        P : (nf, nd, nd) complex array
            :meth:`measured_cross_spectra`.
        spectrum : (nf,) array, optional
            A measured wave spectrum on the same bins (wave radar): then only the heading is
            fitted and Hs, Tp are the radar's.

        Returns
        -------
        hs [m], tp [s], beta [rad], residual [-]
        """
        c = self.config
        scale = 1.0 / np.sqrt(np.maximum(np.einsum("fii->i", P).real, 1e-300))
        Wm = scale[:, None] * scale[None, :]
        Pw = P * Wm
        norm = float(np.sum(np.abs(Pw) ** 2))

        def solve(G: CArray) -> tuple[float, float]:
            G = G * Wm
            gg = float(np.sum(np.abs(G) ** 2))
            a = max(float(np.sum((np.conj(G) * Pw).real)) / gg, 0.0) if gg > 0 else 0.0
            return a, float(np.sum(np.abs(Pw - a * G) ** 2)) / norm

        if spectrum is not None:
            Sm = spectrum[:, None, None]
            res = [solve(Sm * self._C[j])[1] for j in range(self.beta_grid.size)]
            j = int(np.argmin(res))
            r = minimize_scalar(
                lambda b: solve(Sm * self._kernel(b))[1],
                bounds=(self.beta_grid[j] - 0.1, self.beta_grid[j] + 0.1),
                method="bounded",
            )
            return math.nan, math.nan, float(np.mod(r.x, 2.0 * np.pi)), float(r.fun)

        tps, S = self._coarse
        # coarse search: spectrum at the bin centres times the smoothed RAO products (the
        # window-consistent model is used in the refinement below). With G = S_f C_bfij W_ij
        # (S real), |G|^2 and Re<G, P W> are the spectrum's square and itself against two
        # (nb, nf) tables: two matrix products for the whole (Tp, heading) grid
        CW = self._C * Wm
        cw2 = np.sum(CW.real**2 + CW.imag**2, axis=(2, 3))  # (nb, nf)
        cp = np.sum(CW.real * Pw.real + CW.imag * Pw.imag, axis=(2, 3))
        gg = (S * S) @ cw2.T
        gp = S @ cp.T
        a = np.maximum(gp / gg, 0.0)
        J = (norm - 2.0 * a * gp + a * a * gg) / norm
        it, ib = np.unravel_index(int(np.argmin(J)), J.shape)
        hs_g = math.sqrt(a[it, ib])
        x0 = [tps[it], self.beta_grid[ib]]

        # the compiled search's inputs (packed Hermitian, see _pack_tables)
        Pp = np.ascontiguousarray(self._pack(Pw))
        # (a real weight scales both parts of a complex entry)
        Wp = np.ascontiguousarray(self._pack(Wm * (1.0 + 1.0j)))
        gamma_fix = math.nan if c.gamma is None else float(c.gamma)

        # gamma follows the estimate (DNV default from Hs and Tp): a fixed-point iteration
        # on Hs around the two-parameter search, to 0.1 %. The misfit valley along Hs-Tp is
        # flat (the rig sees mostly the spectrum's low-frequency flank): stopping at 0.5 %
        # left Hs 3 % low, a fixed three passes 2 % high (20 seeds; converged: +0.3 %).
        # The plain iteration oscillates about the fixed point (ratio about -0.4), so from
        # the second pass on the next Hs for gamma is the secant root of F(hs) - hs: the
        # same fixed point in three or four passes instead of up to eight (issue 13
        # benchmark: each pass is a Nelder-Mead search of ~45 compiled misfit evaluations).
        # The first pass starts from the grid's best point with a simplex of one grid step;
        # later passes start from the last optimum, which moves with gamma only, with a
        # simplex a fifth that size.
        d_tp, d_beta = 0.5, 0.1
        prev: tuple[float, float] | None = None
        for _ in range(1 if c.gamma is not None else 8):
            hs_in = hs_g
            sim0 = np.array([x0, [x0[0] + d_tp, x0[1]], [x0[0], x0[1] + d_beta]], dtype=float)
            x0 = self._search(sim0, hs_in, gamma_fix, Wp, Pp, norm)
            d_tp, d_beta = 0.1, 0.02
            g = c.gamma if c.gamma is not None else dnv_gamma(max(hs_in, 0.1), x0[0])
            a_best, resid = self._solve_at(x0[0], g, x0[1], Wp, Pp, norm)
            hs_out = math.sqrt(a_best)
            res_fp = hs_out - hs_in
            if abs(res_fp) <= 0.001 * hs_out:
                break
            hs_g = hs_out
            if prev is not None and res_fp != prev[1]:
                h_sec = hs_in - res_fp * (hs_in - prev[0]) / (res_fp - prev[1])
                if 0.5 * hs_out <= h_sec <= 2.0 * hs_out:  # else the plain step
                    hs_g = h_sec
            prev = (hs_in, res_fp)
        tp, beta = x0
        return math.sqrt(a_best), tp, float(np.mod(beta, 2.0 * np.pi)), resid

    def _search(
        self, sim0: Array, hs_g: float, gamma_fix: float, Wp: Array, Pp: Array, norm: float
    ) -> list[float]:
        """One Nelder-Mead search of (Tp, relative heading) from the simplex ``sim0`` (3, 2),
        gamma fixed (``gamma_fix``) or DNV's from ``hs_g``: the compiled
        ``_kernels.seastate_nelder_mead``, SciPy's method with ``xatol`` 0.01 and ``fatol``
        1e-8. Returns [Tp [s], beta [rad]]."""
        c = self.config
        out = np.empty(4)
        K.seastate_nelder_mead(
            sim0, float(hs_g), gamma_fix, float(c.tp_min), float(c.tp_max), 0.01, 1e-8, 400,
            self._wu, self._inv, self._Kw, self._Cp, Wp, Pp, self._mult, float(norm), out,
        )  # fmt: skip
        return [float(out[0]), float(out[1])]

    def _solve_at(
        self, tp: float, gamma: float, beta: float, Wp: Array, Pp: Array, norm: float
    ) -> tuple[float, float]:
        """Best Hs^2 [m^2] and relative misfit [-] of the window-consistent model at (Tp,
        gamma, beta) (compiled, packed)."""
        S = np.empty(self._wu.size)
        G = np.empty(Pp.shape)
        a, r = K.seastate_misfit_packed(
            float(tp), float(gamma), float(beta), self._wu, self._inv, self._Kw, self._Cp,
            Wp, Pp, self._mult, float(norm), S, G,
        )  # fmt: skip
        return float(a), float(r)

    def estimate_window(self, y: Array, psi: Array, zeta: Array | None = None) -> Array:
        """Estimate from one window of records (no state used).

        Parameters
        ----------
        y : (N, len(dofs)) array
            Motions in ``config.dofs`` order. [m, rad]
        psi : (N,) array
            Rig heading. [rad]
        zeta : (N,) array, optional
            Wave radar elevation at CO (positive up). [m]

        Returns
        -------
        (4,) array
            Hs [m], Tp [s], going-to direction clockwise from North [rad], residual [-].
        """
        c = self.config
        psi_m = math.atan2(float(np.mean(np.sin(psi))), float(np.mean(np.cos(psi))))
        P = self.measured_cross_spectra(np.asarray(y, dtype=float))
        if zeta is not None and np.all(np.isfinite(zeta)):
            w, S, hs = elevation_spectrum(zeta, c.sample_time, c.segment, c.omega_min)
            Sb = S[self.band]
            # Tp: the JONSWAP peak that fits the radar spectrum best (finer than one bin)
            tp = minimize_scalar(
                lambda tp: float(np.sum((Sb - jonswap(self.omega, hs, tp, c.gamma)) ** 2)),
                bounds=(c.tp_min, c.tp_max),
                method="bounded",
            ).x
            _, _, beta, resid = self.fit(P, spectrum=Sb)
            return np.array([hs, float(tp), np.mod(beta + psi_m, 2.0 * np.pi), resid])
        hs, tp, beta, resid = self.fit(P)
        return np.array([hs, tp, np.mod(beta + psi_m, 2.0 * np.pi), resid])

    def step(self, t: float, motions: Array, psi: float, zeta: float = math.nan) -> Array:
        """Add one sample (every ``sample_time``) and re-estimate when due.

        Parameters
        ----------
        t : float
            [s]
        motions : (6,) array
            Measured eta (only ``config.dofs`` are used). [m, rad]
        psi : float
            Measured heading. [rad]
        zeta : float, optional
            Wave radar elevation (NaN: no radar). [m]

        Returns
        -------
        (4,) array
            :attr:`estimate`.
        """
        i = self.count % self.nbuf
        row = self.buf[i]
        for c, d in enumerate(self.dofs):  # element by element: a few DOFs, once a second
            row[c] = motions[d]
        self.psi[i] = psi
        self.zeta[i] = zeta
        self.count += 1
        return self.update_if_due(t)

    def update_if_due(self, t: float) -> Array:
        """Re-estimate from the window when it is full and ``update_interval`` has passed
        since the last estimate (after a sample was added at ``t`` [s]); the estimate."""
        if self.count >= self.nbuf and t - self.t_estimate >= self.config.update_interval - 1e-9:
            order = np.roll(np.arange(self.nbuf), -(self.count % self.nbuf))
            z = self.zeta[order]
            self.estimate = self.estimate_window(
                self.buf[order], self.psi[order], z if np.all(np.isfinite(z)) else None
            )
            self.t_estimate = t
        return self.estimate


# -- as a block -------------------------------------------------------------------------------


class SeaStateBlock:
    """The sea-state estimator as a declared-signal block (issue 13).

    Reads the measured ``y_position`` (6,) [m, rad] of the position reference (DGNSS + MRU:
    heave, roll and pitch, and the heading) every ``config.sample_time`` (the last fix when
    the present sample has none) and writes ``hs`` [m], ``tp`` [s], ``wave_direction`` [rad,
    going-to, clockwise from North] and ``seastate_fit_residual`` [-], NaN until the first full
    window (a supervisor rule on them keeps its state until then). The rig's RAOs come from
    :func:`motion_rao` with the vessel, its hydrodynamic database and the linearised mooring
    stiffness, built once with the block. Method and latency: the module docstring. No wave
    radar: the plant's wave elevation is not a bus signal (a radar sensor block is future
    work), so the estimate uses the motions only.

    Parameters
    ----------
    config : SeaStateConfig
    rao : RaoTable
    """

    name = "sea_state_estimator"
    STATE = ("est", "_last")

    def __init__(self, config: SeaStateConfig, rao: RaoTable):
        from posmoor.signals import U_POS6, Port, Signal

        self.config = config
        self.rao = rao
        self.sample_time = float(config.sample_time)
        self.est = SeaStateEstimator(config, rao)
        self._last = np.full(6, np.nan)
        self._used = tuple(sorted({*self.est.dofs, 5}))  # the DOFs fitted and the heading
        self._used_idx = np.array(self._used, dtype=np.int64)
        self._dof_idx = np.array(self.est.dofs, dtype=np.int64)
        self.inputs = {"y_position": Port((6,), U_POS6)}
        # the wave radar's estimate (detection.sea_state_radar), when the run has one
        self.radar = False
        for k, u in (("hs_radar", "m"), ("tp_radar", "s"), ("wave_direction_radar", "rad")):
            self.inputs[k] = Port((), u, optional=True)
        sc = lambda u, ln: Signal((), (), u, ln)  # noqa: E731
        self.outputs = {
            "hs": sc("m", "estimated significant wave height (from the rig's motions)"),
            "tp": sc("s", "estimated spectral peak period (from the rig's motions)"),
            "wave_direction": sc(
                "rad", "estimated mean wave direction, going-to, clockwise from North"
            ),
            "seastate_fit_residual": sc("1", "sea-state fit residual (0 all explained)"),
        }

    def reset(self, t0: float, bus) -> None:
        self.est = SeaStateEstimator(self.config, self.rao)
        self._last = np.full(6, np.nan)
        for k in self.outputs:
            bus[k] = np.nan

    def update(self, t: float, bus) -> None:
        # the last fix of each DOF used and of the heading, and the sample into the window
        # (SeaStateEstimator.step with the heading's fix and no radar), one compiled call
        est = self.est
        if not K.seastate_sample(
            bus["y_position"], self._last, self._used_idx, self._dof_idx, est.buf, est.psi,
            est.zeta, est.count % est.nbuf,
        ):  # fmt: skip
            return  # no complete fix yet
        est.count += 1
        e = est.update_if_due(t)
        if est.t_estimate == t:  # a new estimate
            bus["hs"], bus["tp"] = e[0], e[1]
            bus["wave_direction"], bus["seastate_fit_residual"] = e[2], e[3]
        if self.radar:  # the radar's Hs, Tp (and direction) replace the motions' (fdi-line2)
            for k in ("hs", "tp", "wave_direction"):
                v = float(bus[k + "_radar"])
                if math.isfinite(v):
                    bus[k] = v


def sea_state_block(config: SeaStateConfig, scenario, plant) -> SeaStateBlock:
    """The :class:`SeaStateBlock` of a scenario (``detection.sea_state``).

    Raises
    ------
    ValueError
        Without a hydrodynamic database, or for a model-scale scenario (the RAOs are built at
        full scale), naming ``detection.sea_state``.
    """
    from posmoor.hydro import load_database

    if scenario.scale != 1.0:
        raise ValueError(
            f"detection.sea_state: scale = {scenario.scale}; the estimator's RAOs are built at "
            "full scale (allowed: scale 1.0)"
        )
    name = scenario.hydro or plant.vessel.hydro
    if not name:
        raise ValueError(
            "detection.sea_state needs the rig's hydrodynamic database (hydro or the "
            "vessel's); none is set"
        )
    db = load_database(name)
    K = None if plant.mooring is None else np.asarray(plant.mooring.G_mo, dtype=float)
    rao = motion_rao(plant.vessel, db, omega=np.linspace(0.03, 2.5, 989), stiffness=K)
    blk = SeaStateBlock(config, rao)
    radar = getattr(scenario.detection, "sea_state_radar", None)
    blk.radar = radar is not None and radar.replace_motion_estimate
    return blk
