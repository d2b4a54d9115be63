"""Safe by default (issue 16 item 2): token on every request, bounded messages, commands
validated server-side, and the simulation goes on after every refusal."""

from __future__ import annotations

import json
import socket
import time
import urllib.error
import urllib.request

import pytest
from websockets.exceptions import ConnectionClosed, InvalidStatus
from websockets.sync.client import connect

from posmoor.console.server import ConsoleConfigError, bind_socket, resolve_token

from .conftest import TOKEN


def _get(url: str, headers=None) -> tuple[int, bytes]:
    req = urllib.request.Request(url, headers=headers or {})
    try:
        with urllib.request.urlopen(req, timeout=10) as r:
            return r.status, r.read()
    except urllib.error.HTTPError as e:
        return e.code, e.read()


def _ws(live, token=TOKEN):
    q = f"?token={token}" if token is not None else ""
    return connect(f"ws://127.0.0.1:{live.server.port}/ws{q}", max_size=None, open_timeout=10)


def _reply(ws, timeout=10.0) -> dict:
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        msg = json.loads(ws.recv(timeout=timeout))
        if msg["type"] == "reply":
            return msg
    raise AssertionError("no reply")


def test_non_loopback_without_token_refused_at_start():
    with pytest.raises(ConsoleConfigError, match="needs a token"):
        resolve_token("0.0.0.0", None)
    with pytest.raises(ConsoleConfigError, match="at least 16"):
        resolve_token("0.0.0.0", "short")
    assert len(resolve_token("0.0.0.0", "auto")) >= 16  # generated
    assert resolve_token("127.0.0.1", None) is None


def test_port_in_use_is_a_clear_error():
    s = bind_socket("127.0.0.1", 0)
    port = s.getsockname()[1]
    try:
        with pytest.raises(ConsoleConfigError, match=f"127.0.0.1:{port}.*in use"):
            bind_socket("127.0.0.1", port)
    finally:
        s.close()


def test_http_without_or_with_wrong_token_is_401(live):
    for path in ("/", "/api/state", "/static/console.js"):
        assert _get(live.url + path)[0] == 401
        assert _get(live.url + path + "?token=wrong-token-0123456789")[0] == 401
        assert _get(live.url + path, {"Authorization": "Bearer nope"})[0] == 401
    code, body = _get(live.url + "/api/state?token=" + TOKEN)
    assert code == 200 and json.loads(body)["t"] > 0
    code, _ = _get(live.url + "/", {"Authorization": f"Bearer {TOKEN}"})
    assert code == 200


def test_websocket_without_or_with_wrong_token_is_closed(live):
    for tok in (None, "wrong-token-0123456789"):
        with pytest.raises(InvalidStatus):  # the handshake is refused (403, no upgrade)
            with _ws(live, tok) as ws:
                ws.recv(timeout=5)


def test_websocket_from_another_origin_is_refused(live):
    with pytest.raises(InvalidStatus):
        with connect(
            f"ws://127.0.0.1:{live.server.port}/ws?token={TOKEN}",
            origin="http://evil.example",
            open_timeout=10,
        ) as ws:
            ws.recv(timeout=5)


def test_bad_commands_rejected_and_the_simulation_goes_on(live):
    with _ws(live) as ws:
        first = json.loads(ws.recv(timeout=10))
        assert first["type"] == "info" and first["limits"]["n_lines"] == 8
        t0 = live.session.snapshot()["t"]
        ws.send(json.dumps({"type": "setpoint", "north": 500, "east": 0, "heading_deg": 0}))
        r = _reply(ws)
        assert not r["ok"] and "allowed: within" in r["error"]
        ws.send(json.dumps({"type": "rm -rf"}))
        r = _reply(ws)
        assert not r["ok"] and "unknown command" in r["error"]
        ws.send("not json at all")
        assert "not JSON" in _reply(ws)["error"]
        ws.send(b"\xff\xfe\x00 binary garbage")
        assert "not JSON" in _reply(ws)["error"]
        ws.send(json.dumps({"type": "setpoint", "north": 2, "east": 1, "heading_deg": 3}))
        assert _reply(ws)["ok"]
    live.wait_t(t0 + 1.0)  # the run goes on
    assert live.session.simulation.bus["eta_r"][0] == pytest.approx(2.0)


def test_100_mb_message_rejected_and_the_simulation_goes_on(live):
    t0 = live.session.snapshot()["t"]
    with _ws(live) as ws, pytest.raises(ConnectionClosed) as e:
        ws.recv(timeout=10)
        ws.send("x" * (100 * 2**20))
        for _ in range(100):
            ws.recv(timeout=10)
    assert e.value.rcvd is None or e.value.rcvd.code in (1009, 1006, 1011)
    live.wait_t(t0 + 1.0)
    assert not live.session.done.is_set()
    with _ws(live) as ws2:  # the server still serves
        assert json.loads(ws2.recv(timeout=10))["type"] == "info"


def test_rate_limit_refuses_floods(live):
    with _ws(live) as ws:
        ws.recv(timeout=10)
        for _ in range(120):
            ws.send(json.dumps({"type": "ack"}))
        errors = []
        end = time.monotonic() + 10
        n = 0
        while n < 120 and time.monotonic() < end:
            m = json.loads(ws.recv(timeout=10))
            if m["type"] == "reply":
                n += 1
                if not m["ok"]:
                    errors.append(m["error"])
        assert any("rate limit" in e for e in errors)


def test_free_port_zero(live):
    assert live.server.port > 0
    with socket.create_connection(("127.0.0.1", live.server.port), timeout=5):
        pass
