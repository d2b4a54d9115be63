"""Frequency-domain response of the rig: RAOs, response spectra and the H1 estimator.

RAO(omega) = [-omega^2 (M + A(omega)) + j omega (B(omega) + B_ext) + C + C_ext]^-1 X(omega)
(Faltinsen 1990 ch. 3; Fossen 2021 sec. 5.3), with the mooring (and optionally a
linearised controller) entering as C_ext, B_ext. H1 = S_xy / S_xx with coherence (Bendat and
Piersol 2010 ch. 6) estimates RAOs from measured or simulated irregular-wave records.
"""

from __future__ import annotations

import warnings

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.signal import coherence, csd, welch

from posmoor.hydro.database import HydroDatabase

Array = NDArray[np.float64]
CArray = NDArray[np.complex128]


def rao(
    db: HydroDatabase,
    mass: Array,
    omega: ArrayLike,
    heading: float,
    *,
    damping_extra: Array | None = None,
    restoring_extra: Array | None = None,
    restoring: Array | None = None,
    impedance_extra: CArray | None = None,
    added_mass: Array | None = None,
) -> CArray:
    """Complex motion RAOs per unit wave amplitude at CO.

    Parameters
    ----------
    db : HydroDatabase
        A(omega), B(omega), C, X(omega, heading), linear in omega between the tabulated values.
    mass : (6, 6) array
        Rigid-body mass matrix about CO. [kg, kg m, kg m^2]
    omega : array_like
        Wave frequencies, > 0. [rad/s]
    heading : float
        Relative wave heading (0 following, pi head sea). [rad]
    damping_extra, restoring_extra : (6, 6) arrays or None
        Linear viscous / controller damping, mooring / controller stiffness. [SI]
    restoring : (6, 6) array or None
        Replaces the database's hydrostatic restoring (a calibrated vessel's G). [SI]
    impedance_extra : (nw, 6, 6) complex array or None
        A frequency-dependent load -Z(omega) eta (a linearised controller). [SI]
    added_mass : (6, 6) array or None
        A constant added mass instead of the database's A(omega) (a plant's). [SI]

    Returns
    -------
    (nw, 6) complex array
        eta = Re{RAO a e^{i(omega t + eps)}} for zeta = a cos(omega t + eps): [m/m, rad/m]
    """
    w = np.atleast_1d(np.asarray(omega, dtype=float))
    if np.any(w <= 0):
        raise ValueError(f"omega must be > 0 rad/s; got min {w.min()!r}")
    A = db.added_mass_at(w) if added_mass is None else np.broadcast_to(added_mass, (w.size, 6, 6))
    B = db.damping_at(w)
    C0 = db.restoring if restoring is None else restoring
    C = np.asarray(C0, float) + (0.0 if restoring_extra is None else restoring_extra)
    Bx = 0.0 if damping_extra is None else np.asarray(damping_extra, float)
    X = db.excitation_at(w, np.full(w.size, heading))
    H = -(w**2)[:, None, None] * (mass + A) + 1j * w[:, None, None] * (B + Bx) + C
    if impedance_extra is not None:
        H = H + impedance_extra
    return np.linalg.solve(H, X[..., None])[..., 0]


def response_spectrum_from_rao(rao_values: CArray, wave_spectrum: ArrayLike) -> Array:
    """S_eta(omega) = |RAO(omega)|^2 S_zeta(omega), per DOF (linear response, long-crested).

    Parameters
    ----------
    rao_values : (nw, 6) complex array
    wave_spectrum : (nw,) array
        [m^2 s/rad]

    Returns
    -------
    (nw, 6) array
        [m^2 s/rad, rad^2 s/rad]
    """
    return np.abs(rao_values) ** 2 * np.asarray(wave_spectrum, float)[:, None]


