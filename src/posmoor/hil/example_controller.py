"""An example external DP/PM controller for posmoor's HIL interface (a separate process).

It listens to the NMEA 0183 stream (GGA position, HDT heading), turns latitude and longitude
back into the NED offset about the datum, filters position and velocity with an alpha-beta
tracker, runs a horizontal PID (surge, sway, yaw) towards the setpoint, allocates the demand
to the rig's azimuth thrusters by the pseudo-inverse of the extended thrust configuration
(Fossen 2021 section 11.2.3: each azimuth as a free x and a y force) and sends one JSON command
per GGA, echoing the GGA time so that a lock-step run pairs them. Run::

    python -m posmoor.hil.example_controller --datum-lat 61.0 --datum-lon 2.0

It is an example of the wire protocol (docs/hil-and-fmu.md), not posmoor's control system.
"""

from __future__ import annotations

import argparse
import json
import math
import select
import socket
import sys

import numpy as np

from posmoor.hil.config import COMMAND_PORT, NMEA_PORT
from posmoor.hil.nmea import geodetic_to_ned
from posmoor.thrusters.config import ThrustersConfig, resolve_thrusters
from posmoor.vessel.io import load_vessel


def _nmea_fields(text: str) -> tuple[str, list[str]] | None:
    """(sentence id, fields) of a sentence whose checksum is right, else None."""
    text = text.strip()
    if not text.startswith("$") or "*" not in text:
        return None
    body, cs = text[1:].rsplit("*", 1)
    x = 0
    for c in body:
        x ^= ord(c)
    if f"{x:02X}" != cs.upper():
        return None
    parts = body.split(",")
    return parts[0], parts[1:]


def _latlon(f: list[str]) -> tuple[float, float, float] | None:
    """Latitude, longitude [deg] and altitude [m] of GGA fields, None without a fix."""
    if len(f) < 9 or f[5] in ("", "0") or not f[1] or not f[3]:
        return None
    lat = int(f[1][:2]) + float(f[1][2:]) / 60.0
    lon = int(f[3][:3]) + float(f[3][3:]) / 60.0
    lat = -lat if f[2] == "S" else lat
    lon = -lon if f[4] == "W" else lon
    return lat, lon, float(f[8] or 0.0)


