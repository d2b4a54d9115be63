"""Fault detection, isolation and recovery blocks for thrusters, position references and gyros
(issue 13), built from a scenario's ``detection:`` section.

- ``thruster_monitor`` (``detection.thruster_monitor``): reads ``thrust_cmd``,
  ``alpha_cmd``, ``shaft_speed``, ``azimuth``; writes ``thrusters_failed_mask`` (r),
  ``thrusters_failed``, ``thruster_speed_error`` (r), ``thruster_azimuth_error`` (r).
- ``position_voter`` (``detection.voting``, with ``sensors.hydroacoustic`` and/or
  ``sensors.position_2``): reads each reference's fix and, one sample late, ``eta_hat`` and
  ``eta_wf_hat``; writes ``y_position`` (what the observer reads), ``references_valid``,
  ``reference_weights`` (n), ``references_disagree``.
- ``gyro_monitor`` (``detection.gyro_monitor``): reads ``y_gyro``, ``y_position``; writes
  ``yaw_rate_voted``, ``gyros_valid``.
- ``rate_gyro_voter`` (``detection.rate_gyro_voting``, with ``sensors.gyro.count`` >= 3;
  :mod:`posmoor.supervision.rate_gyros`): reads ``y_gyro_units``; writes the ``y_gyro`` every
  consumer reads, ``rate_gyros_valid``, ``rate_gyro_accepted`` (n), ``rate_gyro_cusum`` (n).

Recovery: the allocation reads ``thrusters_failed_mask`` one sample late and removes a failed
thruster (it gets no thrust from then on); the observer reads the voted ``y_position``, so a
rejected reference no longer reaches it. Each block wraps a component of
:mod:`posmoor.supervision.detectors` / :mod:`posmoor.supervision.voting` (usable on their own)
and keeps its mutable state in NumPy arrays named in ``STATE`` (``posmoor run --resume``).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from posmoor.signals import U_POS6, Bus, Port, Signal
from posmoor.supervision import _kernels as K
from posmoor.supervision.blocks import log_event
from posmoor.supervision.config import (
    GyroMonitorConfig,
    HeadingVotingConfig,
    ThrusterMonitorConfig,
    VotingConfig,
)
from posmoor.supervision.detectors import ThrusterMonitor
from posmoor.supervision.events import Event
from posmoor.supervision.rate_gyros import scenario_blocks as rate_gyro_blocks
from posmoor.supervision.voting import (
    gyro_monitor,
    heading_voter,
    isolate_ramp,
    position_voter,
    ramp_glr_threshold,
    ramp_kink,
)
from posmoor.thrusters.blocks import _RAMP_BW


def _scalar(unit: str, long_name: str) -> Signal:
    return Signal((), (), unit, long_name)


def commanded_shaft_speed(thrust_cmd: np.ndarray, thrusters: list) -> np.ndarray:
    """Shaft speed a thrust command asks for: eq. 2.29a inverted, ``n = sign(T) sqrt(|T| /
    (K_T rho D^4))``, the thrust clipped to the bollard limits (what the drive's speed
    controller sets as its reference). [rev/s]

    Parameters
    ----------
    thrust_cmd : (r,) array
        [N]
    thrusters : list of ThrusterData
    """
    return _SpeedMap(thrusters)(thrust_cmd)


class _SpeedMap:
    """:func:`commanded_shaft_speed` with the thrusters' constants formed once (vectorised)."""

    def __init__(self, thrusters: list):
        c = np.array(
            [
                (
                    t.kt_forward * t.rho * t.diameter**4,
                    t.kt_reverse * t.rho * t.diameter**4,
                    t.bollard_thrust_forward,
                    t.bollard_thrust_reverse,
                    t.max_shaft_speed,
                )
                for t in thrusters
            ]
        )
        self.ct_f, self.ct_r, self.t_f, self.t_r, self.n_max = (
            np.ascontiguousarray(x) for x in c.T
        )

    def __call__(self, thrust_cmd: np.ndarray) -> np.ndarray:
        out = np.empty(self.n_max.size)
        T = np.ascontiguousarray(thrust_cmd, dtype=float)
        K.shaft_speed_cmd(T, self.ct_f, self.ct_r, self.t_f, self.t_r, self.n_max, out)
        return out


