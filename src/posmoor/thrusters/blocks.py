"""Allocation and thruster blocks for the simulation engine (thesis Fig. 3.1: control ->
allocation -> thrusters -> plant), with failure injection and a fuel summary."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numba import njit
from numpy.typing import NDArray

from posmoor.constants import RHO_SEA
from posmoor.signals import U_LOAD6, Bus, Port, Signal
from posmoor.thrusters.allocation import (
    DOFS_3,
    DOFS_5,
    PseudoInverseAllocator,
    QPAllocator,
)
from posmoor.thrusters.azimuth import ThrusterBank, ThrusterData
from posmoor.thrusters.config import ThrustersConfig, resolve_thrusters
from posmoor.thrusters.power import fuel_rate

Array = NDArray[np.float64]

# Shaft-speed loop and ramp bandwidths (ThrusterBank's defaults) and the internal substep at
# FULL scale. The substep is T_m / 5, the bank's own ceiling: the local speed controller runs
# at 50 Hz, and the bank costs half of what its 10 ms default would. A model-scale bank runs
# sqrt(lambda) faster, so that it stays Froude-similar.
_SPEED_BW, _RAMP_BW, _SUBSTEP = 2.0, 1.0, 0.02  # [rad/s], [rad/s], [s]
# Tolerance when comparing event times with sample instants k * sample_time. [s]
_T_EPS = 1e-9

_DOF_UNITS = U_LOAD6


@njit(cache=True)
def thruster_load(alpha: Array, thrust: Array, positions: Array) -> Array:
    """T(alpha) f: the thrusters' load on the rig about CO, body axes (thesis eq. 2.31).

    Column i of T is ``[cos a, sin a, 0, -l_z sin a, l_z cos a, l_x sin a - l_y cos a]``,
    r_i x F_i in the z-down frame, so thrusters below the waterline (l_z > 0) turn a positive
    sway thrust into a negative roll moment (errata 23).

    Parameters
    ----------
    alpha : (r,) ndarray
        Azimuth angles. [rad]
    thrust : (r,) ndarray
        Delivered thrust along each azimuth, negative astern. [N]
    positions : (r, 3) ndarray
        Thruster positions about CO, z down. [m]

    Returns
    -------
    (6,) ndarray
        [N, N, N, N m, N m, N m]
    """
    tau = np.zeros(6)
    for i in range(thrust.shape[0]):
        ca, sa, t = math.cos(alpha[i]), math.sin(alpha[i]), thrust[i]
        lx, ly, lz = positions[i, 0], positions[i, 1], positions[i, 2]
        tau[0] += ca * t
        tau[1] += sa * t
        tau[3] -= lz * sa * t
        tau[4] += lz * ca * t
        tau[5] += (lx * sa - ly * ca) * t
    return tau


def _thruster_signal(units: str, long_name: str, r: int, record: bool = True) -> Signal:
    return Signal((r,), ("thruster",), units, long_name, record=record)


def _dof_signal(long_name: str) -> Signal:
    return Signal((6,), ("dof",), _DOF_UNITS, long_name)


class AllocationBlock:
    """Thrust allocation in the loop: tau_demand -> thrust and azimuth commands.

    Reads ``tau_demand`` (6,) [N, N m] of a controller; built with ``open_loop=True`` (no
    controller in the diagram) it produces ``tau_demand`` itself from the configuration's
    open-loop ``demand`` (zero before ``demand_start``, ramped over ``demand_ramp``), so
    that ``tau_demand`` is always the demand in effect. Writes ``thrust_cmd`` (r,) [N] (the
    propeller thrust to ask for: the allocated thrust, divided by the remaining share for a
    thruster known to have lost some), ``alpha_cmd`` (r,) [rad], ``allocation_residual``
    (6,) [N, N m] (demand minus what the commands give, in the controlled DOFs; zero in the
    others) and ``allocation_shortfall`` [-] (the unmet share,
    :class:`~posmoor.thrusters.allocation.AllocationResult`).

    Failures are taken into account at the first update at or after ``time +
    detection_delay`` at which the thruster block has injected them (``thruster_fault_angle``,
    one sample late; a frozen thruster is then held at the angle the thruster block reports);
    the allocator redistributes and an event with the shortfall is logged.

    Parameters
    ----------
    config : ThrustersConfig
    thrusters : list of ThrusterData
        At the scenario's scale, with the forbidden sectors.
    open_loop : bool, optional
        Produce ``tau_demand`` from ``config.demand`` (no controller in the diagram);
        default: when ``config.demand`` is given.
    with_thrusters : bool
        A :class:`ThrusterBlock` is in the diagram (its ``azimuth`` and fault report are read).
    """

    name = "allocation"
    STATE = ("allocator", "_pending", "_cmd_factor", "_lossy", "_removed")  # for checkpoints

    def __init__(
        self,
        config: ThrustersConfig,
        thrusters: list[ThrusterData],
        open_loop: bool | None = None,
        with_thrusters: bool = True,
    ) -> None:
        self.config = config
        self.thrusters = list(thrusters)
        self.sample_time = float(config.allocation_sample_time)
        self.dofs = DOFS_3 if config.dofs == 3 else DOFS_5
        self._dof_idx = np.array(self.dofs)
        self.open_loop = config.demand is not None if open_loop is None else bool(open_loop)
        r = len(self.thrusters)
        self.inputs: dict[str, Port] = {}
        if not self.open_loop:
            self.inputs["tau_demand"] = Port((6,), U_LOAD6)
        if with_thrusters:
            nf = len(config.failures)
            self.inputs["azimuth"] = Port((r,), "rad", delayed=True)
            self.inputs["thruster_fault_angle"] = Port((nf,), "rad", delayed=True)
        # a trip injected during the run (e.g. the live console's operator): 1 = tripped
        self.inputs["thruster_trip"] = Port((r,), "1", optional=True, default=0.0)
        # thrusters the thruster monitor has found failed (posmoor.supervision.fdi): removed
        self.inputs["thrusters_failed_mask"] = Port(
            (r,), "1", delayed=True, optional=True, default=0.0
        )
        self.outputs = {
            "thrust_cmd": _thruster_signal("N", "commanded thrust, negative astern", r),
            "alpha_cmd": _thruster_signal("rad", "commanded azimuth angle from body x to y", r),
            "allocation_residual": _dof_signal(
                "demand minus the commanded thrusters' load, controlled DOFs (0 elsewhere)"
            ),
            "allocation_shortfall": Signal(
                (), (), "1", "unmet share of the demand, scaled norm (0 = met)"
            ),
        }
        if self.open_loop:
            self.outputs["tau_demand"] = _dof_signal(
                "load demanded of the thrusters, body axes about CO"
            )
        self._demand_vec = np.zeros(6) if config.demand is None else np.array(config.demand)
        self.allocator: QPAllocator | PseudoInverseAllocator | None = None
        self._pending: list[tuple[int, Any]] = []

    def _make_allocator(self) -> QPAllocator | PseudoInverseAllocator:
        w = self.config.weights
        if self.config.method == "qp":
            bound = self.config.thrust_sum_bound
            if bound is None:
                return QPAllocator(self.thrusters, dofs=self.dofs, weights=w)
            return QPAllocator(
                self.thrusters,
                dofs=self.dofs,
                weights=w,
                thrust_sum_ratio=bound.ratio,
                thrust_sum_floor=bound.floor,
                thrust_sum_rate=bound.rate,
                thrust_sum_max=bound.max,
            )
        return PseudoInverseAllocator.from_thrusters(self.thrusters, weights=w, dofs=self.dofs)

    def open_loop_demand(self, t: float) -> Array:
        """The configuration's demand at time ``t``: 0 before the start, then a linear ramp
        over ``demand_ramp`` to the full value. [N, N m]"""
        c = self.config
        if t < c.demand_start - _T_EPS:
            return np.zeros(6)
        if c.demand_ramp > 0.0:
            return self._demand_vec * min(1.0, (t - c.demand_start) / c.demand_ramp)
        return self._demand_vec.copy()

    def reset(self, t0: float, bus: Bus) -> None:
        """Fresh allocator (no failures), zero commands at the installed angles."""
        self.allocator = self._make_allocator()
        self._pending = sorted(
            ((k, f) for k, f in enumerate(self.config.failures) if f.detected_by == "schedule"),
            key=lambda kf: kf[1].time,
        )
        r = len(self.thrusters)
        self._removed = np.zeros(r, dtype=bool)
        self._mask_in = "thrusters_failed_mask" in bus
        self._cmd_factor = np.ones(r)
        self._lossy = False
        self._injected = "thruster_fault_angle" in bus
        self._azimuth = "azimuth" in bus
        self._trip_in = "thruster_trip" in bus
        self._tripped = np.zeros(r, dtype=bool)
        if self.open_loop:
            bus["tau_demand"] = self.open_loop_demand(t0)
        bus["thrust_cmd"] = np.zeros(r)
        bus["alpha_cmd"] = np.array([t.alpha0 for t in self.thrusters])
        bus["allocation_residual"] = np.zeros(6)
        bus["allocation_shortfall"] = 0.0
        # the bus arrays read and written every sample (they never move during a run)
        self._b_demand = bus["tau_demand"]
        self._b_azimuth = bus["azimuth"] if self._azimuth else None
        self._b_out = tuple(bus[n] for n in ("thrust_cmd", "alpha_cmd", "allocation_residual"))
        self._b_shortfall = bus["allocation_shortfall"]
        self._demand = np.zeros(6)
        self._residual = np.zeros(6)
        self._qp = isinstance(self.allocator, QPAllocator)
        self._fast = self._qp and self.allocator.compiled

    def _notice_failures(self, t: float, bus: Bus) -> list[str]:
        """Hand the allocator the failures that are due and known; returns their names."""
        injected = bus["thruster_fault_angle"] if self._injected else None
        noticed, keep = [], []
        for k, f in self._pending:
            due = t >= f.time + f.detection_delay - _T_EPS
            # with a thruster block in the loop, wait until it has injected the failure
            known = injected is None or bool(np.isfinite(injected[k]))
            if not (due and known):
                keep.append((k, f))
                continue
            i = f.thruster - 1
            angle = None
            if f.mode == "frozen" and injected is not None:
                angle = float(injected[k])
            self.allocator.mark_failed(i, f.mode, angle=angle, fraction=f.fraction)
            if f.mode == "thrust_loss" and f.fraction is not None and f.fraction < 1.0:
                self._cmd_factor[i] = 1.0 - f.fraction
                self._lossy = True
            noticed.append(f"thruster {f.thruster} ({f.mode})")
        self._pending = keep
        return noticed

    def update(self, t: float, bus: Bus) -> None:
        """Allocate the demand in effect at ``t`` over the next ``sample_time``."""
        # the engine runs the compiled path of this sample fused with the controller's and the
        # thrusters' (posmoor.simulation.chain.chain_step): a change here goes there too
        # (tests/simulation/test_chain.py checks that both give the same numbers)
        demand = self._demand
        if self.open_loop:
            demand[:] = self.open_loop_demand(t)
            self._b_demand[:] = demand
        elif self._fast:
            demand = self._b_demand  # only read, by the compiled call
        else:
            demand[:] = self._b_demand
        noticed = self._notice_failures(t, bus) if self._pending else []
        if self._trip_in:
            for i in np.flatnonzero((bus["thruster_trip"] > 0.5) & ~self._tripped):
                self._tripped[i] = True
                self.allocator.mark_failed(int(i), "stopped")
                noticed.append(f"thruster {i + 1} (stopped)")
        if self._mask_in:
            for i in np.flatnonzero((bus["thrusters_failed_mask"] > 0.5) & ~self._removed):
                self._removed[i] = True
                self.allocator.mark_failed(int(i), "stopped")
                noticed.append(f"thruster {i + 1} (detected failed by the monitor: removed)")
        if self._fast:  # one compiled call, straight into the bus (no result object)
            thrust_cmd, alpha_cmd, b_res = self._b_out
            shortfall = self.allocator.allocate_into(
                demand, self.sample_time, self._b_azimuth, self._cmd_factor, thrust_cmd,
                alpha_cmd, b_res,
            )  # fmt: skip
            self._b_shortfall[...] = shortfall
            for what in noticed:
                bus.events.append(
                    (
                        t,
                        f"allocation: failure of {what} taken into account, demand "
                        f"redistributed; shortfall {100 * shortfall:.1f} %",
                    )
                )
            return
        if self._qp:
            az = self._b_azimuth.copy() if self._azimuth else None
            res = self.allocator.allocate(demand, dt=self.sample_time, alpha_present=az)
        else:
            res = self.allocator.allocate(demand)
        residual = self._residual
        residual[self._dof_idx] = res.residual
        # The allocator plans delivered thrust; a propeller known to have lost a share of its
        # thrust must be asked for more to deliver it (its planned thrust is already capped
        # at the remaining share of its capacity, so the command stays within the capacity).
        thrust_cmd, alpha_cmd, b_res = self._b_out
        thrust_cmd[:] = res.thrust / self._cmd_factor if self._lossy else res.thrust
        alpha_cmd[:] = res.alpha
        b_res[:] = residual
        self._b_shortfall[...] = res.shortfall
        for what in noticed:
            bus.events.append(
                (
                    t,
                    f"allocation: failure of {what} taken into account, demand "
                    f"redistributed; shortfall {100 * res.shortfall:.1f} %",
                )
            )


class ThrusterBlock:
    """The thruster bank in the loop: shaft dynamics and azimuth servos (eq. 2.28-2.29).

    At each update the bank is advanced from the previous update to ``t`` under the commands
    held since then (zero-order hold; the shafts are integrated in substeps inside), failures
    that are due are injected, and the delivered load is written for the plant:
    ``tau_thrusters`` = T(alpha) f (6,) [N, N m] from the delivered thrust f and the actual
    angles, so the roll and pitch moments of the deep thrusters are in it. Also writes
    ``thrust`` [N], ``azimuth`` [rad], ``shaft_speed`` [rev/s], ``power`` [W] (motor shaft
    power 2 pi n Q_m, what the power plant supplies, before motor losses) per thruster, and
    ``thruster_fault_angle`` (one entry per configured failure: the azimuth [rad] at which it
    was injected, NaN before) for the allocation block.

    Parameters
    ----------
    config : ThrustersConfig
    thrusters : list of ThrusterData
        At the scenario's scale.
    scale : float
        Froude scale of the run (1 full scale, 100 for 1:100): the speed-loop bandwidths and
        the internal substep are Froude-scaled from their full-scale values. [-]
    """

    name = "thrusters"
    STATE = ("bank", "_t_last", "_cmd", "_alpha_cmd", "_pending", "_fault_angle")  # checkpoints

    def __init__(
        self, config: ThrustersConfig, thrusters: list[ThrusterData], scale: float = 1.0
    ) -> None:
        self.config = config
        self.thrusters = list(thrusters)
        self.sample_time = float(config.thruster_sample_time)
        self.scale = float(scale)
        self.positions = np.array([t.position for t in self.thrusters])
        r = len(self.thrusters)
        self.inputs = {
            "thrust_cmd": Port((r,), "N"),
            "alpha_cmd": Port((r,), "rad"),
            # a trip injected during the run (e.g. the live console's operator): 1 = tripped
            "thruster_trip": Port((r,), "1", optional=True, default=0.0),
        }
        self.outputs = {
            "thruster_fault_angle": Signal(
                (len(config.failures),),
                ("failure",),
                "rad",
                "azimuth at which each configured failure was injected (NaN: not yet)",
                record=False,
            ),
            "tau_thrusters": _dof_signal("load delivered by the thrusters, T(alpha) f"),
            "thrust": _thruster_signal(
                "N", "delivered thrust along the azimuth, negative astern", r
            ),
            "azimuth": _thruster_signal("rad", "azimuth angle from body x towards y", r),
            "shaft_speed": _thruster_signal("rev/s", "propeller shaft speed", r),
            "power": _thruster_signal("W", "motor shaft power 2 pi n Q_m", r),
        }
        self.bank: ThrusterBank | None = None
        self._pending: list[tuple[int, Any]] = []

    def _make_bank(self) -> ThrusterBank:
        rt = math.sqrt(self.scale)  # time at model scale = full-scale time / sqrt(scale)
        return ThrusterBank(
            self.thrusters,
            speed_bandwidth=_SPEED_BW * rt,
            ramp_bandwidth=_RAMP_BW * rt,
            max_substep=_SUBSTEP / rt,
        )

    def reset(self, t0: float, bus: Bus) -> None:
        """Fresh bank: shafts at rest, azimuths at their installed angles, no failures."""
        self.bank = self._make_bank()
        self._t_last = float(t0)
        r = self.bank.size
        self._cmd = np.zeros(r)
        self._alpha_cmd = self.bank.alpha.copy()
        self._pending = sorted(enumerate(self.config.failures), key=lambda kf: kf[1].time)
        self._fault_angle = np.full(len(self.config.failures), np.nan)
        bus["thruster_fault_angle"] = self._fault_angle
        # the bus arrays read and written every update (they never move during a run)
        self._b_cmd = (bus["thrust_cmd"], bus["alpha_cmd"])
        self._b_out = tuple(
            bus[n] for n in ("tau_thrusters", "thrust", "azimuth", "shaft_speed", "power")
        )
        self._trip_in = "thruster_trip" in bus
        self._tripped = np.zeros(r, dtype=bool)
        self._write(bus, self.bank.output())

    def _write(self, bus: Bus, out: Any) -> None:
        tau, thrust, azimuth, n, power = self._b_out
        tau[:] = thruster_load(out.alpha, out.thrust, self.positions)
        thrust[:] = out.thrust
        azimuth[:] = out.alpha
        n[:] = out.n
        power[:] = out.motor_power

    def _inject(self, t: float, bus: Bus) -> bool:
        keep, any_new = [], False
        for k, f in self._pending:
            if t < f.time - _T_EPS:
                keep.append((k, f))
                continue
            i = f.thruster - 1
            self.bank.mark_failed(i, f.mode, fraction=f.fraction)
            angle = float(self.bank.alpha[i])
            self._fault_angle[k] = angle
            bus["thruster_fault_angle"] = self._fault_angle
            extra = {
                "stopped": "drive tripped, shaft running down",
                "frozen": f"azimuth stuck at {math.degrees(angle):.1f} deg",
                "thrust_loss": f"{100 * (f.fraction or 0.0):.0f} % of its thrust lost",
            }[f.mode]
            bus.events.append((t, f"thruster {f.thruster} failed ({f.mode}): {extra}"))
            any_new = True
        self._pending = keep
        return any_new

    def update(self, t: float, bus: Bus) -> None:
        """Advance the bank to ``t``, inject due failures, take the new commands."""
        # fused with the allocation's sample by the engine (posmoor.simulation.chain): a
        # change here goes into chain_step too
        h = t - self._t_last
        out = self.bank.step(h, self._cmd, self._alpha_cmd) if h > _T_EPS else None
        self._t_last = t
        if self._pending and self._inject(t, bus):
            out = None  # a thrust loss takes effect at once
        if self._trip_in:
            for i in np.flatnonzero((bus["thruster_trip"] > 0.5) & ~self._tripped):
                self._tripped[i] = True
                self.bank.mark_failed(int(i), "stopped")
                msg = f"thruster {i + 1} failed (stopped): drive tripped, shaft running down"
                bus.events.append((t, msg))
                out = None
        if out is None:
            out = self.bank.output()
        # copies: the commands are held until the next update whatever the bus does
        self._cmd[:] = self._b_cmd[0]
        self._alpha_cmd[:] = self._b_cmd[1]
        self._write(bus, out)


def _scenario_vessel(scenario: Any) -> Any:
    """The scenario's vessel at the scenario's scale, without the hydrodynamic database."""
    from posmoor.vessel.io import load_vessel
    from posmoor.vessel.scaling import scale_vessel

    vessel = load_vessel(scenario.vessel)
    lam = vessel.scale / scenario.scale
    if lam != 1.0 or vessel.rho != scenario.water_density:
        vessel = scale_vessel(vessel, lam, scenario.water_density)
    return vessel


def build_blocks(
    config: ThrustersConfig, scenario: Any, plant: Any = None, open_loop: bool | None = None
) -> list:
    """The allocation and thruster blocks of a scenario, in execution order.

    Parameters
    ----------
    config : ThrustersConfig
    scenario : Scenario
    plant : Plant or None
        ``plant.vessel`` is the vessel at the scenario's scale; None resolves the vessel from
        the scenario (for building the blocks before the :class:`Simulation`).
    open_loop : bool, optional
        No controller in the diagram: the allocation produces ``tau_demand`` from
        ``config.demand`` (default: when the scenario's control mode is passive).

    Returns
    -------
    list
        ``[AllocationBlock, ThrusterBlock]``, or ``[]`` when ``config.enabled`` is false. A
        controller block goes before them and writes ``bus["tau_demand"]``.

    Raises
    ------
    ValueError
        The configuration does not fit the vessel's thrusters (see
        :func:`~posmoor.thrusters.config.resolve_thrusters`).
    """
    if not config.enabled:
        return []
    vessel = plant.vessel if plant is not None else _scenario_vessel(scenario)
    thrusters = resolve_thrusters(config, vessel)
    if open_loop is None:
        ctl = getattr(scenario, "control", None)
        open_loop = ctl is None or ctl.mode == "passive"
    return [
        AllocationBlock(config, thrusters, open_loop=open_loop),
        ThrusterBlock(config, thrusters, scale=float(vessel.scale)),
    ]


def _run_scale(ds: Any) -> tuple[float, float]:
    """(scale, water density) of the run, from the scenario stored with the results."""
    import yaml

    sc = yaml.safe_load(ds.attrs.get("scenario", "")) or {}
    return float(sc.get("scale", 1.0)), float(sc.get("water_density", RHO_SEA))


def fuel_summary(ds: Any, config: ThrustersConfig) -> dict:
    """Thruster power and fuel of a run, for ``Results.summary()``.

    The recorded motor power (``power``, (time, thruster)) is summed over the thrusters with
    regeneration clipped to zero (a braking shaft feeds a resistor, not the plant); a
    model-scale run is taken to full scale by Froude scaling (power x (1025 / rho)
    scale^3.5, time x sqrt(scale)). Fuel follows from the part-load SFOC of the configured
    power plant with the hotel load added (:func:`posmoor.thrusters.power.fuel_rate`).

    Parameters
    ----------
    ds : xarray.Dataset
        Results with a ``power`` variable.
    config : ThrustersConfig

    Returns
    -------
    dict
        ``mean_power_W``, ``max_power_W`` (thruster total at the run's scale);
        ``mean_power_full_scale_W``, ``max_power_full_scale_W``; ``fuel_tonnes_per_day``
        (mean rate), ``fuel_tonnes_per_day_max``, ``fuel_tonnes`` (burnt over the run's
        full-scale duration), ``mean_generator_load`` [-], and the plant data used.
    """
    p = np.asarray(ds["power"].values, dtype=np.float64)
    t = np.asarray(ds["time"].values, dtype=np.float64)
    ok = np.all(np.isfinite(p), axis=1)
    total = np.clip(p[ok], 0.0, None).sum(axis=1)
    if total.size == 0:
        return {"mean_power_W": float("nan"), "fuel_tonnes_per_day": float("nan")}
    scale, rho = _run_scale(ds)
    to_full = (RHO_SEA / rho) * scale**3.5
    pp = config.power_plant
    p_full = total * to_full
    # fuel_rate divides by the shaft efficiency; the hotel load is electrical already
    fr = fuel_rate(p_full + pp.hotel_load * pp.efficiency, pp.generators, pp.rating, pp.efficiency)
    duration_full = (float(t[ok][-1] - t[ok][0]) if ok.sum() > 1 else 0.0) * math.sqrt(scale)
    return {
        "mean_power_W": float(total.mean()),
        "max_power_W": float(total.max()),
        "mean_power_full_scale_W": float(p_full.mean()),
        "max_power_full_scale_W": float(p_full.max()),
        "fuel_tonnes_per_day": float(fr.tonnes_per_day.mean()),
        "fuel_tonnes_per_day_max": float(fr.tonnes_per_day.max()),
        "fuel_tonnes": float(fr.kg_per_s.mean() * duration_full / 1e3),
        "mean_generator_load": float(fr.load.mean()),
        "power_plant": pp.model_dump(),
        "scale": scale,
    }


#: Signals this package's blocks can produce, and what in a scenario switches them on.
PROVIDES = {
    "thrust_cmd": "the allocation (thrusters.enabled: true)",
    "alpha_cmd": "the allocation (thrusters.enabled: true)",
    "azimuth": "the thruster bank (thrusters.enabled: true)",
}


def scenario_blocks(scenario: Any, plant: Any) -> list:
    """The allocation and thruster blocks of a scenario's ``thrusters`` section."""
    th = scenario.thrusters
    if th is None or not th.enabled:
        return []
    hil = getattr(scenario, "hil", None)
    if hil is not None and hil.commands is not None:
        # an external controller sends thrust_cmd / alpha_cmd (posmoor.hil): no allocation
        return build_blocks(th, scenario, plant)[1:]
    return build_blocks(th, scenario, plant)