class Allocator:
    """Minimum-norm allocation of [X, Y, N] to azimuth thrusters (extended configuration)."""

    def __init__(self, positions: np.ndarray, max_thrust: np.ndarray):
        cols = []
        for lx, ly in positions[:, :2]:
            cols += [[1.0, 0.0, -ly], [0.0, 1.0, lx]]
        self.B_pinv = np.linalg.pinv(np.array(cols).T)  # (2r, 3)
        self.max_thrust = max_thrust
        self.azimuth = np.zeros(len(positions))

    def __call__(self, tau3: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        f = (self.B_pinv @ tau3).reshape(-1, 2)
        thrust = np.hypot(f[:, 0], f[:, 1])
        moving = thrust > 1e-3 * self.max_thrust
        self.azimuth[moving] = np.arctan2(f[moving, 1], f[moving, 0])
        scale = min(1.0, float(np.min(self.max_thrust / np.maximum(thrust, 1e-9))))
        return thrust * scale, self.azimuth.copy()  # saturate by scaling: keeps the direction


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m posmoor.hil.example_controller")
    ap.add_argument("--datum-lat", type=float, required=True, help="[deg] hil.nmea.datum_lat_deg")
    ap.add_argument("--datum-lon", type=float, required=True, help="[deg] hil.nmea.datum_lon_deg")
    ap.add_argument("--datum-height", type=float, default=0.0, help="[m]")
    ap.add_argument("--nmea-host", default="127.0.0.1")
    ap.add_argument("--nmea-port", type=int, default=NMEA_PORT)
    ap.add_argument("--command-host", default="127.0.0.1")
    ap.add_argument("--command-port", type=int, default=COMMAND_PORT)
    ap.add_argument("--vessel", default="cyberrig1", help="built-in vessel or vessel YAML")
    ap.add_argument("--setpoint", type=float, nargs=3, default=[0.0, 0.0, 0.0],
                    metavar=("X", "Y", "PSI_DEG"), help="[m, m, deg] NED setpoint")  # fmt: skip
    ap.add_argument("--period", type=float, nargs=3, default=[100.0, 100.0, 90.0],
                    help="closed-loop periods of surge, sway, yaw [s]")  # fmt: skip
    ap.add_argument("--damping", type=float, default=0.8, help="damping ratio [-]")
    args = ap.parse_args(argv)

    vessel = load_vessel(args.vessel)
    th = resolve_thrusters(ThrustersConfig.model_validate({}), vessel)
    pos = np.array([t.position for t in th])
    fmax = np.array([t.max_thrust or t.bollard_thrust_forward for t in th])
    alloc = Allocator(pos, fmax)
    m = np.diag(vessel.M_RB + vessel.M_A)[[0, 1, 5]]
    w = 2 * np.pi / np.asarray(args.period)
    kp, kd, ki = m * w**2, 2 * args.damping * m * w, m * w**3 / 10.0  # pole placement
    sp = np.array([args.setpoint[0], args.setpoint[1], math.radians(args.setpoint[2])])

    rx = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    rx.bind((args.nmea_host, args.nmea_port))
    tx = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    dest = (args.command_host, args.command_port)
    est = None  # alpha-beta tracker state: [x, y, psi], [u_n, v_e, r]
    vel = np.zeros(3)
    integ = np.zeros(3)
    psi = 0.0
    t_last: float | None = None
    seq = 0
    last_stamp, last_msg = None, None
    print("example controller ready", flush=True)
    while True:
        data = rx.recv(65535).decode("ascii", "replace")
        parsed = _nmea_fields(data)
        if parsed is None:
            continue
        sid, f = parsed
        if sid.endswith("HDT") and f and f[0]:
            psi = math.radians(float(f[0]))
            continue
        if not sid.endswith("GGA") or not f or not f[0]:
            continue
        # the rest of this burst (HDT, PASHR) follows at once: take its heading first
        while select.select([rx], [], [], 0.005)[0]:
            p2 = _nmea_fields(rx.recv(65535).decode("ascii", "replace"))
            if p2 and p2[0].endswith("HDT") and p2[1] and p2[1][0]:
                psi = math.radians(float(p2[1][0]))
        stamp = f[0]
        if stamp == last_stamp and last_msg is not None:  # a re-sent GGA: answer it again
            tx.sendto(last_msg, dest)
            continue
        last_stamp = stamp
        t = int(stamp[:2]) * 3600 + int(stamp[2:4]) * 60 + float(stamp[4:])
        fix = _latlon(f)
        if fix is not None:
            n, e, _ = geodetic_to_ned(*fix, args.datum_lat, args.datum_lon, args.datum_height)
            z = np.array([n, e, psi])
            if est is None:
                est = z.copy()
            else:
                h = max(t - t_last, 1e-3) if t_last is not None else 1.0
                pred = est + h * vel
                r = z - pred
                r[2] = math.remainder(r[2], 2 * math.pi)
                est = pred + 0.3 * r  # alpha-beta gains (alpha 0.3, beta 0.03)
                vel = vel + 0.03 / h * r
                integ += h * np.clip(sp - est, -20.0, 20.0)
            t_last = t
        if est is None:
            thrust, az = np.zeros(len(th)), alloc.azimuth.copy()
        else:
            e_n = sp - est
            e_n[2] = math.remainder(e_n[2], 2 * math.pi)
            tau_n = kp * e_n - kd * vel + ki * integ  # NED forces and yaw moment
            c, s = math.cos(est[2]), math.sin(est[2])
            tau_b = np.array([c * tau_n[0] + s * tau_n[1], -s * tau_n[0] + c * tau_n[1], tau_n[2]])
            thrust, az = alloc(tau_b)
        seq += 1
        msg = {"seq": seq, "stamp": stamp, "thrust_N": thrust.tolist(),
               "azimuth_deg": np.degrees(az).tolist()}  # fmt: skip
        last_msg = json.dumps(msg).encode()
        tx.sendto(last_msg, dest)


if __name__ == "__main__":
    sys.exit(main())
