"""Fault detectors: broken mooring line (from load cells, or from the observer's bias against
the mooring model) and failed thruster (command against measurement).

Each detector is a small class with explicit state and a ``step(t, ...)`` on plain arrays; it
returns the alarm state and appends an :class:`~posmoor.supervision.events.Event` (time,
isolated component in user numbering, statistic) the first time a component is declared
failed. Design and false-alarm arguments are in each class's docstring.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from posmoor.supervision import _kernels as K
from posmoor.supervision.config import (
    ResidualLineBreakConfig,
    TensionLineBreakConfig,
    ThrusterMonitorConfig,
)
from posmoor.supervision.cusum import design_threshold, siegmund_arl
from posmoor.supervision.events import Event

Array = NDArray[np.float64]
BoolArray = NDArray[np.bool_]


class TensionLineBreakDetector:
    """Broken line from fairlead load cells: the tension collapses.

    Line i is declared broken when ``T_i < collapse_ratio * T_expected,i`` without a break for
    ``confirm_time``. ``T_expected`` is the mooring model's tension at the estimated position
    when the wiring provides it; otherwise a slow exponential mean of the measurement
    (time constant ``reference_time_constant``), frozen for a line once its collapse starts.
    After a break at the fairlead the tension falls to the load cell's noise, after a break
    lower down to the weight of the hanging piece; with the default ratio 0.3 both are caught
    within ``confirm_time`` plus one sample. A fault-free catenary line whose tension dips
    below 30 % of its mean for ``confirm_time`` is a slack line at risk of snap loads and
    deserves an alarm anyway.

    Parameters
    ----------
    config : TensionLineBreakConfig
    n_lines : int
    """

    source = "line-break/tension"

    def __init__(self, config: TensionLineBreakConfig, n_lines: int):
        self.config = config
        if int(n_lines) < 1:
            raise ValueError(f"n_lines = {n_lines!r} is invalid: it must be >= 1")
        self.n = int(n_lines)
        self.reference = np.full(self.n, np.nan)
        self.low_since = np.full(self.n, np.nan)
        self.broken = np.zeros(self.n, dtype=bool)
        self.events: list[Event] = []
        self._t = None
        self._code = np.zeros(self.n, dtype=np.int64)
        self._ref = np.zeros(self.n)

    def step(self, t: float, tension: Array, expected: Array | None = None) -> BoolArray:
        """Update with the measured (and optionally the model's) fairlead tensions.

        Parameters
        ----------
        t : float
            [s]
        tension : (n_lines,) array
            Measured fairlead tensions (NaN: no reading). [N]
        expected : (n_lines,) array, optional
            The mooring model's intact tensions at the estimated position. [N]

        Returns
        -------
        (n_lines,) bool array
            Lines declared broken (latched).
        """
        c = self.config
        T = np.ascontiguousarray(tension, dtype=float)
        dt = 0.0 if self._t is None else t - self._t
        self._t = t
        have = expected is not None
        exp = np.ascontiguousarray(expected, dtype=float) if have else self._ref
        n_new = K.tension_step(
            float(t), dt, T, exp, have, c.collapse_ratio, c.confirm_time,
            c.reference_time_constant, self.reference, self.low_since, self.broken,
            self._code, self._ref,
        )  # fmt: skip
        if n_new:
            self.log_new_breaks(t, T)
        return self.broken

    def log_new_breaks(self, t: float, T: Array) -> None:
        """An alarm :class:`Event` for each line the last kernel step declared broken
        (``_code``), with its tension ``T`` [N] and the reference it fell below."""
        c = self.config
        for i in np.flatnonzero(self._code):
            ref = float(self._ref[i])
            self.events.append(
                Event(
                    t,
                    "alarm",
                    self.source,
                    f"line {i + 1} broken: tension {T[i]:.4g} N below {c.collapse_ratio} x "
                    f"expected {ref:.4g} N for {t - self.low_since[i]:.3g} s",
                    f"line {i + 1}",
                    {"tension": float(T[i]), "expected": ref, "ratio": float(T[i]) / ref},
                )
            )


class ResidualLineBreakDetector:
    """Broken line without load cells: a multi-hypothesis CUSUM on the observer's bias.

    The observer models the intact mooring, so after line i breaks its bias estimate ``b_hat``
    (horizontal [X, Y, N], the frame the wiring gives, body axes about CO) absorbs the load that
    line no longer carries: ``b_hat -> b_env - f_i(eta_hat)``, with ``f_i`` the model's load of
    line i on the rig in the same frame. With the residual ``r = b_hat - b_ref`` (``b_ref`` a
    slow baseline of the fault-free bias: the mean over ``warmup``, then exponential forgetting
    with ``baseline_time_constant``; held during isolation and learned afresh after an alarm)
    and fault-free covariance ``Sigma`` (``diag(noise_std^2)``, or full with
    ``noise_correlation``), each hypothesis "line i broke" has
    the signature ``d_i = -f_i`` and the log-likelihood-ratio increment ``s_i = d_i^T Sigma^-1 r
    - q_i / 2``, ``q_i = d_i^T Sigma^-1 d_i`` (Basseville and Nikiforov 1993, sec. 7.2, known
    change direction). Each ``g_i = max(0, g_i + s_i)``; the first to pass ``h_i`` detects the
    break. Isolation then accumulates the residual sum S and ranks the lines by the GLR over an
    unknown magnitude, ``Lambda_i = (d_i^T Sigma^-1 S)^2 / (2 m q_i)``, S and m over the
    samples since the statistics last were all zero (the CUSUM's change-time estimate;
    direction, not size: the observer's bias is still converging, and a partial change of one
    line must not pass for a weaker neighbour), until the best leads the runner-up by
    ``isolation_margin`` or ``isolation_time`` has passed (the event then names the line it
    could not be told from: neighbouring lines of one corner have nearly the same signature).

    In standardised units this is the scalar CUSUM with ``k = sqrt(q_i)/2`` on ``h_i /
    sqrt(q_i)``, so :func:`design_threshold` sets ``h_i`` for the target mean time between false
    alarms, shared among the lines (each gets ``n_lines`` times the target). Thresholds are
    designed once with the signatures at the initial position (``line_forces0``).

    The design assumes white residual samples at ``sample_time``: choose it at least the
    decorrelation time of the fault-free bias residual. Expected delay for a full break:
    ``siegmund_arl(h, k, 2k) * sample_time`` (see :attr:`expected_delay`), plus the
    observer's own bias time constant, which the wiring adds.

    Parameters
    ----------
    config : ResidualLineBreakConfig
    line_forces0 : (n_lines, 3) array
        Each line's horizontal load [X, Y, N] on the rig at the initial position. [N, N, N m]
    """

    source = "line-break/residual"
    #: Smallest standardised threshold (the range where Siegmund's ARL holds). [-]
    H_MIN = 2.0

    def __init__(self, config: ResidualLineBreakConfig, line_forces0: Array):
        self.config = config
        f0 = np.asarray(line_forces0, dtype=float)
        if f0.ndim != 2 or f0.shape[1] != 3 or f0.shape[0] < 1 or not np.all(np.isfinite(f0)):
            raise ValueError(
                f"line_forces0 has shape {f0.shape}: it must be (n_lines, 3) finite [X, Y, N] "
                "loads of each line at the initial position"
            )
        dead = np.flatnonzero(~np.any(f0 != 0.0, axis=1))
        if dead.size:
            raise ValueError(
                f"line_forces0: line(s) {', '.join(str(i + 1) for i in dead)} carry no load "
                "at the initial position, so their break leaves no signature in the bias"
            )
        self.n = f0.shape[0]
        # Sigma^-1: diagonal, or full with config.noise_correlation (fdi-line2)
        self.w = np.asarray(config.weight_matrix(), dtype=float)
        q = np.einsum("ij,jk,ik->i", f0, self.w, f0)
        self.snr = np.sqrt(q)  # design shift per line [sigma]
        t_fa = config.mean_time_between_false_alarms * self.n
        # Floored at H_MIN: for a line whose signature is many sigmas (a big yaw moment)
        # Siegmund's formula asks for h ~ 0, i.e. an alarm on any positive statistic, which is
        # outside the approximation's range (h >= 2) and alarmed on every sample
        self.h_std = np.array(
            [
                max(self.H_MIN, design_threshold(s, t_fa, config.sample_time, two_sided=False))
                for s in self.snr
            ]
        )
        self.h = self.h_std * self.snr  # threshold on the LLR statistic
        self.expected_delay = np.array(
            [
                siegmund_arl(h, 0.5 * s, s) * config.sample_time
                for h, s in zip(self.h_std, self.snr, strict=True)
            ]
        )
        self.g = np.zeros(self.n)
        self.baseline: Array | None = None
        self.broken = np.zeros(self.n, dtype=bool)
        self.events: list[Event] = []
        self._t_last = -math.inf
        self._t_detect: float | None = None
        self._k = 0
        self._run_sum = np.zeros(3)
        self._run_m = 0

    def step(self, t: float, bias: Array, line_forces: Array) -> BoolArray:
        """Update with the observer's bias and the model's per-line loads at t.

        Samples closer than ``sample_time`` to the last one used are ignored.

        Parameters
        ----------
        t : float
            [s]
        bias : (3,) array
            Observer bias estimate, horizontal [X, Y, N]. [N, N, N m]
        line_forces : (n_lines, 3) array
            The intact model's load of each line at the estimated position. [N, N, N m]

        Returns
        -------
        (n_lines,) bool array
            Lines declared broken (latched).
        """
        c = self.config
        if t - self._t_last < c.sample_time - 1e-9:
            return self.broken
        self._t_last = t
        b = np.asarray(bias, dtype=float)
        self._k += 1
        if self.baseline is None:
            self.baseline = b.copy()
            return self.broken
        # growing-memory mean during the warm-up, then exponential forgetting
        a = max(1.0 / self._k, 1.0 - math.exp(-c.sample_time / c.baseline_time_constant))
        if self._k * c.sample_time <= c.warmup:
            self.baseline += a * (b - self.baseline)
            return self.broken
        r = b - self.baseline
        d = -np.asarray(line_forces, dtype=float)
        s = d @ (self.w @ r) - 0.5 * np.einsum("ij,jk,ik->i", d, self.w, d)
        self.g = np.where(self.broken, 0.0, np.maximum(0.0, self.g + s))
        # residual sum since the statistics were last all zero: the CUSUM's maximum-likelihood
        # estimate of the change time (Page 1954), so isolation starts with every changed
        # sample the detection used
        if not np.any(self.g > 0.0):
            self._run_sum[:] = 0.0
            self._run_m = 0
        elif self._t_detect is None:
            self._run_sum += r
            self._run_m += 1
        if self._t_detect is None:
            if np.any(self.g >= self.h):
                self._t_detect = t
                # the isolation below adds this sample again
                self._sum = self._run_sum - r
                self._m = self._run_m - 1
                i = int(np.argmax(self.g / self.h))
                self.events.append(
                    Event(
                        t,
                        "detection",
                        self.source,
                        f"a line broke: CUSUM of line {i + 1} {self.g[i]:.4g} passed its "
                        f"threshold {self.h[i]:.4g}; isolating",
                        f"line {i + 1}",
                        {"statistic": float(self.g[i]), "threshold": float(self.h[i])},
                    )
                )
            else:
                # the baseline follows the slow environment only while nothing is found
                self.baseline += a * r
        if self._t_detect is not None:
            # isolation by direction (GLR over an unknown magnitude: the observer's bias is
            # still converging, and a partial change of one line must not pass for a weaker
            # neighbour): Lambda_i = (d_i' W S)^2 / (2 m q_i), S the residual sum since detection
            self._sum += r
            self._m += 1
            q = np.einsum("ij,jk,ik->i", d, self.w, d)
            proj = d @ (self.w @ self._sum)
            # only the candidates' ratios: a line marked broken has no load in the model
            # (d_i = 0, q_i = 0), and np.where would divide by it all the same
            cand = ~self.broken & (proj > 0.0) & (q > 0.0)
            lam = np.zeros(self.n)
            lam[cand] = proj[cand] ** 2 / (2.0 * self._m * q[cand])
            order = np.argsort(lam)[::-1]
            i = int(order[0])
            j = int(order[1]) if self.n > 1 else i
            lead = float(lam[i] - (lam[j] if j != i else 0.0))
            if lead >= c.isolation_margin or t - self._t_detect >= c.isolation_time - 1e-9:
                self.broken[i] = True
                note = "" if lead >= c.isolation_margin else f" (ambiguous with line {j + 1})"
                self.events.append(
                    Event(
                        t,
                        "alarm",
                        self.source,
                        f"line {i + 1} broken: bias residual matches its load (CUSUM "
                        f"{self.g[i]:.4g}, threshold {self.h[i]:.4g}, detected at "
                        f"{self._t_detect:.6g} s; isolation lead {lead:.3g} over line "
                        f"{j + 1}){note}",
                        f"line {i + 1}",
                        {
                            "statistic": self.g[i],
                            "threshold": self.h[i],
                            "lead": lead,
                            "runner_up": j + 1,
                            "detected_at": self._t_detect,
                            "ambiguous": float(lead < c.isolation_margin),
                        },
                    )
                )
                self.g[:] = 0.0
                self._run_sum[:] = 0.0
                self._run_m = 0
                self._t_detect = None
                # the bias now carries the lost line (and is still converging): learn the
                # baseline afresh over a new warm-up before watching the other lines
                self.baseline = None
                self._k = 0
        return self.broken


class ThrusterMonitor:
    """Failed thruster: measured shaft speed, azimuth and thrust against what the command
    should give.

    Expected shaft speed: the command through a first-order lag ``shaft_time_constant`` (the
    closed speed loop of an electric drive); expected azimuth: the command through the slew
    rate limit. A thruster whose |speed error| exceeds ``speed_tolerance * n_max`` (or azimuth
    error ``azimuth_tolerance_deg``, or thrust error ``thrust_tolerance * T_max``) for
    ``confirm_time`` is declared failed, with the quantity that isolated it. The tolerances
    sit well above the model mismatch of a healthy drive, so a healthy thruster never alarms
    (tests show zero alarms on healthy shafts with measurement noise); a trip (shaft runs
    down) or a frozen azimuth is found within ``confirm_time`` plus the time the error needs
    to grow past the tolerance.

    Parameters
    ----------
    config : ThrusterMonitorConfig
    n_max : (n,) array
        Maximum shaft speed of each thruster. [rev/s]
    thrust_max : (n,) array, optional
        Maximum thrust (for the thrust check). [N]
    """

    source = "thruster"

    def __init__(
        self, config: ThrusterMonitorConfig, n_max: Array, thrust_max: Array | None = None
    ):
        self.config = config
        self.n_max = np.atleast_1d(np.asarray(n_max, dtype=float))
        self.n = self.n_max.size
        if not np.all(self.n_max > 0.0):
            raise ValueError(f"n_max = {self.n_max.tolist()}: each entry must be > 0 [rev/s]")
        if thrust_max is not None and not (
            np.size(thrust_max) == self.n and np.all(np.asarray(thrust_max) > 0.0)
        ):
            raise ValueError(
                f"thrust_max = {np.asarray(thrust_max).tolist()}: one entry > 0 [N] per "
                f"thruster ({self.n})"
            )
        self.thrust_max = None if thrust_max is None else np.asarray(thrust_max, dtype=float)
        self.n_exp: Array | None = None
        self.alpha_exp: Array | None = None
        self.bad_since = np.full(self.n, np.nan)
        self.failed = np.zeros(self.n, dtype=bool)
        self.events: list[Event] = []
        self._t = None
        self._rate = math.radians(config.azimuth_rate_deg)
        self._atol = math.radians(config.azimuth_tolerance_deg)
        self._zeros = np.zeros(self.n)
        self._code = np.zeros(self.n, dtype=np.int64)
        self._en = np.zeros(self.n)
        self._ea = np.zeros(self.n)
        self._et = np.zeros(self.n)

    def step(
        self,
        t: float,
        n_cmd: Array,
        n_meas: Array,
        alpha_cmd: Array | None = None,
        alpha_meas: Array | None = None,
        thrust_cmd: Array | None = None,
        thrust_meas: Array | None = None,
    ) -> BoolArray:
        """Update with commands and measurements at time t.

        Parameters
        ----------
        n_cmd, n_meas : (n,) arrays
            Commanded and measured shaft speed. [rev/s]
        alpha_cmd, alpha_meas : (n,) arrays, optional
            Commanded and measured azimuth. [rad]
        thrust_cmd, thrust_meas : (n,) arrays, optional
            Commanded and measured thrust. [N]

        Returns
        -------
        (n,) bool array
            Thrusters declared failed (latched).
        """
        c = self.config
        f = np.ascontiguousarray
        n_cmd, n_meas = f(n_cmd, dtype=float), f(n_meas, dtype=float)
        dt = 0.0 if self._t is None else t - self._t
        self._t = t
        if self.n_exp is None:
            self.n_exp = n_meas.copy()
            self.alpha_exp = None if alpha_meas is None else f(alpha_meas, dtype=float).copy()
        have_a = alpha_cmd is not None and alpha_meas is not None and self.alpha_exp is not None
        have_t = thrust_cmd is not None and thrust_meas is not None and self.thrust_max is not None
        z = self._zeros
        K.thruster_step(
            float(t), dt, n_cmd, n_meas, have_a,
            f(alpha_cmd, dtype=float) if have_a else z, f(alpha_meas, dtype=float) if have_a else z,
            have_t, f(thrust_cmd, dtype=float) if have_t else z,
            f(thrust_meas, dtype=float) if have_t else z, self.n_max,
            self.thrust_max if have_t else z + 1.0, c.shaft_time_constant, self._rate,
            c.speed_tolerance, self._atol, c.thrust_tolerance, c.confirm_time, self.n_exp,
            self.alpha_exp if have_a else self._zeros.copy(), self.bad_since, self.failed,
            self._code, self._en, self._ea, self._et,
        )  # fmt: skip
        for i in np.flatnonzero(self._code):
            bits = int(self._code[i])
            what = [n for b, n in ((1, "shaft speed"), (2, "azimuth"), (4, "thrust")) if bits & b]
            self.events.append(
                Event(
                    t,
                    "alarm",
                    self.source,
                    f"thruster {i + 1} failed: {', '.join(what)} off the command",
                    f"thruster {i + 1}",
                    {
                        "speed_error": float(self._en[i]),
                        "azimuth_error": float(self._ea[i]),
                        "thrust_error": float(self._et[i]),
                        "quantity": ", ".join(what),
                    },
                )
            )
        return self.failed
