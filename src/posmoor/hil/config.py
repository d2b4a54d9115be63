"""Scenario section ``hil:``: NMEA 0183 output over UDP, external thruster commands, pacing.

Strict pydantic models (the scenario schema's style): every field has units and a range, and a
bad value is refused with the field, the value and what is allowed before any work starts.
"""

from __future__ import annotations

import ipaddress
from datetime import UTC, datetime
from typing import Annotated, Literal

from pydantic import BaseModel, BeforeValidator, ConfigDict, Field, field_validator, model_validator

_CFG = ConfigDict(extra="forbid", allow_inf_nan=False, validate_assignment=True)

#: IANA's registered port of NMEA-0183 over UDP/TCP (nmea-0183, 10110).
NMEA_PORT = 10110
#: Default port the command receiver binds (the next one up).
COMMAND_PORT = 10111
#: Sentences posmoor can emit (see docs/hil-and-fmu.md for their fields).
SENTENCES = ("gga", "hdt", "pashr")


class _Model(BaseModel):
    model_config = _CFG


def _iso(v: object) -> object:
    """ISO 8601 text to a datetime (YAML gives a datetime already; JSON and overrides text)."""
    if isinstance(v, str):
        try:
            return datetime.fromisoformat(v)
        except ValueError:
            raise ValueError(
                f"hil.nmea.start_utc = {v!r} is not an ISO 8601 date and time; allowed: "
                "e.g. 2014-06-01T00:00:00Z"
            ) from None
    return v


UtcTime = Annotated[datetime, BeforeValidator(_iso)]


def _ipv4(value: str, field: str) -> str:
    try:
        addr = ipaddress.ip_address(value)
    except ValueError:
        raise ValueError(
            f"{field} = {value!r} is not an IP address; allowed: an IPv4 address such as "
            "127.0.0.1 (names are not resolved, so that a run never waits on DNS)"
        ) from None
    if addr.version != 4:
        raise ValueError(f"{field} = {value!r}: allowed: an IPv4 address")
    return value


class NmeaConfig(_Model):
    """NMEA 0183 sentences of the position reference, one UDP datagram per sentence.

    GGA (position, from the measured NED position about the datum), HDT (true heading) and
    ``$PASHR`` (roll, pitch, heave of the MRU) are built from ``y_position``, so they carry the
    sensor's rate, noise, drift, latency and faults. Their time stamps are the measurement
    times (emission time minus the sensor's latency), as a GNSS receiver stamps its fix.
    """

    host: str = Field("127.0.0.1", description="Destination IPv4 address of the datagrams")
    port: int = Field(NMEA_PORT, ge=1, le=65535, description="Destination UDP port, 1-65535")
    datum_lat_deg: float = Field(
        gt=-89.0, lt=89.0, description="Latitude of the NED origin (WGS 84) [deg], -89..89"
    )
    datum_lon_deg: float = Field(
        ge=-180.0, le=180.0, description="Longitude of the NED origin (WGS 84) [deg], -180..180"
    )
    datum_height: float = Field(
        0.0,
        ge=-500.0,
        le=500.0,
        description="Height of the NED origin (CO at rest) above the ellipsoid [m], -500..500",
    )
    start_utc: UtcTime = Field(
        datetime(2014, 6, 1, tzinfo=UTC),
        description="UTC date and time of t = 0 (ISO 8601, e.g. 2014-06-01T00:00:00Z)",
    )
    sentences: list[Literal["gga", "hdt", "pashr"]] = Field(
        list(SENTENCES), min_length=1, description="Sentences to emit: gga, hdt, pashr"
    )
    interval: float | None = Field(
        None,
        gt=0.0,
        le=3600.0,
        description="Emission interval [s], a whole multiple of the position sensor's sample "
        "time; null: every sample of the position sensor",
    )

    @field_validator("host")
    @classmethod
    def _host(cls, v: str) -> str:
        return _ipv4(v, "hil.nmea.host")

    @field_validator("sentences")
    @classmethod
    def _unique(cls, v: list[str]) -> list[str]:
        if len(set(v)) != len(v):
            raise ValueError(f"hil.nmea.sentences = {v} repeats a sentence; allowed: each once")
        return v

    @field_validator("start_utc")
    @classmethod
    def _utc(cls, v: datetime) -> datetime:
        return v.replace(tzinfo=UTC) if v.tzinfo is None else v.astimezone(UTC)


