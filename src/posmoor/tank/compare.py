"""Simulation against tank records: deterministic wave reconstruction, replay, comparison.

The measured elevation at the rig is decomposed by FFT into the components that reproduce it
exactly on the record (a periodic extension, Fourier 1822; deterministic reconstruction as in
DNV-RP-C205 sec. 3.3 for a point measurement), and these drive the model-scale linear plant
(Cummins, :mod:`posmoor.hydro.cummins`). Simulation and measurement are then compared by
statistics, spectra, H1 RAOs with coherence, and decay periods and damping.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from posmoor.environment.waves import WaveComponents, wavenumber

Array = NDArray[np.float64]
DOF = ("surge", "sway", "heave", "roll", "pitch", "yaw")


def reconstruct_waves(
    t: Array,
    zeta: Array,
    direction: float = 0.0,
    omega_band: tuple[float, float] | None = None,
    depth: float = np.inf,
) -> WaveComponents:
    """Wave components whose sum reproduces the measured elevation at the rig.

    zeta(t) - mean = sum_k a_k cos(omega_k (t - t_0) + eps_k) with omega_k = 2 pi k / T (T the
    record length); restricted to ``omega_band`` to leave the noise out.

    Parameters
    ----------
    t : (n,) array
        Uniform time. [s]
    zeta : (n,) array
        Elevation at CO, positive up. [m]
    direction : float
        Propagation direction (going to), NED. [rad]
    omega_band : (float, float) or None
        Kept frequencies. [rad/s]
    depth : float
        Water depth for the wave numbers. [m]

    Returns
    -------
    WaveComponents
        Phases referred to t = t[0] = 0.
    """
    t = np.asarray(t, float)
    z = np.asarray(zeta, float) - np.mean(zeta)
    n = t.size
    dt = (t[-1] - t[0]) / (n - 1)
    Z = np.fft.rfft(z)
    w = 2 * np.pi * np.fft.rfftfreq(n, dt)
    a = 2 * np.abs(Z) / n
    eps = np.angle(Z)
    keep = w > 0
    if n % 2 == 0:
        keep[-1] = False  # the Nyquist line is not a cosine of free phase
    if omega_band is not None:
        keep &= (w >= omega_band[0]) & (w <= omega_band[1])
    w, a, eps = w[keep], a[keep], eps[keep] - w[keep] * t[0]
    dw = np.full(w.size, 2 * np.pi / (n * dt))
    return WaveComponents(w, a, eps, np.full(w.size, direction), wavenumber(w, depth), dw)


def statistics(eta: Array) -> dict:
    """mean, std, min, max per column (NaN columns skipped)."""
    out = {}
    for k, d in enumerate(DOF):
        x = eta[:, k]
        if np.all(np.isnan(x)):
            continue
        out[d] = {
            "mean": float(np.mean(x)),
            "std": float(np.std(x)),
            "min": float(np.min(x)),
            "max": float(np.max(x)),
        }
    return out


def compare_spectra(t: Array, x_measured: Array, x_simulated: Array) -> dict:
    """Welch response spectra of both records: zeroth moment (variance), peak frequency and
    the largest difference of the spectra relative to the measured peak.

    Returns
    -------
    dict
        ``m0_measured``, ``m0_simulated`` [unit^2], ``omega_peak_measured``,
        ``omega_peak_simulated`` [rad/s], ``max_relative_difference`` [-].
    """
    from posmoor.analysis.spectra import response_spectrum, spectral_moment

    w, sm = response_spectrum(t, x_measured)
    _, ss = response_spectrum(t, x_simulated)
    return {
        "m0_measured": spectral_moment(w, sm, 0),
        "m0_simulated": spectral_moment(w, ss, 0),
        "omega_peak_measured": float(w[np.argmax(sm)]),
        "omega_peak_simulated": float(w[np.argmax(ss)]),
        "max_relative_difference": float(np.max(np.abs(sm - ss)) / max(sm.max(), 1e-300)),
    }


def compare_decay(
    t: Array, x_measured: Array, x_simulated: Array, threshold: float | None = None
) -> dict:
    """Decay periods and damping of measurement and simulation (thesis sec. 4.4.6).

    Extrema below ``threshold`` (default 10 % of the largest measured excursion) are left
    out of both: near the noise floor the logarithmic decrement measures the noise.

    Returns
    -------
    dict
        ``T0`` and ``zeta`` (mean equivalent linear damping ratio) of each, and their
        differences ``zeta_difference`` = measured - simulated, ``T0_ratio``.
    """
    from posmoor.analysis.decay import decay_analysis

    if threshold is None:
        threshold = 0.1 * float(np.max(np.abs(x_measured)))
    m = decay_analysis(t, x_measured, mean=0.0, threshold=threshold)
    s = decay_analysis(t, x_simulated, mean=0.0, threshold=threshold)
    return {
        "measured": {"T0": m.T_0, "zeta": m.zeta_mean, "xi_1": m.xi_1, "xi_2": m.xi_2},
        "simulated": {"T0": s.T_0, "zeta": s.zeta_mean, "xi_1": s.xi_1, "xi_2": s.xi_2},
        "T0_ratio": m.T_0 / s.T_0,
        "zeta_difference": m.zeta_mean - s.zeta_mean,
    }


def _fit_sdof(w: Array, h: Array) -> tuple[float, float, float]:
    """(K, omega_n, zeta) of |H| = K / sqrt((1 - r^2)^2 + (2 zeta r)^2), r = omega / omega_n,
    by least squares on the given points (the excitation is taken as constant over them)."""
    from scipy.optimize import curve_fit

    def f(x, k, wn, z):
        r = x / wn
        return k / np.sqrt((1 - r**2) ** 2 + (2 * z * r) ** 2)

    k0 = float(h.max())
    p0 = (k0 * 0.1, float(w[np.argmax(h)]), 0.05)
    p, _ = curve_fit(f, w, h, p0=p0, bounds=([0, w.min(), 1e-4], [np.inf, w.max(), 1.0]))
    return float(p[0]), float(p[1]), float(p[2])


def compare_rao(
    t: Array, zeta: Array, y_measured: Array, y_simulated: Array, nperseg: int | None = None
) -> dict:
    """H1 RAOs (elevation -> response) of measurement and simulation, and the resonance
    damping of each.

    The band is the contiguous points around the highest coherent peak of the simulated RAO
    with |H| >= 30 % of it and measured coherence >= 0.8. The simulated damping and natural
    frequency come from a single-DOF fit of |H_s| there (excitation taken as constant over
    the band); the measured damping from the ratio H_s / H_m = Z_m / Z_s of the impedances,
    since both records saw the same waves.

    Returns
    -------
    dict
        ``omega`` [rad/s], ``H_measured``, ``H_simulated`` (amplitudes), ``coherence`` (of the
        measurement), ``omega_n`` and ``zeta`` of each fit, ``zeta_ratio`` (measured over
        simulated), ``zeta_difference``, ``n_band``.
    """
    from posmoor.analysis.rao import h1_estimate

    w, Hm, cm = h1_estimate(t, zeta, y_measured, nperseg)
    _, Hs, _ = h1_estimate(t, zeta, y_simulated, nperseg)
    a_s, a_m = np.abs(Hs), np.abs(Hm)
    # the peak where the measurement is coherent (outside the wave band H1 is noise / noise)
    k = int(np.argmax(np.where(cm >= 0.8, a_s, 0.0)))
    # the contiguous band around the peak
    lo = k
    while lo > 0 and a_s[lo - 1] >= 0.3 * a_s[k]:
        lo -= 1
    hi = k
    while hi < a_s.size - 1 and a_s[hi + 1] >= 0.3 * a_s[k]:
        hi += 1
    band = np.zeros(a_s.size, bool)
    band[lo : hi + 1] = True
    band &= cm >= 0.8
    out = {
        "omega": w,
        "H_measured": a_m,
        "H_simulated": a_s,
        "coherence": cm,
        "n_band": int(band.sum()),
    }
    if band.sum() < 4:
        out.update(zeta_ratio=float("nan"), zeta_difference=float("nan"))
        return out
    _, wn_m, _ = _fit_sdof(w[band], a_m[band])
    _, wn_s, z_s = _fit_sdof(w[band], a_s[band])
    # The simulation saw the same waves, so H_s / H_m = Z_m / Z_s (impedances, X cancels);
    # with the simulated SDOF Z_s ~ 1 - r^2 + 2 i zeta_s r the measured damping follows
    # pointwise from Im Z_m = 2 zeta_m r, averaged with the coherence as weight. The ratio of
    # two H1 estimates on the same segments cancels most of the window bias of either.
    r = w[band] / wn_s
    zm_pts = np.imag((Hs[band] / Hm[band]) * (1 - r**2 + 2j * z_s * r)) / (2 * r)
    z_m = float(np.average(zm_pts, weights=cm[band]))
    out.update(
        omega_n={"measured": wn_m, "simulated": wn_s},
        zeta={"measured": z_m, "simulated": z_s},
        zeta_ratio=z_m / z_s,
        zeta_difference=z_m - z_s,
    )
    return out


def replay(
    db,
    vessel,
    waves: WaveComponents,
    t: Array,
    heading: float,
    *,
    restoring_extra: Array | None = None,
    eta0: Array | None = None,
    memory: bool = False,
) -> Array:
    """Model-scale linear plant driven by the reconstructed waves, sampled at ``t``.

    The vessel's M_RB, calibrated G, linear damping D_L and (without memory) its constant M_A;
    with ``memory`` the database's fitted radiation model (Cummins). Quadratic damping is not
    in this linear replay.

    Returns
    -------
    (nt, 6) array
        eta [m, rad]
    """
    from posmoor.hydro.cummins import simulate_free_floating

    dt_rec = (t[-1] - t[0]) / (t.size - 1)
    t_min = 2 * np.pi / waves.omega.max() if waves.omega.size else 10 * dt_rec
    sub = max(1, int(np.ceil(dt_rec / (0.1 * t_min))))
    restoring = np.asarray(vessel.G, float) - np.asarray(db.restoring, float)
    if restoring_extra is not None:
        restoring = restoring + restoring_extra
    r = simulate_free_floating(
        db,
        vessel.M_RB,
        waves.omega,
        waves.amplitude,
        waves.phase,
        heading,
        float(t[-1] - t[0]),
        dt_rec / sub,
        memory=memory,
        damping_extra=vessel.D_L,
        restoring_extra=restoring,
        constant_added_mass=vessel.M_A,
        eta0=eta0,
    )
    return r.eta[::sub][: t.size]
