"""Frequency-domain screening of batch cases: each case's response in milliseconds.

A linearised model of the moored rig about its static equilibrium (the same plant matrices
as the time-domain kernel, :mod:`posmoor.simulation.kernel`):

    M ddot(x) + B dot(x) + (G + K_mo) x = tau_1(t) + tau_sd(t) + tau_gust(t)

- ``x`` the motion about the mean position ``eta_0`` of
  :func:`posmoor.simulation.initial.solve_static_equilibrium` (body axes at the mean heading),
- ``M`` the plant's mass (rigid body + constant added mass), ``G`` its restoring, ``K_mo``
  the quasi-static lines' Jacobian ``-d tau/d eta`` at ``eta_0``
  (:meth:`posmoor.mooring.system.MooringSystem.stiffness_body`) or the linear slot,
- ``B = D_L + D_mo + D_Q diag(2 E|nu_r|) + B_wind``: the quadratic drag replaced by its
  stochastic (equivalent) linearisation about the relative velocity to the current,
  ``E[d(|v| v)/dv] = 2 E|v|`` for Gaussian ``v`` (Borgman 1967; Wolfram 1999), iterated on the
  slow-drift velocity it damps, and the wind's aerodynamic damping ``-dF_wind/du``,
- ``tau_1`` the first-order wave load of the case's realised components (the same ``a_k``,
  ``X_k`` as the time domain): ``x_k = H(omega_k)^-1 a_k X_k`` with
  ``H(omega) = -omega^2 M + i omega B + G + K_mo`` (Faltinsen 1990 ch. 3),
- ``tau_sd`` the difference-frequency part of Newman's approximation as the kernel has it
  (Newman 1974; Faltinsen 1990 eq. 5.47-5.49): for each pair ``j < k`` a load of amplitude
  ``a_j a_k sqrt|D_j D_k| (s_j + s_k)`` at ``omega_k - omega_j`` (``s`` the sign of D, per
  DOF); the pairs' random phases are uncorrelated, so their response variances add,
- ``tau_gust`` the wind load linearised in the gust, ``(dF_wind/dU) u'(t)`` with ``u'`` of
  the NPD spectrum (ISO 19901-1 A.7.4) over the band the time domain realises.

Variances: ``sigma^2 = sum_k |x_k|^2 / 2`` over all components (wave-frequency and
slow-drift parts reported apart); line tensions through the fairlead-tension Jacobian at
``eta_0`` (central differences of the catenary solution), ``sigma_T^2 = J Sigma J^T``.
Extremes: mean + sigma sqrt(2 ln(T / T_z)), the most probable maximum of a narrow-band
Gaussian process over the record (Rayleigh peaks; T_z = 2 pi sqrt(m0 / m2)).

Where it is not to be trusted: closed loop (the controller is in the screen only as an
opt-in linearised PID, 35-50 % low against the time domain), strong
nonlinearity of the lines (offsets near the catenary's stiffening, slack lines), drag
dominated responses far from Gaussian, and the Munk moment / current rotation in yaw, which
are left out.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import xarray as xr
from numpy.typing import NDArray

from posmoor.analysis.gaussian_maxima import MOMENTS as _MOM
from posmoor.analysis.gaussian_maxima import gaussian_mpm as _mpm
from posmoor.analysis.gaussian_maxima import stats_maxima
from posmoor.simulation import kernel as K

Array = NDArray[np.float64]

#: Finite-difference steps of the tension Jacobian: [m] for translations, [rad] for rotations.
_FD_STEP = np.array([0.05, 0.05, 0.05, 1e-4, 1e-4, 1e-4])
#: Gust band the time domain realises (posmoor.environment.wind.wind_speed_series). [Hz]
_GUST_BAND = (1.0 / 3600.0, 1.0)


@dataclass
class ScreenResult:
    """Frequency-domain estimate of one case's response.

    Attributes
    ----------
    eta_mean : (6,) array
        Static equilibrium, NED. [m, rad]
    eta_std, eta_std_wf, eta_std_lf : (6,) arrays
        Standard deviation of the motion: total, wave-frequency, low-frequency (slow drift
        and gusts), about the mean; horizontal DOFs in NED axes. [m, rad]
    tension_mean, tension_std : (n_lines,) arrays
        Fairlead tension at the mean position and its standard deviation. [N]
    tension_max, offset_max : arrays / float
        Most probable maxima over the case's record (``duration``). [N], [m]
    line_utilisation_max : float
        Largest ``tension_max / MBL`` over the lines. [-]
    roll_pitch_max : float
        Most probable largest |roll| or |pitch|. [rad]
    wall_s : float
        Time the screen took. [s]
    stats : dict
        Mean, variance and velocity variance (``m0``, ``m2`` spectral moments) of the
        processes the maxima are taken of: ``offset`` (1,), ``roll_pitch`` (2,) and
        ``tension`` (n_lines,) [m, rad, N and their squares per s^2]; with ``mbl`` (n_lines,)
        [N]. :meth:`maxima` takes them to any duration.
    """

    eta_mean: Array
    eta_std: Array
    eta_std_wf: Array
    eta_std_lf: Array
    tension_mean: Array
    tension_std: Array
    tension_max: Array
    offset_max: float
    line_utilisation_max: float
    roll_pitch_max: float
    duration: float
    notes: list[str] = field(default_factory=list)
    wall_s: float = 0.0
    stats: dict[str, tuple[Array, Array, Array]] = field(default_factory=dict)
    mbl: Array = field(default_factory=lambda: np.zeros(0))

    def maxima(self, duration: float) -> dict[str, Any]:
        """Most probable maxima over ``duration`` [s] (Rayleigh peaks, :func:`_mpm`).

        Returns ``offset_max`` [m], ``roll_pitch_max`` [rad], ``tension_max`` (n_lines,) [N]
        and ``line_utilisation_max`` [-]; the case's own duration gives the stored values.
        """
        return stats_maxima(
            {f"{k}_{q}": v for k, t in self.stats.items() for q, v in zip(_MOM, t, strict=True)},
            self.mbl,
            duration,
        )

    def row(self, duration: float | None = None) -> dict[str, float]:
        """The case's screen as a flat row (for a table); maxima over ``duration`` [s]
        (default: the case's own duration)."""
        mx: dict[str, Any] = {
            "offset_max": self.offset_max,
            "roll_pitch_max": self.roll_pitch_max,
            "tension_max": self.tension_max,
            "line_utilisation_max": self.line_utilisation_max,
        }
        if duration is not None and self.stats:
            mx = self.maxima(duration)
        tmax = np.asarray(mx["tension_max"])
        i = int(np.argmax(tmax)) if tmax.size else -1
        return {
            "surge_mean_m": float(self.eta_mean[0]),
            "surge_std_m": float(self.eta_std[0]),
            "sway_std_m": float(self.eta_std[1]),
            "yaw_std_deg": float(np.rad2deg(self.eta_std[5])),
            "maxima_over_s": float(self.duration if duration is None else duration),
            "offset_max_m": float(mx["offset_max"]),
            "line": i + 1,  # 1-based in anything a user reads
            "tension_mean_kN": float(self.tension_mean[i] / 1e3) if i >= 0 else math.nan,
            "tension_std_kN": float(self.tension_std[i] / 1e3) if i >= 0 else math.nan,
            "line_utilisation_max": float(mx["line_utilisation_max"]),
            "roll_pitch_max_deg": float(np.rad2deg(mx["roll_pitch_max"])),
            "wall_ms": 1e3 * self.wall_s,
        }


#: The moments a screened process is stored with: mean, variance (m0), velocity variance (m2).


def screen_record(res: ScreenResult) -> xr.Dataset:
    """A screened case as the store keeps it (no time dimension; ``screen_`` variables).

    The moments of :attr:`ScreenResult.stats` (so that operability takes the maxima to its
    reference duration, :func:`stats_maxima`), the mean position and the standard
    deviations per DOF, and the lines' MBL.
    """
    from posmoor.constants import DOF_NAMES

    units = {"offset": "m", "roll_pitch": "rad", "tension": "N"}
    dims = {"offset": ("screen_offset",), "roll_pitch": ("rp",), "tension": ("line",)}
    data: dict = {
        "screen_eta_mean": (("dof",), res.eta_mean, {"long_name": "static equilibrium"}),
        "screen_eta_std": (("dof",), res.eta_std, {"long_name": "std of the motion"}),
        "screen_eta_std_wf": (("dof",), res.eta_std_wf),
        "screen_eta_std_lf": (("dof",), res.eta_std_lf),
        "screen_mbl": (("line",), np.asarray(res.mbl, float), {"units": "N"}),
    }
    for k, t in res.stats.items():
        u = units[k]
        for q, v in zip(_MOM, t, strict=True):
            uq = {"mean": u, "var": f"{u}2", "m2": f"{u}2 s-2"}[q]
            data[f"screen_{k}_{q}"] = (dims[k], np.asarray(v, float), {"units": uq})
    n = int(np.asarray(res.mbl).size)
    coords = {
        "dof": ("dof", list(DOF_NAMES)),
        "line": ("line", np.arange(1, n + 1)),
        "rp": ("rp", ["roll", "pitch"]),
    }
    ds = xr.Dataset(data, coords=coords)
    ds.attrs.update({"screen_duration_s": float(res.duration), "screen_wall_s": float(res.wall_s)})
    return ds


def _expected_abs(m: Array, s: Array) -> Array:
    """E|Y| of Y ~ N(m, s^2), elementwise (s = 0 gives |m|)."""
    from scipy.special import ndtr  # the standard normal distribution, a plain ufunc

    m = np.asarray(m, float)
    s = np.asarray(s, float)
    out = np.abs(m)
    on = s > 0
    z = m[on] / s[on]
    out[on] = s[on] * math.sqrt(2.0 / math.pi) * np.exp(-0.5 * z**2) + m[on] * (
        1.0 - 2.0 * ndtr(-z)
    )
    return out


def _wind_body(plant, u: float, psi: float, nu: Array) -> Array:
    """Wind load (body axes) at wind speed u with the rig moving at nu (as the kernel)."""
    a = plant.sc[K.S_WIND_DIR] - psi
    return plant.wind_load(nu[0] - u * math.cos(a), nu[1] - u * math.sin(a))


def _variance(x: NDArray[np.complex128]) -> Array:
    """Covariance sum_k Re(x_k x_k^H) / 2 of harmonic components x (n, 6). [SI^2]"""
    return 0.5 * np.real(x.T @ np.conj(x))


def _solve(Hmat: NDArray[np.complex128], F: NDArray[np.complex128]) -> NDArray[np.complex128]:
    return np.linalg.solve(Hmat, F[..., None])[..., 0]


def _impedance(w: Array, M: Array, B: Array, C: Array, model=None) -> NDArray[np.complex128]:
    w3 = np.asarray(w, float)[:, None, None]
    H = -(w3**2) * M + 1j * w3 * B + C
    if model is not None and w3.size:
        from posmoor.control.impedance import controller_impedance

        H = H + controller_impedance(model, np.asarray(w, float))
    return H


#: Difference-frequency bins of the slow-drift load: fine below _BIN_SPLIT (the moored
#: surge/sway/yaw resonances, half-power widths ~0.005 rad/s), coarse above. [rad/s]
_BIN_FINE, _BIN_SPLIT, _BIN_COARSE = 5e-4, 0.6, 0.02


def _bin_pairs(dw: Array, F: Array) -> tuple[Array, Array]:
    """Sum the pairs' load cross-spectra F F^T / 2 into difference-frequency bins.

    Within a bin the response is ``H^-1 (sum_p F_p F_p^T / 2) H^-H`` at the bin's (load-
    weighted) mean frequency: the pair sums of Newman's load collapse to a 6 x 6 load spectrum
    per bin (Faltinsen 1990 eq. 5.47), so the solve count no longer grows with n^2.

    Returns
    -------
    omega : (nb,) array [rad/s]
    S : (nb, 6, 6) array [N^2, ...]
    """
    keep = dw > 0
    dw, F = dw[keep], F[keep]
    n_fine = int(math.ceil(_BIN_SPLIT / _BIN_FINE))
    idx = np.where(
        dw < _BIN_SPLIT,
        (dw / _BIN_FINE).astype(int),
        n_fine + ((dw - _BIN_SPLIT) / _BIN_COARSE).astype(int),
    )
    nb = int(idx.max()) + 1 if idx.size else 0
    S = np.zeros((nb, 6, 6))
    for i in range(6):  # bincount per entry: ~30x faster than np.add.at on (pairs, 6, 6)
        for j in range(i, 6):
            S[:, i, j] = S[:, j, i] = np.bincount(idx, 0.5 * F[:, i] * F[:, j], nb)
    wgt = np.einsum("pi,pi->p", F, F) + 1e-300
    wsum = np.bincount(idx, wgt, nb)
    wm = np.bincount(idx, wgt * dw, nb)
    used = wsum > 1e-300 * 10
    return wm[used] / wsum[used], S[used]


def tension_jacobian(system, eta: Array) -> tuple[Array, Array]:
    """Fairlead tensions at eta and their Jacobian dT/d eta, central differences. [N, N/m]"""

    def tens(e: Array) -> Array:
        return np.array([s.t_fair for s in system.line_states(e, _warm=False)])

    t0 = tens(eta)
    J = np.empty((t0.size, 6))
    for j in range(6):
        d = np.zeros(6)
        d[j] = _FD_STEP[j]
        J[:, j] = (tens(eta + d) - tens(eta - d)) / (2.0 * _FD_STEP[j])
    return t0, J


def screen_scenario(
    scenario, plant=None, *, iterations: int = 10, controller: bool = False
) -> ScreenResult:
    """Frequency-domain screen of one scenario (see the module notes for the model).

    Parameters
    ----------
    scenario : posmoor.scenario.models.Scenario
        A passive-mooring case (a controller in the scenario is ignored, with a note).
    plant : Plant, optional
        Its plant (:func:`posmoor.simulation.engine.build_plant`; built when omitted).
    iterations : int
        Most fixed-point iterations of the drag linearisation on the slow-drift velocity
        (stops when its std changes by less than 0.1 %). [-]
    controller : bool
        Include the scenario's PID (+ roll-pitch damping) linearised, on true states
        (:func:`posmoor.analysis.rao.controller_impedance`), in the low-frequency response
        only: an ideal wave filter keeps it out of the wave-frequency response. Observer
        lag, sensor noise, allocation and thruster dynamics are left out, and against the
        time domain (thesis-study, Hs 5 m) this underestimates surge std by ~35 % and line
        tension std by ~50 % (docs/operability-study.md): opt-in, for orientation only.
        Default off (the passive response, with a note, when the scenario has a
        controller).

    Returns
    -------
    ScreenResult
    """
    from posmoor.environment.wind import npd_spectrum
    from posmoor.simulation.initial import (
        solve_static_equilibrium,
        wave_frequency_velocity_std,
    )
    from posmoor.vessel.kinematics import Rzyx

    t0 = time.perf_counter()
    if plant is None:
        from posmoor.simulation.engine import build_plant

        plant = build_plant(scenario, 2)
    from posmoor.simulation.initial import HOLDING_MODES

    notes: list[str] = []
    ctrl = getattr(scenario, "control", None)
    holding = ctrl is not None and ctrl.mode in HOLDING_MODES
    if controller and not holding:
        raise ValueError(
            f"controller = True: the scenario's control mode is "
            f"{getattr(ctrl, 'mode', None)!r}; the linearised controller needs one of "
            f"{', '.join(HOLDING_MODES)}"
        )
    if ctrl is not None and not controller:
        notes.append(
            "closed loop: the controller is not in the screen (passive response about the "
            "controlled mean position)"
        )
    model = None
    if controller:
        from posmoor.simulation.stability import analyse_scenario

        model = analyse_scenario(scenario)[1]
        notes.append("controller: linearised PID+RPD on true states, low frequency only")
    eq = solve_static_equilibrium(scenario, plant)
    eta0 = eq.eta
    psi = float(eta0[5])
    s = plant.sc
    mats = plant.mats
    M = np.linalg.inv(mats[K.I_MINV])
    C = mats[K.I_G] + mats[K.I_GMO]
    system = plant.mooring_system
    qs = s[K.S_QS] > 0.5 and system is not None
    if qs:
        C = C + system.stiffness_body(eta0)
    B0 = mats[K.I_DL] + mats[K.I_DMO]
    DQ = mats[K.I_DQ]

    # Wind: gust load dF/dU u' and aerodynamic damping -dF/dnu, about the mean speed.
    g = np.zeros(6)
    Bw = np.zeros((6, 6))
    u_mean = float(scenario.wind.speed)
    wind_on = s[K.S_WIND_ON] > 0.5 and u_mean > 0
    if wind_on:
        du = 0.01 * u_mean
        z6 = np.zeros(6)
        g = (_wind_body(plant, u_mean + du, psi, z6) - _wind_body(plant, u_mean - du, psi, z6)) / (
            2 * du
        )
        for j in (0, 1, 5):
            d = np.zeros(6)
            d[j] = 1e-3
            Bw[:, j] = -(_wind_body(plant, u_mean, psi, d) - _wind_body(plant, u_mean, psi, -d)) / (
                2e-3
            )
    if wind_on and scenario.wind.gusts:
        lam = float(scenario.scale)
        r = lam**0.5
        f = np.geomspace(_GUST_BAND[0], _GUST_BAND[1], 600)
        S_u = npd_spectrum(f, u_mean * r) / r**2 * r  # speed / r, time / r (Froude)
        wg = 2.0 * np.pi * f * r
        dwg = np.gradient(f * r)
        amp_g = np.sqrt(2.0 * S_u * dwg)  # a_k^2 / 2 = S df
    else:
        wg = np.zeros(0)
        amp_g = np.zeros(0)

    # Waves: the realised components at the mean heading (same as the kernel).
    n = plant.omega.size
    w = np.asarray(plant.omega, float)
    a = np.asarray(plant.amp, float)
    wt = np.zeros((n, K.N_W, 6))
    if n:
        K.prepare_waves(psi, plant.headings, plant.Xre, plant.Xim, plant.Dr, plant.direction, wt)
    F1 = (
        a[:, None] * (wt[:, K.W_XRE, :] + 1j * wt[:, K.W_XIM, :])
        if s[K.S_FIRST] > 0.5
        else np.zeros((n, 6), complex)
    )
    if s[K.S_SECOND] > 0.5 and n > 1:
        D = wt[:, K.W_D, :]
        rD = np.sqrt(np.abs(D)) * a[:, None]
        sg = np.where(D >= 0.0, 1.0, -1.0)
        j, k = np.triu_indices(n, 1)
        F2 = rD[j] * rD[k] * (sg[j] + sg[k])  # (pairs, 6), amplitude at |omega_k - omega_j|
        w2, S2 = _bin_pairs(np.abs(w[k] - w[j]), F2)
        # sum frequencies: pairs at omega_j + omega_k, and s_j r_j^2 at 2 omega_j
        ws, Ss = _bin_pairs(
            np.concatenate((w[j] + w[k], 2.0 * w)), np.concatenate((F2, sg * rD**2))
        )
    else:
        w2 = ws = np.zeros(0)
        S2 = Ss = np.zeros((0, 6, 6))

    # Current relative velocity (body) and the wave-frequency velocity about it.
    vc = np.zeros(6)
    if s[K.S_CUR_SPEED] > 0:
        b = s[K.S_CUR_DIR] - psi
        vc[:2] = s[K.S_CUR_SPEED] * np.array([math.cos(b), math.sin(b)])
    sig_wf_v = wave_frequency_velocity_std(plant, psi)
    sig_lf_v = np.zeros(6)
    for _ in range(max(1, iterations)):
        sig_v = np.sqrt(sig_wf_v**2 + sig_lf_v**2)
        B = B0 + Bw + DQ @ np.diag(2.0 * _expected_abs(-vc, sig_v))
        Hi2 = np.linalg.inv(_impedance(w2, M, B, C, model)) if w2.size else np.zeros((0, 6, 6))
        cov2 = np.real(Hi2 @ S2 @ np.conj(np.swapaxes(Hi2, 1, 2)))  # (bins, 6, 6)
        xg = (
            _solve(_impedance(wg, M, B, C, model), np.outer(amp_g, g).astype(complex))
            if wg.size
            else np.zeros((0, 6))
        )
        var_v = np.diag(_variance((1j * wg)[:, None] * xg)) + np.einsum("b,bii->i", w2**2, cov2)
        new = np.sqrt(var_v)
        done = np.allclose(new, sig_lf_v, rtol=1e-3, atol=1e-9)
        sig_lf_v = new
        if done:
            break
    x1 = _solve(_impedance(w, M, B, C), F1) if n else np.zeros((0, 6), complex)

    # Covariances (m0) and those of the velocity (m2), body axes at the mean heading -> NED.
    R = Rzyx(0.0, 0.0, psi)
    T = np.eye(6)
    T[:2, :2] = R[:2, :2]

    def ned(c: Array) -> Array:
        return T @ c @ T.T

    Hs = np.linalg.inv(_impedance(ws, M, B, C)) if ws.size else np.zeros((0, 6, 6))
    cov_s = np.real(Hs @ Ss @ np.conj(np.swapaxes(Hs, 1, 2)))
    cov_wf = ned(_variance(x1) + cov_s.sum(axis=0))
    m2_wf = ned(_variance(w[:, None] * x1) + np.einsum("b,bij->ij", ws**2, cov_s))
    cov_lf = ned(cov2.sum(axis=0) + _variance(xg))
    m2_lf = ned(np.einsum("b,bij->ij", w2**2, cov2) + _variance(wg[:, None] * xg))
    cov, m2 = cov_wf + cov_lf, m2_wf + m2_lf
    std = np.sqrt(np.diag(cov))
    dur = float(scenario.duration)
    rp = _mpm(np.abs(eta0[3:5]), np.diag(cov)[3:5], np.diag(m2)[3:5], dur)

    # Offset: along the mean offset direction (or the larger horizontal axis at rest).
    r0 = float(np.hypot(eta0[0], eta0[1]))
    if r0 > 1e-6:
        e = eta0[:2] / r0
    else:
        e = np.linalg.eigh(cov[:2, :2])[1][:, -1]
    var_r = np.array([e @ cov[:2, :2] @ e])
    m2_r = np.array([e @ m2[:2, :2] @ e])
    off_max = float(_mpm(np.array([r0]), var_r, m2_r, dur)[0])

    if qs:
        t_mean, J = tension_jacobian(system, eta0)
        var_t = np.einsum("li,ij,lj->l", J, cov, J)
        m2_t = np.einsum("li,ij,lj->l", J, m2, J)
        t_std = np.sqrt(var_t)
        t_max = _mpm(t_mean, var_t, m2_t, dur)
        util = float(np.max(t_max / np.asarray(system.mbl, float)))
    else:
        t_mean = t_std = t_max = np.zeros(0)
        var_t = m2_t = np.zeros(0)
        util = math.nan
        notes.append("no quasi-static lines: no tension screen")
    stats = {
        "offset": (np.array([r0]), var_r, m2_r),
        "roll_pitch": (np.abs(eta0[3:5]), np.diag(cov)[3:5].copy(), np.diag(m2)[3:5].copy()),
        "tension": (np.asarray(t_mean, float), np.asarray(var_t, float), np.asarray(m2_t, float)),
    }
    return ScreenResult(
        eta_mean=eta0,
        eta_std=std,
        eta_std_wf=np.sqrt(np.diag(cov_wf)),
        eta_std_lf=np.sqrt(np.diag(cov_lf)),
        tension_mean=t_mean,
        tension_std=t_std,
        tension_max=t_max,
        offset_max=off_max,
        line_utilisation_max=util,
        roll_pitch_max=float(np.max(rp)),
        duration=dur,
        notes=notes,
        wall_s=time.perf_counter() - t0,
        stats=stats,
        mbl=np.asarray(system.mbl, float) if qs else np.zeros(0),
    )


#: Screened quantity of each criterion: (row key, scale from the limit's units to the row's).
_CRITERIA = {
    "offset": ("offset_max_m", 1.0),
    "line_utilisation": ("line_utilisation_max", 1.0),
    "roll_pitch_deg": ("roll_pitch_max_deg", 1.0),
}


def screen_limits(plan) -> dict[str, float]:
    """Limits a plan's screen judges against: ``screen.limits`` or the operability criteria."""
    cfg = plan.screen
    if cfg is not None and cfg.limits:
        lim = dict(cfg.limits)
    else:
        crit = (plan.operability or {}).get("criteria", {}) or {}
        if plan.operability is not None and not crit:  # the operability's default criteria
            from posmoor.analysis.operability import Criteria

            crit = Criteria().model_dump()
        lim = {k: float(v) for k, v in crit.items() if k in _CRITERIA and v is not None}
    if cfg is not None and cfg.criteria is not None:
        lim = {k: v for k, v in lim.items() if k in cfg.criteria}
    return lim


def governing_ratio(row: dict, limits: dict[str, float]) -> float:
    """Largest screened extreme / limit of a screen row over the limits (NaN: none)."""
    r = [row[_CRITERIA[k][0]] / v for k, v in limits.items() if _CRITERIA[k][0] in row]
    r = [x for x in r if np.isfinite(x)]
    return float(max(r)) if r else math.nan


def decide(row: dict, limits: dict[str, float], margin: float, closed_loop: bool) -> str:
    """``run`` when the case needs time domain, else ``pass`` or ``fail`` (clear of the band).

    A case is clear when every screened extreme is below ``(1 - margin)`` of its limit (pass)
    or one is above ``(1 + margin)`` of it (fail). Closed-loop cases and cases the screen
    could not compute always run.
    """
    if closed_loop or "error" in row or not limits:
        return "run"
    ratios = [row[_CRITERIA[k][0]] / v for k, v in limits.items()]
    if any(not np.isfinite(r) for r in ratios):
        return "run"
    if any(r > 1.0 + margin for r in ratios):
        return "fail"
    if all(r < 1.0 - margin for r in ratios):
        return "pass"
    return "run"


def judged_duration(plan) -> float | None:
    """Duration the screen's maxima are judged over [s]: the operability's reference duration
    (a 3-hour sea state) when the plan has an ``operability`` section, else None (each case's
    own duration)."""
    if plan.operability is None:
        return None
    from posmoor.analysis.operability import OperabilityConfig

    return float(OperabilityConfig(**plan.operability).reference_duration)


def _seed_axis(ex) -> int | None:
    """Position of the operability's seed axis among the plan's axes (None without one)."""
    if ex.plan.operability is None:
        return None
    from posmoor.analysis.operability import OperabilityConfig

    name = OperabilityConfig(**ex.plan.operability).axes.seed
    names = list(ex.axes)
    return names.index(name) if name in names else None


def screen_plan(
    ex, margin: float | None = None, results: dict | None = None, closed_loop: bool = True
) -> list[dict]:
    """Screen every case of an expanded plan (:func:`posmoor.batch.plan.expand`).

    With an ``operability`` section the maxima are judged over its reference duration (the
    duration operability takes the time-domain extremes to), and the seeds of a sea state,
    heading and mode are cleared together: a case is cleared only when every seed of its
    cell is cleared with the same verdict (else all of them run in time domain), so that
    operability judges each cell from one kind of estimate.

    Parameters
    ----------
    ex : ExpandedPlan
    margin : float, optional
        Overrides ``screen.margin`` (default 0.2 without a ``screen`` section). [-]
    results : dict, optional
        Filled with ``hash -> ScreenResult`` of every case the screen computed.
    closed_loop : bool
        Also compute the (passive) screen of closed-loop cases, for orientation; they run in
        time domain either way. False saves the screen's time on them (a batch run).

    Returns
    -------
    list of dict
        One row per case: ``hash``, ``label``, the :meth:`ScreenResult.row` values (or
        ``error``), and ``decision`` (``run``, ``pass`` or ``fail``, :func:`decide`).
    """
    cfg = ex.plan.screen
    m = float(margin if margin is not None else (cfg.margin if cfg is not None else 0.2))
    limits = screen_limits(ex.plan)
    dur = judged_duration(ex.plan)
    rows = []
    for c in ex.cases:
        row: dict = {"hash": c.hash, "label": c.label}
        closed = getattr(c.scenario, "control", None) is not None
        if closed_loop or not closed:
            try:
                res = screen_scenario(c.scenario)
                row.update(res.row(dur))
                if results is not None:
                    results[c.hash] = res
            except Exception as e:  # noqa: BLE001 - a case the screen cannot judge runs in full
                row["error"] = f"{type(e).__name__}: {e}"
        row["closed_loop"] = closed
        row["ratio"] = governing_ratio(row, limits) if "error" not in row else math.nan
        row["decision"] = decide(row, limits, m, closed) if "offset_max_m" in row else "run"
        rows.append(row)
    ax = _seed_axis(ex)
    if ax is not None:  # a cell's seeds are cleared together or not at all
        cells: dict[tuple, set[str]] = {}
        for c, r in zip(ex.cases, rows, strict=True):
            cells.setdefault(c.index[:ax] + c.index[ax + 1 :], set()).add(r["decision"])
        for c, r in zip(ex.cases, rows, strict=True):
            got = cells[c.index[:ax] + c.index[ax + 1 :]]
            if len(got) > 1:
                r["decision"] = "run"
    return rows


def check_subset(ex, rows: list[dict], n: int) -> set[str]:
    """Hashes of the screen-decided cases that also run in time domain to check the screen.

    The ``n`` decided cells (cases, without an operability seed axis) nearest the margin:
    the passes with the largest screened ratio to the limit and the fails with the smallest,
    taken alternately (a pass first), so that the check is where the screen is least sure.
    All seeds of a chosen cell run, so that operability judges it from time domain alone.
    """
    if n <= 0:
        return set()
    ax = _seed_axis(ex)

    def cell(c) -> tuple:
        return c.index if ax is None else c.index[:ax] + c.index[ax + 1 :]

    cells: dict[tuple, list] = {}
    for c, r in zip(ex.cases, rows, strict=True):
        if r["decision"] in ("pass", "fail"):
            cells.setdefault(cell(c), []).append((c.hash, r))
    by = {"pass": [], "fail": []}
    for key, members in cells.items():
        d = members[0][1]["decision"]
        ratios = [m[1]["ratio"] for m in members]
        worst = max(ratios) if d == "pass" else min(ratios)  # nearest the band
        by[d].append((abs(worst - 1.0), key))
    for d in by:
        by[d].sort()
    chosen: list[tuple] = []
    order = ["pass", "fail"]
    i = 0
    while len(chosen) < n and (by["pass"] or by["fail"]):
        d = order[i % 2]
        if by[d]:
            chosen.append(by[d].pop(0)[1])
        i += 1
    keep = set(chosen)
    return {h for key, members in cells.items() if key in keep for h, _ in members}


def write_table(rows: list[dict], path) -> None:
    """Write screen rows as CSV (one line per case, the union of the rows' keys)."""
    import csv
    from pathlib import Path

    p = Path(path)
    p.parent.mkdir(parents=True, exist_ok=True)
    keys: list[str] = []
    for r in rows:
        keys += [k for k in r if k not in keys]
    with p.open("w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=keys)
        w.writeheader()
        w.writerows(rows)