class CommandConfig(_Model):
    """Thruster commands from an external controller: UDP datagrams of JSON, with a watchdog.

    Each datagram is one JSON object ``{"seq": int, "stamp": "hhmmss.ss", "thrust_N": [...],
    "azimuth_deg": [...]}`` with one entry per thruster (docs/hil-and-fmu.md). When no valid
    command arrives for ``watchdog_timeout`` of wall-clock time, the thrusters go to the safe
    state and an alarm event is recorded; the alarm stays latched to the end of the run.
    """

    host: str = Field("127.0.0.1", description="IPv4 address the receiver binds")
    port: int = Field(COMMAND_PORT, ge=1, le=65535, description="UDP port it binds, 1-65535")
    period: float = Field(
        1.0,
        gt=0.0,
        le=60.0,
        description="Command period of the external controller and sample time of the "
        "receiver [s], a whole multiple of dt",
    )
    watchdog_timeout: float = Field(
        2.0,
        gt=0.0,
        le=600.0,
        description="Wall-clock time without a valid command that trips the watchdog [s]; "
        "longer than period",
    )
    startup_timeout: float = Field(
        60.0,
        gt=0.0,
        le=3600.0,
        description="Wall-clock time allowed for the first command [s] (the watchdog is "
        "armed by it)",
    )
    safe_state: Literal["zero-thrust"] = Field(
        "zero-thrust",
        description="Thrusters after a trip: zero-thrust (thrust 0, azimuths held where "
        "they were last commanded)",
    )

    @field_validator("host")
    @classmethod
    def _host(cls, v: str) -> str:
        return _ipv4(v, "hil.commands.host")

    @model_validator(mode="after")
    def _check(self) -> CommandConfig:
        if self.watchdog_timeout <= self.period:
            raise ValueError(
                f"hil.commands.watchdog_timeout = {self.watchdog_timeout} s is not longer than "
                f"the command period hil.commands.period = {self.period} s: the watchdog "
                "would trip between two healthy commands; allowed: watchdog_timeout > period"
            )
        return self


class HilConfig(_Model):
    """Hardware in the loop: the rig's sensors out as NMEA, thruster commands in as JSON."""

    pacing: Literal["lock-step", "real-time", "none"] = Field(
        "lock-step",
        description="lock-step: every command sample waits for the controller's answer to the "
        "latest GGA (deterministic); real-time: simulated time follows the wall clock times "
        "speed; none: as fast as it computes",
    )
    speed: float = Field(
        1.0, gt=0.0, le=1000.0, description="Real-time speed-up (pacing real-time) [-]"
    )
    nmea: NmeaConfig | None = Field(None, description="NMEA 0183 output; null: none")
    commands: CommandConfig | None = Field(
        None, description="External thruster commands; null: posmoor's own control system"
    )

    @model_validator(mode="after")
    def _check(self) -> HilConfig:
        if self.pacing == "lock-step" and (self.commands is None or self.nmea is None):
            raise ValueError(
                "hil.pacing = 'lock-step' pairs each command with the GGA it answers: it "
                "needs both hil.nmea and hil.commands; allowed otherwise: real-time or none"
            )
        if self.pacing == "lock-step" and self.nmea and "gga" not in self.nmea.sentences:
            raise ValueError(
                f"hil.pacing = 'lock-step' pairs commands with GGA time stamps, but "
                f"hil.nmea.sentences = {self.nmea.sentences} has no gga"
            )
        if self.nmea is not None and self.commands is not None:
            same = self.nmea.host == self.commands.host or self.commands.host == "0.0.0.0"
            if same and self.nmea.port == self.commands.port:
                raise ValueError(
                    f"hil.nmea.port = hil.commands.port = {self.nmea.port} on the same host: "
                    "the receiver would read its own NMEA; allowed: two different ports"
                )
        return self
