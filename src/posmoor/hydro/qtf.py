"""Full difference-frequency QTFs: the WAMIT ``.12d`` reader and slow-drift loads from them.

In a sea zeta = Re sum_m a_m e^{i phi_m} (phi_m the elevation phase at CO, WaveComponents) the
difference-frequency load is F(t) = Re sum_m sum_n a_m a_n T_mn e^{i (phi_m - phi_n)} with the
Hermitian QTF T_nm = conj(T_mn) (Pinkster 1980; WAMIT User Manual ch. 15, "second-order
output"). Its diagonal T_mm = D(omega_m) is the mean drift coefficient, which is all Newman's
approximation (loads.py, the fast default) uses. O(N^2) per instant: only where asked.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from numpy.typing import ArrayLike, NDArray

from posmoor.environment.waves import WaveComponents
from posmoor.hydro.wamit import _M_D, DOF_SIGN, _map_heading, _read_table, _to_omega

Array = NDArray[np.float64]
CArray = NDArray[np.complex128]


@dataclass
class QTF:
    """Difference-frequency QTF in posmoor's frame, dimensional.

    Attributes
    ----------
    omega : (nq,) array
        Frequencies, increasing. [rad/s]
    heading : (nb,) array
        Relative wave headings (unidirectional pairs beta_1 = beta_2 only). [rad]
    values : (nq, nq, nb, 6) complex array
        T(omega_m, omega_n, beta): load Re{a_m a_n T_mn e^{i(phi_m - phi_n)}}, Hermitian in
        (m, n). [N/m^2, N/m]
    attrs : dict
        Provenance.
    """

    omega: Array
    heading: Array
    values: CArray
    attrs: dict = field(default_factory=dict)

    def diagonal(self) -> Array:
        """(nq, nb, 6) mean drift coefficients D(omega) = Re T(omega, omega). [N/m^2, N/m]"""
        i = np.arange(self.omega.size)
        return self.values[i, i].real

    def at(self, omega: ArrayLike, heading: float = 0.0) -> CArray:
        """T(omega_m, omega_n) at the given frequencies, bilinear in (omega_m, omega_n) on real
        and imaginary parts, nearest tabulated heading; zero outside the tabulated band.

        Returns
        -------
        (N, N, 6) complex array
        """
        w = np.asarray(omega, dtype=float)
        jb = int(np.argmin(np.abs(np.angle(np.exp(1j * (self.heading - heading))))))
        tab = self.values[:, :, jb]
        q = self.omega
        i1 = np.clip(np.searchsorted(q, w, side="right"), 1, q.size - 1)
        i0 = i1 - 1
        f = np.clip((w - q[i0]) / (q[i1] - q[i0]), 0.0, 1.0)
        inside = (w >= q[0]) & (w <= q[-1])
        fa = f[:, None, None]
        fb = f[None, :, None]
        t = (
            (1 - fa) * (1 - fb) * tab[i0][:, i0]
            + fa * (1 - fb) * tab[i1][:, i0]
            + (1 - fa) * fb * tab[i0][:, i1]
            + fa * fb * tab[i1][:, i1]
        )
        t[~inside] = 0.0
        t[:, ~inside] = 0.0
        return t


def read_wamit_12d(
    path: str | Path, rho: float = 1025.0, g: float = 9.81, ulen: float = 1.0, iperio: int = 1
) -> QTF:
    """Read a WAMIT ``.12d`` difference-frequency QTF file into posmoor's conventions.

    Parameters
    ----------
    path : str or Path
        The ``.12d`` file (columns PER_i PER_j BETA_i BETA_j I |F| phase Re Im).
    rho, g : float
        [kg/m^3], [m/s^2]
    ulen : float
        WAMIT length scale L. [m]
    iperio : int
        1: periods in the first two columns, 2: radian frequencies.

    Returns
    -------
    QTF

    Notes
    -----
    Dimensional T = Tbar rho g L^m (m = 1 forces, 2 moments; WAMIT manual, second-order
    normalisation, as the mean drift). WAMIT's F(t) = Re{sum A_i A_j^* T_ij e^{i (omega_i -
    omega_j) t}} with complex amplitudes A for Re{A e^{i omega t}}: posmoor's time convention,
    so no conjugation; axes by the DOF signs s_i (y and z flip), headings beta = -beta_w. WAMIT
    writes one triangle (omega_i >= omega_j); the other is filled by T_ji = conj(T_ij).
    Bidirectional pairs (BETA_i != BETA_j) are not kept.
    """
    rows = np.array(_read_table(Path(path)))
    if rows.ndim != 2 or rows.shape[1] < 9:
        raise ValueError(f"{path}: not a WAMIT .12d file (need 9 columns)")
    rows = rows[np.abs(rows[:, 2] - rows[:, 3]) < 1e-6]
    wi = _to_omega(rows[:, 0], iperio)
    wj = _to_omega(rows[:, 1], iperio)
    q = np.unique(np.round(np.concatenate([wi, wj]), 10))
    heads_w = np.unique(np.round(rows[:, 2], 4))
    heads = np.array([_map_heading(h) for h in heads_w])
    order = np.argsort(heads)
    vals = np.zeros((q.size, q.size, heads.size, 6), complex)
    filled = np.zeros((q.size, q.size, heads.size), bool)
    ii = np.searchsorted(q, np.round(wi, 10))
    jj = np.searchsorted(q, np.round(wj, 10))
    bb = np.searchsorted(heads_w, np.round(rows[:, 2], 4))
    mode = rows[:, 4].astype(int) - 1
    scale = rho * g * ulen ** _M_D[mode] * DOF_SIGN[mode]
    z = (rows[:, 7] + 1j * rows[:, 8]) * scale
    vals[ii, jj, bb, mode] = z
    vals[jj, ii, bb, mode] = np.conj(z)
    filled[ii, jj, bb] = filled[jj, ii, bb] = True
    if not filled.all():
        raise ValueError(
            f"{path}: {int((~filled).sum())} of {filled.size} frequency pairs are missing"
        )
    # a Hermitian matrix has a real diagonal; WAMIT's imaginary parts there are round-off
    k = np.arange(q.size)
    diag_imag = float(np.abs(vals[k, k].imag).max() / max(np.abs(vals[k, k].real).max(), 1e-300))
    vals[k, k] = vals[k, k].real
    vals = vals[:, :, order]
    return QTF(
        omega=q,
        heading=np.deg2rad(heads[order]),
        values=vals,
        attrs={
            "program": "WAMIT",
            "source": str(path),
            "ulen": ulen,
            "diagonal_imag_max_rel": diag_imag,
        },
    )


def _amplitudes(t: Array, waves: WaveComponents, x: float, y: float) -> CArray:
    kx = waves.wavenumber * (x * np.cos(waves.direction) + y * np.sin(waves.direction))
    return waves.amplitude * np.exp(1j * (np.outer(t, waves.omega) - kx + waves.phase))


def slow_drift_load_qtf(
    t: ArrayLike,
    waves: WaveComponents,
    qtf: QTF,
    psi: float = 0.0,
    x: float = 0.0,
    y: float = 0.0,
) -> Array:
    """Difference-frequency load from the full QTF, O(N^2) per instant (numpy, BLAS).

    ``F_i(t) = Re sum_m sum_n a_m a_n T_i(omega_m, omega_n) e^{i (phi_m - phi_n)}``, for a
    long-crested sea (every component's relative heading must be the same; the nearest
    tabulated heading is used). Its mean is sum_m a_m^2 D_i(omega_m), as Newman's.

    Parameters
    ----------
    t : array_like
        Times. [s]
    waves : WaveComponents
    qtf : QTF
    psi : float
        Rig heading. [rad]
    x, y : float
        NED position of CO. [m]

    Returns
    -------
    (nt, 6) array
        [N, N m]

    Raises
    ------
    ValueError
        Components with different directions (short-crested seas need the bidirectional
        QTF, which is not read).
    """
    t = np.atleast_1d(np.asarray(t, dtype=float))
    d = np.asarray(waves.direction, float)
    if np.ptp(np.angle(np.exp(1j * (d - d[0])))) > 1e-9:
        raise ValueError(
            "slow_drift_load_qtf: waves.direction must be one value (long-crested); "
            "short-crested seas need the bidirectional QTF"
        )
    w = np.asarray(waves.omega, float)
    outside = (w < qtf.omega[0]) | (w > qtf.omega[-1])
    if outside.any():
        a2 = np.asarray(waves.amplitude) ** 2
        warnings.warn(
            f"{int(outside.sum())} of {w.size} wave components "
            f"({100 * a2[outside].sum() / a2.sum():.2g}% of the variance) lie outside the QTF "
            f"band [{qtf.omega[0]:.4g}, {qtf.omega[-1]:.4g}] rad/s: no second-order load",
            stacklevel=2,
        )
    T = qtf.at(w, float(d[0] - psi))  # (N, N, 6)
    out = np.empty((t.size, 6))
    for s in range(0, t.size, 2048):
        c = _amplitudes(t[s : s + 2048], waves, x, y)  # (nt, N)
        for i in range(6):
            out[s : s + 2048, i] = np.einsum("tm,tm->t", c @ T[:, :, i], np.conj(c)).real
    return out


def slow_drift_spectrum_qtf(mu: ArrayLike, omega: ArrayLike, S: ArrayLike, T: CArray) -> Array:
    """One-sided spectrum of the difference-frequency load of a Gaussian sea (Pinkster 1980).

    ``S_F(mu) = 8 int S(w) S(w + mu) |T(w + mu, w)|^2 dw`` (mu > 0), evaluated on the uniform
    frequency grid ``omega`` with T tabulated on it (so mu must be multiples of its step).

    Parameters
    ----------
    mu : array_like
        Difference frequencies, multiples k d_omega (k >= 1). [rad/s]
    omega : (N,) array
        Uniform grid. [rad/s]
    S : (N,) array
        Wave spectrum. [m^2 s/rad]
    T : (N, N) complex array
        One DOF of the QTF on the grid. [N/m^2]

    Returns
    -------
    (nmu,) array
        [N^2 s/rad]
    """
    w = np.asarray(omega, float)
    S = np.asarray(S, float)
    dw = w[1] - w[0]
    out = []
    for m in np.atleast_1d(np.asarray(mu, float)):
        k = int(round(m / dw))
        if k < 1 or abs(k * dw - m) > 1e-6 * dw:
            raise ValueError(f"mu = {m} is not a positive multiple of d_omega = {dw}")
        idx = np.arange(w.size - k)
        out.append(8.0 * np.sum(S[idx] * S[idx + k] * np.abs(T[idx + k, idx]) ** 2) * dw)
    return np.array(out)


def newman_qtf(D: Array) -> Array:
    """Newman's approximation as a QTF matrix: T_mn = s_m sqrt|D_m| sqrt|D_n| (the signed
    geometric mean that posmoor's O(N) product form implies, loads.py), per DOF.

    Parameters
    ----------
    D : (N,) or (N, 6) array
        Mean drift coefficients at the components. [N/m^2]

    Returns
    -------
    (N, N) or (N, N, 6) array
    """
    r = np.sqrt(np.abs(D))
    s = np.where(D >= 0, 1.0, -1.0)
    # the product form 2 (sum s r a cos)(sum r a cos) symmetrised: its difference-frequency
    # part is sum_mn a_m a_n (s_m + s_n)/2 r_m r_n cos(phi_m - phi_n)
    if D.ndim == 1:
        return 0.5 * (s[:, None] + s[None, :]) * r[:, None] * r[None, :]
    return 0.5 * (s[:, None, :] + s[None, :, :]) * r[:, None, :] * r[None, :, :]
