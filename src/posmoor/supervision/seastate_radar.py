"""Sea state from a wave radar's elevation record (issue 13): Hs, Tp and mean direction.

- **Hs = 4 sqrt(m0)**, m0 the variance of the window's elevation (mean of the points) less the
  radar's white-noise variance. For a Gaussian sea the estimate has ``m0_hat / m0 ~ chi2_nu /
  nu`` with the equivalent degrees of freedom ``nu = T m0^2 / (pi int S^2 d omega)`` (S one-sided
  per rad/s over the record length T; Bendat and Piersol 2010, sec. 8.2: nu = 2 B T for a
  band B [Hz]); :func:`hs_dof` gives it and the tests check the estimate against that bound.
- **Tp** by the Whittle maximum likelihood fit of a JONSWAP spectrum (the estimated Hs, gamma
  the DNV default from Hs and Tp or the configured one) to the Welch spectrum (Hann segments,
  50 % overlap) over the wave band, with the model seen through the Hann window's spectral
  kernel (a peaked JONSWAP is widened by the window; without it Tp is biased). Its
  asymptotic std is the inverse Fisher information ``(sum_j nu_j / (2 B_e) (d ln S_j /
  d Tp)^2)^-1/2`` (:func:`tp_std`; ``nu_j`` the Welch dof per bin, ``B_e = 1.5`` the Hann
  window's equivalent noise bandwidth in bins, which counts correlated neighbours once).
- **Mean direction** with three or more points not on a line: a long-crested component seen
  at points p and q has the cross-spectrum phase ``arg P_pq = -k . (r_q - r_p)`` (the
  convention ``P_pq = conj(Z_p) Z_q``); the wavevector k of each bin in the band is the
  least-squares solution over the baselines, kept where ``|k| D < pi`` (D the longest
  baseline: no phase wrapping), and the mean going-to direction is the energy-weighted
  circular mean of the bins' directions (for a spread sea the cross-spectrum phase points
  along the mean direction of each frequency when ``kD`` is small).

Missing samples (dropouts) are bridged by linear interpolation up to ``max_gap``; a window
with a longer gap or more than 10 % missing gives no new estimate (the last one is kept).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numpy.typing import NDArray
from scipy.optimize import minimize_scalar
from scipy.signal import csd, welch

from posmoor.environment.spectra import dnv_gamma, jonswap
from posmoor.environment.waves import wavenumber
from posmoor.signals import U_POS6, Bus, Port, Signal
from posmoor.supervision.config import SeaStateRadarConfig

Array = NDArray[np.float64]

#: Equivalent noise bandwidth of the Hann window [bins] (Harris 1978, table 1).
HANN_ENBW = 1.5
#: Bins of the Tp fit: where the spectrum holds at least this share of its peak [-]. The
#: tails carry little information on Tp and are where a real record departs from JONSWAP
#: (swell, a truncated realisation: posmoor's seas leave out the 0.5 % of energy outside
#: their band, which a Whittle fit over the tails took for a lower Tp, -4 %).
PEAK_SHARE = 0.05
#: Largest share of missing samples in a window that still gives an estimate [-].
MISSING_MAX = 0.1


def hs_dof(omega: Array, S: Array, duration: float) -> float:
    """Equivalent chi-square degrees of freedom of m0 estimated from a record of a Gaussian
    sea, ``nu = T m0^2 / (pi int S^2 d omega)`` (one-sided S per rad/s). [-]

    Parameters
    ----------
    omega : (N,) array
        Uniform grid covering the spectrum. [rad/s]
    S : (N,) array
        Wave spectrum. [m^2 s/rad]
    duration : float
        Record length T. [s]
    """
    m0 = float(np.trapezoid(S, omega))
    return float(duration * m0**2 / (math.pi * np.trapezoid(S**2, omega)))


def fill_gaps(z: Array, sample_time: float, max_gap: float) -> Array | None:
    """Linear interpolation over missing (NaN) samples of each column, or None when a gap is
    longer than ``max_gap`` [s] or more than 10 % of the samples are missing."""
    z = np.array(z, dtype=float, copy=True)
    if z.ndim == 1:
        z = z[:, None]
    n = z.shape[0]
    idx = np.arange(n)
    for j in range(z.shape[1]):
        bad = ~np.isfinite(z[:, j])
        if not bad.any():
            continue
        if bad.mean() > MISSING_MAX or bad.all():
            return None
        # longest run of missing samples
        edges = np.diff(np.concatenate([[0], bad.astype(np.int8), [0]]))
        runs = np.flatnonzero(edges == -1) - np.flatnonzero(edges == 1)
        if runs.max() * sample_time > max_gap + 1e-9:
            return None
        z[bad, j] = np.interp(idx[bad], idx[~bad], z[~bad, j])
    return z


def _hann_kernel(segment_n: int, sample_time: float) -> tuple[Array, Array]:
    """Offsets [rad/s] and weights of the Hann window's spectral kernel |W(d omega)|^2 (the
    expected Welch estimate is the true spectrum convolved with it; Bendat and Piersol 2010,
    sec. 11.5)."""
    dw = 2.0 * np.pi / (segment_n * sample_time)
    d = np.linspace(-3.0, 3.0, 25) * dw
    hann = np.hanning(segment_n + 1)[:-1]
    t = np.arange(segment_n) * sample_time
    K = np.abs(np.exp(-1j * np.outer(d, t)) @ hann) ** 2
    return d, K / K.sum()


class RadarSeaState:
    """Windowed sea-state estimate from radar records (stateless: :meth:`estimate`).

    Parameters
    ----------
    config : SeaStateRadarConfig
    sample_time : float
        The radar's sample interval. [s]
    points_body : (n, 2) array
        Radar points [x, y] in the radar's frame. [m]
    noise_std : float
        The radar's white-noise std (its variance is taken off m0). [m]
    depth : float
        Water depth, for the wavenumber of the direction fit. [m]
    """

    def __init__(
        self,
        config: SeaStateRadarConfig,
        sample_time: float,
        points: Array,
        noise_std: float,
        depth: float,
    ):
        self.config = c = config
        self.sample_time = float(sample_time)
        self.points = np.asarray(points, dtype=float).reshape(-1, 2)
        self.noise_var = float(noise_std) ** 2
        self.depth = float(depth)
        self.nseg = int(round(c.segment / self.sample_time))
        self._d, self._K = _hann_kernel(self.nseg, self.sample_time)
        # direction needs two independent baselines from the first point
        b = self.points[1:] - self.points[0]
        self.has_direction = b.shape[0] >= 2 and np.linalg.matrix_rank(b, tol=1e-6) == 2
        pairs = [(p, q) for p in range(len(self.points)) for q in range(p + 1, len(self.points))]
        self._pairs = pairs
        self._span = max(
            (float(np.hypot(*(self.points[q] - self.points[p]))) for p, q in pairs), default=0.0
        )

    # -- pieces ---------------------------------------------------------------------------
    def spectrum(self, z: Array) -> tuple[Array, Array]:
        """Welch spectrum per rad/s of each point, averaged over the points. [rad/s, m^2 s/rad]"""
        f, p = welch(z, fs=1.0 / self.sample_time, nperseg=self.nseg, axis=0)
        return 2.0 * np.pi * f, np.mean(np.atleast_2d(p.T), axis=0) / (2.0 * np.pi)

    def welch_dof(self, n_samples: int) -> float:
        """Degrees of freedom of one Welch bin: 2 K / (1 + 2 c^2), K the 50 %-overlap Hann
        segments, c = 0.167 their correlation (Welch 1967). [-]"""
        k = (n_samples - self.nseg) // (self.nseg // 2) + 1
        return 2.0 * k / (1.0 + 2.0 * 0.167**2)

    def _model(self, omega: Array, hs: float, tp: float) -> Array:
        """Expected Welch estimate of a JONSWAP sea plus the radar noise floor. [m^2 s/rad]"""
        c = self.config
        g = c.gamma if c.gamma is not None else dnv_gamma(max(hs, 0.1), tp)
        wf = np.maximum(omega[:, None] + self._d[None, :], 1e-3)
        S = jonswap(wf, hs, tp, g) @ self._K
        return S + self.noise_var * self.sample_time / math.pi

    def fit_tp(self, omega: Array, P: Array, hs: float) -> float:
        """Whittle maximum-likelihood Tp on the band's Welch bins. [s]"""
        c = self.config
        band = (omega >= c.omega_min) & (omega <= c.omega_max)
        band &= P >= PEAK_SHARE * np.max(P[band])
        w, Pb = omega[band], P[band]

        def nll(tp: float) -> float:
            S = self._model(w, hs, tp)
            return float(np.sum(np.log(S) + Pb / S))

        tps = np.linspace(c.tp_min, c.tp_max, 45)
        j = int(np.argmin([nll(t) for t in tps]))
        lo, hi = tps[max(j - 1, 0)], tps[min(j + 1, tps.size - 1)]
        return float(minimize_scalar(nll, bounds=(lo, hi), method="bounded").x)

    def tp_std(self, hs: float, tp: float, n_samples: int) -> float:
        """Asymptotic std of the Whittle Tp [s] for a JONSWAP sea (hs, tp): the inverse Fisher
        information over the band's Welch bins (module docstring)."""
        c = self.config
        f = np.fft.rfftfreq(self.nseg, d=self.sample_time) * 2.0 * np.pi
        w = f[(f >= c.omega_min) & (f <= c.omega_max)]
        S = self._model(w, hs, tp)
        w = w[S >= PEAK_SHARE * S.max()]
        e = 1e-4 * tp
        dl = (np.log(self._model(w, hs, tp + e)) - np.log(self._model(w, hs, tp - e))) / (2 * e)
        info = self.welch_dof(n_samples) / (2.0 * HANN_ENBW) * float(np.sum(dl**2))
        return 1.0 / math.sqrt(info)

    def direction(self, z: Array, psi: float) -> float:
        """Mean going-to direction [rad, clockwise from North] from the points' cross-spectra
        (NaN without three points off a line). ``psi``: the rig heading for body-frame
        points (0 for earth-fixed ones). [rad]"""
        if not self.has_direction:
            return math.nan
        c = self.config
        cs, sn = math.cos(psi), math.sin(psi)
        R = np.array([[cs, -sn], [sn, cs]])
        r = self.points @ R.T  # NED baselines (the translation cancels in the phases)
        fs = 1.0 / self.sample_time
        B = np.array([r[q] - r[p] for p, q in self._pairs])  # (npair, 2)
        ph, mag = [], []
        for p, q in self._pairs:
            f, P = csd(z[:, p], z[:, q], fs=fs, nperseg=self.nseg)
            ph.append(np.angle(P))  # = -k . (r_q - r_p)
            mag.append(np.abs(P))
        wts = np.mean(mag, axis=0)  # the bins' energy weights
        omega = 2.0 * np.pi * f
        kmag = wavenumber(np.maximum(omega, 1e-6), self.depth)
        ok = (omega >= c.omega_min) & (omega <= c.omega_max) & (kmag * self._span < np.pi)
        if not np.any(ok):
            return math.nan
        Ph = -np.array(ph)[:, ok]  # (npair, nb): k . b
        k, *_ = np.linalg.lstsq(B, Ph, rcond=None)  # (2, nb) wavevector per bin, NED
        ang = np.arctan2(k[1], k[0])
        wt = wts[ok]
        return float(
            np.mod(math.atan2(np.sum(wt * np.sin(ang)), np.sum(wt * np.cos(ang))), 2 * np.pi)
        )

    def estimate(self, z: Array, psi: float = 0.0) -> Array:
        """[Hs [m], Tp [s], going-to direction [rad]] from one window (n, n_points) of
        elevations [m]; NaN where the window cannot give one (gaps)."""
        zf = fill_gaps(z, self.sample_time, self.config.max_gap)
        if zf is None:
            return np.full(3, np.nan)
        zc = zf - zf.mean(axis=0)
        m0 = max(float(np.mean(np.var(zc, axis=0))) - self.noise_var, 0.0)
        hs = 4.0 * math.sqrt(m0)
        omega, P = self.spectrum(zc)
        tp = self.fit_tp(omega, P, hs) if hs > 0.0 else math.nan
        return np.array([hs, tp, self.direction(zc, psi)])


