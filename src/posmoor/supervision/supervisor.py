"""Supervisory switching between position-mooring control modes (Nguyen, Sorensen and Quek
2007; Nguyen and Sorensen 2009), with hysteresis, a minimum dwell time, operator override,
events, and a bumpless-transfer helper.

Stability across switches (Hespanha and Morse 1999, re-derived). Let every mode p, in closed
loop with the plant, have a Lyapunov function V_p with ``a1 |x|^2 <= V_p(x) <= a2 |x|^2`` and
``dV_p/dt <= -2 lambda0 V_p`` while p is active, and let the functions be comparable:
``V_p(x) <= mu V_q(x)`` for all p, q (mu >= 1). Between switches V decays at least as
``exp(-2 lambda0 tau)``; at a switch it can grow at most by mu. With N switches in (t0, t),
``V(t) <= mu^N exp(-2 lambda0 (t - t0)) V(t0)``. If the switching has an average dwell time
tau_d, ``N <= N0 + (t - t0)/tau_d``, then
``V(t) <= mu^N0 exp(-(2 lambda0 - ln(mu)/tau_d)(t - t0)) V(t0)``: exponentially stable whenever
``tau_d > ln(mu) / (2 lambda0)`` (:func:`dwell_time_bound` computes it for linear modes).
This supervisor enforces a hard minimum dwell time between switches, except an operator
override and rules marked ``immediate``, which may escalate (only upwards in :data:`MODES`)
before the dwell time: between two de-escalations at most ``len(MODES) - 1`` immediate
escalations occur, so ``N0 <= len(MODES)`` and the average-dwell-time condition still holds.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray
from scipy.linalg import eigh, solve_continuous_lyapunov

from posmoor.supervision.config import MODES, SupervisorConfig, SwitchRule
from posmoor.supervision.events import Event

Array = NDArray[np.float64]

#: CF flag encoding of the mode variable (flag_values / flag_meanings).
MODE_FLAGS: dict[str, int] = {m: i for i, m in enumerate(MODES)}


def dwell_time_bound(closed_loops: list[Array]) -> float:
    """Dwell time that guarantees exponential stability when switching among linear modes.

    For each Hurwitz closed-loop matrix A_p, ``A_p^T P_p + P_p A_p = -I`` gives
    ``V_p = x^T P_p x`` with decay ``2 lambda0 = min_p 1/lambda_max(P_p)`` and
    ``mu = max_{p,q} lambda_max(P_q^-1 P_p)``; the bound is ``ln(mu)/(2 lambda0)``
    (Hespanha and Morse 1999, Theorem 2 with N0 finite; see the module docstring).

    Parameters
    ----------
    closed_loops : list of (n, n) arrays
        Closed-loop system matrices of the modes, each Hurwitz. [1/s]

    Returns
    -------
    float
        Sufficient (conservative) average dwell time. [s]
    """
    Ps = []
    for i, A in enumerate(closed_loops):
        A = np.asarray(A, dtype=float)
        if np.max(np.linalg.eigvals(A).real) >= 0.0:
            raise ValueError(f"closed_loops[{i}] is not Hurwitz: a mode must be stable alone")
        Ps.append(solve_continuous_lyapunov(A.T, -np.eye(A.shape[0])))
    two_lambda0 = min(1.0 / float(np.max(np.linalg.eigvalsh(P))) for P in Ps)
    mu = 1.0
    for Pp in Ps:
        for Pq in Ps:
            mu = max(mu, float(np.max(eigh(Pp, Pq, eigvals_only=True))))
    return math.log(mu) / two_lambda0


class _RuleState:
    __slots__ = ("engaged", "index", "release_since", "rule")

    def __init__(self, rule: SwitchRule, index: int):
        self.rule = rule
        self.index = index
        self.engaged = False
        #: time from which the release condition has held without a break (NaN: it does not)
        self.release_since = math.nan

    def update(self, x: float, t: float) -> bool:
        r = self.rule
        if not math.isfinite(x):  # no estimate yet: keep the last decision
            return self.engaged
        op = r.comparison
        if not self.engaged:
            if op == ">":
                self.engaged = x > r.threshold
            elif op == ">=":
                self.engaged = x >= r.threshold
            elif op == "<":
                self.engaged = x < r.threshold
            else:
                self.engaged = x <= r.threshold
        else:
            h = r.hysteresis
            if op == ">":
                hold = x > r.threshold - h if h > 0.0 else x > r.threshold
            elif op == ">=":
                hold = x > r.threshold - h if h > 0.0 else x >= r.threshold
            elif op == "<":
                hold = x < r.threshold + h if h > 0.0 else x < r.threshold
            else:
                hold = x < r.threshold + h if h > 0.0 else x <= r.threshold
            if hold or r.release_time <= 0.0:
                self.engaged = hold
                self.release_since = math.nan
            elif not math.isfinite(self.release_since):  # off-delay: the wait starts
                self.release_since = t
            elif t - self.release_since >= r.release_time - 1e-9:  # held for release_time
                self.engaged = False
                self.release_since = math.nan
        return self.engaged


class Supervisor:
    """Discrete-state mode supervisor (a small class with explicit state).

    The requested mode is the highest mode (in :data:`MODES` order) among the engaged rules,
    or ``default_mode`` when none is engaged. A switch to it happens once ``dwell_time`` has
    passed since the last switch (at once for an operator override, and for an ``immediate``
    rule asking for a higher mode). Every switch is an :class:`Event` with the rules that
    asked for it and the signal values. A rule with ``release_time`` > 0 lets go only once its
    release condition has held for that long without a break (an off-delay); it can only
    postpone a de-escalation, never add a switch, so the dwell-time argument of the module
    docstring is unchanged.

    Parameters
    ----------
    config : SupervisorConfig
    t0 : float, optional
        Start time; the initial mode counts as switched to at t0. [s]

    Attributes
    ----------
    signals : tuple of str
        Order of the values :meth:`step` expects (the signals the rules watch).
    mode : str
    events : list of Event
    """

    def __init__(self, config: SupervisorConfig, t0: float = 0.0):
        self.config = config
        self.signals: tuple[str, ...] = tuple(dict.fromkeys(r.signal for r in config.rules))
        self._col = [self.signals.index(r.signal) for r in config.rules]
        self._rules = [_RuleState(r, i) for i, r in enumerate(config.rules)]
        self._rank = MODE_FLAGS
        self.mode: str = config.initial_mode
        self.t_switch = float(t0)
        self.override_mode: str | None = None
        self.events: list[Event] = []
        self.switch_times: list[float] = []

    @property
    def mode_flag(self) -> int:
        """The mode as its CF flag value (index in :data:`MODES`)."""
        return self._rank[self.mode]

    def set_override(self, t: float, mode: str | None, reason: str = "operator command") -> None:
        """Operator override: force `mode` at once (``None`` hands control back to the rules).

        Raises
        ------
        ValueError
            For a mode not in :data:`MODES`.
        """
        if mode is not None and mode not in self._rank:
            raise ValueError(f"override mode = '{mode}' is not a mode; one of {MODES}")
        self.override_mode = mode
        self.events.append(
            Event(
                t,
                "override",
                "supervisor",
                f"operator override {'to ' + mode if mode else 'released'}: {reason}",
                mode,
            )
        )
        if mode is not None and mode != self.mode:
            self._switch(t, mode, f"operator override: {reason}", {})

    def _switch(self, t: float, mode: str, reason: str, values: dict) -> None:
        old = self.mode
        self.mode = mode
        self.t_switch = t
        self.switch_times.append(t)
        self.events.append(
            Event(t, "mode-switch", "supervisor", f"{old} -> {mode}: {reason}", mode, values)
        )

    def step(self, t: float, values: Array) -> int:
        """Update the rules with the signal values at time t and switch if allowed.

        Parameters
        ----------
        t : float
            [s]
        values : (len(signals),) array
            Present value of each signal in :attr:`signals` order (NaN: not available, the
            rule keeps its state). [units of each signal, see ``SIGNALS``]

        Returns
        -------
        int
            The mode flag after the update.
        """
        rank = self._rank
        best = -1
        best_rule = None
        immediate = False
        for rs, c in zip(self._rules, self._col, strict=True):
            if rs.update(float(values[c]), t):
                r = rank[rs.rule.mode]
                if r > best:
                    best, best_rule, immediate = r, rs, rs.rule.immediate
                elif r == best and rs.rule.immediate:
                    immediate = True
        if self.override_mode is not None:
            return rank[self.mode]
        target = self.config.default_mode if best_rule is None else best_rule.rule.mode
        if target == self.mode:
            return rank[self.mode]
        dwell_ok = t - self.t_switch >= self.config.dwell_time - 1e-9
        escalate = immediate and rank[target] > rank[self.mode]
        if dwell_ok or escalate:
            if best_rule is None:
                reason = "no rule engaged (default mode)"
                vals = {s: float(values[i]) for i, s in enumerate(self.signals)}
            else:
                r = best_rule.rule
                reason = f"rules[{best_rule.index}]: {r.signal} {r.comparison} {r.threshold}"
                vals = {r.signal: float(values[self._col[best_rule.index]])}
                vals["threshold"] = r.threshold
            if rank[target] < rank[self.mode]:
                # say which rules of the present mode let go, with their values
                gone = [rs for rs in self._rules if rs.rule.mode == self.mode and not rs.engaged]
                for rs in gone:
                    vals[rs.rule.signal] = float(values[self._col[rs.index]])
                reason = (
                    "; ".join(
                        f"rules[{rs.index}] ({rs.rule.signal} {rs.rule.comparison} "
                        f"{rs.rule.threshold} -> {rs.rule.mode}) released"
                        for rs in gone
                    )
                    + "; "
                    + reason
                )
            if escalate and not dwell_ok:
                reason += " (immediate escalation)"
            self._switch(t, target, reason, vals)
        return rank[self.mode]


class BumplessTransfer:
    """Rate-bounded hand-over of the thrust demand at a mode switch.

    After :meth:`switch` the output leaves the last commanded [X, Y, N] and moves towards
    the new mode's demand no faster than ``rate``; once it has caught up it follows the demand
    directly until the next switch (so between switches it adds nothing).

    Parameters
    ----------
    rate : (3,) array
        Bound on the rate of change during a transfer [N/s, N/s, N m/s].
    """

    #: mutable state (restored in place by run --resume)
    STATE = ("output", "active", "_t")

    def __init__(self, rate: Array):
        self.rate = np.asarray(rate, dtype=float)
        self.output = np.zeros(3)
        self.active = False
        self._t = None

    def switch(self) -> None:
        """Start a transfer from the present output (call at the mode switch)."""
        self.active = True

    def step(self, t: float, demand: Array) -> Array:
        """The thrust to command at time t given the active mode's demand. [N, N, N m]"""
        demand = np.asarray(demand, dtype=float)
        dt = 0.0 if self._t is None else t - self._t
        self._t = t
        if not self.active:
            self.output = demand.copy()
            return self.output
        step = np.clip(demand - self.output, -self.rate * dt, self.rate * dt)
        self.output = self.output + step
        if np.all(np.abs(demand - self.output) <= 1e-9 * (1.0 + np.abs(demand))):
            self.active = False
        return self.output
