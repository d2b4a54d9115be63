"""Broken mooring line without load cells, wired as a block (issue 13): the observer's bias
against the mooring model at the estimated position, averaged, then a multi-hypothesis CUSUM.

Why the residual is taken against the mooring model. posmoor's observer (thesis eq. 2.36b)
models the lines as ``-J_psi^T G_mo eta``, so its earth-fixed bias holds everything else the
rig feels in the horizontal plane: ``b_hat ~ R (tau_moor(eta) + tau_env) + G_mo eta``. With the
mooring model's load ``F(eta_hat)`` (every intact line's catenary at the estimated position,
NED axes) the residual

    e = b_hat - G_mo eta_hat - F(eta_hat)        [X, Y, N] (NED, about CO)

is the environmental load alone while the lines are intact, and jumps by ``-F_i(eta_hat)`` when
line i breaks. Taking ``b_hat`` alone (the previous session's trial) leaves the catenaries'
nonlinearity in it, which grows with the offset.

Why averaged. The fault-free residual is not white: most of its power (posmoor's passive
observer, thesis-study sea) sits at 20-200 s periods (the slow-drift wave load and the wind
gusts the bias partly tracks, and the closed-loop slow motions), with some wave-frequency
leakage; point samples 10 s apart are still correlated (lag-one 0.5), which is why a CUSUM
designed for white samples false-alarmed. The block evaluates ``e`` every ``update_interval``
and hands the detector the mean over each ``sample_time`` window; means over 20 s are close to
uncorrelated (measured lag-one correlation in docs/supervision.md) and the wave-frequency part
cancels in them.

Why CUSUM (not GLR) for detection. The change direction of each hypothesis is known (the
model's load of that line) and its size too (the whole line), so the sequential probability
ratio test with a known change (Page's CUSUM, one per line) is the optimal detector (Lorden
1971) and its false-alarm rate has a closed-form design (Siegmund's ARL,
:mod:`posmoor.supervision.cusum`). A GLR over an unknown magnitude is used only for isolation,
where the observer's still-converging bias makes the size unreliable but the direction not.

Why the full covariance (``noise_correlation``, opt-in). The residual's sway force and yaw
moment move together (correlation 0.70-0.77 over the CUSUM's horizon in harsh weather from the
north: the lateral environmental load acts at a lever arm about CO). A leeward line's
signature has Y and N of opposite signs against that correlation, so a diagonal design
overrates the noise along it; the LLR with ``Sigma^-1`` full uses it. Its gain at the design
false-alarm rate is limited by the yaw residual's heavy tails (docs/supervision.md).
Why the radar's slow drift (``wave_drift: radar``, opt-in). Along the windward corner lines
(mostly X) the residual's noise is the environment itself, and most of it is the slow-drift
wave load: over the fault-free harsh records the true Newman slow drift is 40 % of the X
residual's 160 s-horizon std. A wave radar sees the waves that make it. The block estimates it
from the spectrum of the last ``wave_drift_window`` of radar elevations, ``F_d = sum_k
2 P_k D(omega_k, beta - psi)`` (``P_k`` the mean square in bin k, ``D`` the database's mean
drift coefficients, thesis eq. 2.10c with Newman's approximation: the mean load of a sea
``sum a_k^2 D_k`` taken over a short window is its slow drift), and adds it to the mooring
model before the lag. The window's energy is centred ``wave_drift_window / 2`` in the past, so
the estimate lags the drift about as the observer's bias does. Taking it out cut the X std of
the 10 s means by 55 % on the design records (docs/supervision.md).

:func:`replay` drives the block over recorded estimates, so a study can compare settings on
one set of runs.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from posmoor.mooring.system import spread_force_kernel
from posmoor.signals import U_LOAD6, U_POS6, Bus, Port, Signal
from posmoor.supervision.config import ModelResidualLineBreakConfig
from posmoor.supervision.detectors import ResidualLineBreakDetector
from posmoor.vessel.kinematics import rzyx_entries

Array = np.ndarray
_H = (0, 1, 5)  # horizontal DOFs: X, Y, N

#: The lag-matched whitened design of the model-based line-break residual (issue 13, leeward
#: breaks; docs/supervision.md): ``detection.line_break_residual`` fields. The mooring
#: model's load passes through the observer's bias lag (3 stages of 7 s, its measured step
#: response), 10 s windows, the full noise covariance (the largest 160 s-horizon std of the
#: design records x 1.1; sway-yaw correlation 0.8); one false alarm in 1000 h for the eight
#: lines. No false alarm in 71 h of fault-free harsh weather, 24/24 breaks found; the
#: config's defaults stay the diagonal.
LAG_MATCHED: dict = {
    "sample_time": 10.0,
    "noise_std": [1.5e6, 3.3e5, 1.8e6],
    "noise_correlation": [0.0, 0.0, 0.8],
    "model_lag": [7.0, 7.0, 7.0],
    "model_lag_order": 3,
    "wave_drift": None,
}
#: The built-in fault-line-break's setting (windward lane): the lag-matched design with the
#: slow-drift wave load of a bow wave radar taken out (``wave_drift: radar``, 40 s window).
#: It cut the X std by 55-58 %; X std 0.63 MN (the largest 160 s-horizon std of the design
#: records ff42-ff45 x 1.1), the correlations measured there. No false alarm in 42.7 h of
#: design and 24.7 h of fresh fault-free harsh weather (docs/supervision.md)
RADAR_DRIFT: dict = {
    **LAG_MATCHED,
    "noise_std": [6.3e5, 3.3e5, 1.8e6],
    "noise_correlation": [0.15, 0.25, 0.8],
    "wave_drift": "radar",
    "wave_drift_window": 40.0,
}
#: The previous diagonal design of fault-line-break (issue 13, fdi-line): 20 s windows, the
#: long-run std of harsh weather with yaw x 2, no correlation, no model lag (a study's
#: comparison setting)
DIAGONAL: dict = {
    "sample_time": 20.0,
    "noise_std": [1.2e6, 2.0e5, 2.5e6],
    "noise_correlation": None,
    "model_lag": None,
    "wave_drift": None,
}


class LineLoadModel:
    """Each line's quasi-static load on the rig at a position, NED horizontal [X, Y, N].

    Uses the compiled catenary kernel of the plant (:func:`spread_force_kernel`) one line at a
    time, so the per-line loads sum to the spread's load exactly.

    Parameters
    ----------
    system : posmoor.mooring.system.MooringSystem
        Homogeneous lines (as the quasi-static plant needs).
    """

    def __init__(self, system):
        k = system.kernel_arrays()
        self.n = system.n_lines
        self._k = k
        self._hv = np.ascontiguousarray(k["hv"].copy())
        self._one = np.zeros((self.n, self.n))
        np.fill_diagonal(self._one, 1.0)
        self._tau = np.zeros(6)
        self._tf = np.zeros(self.n)
        self._ta = np.zeros(self.n)

    def loads(self, eta: Array, active: Array | None = None) -> Array:
        """(n_lines, 3) load of each line [X, Y, N] in NED axes about CO (0 for a line not in
        ``active``). [N, N, N m]"""
        e = np.ascontiguousarray(eta, dtype=float)
        act = np.ones(self.n) if active is None else np.asarray(active, dtype=float)
        out = np.zeros((self.n, 3))
        k = self._k
        _line_loads(
            e, k["anchors"], k["fairleads_body"], k["length"], k["ea"], k["w"], k["cb"],
            np.ascontiguousarray(act), self._one, self._hv, self._tau, self._tf, self._ta, out,
        )  # fmt: skip
        return out


@njit(cache=True)
def _line_loads(eta, anchors, fairleads, length, ea, w, cb, act, one, hv, tau, tf, ta, out):
    """Each line's NED horizontal load [X, Y, N] by :func:`spread_force_kernel` with only that
    line active (body-axes load rotated to NED); compiled to keep the per-second cost low."""
    r00, r01, r02, r10, r11, r12, r20, r21, r22 = rzyx_entries(eta[3], eta[4], eta[5])
    for i in range(anchors.shape[0]):
        if act[i] < 0.5:
            continue
        spread_force_kernel(eta, anchors, fairleads, length, ea, w, cb, one[i], hv, tau, tf, ta)
        out[i, 0] = r00 * tau[0] + r01 * tau[1] + r02 * tau[2]
        out[i, 1] = r10 * tau[0] + r11 * tau[1] + r12 * tau[2]
        out[i, 2] = r20 * tau[3] + r21 * tau[4] + r22 * tau[5]


def environmental_residual(
    bias_hat: Array, eta_hat: Array, G_mo: Array, line_loads: Array
) -> Array:
    """``e = b_hat - G_mo eta_hat - sum_i F_i(eta_hat)``, horizontal [X, Y, N] (NED).

    Parameters
    ----------
    bias_hat, eta_hat : (6,) arrays
        The observer's earth-fixed bias [N, N m] and position [m, rad].
    G_mo : (6, 6) array
        The observer's linear mooring stiffness (earth-fixed). [N/m, N m/rad]
    line_loads : (n_lines, 3) array
        The mooring model's load of each intact line at ``eta_hat``. [N, N, N m]

    Returns
    -------
    (3,) array
        [N, N, N m]
    """
    G, e, b = np.asarray(G_mo), np.asarray(eta_hat), np.asarray(bias_hat)
    f = np.sum(line_loads, axis=0)
    return np.array([b[i] - G[i] @ e for i in _H]) - f


class RadarWaveDrift:
    """The slow-drift wave load on the rig from a wave radar's recent elevations (Newman's
    approximation over a short window), NED horizontal [X, Y, N].

    ``F_d = sum_k 2 P_k D(omega_k, beta - psi)``: ``P_k`` is the mean square of bin k of
    the (periodic) Hann-windowed periodogram of the last ``n`` radar samples of each point
    (averaged over the points with a full window), so ``sum_k P_k`` is the elevation
    variance and ``2 P_k`` is ``a_k^2`` of the component that bin holds. ``D`` is the mean
    drift coefficient (mean load ``a^2 D`` in a regular wave, thesis eq. 2.10c) at the
    radar's mean going-to direction ``beta`` relative to the heading. The body-axes load is
    rotated to NED with the heading. The window's resolution ``2 pi / (n sample_time)``
    smooths ``D`` over three bins. The mean this biases is removed with the detector's
    baseline; the gain it leaves on the fluctuation is the one that took most out of the
    fault-free residual (docs/supervision.md).

    Parameters
    ----------
    hydro : posmoor.hydro.database.HydroDatabase
        With mean drift coefficients.
    n : int
        Samples in the window. [-]
    sample_time : float
        Interval of the samples. [s]
    """

    #: grid of the relative wave direction the drift coefficients are taken at [rad]
    DIRECTION_STEP = math.radians(0.25)

    def __init__(self, hydro, n: int, sample_time: float):
        self.hydro = hydro
        self.n = int(n)
        self.omega = 2.0 * math.pi * np.fft.rfftfreq(self.n, sample_time)
        # periodic Hann: a component on bin k leaves 2/3 of its energy there and 1/6 in each
        # neighbour, so the estimate is the drift coefficients smoothed over three bins
        w = 0.5 - 0.5 * np.cos(2.0 * math.pi * np.arange(self.n) / self.n)
        self.window = w
        # periodogram bin k -> mean square: 2 |A_k|^2 / (n sum w^2), half at 0 and Nyquist
        c = np.full(self.omega.size, 2.0 / (self.n * float(np.sum(w * w))))
        c[0] *= 0.5
        if self.n % 2 == 0:
            c[-1] *= 0.5
        self.scale = c
        self._D: dict[int, Array] = {}

    def load(self, z: Array, direction: float, psi: float) -> Array:
        """Slow-drift load [X, Y, N] (NED) from the (n, n_points) window ``z`` of elevations
        [m] (points with a missing sample are left out; none left: NaN), the mean going-to
        wave direction [rad] and the heading [rad]. [N, N, N m]"""
        ok = np.all(np.isfinite(z), axis=0)
        if not ok.any():
            return np.full(3, np.nan)
        seg = z[:, ok] - np.mean(z[:, ok], axis=0)
        a = np.fft.rfft(seg * self.window[:, None], axis=0)
        p = self.scale * np.mean(np.abs(a) ** 2, axis=1)
        rel = (direction - psi + math.pi) % (2.0 * math.pi) - math.pi
        # D at the relative direction rounded to DIRECTION_STEP: a function of the direction
        # alone (a resumed run sees the same numbers), interpolated once per grid value (the
        # interpolation is 3/4 of the estimate's cost)
        key = round(rel / self.DIRECTION_STEP)
        D = self._D.get(key)
        if D is None:
            D = np.asarray(
                self.hydro.drift_at(self.omega, np.full(self.omega.size, key * self.DIRECTION_STEP))
            )
            self._D[key] = D
        f = 2.0 * (p @ D)
        c, s = math.cos(psi), math.sin(psi)
        return np.array([c * f[0] - s * f[1], s * f[0] + c * f[1], f[5]])


class ResidualLineBreakBlock:
    """Broken line from the observer's bias against the mooring model (no load cells).

    Reads ``eta_hat`` and ``bias_hat``; writes ``env_load_residual`` (3, the last
    ``sample_time`` mean of ``e``, NaN before ``start_time``), ``line_break_statistic`` (the
    largest CUSUM over its threshold, [-]; 1 is an alarm), ``lines_broken_mask`` (set when
    the isolation names the line) and ``lines_broken`` (counts a break from its detection,
    so the supervisor escalates before the isolation ends). The detection is a
    ``detection`` event, the isolation an ``alarm`` event. The CUSUM's thresholds are
    designed, at the first sample after the warm-up, with the signatures ``-F_i`` at the
    estimated position then (the mean offset the weather holds the rig at), for
    ``mean_time_between_false_alarms`` shared among the lines. Each break is an ``alarm``
    event with its time, the isolated line, the statistic, the
    threshold and the isolation lead (:class:`ResidualLineBreakDetector`).

    Parameters
    ----------
    config : ModelResidualLineBreakConfig
    system : MooringSystem
    G_mo : (6, 6) array
        The observer's linear mooring stiffness (earth-fixed). [N/m, N m/rad]
    """

    name = "line_break_residual"
    STATE = (
        "_acc",
        "_acc_f",
        "_count",
        "_active",
        "_g",
        "_baseline",
        "_broken",
        "_design",
        "_scal",
        "_sum",
        "_run_sum",
        "_last",
        "_hv",
        "_lag",
        "_zbuf",
        "_zcount",
    )

    def __init__(
        self,
        config: ModelResidualLineBreakConfig,
        system,
        G_mo: Array,
        hydro=None,
        n_radar: int = 0,
    ):
        self.config = config
        self.model = LineLoadModel(system)
        self.n = self.model.n
        self.G_mo = np.array(G_mo, dtype=float)
        self.sample_time = float(config.update_interval)
        self.inputs = {"eta_hat": Port((6,), U_POS6), "bias_hat": Port((6,), U_LOAD6)}
        self.drift: RadarWaveDrift | None = None
        self.n_radar = int(n_radar)
        if config.wave_drift == "radar":
            nw = int(round(config.wave_drift_window / config.update_interval))
            self.drift = RadarWaveDrift(hydro, nw, config.update_interval)
            self.inputs["y_wave_radar"] = Port((self.n_radar,), "m")
            self.inputs["wave_direction"] = Port((), "rad")
        self.outputs = {
            "env_load_residual": Signal(
                (3,),
                ("dof3",),
                "N (X, Y), N m (N)",
                "observer bias minus the mooring model at eta_hat, NED, mean over the "
                "detector's sample time",
            ),
            "line_break_statistic": Signal(
                (), (), "1", "largest line-break CUSUM over its threshold (1: alarm)"
            ),
            "lines_broken_mask": Signal(
                (self.n,), ("line",), "1", "lines detected broken (1 broken)"
            ),
            "lines_broken": Signal((), (), "-", "number of lines detected broken"),
        }

    def set_model_lines(self, active: Array, G_mo: Array) -> None:
        """The lines the model counts and the observer's new stiffness (recovery)."""
        self._active[:] = np.asarray(active, dtype=float)
        self._active[self._broken] = 0.0
        self.G_mo = np.array(G_mo, dtype=float)

    # -- state kept in arrays (posmoor run --resume) ---------------------------------------
    def reset(self, t0: float, bus: Bus) -> None:
        n = self.n
        # the catenary solver's warm start (H, V) per line: state, so that a resumed run
        # converges to the same last bits
        self.model._hv[:] = self.model._k["hv"]
        self._hv = self.model._hv
        self._acc = np.zeros(3)
        self._acc_f = np.zeros((n, 3))
        self._count = np.zeros(1)
        self._active = np.ones(n)  # lines the model still counts
        self._g = np.zeros(n)
        self._baseline = np.full(3, np.nan)
        self._broken = np.zeros(n, dtype=bool)
        self._design = np.full((3, n), np.nan)  # h, h_std, snr (NaN: not designed yet)
        # t_last, k, t_detect, m, run_m
        self._scal = np.array([-math.inf, 0.0, np.nan, 0.0, 0.0])
        self._sum = np.zeros(3)
        self._run_sum = np.zeros(3)
        self._last = np.full(3, np.nan)
        # the model_lag stages (NaN: started at the first evaluation)
        self._lag = np.full((self.config.model_lag_order, 3), np.nan)
        lag = self.config.model_lag
        self._lag_a = (
            None
            if lag is None
            else np.array([1.0 - math.exp(-self.sample_time / x) if x > 0 else 1.0 for x in lag])
        )
        nz = 0 if self.drift is None else self.drift.n
        self._zbuf = np.full((nz, self.n_radar), np.nan)  # radar window, oldest first
        self._zcount = np.zeros(1)
        self.events = []
        self.det: ResidualLineBreakDetector | None = None
        bus["env_load_residual"] = self._last
        bus["line_break_statistic"] = 0.0
        bus["lines_broken_mask"] = np.zeros(n)
        bus["lines_broken"] = 0.0

    def _load(self) -> ResidualLineBreakDetector:
        """The detector with its state from the block's arrays."""
        d = self.det
        if d is None:
            # bypass the constructor's design: the thresholds are in self._design
            d = ResidualLineBreakDetector.__new__(ResidualLineBreakDetector)
            d.config = self.config
            d.n = self.n
            d.w = np.asarray(self.config.weight_matrix(), dtype=float)
            d.events = []
            self.det = d
        d.h, d.h_std, d.snr = self._design
        d.expected_delay = None
        d.g, d.broken, d._sum = self._g, self._broken, self._sum
        d.baseline = None if np.isnan(self._baseline[0]) else self._baseline
        d._t_last, d._k = float(self._scal[0]), int(self._scal[1])
        d._t_detect = None if np.isnan(self._scal[2]) else float(self._scal[2])
        d._m = int(self._scal[3])
        d._run_sum, d._run_m = self._run_sum, int(self._scal[4])
        return d

    def _save(self, d: ResidualLineBreakDetector) -> None:
        self._g[:] = d.g
        self._broken[:] = d.broken
        if d.baseline is None:
            self._baseline[:] = np.nan
        else:
            self._baseline[:] = d.baseline
        if d._t_detect is not None:
            self._sum[:] = d._sum
        t_det = np.nan if d._t_detect is None else d._t_detect
        self._scal[:] = (d._t_last, d._k, t_det, d._m, d._run_m)

    def _lagged_model(self, eta: Array, f: Array, extra: Array) -> Array:
        """``model_lag``: the model's load ``G_mo eta_hat + sum_i F_i(eta_hat)`` (+ ``extra``,
        the radar's slow drift) through the stages of the observer's bias lag (first-order
        each, exact for a load held over the update interval). [N, N, N m]"""
        m = np.array([self.G_mo[i] @ eta for i in _H]) + np.sum(f, axis=0) + extra
        y = self._lag
        if np.isnan(y[0, 0]):
            y[:] = m
        a = self._lag_a
        for j in range(y.shape[0]):
            y[j] += a * (m - y[j])
            m = y[j]
        return y[-1]

    def _design_thresholds(self, forces: Array) -> None:
        """h per line for the target rate, from the signatures at the present position."""
        probe = ResidualLineBreakDetector(self.config, forces)
        self._design[:] = (probe.h, probe.h_std, probe.snr)
        self.expected_delay = probe.expected_delay

    def update(self, t: float, bus: Bus) -> None:
        c = self.config
        if t < c.start_time - 1e-9:
            return
        eta, b = bus["eta_hat"], bus["bias_hat"]
        drift = np.zeros(3)
        if self.drift is not None:
            # the radar window slides every update; no residual until it is full and the
            # radar's mean direction is known (the baseline is learned with the drift in)
            self._zbuf[:-1] = self._zbuf[1:]
            self._zbuf[-1] = bus["y_wave_radar"]
            self._zcount[0] += 1.0
            beta = float(bus["wave_direction"])
            if self._zcount[0] < self.drift.n or not math.isfinite(beta):
                return
            drift = self.drift.load(self._zbuf, beta, float(eta[5]))
            if not np.all(np.isfinite(drift)):
                return
        if not (np.all(np.isfinite(eta)) and np.all(np.isfinite(b))):
            return
        f = self.model.loads(eta, self._active > 0.5)
        if self._lag_a is None:
            self._acc += environmental_residual(b, eta, self.G_mo, f) - drift
        else:
            self._acc += b[list(_H)] - self._lagged_model(eta, f, drift)
        self._acc_f += f
        self._count[0] += 1.0
        # one detector sample per sample_time window (counted from start_time)
        k = round((t - c.start_time) / c.sample_time, 9)
        if k < 1.0 or abs(k - round(k)) > 1e-6:
            return
        m = self._count[0]
        e, fm = self._acc / m, self._acc_f / m
        self._acc[:] = 0.0
        self._acc_f[:] = 0.0
        self._count[0] = 0.0
        self._last[:] = e
        bus["env_load_residual"] = self._last
        if np.isnan(self._design[0, 0]):
            if np.any(~np.any(fm != 0.0, axis=1)):
                return  # a slack line gives no signature yet: design at the next sample
            self._design_thresholds(fm)
        d = self._load()
        n_ev = len(d.events)
        d.step(t, e, fm)
        self._save(d)
        h = self._design[0]
        bus["line_break_statistic"] = float(np.max(np.where(self._broken, 0.0, self._g / h)))
        if len(d.events) > n_ev:
            from posmoor.supervision.blocks import log_event

            for ev in d.events[n_ev:]:
                log_event(bus, ev)
                self.events.append(ev)
            # the model no longer counts a line found broken: the residual stays the
            # environmental load (the bias now holds the lost line's load as well)
            self._active[self._broken] = 0.0
            bus["lines_broken_mask"] = self._broken.astype(float)
            # a detected break counts at once (the supervisor escalates on it), before the
            # isolation has named the line (the mask)
            bus["lines_broken"] = float(self._broken.sum() + (d._t_detect is not None))


