"""Wind: NPD/ISO 19901-1 gust spectrum and profile, gust time series, wind loads (thesis eq. 2.11).

The loads are the force and moment ON the rig in the body frame about CO (docs/conventions.md), with
coefficients tabulated against the angle the relative wind comes from (clockwise from the bow).
"""

from __future__ import annotations

import math
from importlib import resources
from pathlib import Path

import numpy as np
from numba import njit
from numpy.typing import ArrayLike, NDArray

from posmoor.constants import RHO_AIR

Array = NDArray[np.float64]

# NPD (Andersen and Lovseth) model: ISO 19901-1:2015 Annex A.7.4; DNV-RP-C205 (2010) sec. 2.3.
_NPD_N = 0.468
_T0 = 3600.0  # reference averaging period of U0 [s]

COEFFICIENT_NAMES = ("C_X", "C_Y", "C_Z", "C_K", "C_M", "C_N")
_BUILTIN = {"semisub-default": "wind_coefficients_semisub.yaml"}


def npd_spectrum(f: ArrayLike, u10: float, z: float = 10.0) -> Array:
    """NPD (Froya) spectrum of the longitudinal gust component.

    ``S(f) = 320 (U0/10)^2 (z/10)^0.45 / (1 + ft^n)^(5/(3n))``,
    ``ft = 172 f (z/10)^(2/3) (U0/10)^(-3/4)``, n = 0.468.

    Parameters
    ----------
    f : array_like
        Frequency, >= 0. [Hz]
    u10 : float
        1-hour mean wind speed U0 at 10 m above sea level. [m/s]
    z : float, optional
        Height above sea level. [m]

    Returns
    -------
    ndarray
        One-sided spectral density of the wind speed at height z. [m^2/s^2/Hz]

    References
    ----------
    Andersen, O.J. and Lovseth, J. (1992, 2006); ISO 19901-1:2015, Annex A.7.4 (NPD
    spectrum); DNV-RP-C205 (2010), sec. 2.3 (Froya spectrum).
    """
    fa = np.asarray(f, dtype=float)
    ft = 172.0 * fa * (z / 10.0) ** (2.0 / 3.0) * (u10 / 10.0) ** -0.75
    a = 320.0 * (u10 / 10.0) ** 2 * (z / 10.0) ** 0.45
    return a / (1.0 + ft**_NPD_N) ** (5.0 / (3.0 * _NPD_N))


def npd_variance(u10: float, z: float = 10.0) -> float:
    """Variance of the NPD spectrum over 0 <= f < inf, in closed form.

    With p = 5/(3n), ``int_0^inf (1 + x^n)^-p dx = Gamma(1 + 1/n) Gamma(p - 1/n) / Gamma(p)``
    (a Beta integral), so sigma^2 = S(0) / b times that, b = 172 (z/10)^(2/3) (U0/10)^(-3/4).

    Parameters
    ----------
    u10 : float
        1-hour mean wind speed at 10 m. [m/s]
    z : float, optional
        Height above sea level. [m]

    Returns
    -------
    float
        sigma_u^2 of the gust spectrum. [m^2/s^2]

    Notes
    -----
    It is not I_u(z) U(z) squared: at U0 = 20 m/s, z = 10 m the spectrum gives
    sigma = 2.66 m/s against I_u U = 2.23 m/s; the standard fits them separately.
    """
    n = _NPD_N
    p = 5.0 / (3.0 * n)
    shape = math.exp(math.lgamma(1.0 + 1.0 / n) + math.lgamma(p - 1.0 / n) - math.lgamma(p))
    s0 = 320.0 * (u10 / 10.0) ** 2 * (z / 10.0) ** 0.45
    b = 172.0 * (z / 10.0) ** (2.0 / 3.0) * (u10 / 10.0) ** -0.75
    return s0 / b * shape


def npd_turbulence_intensity(u10: float, z: float = 10.0) -> float:
    """NPD turbulence intensity ``I_u = 0.06 (1 + 0.043 U0) (z/10)^-0.22``. [-]

    References
    ----------
    ISO 19901-1:2015, Annex A.7.4; DNV-RP-C205 (2010), sec. 2.3 (Froya profile).
    """
    return 0.06 * (1.0 + 0.043 * u10) * (z / 10.0) ** -0.22


