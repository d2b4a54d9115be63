"""Redundant-measurement voting: position references (DGNSS, hydroacoustic, ...) and gyros.

Weighting, median voting, detection of jump, freeze and drift, exclusion and readmission,
as in a DP system's reference handling (IMCA M 103 / DNV-ST-0111 practice: at least two
references of different principles, each tested against the others and the model).
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from posmoor.supervision import _kernels as K
from posmoor.supervision.config import (
    CusumDesign,
    GyroMonitorConfig,
    HeadingVotingConfig,
    VotingConfig,
)
from posmoor.supervision.cusum import design_threshold
from posmoor.supervision.events import Event

Array = NDArray[np.float64]


class SignalVoter:
    """Votes among redundant measurements of one quantity and excludes the faulty ones.

    Each step, for every reference i with a valid sample:

    * **jump**: the step from its previous sample is longer than ``jump_limit`` plus six
      noise sigmas of a difference (``jump_gate``) -> excluded (smaller jumps are caught by
      the drift test within a sample or two);
    * **freeze**: its value has not changed for ``freeze_time`` -> excluded (a live sensor
      with noise never repeats a value exactly);
    * **range**: a component beyond ``max_abs`` -> excluded;
    * **drift**: a two-sided CUSUM per coordinate on the innovation
      ``z_i = (y_i - m_i) / sqrt(sigma_i^2 + sigma_m,i^2)``, where the arbiter ``m_i`` leaves
      i out: the median of the other accepted references (``method="median"``, three or more
      accepted) or the inverse-variance mean of the others and the observer's prediction
      (``method="weighted"``). The threshold comes from the target mean time between false
      alarms (:func:`~posmoor.supervision.cusum.design_threshold`, shared among the
      channels). Alarm -> excluded.

    An excluded reference comes back after its innovation has stayed within 3 sigma for
    ``readmit_time`` (and it is live again). The output is the inverse-variance mean of the
    accepted references (NaN when none is accepted: the observer then dead-reckons).

    Parameters
    ----------
    names : list of str
        Reference labels (events use "reference k (name)", k from 1).
    sigma : (n,) array
        Noise std of each reference. [units of the quantity]
    dim : int
        Components per sample (2 for a horizontal position, 1 for a yaw rate).
    method : {"weighted", "median"}
    prediction_std : float
        Std of the prediction used as arbiter. [units]
    jump_limit, freeze_time, readmit_time, sample_time : float
        [units], [s], [s], [s]
    drift : CusumDesign
    max_abs : float, optional
        Physical range of each component. [units]
    source : str
    """

    def __init__(
        self,
        names: list[str],
        sigma: Array,
        dim: int,
        method: str,
        prediction_std: float,
        jump_limit: float,
        freeze_time: float,
        readmit_time: float,
        sample_time: float,
        drift: CusumDesign,
        max_abs: float = math.inf,
        source: str = "voting",
    ):
        self.names = list(names)
        self.n = len(self.names)
        self.sigma = np.asarray(sigma, dtype=float)
        if self.sigma.shape != (self.n,) or not np.all(self.sigma > 0.0):
            raise ValueError(
                f"sigma = {self.sigma.tolist()}: one noise std > 0 per reference ({self.n})"
            )
        if method not in ("weighted", "median"):
            raise ValueError(f"method = {method!r}: one of 'weighted', 'median'")
        self.dim = int(dim)
        self.method = method
        self.prediction_std = float(prediction_std)
        self.jump_limit = float(jump_limit)
        self.freeze_time = float(freeze_time)
        self.readmit_time = float(readmit_time)
        self.max_abs = float(max_abs)
        # a jump: a step beyond the largest true motion between two samples plus six noise
        # sigmas of the difference of two fixes (Rayleigh tail exp(-18) ~ 1.5e-8 per sample)
        self.jump_gate = self.jump_limit + 6.0 * math.sqrt(2.0) * self.sigma
        self._inv_var = 1.0 / self.sigma**2
        self._nopred = np.zeros(self.dim)
        self._fused = np.zeros(self.dim)
        self._code = np.zeros(self.n, dtype=np.int64)
        self._stat = np.zeros(self.n)
        self._innov = np.zeros(self.n)
        self.source = source
        self.k = 0.5 * drift.shift
        self.h = design_threshold(
            drift.shift,
            drift.mean_time_between_false_alarms * self.n * self.dim,
            sample_time,
            two_sided=True,
        )
        self.g_plus = np.zeros((self.n, self.dim))
        self.g_minus = np.zeros((self.n, self.dim))
        self.accepted = np.ones(self.n, dtype=bool)
        self.weights = np.zeros(self.n)
        self.last = np.full((self.n, self.dim), np.nan)
        self.changed_at = np.full(self.n, np.nan)
        self.consistent_since = np.full(self.n, np.nan)
        self.events: list[Event] = []

    def _label(self, i: int) -> str:
        return f"reference {i + 1} ({self.names[i]})"

    def step(self, t: float, values: Array, prediction: Array | None = None) -> Array:
        """Vote on one set of samples.

        Parameters
        ----------
        t : float
            [s]
        values : (n, dim) array
            One sample per reference (NaN rows: no fix). [units]
        prediction : (dim,) array, optional
            The observer's prediction of the quantity. [units]

        Returns
        -------
        (dim,) array
            Inverse-variance mean of the accepted references (NaN if none). [units]
        """
        y = np.ascontiguousarray(values, dtype=float).reshape(self.n, self.dim)
        have = prediction is not None
        pred = np.asarray(prediction, dtype=float) if have else self._nopred
        if have and not np.all(np.isfinite(pred)):
            have, pred = False, self._nopred
        K.vote_step(
            float(t), y, have, pred, self.sigma, self._inv_var, self.method == "median",
            self.prediction_std, self.jump_gate, self.freeze_time, self.readmit_time,
            self.max_abs, self.k, self.h, self.last, self.changed_at, self.accepted,
            self.consistent_since, self.g_plus, self.g_minus, self._fused, self.weights,
            self._code, self._stat, self._innov,
        )  # fmt: skip
        if self._code.any():
            self._events(t)
        return self._fused.copy()

    def _events(self, t: float) -> None:
        for i in np.flatnonzero(self._code):
            c, st, lab = int(self._code[i]), float(self._stat[i]), self._label(i)
            if c == K.READMIT:
                msg, kind, vals = f"readmitted: consistent for {st:.3g} s", "readmit", {}
            elif c == K.JUMP:
                msg = f"excluded: jump of {st:.3g} > {self.jump_gate[i]:.3g}"
                kind, vals = "exclude", {"step": st, "limit": float(self.jump_gate[i])}
            elif c == K.FREEZE:
                msg, kind, vals = f"excluded: frozen for {st:.3g} s", "exclude", {"frozen_for": st}
            elif c == K.RANGE:
                msg = f"excluded: out of range (|value| {st:.3g} > {self.max_abs:.3g})"
                kind, vals = "exclude", {"value": st, "limit": self.max_abs}
            else:
                inn = float(self._innov[i])
                msg = f"excluded: drift (CUSUM {st:.3g} >= {self.h:.3g}, innovation {inn:.3g})"
                kind = "exclude"
                vals = {"statistic": st, "threshold": self.h, "innovation": inn}
            self.events.append(Event(t, kind, self.source, f"{lab} {msg}", lab, vals))


def position_voter(config: VotingConfig) -> SignalVoter:
    """A :class:`SignalVoter` for horizontal positions [north, east] from a VotingConfig."""
    return SignalVoter(
        names=[r.name for r in config.references],
        sigma=np.array([r.noise_std for r in config.references]),
        dim=2,
        method=config.method,
        prediction_std=config.prediction_std,
        jump_limit=config.jump_limit,
        freeze_time=config.freeze_time,
        readmit_time=config.readmit_time,
        sample_time=config.sample_time,
        drift=config.drift,
        source="position-reference",
    )


def gyro_monitor(config: GyroMonitorConfig) -> SignalVoter:
    """A :class:`SignalVoter` for yaw-rate gyros from a GyroMonitorConfig.

    With one or two gyros the arbiter is the yaw rate from the differentiated heading of the
    position reference/compass (``prediction`` in :meth:`SignalVoter.step`, std
    ``reference_std``); with three the median of the other two.
    """
    n = len(config.noise_std)
    return SignalVoter(
        names=[f"gyro {i + 1}" for i in range(n)],
        sigma=np.array(config.noise_std),
        dim=1,
        method="median" if n >= 3 else "weighted",
        prediction_std=config.reference_std,
        jump_limit=config.jump_limit,
        freeze_time=config.freeze_time,
        readmit_time=config.readmit_time,
        sample_time=config.sample_time,
        drift=config.drift,
        max_abs=config.max_rate,
        source="gyro",
    )


def heading_voter(config: HeadingVotingConfig, n: int, sample_time: float) -> SignalVoter:
    """A :class:`SignalVoter` for ``n`` gyrocompass headings [rad] (and, with
    ``config.rate_aided``, the rate-aided heading as one more, last, pseudo-reference).

    With three or more in the vote (compasses plus the aided heading) the arbiter of each is
    the median of the others (``method="median"``), so one drifting, jumping or frozen unit
    is isolated and excluded (2-out-of-3 with three). The headings must come unwrapped to one
    branch (the caller's job: :class:`~posmoor.supervision.fdi.HeadingVoterBlock`).

    Parameters
    ----------
    config : HeadingVotingConfig
    n : int
        Number of gyrocompasses (>= 2).
    sample_time : float
        Vote interval (the CUSUM's design sample). [s]
    """
    names = [f"gyrocompass-{k + 1}" for k in range(n)]
    sigma = [config.noise_std] * n
    if config.rate_aided is not None:
        names.append("rate-aided heading")
        sigma.append(config.rate_aided.noise_std)
    return SignalVoter(
        names=names,
        sigma=np.array(sigma),
        dim=1,
        method="median" if len(names) >= 3 else "weighted",
        prediction_std=1.0,  # no prediction is given: the compasses arbitrate each other
        jump_limit=config.jump_limit,
        freeze_time=config.freeze_time,
        readmit_time=config.readmit_time,
        sample_time=sample_time,
        drift=config.drift,
        source="gyrocompass",
    )


def ramp_glr_threshold(window: float, sample_time: float, mtbf: float) -> float:
    """Threshold of the two-reference ramp GLR for a design mean time between false alarms.

    For a ramp ``d_k = s (t_k - t_0)+ + e_k`` in the difference of two references (white
    ``e_k`` of std sigma per axis, pre-window mean removed), the likelihood ratio maximised
    over the slope s (2 axes) at a fixed onset t_0 is ``g = |S|^2 / (sigma^2 Q)``,
    ``S = sum tau_k r_k``, ``Q = sum tau_k^2`` (tau = t - t_0); under no fault g is
    chi-square with 2 degrees of freedom, ``P(g >= h) = exp(-h / 2)``. The test takes the
    largest g over the ``window / sample_time`` onsets of the window; a Bonferroni bound over
    them and over the samples of ``mtbf`` gives ``h = 2 ln(n_onsets mtbf / sample_time)``
    (conservative: neighbouring onsets and samples are strongly correlated). [-]

    Parameters
    ----------
    window, sample_time, mtbf : float
        [s], [s], [s]
    """
    n = max(window / sample_time, 1.0)
    return 2.0 * math.log(n * mtbf / sample_time)


def ramp_kink(t: Array, y: Array, t0: float, sigma: float) -> tuple[float, float]:
    """Velocity step at ``t0`` in one low-frequency record: least squares of
    ``y = a + b (t - t0) + kappa (t - t0)+`` (a line plus a kink), and the std of
    ``kappa`` from white noise ``sigma``. ([m/s], [m/s]); (0, inf) with too few samples.

    Parameters
    ----------
    t, y : (m,) arrays
        [s], [m] (NaN: no sample)
    t0 : float
        [s]
    sigma : float
        [m]
    """
    ok = np.isfinite(y)
    x = (np.asarray(t, dtype=float)[ok] - t0) / 10.0  # conditioning: tens of seconds
    if x.size < 4 or x.max() <= 0.0 or x.min() >= 0.0:
        return 0.0, math.inf
    A = np.column_stack([np.ones_like(x), x, np.maximum(x, 0.0)])
    AtA = A.T @ A
    beta = np.linalg.solve(AtA, A.T @ y[ok])
    var = sigma**2 * np.linalg.inv(AtA)[2, 2]
    return float(beta[2]) / 10.0, math.sqrt(var) / 10.0


def isolate_ramp(
    t: Array, y: Array, t0: float, sigma: Array, motion_std: Array
) -> tuple[int, float, Array]:
    """Which of two references carries a ramp that starts at ``t0``: the rig's inertia.

    Both references see the same true motion ``x(t)``, so their difference cannot say which
    one drifts. The physics can, in part: a drift-off puts a velocity step ``s`` at ``t0``
    into one reference, while the rig's true low-frequency velocity (wave-frequency motion
    taken out with the observer's estimate) changes only as its unmodelled loads allow. Fit
    each reference and axis with a line plus a kink at ``t0`` (:func:`ramp_kink`), giving
    ``kappa_r = m + s_r + n_r``: ``m`` the kink-like part of the true motion over the window
    (common to both, std ``motion_std`` per axis, learnt from fault-free windows), ``s_r``
    the fault (zero for the healthy one), ``n_r`` the fit's noise (std from the reference's
    white noise). If reference 0 drifts, ``kappa_1 ~ N(0, motion_std^2 + std_1^2)`` while
    ``kappa_0`` is free, and the other way round, so twice the log-likelihood ratio of "0
    drifts" against "1 drifts" is (up to the log-determinant term, dropped)

        L = sum_axes kappa_0^2 / (motion_std^2 + std_0^2) - kappa_1^2 / (motion_std^2 + std_1^2)

    ``L > 0`` names reference 0. An axis along which the rig's slow motion is lively (surge
    in a head sea: slow-drift loads change its velocity by centimetres per second within
    20 s) has a large ``motion_std`` and weighs little; an axis across the sea decides.

    Parameters
    ----------
    t : (m,) array
        Sample times. [s]
    y : (m, 2, 2) array
        [sample, reference, north/east] low-frequency fixes, NaN where a reference has none.
        [m]
    t0 : float
        Onset of the ramp (the GLR's estimate). [s]
    sigma : (2,) array
        White-noise std of each reference. [m]
    motion_std : (2,) array
        Std of the true motion's kink estimate over such a window, north and east. [m/s]

    Returns
    -------
    faulty : int
        0 or 1.
    statistic : float
        ``|L|`` (twice the log-likelihood ratio of the choice against the other). [-]
    kappa : (2, 2) array
        The kinks [reference, north/east]. [m/s]
    """
    kap = np.zeros((2, 2))
    L = 0.0
    for c in range(2):
        v = []
        for r in range(2):
            k, sd = ramp_kink(t, y[:, r, c], t0, float(sigma[r]))
            if not math.isfinite(sd):
                return 0, 0.0, kap
            kap[r, c] = k
            v.append(float(motion_std[c]) ** 2 + sd**2)
        L += kap[0, c] ** 2 / v[0] - kap[1, c] ** 2 / v[1]
    return (0 if L > 0.0 else 1), abs(L), kap
