"""The live console's cost and pacing (issue 16): full speed against the engine alone, and
the jitter of the 1x pacing.

1. Full speed: the ``thesis-study`` scenario run by the engine alone (``Simulation.run``),
   then the same scenario through a :class:`~posmoor.console.session.ConsoleSession` at
   ``speed 0`` (as fast as it goes) with its web server up and one WebSocket client reading
   every snapshot (in a process of its own, as a browser is). Prints both wall times and the
   console's cost ``(console - engine) / engine`` (target < 20 %).
2. Pacing at 1x for ``--paced`` seconds (600 for the issue's ten minutes): after every
   engine chunk the lag of the simulated clock behind the wall clock; prints its maximum,
   RMS and 99th percentile (target: maximum < 50 ms).

Prints, asserts nothing. Run:
``.venv/bin/python benchmarks/bench_console.py [--duration S] [--paced S] [--scenario NAME]``
(``--no-cost --paced 600``: only the ten minutes of 1x pacing).
"""

from __future__ import annotations

import argparse
import json
import multiprocessing as mp
import time

import numpy as np

from posmoor.console.commands import SetSpeed
from posmoor.console.server import ServerThread, bind_socket, create_app
from posmoor.console.session import ConsoleSession
from posmoor.scenario.loader import load_scenario
from posmoor.simulation.engine import Simulation

COST_TARGET = 0.20  # [-] console overhead at full speed (issue 16)
LAG_TARGET = 0.050  # [s] largest lag of the simulated clock at 1x (issue 16)


def _client(port: int, stop, counter) -> None:
    """A page stand-in in its own process (a browser is one): reads every snapshot."""
    from websockets.sync.client import connect

    with connect(f"ws://127.0.0.1:{port}/ws", max_size=None) as ws:
        while not stop.is_set():
            try:
                json.loads(ws.recv(timeout=0.5))
                with counter.get_lock():
                    counter.value += 1
            except TimeoutError:
                continue


def _served(session: ConsoleSession):
    sock = bind_socket("127.0.0.1", 0)
    server = ServerThread(create_app(session, None), sock)
    server.start()
    ctx = mp.get_context("spawn")
    stop, counter = ctx.Event(), ctx.Value("i", 0)
    proc = ctx.Process(target=_client, args=(server.port, stop, counter), daemon=True)
    proc.start()
    end = time.monotonic() + 30
    while counter.value == 0 and time.monotonic() < end:  # connected and reading
        time.sleep(0.05)
    return server, stop, proc, counter


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--scenario", default="thesis-study")
    ap.add_argument("--duration", type=float, default=1800.0, help="full-speed run [s]")
    ap.add_argument("--paced", type=float, default=60.0, help="1x pacing run, wall [s]")
    ap.add_argument("--repeat", type=int, default=3, help="interleaved full-speed repeats")
    ap.add_argument("--no-cost", action="store_true", help="only the 1x pacing run")
    a = ap.parse_args()
    if a.no_cost:
        a.repeat = 0
    sc = load_scenario(a.scenario, [f"duration={a.duration}"])
    Simulation(load_scenario(a.scenario, ["duration=20"])).run()  # compile / load caches
    ConsoleSession(load_scenario(a.scenario, ["duration=20"]), speed=0).run()

    # interleaved repeats, the minimum of each: the machine is shared, its load varies
    t_eng, t_con, reads, busy = [], [], 0, []
    for _ in range(a.repeat):
        sim = Simulation(sc)  # built outside the timing, as the console's session is
        t0 = time.perf_counter()
        sim.run()
        t_eng.append(time.perf_counter() - t0)
        session = ConsoleSession(sc, speed=0.0)
        server, stop, th, counter = _served(session)
        t0 = time.perf_counter()
        session.run()
        t_con.append(time.perf_counter() - t0)
        busy.append(session.pacing.busy)  # wall time inside the console's progress hook
        stop.set()
        th.join(timeout=5)
        server.stop()
        reads += counter.value
    if a.repeat:
        _report_cost(a, t_eng, t_con, reads)
        # the hook's own work, timed inside the run (less exposed to the machine's load)
        b = min(busy)
        print(f"  console hook in the engine thread: {b:.3f} s = {100 * b / min(t_eng):.1f} %")
    _pacing(a)


def _report_cost(a, t_eng: list, t_con: list, reads: int) -> None:
    t_engine, t_console = min(t_eng), min(t_con)
    cost = (t_console - t_engine) / t_engine
    print(f"full speed, {a.scenario}, {a.duration:g} s simulated, best of {a.repeat}:")
    print(f"  engine alone  {t_engine:8.2f} s wall  ({a.duration / t_engine:7.0f}x real time)")
    print(f"  console       {t_console:8.2f} s wall  ({a.duration / t_console:7.0f}x real time)")
    print(f"  console cost  {100 * cost:+7.1f} %  (target < {100 * COST_TARGET:.0f} %)")
    print(f"  snapshots read by the client (another process): {reads}")
    print(
        f"  all runs: engine {[round(x, 2) for x in t_eng]}, console {[round(x, 2) for x in t_con]}"
    )


def _pacing(a) -> None:
    pc = load_scenario(a.scenario, [f"duration={a.paced + 30.0}"])
    session = ConsoleSession(pc, speed=0.0)
    orig = session._progress
    # warm at full speed for the first 5 s of simulated time, then pace at 1x
    switched = []

    def progress(t, T):
        if not switched and t >= 5.0:
            switched.append(t)
            session.apply(SetSpeed(type="speed", speed=1.0))
        orig(t, T)
        if switched and t >= switched[0] + a.paced:
            session.stop()

    session._progress = progress
    server, stop, th, counter = _served(session)
    session.run()
    stop.set()
    th.join(timeout=5)
    server.stop()
    lags = np.asarray(session.pacing.lags)
    print(f"pacing at 1x over {a.paced:g} s ({lags.size} chunks, one WebSocket client):")
    print(
        f"  lag max {1e3 * lags.max():6.2f} ms, rms {1e3 * np.sqrt(np.mean(lags**2)):6.2f} ms, "
        f"p99 {1e3 * np.percentile(lags, 99):6.2f} ms  (target: max < {1e3 * LAG_TARGET:.0f} ms)"
    )
    # the session sleeps when it is early, so |sim clock - wall clock| is the lag itself
    print(
        f"  |sim - wall| jitter: p50 {1e3 * np.percentile(lags, 50):6.2f} ms, "
        f"p99 {1e3 * np.percentile(lags, 99):6.2f} ms, max {1e3 * lags.max():6.2f} ms; "
        f"over 50 ms: {int((lags > LAG_TARGET).sum())} of {lags.size} chunks; "
        f"alarm: {session.behind}"
    )


if __name__ == "__main__":
    main()