def npd_mean_speed(u10: float, z: float = 10.0, t_avg: float = 3600.0) -> float:
    """NPD wind profile: mean speed at height z over averaging time t_avg.

    ``U(z, t) = U0 (1 + C ln(z/10)) (1 - 0.41 I_u(z) ln(t/t0))``,
    ``C = 5.73e-2 sqrt(1 + 0.148 U0)``, t0 = 3600 s.

    Parameters
    ----------
    u10 : float
        1-hour mean wind speed U0 at 10 m. [m/s]
    z : float, optional
        Height above sea level. [m]
    t_avg : float, optional
        Averaging time, 0 < t_avg <= 3600 (the formula holds below the reference period). [s]

    Returns
    -------
    float
        Mean wind speed U(z, t_avg). [m/s]

    References
    ----------
    ISO 19901-1:2015, Annex A.7.4; DNV-RP-C205 (2010), sec. 2.3 (Froya profile).
    """
    if not 0.0 < t_avg <= _T0:
        raise ValueError(f"t_avg = {t_avg!r} is invalid: allowed range is (0, 3600] s")
    c = 5.73e-2 * math.sqrt(1.0 + 0.148 * u10)
    iu = npd_turbulence_intensity(u10, z)
    return u10 * (1.0 + c * math.log(z / 10.0)) * (1.0 - 0.41 * iu * math.log(t_avg / _T0))


def wind_speed_series(
    t: ArrayLike,
    u10: float,
    rng: np.random.Generator,
    z: float = 10.0,
    n_components: int = 300,
    f_min: float = 1.0 / 3600.0,
    f_max: float = 1.0,
    method: str = "direct",
) -> Array:
    """Gusting wind speed U(t) at height z: 1-hour mean plus NPD harmonics.

    ``U(t) = U(z, 1 h) + sum_k sqrt(2 S(f_k) df_k) cos(2 pi f_k t + eps_k)``.

    Parameters
    ----------
    t : array_like
        Time instants. [s]
    u10 : float
        1-hour mean wind speed at 10 m. [m/s]
    rng : numpy.random.Generator
        Random source; draws N frequency uniforms, then N phases (fixed order).
    z : float, optional
        Height above sea level. [m]
    n_components : int, optional
        Number of harmonics. [-]
    f_min, f_max : float, optional
        Band realised. The default f_min = 1/3600 Hz leaves out fluctuations slower than the
        1-hour averaging period, which belong to the mean; f_max = 1 Hz is above anything a
        moored rig responds to. [Hz]
    method : {"direct", "rotation"}, optional
        How the sum is evaluated: "direct" (a cosine per harmonic and instant) or, for
        equally spaced ``t``, "rotation" (each harmonic's phasor advanced by its rotation
        per time step, re-evaluated exactly every 256 instants: the same realisation, 20x
        faster, differing from "direct" by round-off, 1e-11 m/s over 3 hours; scenario key
        ``wind.gust_sum``). Unequally spaced ``t`` are always summed directly.

    Returns
    -------
    ndarray
        Wind speed, same shape as `t`. [m/s]

    Notes
    -----
    The band is cut into equal *logarithmic* bins, one frequency drawn uniformly in each (no
    repetition period): the NPD spectrum is flat below about 0.005 Hz and falls as f^-5/3
    above, so equal linear bins would put almost all components where there is no energy.
    The sample variance of a long record is sum(a_k^2)/2, the integral of S over the band.

    References
    ----------
    ISO 19901-1:2015, Annex A.7.4; Shinozuka, M. and Jan, C.-M. (1972), "Digital simulation of
    random processes and its applications", J. Sound Vib. 25(1).
    """
    if not 0.0 < f_min < f_max:
        raise ValueError(f"f_min = {f_min!r}, f_max = {f_max!r} are invalid: 0 < f_min < f_max")
    n = int(n_components)
    edges = np.geomspace(f_min, f_max, n + 1)
    df = np.diff(edges)
    freq = edges[:-1] + rng.random(n) * df
    phase = rng.uniform(0.0, 2.0 * np.pi, n)
    amp = np.sqrt(2.0 * npd_spectrum(freq, u10, z) * df)
    tt = np.asarray(t, dtype=float)
    flat = np.ascontiguousarray(tt.ravel())
    out = np.empty_like(flat)
    omega = 2.0 * np.pi * freq
    if method not in ("direct", "rotation"):
        raise ValueError(f"method = {method!r} is invalid: allowed 'direct' or 'rotation'")
    h = float(flat[1] - flat[0]) if flat.size > 1 else 0.0
    k = np.arange(flat.size)
    uniform = flat.size > 1 and np.all(np.abs(flat - (flat[0] + k * h)) <= 1e-9 * max(1.0, h))
    if method == "rotation" and uniform:
        # equally spaced instants (a simulation's half steps): the same sum by phasor rotation
        _harmonic_sum_uniform(flat, h, omega, phase, amp, out)
    else:
        # Time blocks keep the (time x component) matrix small for long records.
        for i in range(0, flat.size, 8192):
            blk = flat[i : i + 8192]
            out[i : i + 8192] = np.cos(np.outer(blk, omega) + phase) @ amp
    return npd_mean_speed(u10, z, _T0) + out.reshape(tt.shape)


