"""Operator commands of the live console and their server-side validation (pydantic).

Every message a browser sends is one JSON object with a ``type``; :func:`parse_command`
validates it against a closed set of models (unknown fields and types are refused, no field
of the simulation can be written by name) and then against the limits of the running
scenario (:class:`ConsoleLimits`): the line and thruster numbers that exist, the modes the
scenario's controller has, a setpoint inside the allowed radius. A refused command raises
:class:`CommandError` with the field, the value and what is allowed; the simulation goes on.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from typing import Annotated, Literal

from pydantic import BaseModel, ConfigDict, Field, TypeAdapter, ValidationError

_CFG = ConfigDict(extra="forbid", allow_inf_nan=False, strict=False)

#: Largest command message accepted, in bytes (a command is a few hundred bytes).
MAX_MESSAGE_BYTES = 4096


class CommandError(ValueError):
    """A command refused by the server (the text says which field, the value, what is allowed)."""


class _Cmd(BaseModel):
    model_config = _CFG


class SetMode(_Cmd):
    """Switch the control mode (posmoor.supervision.config.MODES names the modes)."""

    type: Literal["mode"]
    mode: str = Field(max_length=32, description="Mode name, one the scenario's controller has")


class SetSetpoint(_Cmd):
    """Move the position setpoint and heading (NED; heading clockwise from North)."""

    type: Literal["setpoint"]
    north: float = Field(ge=-1e5, le=1e5, description="Setpoint x (north) [m]")
    east: float = Field(ge=-1e5, le=1e5, description="Setpoint y (east) [m]")
    heading_deg: float = Field(ge=-360.0, le=360.0, description="Setpoint heading [deg]")


class BreakLine(_Cmd):
    """Break a mooring line (training fault injection)."""

    type: Literal["break_line"]
    line: int = Field(ge=1, le=1000, description="Line number, 1-based [-]")


class FailThruster(_Cmd):
    """Trip a thruster's drive (training fault injection): its shaft runs down."""

    type: Literal["fail_thruster"]
    thruster: int = Field(ge=1, le=64, description="Thruster number, 1-based [-]")


class PositionFault(_Cmd):
    """Fault of the position reference (training): freeze it, drift it, or back to normal."""

    type: Literal["position_reference"]
    action: Literal["normal", "freeze", "drift"]
    north_rate: float = Field(0.0, ge=-1.0, le=1.0, description="Drift rate north [m/s]")
    east_rate: float = Field(0.0, ge=-1.0, le=1.0, description="Drift rate east [m/s]")


class SetWeather(_Cmd):
    """Change the weather: each value given is reached from the present one by a linear ramp
    over ``ramp_time`` (slowly varying amplitudes of the run's wave components, as a
    ``weather`` history; :mod:`posmoor.console.weather`). Values left out hold."""

    type: Literal["weather"]
    hs: float | None = Field(None, ge=0.0, le=30.0, description="Significant wave height [m]")
    tp: float | None = Field(None, ge=1.0, le=40.0, description="Spectral peak period [s]")
    wind_speed: float | None = Field(None, ge=0.0, le=80.0, description="Mean wind [m/s]")
    wind_direction_deg: float | None = Field(
        None, ge=-360.0, le=360.0, description="Wind going-to direction [deg]"
    )
    current_speed: float | None = Field(None, ge=0.0, le=5.0, description="Current [m/s]")
    current_direction_deg: float | None = Field(
        None, ge=-360.0, le=360.0, description="Current going-to direction [deg]"
    )
    ramp_time: float = Field(
        60.0, ge=10.0, le=3600.0, description="Time over which the change is made [s]"
    )


class SetSupervisor(_Cmd):
    """Switch the mode supervisor on (its rules choose the mode) or off (the operator does)."""

    type: Literal["supervisor"]
    on: bool


class SetSpeed(_Cmd):
    """Pace the simulation at ``speed`` times real time (0: as fast as it can go)."""

    type: Literal["speed"]
    speed: float = Field(ge=0.0, le=1000.0, description="Speed-up [-]; 0 for full speed")


class Pause(_Cmd):
    """Pause (true) or resume (false) the simulated clock."""

    type: Literal["pause"]
    paused: bool


class Acknowledge(_Cmd):
    """Acknowledge an alarm (by its id) or all of them (``id`` omitted)."""

    type: Literal["ack"]
    id: int | None = Field(None, ge=0, le=10**9, description="Alarm id [-]")


class Stop(_Cmd):
    """Stop the run and write the results."""

    type: Literal["stop"]


Command = Annotated[
    SetMode
    | SetSetpoint
    | BreakLine
    | FailThruster
    | PositionFault
    | SetWeather
    | SetSupervisor
    | SetSpeed
    | Pause
    | Acknowledge
    | Stop,
    Field(discriminator="type"),
]
_ADAPTER: TypeAdapter = TypeAdapter(Command)
COMMAND_TYPES = (
    "mode",
    "setpoint",
    "break_line",
    "fail_thruster",
    "position_reference",
    "weather",
    "supervisor",
    "speed",
    "pause",
    "ack",
    "stop",
)