class ThrusterMonitorBlock:
    """Failed thruster (:class:`~posmoor.supervision.detectors.ThrusterMonitor`) as a block.

    At each update (the thruster block's sample time) the shaft speed and azimuth the thruster
    block reports are compared with what the commands held over the last sample should have
    given: the commanded speed (:func:`commanded_shaft_speed`) through the lag
    ``shaft_time_constant``, the commanded azimuth through the slew limit (the thrusters' own
    ``azimuth_rate`` unless the configuration sets ``azimuth_rate_deg``). An error beyond its
    tolerance for ``confirm_time`` isolates the thruster: an ``alarm`` event with the time, the
    thruster (user numbering), the quantity and the errors, and ``thrusters_failed_mask`` [1]
    set for it (latched), which the allocation reads to remove it.

    False alarms: the tolerances (15 % of the rated shaft speed, 15 deg) sit well above a
    healthy drive's mismatch against the first-order model (largest seen in one hour of
    thesis-study: see docs/supervision.md), so the design false-alarm rate is zero in the
    sense of a deterministic margin, not a statistical one. Not seen: a trip while the command
    is below the speed tolerance, a frozen azimuth whose command does not move, and a thrust
    loss (the shaft still turns as commanded; no thrust measurement is assumed).

    Parameters
    ----------
    config : ThrusterMonitorConfig
    thrusters : list of ThrusterData
        At the scenario's scale.
    sample_time : float
        [s]
    """

    name = "thruster_monitor"
    STATE = ("_n_exp", "_a_exp", "_bad_since", "_failed", "_prev", "_t_last")

    def __init__(
        self,
        config: ThrusterMonitorConfig,
        thrusters: list,
        sample_time: float,
        scale: float = 1.0,
    ):
        self.thrusters = list(thrusters)
        r = len(self.thrusters)
        rt = math.sqrt(float(scale))  # Froude: model-scale drives are sqrt(scale) faster
        upd: dict = {}
        if "azimuth_rate_deg" not in config.model_fields_set:
            upd["azimuth_rate_deg"] = math.degrees(min(t.azimuth_rate for t in self.thrusters))
        if "shaft_time_constant" not in config.model_fields_set:
            # the drive's speed-reference ramp dominates the response (the speed loop is
            # twice as fast): one hour of thesis-study fits within 2 % of the rated speed
            upd["shaft_time_constant"] = 1.0 / (_RAMP_BW * rt)
        config = config.model_copy(update=upd)
        self.config = config
        self.r = r
        self.sample_time = float(sample_time)
        self.n_max = np.array([t.max_shaft_speed for t in self.thrusters])
        self._speed = _SpeedMap(self.thrusters)
        self.inputs = {
            "thrust_cmd": Port((r,), "N"),
            "alpha_cmd": Port((r,), "rad"),
            "shaft_speed": Port((r,), "rev/s"),
            "azimuth": Port((r,), "rad"),
        }
        self.outputs = {
            "thrusters_failed_mask": Signal(
                (r,), ("thruster",), "1", "thrusters detected failed (1 failed)"
            ),
            "thrusters_failed": _scalar("-", "number of thrusters detected failed"),
            "thruster_speed_error": Signal(
                (r,),
                ("thruster",),
                "1",
                "|measured - expected shaft speed| / rated shaft speed (monitor statistic)",
            ),
            "thruster_azimuth_error": Signal(
                (r,), ("thruster",), "rad", "|measured - expected azimuth| (monitor statistic)"
            ),
        }

    def reset(self, t0: float, bus: Bus) -> None:
        self.mon = ThrusterMonitor(self.config, self.n_max)
        r = self.r
        self._n_exp = np.full(r, np.nan)
        self._a_exp = np.full(r, np.nan)
        self._bad_since = self.mon.bad_since
        self._failed = self.mon.failed
        # the commands held since the last update: [n_cmd, alpha_cmd]
        self._prev = np.full((2, r), np.nan)
        self._t_last = np.full(1, np.nan)
        self._dirty = True
        bus["thrusters_failed_mask"] = np.zeros(r)
        bus["thrusters_failed"] = 0.0
        bus["thruster_speed_error"] = np.zeros(r)
        bus["thruster_azimuth_error"] = np.zeros(r)

    def update(self, t: float, bus: Bus) -> None:
        m = self.mon
        m.bad_since, m.failed = self._bad_since, self._failed
        n_meas, a_meas = bus["shaft_speed"], bus["azimuth"]
        n_ev = len(m.events)
        if np.isfinite(self._t_last[0]) and np.all(np.isfinite(self._prev)):
            # the component's state is the block's arrays (updated in place by its kernel)
            m._t = float(self._t_last[0])
            m.n_exp, m.alpha_exp = self._n_exp, self._a_exp
            m.step(t, self._prev[0], n_meas, self._prev[1], a_meas)
            bus["thruster_speed_error"] = m._en
            bus["thruster_azimuth_error"] = m._ea
        else:  # first sample: the expected state starts at the measured one
            self._n_exp[:] = n_meas
            self._a_exp[:] = a_meas
        self._t_last[0] = t
        self._prev[0] = self._speed(bus["thrust_cmd"])
        self._prev[1] = bus["alpha_cmd"]
        if self._dirty or len(m.events) > n_ev:
            self._dirty = False
            for ev in m.events[n_ev:]:
                log_event(bus, ev)
            bus["thrusters_failed_mask"] = self._failed.astype(float)
            bus["thrusters_failed"] = float(self._failed.sum())