#: Samples between exact re-evaluations of the phasors in :func:`_harmonic_sum_uniform`.
_RESYNC = 256


@njit(cache=True)
def _harmonic_sum_uniform(t, h, omega, phase, amp, out):
    """``out[j] = sum_k amp_k cos(omega_k t_j + phase_k)`` for equally spaced ``t`` (step h).

    The phasor of each harmonic is advanced by its rotation ``exp(i omega_k h)`` (two
    multiply-adds per harmonic and sample instead of a cosine), and evaluated exactly again
    every ``_RESYNC`` samples at the block's own instant ``t_j``, so that round-off cannot
    accumulate: the difference to the direct sum stays at a few 1e-15 of the amplitude
    (tests/environment/test_wind.py). Written by hand: the direct sum over a 3-hour record at
    the half steps is 65 million cosines; the FFT would need equally spaced frequencies (a
    repetition period) and another realisation.
    """
    n = omega.size
    c = np.empty(n)
    s = np.empty(n)
    cr = np.cos(omega * h)
    sr = np.sin(omega * h)
    for j0 in range(0, t.size, _RESYNC):
        for k in range(n):
            ph = omega[k] * t[j0] + phase[k]
            c[k] = amp[k] * math.cos(ph)
            s[k] = amp[k] * math.sin(ph)
        for j in range(j0, min(j0 + _RESYNC, t.size)):
            acc = 0.0
            for k in range(n):
                ck = c[k]
                acc += ck
                c[k] = ck * cr[k] - s[k] * sr[k]
                s[k] = s[k] * cr[k] + ck * sr[k]
            out[j] = acc


def load_wind_coefficients(name_or_path: str | Path = "semisub-default") -> dict:
    """Wind-force coefficients against the relative-wind angle, from a YAML table.

    Parameters
    ----------
    name_or_path : str or Path, optional
        A built-in name (``"semisub-default"``, see
        ``posmoor/data/wind_coefficients_semisub.yaml`` for its source and assumptions) or
        the path of a YAML file with keys ``angle_deg`` (0 to 360, increasing) and C_X, C_Y,
        C_Z, C_K, C_M, C_N.

    Returns
    -------
    dict
        ``"angle"``: (n,) grid of gamma_rw [rad], the direction the relative wind comes
        from, clockwise from the bow (0 = head wind); ``"C_X"`` ... ``"C_N"``: (n,) arrays [-];
        ``"C"``: the same stacked as a (6, n) array for :func:`wind_load_kernel`; ``"name"``.

    Raises
    ------
    ValueError
        If the table does not span 0 to 360 degrees or an array has the wrong length.
    """
    from posmoor.errors import VesselError
    from posmoor.safe_yaml import load_yaml_file, load_yaml_text

    key = str(name_or_path)
    if key in _BUILTIN:
        text = resources.files("posmoor").joinpath("data", _BUILTIN[key]).read_text()
        raw = load_yaml_text(text, key, VesselError)
    else:
        raw = load_yaml_file(Path(name_or_path), VesselError, "wind coefficient file")
    missing = [
        k for k in ("angle_deg", *COEFFICIENT_NAMES) if not isinstance(raw, dict) or k not in raw
    ]
    if missing:
        raise VesselError(
            f"wind coefficients: keys {', '.join(missing)} are missing; allowed: a mapping with "
            f"angle_deg and {', '.join(COEFFICIENT_NAMES)}",
            key,
        )
    angle_deg = np.asarray(raw["angle_deg"], dtype=float)
    if angle_deg[0] != 0.0 or angle_deg[-1] != 360.0 or np.any(np.diff(angle_deg) <= 0.0):
        raise ValueError(
            f"angle_deg in {key!r} is invalid: it must increase from 0 to 360 (inclusive)"
        )
    out: dict = {"name": raw.get("name", key), "angle": np.radians(angle_deg)}
    for c in COEFFICIENT_NAMES:
        arr = np.asarray(raw[c], dtype=float)
        if arr.shape != angle_deg.shape:
            raise ValueError(f"{c} in {key!r} has {arr.size} values, angle_deg {angle_deg.size}")
        out[c] = arr
    out["C"] = np.vstack([out[c] for c in COEFFICIENT_NAMES])
    return out


