"""Simulation against tank records: deterministic wave reconstruction, replay, comparison.

The measured elevation at the rig is decomposed by FFT into the components that reproduce it
exactly on the record (a periodic extension, Fourier 1822; deterministic reconstruction as in
DNV-RP-C205 sec. 3.3 for a point measurement), and these drive a model-scale posmoor run
(:func:`simulate_record`: the scenario's rig, mooring and, when the database has a fit, the
fluid memory, through the full engine with the components as ``waves.given``). A decay test
is replayed as a run released from the measured initial offset in still water. Simulation
and measurement are then compared by statistics, spectra, H1 RAOs with coherence, and decay
periods and damping. :func:`replay` is the fast linear option (the vessel's linear matrices
only, no mooring lines, quadratic damping or slow drift).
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


def energy_band(waves: WaveComponents, left_out: float = 1e-3) -> tuple[float, float]:
    """Band [rad/s] of the components holding all but ``left_out`` of the variance (half at
    each end): outside it a reconstructed record is probe noise, not waves."""
    e = np.cumsum(waves.amplitude**2)
    e = e / e[-1]
    lo = int(np.searchsorted(e, 0.5 * left_out))
    hi = int(np.searchsorted(e, 1.0 - 0.5 * left_out))
    return float(waves.omega[lo]), float(waves.omega[min(hi, waves.n - 1)])


def record_scenario(
    base,
    t: Array,
    *,
    waves: WaveComponents | None = None,
    eta0: Array | None = None,
    direction_deg: float = 180.0,
    vessel: str | None = None,
):
    """The model-scale scenario that replays a tank record through the engine.

    The run lasts the record, samples it at the record's rate (dt divides the record's step,
    no longer than the base scenario's dt). With ``waves``: the deterministic sea
    ``waves.given`` going to ``direction_deg`` (spectrum and hs describe it: hs its Hm0, tp
    from its mean period T1 by the ITTC ratio, at least the breaking-steepness limit).
    Without: still water, released at rest from ``eta0`` (a decay test).

    Parameters
    ----------
    base : Scenario
        Model-scale scenario (rig, database, mooring, time step).
    t : (n,) array
        Record time, uniform. [s]
    waves : WaveComponents, optional
        Components with phases referred to t[0] (:func:`reconstruct_waves`).
    eta0 : (6,) array, optional
        Initial offset of a decay test [m, rad].
    direction_deg : float
        Going-to direction of the waves, the rig heading north (head sea: 180). [deg]
    vessel : str, optional
        Vessel file replacing the base scenario's.

    Returns
    -------
    Scenario
    """
    from posmoor.environment.spectra import t1_to_tp
    from posmoor.scenario.models import Scenario

    t = np.asarray(t, float)
    dt_rec = float((t[-1] - t[0]) / (t.size - 1))
    sub = max(1, int(np.ceil(dt_rec / base.dt - 1e-9)))
    d = base.model_dump()
    d.update(duration=float(t[-1] - t[0]), dt=dt_rec / sub, startup=None, ramp=None)
    d["output"]["interval"] = dt_rec
    d["output"]["checkpoint_interval"] = max(d["duration"], 500 * d["dt"])
    if vessel is not None:
        d["vessel"] = str(vessel)
    if waves is None:
        e = np.zeros(6) if eta0 is None else np.asarray(eta0, float)
        d["waves"] = {"spectrum": "none"}
        d["initial"] = {
            "mode": "given",
            "position": [float(v) for v in e[:3]],
            "angles_deg": [float(v) for v in np.rad2deg(e[3:])],
        }
    else:
        a, w = waves.amplitude, waves.omega
        hs = 4.0 * float(np.sqrt(0.5 * np.sum(a**2)))
        t1 = 2 * np.pi * float(np.sum(a**2) / np.sum(a**2 * w))
        tp_min = float(np.sqrt(hs * 15 * 2 * np.pi / 9.81))  # Hs / lambda_p <= 1/15
        d["waves"] = {
            "spectrum": "jonswap",
            "hs": hs,
            "tp": max(t1_to_tp(t1), 1.001 * tp_min),
            "gamma": 3.3,
            "direction_deg": float(direction_deg),
            "given": {
                "omega": [float(x) for x in w],
                "amplitude": [float(x) for x in a],
                "phase": [float(x) for x in waves.phase],
            },
        }
    return Scenario.model_validate(d)


def simulate_record(sc, t: Array) -> tuple[Array, float]:
    """Run ``sc`` (from :func:`record_scenario`) and sample eta at the record's times.

    Returns
    -------
    eta : (n, 6) array
        [m, rad]
    startup : float
        The run's start-up (its transient from rest, to leave out of the comparison). [s]
    """
    from posmoor.simulation.engine import simulate

    r = simulate(sc)
    ts = r.dataset.time.values
    e = r.dataset["eta"].values
    tr = np.asarray(t, float) - t[0]
    out = np.column_stack([np.interp(tr, ts, e[:, k]) for k in range(6)])
    return out, r.startup


def compare_record(
    ds,
    base,
    *,
    heading_deg: float = 180.0,
    linear: bool = False,
    vessel: str | None = None,
    nperseg: int | None = None,
    energy_left_out: float = 1e-3,
) -> tuple[dict, dict]:
    """Replay a tank record (``posmoor tank import``, model scale) and compare.

    A decay test (``ds.attrs['test'] == 'decay'``) is released from the measured first sample
    (the record starts at the release) in still water; a wave test is driven by the measured
    elevation at the rig, reconstructed (:func:`reconstruct_waves`) over the database's
    frequencies and trimmed to the band holding all but ``energy_left_out`` of its variance
    (:func:`energy_band`). The start-up of a wave run (its transient from rest) is left out
    of the comparison.

    Parameters
    ----------
    ds : xarray.Dataset
        ``eta`` (time, dof) [m, rad] (NaN where not measured), ``wave_elevation`` [m].
    base : Scenario
        Model-scale scenario of the rig (vessel, database, mooring, fluid memory).
    heading_deg : float
        Relative wave heading (0 following, 180 head sea); the rig heads north, so it is the
        waves' going-to direction. [deg]
    linear : bool
        The fast linear replay (:func:`replay`: the vessel's linear matrices, the mooring's
        linearisation, no quadratic damping or slow drift) instead of the engine.
    vessel : str, optional
        Vessel file replacing the scenario's.
    nperseg : int, optional
        Welch segment length of the spectra and RAOs [samples].
    energy_left_out : float
        Variance fraction of the reconstructed sea left out at the band's two ends [-].

    Returns
    -------
    report : dict
        JSON-ready: ``decay`` per DOF, or ``statistics``, ``spectra`` and ``rao`` per DOF.
    series : dict
        ``t`` [s], ``eta_measured``, ``eta_simulated`` (n, 6), ``wave_elevation`` (or None),
        ``rao`` per DOF (the :func:`compare_rao` output), ``omega_band`` of the reconstructed
        sea [rad/s] (wave tests), for plots.
    """
    from posmoor.simulation.engine import resolve_vessel_and_database

    t = np.asarray(ds.time.values, float)
    t = t - t[0]
    eta = np.asarray(ds["eta"].values, float)
    have = [k for k in range(6) if not np.all(np.isnan(eta[:, k]))]
    sc_v = base if vessel is None else base.model_copy(update={"vessel": str(vessel)})
    ves, db = resolve_vessel_and_database(sc_v)
    G_mo = None
    if linear:
        from posmoor.simulation.stability import analyse_scenario

        G_mo = analyse_scenario(sc_v)[1].G_mo
    beta = np.deg2rad(heading_deg)
    report: dict = {"test": ds.attrs.get("test"), "path": "linear" if linear else "engine"}
    series: dict = {"t": t, "eta_measured": eta, "wave_elevation": None, "rao": {}}
    if ds.attrs.get("test") == "decay":
        e0 = np.where(np.isnan(eta[0]), 0.0, eta[0])
        if linear:
            if db is None:
                raise ValueError(f"scenario {base.name!r}: no hydrodynamic database to replay")
            still = WaveComponents(*(np.zeros(0),) * 6)
            sim = replay(db, ves, still, t, beta, eta0=e0, restoring_extra=G_mo)
        else:
            sim, _ = simulate_record(record_scenario(sc_v, t, eta0=e0), t)
        series["eta_simulated"] = sim
        report["decay"] = {}
        for k in have:
            try:
                report["decay"][DOF[k]] = compare_decay(t, eta[:, k], sim[:, k])
            except ValueError as e:
                report["decay"][DOF[k]] = {"error": str(e)}
        return report, series
    if "wave_elevation" not in ds:
        raise ValueError("no wave_elevation channel to replay (mapping channels)")
    zeta = np.asarray(ds["wave_elevation"].values, float)
    series["wave_elevation"] = zeta
    if db is None:
        raise ValueError(f"scenario {base.name!r}: no hydrodynamic database to replay waves")
    dt = t[1] - t[0]
    w_hi = min(float(db.omega.max()), 0.8 * np.pi / dt)
    rec = reconstruct_waves(t, zeta, beta, omega_band=(float(db.omega.min()), w_hi))
    lo, hi = energy_band(rec, energy_left_out)
    keep = (rec.omega >= lo) & (rec.omega <= hi)
    rec = WaveComponents(*(getattr(rec, f)[keep] for f in WaveComponents.__dataclass_fields__))
    if linear:
        from posmoor.simulation.initial import startup_duration

        sim = replay(db, ves, rec, t, beta, restoring_extra=G_mo)
        # the engine's start-up rule (slowest moored periods) with the linear model's periods
        M, K = np.diag(ves.M_RB + ves.M_A), np.diag(ves.G + G_mo)
        periods = {
            DOF[i]: float(2 * np.pi * np.sqrt(M[i] / K[i])) if K[i] > 0 else np.inf
            for i in range(6)
        }
        skip = startup_duration(record_scenario(sc_v, t, waves=rec), periods)
    else:
        sim, skip = simulate_record(
            record_scenario(sc_v, t, waves=rec, direction_deg=heading_deg), t
        )
    series["eta_simulated"] = sim
    series["omega_band"] = (lo, hi)
    k0 = t >= skip
    tk, zk = t[k0], zeta[k0]
    report["reconstruction"] = {
        "n_components": rec.n,
        "omega_band": [lo, hi],
        "hm0": 4.0 * float(np.sqrt(0.5 * np.sum(rec.amplitude**2))),
        "startup_left_out_s": float(skip),
    }
    report["statistics"] = {
        "measured": statistics(eta[k0]),
        "simulated": statistics(np.where(np.isnan(eta), np.nan, sim)[k0]),
    }
    report["spectra"] = {DOF[k]: compare_spectra(tk, eta[k0, k], sim[k0, k]) for k in have}
    report["rao"] = {}
    for k in have:
        c = compare_rao(tk, zk, eta[k0, k], sim[k0, k], nperseg)
        series["rao"][DOF[k]] = c
        report["rao"][DOF[k]] = {key: v for key, v in c.items() if not isinstance(v, np.ndarray)}
    return report, series