class PositionVoterBlock:
    """Votes among the position references and writes the fix the observer reads.

    Reads each reference's fix (``y_position_dgnss`` from ``sensors.position``,
    ``y_hydroacoustic`` with its time of validity ``t_hydroacoustic`` from
    ``sensors.hydroacoustic``) and, one sample late, the observer's prediction of the
    measurement ``p = eta_hat + eta_wf_hat`` (north, east). A fix with latency is moved to the
    present with the observer's own motion over the latency, ``y + p(t) - p(t_valid)``
    (interpolated in the recent history of p). The horizontal fixes go to a
    :class:`~posmoor.supervision.voting.SignalVoter` (jump, freeze, range and CUSUM drift
    tests, inverse-variance weighting, readmission); ``y_position`` is the primary sensor's
    output with north and east replaced by the voted fix (NaN, so that the observer
    dead-reckons, while no reference is accepted). Heave, roll, pitch and yaw (MRU and
    gyrocompass) pass through. The whole update is one compiled call
    (:func:`posmoor.supervision._kernels.voter_update`, on the bus arrays bound at reset);
    Python runs only when something happens (an event, a disagreement).

    **Three or more references** (``method: median``): each is tested against the median of
    the others, so a drifting one is isolated and excluded (the fused fix then comes from the
    others); while none is accepted the observer's prediction arbitrates readmission.

    **Two references**: the CUSUM on their difference detects that they disagree, not which
    one is wrong (the observer follows the fused fix, so its prediction sides with the more
    precise one). Without ``two_reference`` both are kept, ``references_disagree`` is set and
    an ``alarm`` event asks for the operator. With ``two_reference``, a GLR for a ramp in
    their difference (:func:`~posmoor.supervision.voting.ramp_glr_threshold`) detects a
    drift-off, and :func:`~posmoor.supervision.voting.isolate_ramp` names the reference with
    the velocity step the rig's inertia rules out; that one is excluded (an ``exclude``
    event with both statistics). When the isolation is not clear (``isolation_margin``) the
    alarm is raised and both are kept; it is tried again at each later alarm sample. A jump,
    freeze or range fault is isolated by its own test in either case.

    Parameters
    ----------
    config : VotingConfig
    sources : list of (signal, time-of-validity signal or None, latency [s])
        One per reference of ``config.references``, in that order.
    sample_time : float
        The primary reference's sample time (one vote per fix). [s]
    white_std : (n,) array, optional
        White-noise std of each reference's horizontal fix (for the two-reference test;
        default: the voting ``noise_std``). [m]
    pair_sample_time : float, optional
        Interval of the samples with both fixes, the slower reference's (two-reference
        test; default ``sample_time``). [s]
    """

    name = "position_voter"
    STATE = (
        "_g_plus", "_g_minus", "_accepted", "_weights", "_last", "_changed_at",
        "_consistent_since", "_hist", "_head", "_t_seen", "_disagree", "_glr_ring",
        "_glr_head", "_glr_mu", "_glr_out", "_iso_hist", "_iso_head", "_cal",
    )  # fmt: skip

    #: Length of the prediction history kept for latency compensation [s].
    HISTORY = 30.0

    def __init__(
        self,
        config: VotingConfig,
        sources: list,
        sample_time: float,
        white_std=None,
        pair_sample_time: float | None = None,
    ):
        self.config = config
        self.sources = list(sources)
        self.n = len(self.sources)
        self.sample_time = float(sample_time)
        self.inputs = {
            "eta_hat": Port((6,), U_POS6, delayed=True),
            "eta_wf_hat": Port((6,), U_POS6, delayed=True),
        }
        for sig, tsig, _ in self.sources:
            self.inputs[sig] = Port((6,), U_POS6)
            if tsig is not None:
                self.inputs[tsig] = Port((), "s")
        self.outputs = {
            "y_position": Signal(
                (6,),
                ("dof",),
                U_POS6,
                "position fix for the observer: voted north and east (NaN: no reference "
                "accepted), the other DOFs from the primary reference",
            ),
            "references_valid": _scalar("-", "number of position references accepted"),
            "reference_weights": Signal(
                (self.n,), ("reference",), "1", "weight of each reference in the voted fix"
            ),
            "references_disagree": _scalar(
                "1", "two references disagree and cannot be told apart (1: yes)"
            ),
        }
        self._primary = self.sources[0][0]
        self._nh = int(round(self.HISTORY / self.sample_time)) + 2
        self._lat = np.array([float(lat) for _, _, lat in self.sources])
        self._has_tv = np.array([tsig is not None for _, tsig, _ in self.sources])
        self.white_std = (
            np.array([r.noise_std for r in config.references], dtype=float)
            if white_std is None
            else np.asarray(white_std, dtype=float)
        )
        tr = config.two_reference
        self.pair = tr
        if tr is not None:
            s2 = (
                tr.noise_std**2
                if tr.noise_std is not None
                else float(np.sum(self.white_std[:2] ** 2))
            )
            self._glr = np.array([s2, 0.0])  # [sigma^2, threshold]
        # pair samples come at the slower reference's fixes (the HPR's pings)
        self._pair_dt = float(pair_sample_time or self.sample_time)
        self._n_glr = 0
        self._n_iso = 0

    def reset(self, t0: float, bus: Bus) -> None:
        v = position_voter(self.config)
        self.voter = v
        n, tr = self.n, self.pair
        # two-reference GLR: ring of [t, d_north, d_east] pair samples, pre-window mean
        # [have, north, east], [g, t0, s_north, s_east, threshold]; isolation history of
        # [t, y1 (2), y2 (2), eta_wf_hat (2)]
        self._n_glr = int(math.ceil(tr.window / self._pair_dt)) if tr is not None else 1
        self._n_iso = (
            int(math.ceil((tr.window + tr.lead) / self.sample_time)) + 2 if tr is not None else 1
        )
        # every float state array is a view into one buffer, so that the compiled update
        # takes one argument for all of them (K.VOTER_STATE order); restored in place
        shapes = {
            "g_plus": ((n, 2), 0.0), "g_minus": ((n, 2), 0.0), "last": ((n, 2), np.nan),
            "changed_at": ((n,), np.nan), "consistent_since": ((n,), np.nan),
            "weights": ((n,), 0.0), "hist": ((self._nh, 3), np.nan), "head": ((1,), 0.0),
            "t_seen": ((n,), np.nan), "vals": ((n, 2), np.nan),
            "glr_ring": ((self._n_glr, 3), np.nan), "glr_head": ((1,), 0.0),
            "glr_mu": ((3,), 0.0), "glr_out": ((5,), 0.0),
            "iso_hist": ((self._n_iso, 7), np.nan), "iso_head": ((1,), 0.0),
            "fused": ((2,), 0.0), "stat": ((n,), 0.0), "innov": ((n,), 0.0),
        }  # fmt: skip
        sizes = [int(np.prod(shapes[k][0])) for k in K.VOTER_STATE]
        self._so = np.concatenate([[0], np.cumsum(sizes)]).astype(np.int64)
        self._buf = np.empty(int(self._so[-1]))
        for j, k in enumerate(K.VOTER_STATE):
            shape, fill = shapes[k]
            view = self._buf[self._so[j] : self._so[j + 1]].reshape(shape)
            view[...] = fill
            setattr(self, "_" + k, view)
        self._accepted, self._before = v.accepted, np.ones(n, dtype=bool)
        v.g_plus, v.g_minus, v.last = self._g_plus, self._g_minus, self._last
        v.changed_at, v.consistent_since = self._changed_at, self._consistent_since
        v.weights, v._fused, v._stat, v._innov = self._weights, self._fused, self._stat, self._innov
        self._disagree = np.array([0.0, np.nan])  # [flag, consistent since [s]]
        # learnt kink spread of the true motion: [windows, mean square north, east, next [s]]
        self._cal = np.array([0.0, 0.0, 0.0, t0 + (tr.lead + tr.calibration_span if tr else 0)])
        self._glr_a = 0.0
        if tr is not None:
            self._glr[1] = ramp_glr_threshold(
                tr.window, self._pair_dt, tr.mean_time_between_false_alarms
            )
            self._glr_out[4] = self._glr[1]
            self._glr_a = 1.0 - math.exp(-self._pair_dt / tr.baseline_time_constant)
        self._par = np.array(
            [
                float(v.method == "median"), v.prediction_std, v.freeze_time, v.readmit_time,
                v.max_abs, v.k, v.h, float(tr is not None), self._glr_a,
                float(self._glr[0]) if tr is not None else 1.0, self.config.late_only_gain,
            ]
        )  # fmt: skip
        bus["y_position"] = np.full(6, np.nan)
        bus["references_valid"] = float(self.n)
        bus["reference_weights"] = np.full(self.n, 1.0 / self.n)
        bus["references_disagree"] = 0.0
        # the bus signals read and written, as offsets into its one buffer
        names = ["eta_hat", "eta_wf_hat", "y_position", "references_valid", "reference_weights"]
        names += ["references_disagree"] + [sig for sig, _, _ in self.sources]
        off = [bus.offsets[x][0] for x in names]
        off += [bus.offsets[ts][0] if ts is not None else -1 for _, ts, _ in self.sources]
        self._io = np.array(off, dtype=np.int64)
        self._bus_buf = bus.buffer
        for x in names:  # each is a view of that buffer (Bus: one array per run)
            assert np.shares_memory(bus[x], self._bus_buf), x
        self._y_out = bus["y_position"]
        self._rv = bus["references_valid"].reshape(1)
        self._rw = bus["reference_weights"]
        self._rd = bus["references_disagree"].reshape(1)

    def _bind(self) -> None:
        v = self.voter  # its state is the block's arrays (restored in place or not)
        v.g_plus, v.g_minus = self._g_plus, self._g_minus
        v.accepted, v.weights, v.last = self._accepted, self._weights, self._last
        v.changed_at, v.consistent_since = self._changed_at, self._consistent_since

    def _pairwise(self, t: float, vals: np.ndarray, fused: np.ndarray, new: list, pair):
        """Two references: a drift alarm says that they disagree, not which one drifts (the
        observer follows the fused fix, so its prediction sides with the more precise one).
        Both stay in use; ``references_disagree`` is set and one ``alarm`` event is logged,
        until their difference has stayed within 3 sigma for ``readmit_time``."""
        v = self.voter
        drift = [e for e in new if e.kind == "exclude" and "drift" in e.message]
        if drift:
            self._accepted[pair] = True  # undo the exclusion the component made by index order
            self._consistent_since[pair] = np.nan
            self._g_plus[pair] = 0.0
            self._g_minus[pair] = 0.0
            ok = np.all(np.isfinite(vals), axis=1) & pair
            w = np.where(ok, 1.0 / v.sigma**2, 0.0)
            self._weights[:] = w / w.sum()
            fused = self._weights @ np.where(ok[:, None], vals, 0.0)
            new = [e for e in new if e not in drift]
            if self._disagree[0] == 0.0:
                ev = drift[0]
                labels = " and ".join(v._label(j) for j in np.flatnonzero(pair))
                new.append(
                    Event(
                        t,
                        "alarm",
                        v.source,
                        f"{labels} disagree (CUSUM {ev.values['statistic']:.3g} >= "
                        f"{ev.values['threshold']:.3g}, difference "
                        f"{ev.values['innovation']:.3g} m); two references cannot tell which "
                        "one drifts: both kept, operator action needed",
                        labels,
                        ev.values,
                    )
                )
            self._disagree[:] = (1.0, np.nan)
        elif self._disagree[0] == 1.0 and np.all(np.isfinite(vals[pair])):
            i, j = np.flatnonzero(pair)
            d = math.hypot(*(vals[i] - vals[j])) / math.hypot(v.sigma[i], v.sigma[j])
            if d > 3.0:
                self._disagree[1] = np.nan
            elif math.isnan(self._disagree[1]):
                self._disagree[1] = t
            elif t - self._disagree[1] >= self.config.readmit_time - 1e-9:
                self._disagree[:] = (0.0, np.nan)
                new.append(Event(t, "readmit", v.source, "position references agree again", "", {}))
        return fused, new

    def _isolate(self, t: float, vals: np.ndarray, fused: np.ndarray, new: list):
        """The ramp GLR has alarmed: isolate by the rig's inertia and exclude the faulty
        reference, or raise the disagreement alarm (both kept) when it is not clear."""
        v, tr = self.voter, self.pair
        g, t0, sn, se = (float(x) for x in self._glr_out[:4])
        h = self._history(t0 - tr.lead)
        y = np.stack([h[:, 1:3] - h[:, 5:7], h[:, 3:5] - h[:, 5:7]], axis=1)
        # the motion's kink spread learnt over span seconds after an onset, grown in
        # proportion for a longer stretch (a velocity change grows with time)
        grow = max(1.0, (t - t0) / tr.calibration_span)
        ms = np.sqrt(np.maximum(self._cal[1:3], 1e-8)) * grow
        if self._cal[0] >= tr.calibration_windows and t - t0 <= tr.isolation_time + 1e-9:
            f, stat, kap = isolate_ramp(h[:, 0], y, t0, self.white_std[:2], ms)
        else:  # spread not learnt yet, or too late after the onset: no isolation
            f, stat, kap = 0, 0.0, np.zeros((2, 2))
        vals_ = {
            "glr": g,
            "threshold": float(self._glr[1]),
            "onset_s": t0,
            "slope_north": sn,
            "slope_east": se,
            "isolation": stat,
            "isolation_margin": tr.isolation_margin,
            "kink_1_north": float(kap[0, 0]),
            "kink_1_east": float(kap[0, 1]),
            "kink_2_north": float(kap[1, 0]),
            "kink_2_east": float(kap[1, 1]),
            "motion_kink_std_north": float(ms[0]),
            "motion_kink_std_east": float(ms[1]),
        }
        if stat >= tr.isolation_margin:
            lab = v._label(f)
            self._accepted[f] = False
            self._consistent_since[f] = np.nan
            self._g_plus[f] = 0.0
            self._g_minus[f] = 0.0
            self._glr_ring[:] = np.nan
            self._glr_mu[:] = 0.0
            self._disagree[:] = (0.0, np.nan)
            o = 1 - f
            ok = bool(np.all(np.isfinite(vals[o])))
            self._weights[:] = 0.0
            self._weights[o] = 1.0 if ok else 0.0
            fused = vals[o].copy() if ok else np.full(2, np.nan)
            new.append(
                Event(
                    t,
                    "exclude",
                    v.source,
                    f"{lab} excluded: drift (two-reference ramp GLR {g:.3g} >= "
                    f"{self._glr[1]:.3g} from {t0:.1f} s, slope "
                    f"{math.hypot(sn, se):.3g} m/s; isolated by the rig's inertia, "
                    f"{stat:.3g} >= {tr.isolation_margin:.3g})",
                    lab,
                    vals_,
                )
            )
        elif self._disagree[0] == 0.0:
            labels = " and ".join(v._label(j) for j in range(2))
            new.append(
                Event(
                    t,
                    "alarm",
                    v.source,
                    f"{labels} disagree (two-reference ramp GLR {g:.3g} >= {self._glr[1]:.3g}"
                    f" from {t0:.1f} s); isolation unclear ({stat:.3g} < "
                    f"{tr.isolation_margin:.3g}): both kept, operator action needed",
                    labels,
                    vals_,
                )
            )
            self._disagree[:] = (1.0, np.nan)
        return fused, new

    def _history(self, since: float) -> np.ndarray:
        """Rows of the isolation history from ``since`` on, oldest first."""
        k = int(self._iso_head[0])
        h = np.roll(self._iso_hist, -(k + 1), axis=0)
        return h[np.isfinite(h[:, 0]) & (h[:, 0] >= since - 1e-9)]

    def _calibrate(self, t: float) -> None:
        """One fault-free window: the kink at ``t - span`` of reference 1's low-frequency
        fix, less its noise share, into the mean square of the true motion's kink per axis
        (while both references are in use, agree and the GLR is quiet)."""
        tr, c = self.pair, self._cal
        c[3] = t + tr.calibration_span
        quiet = self._glr_out[0] < 0.5 * self._glr[1] and self._disagree[0] == 0.0
        if not (quiet and self._accepted[:2].all()):
            return
        t0 = t - tr.calibration_span
        h = self._history(t0 - tr.lead)
        ms = np.zeros(2)
        for ax in range(2):
            k, sd = ramp_kink(h[:, 0], h[:, 1 + ax] - h[:, 5 + ax], t0, self.white_std[0])
            if not math.isfinite(sd):
                return
            ms[ax] = k * k - sd * sd
        a = 1.0 - math.exp(-tr.calibration_span / tr.calibration_time_constant)
        a = max(1.0 / (c[0] + 1.0), a)  # a plain mean of the first windows
        c[1:3] += a * (ms - c[1:3])
        c[0] += 1.0

    def update(self, t: float, bus: Bus) -> None:
        v = self.voter
        if self.pair is not None and t >= self._cal[3] - 1e-9:
            self._calibrate(t)
        f = K.voter_update(
            t, self._bus_buf, self._io, self._buf, self._so, self._accepted, self._before,
            v._code, v.sigma, v._inv_var, v.jump_gate, self._lat, self._par,
        )  # fmt: skip
        # bit flags: 1 GLR alarm, 2 an event code, 4 two references were in use
        if f & 3 or (f & 4 and self._disagree[0] == 1.0):
            self._slow(t, bus, bool(f & 1), bool(f & 4))

    def _slow(self, t: float, bus: Bus, alarm: bool, pair: bool) -> None:
        """Events, the two-reference logic and the outputs they change (rare)."""
        self._bind()
        v = self.voter
        n_ev = len(v.events)
        if v._code.any():
            v._events(t)
        new = v.events[n_ev:]
        fused = v._fused.copy()
        vals = self._vals
        if pair:  # two left in use: a CUSUM drift alarm cannot be isolated
            fused, new = self._pairwise(t, vals, fused, new, self._before.copy())
        if alarm and self._accepted[:2].all():
            fused, new = self._isolate(t, vals, fused, new)
        v.events[n_ev:] = new
        for ev in new:
            log_event(bus, ev)
        self._y_out[0], self._y_out[1] = fused[0], fused[1]
        self._rv[0] = float(self._accepted.sum())
        self._rw[:] = self._weights
        self._rd[0] = self._disagree[0]


