"""The setpoint-chasing block (thesis sec. 3.7): writes ``eta_r`` for the reference model.

Part of :mod:`posmoor.guidance.setpoint_chasing` (split along its seams, issue 10 item 6).
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from posmoor.analysis.extremes import (
    MovingWindowExtremes,
    extreme_by_gust_factor,
    gust_factor,
)
from posmoor.guidance.setpoint_chasing.config import (
    SetpointChasingConfig,
    _wrap,
)
from posmoor.guidance.setpoint_chasing.objective import (
    chasing_objective,
    optimal_increment,
)
from posmoor.guidance.setpoint_chasing.reliability import (
    check_threshold,
    check_window,
    linearise_reliability,
    quasi_static_indices,
)
from posmoor.mooring.system import MooringSystem
from posmoor.signals import U_LOAD6, U_POS3, U_POS6, Bus, Port, Signal

Array = NDArray[np.float64]

# --------------------------------------------------------------------------------------------
# The block
# --------------------------------------------------------------------------------------------


class SetpointChasingBlock:
    """Slow guidance block: chases the setpoint on the lines' reliability (eq. 3.45-3.50).

    Every ``sample_time`` it pushes the true fairlead tensions ``line_tension`` (or a
    tension sensor's ``y_tension`` when one is in the loop), the rig's position
    (``position_input``: ``eta_hat``, or ``eta`` with ``control.feedback: true-state``) and
    the applied thrust ``tau_thrusters`` (one sample late, rotated to NED) into moving
    windows. Every ``update_interval`` it:

    1. estimates per line the storm extreme from the full window (:mod:`posmoor.analysis.
       extremes`) and keeps its dynamic part ``D_i = T_ex - mean`` and scatter ``sigma_ex``:
       route "weibull", Weibull peaks and Gumbel (eq. 3.42-3.43); when the window holds too
       few peaks (a moored rig's tension is dominated by its slow drift, 100-200 s, so a
       Weibull fit needs a window of some 20 surge periods) or with route "gust", the gust
       factor ``D = k sigma`` (eq. 3.44) with the Gaussian k and the Rayleigh scatter of
       ``storm_duration / T_z`` cycles, or the configured ``gust_factor`` and no scatter when
       the window holds fewer than ``MIN_CYCLES`` cycles; before the window is full and in a
       calm sea (sigma = 0): ``D = sigma_ex = 0``, the quasi-static index of the mean tension;
    2. takes the mean environmental load ``tau_env_mean`` ((6,) body axes, e.g.
       from an observer's bias or a wind/current model) when present, else estimates it from
       the window means as ``f_env = -(f_moor(mean position) + mean thrust)`` (the mean of
       the inertia and damping terms vanishes over a window in steady state);
    3. linearises the indices about the mean position and solves eq. 3.48 in closed form
       (:func:`optimal_increment`) within ``safety_radius`` of the operating point;
    4. moves the setpoint towards ``mean position + increment`` (``update_mode`` "absolute",
       eq. 3.50 with eta_0 the working point: for a loop with integral action, which puts the
       rig on its setpoint) or by the increment (``"incremental"``: eta_0 the present
       setpoint; a loop without integral action leaves a static offset, which the repeated
       increments work off), at most ``max_step`` [m] and ``max_yaw_step_deg`` per update,
       and keeps it in the safety circle around the operating point and the heading band.
       In "absolute" mode, when the window's mean position is more than
       ``follow_tolerance`` from the window's mean setpoint the loop is not following it
       (saturated thrusters, a ramped backstepping law): the setpoint is then only moved
       back towards the rig, never further away, so it does not walk out to the safety
       circle while the rig stays where it is.

    Which lines count: the recovery block's ``line_active_detected`` when the scenario has
    ``detection.recovery`` (a line drops out from its detector's alarm), else the plant's
    ``line_active`` (the simulated truth: a scheduled break is known when it happens).

    Writes ``setpoint`` (3,) [x, y, psi] and the same as ``eta_r`` (the
    reference model's input name, eq. 3.51c), ``reliability_index`` (n,) (NaN for a
    broken line), ``env_load_estimate`` (3,) NED [X, Y, N] and, for the backstepping
    block, ``line_tension_allowance`` (D_i) and ``line_index_scale`` (s_i) [N].

    Parameters
    ----------
    config : SetpointChasingConfig
    system : MooringSystem
        The catenary lines whose reliability is chased.
    wave_period : float or None
        Peak period Tp of the sea state (None: calm), for the window check. [s]
    position_input : str
        ``"eta_hat"`` (an observer's estimate) or ``"eta"`` (true state, when the scenario
        says ``control.feedback: true-state``).
    """

    name = "setpoint_chasing"
    STATE = (  # mutable state, for checkpoints
        "_tw", "_pw", "_fw", "_sw", "following", "_k", "setpoint", "allowance",
        "extreme_std", "delta", "f_env", "history",
    )  # fmt: skip

    def __init__(
        self,
        config: SetpointChasingConfig,
        system: MooringSystem | None,
        wave_period: float | None = None,
        position_input: str = "eta_hat",
    ):
        if system is None:
            raise ValueError("setpoint chasing needs catenary lines: mooring.layout is not set")
        self.config = config
        self.sample_time = float(config.sample_time)
        self.system = system
        self.wave_period = wave_period
        self.position_input = position_input
        self._every = int(round(config.update_interval / config.sample_time))
        n = system.n_lines
        h = lambda u, ln, rec=False: Signal((3,), ("dof_h",), u, ln, record=rec)  # noqa: E731
        line = lambda u, ln, rec=False: Signal((n,), ("line",), u, ln, record=rec)  # noqa: E731
        self.inputs = {
            position_input: Port((6,), U_POS6),
            # the tensions: a tension sensor's when there is one, else the true ones
            "y_tension": Port((n,), "N", optional=True),
            "line_tension": Port((n,), "N", optional=True),
            "line_active": Port((n,), "1", optional=True),
            # the control system's line mask after a detected break (detection.recovery);
            # without it, the plant's true line_active (scheduled-break knowledge)
            "line_active_detected": Port((n,), "1", optional=True),
            "tau_thrusters": Port((6,), U_LOAD6, delayed=True, optional=True, default=0.0),
            # a slowly varying mean: last sample's value is as good (breaks a loop with the
            # block that estimates it from the setpoint's response)
            "tau_env_mean": Port((6,), U_LOAD6, delayed=True, optional=True),
        }
        self.outputs: dict[str, Signal] = {
            "setpoint": h(
                U_POS3, "setpoint from reliability-based chasing (thesis eq. 3.50)", True
            ),
            "reliability_index": line(
                "-", "reliability index of each line (thesis eq. 3.47)", True
            ),
            "eta_r": h(U_POS3, "setpoint handed to the reference model (eq. 3.51c)"),
            "env_load_estimate": h("N (X, Y), N m (N)", "mean environmental load, NED"),
            "line_tension_allowance": line("N", "dynamic tension allowance D_i"),
            "line_index_scale": line("N", "index scale s_i"),
        }
        self.setpoint = np.zeros(3)
        self.history: list[dict] = []

    # --- engine interface ---------------------------------------------------------------

    def reset(self, t0: float, bus: Bus) -> None:
        cfg = self.config
        n = self.system.n_lines
        if cfg.weights is not None and len(cfg.weights) != n:
            raise ValueError(
                f"weights = {cfg.weights}: {len(cfg.weights)} values for {n} lines; allowed: "
                f"one alpha_i >= 0 per line"
            )
        check_window(cfg.window, self.wave_period)  # also checked before the run by validate()
        self.op = np.array([*cfg.operating_point, math.radians(cfg.operating_heading_deg)])
        check_threshold(cfg.threshold, self.system, cfg.mbl_cov, operating_point=self.op)
        mk = lambda: MovingWindowExtremes(cfg.window, cfg.sample_time)  # noqa: E731
        self._tw = [mk() for _ in range(n)]
        self._pw = [mk() for _ in range(3)]  # x, y and unwrapped psi
        self._fw = [mk() for _ in range(3)]  # mean thrust X, Y (NED) and N
        self._sw = [mk() for _ in range(2)]  # setpoint x, y the loop was asked to follow
        self.following = True
        self._k = 0
        self._tension_input = next((k for k in ("y_tension", "line_tension") if k in bus), None)
        self._active_input = next(
            (k for k in ("line_active_detected", "line_active") if k in bus), None
        )
        self._has_env = "tau_env_mean" in bus
        eta = bus[self.position_input]
        self.setpoint = self.op.copy()
        self.allowance = np.zeros(n)
        self.extreme_std = np.zeros(n)
        act = self._active(bus)
        self.delta = quasi_static_indices(self.system, eta, cfg.mbl_cov, active=act)
        self.f_env = np.zeros(3)
        self.history = []
        self._write(bus)

    def update(self, t: float, bus: Bus) -> None:
        eta = bus[self.position_input]
        if self._tension_input is not None:
            tens = bus[self._tension_input]
            for w, v in zip(self._tw, tens, strict=True):
                if np.isfinite(v):
                    w.push(v)
        psi = eta[5]
        if self._pw[2].n_samples:  # unwrap the heading against the window mean
            psi = self._pw[2].mean + _wrap(psi - self._pw[2].mean)
        for w, v in zip(self._pw, (eta[0], eta[1], psi), strict=True):
            w.push(v)
        tau = bus["tau_thrusters"]
        c, s = math.cos(eta[5]), math.sin(eta[5])
        f_ned = (c * tau[0] - s * tau[1], s * tau[0] + c * tau[1], tau[5])
        for w, v in zip(self._fw, f_ned, strict=True):
            w.push(v)
        for w, v in zip(self._sw, self.setpoint[:2], strict=True):
            w.push(v)
        self._k += 1
        if self._k % self._every == 0:
            self._chase(t, bus)
        self._write(bus)

    # --- internals ----------------------------------------------------------------------

    def _active(self, bus: Bus) -> NDArray[np.bool_]:
        act = self.system.active.copy()
        if self._active_input is not None:
            act &= bus[self._active_input] > 0.5
        return act

    def _statistics(self, act: NDArray[np.bool_]) -> None:
        """D_i and sigma_ex,i from the full windows (see the class notes for the fallbacks)."""
        cfg = self.config
        for i, w in enumerate(self._tw):
            self.allowance[i] = self.extreme_std[i] = 0.0
            if not act[i] or w.n_samples < w.capacity:
                continue
            if cfg.route == "weibull":
                try:
                    g = w.gumbel(cfg.storm_duration)
                    self.allowance[i] = max(g.mean - w.mean, 0.0)
                    self.extreme_std[i] = g.std
                    continue
                except ValueError:
                    pass  # too few peaks: the tension's slow drift dominates; gust factor
            sd = w.std
            if sd == 0.0:
                continue  # calm sea: the mean tension alone
            try:
                nn = cfg.storm_duration / w.tz()
                k = gust_factor(nn, "expected")
                self.extreme_std[i] = (
                    math.pi * sd / (math.sqrt(6.0) * math.sqrt(2.0 * math.log(nn)))
                )
            except ValueError:
                k = cfg.gust_factor  # fewer than MIN_CYCLES cycles: the configured k
            self.allowance[i] = float(extreme_by_gust_factor(0.0, sd, k))

    def _chase(self, t: float, bus: Bus) -> None:
        cfg, sysm = self.config, self.system
        act = self._active(bus)
        if not np.any(act):
            return
        self._statistics(act)
        z0 = np.array([w.mean for w in self._pw])
        yaw = cfg.yaw
        t_mean = np.array([w.mean if w.n_samples else np.nan for w in self._tw])
        t_mean = np.where(np.isfinite(t_mean) & act, t_mean, np.nan)
        lin = linearise_reliability(
            sysm,
            z0,
            cfg.mbl_cov,
            self.allowance,
            self.extreme_std,
            yaw=yaw,
            active=act,
            tension0=None if np.any(np.isnan(t_mean[act])) else np.where(act, t_mean, 0.0),
        )
        # Mean environmental load, NED [X, Y, N].
        if self._has_env:
            te = bus["tau_env_mean"][[0, 1, 5]]
            c, s = math.cos(z0[2]), math.sin(z0[2])
            self.f_env = np.array([c * te[0] - s * te[1], s * te[0] + c * te[1], te[2]])
        else:
            f_moor = sysm.force_earth(lin.eta0, act)[[0, 1, 5]]
            self.f_env = -(f_moor + np.array([w.mean for w in self._fw]))
        if cfg.target_index is not None:
            target = cfg.target_index
        else:
            intact = np.ones(sysm.n_lines, dtype=bool)
            target = float(
                np.nanmax(
                    quasi_static_indices(
                        sysm, self.op, cfg.mbl_cov, self.allowance, self.extreme_std, intact
                    )
                )
            )
        m = 3 if yaw else 2
        obj = chasing_objective(
            lin,
            target=target,
            weights=cfg.weights,
            f_env=self.f_env[:m],
            system=sysm,
            thrust_weight=cfg.thrust_weight,
            thrust_scale=cfg.thrust_scale,
            yaw_moment_arm=cfg.yaw_moment_arm,
        )
        dz = optimal_increment(obj, self.op[:2] - z0[:2], cfg.safety_radius)
        # absolute: move from the present setpoint towards z0 + dz; incremental: by dz
        if cfg.update_mode == "absolute":
            step = z0[:2] + dz[:2] - self.setpoint[:2]
        else:
            step = dz[:2].copy()
        nrm = float(np.hypot(*step))
        if nrm > cfg.max_step:
            step = step * (cfg.max_step / nrm)
        # absolute mode assumes the loop holds the rig on its setpoint; when the rig's mean
        # position is further than follow_tolerance from the mean of the setpoint over the
        # same window (what the loop was asked to follow; a following loop's lag behind a
        # moving setpoint does not count), the loop is not following (saturated thrusters, a
        # ramped law): the setpoint is not moved further from the rig (finding 4 of
        # docs/reliability-study.md), only back towards it.
        self.following = True
        if cfg.update_mode == "absolute" and cfg.follow_tolerance is not None:
            sp_mean = np.array([w.mean for w in self._sw])
            if float(np.hypot(*(z0[:2] - sp_mean))) > cfg.follow_tolerance:
                self.following = False
            lag = float(np.hypot(*(z0[:2] - self.setpoint[:2])))
            if not self.following:
                lag_new = float(np.hypot(*(z0[:2] - self.setpoint[:2] - step)))
                if lag_new >= lag:
                    step = np.zeros(2)
        sp = self.setpoint.copy()
        sp[:2] += step
        off = sp[:2] - self.op[:2]
        r = float(np.hypot(*off))
        if r > cfg.safety_radius:
            sp[:2] = self.op[:2] + off * (cfg.safety_radius / r)
        if yaw:
            dmax = math.radians(cfg.max_yaw_step_deg)
            dpsi = dz[2] if cfg.update_mode == "incremental" else _wrap(z0[2] + dz[2] - sp[2])
            sp[2] += float(np.clip(dpsi, -dmax, dmax))
            lim = math.radians(cfg.max_yaw_offset_deg)
            sp[2] = self.op[2] + float(np.clip(_wrap(sp[2] - self.op[2]), -lim, lim))
        self.setpoint = sp
        self.delta = np.where(act, lin.delta0, np.nan)
        self.history.append(
            {
                "t": t,
                "z0": z0,
                "dz": dz,
                "setpoint": sp.copy(),
                "following": self.following,
                "delta": self.delta.copy(),
                "f_env": self.f_env.copy(),
            }
        )
        if np.nanmin(self.delta) < cfg.threshold:
            k = int(np.nanargmin(self.delta))
            bus.events.append(
                (
                    t,
                    f"setpoint chasing: line {k + 1} reliability index "
                    f"{self.delta[k]:.3g} below threshold {cfg.threshold:g}",
                )
            )

    def _write(self, bus: Bus) -> None:
        bus["setpoint"] = self.setpoint
        bus["eta_r"] = self.setpoint
        bus["reliability_index"] = self.delta
        bus["env_load_estimate"] = self.f_env
        bus["line_tension_allowance"] = self.allowance
        s = np.sqrt((self.config.mbl_cov * self.system.mbl) ** 2 + self.extreme_std**2)
        bus["line_index_scale"] = s