def h1_estimate(
    t: ArrayLike, x: ArrayLike, y: ArrayLike, nperseg: int | None = None
) -> tuple[Array, CArray, Array]:
    """H1 transfer-function estimate from input x (wave elevation) to output y, with coherence.

    H1 = S_xy / S_xx (Welch, Hann window, 50 % overlap): unbiased by noise on the output.
    scipy's csd conjugates its first argument (S_xy = E[X* Y]), so H1 is y per unit x in the
    phase convention x = Re{a e^{i omega t}} -> y = Re{H1 a e^{i omega t}} (posmoor's).

    Parameters
    ----------
    t : (n,) array_like
        Uniform time. [s]
    x, y : (n,) or (n, m) array_like
        Input and output(s).
    nperseg : int or None
        Welch segment length (default n // 8, at least 256).

    Returns
    -------
    omega : (nf,) array [rad/s]
    H : (nf,) or (nf, m) complex array
    coh : (nf,) or (nf, m) array
        Magnitude-squared coherence in [0, 1].
    """
    t = np.asarray(t, float)
    x = np.asarray(x, float)
    y = np.asarray(y, float)
    dt = (t[-1] - t[0]) / (t.size - 1)
    if not np.allclose(np.diff(t), dt, rtol=1e-6, atol=0.0):
        raise ValueError("h1_estimate needs uniformly sampled t; resample first")
    if nperseg is None:
        nperseg = min(x.size, max(256, x.size // 8))
    fs = 1.0 / dt
    yy = y if y.ndim == 2 else y[:, None]
    f, sxx = welch(x, fs=fs, nperseg=nperseg, window="hann")
    H = np.empty((f.size, yy.shape[1]), complex)
    coh = np.empty((f.size, yy.shape[1]))
    for m in range(yy.shape[1]):
        _, sxy = csd(x, yy[:, m], fs=fs, nperseg=nperseg, window="hann")
        H[:, m] = sxy / np.where(sxx > 0, sxx, np.inf)
        coh[:, m] = coherence(x, yy[:, m], fs=fs, nperseg=nperseg, window="hann")[1]
    if y.ndim == 1:
        H, coh = H[:, 0], coh[:, 0]
    return 2.0 * np.pi * f, H, coh


def controller_impedance(model, omega: ArrayLike) -> CArray:
    """Deprecated here: use :func:`posmoor.control.impedance.controller_impedance`.

    The controller's impedance is control design (issue 10's layers); this forwarder warns and
    goes in the release after next.
    """
    warnings.warn(
        "posmoor.analysis.rao.controller_impedance moved to posmoor.control.impedance; the old "
        "name goes in the release after next",
        DeprecationWarning,
        stacklevel=2,
    )
    from posmoor.simulation.rao import controller_impedance as impedance

    return impedance(model, omega)


def scenario_rao(scenario, *args, **kwargs):
    """Deprecated here: use :func:`posmoor.simulation.rao.scenario_rao` (same arguments).

    The RAO of a whole scenario builds its vessel and closed-loop model through the engine, so
    it sits at the engine's level (issue 10); this forwarder warns and goes in the release after
    next.
    """
    warnings.warn(
        "posmoor.analysis.rao.scenario_rao moved to posmoor.simulation.rao; the old name goes "
        "in the release after next",
        DeprecationWarning,
        stacklevel=2,
    )
    from posmoor.simulation.rao import scenario_rao as rao_of_scenario

    return rao_of_scenario(scenario, *args, **kwargs)


def plot_rao(ds):
    """RAO amplitudes (top) and response spectra with the wave spectrum (bottom) per DOF;
    returns a matplotlib Figure (Agg canvas)."""
    from posmoor.analysis.plots import _figure

    fig = _figure(12, 6)
    axes = fig.subplots(2, 6)
    w = ds["omega"].values
    rs = ds["response_spectrum"].values
    var = np.trapezoid(rs * np.where(np.arange(6) >= 3, np.rad2deg(1.0) ** 2, 1.0), w, axis=0)
    for k, d in enumerate(ds["dof"].values):
        rot = k >= 3
        f = np.rad2deg(1.0) if rot else 1.0
        if var[k] <= 1e-20 * var.max():
            # zero by symmetry (e.g. sway, roll, yaw in head sea): round-off, not a response
            for ax in axes[:, k]:
                ax.text(0.5, 0.5, "no response", ha="center", transform=ax.transAxes)
                ax.set_xticks([])
                ax.set_yticks([])
            axes[0, k].set_title(str(d))
            axes[1, k].set_xlabel("omega [rad/s]")
            continue
        axes[0, k].plot(w, ds["rao"].sel(dof=d).values * f)
        axes[0, k].set_title(str(d))
        axes[0, k].set_ylabel("deg/m" if rot else "m/m")
        axes[1, k].plot(w, ds["response_spectrum"].sel(dof=d).values * f**2, label="response")
        axes[1, k].set_xlabel("omega [rad/s]")
        axes[1, k].set_ylabel("deg^2 s/rad" if rot else "m^2 s/rad")
    ax2 = axes[1, 0].twinx()
    ax2.plot(w, ds["wave_spectrum"].values, "k:", lw=0.8)
    ax2.set_yticks([])  # the wave spectrum's shape only (a right-hand scale overlaps sway)
    axes[1, 0].plot([], [], "k:", lw=0.8, label="wave spectrum (shape)")
    axes[1, 0].legend(fontsize=7)
    fig.suptitle(f"RAOs and response spectra: {ds.attrs.get('scenario', '')}")
    return fig