PROVIDES = {
    "gyrocompasses_valid": "the heading voter (detection.heading_voting, sensors.gyrocompasses)",
    "gyros_valid": "the gyro monitor (detection.gyro_monitor, sensors.gyro)",
    "references_valid": "the position-reference voter (detection.voting)",
    "y_hydroacoustic": "the hydroacoustic reference (sensors.hydroacoustic.enabled, with "
    "detection.voting)",
    "thrusters_failed": "the thruster monitor (detection.thruster_monitor, thrusters.enabled)",
    "thrusters_failed_mask": "the thruster monitor (detection.thruster_monitor, thrusters.enabled)",
}


def _thruster_monitor(scenario: Any, plant: Any, det) -> list:
    th = scenario.thrusters
    if det is not None and det.thruster_monitor is not None:
        if th is None or not th.enabled:
            raise ValueError(
                "detection.thruster_monitor needs thrusters (thrusters.enabled: true); "
                "allowed without thrusters: null"
            )
        from posmoor.thrusters.blocks import _scenario_vessel
        from posmoor.thrusters.config import resolve_thrusters

        vessel = plant.vessel if plant is not None else _scenario_vessel(scenario)
        thrusters = resolve_thrusters(th, vessel)
        return [
            ThrusterMonitorBlock(
                det.thruster_monitor, thrusters, th.thruster_sample_time, float(vessel.scale)
            )
        ]
    if th is not None:
        for k, f in enumerate(th.failures):
            if f.detected_by == "monitor":
                raise ValueError(
                    f"thrusters.failures[{k}].detected_by = 'monitor' needs a thruster monitor "
                    "(detection.thruster_monitor); allowed without one: 'schedule'"
                )
    return []