@dataclass(frozen=True)
class ConsoleLimits:
    """What the running scenario allows an operator to command.

    Attributes
    ----------
    n_lines : int
        Quasi-static lines that can be broken (0: none, line breaks refused).
    modes : tuple of str
        Control modes the scenario's controller has (empty: no mode switching).
    setpoint : bool
        The console drives the setpoint (False: no reference model, or setpoint chasing owns it).
    setpoint_radius : float
        Largest horizontal distance of a setpoint from the scenario's own setpoint. [m]
    origin : (float, float)
        The scenario's setpoint (north, east). [m]
    position_reference : bool
        The scenario has a position reference whose faults can be injected.
    n_thrusters : int
        Thrusters in the loop that can be tripped (0: none).
    weather : tuple of str
        Weather fields the operator may change (names of :class:`SetWeather`; empty: none).
    weather_refused : str
        Why the other weather fields cannot be changed (empty when all can).
    supervisor : bool
        The scenario has a mode supervisor the operator can switch on and off.
    """

    n_lines: int = 0
    modes: tuple[str, ...] = ()
    setpoint: bool = False
    setpoint_radius: float = 0.0
    origin: tuple[float, float] = (0.0, 0.0)
    position_reference: bool = False
    n_thrusters: int = 0
    weather: tuple[str, ...] = ()
    weather_refused: str = ""
    supervisor: bool = False


#: Fields of :class:`SetWeather` that are weather values (not the ramp).
WEATHER_FIELDS = (
    "hs",
    "tp",
    "wind_speed",
    "wind_direction_deg",
    "current_speed",
    "current_direction_deg",
)


def parse_command(raw: str | bytes, limits: ConsoleLimits) -> BaseModel:
    """Validate one operator message; return the command model.

    Parameters
    ----------
    raw : str or bytes
        The message as received (JSON text).
    limits : ConsoleLimits
        The running scenario's limits.

    Raises
    ------
    CommandError
        Too long, not JSON, an unknown command, a field out of range, or a value the
        scenario does not allow (a line that does not exist, a mode the controller has not).
    """
    size = len(raw.encode() if isinstance(raw, str) else raw)
    if size > MAX_MESSAGE_BYTES:
        raise CommandError(f"message of {size} bytes; allowed: at most {MAX_MESSAGE_BYTES}")
    try:
        data = json.loads(raw)
    except (ValueError, UnicodeDecodeError) as err:
        raise CommandError(f"message is not JSON ({err})") from None
    if not isinstance(data, dict) or "type" not in data:
        raise CommandError(f"a command is an object with a 'type', one of {COMMAND_TYPES}")
    if data["type"] not in COMMAND_TYPES:
        raise CommandError(f"unknown command type = {data['type']!r}; allowed: {COMMAND_TYPES}")
    try:
        cmd = _ADAPTER.validate_python(data)
    except ValidationError as err:
        probs = []
        for e in err.errors():
            loc = ".".join(str(x) for x in e["loc"][1:]) or "message"
            probs.append(f"{data['type']}.{loc} = {e.get('input')!r}: {e['msg']}")
        raise CommandError("; ".join(probs)) from None
    _check_limits(cmd, limits)
    return cmd


def _check_limits(cmd: BaseModel, lim: ConsoleLimits) -> None:
    if isinstance(cmd, BreakLine):
        if lim.n_lines == 0:
            raise CommandError("break_line: this scenario has no quasi-static lines to break")
        if cmd.line > lim.n_lines:
            raise CommandError(f"break_line.line = {cmd.line}; allowed: 1..{lim.n_lines}")
    elif isinstance(cmd, FailThruster):
        if lim.n_thrusters == 0:
            raise CommandError("fail_thruster: this scenario has no thrusters in the loop")
        if cmd.thruster > lim.n_thrusters:
            raise CommandError(
                f"fail_thruster.thruster = {cmd.thruster}; allowed: 1..{lim.n_thrusters}"
            )
    elif isinstance(cmd, PositionFault):
        if not lim.position_reference:
            raise CommandError("position_reference: this scenario has no position reference")
    elif isinstance(cmd, SetWeather):
        given = [k for k in WEATHER_FIELDS if getattr(cmd, k) is not None]
        if not given:
            raise CommandError(f"weather: give at least one of {WEATHER_FIELDS}")
        bad = [k for k in given if k not in lim.weather]
        if bad:
            why = lim.weather_refused or "not offered by this scenario"
            raise CommandError(
                f"weather.{bad[0]} = {getattr(cmd, bad[0])!r} cannot be changed: {why}; "
                f"allowed fields: {lim.weather or 'none'}"
            )
    elif isinstance(cmd, SetSupervisor):
        if not lim.supervisor:
            raise CommandError("supervisor: this scenario has no mode supervisor (supervisor:)")
    elif isinstance(cmd, SetMode):
        if not lim.modes:
            raise CommandError("mode: this scenario's controller has no operator modes")
        if cmd.mode not in lim.modes:
            raise CommandError(f"mode.mode = {cmd.mode!r}; allowed: {lim.modes}")
    elif isinstance(cmd, SetSetpoint):
        if not lim.setpoint:
            raise CommandError(
                "setpoint: this scenario has no reference model the console drives "
                "(control.mode passive, or setpoint chasing sets it)"
            )
        d = math.hypot(cmd.north - lim.origin[0], cmd.east - lim.origin[1])
        if d > lim.setpoint_radius:
            raise CommandError(
                f"setpoint (north, east) = ({cmd.north:g}, {cmd.east:g}) m is {d:.1f} m from "
                f"the scenario's setpoint {lim.origin}; allowed: within "
                f"{lim.setpoint_radius:g} m"
            )
