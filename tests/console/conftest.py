"""A live console (session + server on a free loopback port) for the console tests."""

from __future__ import annotations

import threading
import time

import pytest

TOKEN = "test-token-0123456789abcdef"


class Live:
    def __init__(self, session, server, thread, token):
        self.session, self.server, self.thread, self.token = session, server, thread, token
        self.url = f"http://127.0.0.1:{server.port}"
        self.results = None

    def wait_t(self, t: float, timeout: float = 30.0) -> float:
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            now = self.session.snapshot().get("t", 0.0)
            if now >= t:
                return now
            time.sleep(0.02)
        raise AssertionError(f"simulated time did not reach {t} s in {timeout} s")

    def stop(self):
        self.session.stop()
        self.thread.join(timeout=30)
        return self.session.results


def start_live(overrides=(), speed=1.0, token=TOKEN, name="thesis-study") -> Live:
    from posmoor.console.server import ServerThread, bind_socket, create_app
    from posmoor.console.session import ConsoleSession
    from posmoor.scenario.loader import load_scenario

    sc = load_scenario(name, ["duration=1800", *overrides])
    session = ConsoleSession(sc, speed=speed)
    sock = bind_socket("127.0.0.1", 0)
    server = ServerThread(create_app(session, token), sock)
    server.start()
    th = threading.Thread(target=session.run, daemon=True)
    th.start()
    return Live(session, server, th, token)


@pytest.fixture(scope="module")
def live():
    lv = start_live()
    lv.wait_t(1.0)
    yield lv
    lv.stop()
    lv.server.stop()