def residual_block(det, scenario, plant, has_observer: bool) -> ResidualLineBreakBlock:
    """The block of ``detection.line_break_residual``, or a ValueError naming what is missing.

    Refused: no observer (the residual is its bias), no mooring layout (no line model), and
    the load-cell detector in the same run (both would write ``lines_broken_mask``).
    """
    cfg = det.line_break_residual
    if not has_observer:
        raise ValueError(
            "detection.line_break_residual needs an observer (observer.kind: passive or ekf, "
            "with sensors.position.enabled: true): its residual is the observer's bias"
        )
    system = plant.mooring_system
    if system is None or plant.mooring is None:
        raise ValueError(
            "detection.line_break_residual needs a mooring layout (mooring.layout): the "
            "residual is taken against each line's model load"
        )
    if det.line_break_tension is not None and scenario.sensors is not None:
        if scenario.sensors.tension.enabled:
            raise ValueError(
                "detection.line_break_residual and detection.line_break_tension are both set: "
                "choose one line-break detector per run (both write lines_broken_mask); "
                "allowed: line_break_tension: null for the model-based detector"
            )
    dt = scenario.dt
    for name in ("update_interval", "sample_time", "start_time"):
        v = getattr(cfg, name)
        if abs(v / dt - round(v / dt)) > 1e-6:
            raise ValueError(
                f"detection.line_break_residual.{name} = {v} s is not a whole multiple of "
                f"dt = {dt} s"
            )
    ratio = cfg.sample_time / cfg.update_interval
    if abs(ratio - round(ratio)) > 1e-6:
        raise ValueError(
            f"detection.line_break_residual.sample_time = {cfg.sample_time} s is not a whole "
            f"multiple of update_interval = {cfg.update_interval} s"
        )
    if cfg.wave_drift is None:
        return ResidualLineBreakBlock(cfg, system, np.asarray(plant.mooring.G_mo))
    sens = scenario.sensors
    radar = None if sens is None else sens.wave_radar
    if radar is None or not radar.enabled:
        raise ValueError(
            "detection.line_break_residual.wave_drift = 'radar' needs the wave radar "
            "(sensors.wave_radar.enabled: true); allowed without it: wave_drift: null"
        )
    if getattr(det, "sea_state_radar", None) is None:
        raise ValueError(
            "detection.line_break_residual.wave_drift = 'radar' needs the radar's mean wave "
            "direction (detection.sea_state_radar); allowed without it: wave_drift: null"
        )
    h = dt if radar.sample_time is None else radar.sample_time
    if abs(cfg.update_interval - h) > 1e-9:
        raise ValueError(
            f"detection.line_break_residual.update_interval = {cfg.update_interval} s with "
            f"wave_drift = 'radar': it must equal sensors.wave_radar.sample_time = {h} s "
            "(each update takes one radar sample into the window)"
        )
    nw = cfg.wave_drift_window / cfg.update_interval
    if nw < 8 or abs(nw - round(nw)) > 1e-6:
        raise ValueError(
            f"detection.line_break_residual.wave_drift_window = {cfg.wave_drift_window} s: "
            f"it must be a whole multiple of update_interval = {cfg.update_interval} s, at "
            "least 8 of them"
        )
    if plant.hydro is None or getattr(plant.hydro, "drift", None) is None:
        raise ValueError(
            "detection.line_break_residual.wave_drift = 'radar' needs the vessel's mean drift "
            "coefficients (its hydrodynamic database has none); allowed: wave_drift: null"
        )
    return ResidualLineBreakBlock(
        cfg, system, np.asarray(plant.mooring.G_mo), plant.hydro, len(radar.points)
    )


