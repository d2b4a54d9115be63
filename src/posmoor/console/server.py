"""The console's web server: the operator page and its WebSocket (FastAPI on uvicorn).

Why this stack: FastAPI/Starlette and uvicorn are maintained, already posmoor's optional
web dependencies, serve static files and WebSockets from one process, and let the session
run the engine in the main thread while the server runs in a thread. The page draws with
hand-written canvas code served from the package (``static/console.js``): a plan view and
five strip charts need lines, circles and polygons only, so a plotting library (and its
licence and size) would add nothing, and nothing is fetched from the internet at run time.

Safety (issue 16 item 2): the server binds to the loopback address unless told otherwise;
any other address needs a token, which is then checked (in constant time) on every HTTP
request and WebSocket handshake (``?token=``, ``Authorization: Bearer``, or the
HttpOnly same-site cookie the page gets with ``GET /?token=``); a WebSocket
from a page of another origin is refused; messages are bounded in size (the server's
``ws_max_size`` and :data:`~posmoor.console.commands.MAX_MESSAGE_BYTES`) and rate
(:class:`RateLimit`); a malformed or refused command gets an error reply and the run goes on.
"""

from __future__ import annotations

import asyncio
import hmac
import ipaddress
import json
import secrets
import socket
import threading
import time
from importlib import resources
from typing import TYPE_CHECKING

from fastapi import FastAPI, WebSocket, WebSocketDisconnect
from fastapi.responses import JSONResponse, Response

from posmoor.console.commands import MAX_MESSAGE_BYTES, CommandError

if TYPE_CHECKING:
    from posmoor.console.session import ConsoleSession

#: Largest WebSocket frame the server reads; a larger one closes the connection (1009).
WS_MAX_SIZE = 4 * MAX_MESSAGE_BYTES
#: Cookie through which the page's own requests (style sheet, script) carry the token
COOKIE = "posmoor_token"
#: Snapshot rate sent to a page. [1/s]
SEND_RATE = 10.0


class ConsoleConfigError(ValueError):
    """A console that must not start (address without token, port in use)."""


def is_loopback(host: str) -> bool:
    """True for a loopback address or ``localhost``."""
    if host == "localhost":
        return True
    try:
        return ipaddress.ip_address(host).is_loopback
    except ValueError:
        return False


def resolve_token(host: str, token: str | None) -> str | None:
    """The token the server will check (None: loopback without token).

    ``token = "auto"`` generates one (to be printed). A non-loopback ``host`` without a
    token is refused.

    Raises
    ------
    ConsoleConfigError
    """
    if token is not None and token != "auto" and len(token) < 16:
        raise ConsoleConfigError(
            f"token of {len(token)} characters; allowed: at least 16 (or 'auto' to generate one)"
        )
    if token == "auto":
        return secrets.token_urlsafe(24)
    if token is None and not is_loopback(host):
        raise ConsoleConfigError(
            f"host = {host!r} is not a loopback address: serving it needs a token "
            "(--token auto generates and prints one, or --token VALUE); "
            "without a token the console only binds to 127.0.0.1"
        )
    return token


def bind_socket(host: str, port: int) -> socket.socket:
    """A listening socket on (host, port), or a clear error when the port is taken.

    Raises
    ------
    ConsoleConfigError
    """
    family = socket.AF_INET6 if ":" in host else socket.AF_INET
    sock = socket.socket(family, socket.SOCK_STREAM)
    try:
        sock.bind((host, port))
    except OSError as err:
        sock.close()
        raise ConsoleConfigError(
            f"cannot serve on {host}:{port} ({err.strerror or err}): the port is in use or "
            "the address is not this machine's; choose another with --port (0: any free port)"
        ) from None
    sock.listen(16)
    sock.set_inheritable(True)
    return sock


class RateLimit:
    """Token bucket: ``rate`` messages per second on average, bursts up to ``burst``."""

    def __init__(self, rate: float = 20.0, burst: float = 40.0):
        self.rate, self.burst = float(rate), float(burst)
        self.tokens = self.burst
        self.t = time.monotonic()

    def allow(self) -> bool:
        now = time.monotonic()
        self.tokens = min(self.burst, self.tokens + (now - self.t) * self.rate)
        self.t = now
        if self.tokens >= 1.0:
            self.tokens -= 1.0
            return True
        return False


def _token_of(scope) -> str | None:
    from urllib.parse import parse_qs

    q = parse_qs(scope.get("query_string", b"").decode("latin-1"))
    if "token" in q:
        return q["token"][0]
    for k, v in scope.get("headers", []):
        if k == b"authorization":
            val = v.decode("latin-1")
            if val.lower().startswith("bearer "):
                return val[7:].strip()
    for k, v in scope.get("headers", []):  # the page's own requests (set by GET /)
        if k == b"cookie":
            for part in v.decode("latin-1").split(";"):
                name, _, val = part.strip().partition("=")
                if name == COOKIE:
                    return val
    return None


