"""Thruster commands from an external controller (UDP datagrams of JSON) with a watchdog, and
the wall-clock pacing of a hardware-in-the-loop run.

Why UDP/JSON and not OPC UA: a DP/PM controller under test sends one small set-point message
per cycle and must never be blocked by the simulator; UDP is connectionless (a dead peer costs
nothing), loopback latency is tens of microseconds, and any language reads JSON with its
standard library. OPC UA (``asyncua``) adds sessions, a browsable address space and security
policies, which a plant-wide SCADA link needs but a set-point stream does not; its client and
server round trips also make lock-step pacing slower and harder to bound.
"""

from __future__ import annotations

import errno
import json
import math
import select
import socket
import time
import weakref
from collections.abc import Callable

import numpy as np

from posmoor.hil.config import CommandConfig
from posmoor.signals import Bus, Port, Signal

#: Largest datagram read (the UDP payload limit); a longer one is truncated and rejected.
MAX_DATAGRAM = 65507
#: Rejected messages reported one by one as events; later ones are only counted.
MAX_REJECT_EVENTS = 10
#: Wall-clock interval at which a waiting lock-step receiver has the NMEA sentences re-sent. [s]
RESEND_INTERVAL = 0.25


class PortInUseError(ValueError):
    """The command port cannot be bound (another process holds it)."""


def bind_udp(host: str, port: int, field: str = "hil.commands") -> socket.socket:
    """A non-blocking UDP socket bound to ``(host, port)``; a clear error if it is taken."""
    sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    try:
        sock.bind((host, int(port)))
    except OSError as err:
        sock.close()
        if err.errno == errno.EADDRINUSE:
            raise PortInUseError(
                f"{field}.port = {port} on {host} is in use (another process has bound it); "
                "allowed: a free UDP port 1-65535 (stop the other process or choose another)"
            ) from None
        raise PortInUseError(
            f"{field}.host = {host!r}, port = {port}: cannot bind ({err.strerror}); allowed: an "
            "address of this machine (127.0.0.1 by default) and a free port"
        ) from None
    sock.setblocking(False)
    return sock


def parse_command(data: bytes, n: int) -> tuple[dict, str | None]:
    """Decode one command datagram; returns ``(command, None)`` or ``({}, reason)``.

    A command is a JSON object with ``thrust_N`` (n finite numbers [N], negative astern),
    ``azimuth_deg`` (n finite numbers [deg], from the body x-axis towards starboard), optional
    ``seq`` (int) and ``stamp`` (the GGA time field it answers, "hhmmss.ss").
    """
    if len(data) >= MAX_DATAGRAM:
        return {}, f"datagram of {len(data)} bytes or more; allowed: < {MAX_DATAGRAM}"
    try:
        msg = json.loads(data.decode("utf-8"))
    except (UnicodeDecodeError, json.JSONDecodeError) as err:
        return {}, f"not JSON ({str(err)[:60]})"
    if not isinstance(msg, dict):
        return {}, "not a JSON object"
    unknown = set(msg) - {"seq", "stamp", "thrust_N", "azimuth_deg"}
    if unknown:
        return {}, f"unknown keys {sorted(unknown)[:5]}; allowed: seq, stamp, thrust_N, azimuth_deg"
    out: dict = {}
    for key in ("thrust_N", "azimuth_deg"):
        v = msg.get(key)
        if not isinstance(v, list) or len(v) != n:
            return {}, f"{key} must be a list of {n} numbers (one per thruster)"
        if not all(isinstance(a, int | float) and not isinstance(a, bool) for a in v):
            return {}, f"{key} must hold numbers only"
        arr = np.asarray(v, dtype=float)
        if not np.all(np.isfinite(arr)):
            return {}, f"{key} holds a non-finite value"
        out[key] = arr
    stamp = msg.get("stamp")
    if stamp is not None and not isinstance(stamp, str):
        return {}, "stamp must be a string (the GGA time field)"
    out["stamp"] = stamp
    out["seq"] = msg.get("seq")
    return out, None


