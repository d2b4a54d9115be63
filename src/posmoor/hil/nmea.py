"""NMEA 0183 sentences of the position reference (GGA, HDT, $PASHR) and their UDP emitter.

The sentences follow NMEA 0183 v4.11 (GGA, HDT) and the ``$PASHR`` attitude sentence of
Applanix POS MV / Trimble receivers in its Tait-Bryan form (docs/hil-and-fmu.md). Positions
go from the rig's NED offset about a WGS 84 datum to latitude and longitude through the local
tangent plane (``pymap3d.ned2geodetic``: NED -> ECEF -> geodetic, exact, not flat-earth).
"""

from __future__ import annotations

import math
import socket
import weakref
from collections.abc import Callable
from datetime import datetime, timedelta
from functools import reduce

import numpy as np
import pymap3d

from posmoor.hil.config import NmeaConfig
from posmoor.signals import U_POS6, Bus, Port, Signal

#: Talker IDs: GP for the DGNSS (GGA), HE for a north-seeking gyrocompass (HDT).
TALKER_GNSS, TALKER_GYRO = "GP", "HE"
#: GGA fix quality of a DGNSS fix (2) and of no fix (0).
FIX_DGNSS, FIX_NONE = 2, 0
#: Satellites in use and HDOP written in a GGA with a fix (the sensor model has no geometry).
SATELLITES, HDOP = 12, 0.8


def checksum(body: str) -> str:
    """NMEA 0183 checksum: XOR of every character between ``$`` and ``*``, two hex digits."""
    return f"{reduce(lambda a, c: a ^ ord(c), body, 0):02X}"


def sentence(body: str) -> str:
    """``$body*hh`` with its checksum and the CR LF terminator (NMEA 0183 section 5.3)."""
    return f"${body}*{checksum(body)}\r\n"


def _utc_field(when: datetime, decimals: int) -> str:
    s = when.hour * 3600 + when.minute * 60 + when.second + when.microsecond * 1e-6
    s = round(s, decimals) % 86400.0
    h, rem = divmod(s, 3600.0)
    m, sec = divmod(rem, 60.0)
    width = 3 + decimals if decimals else 2
    return f"{int(h):02d}{int(m):02d}{sec:0{width}.{decimals}f}"


def _angle_field(value_deg: float, deg_digits: int, hemis: str) -> tuple[str, str]:
    """ddmm.mmmmmmm (deg_digits 2) / dddmm.mmmmmmm (3) and the hemisphere letter."""
    minutes = round(abs(value_deg) * 60.0, 7)  # round once, so 59.99999999' never prints 60'
    d, m = divmod(minutes, 60.0)
    return f"{int(d):0{deg_digits}d}{m:010.7f}", hemis[0] if value_deg >= 0 else hemis[1]


def gga(when: datetime, lat_deg: float, lon_deg: float, alt: float, quality: int) -> str:
    """``$GPGGA``: UTC time, latitude, longitude, fix quality, satellites, HDOP, altitude.

    A sentence without a fix (``quality`` 0 or a NaN position) keeps the time and leaves the
    position fields empty, as a receiver does while it has no fix.

    Parameters
    ----------
    when : datetime
        UTC time of the fix.
    lat_deg, lon_deg : float
        WGS 84 latitude and longitude. [deg]
    alt : float
        Antenna height above mean sea level (the geoid separation is written as 0). [m]
    quality : int
        GGA fix quality (0 no fix, 2 DGNSS).
    """
    t = _utc_field(when, 2)
    if quality == FIX_NONE or not all(map(math.isfinite, (lat_deg, lon_deg, alt))):
        return sentence(f"{TALKER_GNSS}GGA,{t},,,,,0,00,,,M,,M,,")
    lat, ns = _angle_field(lat_deg, 2, "NS")
    lon, ew = _angle_field(lon_deg, 3, "EW")
    return sentence(
        f"{TALKER_GNSS}GGA,{t},{lat},{ns},{lon},{ew},{quality},{SATELLITES:02d},{HDOP:.1f},"
        f"{alt:.3f},M,0.0,M,,"
    )


def hdt(heading_deg: float) -> str:
    """``$HEHDT``: true heading [deg] in 0..360 (empty while the sensor has no output)."""
    if not math.isfinite(heading_deg):
        return sentence(f"{TALKER_GYRO}HDT,,T")
    return sentence(f"{TALKER_GYRO}HDT,{heading_deg % 360.0:.3f},T")


def pashr(
    when: datetime, heading_deg: float, roll_deg: float, pitch_deg: float, heave: float
) -> str:
    """``$PASHR`` attitude (Applanix POS MV / Trimble, Tait-Bryan angles).

    Fields: UTC time hhmmss.sss, true heading [deg], ``T``, roll [deg] (positive starboard
    down), pitch [deg] (positive bow up), heave [m] (positive up), roll / pitch / heading
    accuracy [deg], aiding flag (1 GNSS aided, 0 none) and IMU status (1 good, 0 out). Roll and
    pitch are posmoor's ``phi`` and ``theta`` (zyx Euler angles), heave is ``-z``.
    """
    t = _utc_field(when, 3)
    vals = (heading_deg, roll_deg, pitch_deg, heave)
    if not all(map(math.isfinite, vals)):
        return sentence(f"PASHR,{t},,T,,,,,,,0,0")
    return sentence(
        f"PASHR,{t},{heading_deg % 360.0:.2f},T,{roll_deg:.3f},{pitch_deg:.3f},{heave:.3f},"
        "0.020,0.020,0.020,1,1"
    )