class TokenGuard:
    """ASGI middleware: every HTTP request and WebSocket handshake must carry the token."""

    def __init__(self, app, token: str | None):
        self.app, self.token = app, token

    async def __call__(self, scope, receive, send):
        if scope["type"] in ("http", "websocket") and self.token is not None:
            given = _token_of(scope) or ""
            if not hmac.compare_digest(given.encode(), self.token.encode()):
                if scope["type"] == "http":
                    body = b'{"error": "missing or wrong token"}'
                    await send(
                        {
                            "type": "http.response.start",
                            "status": 401,
                            "headers": [
                                (b"content-type", b"application/json"),
                                (b"www-authenticate", b"Bearer"),
                            ],
                        }
                    )
                    await send({"type": "http.response.body", "body": body})
                else:
                    await send({"type": "websocket.close", "code": 1008})
                return
        await self.app(scope, receive, send)


def _static(name: str) -> bytes:
    return resources.files("posmoor.console").joinpath("static", name).read_bytes()


def create_app(session: ConsoleSession, token: str | None = None):
    """The FastAPI application serving ``session`` (wrapped in the token guard)."""
    app = FastAPI(title="posmoor console", docs_url=None, redoc_url=None, openapi_url=None)
    types = {"html": "text/html", "js": "text/javascript", "css": "text/css"}
    files = {n: _static(n) for n in ("index.html", "console.js", "console.css")}

    @app.get("/")
    def index() -> Response:
        r = Response(files["index.html"], media_type="text/html; charset=utf-8")
        if token is not None:  # the guard has checked it: the page's assets carry it back
            r.set_cookie(COOKIE, token, httponly=True, samesite="strict")
        return r

    @app.get("/static/{name}")
    def static(name: str) -> Response:
        if name not in files:
            return JSONResponse({"error": f"no file {name!r}"}, status_code=404)
        return Response(files[name], media_type=types[name.rsplit(".", 1)[1]])

    @app.get("/api/info")
    def info() -> JSONResponse:
        return JSONResponse(session.info())

    @app.get("/api/state")
    def state() -> JSONResponse:
        return JSONResponse(session.snapshot())

    @app.websocket("/ws")
    async def ws(websocket: WebSocket) -> None:
        origin = websocket.headers.get("origin")
        host = websocket.headers.get("host", "")
        if origin is not None and origin.split("://", 1)[-1] != host:
            await websocket.close(code=1008)  # a page of another site
            return
        await websocket.accept()
        limit = RateLimit()
        await websocket.send_text(json.dumps({"type": "info", **session.info()}))

        async def sender() -> None:
            seq = -1
            while True:
                snap = session.snapshot()
                if snap.get("seq") != seq:
                    seq = snap.get("seq")
                    await websocket.send_text(json.dumps(snap))
                await asyncio.sleep(1.0 / SEND_RATE)

        task = asyncio.create_task(sender())
        try:
            while True:
                frame = await websocket.receive()
                if frame["type"] == "websocket.disconnect":
                    break
                # text or binary: both are validated as a command (bytes must be UTF-8 JSON)
                msg = frame.get("text")
                if msg is None:
                    msg = frame.get("bytes") or b""
                if not limit.allow():
                    reply = {"type": "reply", "ok": False, "error": "rate limit: slow down"}
                else:
                    try:
                        reply = session.submit(msg)
                    except CommandError as err:
                        reply = {"type": "reply", "ok": False, "error": str(err)}
                await websocket.send_text(json.dumps(reply))
        except (WebSocketDisconnect, RuntimeError):
            pass
        finally:
            task.cancel()

    return TokenGuard(app, token)


class ServerThread:
    """uvicorn serving ``app`` on a bound socket, in a daemon thread."""

    def __init__(self, app, sock: socket.socket):
        import uvicorn

        cfg = uvicorn.Config(
            app,
            log_level="warning",
            ws_max_size=WS_MAX_SIZE,
            ws="websockets-sansio",
            lifespan="off",
            limit_concurrency=32,
        )
        self.server = uvicorn.Server(cfg)
        self.sock = sock
        self.thread = threading.Thread(
            target=self.server.run, kwargs={"sockets": [sock]}, daemon=True, name="console"
        )

    @property
    def port(self) -> int:
        return int(self.sock.getsockname()[1])

    def start(self, timeout: float = 10.0) -> None:
        self.thread.start()
        t_end = time.monotonic() + timeout
        while not self.server.started and time.monotonic() < t_end:
            time.sleep(0.01)

    def stop(self) -> None:
        self.server.should_exit = True
        self.thread.join(timeout=5.0)
        self.sock.close()