def relative_wind_angle(u_rw: ArrayLike, v_rw: ArrayLike) -> Array:
    """Angle gamma_rw the relative wind comes from, clockwise from the bow, in [0, 2 pi).

    With ``u_rw = u - u_w``, ``v_rw = v - v_w`` (vessel minus wind velocity, body axes), the
    air flows past the rig along -(u_rw, v_rw), so it comes from atan2(v_rw, u_rw). This is
    minus Fossen's (2021, sec. 10.1) counter-clockwise gamma_rw. [rad]
    """
    gam = np.mod(np.arctan2(np.asarray(v_rw, float), np.asarray(u_rw, float)), 2.0 * np.pi)
    # mod() of a tiny negative angle rounds to exactly 2 pi; fold it back to 0.
    return np.where(gam >= 2.0 * np.pi, 0.0, gam)


def wind_load(
    u_rw: ArrayLike,
    v_rw: ArrayLike,
    coeffs: dict,
    AF: float,
    AL: float,
    HF: float,
    HL: float,
    Loa: float,
    rho_air: float = RHO_AIR,
) -> Array:
    """Wind force and moment on the rig, thesis eq. 2.11 (vectorised).

    ``tau = 1/2 rho_a V_rw^2 [C_X A_F, C_Y A_L, C_Z A_F, C_K A_L H_L, C_M A_F H_F,
    C_N A_L L_oa]`` with V_rw^2 = u_rw^2 + v_rw^2 and C_i(gamma_rw) linearly interpolated.

    Parameters
    ----------
    u_rw, v_rw : array_like
        Relative wind velocity in body axes, ``u - u_wind``, ``v - v_wind`` (wind velocity
        from :func:`posmoor.environment.current.current_velocity_body`). [m/s]
    coeffs : dict
        From :func:`load_wind_coefficients`.
    AF, AL : float
        Frontal and lateral projected wind areas. [m^2]
    HF, HL : float
        Heights of their centroids above the waterline. [m]
    Loa : float
        Length overall. [m]
    rho_air : float, optional
        Air density. [kg/m^3]

    Returns
    -------
    ndarray
        Shape ``broadcast(u_rw, v_rw).shape + (6,)``: [X, Y, Z, K, M, N] on the rig, body
        frame about CO. [N, N m]

    References
    ----------
    Thesis eq. 2.11; Fossen (2021), sec. 10.1.
    """
    u = np.asarray(u_rw, dtype=float)
    v = np.asarray(v_rw, dtype=float)
    gam = relative_wind_angle(u, v)
    q = 0.5 * rho_air * (u**2 + v**2)
    scale = (AF, AL, AF, AL * HL, AF * HF, AL * Loa)
    cols = [
        np.interp(gam, coeffs["angle"], coeffs[c]) * s
        for c, s in zip(COEFFICIENT_NAMES, scale, strict=True)
    ]
    return q[..., None] * np.stack(cols, axis=-1)


@njit(cache=True)
def wind_load_kernel(
    u_rw: float,
    v_rw: float,
    angle_grid: Array,
    C: Array,
    AF: float,
    AL: float,
    HF: float,
    HL: float,
    Loa: float,
    rho_air: float,
) -> Array:
    """Scalar njit core of :func:`wind_load` for the numba time loop (thesis eq. 2.11).

    Parameters are those of :func:`wind_load`, with ``angle_grid = coeffs["angle"]`` [rad]
    (0 to 2 pi inclusive) and ``C = coeffs["C"]``, a (6, n) array in the order C_X, C_Y, C_Z,
    C_K, C_M, C_N. Returns the (6,) load [N, N m] on the rig, body frame about CO.
    """
    gam = math.atan2(v_rw, u_rw)
    if gam < 0.0:
        gam += 2.0 * math.pi
    q = 0.5 * rho_air * (u_rw * u_rw + v_rw * v_rw)
    tau = np.empty(6)
    tau[0] = q * np.interp(gam, angle_grid, C[0]) * AF
    tau[1] = q * np.interp(gam, angle_grid, C[1]) * AL
    tau[2] = q * np.interp(gam, angle_grid, C[2]) * AF
    tau[3] = q * np.interp(gam, angle_grid, C[3]) * AL * HL
    tau[4] = q * np.interp(gam, angle_grid, C[4]) * AF * HF
    tau[5] = q * np.interp(gam, angle_grid, C[5]) * AL * Loa
    return tau
