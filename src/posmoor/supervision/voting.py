"""Redundant-measurement voting: position references (DGNSS, hydroacoustic, ...) and gyros.

Weighting, median voting, detection of jump, freeze and drift, exclusion and readmission,
as in a DP system's reference handling (IMCA M 103 / DNV-ST-0111 practice: at least two
references of different principles, each tested against the others and the model).
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from posmoor.supervision.config import CusumDesign, GyroMonitorConfig, VotingConfig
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

    def _exclude(self, t: float, i: int, why: str, values: dict) -> None:
        self.accepted[i] = False
        self.consistent_since[i] = np.nan
        self.g_plus[i] = 0.0
        self.g_minus[i] = 0.0
        self.events.append(
            Event(
                t,
                "exclude",
                self.source,
                f"{self._label(i)} excluded: {why}",
                self._label(i),
                values,
            )
        )

    def _arbiter(self, i: int, y: Array, ok: Array, prediction: Array | None):
        """Leave-one-out arbiter value and std for reference i (None if there is none)."""
        others = ok & self.accepted
        others[i] = False
        if self.method == "median" and others.sum() >= 2:
            idx = np.flatnonzero(others)
            return np.median(y[idx], axis=0), float(np.median(self.sigma[idx]))
        w = []
        v = []
        for j in np.flatnonzero(others):
            w.append(1.0 / self.sigma[j] ** 2)
            v.append(y[j])
        if prediction is not None and np.all(np.isfinite(prediction)):
            w.append(1.0 / self.prediction_std**2)
            v.append(np.asarray(prediction, dtype=float))
        if not w:
            return None, None
        w = np.asarray(w)
        return (w[:, None] * np.asarray(v)).sum(axis=0) / w.sum(), float(1.0 / math.sqrt(w.sum()))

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
        # plain floats: n and dim are small, and NumPy's per-call cost would dominate
        y = np.asarray(values, dtype=float).reshape(self.n, self.dim)
        Y = y.tolist()
        ok = [all(math.isfinite(v) for v in row) for row in Y]
        last = self.last.tolist()
        for i in range(self.n):
            if not ok[i]:
                continue
            step = [a - b for a, b in zip(Y[i], last[i], strict=True)]
            finite = all(math.isfinite(v) for v in step)
            if not finite or any(v != 0.0 for v in step) or math.isnan(self.changed_at[i]):
                self.changed_at[i] = t
            if not self.accepted[i]:
                continue
            jump = math.sqrt(sum(v * v for v in step)) if finite else 0.0
            peak = max(abs(v) for v in Y[i])
            if jump > self.jump_gate[i]:
                self._exclude(
                    t,
                    i,
                    f"jump of {jump:.3g} > {self.jump_gate[i]:.3g}",
                    {"step": jump, "limit": float(self.jump_gate[i])},
                )
            elif t - self.changed_at[i] >= self.freeze_time - 1e-9:
                self._exclude(
                    t,
                    i,
                    f"frozen for {t - self.changed_at[i]:.3g} s",
                    {"frozen_for": t - self.changed_at[i]},
                )
            elif peak > self.max_abs:
                self._exclude(
                    t,
                    i,
                    f"out of range (|value| > {self.max_abs:.3g})",
                    {"value": peak, "limit": self.max_abs},
                )
        ok_arr = np.array(ok)
        for i in range(self.n):
            if not ok[i]:
                continue
            m, sm = self._arbiter(i, y, ok_arr, prediction)
            if m is None:
                continue
            inv = 1.0 / math.sqrt(self.sigma[i] ** 2 + sm**2)
            dev = [a - b for a, b in zip(Y[i], m.tolist(), strict=True)]
            z = [v * inv for v in dev]
            if self.accepted[i]:
                gp, gm = self.g_plus[i], self.g_minus[i]
                stat = 0.0
                for c in range(self.dim):
                    gp[c] = max(0.0, gp[c] + z[c] - self.k)
                    gm[c] = max(0.0, gm[c] - z[c] - self.k)
                    stat = max(stat, gp[c], gm[c])
                if stat >= self.h:
                    norm = math.sqrt(sum(v * v for v in dev))
                    self._exclude(
                        t,
                        i,
                        f"drift (CUSUM {stat:.3g} >= {self.h:.3g}, innovation {norm:.3g})",
                        {"statistic": stat, "threshold": self.h, "innovation": norm},
                    )
            else:
                live = t - self.changed_at[i] < self.freeze_time
                if live and all(abs(v) <= 3.0 for v in z):
                    if math.isnan(self.consistent_since[i]):
                        self.consistent_since[i] = t
                    elif t - self.consistent_since[i] >= self.readmit_time - 1e-9:
                        self.accepted[i] = True
                        self.events.append(
                            Event(
                                t,
                                "readmit",
                                self.source,
                                f"{self._label(i)} readmitted: consistent for "
                                f"{t - self.consistent_since[i]:.3g} s",
                                self._label(i),
                            )
                        )
                else:
                    self.consistent_since[i] = np.nan
        self.last[ok_arr] = y[ok_arr]
        use = ok_arr & self.accepted
        w = np.where(use, self._inv_var, 0.0)
        tot = float(w.sum())
        self.weights = w / tot if tot > 0.0 else w
        if tot == 0.0:
            return np.full(self.dim, np.nan)
        return self.weights[use] @ y[use]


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
