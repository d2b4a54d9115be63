"""Shared helpers of the HIL tests: a short thesis-study scenario with a ``hil`` section."""

from __future__ import annotations

import socket

import yaml

from posmoor.scenario.loader import builtin_text, scenario_from_dict

DATUM = (61.0, 2.0)  # [deg] a North Sea datum (lat, lon)


def free_port() -> int:
    """A UDP port nobody holds now (the OS picks it)."""
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def hil_scenario(hil: dict, duration: float = 20.0, **top):
    """thesis-study, shortened, with the given ``hil`` section (and top-level overrides)."""
    d = yaml.safe_load(builtin_text("thesis-study"))
    d["duration"] = duration
    d["hil"] = hil
    for k, v in top.items():
        d[k] = v
    return scenario_from_dict(d)


def udp_listener() -> tuple[socket.socket, int]:
    """A bound, non-blocking UDP socket on a free port, and the port."""
    s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    s.bind(("127.0.0.1", 0))
    s.setblocking(False)
    s.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 1 << 22)
    return s, s.getsockname()[1]


def drain(sock) -> list[str]:
    """Every datagram waiting on ``sock``, decoded."""
    out = []
    while True:
        try:
            out.append(sock.recv(70000).decode("ascii"))
        except BlockingIOError:
            return out