class CommandReceiver:
    """Discrete block: the external controller's thruster commands, behind a watchdog.

    Writes ``thrust_cmd`` [N] and ``alpha_cmd`` [rad] (read by the thruster bank, in place of
    posmoor's allocation), ``hil_watchdog`` (0 healthy, 1 tripped) and ``hil_command_age``
    (wall-clock age of the last valid command [s]).

    In lock-step each update waits (at most ``watchdog_timeout`` of wall-clock time; the first
    one ``startup_timeout``) for the command whose ``stamp`` is the GGA time of the latest fix
    (``nmea_fix_time``); older commands are dropped. In the other pacings it takes the latest
    command that has arrived. A timeout trips the watchdog: the thrusters go to the safe state
    (zero thrust, azimuths held), an alarm event is recorded, and the receiver stops waiting.

    Parameters
    ----------
    cfg : CommandConfig
    n_thrusters : int
    alpha0 : (n,) array
        Azimuths before the first command (the installed angles). [rad]
    lock_step : bool
    stamp_of : callable, optional
        Simulated time [s] -> the GGA time field (lock-step).
    resend : callable, optional
        Re-sends the latest NMEA sentences; called every ``RESEND_INTERVAL`` while a
        lock-step update waits (a controller that was not listening yet, a lost datagram).
    """

    name = "hil_commands"

    def __init__(
        self,
        cfg: CommandConfig,
        n_thrusters: int,
        alpha0: np.ndarray,
        lock_step: bool = False,
        stamp_of: Callable[[float], str] | None = None,
        resend: Callable[[], None] | None = None,
    ):
        self.cfg = cfg
        self.sample_time = float(cfg.period)
        self.n = int(n_thrusters)
        self.alpha0 = np.asarray(alpha0, dtype=float).copy()
        self.lock_step = bool(lock_step)
        self.stamp_of = stamp_of
        self.resend = resend
        self.sock = bind_udp(cfg.host, cfg.port)
        self._fin = weakref.finalize(self, self.sock.close)
        r = self.n
        self.inputs = {}
        if lock_step:
            self.inputs["nmea_fix_time"] = Port((), "s")
        self.outputs = {
            "thrust_cmd": Signal((r,), ("thruster",), "N", "external thrust command"),
            "alpha_cmd": Signal((r,), ("thruster",), "rad", "external azimuth command"),
            "hil_watchdog": Signal((), (), "1", "HIL command watchdog (0 healthy, 1 tripped)"),
            "hil_command_age": Signal(
                (), (), "s", "wall-clock age of the last valid external command"
            ),
        }

    @property
    def address(self) -> tuple[str, int]:
        """The bound (host, port)."""
        host, port = self.sock.getsockname()
        return str(host), int(port)

    def reset(self, t0: float, bus: Bus) -> None:
        self.thrust = np.zeros(self.n)
        self.alpha = self.alpha0.copy()
        self.tripped = False
        self.last_wall: float | None = None  # wall time of the last valid command
        self.wall0 = time.monotonic()
        self.rejected = 0
        self.received = 0
        self._write(bus)

    def _write(self, bus: Bus) -> None:
        bus["thrust_cmd"] = 0.0 if self.tripped else self.thrust
        bus["alpha_cmd"] = self.alpha
        bus["hil_watchdog"] = 1.0 if self.tripped else 0.0
        age = math.nan if self.last_wall is None else time.monotonic() - self.last_wall
        bus["hil_command_age"] = age

    def _take(self, data: bytes, t: float, bus: Bus) -> dict | None:
        cmd, why = parse_command(data, self.n)
        if why is not None:
            self.rejected += 1
            if self.rejected <= MAX_REJECT_EVENTS:
                bus.events.append((t, f"hil command rejected: {why}"))
            return None
        return cmd

    def _accept(self, cmd: dict) -> None:
        self.thrust = cmd["thrust_N"]
        self.alpha = np.deg2rad(cmd["azimuth_deg"])
        self.last_wall = time.monotonic()
        self.received += 1

    def _drain(self, t: float, bus: Bus) -> list[dict]:
        out: list[dict] = []
        while True:
            try:
                data = self.sock.recv(MAX_DATAGRAM + 1)
            except (BlockingIOError, InterruptedError):
                return out
            except OSError:  # e.g. ECONNREFUSED reported on a UDP socket: nothing to read
                continue
            cmd = self._take(data, t, bus)
            if cmd is not None:
                out.append(cmd)

    def _trip(self, t: float, bus: Bus, waited: float) -> None:
        self.tripped = True
        what = "no first command" if self.last_wall is None else "no thruster command"
        bus.events.append(
            (
                t,
                f"ALARM hil watchdog tripped: {what} for {waited:.2f} s (wall clock; timeout "
                f"{self._timeout():.2f} s); thrusters set to the safe state "
                f"({self.cfg.safe_state}: thrust 0, azimuths held)",
            )
        )

    def _timeout(self) -> float:
        return self.cfg.startup_timeout if self.last_wall is None else self.cfg.watchdog_timeout

    def update(self, t: float, bus: Bus) -> None:
        if self.tripped:  # latched: the safe state holds to the end of the run
            self._drain(t, bus)
            self._write(bus)
            return
        if self.lock_step:
            self._lock_step(t, bus)
        else:
            cmds = self._drain(t, bus)
            if cmds:
                self._accept(cmds[-1])
            ref = self.wall0 if self.last_wall is None else self.last_wall
            waited = time.monotonic() - ref
            if waited > self._timeout():
                self._trip(t, bus, waited)
        self._write(bus)

    def _lock_step(self, t: float, bus: Bus) -> None:
        assert self.stamp_of is not None  # lock-step is built with the emitter's clock
        want = self.stamp_of(float(bus["nmea_fix_time"]))
        t_start = time.monotonic()
        deadline = t_start + self._timeout()
        while True:
            for cmd in self._drain(t, bus):
                if cmd["stamp"] == want:
                    self._accept(cmd)
                    return
            now = time.monotonic()
            left = deadline - now
            if left <= 0:
                self._trip(t, bus, now - t_start)
                return
            if not select.select([self.sock], [], [], min(left, RESEND_INTERVAL))[0]:
                if self.resend is not None:
                    self.resend()

    def close(self) -> None:
        self._fin()