class GyroMonitorBlock:
    """Yaw-rate gyro faults (:func:`~posmoor.supervision.voting.gyro_monitor`) as a block.

    Every ``sample_time`` the gyro's yaw rate (``y_gyro`` entry r) is compared with the rate
    from the differentiated heading of the position reference, ``(psi(t) - psi(t - T)) / T``
    (gyrocompass, ``y_position`` entry yaw; for small roll and pitch ``psi_dot = r``): range,
    freeze, jump and a two-sided CUSUM on the difference in units of
    ``sqrt(noise_std^2 + reference_std^2)`` (designed for ``drift.mean_time_between_false_alarms``).
    A fault is an ``exclude`` event naming the gyro with the statistic; ``gyros_valid`` drops
    and ``yaw_rate_voted`` (the gyro's rate while accepted) becomes NaN. Choose
    ``reference_std`` at least the std of the differentiated heading (heading noise x sqrt(2)
    / T) plus the yaw-rate change within T.

    Parameters
    ----------
    config : GyroMonitorConfig
        One gyro (``noise_std`` of one entry) is wired.
    """

    name = "gyro_monitor"
    STATE = ("_g_plus", "_g_minus", "_accepted", "_last", "_changed_at", "_consistent_since",
             "_psi_last")  # fmt: skip

    def __init__(self, config: GyroMonitorConfig):
        self.config = config
        self.sample_time = float(config.sample_time)
        self.inputs = {
            "y_gyro": Port((6,), "rad/s (p, q, r; u, v, w are NaN)"),
            "y_position": Port((6,), U_POS6),
        }
        self.outputs = {
            "yaw_rate_voted": _scalar("rad/s", "yaw rate of the accepted gyros (NaN: none)"),
            "gyros_valid": _scalar("-", "number of gyros accepted by the gyro monitor"),
        }

    def reset(self, t0: float, bus: Bus) -> None:
        v = gyro_monitor(self.config)
        self.voter = v
        self._g_plus, self._g_minus = v.g_plus, v.g_minus
        self._accepted, self._last = v.accepted, v.last
        self._changed_at, self._consistent_since = v.changed_at, v.consistent_since
        self._psi_last = np.full(2, np.nan)  # [t, psi]
        bus["yaw_rate_voted"] = np.nan
        bus["gyros_valid"] = float(v.n)

    def update(self, t: float, bus: Bus) -> None:
        v = self.voter
        v.g_plus, v.g_minus = self._g_plus, self._g_minus
        v.accepted, v.last = self._accepted, self._last
        v.changed_at, v.consistent_since = self._changed_at, self._consistent_since
        psi = float(bus["y_position"][5])
        t0, psi0 = self._psi_last
        rate = np.nan
        if math.isfinite(psi) and math.isfinite(psi0) and t > t0:
            rate = math.remainder(psi - psi0, 2.0 * math.pi) / (t - t0)
        if math.isfinite(psi):
            self._psi_last[:] = (t, psi)
        n_ev = len(v.events)
        fused = v.step(t, np.array([[float(bus["y_gyro"][5])]]), np.array([rate]))
        for ev in v.events[n_ev:]:
            log_event(bus, ev)
        bus["yaw_rate_voted"] = fused[0]
        bus["gyros_valid"] = float(self._accepted.sum())


