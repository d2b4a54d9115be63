"""The blocks of a scenario's ``hil`` section (the registry entry of posmoor.hil)."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from posmoor.hil.commands import CommandReceiver, Pacer
from posmoor.hil.nmea import NmeaEmitter, stamp_of
from posmoor.sensors.config import resolve_sample_time
from posmoor.thrusters.config import resolve_thrusters

#: Signals this package's blocks can produce, and what in a scenario switches them on.
PROVIDES = {
    "nmea_fix_time": "the NMEA output (hil.nmea)",
    "hil_watchdog": "the external command interface (hil.commands)",
}


def _whole_multiple(value: float, base: float, field: str, base_name: str) -> float:
    k = value / base
    if round(k) < 1 or abs(k - round(k)) > 1e-6:
        raise ValueError(
            f"{field} = {value} s is not a whole multiple of {base_name} = {base} s; allowed: "
            f"{max(1, round(k)) * base:.6g} s or {(max(1, round(k)) + 1) * base:.6g} s"
        )
    return round(k) * base


def scenario_blocks(scenario: Any, plant: Any) -> list:
    """The NMEA emitter, the command receiver and the pacer a ``hil`` section asks for.

    Raises
    ------
    ValueError
        Naming the field: NMEA without an enabled position reference, a ``$PASHR`` without a
        6-DOF one, an interval that is not a multiple of the sensor's, commands without
        thrusters or with posmoor's own controller still on, a command port in use.
    """
    hil = getattr(scenario, "hil", None)
    if hil is None:
        return []
    blocks: list = []
    emitter = None
    if hil.nmea is not None:
        pos = scenario.sensors.position if scenario.sensors is not None else None
        if pos is None or not pos.enabled:
            raise ValueError(
                "hil.nmea emits the position reference's measurements: set "
                "sensors.position.enabled: true (now no position reference)"
            )
        if "pashr" in hil.nmea.sentences and pos.dofs != "6dof":
            raise ValueError(
                "hil.nmea.sentences has pashr (roll, pitch, heave), but sensors.position.dofs "
                f"= {pos.dofs!r} measures no roll, pitch or heave; allowed: 6dof, or drop pashr"
            )
        ts = resolve_sample_time(pos.sample_time, scenario.dt, "sensors.position.sample_time")
        interval = ts
        if hil.nmea.interval is not None:
            interval = _whole_multiple(
                hil.nmea.interval, ts, "hil.nmea.interval", "sensors.position.sample_time"
            )
        emitter = NmeaEmitter(hil.nmea, interval, latency=pos.latency_samples * ts)
        blocks.append(emitter)
    if hil.commands is not None:
        c = hil.commands
        th = scenario.thrusters
        if th is None or not th.enabled:
            raise ValueError(
                "hil.commands sends thruster commands: set thrusters.enabled: true (the "
                "thruster bank carries them out)"
            )
        ctl = scenario.control
        if ctl is not None and ctl.mode != "passive":
            raise ValueError(
                f"hil.commands: the external controller replaces posmoor's control and "
                f"allocation, but control.mode = {ctl.mode!r}; allowed: passive (or no "
                "control section)"
            )
        _whole_multiple(c.period, scenario.dt, "hil.commands.period", "dt")
        thrusters = resolve_thrusters(th, plant.vessel)
        clock: Callable[[float], str] | None = None
        if emitter is not None:
            e = emitter

            def clock(t: float) -> str:  # simulated time -> the GGA time field
                return stamp_of(e.utc(t))

        blocks.append(
            CommandReceiver(
                c,
                len(thrusters),
                np.array([t.alpha0 for t in thrusters]),
                lock_step=hil.pacing == "lock-step",
                stamp_of=clock,
                resend=emitter.resend if emitter else None,
            )
        )
    if hil.pacing == "real-time" and blocks:
        blocks.insert(0, Pacer(min(b.sample_time for b in blocks), hil.speed))
    return blocks


def close_blocks(blocks: list) -> None:
    """Close the sockets of the HIL blocks among ``blocks`` (after a run)."""
    for b in blocks:
        close = getattr(b, "close", None)
        if close is not None and b.name in ("nmea_output", "hil_commands"):
            close()