class Pacer:
    """Discrete block without signals: holds simulated time to the wall clock times ``speed``.

    At each update it sleeps until ``wall0 + t / speed`` (``wall0``: the wall clock at its first
    update); when the simulation falls more than one sample behind, it re-bases the wall clock
    there (no burst to catch up), records one event saying so (the machine cannot hold the
    pace), and ``max_lag`` keeps the largest lag [s].
    """

    name = "hil_pacer"

    def __init__(self, sample_time: float, speed: float):
        self.sample_time = float(sample_time)
        self.speed = float(speed)
        self.inputs: dict = {}
        self.outputs: dict = {}

    def reset(self, t0: float, bus: Bus) -> None:
        self.wall0: float | None = None  # set by the first update: after the kernel compiles
        self.late_reported = False
        self.max_lag = 0.0

    def update(self, t: float, bus: Bus) -> None:
        if self.wall0 is None:
            self.wall0 = time.monotonic() - t / self.speed
        lag = (time.monotonic() - self.wall0) - t / self.speed
        if lag < 0:
            time.sleep(-lag)
            return
        self.max_lag = max(self.max_lag, lag)
        if lag > self.sample_time:
            # soft real time: re-base on the wall clock instead of racing to catch up, so that
            # a stall does not turn into a burst of messages to the equipment under test
            self.wall0 += lag
            if not self.late_reported:
                self.late_reported = True
                bus.events.append(
                    (t, f"hil pacing: simulation {lag:.2f} s behind the wall clock at speed "
                        f"{self.speed:g}x (the machine cannot hold this speed; re-based)"),
                )  # fmt: skip