class SeaStateRadarBlock:
    """The radar sea-state estimate as a block (``detection.sea_state_radar``).

    Reads ``y_wave_radar`` (n_points) [m] at the radar's sample time and, for body-frame
    points, the measured heading (``y_position[5]``); every ``update_interval`` once a window
    is full, writes Hs [m], Tp [s] and the mean going-to direction [rad, clockwise from North]
    (NaN until then or without three points). With ``detection.sea_state`` in the same run the
    outputs are ``hs_radar``, ``tp_radar``, ``wave_direction_radar`` (the motion-based block
    reads them and, with ``replace_motion_estimate``, writes them as its own ``hs``...);
    alone they are ``hs``, ``tp``, ``wave_direction``.
    """

    name = "sea_state_radar"
    STATE = ("buf", "psi", "count", "estimate", "t_estimate")

    def __init__(
        self,
        config: SeaStateRadarConfig,
        est: RadarSeaState,
        body_frame: bool,
        standalone: bool,
    ):
        self.config = config
        self.est = est
        self.sample_time = est.sample_time
        self.body_frame = bool(body_frame)
        self.nbuf = int(round(config.window / est.sample_time))
        n = est.points.shape[0]
        self.inputs = {"y_wave_radar": Port((n,), "m")}
        if self.body_frame:
            self.inputs["y_position"] = Port((6,), U_POS6)
        sfx = "" if standalone else "_radar"
        self.names = (f"hs{sfx}", f"tp{sfx}", f"wave_direction{sfx}")
        self.outputs = {
            self.names[0]: Signal((), (), "m", "significant wave height from the wave radar"),
            self.names[1]: Signal((), (), "s", "spectral peak period from the wave radar"),
            self.names[2]: Signal(
                (), (), "rad", "mean wave direction from the wave radar, going-to, clockwise "
                "from North",
            ),
        }  # fmt: skip

    def reset(self, t0: float, bus: Bus) -> None:
        n = self.est.points.shape[0]
        self.buf = np.full((self.nbuf, n), np.nan)
        self.psi = np.zeros(self.nbuf)
        self.count = np.zeros(1)
        self.estimate = np.full(3, np.nan)
        self.t_estimate = np.full(1, -np.inf)
        for k in self.names:
            bus[k] = np.nan

    def update(self, t: float, bus: Bus) -> None:
        c = int(self.count[0])
        i = c % self.nbuf
        self.buf[i] = bus["y_wave_radar"]
        self.psi[i] = float(bus["y_position"][5]) if self.body_frame else 0.0
        self.count[0] = c + 1
        if c + 1 < self.nbuf or t - self.t_estimate[0] < self.config.update_interval - 1e-9:
            return
        order = np.roll(np.arange(self.nbuf), -((c + 1) % self.nbuf))
        ps = self.psi[order]
        ok = np.isfinite(ps)
        psi = math.atan2(np.mean(np.sin(ps[ok])), np.mean(np.cos(ps[ok]))) if ok.any() else 0.0
        e = self.est.estimate(self.buf[order], psi)
        self.t_estimate[0] = t
        if np.isfinite(e[0]):
            self.estimate[:] = e
            for k, v in zip(self.names, e, strict=True):
                bus[k] = float(v)


