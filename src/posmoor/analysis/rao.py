"""Frequency-domain response of the rig: RAOs, response spectra and the H1 estimator.

RAO(omega) = [-omega^2 (M + A(omega)) + j omega (B(omega) + B_ext) + C + C_ext]^-1 X(omega)
(Faltinsen 1990 ch. 3; Fossen 2021 sec. 5.3), with the mooring (and optionally a
linearised controller) entering as C_ext, B_ext. H1 = S_xy / S_xx with coherence (Bendat and
Piersol 2010 ch. 6) estimates RAOs from measured or simulated irregular-wave records.
"""

from __future__ import annotations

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
    """Z(omega) of the linearised PID + roll-pitch damping: tau_6 = -Z eta (per e^{i omega t}).

    From the controller of :func:`posmoor.control.stability.closed_loop` (true states):
    tau_h = -(K_p + i omega K_d + K_i / (i omega)) eta_h + (i omega D_rpd + (i omega)^2 K_acc
    / (1 + i omega T_f)) [phi, theta], applied through the deep-thruster map.

    Parameters
    ----------
    model : posmoor.control.stability.StabilityModel
    omega : array_like
        [rad/s], > 0.

    Returns
    -------
    (nw, 6, 6) complex array
        [N/m, N/rad, ...]
    """
    from posmoor.control.pid import H as HDOF
    from posmoor.control.rpd import deep_thruster_map

    w = np.atleast_1d(np.asarray(omega, float))
    s = 1j * w[:, None, None]
    B6 = deep_thruster_map(model.l_z)
    Sh = np.zeros((3, 6))
    Sh[[0, 1, 2], list(HDOF)] = 1.0
    Spq = np.zeros((2, 6))
    Spq[[0, 1], [3, 4]] = 1.0
    pid = (model.Kp + s * model.Kd + model.Ki / s) @ Sh
    rpd = s * model.D_rpd
    if model.K_acc is not None:
        rpd = rpd + s**2 * model.K_acc / (1.0 + s * model.acc_filter_time)
    return B6 @ (pid - rpd @ Spq)


def scenario_rao(
    scenario,
    omega: ArrayLike | None = None,
    controller: bool = False,
    added_mass: str = "database",
):
    """RAOs of the moored rig of a scenario and the response spectra in its sea state.

    The database gives A(omega), B(omega) and X(omega, beta); the vessel file its M_RB, its
    (calibrated) restoring G and linear damping D_L (viscous, added to B(omega)); the mooring
    enters linearised about the still-water position (G_mo, D_mo, as for ``posmoor
    stability``), the controller optionally (``controller``; true states, no wave filter, so
    it overstates the feedback at wave frequency). Long-crested sea at the scenario's heading
    relative to the rig's initial yaw. ``added_mass = "vessel"`` uses the vessel file's
    constant (calibrated) M_A instead of A(omega): the RAO of the time-domain plant as it is.

    Returns
    -------
    xarray.Dataset
        ``rao`` amplitude [m/m, rad/m], ``rao_phase`` [rad], ``wave_spectrum`` [m^2 s/rad],
        ``response_spectrum`` [m^2 s/rad, rad^2 s/rad], ``significant_response`` (4 sqrt m0)
        [m, rad]; coordinates omega [rad/s], dof.

    Raises
    ------
    ValueError
        The scenario has no hydrodynamic database (``hydro``) or no sea (``waves``).
    """
    import xarray as xr

    from posmoor.environment.spectra import make_spectrum
    from posmoor.simulation.engine import resolve_vessel_and_database
    from posmoor.simulation.stability import analyse_scenario

    if added_mass not in ("database", "vessel"):
        raise ValueError(f"added_mass = {added_mass!r}; allowed: 'database' or 'vessel'")
    if scenario.waves.spectrum == "none" or scenario.waves.hs <= 0:
        raise ValueError(
            f"waves.spectrum = {scenario.waves.spectrum!r}, waves.hs = {scenario.waves.hs!r}: "
            "the RAO needs a sea state (a spectrum other than 'none' and hs > 0)"
        )
    vessel, db = resolve_vessel_and_database(scenario)
    if db is None:
        raise ValueError("hydro: the scenario's vessel has no hydrodynamic database")
    _, model = analyse_scenario(scenario)
    w = (
        np.linspace(max(db.omega[0], 0.02), db.omega[-1], 400)
        if omega is None
        else np.asarray(omega, float)
    )
    beta = np.deg2rad(scenario.waves.direction_deg - scenario.initial.angles_deg[2])
    Z = controller_impedance(model, w) if controller else None
    r = rao(
        db,
        vessel.M_RB,
        w,
        float(beta),
        damping_extra=vessel.D_L + model.D_mo,
        restoring=vessel.G,
        restoring_extra=model.G_mo,
        impedance_extra=Z,
        added_mass=vessel.M_A if added_mass == "vessel" else None,
    )
    S = make_spectrum(
        scenario.waves.spectrum, scenario.waves.hs, scenario.waves.tp, scenario.waves.gamma
    )(w)
    Sr = response_spectrum_from_rao(r, S)
    sig = 4.0 * np.sqrt(np.trapezoid(Sr, w, axis=0))
    dof = ["surge", "sway", "heave", "roll", "pitch", "yaw"]
    unit = ["m/m", "m/m", "m/m", "rad/m", "rad/m", "rad/m"]
    return xr.Dataset(
        {
            "rao": (
                ("omega", "dof"),
                np.abs(r),
                {"units": ", ".join(unit), "long_name": "RAO amplitude"},
            ),
            "rao_phase": (
                ("omega", "dof"),
                np.angle(r),
                {"units": "rad", "long_name": "RAO phase (lead on the elevation at CO)"},
            ),
            "wave_spectrum": (("omega",), S, {"units": "m2 s/rad", "long_name": "wave spectrum"}),
            "response_spectrum": (
                ("omega", "dof"),
                Sr,
                {
                    "units": "m2 s/rad (translations), rad2 s/rad (rotations)",
                    "long_name": "response spectrum",
                },
            ),
            "significant_response": (("dof",), sig, {"units": "m, rad", "long_name": "4 sqrt(m0)"}),
        },
        coords={"omega": ("omega", w, {"units": "rad/s"}), "dof": dof},
        attrs={
            "scenario": scenario.name,
            "relative_heading_deg": float(np.rad2deg(beta)),
            "controller": "linearised PID+RPD (true states)" if controller else "none",
            "mooring": "linearised about the still-water position",
            "added_mass": "A(omega) of the database" if added_mass == "database" else "vessel M_A",
        },
    )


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
