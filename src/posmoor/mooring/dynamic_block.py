"""The lumped-mass lines (:mod:`posmoor.mooring.lumped`) coupled to the rig as an engine block.

Partitioned, explicit coupling: at every vessel step the block moves the fairleads along the
path the rig took over the step (positions and velocities at both ends, linear in between),
advances the lines with their own stable sub-step, and hands the rig the lines' force at the
end of the step, which the plant holds over the next step. The one-step lag is far shorter
than any moored period (0.2 s against 20-150 s), and the scheme is stable because the lines'
stiffness seen by the rig, k dt^2 / m, is tiny.
"""

from __future__ import annotations

import numpy as np

from posmoor.mooring.lumped import LumpedMassLines
from posmoor.signals import U_LOAD6, U_POS6, U_VEL6, Bus, Port, Signal
from posmoor.vessel.kinematics import Rzyx


def _fairlead_kinematics(eta, nu, r_body):
    """NED positions and velocities of the fairleads (Fossen 2021 eq. 2.18, 2.54)."""
    R = Rzyx(eta[3], eta[4], eta[5])
    arm = r_body @ R.T
    pos = eta[:3] + arm
    vel = (R @ nu[:3]) + np.cross(R @ nu[3:], arm)
    return pos, vel, R, arm


class DynamicMooringBlock:
    """Lumped-mass mooring lines in the loop (scenario ``mooring.type: dynamic``).

    Parameters
    ----------
    system : MooringSystem
        The layout (anchors, fairleads, line types, lengths) the lines are built from.
    scenario : Scenario
        Supplies dt (the block runs every step), the segments, the current and the failures.
    """

    name = "mooring.dynamic"

    def __init__(self, system, scenario):
        self.system = system
        self.sample_time = scenario.dt
        self.scenario = scenario
        n = system.n_lines
        self.inputs = {"eta": Port((6,), U_POS6), "nu": Port((6,), U_VEL6)}
        self.outputs = {
            "tau_mooring": Signal(
                (6,), ("dof",), U_LOAD6, "mooring load of the lumped-mass lines, body axes"
            ),
            "tau_mooring_dynamic": Signal(
                (6,),
                ("dof",),
                U_LOAD6,
                "lines' load the plant applies (with the ballast)",
                record=False,
            ),
            "line_tension": Signal(
                (n,), ("line",), "N", "true fairlead tension, for sensors", record=False
            ),
            "line_tension_fairlead": Signal(
                (n,), ("line",), "N", "line tension at the fairlead (node force)"
            ),
            "line_tension_anchor": Signal((n,), ("line",), "N", "line tension at the anchor"),
        }

    def reset(self, t0: float, bus: Bus) -> None:
        sc, sysm = self.scenario, self.system
        eta, nu = bus["eta"], bus["nu"]
        pos, vel, _, _ = _fairlead_kinematics(eta, nu, sysm.fairleads_body)
        cur = sc.current.speed * np.array(
            [
                np.cos(np.deg2rad(sc.current.direction_deg)),
                np.sin(np.deg2rad(sc.current.direction_deg)),
            ]
        )
        if all(c.is_homogeneous for c in sysm.lines):
            lts = [c.segments[0].line_type for c in sysm.lines]
            self.lines = LumpedMassLines.from_catenary(
                sysm.anchors,
                pos,
                sysm.length,
                lts,
                sc.mooring.segments,
                sysm.depth,
                current=cur,
                rho_water=sc.water_density,
            )
        else:
            # Multi-segment lines (issue 15): elements per composition segment in proportion
            # to its length, clump weights and buoys as point loads at the joints.
            self.lines = LumpedMassLines.from_compositions(
                sysm.anchors,
                pos,
                sysm.lines,
                sc.mooring.segments,
                sysm.depth,
                current=cur,
                rho_water=sc.water_density,
            )
        self.lines.settle()
        self.lines.t = t0
        self.p0, self.v0 = pos, vel
        # Ballast: the rig floats at eta = 0 with the lines' pull at rest taken by its trim.
        F = self.lines.step(t0, self.sample_time, pos, pos, np.zeros_like(pos), np.zeros_like(pos))
        self.lines.t = t0
        self.ballast = np.zeros(6)
        self.ballast[2:5] = -self._body_load(F, eta)[2:5]
        self.breaks = sorted(
            (f.time, f.line - 1) for f in sc.mooring.failures if f.time is not None
        )
        self.limits = {f.line - 1: f.tension for f in sc.mooring.failures if f.tension is not None}
        self._publish(bus, F, eta)

    def _body_load(self, F, eta):
        R = Rzyx(eta[3], eta[4], eta[5])
        arm = self.system.fairleads_body @ R.T
        return np.r_[R.T @ F.sum(axis=0), R.T @ np.cross(arm, F).sum(axis=0)]

    def _publish(self, bus, F, eta):
        tau = self._body_load(F, eta)
        tf, ta = self.lines.tensions()
        bus["tau_mooring"] = tau
        bus["tau_mooring_dynamic"] = tau + self.ballast  # what the plant applies
        bus["line_tension_fairlead"] = tf
        bus["line_tension_anchor"] = ta
        bus["line_tension"] = tf

    def update(self, t: float, bus: Bus) -> None:
        eta, nu = bus["eta"], bus["nu"]
        pos, vel, _, _ = _fairlead_kinematics(eta, nu, self.system.fairleads_body)
        if t > self.lines.t + 1e-9:
            F = self.lines.step(self.lines.t, t - self.lines.t, self.p0, pos, self.v0, vel)
        else:
            F = self.lines._rig.copy()
        self.p0, self.v0 = pos, vel
        while self.breaks and self.breaks[0][0] <= t + 1e-9:
            _, i = self.breaks.pop(0)
            self._release(bus, t, i, "scheduled")
            F[i] = 0.0
        tf, _ = self.lines.tensions()
        for i, lim in list(self.limits.items()):
            if tf[i] > lim:
                self._release(bus, t, i, f"fairlead tension {tf[i]:.4g} N above its limit")
                del self.limits[i]
                F[i] = 0.0
        self._publish(bus, F, eta)

    def _release(self, bus, t, i, why):
        if not self.lines.free_end[i]:
            self.lines.release(i)
            bus.events.append((t, f"line {i + 1} broke ({why})"))


#: Signals this package's blocks can produce, and what in a scenario switches them on.
PROVIDES = {
    "tau_mooring_dynamic": "the lumped-mass lines (mooring.type: dynamic)",
    "line_tension": "catenary lines (mooring.type: quasi-static or dynamic, with a layout)",
}


def scenario_blocks(scenario, plant) -> list:
    """The dynamic-lines block of a scenario with ``mooring.type: dynamic`` (else none)."""
    if scenario.mooring.type != "dynamic":
        return []
    return [DynamicMooringBlock(plant.mooring_system, scenario)]