def sea_state_radar_block(
    config: SeaStateRadarConfig, scenario: Any, standalone: bool
) -> SeaStateRadarBlock:
    """The :class:`SeaStateRadarBlock` of a scenario, or a ValueError naming the field: no
    radar, a window shorter than two segments of radar samples, body-frame points without
    the position reference's heading."""
    sens = scenario.sensors
    if sens is None or not sens.wave_radar.enabled:
        raise ValueError(
            "detection.sea_state_radar needs the wave radar (sensors.wave_radar.enabled: true)"
        )
    r = sens.wave_radar
    h = scenario.dt if r.sample_time is None else r.sample_time
    body = r.frame == "body"
    if body and not sens.position.enabled:
        raise ValueError(
            "detection.sea_state_radar with sensors.wave_radar.frame = 'body' needs the rig "
            "heading from the position reference (sensors.position.enabled: true); allowed "
            "otherwise: frame 'earth'"
        )
    if math.pi / h < config.omega_max:
        raise ValueError(
            f"detection.sea_state_radar.omega_max = {config.omega_max} rad/s is above the "
            f"radar's Nyquist frequency pi / {h} s = {math.pi / h:.3g} rad/s; allowed: "
            "omega_max below it, or a faster sensors.wave_radar.sample_time"
        )
    est = RadarSeaState(config, h, np.asarray(r.points), r.noise_std, scenario.water_depth)
    return SeaStateRadarBlock(config, est, body, standalone)