def _gyro(scenario: Any, det) -> list:
    from posmoor.sensors.config import SensorsConfig, resolve_sample_time

    if det is None or det.gyro_monitor is None:
        return []
    gc = det.gyro_monitor
    sensors = scenario.sensors or SensorsConfig()
    if not sensors.gyro.enabled:
        raise ValueError(
            "detection.gyro_monitor needs the rate gyros (sensors.gyro.enabled: true); "
            "allowed without them: null"
        )
    if len(gc.noise_std) != 1:
        raise ValueError(
            f"detection.gyro_monitor.noise_std has {len(gc.noise_std)} entries; the scenario "
            "has one yaw-rate gyro (sensors.gyro): give one"
        )
    if not sensors.position.enabled:
        raise ValueError(
            "detection.gyro_monitor needs a heading (sensors.position.enabled: true) to "
            "differentiate"
        )
    dt = scenario.dt
    for field, value in (
        ("sensors.gyro.sample_time", sensors.gyro.sample_time),
        ("sensors.position.sample_time", sensors.position.sample_time),
    ):
        h = resolve_sample_time(value, dt, field)
        k = gc.sample_time / h
        if abs(k - round(k)) > 1e-6:
            raise ValueError(
                f"detection.gyro_monitor.sample_time = {gc.sample_time} s is not a whole "
                f"multiple of {field} = {h} s; allowed: multiples of it"
            )
    return [GyroMonitorBlock(gc)]


