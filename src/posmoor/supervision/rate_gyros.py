"""Rate-gyro fault detection, isolation and recovery (issue 13): redundant units voted.

``detection.rate_gyro_voting`` with ``sensors.gyro.count`` >= 3 units
(:class:`~posmoor.sensors.gyro.RateGyroUnits`, signal ``y_gyro_units``): the
:class:`RateGyroVoterBlock` writes the ``y_gyro`` every consumer reads (roll-pitch damping
with ``control.rpd.rate_source: gyro``, the observer's gyro-aided rates, the rate-aided
heading), so an excluded unit reaches none of them.

Why hardware redundancy and not analytic redundancy: the analytic alternative for a single
unit, the rate against the derivative of the MRU's roll and pitch, compares p with
``phi_dot`` of a signal whose wave-frequency part (p is 1e-3 rad/s in the thesis sea)
differentiated over one 0.4 s fix carries ``sqrt(2) 3.5e-4 / 0.4 = 1.2e-3 rad/s`` of MRU
noise: a residual ten times noisier than the gyro, so a CUSUM on it sees a p fault only
once it is several times the roll rate itself. Three units voted cancel the motion exactly
(each measures the same p, q, r) and leave only the units' own noise and bias: DP class 2/3
practice (three MRUs, DNV-ST-0111), the gyrocompasses' design
(:class:`~posmoor.supervision.fdi.HeadingVoterBlock`) on a 3-vector.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numba import njit

from posmoor.signals import Bus, Port, Signal
from posmoor.supervision import _kernels as K
from posmoor.supervision.blocks import log_event
from posmoor.supervision.config import RateGyroVotingConfig
from posmoor.supervision.events import Event
from posmoor.supervision.voting import SignalVoter

_UGYRO = "rad/s (p, q, r; u, v, w are NaN)"


def rate_gyro_voter(config: RateGyroVotingConfig, n: int, sample_time: float) -> SignalVoter:
    """A :class:`~posmoor.supervision.voting.SignalVoter` for ``n`` rate-gyro units' (p, q, r).

    Each unit is tested against the median of the other accepted units (``method="median"``;
    with three, the mean of the other two), per rate: jump, freeze, range and a two-sided
    CUSUM on ``z = (y_i - m_i) / (sqrt(2) noise_std)`` with ``k = shift / 2`` and the
    threshold of the design mean time between false alarms, shared among the ``3 n``
    channels (:func:`~posmoor.supervision.cusum.design_threshold`, Siegmund's ARL).

    Parameters
    ----------
    config : RateGyroVotingConfig
    n : int
        Number of units (>= 3).
    sample_time : float
        The gyros' sample time (one vote per sample). [s]
    """
    return SignalVoter(
        names=[f"rate-gyro-{k + 1}" for k in range(n)],
        sigma=np.full(n, config.noise_std),
        dim=3,
        method="median",
        prediction_std=1.0,  # no prediction: the units arbitrate each other
        jump_limit=config.jump_limit,
        freeze_time=config.freeze_time,
        readmit_time=config.readmit_time,
        sample_time=sample_time,
        drift=config.drift,
        max_abs=config.max_rate,
        source="rate-gyro",
    )


class RateGyroVoterBlock:
    """Votes among redundant rate-gyro units and writes the ``y_gyro`` the consumers read.

    At every gyro sample the units' (p, q, r) (``y_gyro_units``) go to
    :func:`rate_gyro_voter`: a unit is excluded on a jump, a freeze (a live gyro with noise
    never repeats a sample exactly), a rate out of range, a dropout (no output: excluded at
    once, so that it comes back only through readmission) or a CUSUM alarm against the median
    of the others (a bias jump too small for the jump test, a drift). The output is, per rate,
    the median of the accepted units with an output (2-out-of-3 with three: one faulty unit
    moves it by no more than the healthy units' spread, even before its exclusion; the mean
    of two). An excluded unit is readmitted after ``readmit_time`` live and within 3 sigma of
    the others.

    Recovery (``recovery: true``): the consumers read the voted rates only; with no unit left
    ``y_gyro`` is NaN, which the roll-pitch damping takes as no rate (its term is zero, RPD
    off; an ``alarm`` event says so) and the gyro-aided observer rates hold their last
    filtered value. ``recovery: false`` passes unit 1 through unchanged (the detection and
    its events still run): the no-recovery baseline. Every exclusion and readmission is an
    event with the time, the unit (``reference k (rate-gyro-k)``) and the statistic.

    Design false-alarm rate: the innovation of a healthy unit is the difference of the units'
    white noise and slow biases only (the motion cancels), white at the sample rate when
    ``noise_std`` leaves room for the bias difference; the CUSUM threshold is that of
    ``drift.mean_time_between_false_alarms`` (default 10 years) for the 3 n channels.

    Parameters
    ----------
    config : RateGyroVotingConfig
    n : int
        Number of units (>= 3).
    sample_time : float
        The gyros' sample time. [s]
    """

    name = "rate_gyro_voter"
    #: depends only on its input (from the in-chunk gyro units) and state: run on the
    #: kernel's in-chunk samples (posmoor.simulation.engine.in_chunk_blocks)
    IN_CHUNK = True
    STATE = ("_g_plus", "_g_minus", "_accepted", "_last", "_changed_at", "_consistent_since",
             "_none_left")  # fmt: skip

    def __init__(self, config: RateGyroVotingConfig, n: int, sample_time: float):
        self.config = config
        self.n = int(n)
        self.sample_time = float(sample_time)
        self.inputs = {"y_gyro_units": Port((self.n, 6), _UGYRO)}
        self.outputs = {
            "y_gyro": Signal(
                (6,),
                ("dof",),
                _UGYRO,
                "rate gyro measurement of p, q, r: the median of the accepted units "
                "(NaN: none accepted)",
            ),
            "rate_gyros_valid": Signal((), (), "-", "number of rate-gyro units accepted"),
            "rate_gyro_accepted": Signal(
                (self.n,), ("rate_gyro",), "1", "rate-gyro units accepted by the vote (1: yes)"
            ),
            "rate_gyro_cusum": Signal(
                (self.n,),
                ("rate_gyro",),
                "1",
                "largest drift CUSUM of each unit over its threshold (1: exclusion)",
            ),
        }

    def reset(self, t0: float, bus: Bus) -> None:
        v = rate_gyro_voter(self.config, self.n, self.sample_time)
        self.voter = v
        self._g_plus, self._g_minus = v.g_plus, v.g_minus
        self._accepted, self._last = v.accepted, v.last
        self._changed_at, self._consistent_since = v.changed_at, v.consistent_since
        self._none_left = np.zeros(1)  # 1 while no unit is accepted (the alarm is raised)
        self._rows = np.empty((self.n, 3))
        self._dropped = np.zeros(self.n)
        bus["y_gyro"] = np.full(6, np.nan)
        bus["rate_gyros_valid"] = float(self.n)
        bus["rate_gyro_accepted"] = np.ones(self.n)
        bus["rate_gyro_cusum"] = np.zeros(self.n)
        # the bus's arrays never move during a run: the compiled step writes into them
        self._y, self._valid = bus["y_gyro"], bus["rate_gyros_valid"]
        self._acc, self._cusum = bus["rate_gyro_accepted"], bus["rate_gyro_cusum"]

    def update(self, t: float, bus: Bus) -> None:
        v = self.voter
        # the component's state is the block's arrays (restored by name on resume)
        v.g_plus, v.g_minus = self._g_plus, self._g_minus
        v.accepted, v.last = self._accepted, self._last
        v.changed_at, v.consistent_since = self._changed_at, self._consistent_since
        rows, dropped, acc, cusum = self._rows, self._dropped, self._acc, self._cusum
        # the whole vote in one compiled call (a NumPy version cost 430 us a sample, 40 % of
        # a closed-loop run: benchmarks/bench_rate_gyro.py); Python only for events
        n_use = rate_vote(
            float(t), bus["y_gyro_units"], self.config.recovery, v.sigma, v._inv_var,
            v.jump_gate, v.freeze_time, v.readmit_time, v.max_abs, v.k, v.h, v.last,
            v.changed_at, v.accepted, v.consistent_since, v.g_plus, v.g_minus, v._fused,
            v.weights, v._code, v._stat, v._innov, v._nopred, rows, dropped, self._y, acc,
            cusum,
        )  # fmt: skip
        none_left = n_use == 0
        if dropped.any() or v._code.any() or none_left != bool(self._none_left[0]):
            self._events(t, bus, n_use)
        self._valid[...] = float(acc.sum())

    def _events(self, t: float, bus: Bus, n_use: int) -> None:
        """The sample's events: dropouts, the vote's exclusions and readmissions, and the
        loss or return of every unit."""
        v = self.voter
        n_ev = len(v.events)
        for i in np.flatnonzero(self._dropped):
            lab = v._label(int(i))
            v.events.append(
                Event(t, "exclude", v.source, f"{lab} excluded: no output (dropout)", lab, {})
            )
        if v._code.any():
            v._events(t)
        if (n_use == 0) != bool(self._none_left[0]):
            self._none_left[0] = 1.0 if n_use == 0 else 0.0
            if n_use == 0:
                msg = "no rate-gyro unit accepted: y_gyro is NaN (roll-pitch damping off)"
                if not self.config.recovery:
                    msg = "no rate-gyro unit accepted (recovery off: unit 1 still read)"
            else:
                msg = f"rate gyros back: {n_use} unit(s) accepted"
            v.events.append(Event(t, "alarm", v.source, msg, None, {}))
        for ev in v.events[n_ev:]:
            log_event(bus, ev)


@njit(cache=True)
def rate_vote(
    t, units, recovery, sigma, inv_var, jump_gate, freeze_time, readmit_time, max_abs, k, h,
    last, changed_at, accepted, consistent_since, g_plus, g_minus, fused, weights, code, stat,
    innov, nopred, rows, dropped, y, acc, cusum,
):  # fmt: skip
    """One sample of :class:`RateGyroVoterBlock`, in place; returns the number of accepted
    units with an output.

    ``rows`` (n, 3) gets the units' p, q, r from ``units`` (n, 6); an accepted unit without
    an output is excluded (``dropped[i] = 1``, its CUSUM cleared); then the
    :class:`~posmoor.supervision.voting.SignalVoter` step
    (:func:`posmoor.supervision._kernels.vote_step`, median arbiter, no prediction); ``y``
    (6,) gets, per rate, the median of the accepted units with an output (NaN: none), or unit
    1's rates without recovery; ``acc`` (n) the accepted flags, ``cusum`` (n) each unit's
    largest CUSUM over ``h``.
    """
    n = rows.shape[0]
    for i in range(n):
        good = True
        for c in range(3):
            rows[i, c] = units[i, 3 + c]
            if not math.isfinite(rows[i, c]):
                good = False
        dropped[i] = 0.0
        if accepted[i] and not good:
            accepted[i] = False
            consistent_since[i] = np.nan
            for c in range(3):
                g_plus[i, c] = 0.0
                g_minus[i, c] = 0.0
            dropped[i] = 1.0
    K.vote_step(
        t, rows, False, nopred, sigma, inv_var, True, 1.0, jump_gate, freeze_time,
        readmit_time, max_abs, k, h, last, changed_at, accepted, consistent_since, g_plus,
        g_minus, fused, weights, code, stat, innov,
    )  # fmt: skip
    buf = np.empty(n)
    n_use = 0
    for i in range(n):
        if accepted[i] and math.isfinite(rows[i, 0] + rows[i, 1] + rows[i, 2]):
            n_use += 1
    for c in range(3):
        if not recovery:
            y[3 + c] = rows[0, c]
            continue
        q = 0
        for i in range(n):
            if accepted[i] and math.isfinite(rows[i, 0] + rows[i, 1] + rows[i, 2]):
                buf[q] = rows[i, c]
                q += 1
        y[3 + c] = np.median(buf[:q]) if q else np.nan
    for i in range(n):
        acc[i] = 1.0 if accepted[i] else 0.0
        g = 0.0
        for c in range(3):
            g = max(g, g_plus[i, c], g_minus[i, c])
        cusum[i] = g / h if h > 0.0 else g
    return n_use


def scenario_blocks(scenario: Any, plant: Any) -> list:
    """The rate-gyro voter of ``detection.rate_gyro_voting`` (none without it), refusing an
    incomplete or unisolable configuration naming the field."""
    from posmoor.sensors.config import SensorsConfig, resolve_sample_time

    det = getattr(scenario, "detection", None)
    rv = det.rate_gyro_voting if det is not None else None
    sensors = scenario.sensors or SensorsConfig()
    g = sensors.gyro
    if rv is None:
        if g.enabled and g.count > 1:
            raise ValueError(
                f"sensors.gyro.count = {g.count} needs detection.rate_gyro_voting, which votes "
                "the units into the y_gyro the consumers read; allowed without it: count = 1"
            )
        return []
    if not g.enabled:
        raise ValueError(
            "detection.rate_gyro_voting needs the rate gyros (sensors.gyro.enabled: true, "
            "count >= 3); allowed without them: null"
        )
    if g.count < 3:
        why = (
            "a single unit cannot be voted on"
            if g.count == 1
            else "two units tell that they disagree, not which one is faulty"
        )
        raise ValueError(
            f"sensors.gyro.count = {g.count}: detection.rate_gyro_voting needs at least three "
            f"rate-gyro units ({why}); allowed: 3-16"
        )
    white = max(g.noise_std)
    if rv.noise_std < white:
        raise ValueError(
            f"detection.rate_gyro_voting.noise_std = {rv.noise_std} rad/s is below the gyros' "
            f"white noise (sensors.gyro.noise_std up to {white} rad/s): the CUSUM would take "
            f"the noise for a drift; allowed: >= {white}"
        )
    h = resolve_sample_time(g.sample_time, scenario.dt, "sensors.gyro.sample_time")
    return [RateGyroVoterBlock(rv, g.count, h)]


def replay(
    gyro: Any, config: RateGyroVotingConfig, t: np.ndarray, nu: np.ndarray, seed: int
) -> dict:
    """The rate-gyro units and their voter run alone on a recorded true motion.

    Both blocks read nothing but ``nu`` (and their own state), so run on the ``nu`` a
    closed-loop run recorded at every gyro sample they give that run's ``y_gyro_units``,
    exclusions and readmissions (with ``recovery: true`` the faulty unit reaches no consumer
    once excluded, and before it only through the median, so the motion does not depend on
    the fault); a test holds the two equal. Studies use it for many faults and fault-free
    hours at the cost of the sensors alone.

    Parameters
    ----------
    gyro : GyroConfig
        ``sensors.gyro`` (``count`` >= 3, with its fault windows).
    config : RateGyroVotingConfig
    t : (m,) array
        Sample times, evenly spaced by the gyros' sample time. [s]
    nu : (m, 6) array
        True velocity at ``t``. [m/s, rad/s]
    seed : int
        Scenario seed (the units' streams).

    Returns
    -------
    dict
        ``events`` (list of (t, text)), ``units`` (m, n, 6) (``y_gyro_units``), ``y_gyro``
        (m, 6), ``accepted`` (m, n), ``cusum`` (m, n) (largest drift CUSUM over its
        threshold). [rad/s, rad/s, -, -]
    """
    from posmoor.sensors.gyro import RateGyroUnits
    from posmoor.signals import U_VEL6

    t = np.asarray(t, dtype=float)
    nu = np.asarray(nu, dtype=float)
    h = float(t[1] - t[0])
    units = RateGyroUnits(gyro, h, seed)
    voter = RateGyroVoterBlock(config, units.n, h)
    specs = {"nu": Signal((6,), ("dof",), U_VEL6, "true velocity"), **units.outputs}
    specs.update(voter.outputs)
    bus = Bus(specs)
    bus["nu"] = nu[0]
    units.reset(float(t[0]), bus)
    voter.reset(float(t[0]), bus)
    m, n = t.size, units.n
    out = {
        "units": np.empty((m, n, 6)),
        "y_gyro": np.empty((m, 6)),
        "accepted": np.empty((m, n)),
        "cusum": np.empty((m, n)),
    }
    for k in range(m):
        bus["nu"] = nu[k]
        units.update(float(t[k]), bus)
        voter.update(float(t[k]), bus)
        out["units"][k] = bus["y_gyro_units"]
        out["y_gyro"][k] = bus["y_gyro"]
        out["accepted"][k] = bus["rate_gyro_accepted"]
        out["cusum"][k] = bus["rate_gyro_cusum"]
    out["events"] = list(bus.events)
    return out
