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