class HeadingVoterBlock:
    """Votes among redundant gyrocompasses and writes the heading the observer reads.

    At every position fix (the position sensor's sample time) the units' headings
    (``y_gyrocompass``), unwrapped to the branch of the last voted heading, go to a
    :class:`~posmoor.supervision.voting.SignalVoter`
    (:func:`~posmoor.supervision.voting.heading_voter`): jump, freeze, range and a CUSUM on
    each unit's innovation against the median of the others. The voted heading is the median
    of the accepted compasses (2-out-of-3 with three: a faulty unit cannot pull it by more
    than the healthy units' spread before it is excluded; the mean of two; NaN while none is
    accepted: the observer then carries its heading on its model). The output is the position
    sensor's fix (``y_position_sensor``) with its yaw entry replaced by it, so north, east,
    heave, roll and pitch pass through and a position voter downstream sees the voted heading.

    **Rate-aided heading** (``rate_aided``, needs the rate gyros): a pseudo-reference
    ``a``, the heading carried by the gyros' Euler rate ``psi_dot = (q sin phi + r cos phi) /
    cos theta`` (Fossen 2021, sec. 2.2.1, the Euler-angle transform T(Theta); phi and theta
    from the MRU in the sensor fix, q and r from ``y_gyro``; trapezoidal between fixes) and
    pulled to the voted heading with the time constant T,
    ``a_dot = psi_dot + (psi_voted - a) / T``. A compass drift of slope s reaches ``a`` only
    as ``s t^2 / (2 n T)`` after t seconds, so ``a`` is a third opinion that does not follow
    the fault. With **two compasses** it is what isolates a drift: each compass is then
    tested against the median (the mean) of the other and ``a``, and the drifting one's
    innovation is about twice the healthy one's. Without it two compasses could only tell
    that they disagree (the CUSUMs on the two innovations are the same test), so two
    compasses without the aid are refused at wiring. A rate-gyro fault moves ``a`` alone: it
    is the pseudo-reference that is then excluded. Left with one compass and ``a``, the pair
    cannot be told apart again: a later disagreement excludes the compass (the
    lower-numbered), a double fault this design does not isolate.

    Each exclusion and readmission is an event naming the unit (``reference k
    (gyrocompass-k)``) with its statistic and threshold.

    Parameters
    ----------
    config : HeadingVotingConfig
    n : int
        Number of gyrocompasses.
    sample_time : float
        The position sensor's sample time (one vote per fix). [s]
    output : str
        ``y_position`` (read by the observer) or ``y_position_dgnss`` (read by a position
        voter).
    """

    name = "heading_voter"
    #: depends only on its inputs (in-chunk sensors) and state: run on the kernel's in-chunk
    #: samples (posmoor.simulation.engine.in_chunk_blocks)
    IN_CHUNK = True
    STATE = ("_g_plus", "_g_minus", "_accepted", "_last", "_changed_at", "_consistent_since",
             "_aid")  # fmt: skip

    def __init__(self, config: HeadingVotingConfig, n: int, sample_time: float, output: str):
        self.config = config
        self.n = int(n)
        self.sample_time = float(sample_time)
        self.output = output
        ra = config.rate_aided
        self.aided = ra is not None
        self._T = ra.time_constant if ra is not None else math.nan  # [s]
        self.inputs = {
            "y_gyrocompass": Port((self.n,), "rad"),
            "y_position_sensor": Port((6,), U_POS6),
        }
        if self.aided:
            self.inputs["y_gyro"] = Port((6,), "rad/s (p, q, r; u, v, w are NaN)")
        self.outputs = {
            output: Signal(
                (6,),
                ("dof",),
                U_POS6,
                "position fix with the voted gyrocompass heading (yaw NaN: no compass accepted)",
            ),
            "gyrocompasses_valid": _scalar("-", "number of gyrocompasses accepted"),
            "gyrocompass_weights": Signal(
                (self.n,),
                ("gyrocompass",),
                "1",
                "weight of each gyrocompass in the voted heading (the median)",
            ),
            "heading_rate_aided": _scalar(
                "rad", "rate-aided heading (pseudo-reference of the vote; NaN: not used)"
            ),
        }

    def reset(self, t0: float, bus: Bus) -> None:
        v = heading_voter(self.config, self.n, self.sample_time)
        self.voter = v
        self._g_plus, self._g_minus = v.g_plus, v.g_minus
        self._accepted, self._last = v.accepted, v.last
        self._changed_at, self._consistent_since = v.changed_at, v.consistent_since
        # [voted heading (unwrapped branch), aided heading a, Euler rate at the last fix]
        self._aid = np.full(3, np.nan)
        self._rows = np.empty((v.n, 1))
        bus[self.output] = np.full(6, np.nan)
        bus["gyrocompasses_valid"] = float(self.n)
        bus["gyrocompass_weights"] = np.full(self.n, 1.0 / self.n)
        bus["heading_rate_aided"] = np.nan

    def _euler_rate(self, y: np.ndarray, g: np.ndarray) -> float:
        """psi_dot from the gyros' q, r and the MRU's roll and pitch (r alone without them)."""
        q, r = float(g[4]), float(g[5])
        phi, theta = float(y[3]), float(y[4])
        if not (math.isfinite(phi) and math.isfinite(theta)):
            return r
        return (q * math.sin(phi) + r * math.cos(phi)) / math.cos(theta)

    def update(self, t: float, bus: Bus) -> None:
        v, n, aid = self.voter, self.n, self._aid
        y = bus["y_position_sensor"].copy()
        psi = np.asarray(bus["y_gyrocompass"], dtype=float)
        ref = aid[0]
        if not math.isfinite(ref):  # the branch: the first unit with an output
            ok = np.isfinite(psi)
            ref = float(psi[ok][0]) if ok.any() else math.nan
        rows = self._rows
        if math.isfinite(ref):
            # whole turns only, so a unit's value is its own to the bit (the freeze test
            # compares samples exactly)
            rows[:n, 0] = psi + 2.0 * math.pi * np.round((ref - psi) / (2.0 * math.pi))
        else:
            rows[:n, 0] = np.nan
        if self.aided:
            rate = self._euler_rate(y, bus["y_gyro"])
            h = self.sample_time
            if not math.isfinite(rate):
                aid[1:] = np.nan  # no rate: restart from the voted heading at the next one
            elif not math.isfinite(aid[1]):
                aid[1], aid[2] = ref, rate
            else:
                aid[1] += 0.5 * h * (aid[2] + rate) + (h / self._T) * (ref - aid[1])
                aid[2] = rate
            rows[n, 0] = aid[1]
        n_ev = len(v.events)
        v.step(t, rows)
        for ev in v.events[n_ev:]:
            log_event(bus, ev)
        # the voted heading: the median of the accepted units (2-out-of-3 with three: one
        # faulty unit moves it by no more than the healthy units' spread, even before its
        # exclusion); with two, their mean
        w = np.zeros(n)
        use = np.flatnonzero(self._accepted[:n] & np.isfinite(rows[:n, 0]))
        if use.size:
            order = use[np.argsort(rows[use, 0], kind="stable")]
            m = order.size
            if m % 2:
                w[order[m // 2]] = 1.0
            else:
                w[order[m // 2 - 1]] = w[order[m // 2]] = 0.5
            aid[0] = float(w[use] @ rows[use, 0])
            y[5] = aid[0]
        else:
            y[5] = np.nan  # no compass accepted: keep the branch, the observer dead-reckons
            aid[0] = ref
        bus[self.output] = y
        bus["gyrocompasses_valid"] = float(self._accepted[:n].sum())
        bus["gyrocompass_weights"] = w
        bus["heading_rate_aided"] = aid[1] if self.aided else np.nan


def _heading(scenario: Any, det) -> list:
    """The gyrocompass sensor block and the heading voter (``sensors.gyrocompasses`` with
    ``detection.heading_voting``), refusing an incomplete pair naming the field."""
    from posmoor.sensors.config import SensorsConfig, resolve_sample_time
    from posmoor.sensors.gyrocompass import Gyrocompasses

    sensors = scenario.sensors or SensorsConfig()
    gc = sensors.gyrocompasses
    hv = det.heading_voting if det is not None else None
    if gc is None and hv is None:
        return []
    if gc is None:
        raise ValueError(
            "detection.heading_voting needs gyrocompasses (sensors.gyrocompasses, count >= 2); "
            "allowed without them: null"
        )
    if hv is None:
        raise ValueError(
            f"sensors.gyrocompasses (count = {gc.count}) needs detection.heading_voting, which "
            "feeds their voted heading to the observer; allowed without it: null"
        )
    if gc.count < 2:
        raise ValueError(
            f"sensors.gyrocompasses.count = {gc.count}: detection.heading_voting needs at least "
            "two gyrocompasses (a single compass cannot be voted on); allowed: 2-16"
        )
    if gc.count == 2 and hv.rate_aided is None:
        raise ValueError(
            "detection.heading_voting.rate_aided = null with sensors.gyrocompasses.count = 2: "
            "two compasses alone tell that they disagree, not which one drifts; allowed: a "
            "rate_aided section (with sensors.gyro) or count >= 3"
        )
    if hv.rate_aided is not None and not sensors.gyro.enabled:
        raise ValueError(
            "detection.heading_voting.rate_aided needs the rate gyros (sensors.gyro.enabled: "
            "true); allowed without them: null"
        )
    ps = sensors.position
    if not ps.enabled:
        raise ValueError(
            "sensors.gyrocompasses needs the position sensor (sensors.position.enabled: true), "
            "whose fix carries the voted heading"
        )
    h = resolve_sample_time(ps.sample_time, scenario.dt, "sensors.position.sample_time")
    if gc.sample_time is not None:
        hg = resolve_sample_time(gc.sample_time, scenario.dt, "sensors.gyrocompasses.sample_time")
        if abs(hg - h) > 1e-9 * h:
            raise ValueError(
                f"sensors.gyrocompasses.sample_time = {gc.sample_time} s differs from "
                f"sensors.position.sample_time = {h} s; allowed: {h} or null (the heading is "
                "voted at every position fix)"
            )
    voted = det is not None and det.voting is not None
    out = "y_position_dgnss" if voted else "y_position"
    return [Gyrocompasses(gc, h, scenario.seed), HeadingVoterBlock(hv, gc.count, h, out)]


#: The reference kinds simulated, and the sensor section that provides each.
REFERENCE_SENSORS = {"dgnss": "position", "hydroacoustic": "hydroacoustic"}


def _voting(scenario: Any, det) -> list:
    from posmoor.sensors.config import SensorsConfig, resolve_sample_time
    from posmoor.sensors.hydroacoustic import HydroacousticReference
    from posmoor.sensors.position import PositionReference

    if det is None or det.voting is None:
        return []
    vc = det.voting
    sensors = scenario.sensors or SensorsConfig()
    dt = scenario.dt
    blocks: list = []
    sources: list = []
    white: list[float] = []
    rates: list[float] = []
    kinds = [r.kind for r in vc.references]
    for k, r in enumerate(vc.references):
        field = f"detection.voting.references[{k}].kind"
        if r.kind not in REFERENCE_SENSORS:
            raise ValueError(
                f"{field} = {r.kind!r} is not simulated; allowed: "
                + ", ".join(repr(x) for x in REFERENCE_SENSORS)
            )
        second = r.kind == "dgnss" and kinds[:k].count("dgnss") == 1
        if kinds[:k].count(r.kind) > (1 if r.kind == "dgnss" else 0):
            allowed = (
                "twice (sensors.position, sensors.position_2)" if r.kind == "dgnss" else "once"
            )
            raise ValueError(f"{field} = {r.kind!r} is given too often; allowed {allowed}")
        section = "position_2" if second else REFERENCE_SENSORS[r.kind]
        cfg = getattr(sensors, section)
        if cfg is None or not cfg.enabled:
            raise ValueError(
                f"{field} = {r.kind!r} needs sensors.{section}.enabled: true (voting asked "
                "for a reference the rig does not have; a single reference cannot be voted on)"
            )
        h = resolve_sample_time(cfg.sample_time, dt, f"sensors.{section}.sample_time")
        # the white noise of its horizontal fix and its fix interval (two-reference test)
        ns = cfg.noise_std
        white.append(float(ns if isinstance(ns, float | int) else max(ns[0], ns[1])))
        rates.append(h)
        if second:
            blocks.append(
                PositionReference(
                    cfg, h, scenario.seed, output="y_position_dgnss_2", stream="sensors.position_2"
                )
            )
            sources.append(("y_position_dgnss_2", None, cfg.latency_samples * h))
        elif r.kind == "dgnss":
            sources.append(("y_position_dgnss", None, cfg.latency_samples * h))
        else:
            blocks.append(HydroacousticReference(cfg, h, scenario.seed))
            sources.append(("y_hydroacoustic", "t_hydroacoustic", 0.0))
    if "dgnss" not in kinds:
        raise ValueError(
            "detection.voting.references: one reference must be the dgnss (sensors.position, "
            "which also gives heave, roll, pitch and yaw)"
        )
    # the primary (sensors.position) first: its other DOFs pass through
    i0 = kinds.index("dgnss")
    order = [i0] + [i for i in range(len(kinds)) if i != i0]
    vc = vc.model_copy(update={"references": [vc.references[i] for i in order]})
    sources = [sources[i] for i in order]
    white = [white[i] for i in order]
    h_pos = resolve_sample_time(sensors.position.sample_time, dt, "sensors.position.sample_time")
    obs = getattr(scenario, "observer", None)
    if obs is None or obs.kind == "none":
        raise ValueError(
            "detection.voting needs an observer (observer.kind: passive or ekf): it feeds the "
            "observer and uses its prediction"
        )
    blocks.append(
        PositionVoterBlock(vc, sources, h_pos, white_std=white, pair_sample_time=max(rates))
    )
    return blocks


def scenario_blocks(scenario: Any, plant: Any) -> list:
    """The thruster-monitor, reference-voting and gyro-monitor blocks of a scenario's
    ``detection:`` section (none without them)."""
    det = getattr(scenario, "detection", None)
    blocks = _thruster_monitor(scenario, plant, det)
    blocks += _voting(scenario, det)
    blocks += _gyro(scenario, det)
    blocks += _heading(scenario, det)
    blocks += rate_gyro_blocks(scenario, plant)
    return blocks