def ned_to_geodetic(
    north: float, east: float, down: float, lat0_deg: float, lon0_deg: float, h0: float
) -> tuple[float, float, float]:
    """Latitude [deg], longitude [deg] and ellipsoidal height [m] of a NED offset [m] about a
    WGS 84 datum (local tangent plane, exact through ECEF; pymap3d)."""
    lat, lon, h = pymap3d.ned2geodetic(north, east, down, lat0_deg, lon0_deg, h0)
    return float(lat), float(lon), float(h)


def geodetic_to_ned(
    lat_deg: float, lon_deg: float, h: float, lat0_deg: float, lon0_deg: float, h0: float
) -> tuple[float, float, float]:
    """The inverse of :func:`ned_to_geodetic`: NED offset [m] of a WGS 84 point."""
    n, e, d = pymap3d.geodetic2ned(lat_deg, lon_deg, h, lat0_deg, lon0_deg, h0)
    return float(n), float(e), float(d)


def stamp_of(when: datetime) -> str:
    """The GGA time field of ``when`` (what a lock-step controller echoes as ``stamp``)."""
    return _utc_field(when, 2)


class UdpSender:
    """One UDP socket sending datagrams to ``(host, port)``; closed with its owner."""

    def __init__(self, host: str, port: int):
        self.addr = (host, int(port))
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self._fin = weakref.finalize(self, self.sock.close)
        self.sent = 0

    def send(self, text: str) -> None:
        try:
            self.sock.sendto(text.encode("ascii"), self.addr)
        except OSError:
            # UDP has no receiver to wait for: a listener that is not there (ECONNREFUSED from
            # an earlier datagram on loopback) must not stop the simulation
            return
        self.sent += 1

    def close(self) -> None:
        self._fin()


class NmeaEmitter:
    """Discrete block: emits GGA, HDT and ``$PASHR`` built from ``y_position`` over UDP.

    It runs at ``interval`` (a multiple of the position sensor's sample time), so the
    sentences carry the sensor's rate, noise, drift and faults (a dropout gives sentences
    without a fix; a freeze repeats the held values); the time stamps are the measurement
    times ``t - latency``. It writes ``nmea_fix_time`` (simulated time of the last fix
    emitted [s]), which the command receiver reads in lock-step.

    Parameters
    ----------
    cfg : NmeaConfig
    sample_time : float
        Emission interval. [s]
    latency : float
        The position sensor's latency (latency_samples times its sample time). [s]
    sink : callable, optional
        Called with every sentence (tests, logs); default: the UDP sender.
    """

    name = "nmea_output"

    def __init__(
        self,
        cfg: NmeaConfig,
        sample_time: float,
        latency: float = 0.0,
        sink: Callable[[str], None] | None = None,
    ):
        self.cfg = cfg
        self.sample_time = float(sample_time)
        self.latency = float(latency)
        self.udp = UdpSender(cfg.host, cfg.port)
        self.sink = sink
        self.inputs = {"y_position": Port((6,), U_POS6)}
        self.outputs = {
            "nmea_fix_time": Signal(
                (), (), "s", "simulated time of the last fix sent as NMEA", record=False
            )
        }

    def utc(self, t: float) -> datetime:
        """UTC time of simulated time ``t`` [s]."""
        return self.cfg.start_utc + timedelta(seconds=t)

    def sentences_at(self, t: float, y: np.ndarray) -> list[str]:
        """The sentences of the measurement ``y`` (6,) [m, rad] emitted at ``t`` [s]."""
        c = self.cfg
        when = self.utc(t - self.latency)
        x, yy, z, phi, theta, psi = (float(v) for v in y)
        out = []
        for kind in c.sentences:
            if kind == "gga":
                fix = all(map(math.isfinite, (x, yy)))
                if fix:
                    lat, lon, h = ned_to_geodetic(
                        x, yy, z if math.isfinite(z) else 0.0, c.datum_lat_deg,
                        c.datum_lon_deg, c.datum_height,
                    )  # fmt: skip
                    out.append(gga(when, lat, lon, h, FIX_DGNSS))
                else:
                    out.append(gga(when, math.nan, math.nan, math.nan, FIX_NONE))
            elif kind == "hdt":
                out.append(hdt(math.degrees(psi)))
            else:
                out.append(
                    pashr(when, math.degrees(psi), math.degrees(phi), math.degrees(theta), -z)
                )
        return out

    def reset(self, t0: float, bus: Bus) -> None:
        self.last: list[str] = []
        bus["nmea_fix_time"] = np.nan

    def update(self, t: float, bus: Bus) -> None:
        self.last = self.sentences_at(t, bus["y_position"])
        for s in self.last:
            self.udp.send(s)
            if self.sink is not None:
                self.sink(s)
        bus["nmea_fix_time"] = t - self.latency

    def resend(self) -> None:
        """Send the latest sentences again (identical, same time stamps): a lock-step receiver
        waiting for a controller that missed them (not yet listening, or a lost datagram)."""
        for s in self.last:
            self.udp.send(s)

    def close(self) -> None:
        self.udp.close()