def replay(
    config: ModelResidualLineBreakConfig,
    system,
    G_mo: Array,
    time: Array,
    eta_hat: Array,
    bias_hat: Array,
    hydro=None,
    wave_radar: Array | None = None,
    wave_direction: Array | None = None,
) -> tuple[list, Array]:
    """Run the :class:`ResidualLineBreakBlock` over a recorded ``eta_hat`` and ``bias_hat``
    (a study's tool: one recorded run tells how any detector setting would have done).

    Exact for a run whose own detector did not act before the first alarm replayed (the
    detector feeds nothing back until it alarms), e.g. a run with the in-run detector inert.

    Parameters
    ----------
    config : ModelResidualLineBreakConfig
    system : MooringSystem
    G_mo : (6, 6) array
        The observer's linear mooring stiffness. [N/m, N m/rad]
    time : (N,) array
        Record times, every ``config.update_interval``. [s]
    eta_hat, bias_hat : (N, 6) arrays
        [m, rad], [N, N m]
    hydro : HydroDatabase, optional
        With ``config.wave_drift``: the drift coefficients.
    wave_radar : (N, n_points) array, optional
        With ``config.wave_drift``: the radar's elevations at the record times. [m]
    wave_direction : (N,) array, optional
        With ``config.wave_drift``: the radar's mean going-to wave direction. [rad]

    Returns
    -------
    events : list of Event
    statistic : (N,) array
        ``line_break_statistic`` after each sample. [-]
    """
    from posmoor.signals import open_bus

    radar = config.wave_drift is not None
    if radar and (hydro is None or wave_radar is None or wave_direction is None):
        raise ValueError(
            "replay with wave_drift = 'radar' needs hydro, wave_radar and wave_direction"
        )
    n_radar = np.shape(wave_radar)[1] if radar else 0
    blk = ResidualLineBreakBlock(config, system, G_mo, hydro, n_radar)
    extra = {"y_wave_radar": np.zeros(n_radar), "wave_direction": 0.0} if radar else {}
    bus = open_bus([blk], eta_hat=np.zeros(6), bias_hat=np.zeros(6), **extra)
    blk.reset(float(time[0]), bus)
    stat = np.zeros(len(time))
    for k, t in enumerate(time):
        bus["eta_hat"], bus["bias_hat"] = eta_hat[k], bias_hat[k]
        if radar:
            bus["y_wave_radar"], bus["wave_direction"] = wave_radar[k], wave_direction[k]
        blk.update(float(t), bus)
        stat[k] = float(bus["line_break_statistic"])
    return blk.events, stat
