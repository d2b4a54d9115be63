"""``posmoor console``: a scenario paced to real time, served to a browser (issue 16)."""

from __future__ import annotations

import signal
import threading
from pathlib import Path
from typing import Annotated

import typer
from rich.console import Console
from rich.markup import escape

from posmoor.cli.errors import fail, print_warning
from posmoor.constants import CONVENTIONS_HELP

app = typer.Typer()
out = Console()
err = Console(stderr=True)

#: Margin kept between the speed asked and the speed the machine was measured to hold.
PACE_MARGIN = 0.8


def probe_speed(sc, seconds: float = 20.0) -> float:
    """Real-time factor of ``sc`` at full speed on this machine, from a short run. [-]

    Also compiles (or loads from numba's cache) every kernel the run needs, so the paced
    run does not stall on a compile.
    """
    from posmoor.simulation.engine import Simulation

    probe = sc.model_copy(update={"duration": min(seconds, sc.duration)})
    res = Simulation(probe).run()
    return float(res.dataset.attrs["real_time_factor"])


def check_pace(name: str, speed: float, held: float) -> None:
    """Refuse a speed the machine cannot hold (with the speed it can).

    Raises
    ------
    ValueError
    """
    if speed > 0 and speed > PACE_MARGIN * held:
        raise ValueError(
            f"scenario {name} runs at most {held:.3g}x real time on this machine; "
            f"--speed {speed:g} cannot be paced: use --speed {PACE_MARGIN * held:.3g} or less "
            "(or --speed 0 for full speed)"
        )


@app.command(epilog=CONVENTIONS_HELP)
def console(
    scenario: Annotated[
        str, typer.Argument(help="Built-in scenario name or YAML file")
    ] = "thesis-study",
    host: Annotated[
        str, typer.Option(help="Address to serve (not loopback: needs --token)")
    ] = "127.0.0.1",
    port: Annotated[int, typer.Option(help="TCP port (0: any free port)")] = 8765,
    token: Annotated[
        str | None,
        typer.Option(help="Access token checked on every request; 'auto' generates one"),
    ] = None,
    speed: Annotated[float, typer.Option(help="Speed-up over real time [-] (0: full speed)")] = 1.0,
    paused: Annotated[bool, typer.Option(help="Start paused")] = False,
    duration: Annotated[float | None, typer.Option(help="Simulated time [s]")] = None,
    set_: Annotated[
        list[str] | None, typer.Option("--set", help="Override: key.path=value")
    ] = None,
    output: Annotated[
        Path | None, typer.Option("-o", "--output", help="Output folder (default posmoor-out-NAME)")
    ] = None,
    overwrite: Annotated[
        bool, typer.Option(help="Replace the results of an earlier run in the output folder")
    ] = False,
    plots: Annotated[bool, typer.Option(help="Write PNG plots")] = True,
    probe: Annotated[
        bool, typer.Option(help="Measure the speed the machine holds before starting")
    ] = True,
) -> None:
    """Run a scenario paced to real time and serve the operator page (plan view, charts,
    alarms, controls); the results are written when the run ends or is stopped."""
    from posmoor.console.server import (
        ConsoleConfigError,
        ServerThread,
        bind_socket,
        create_app,
        resolve_token,
    )
    from posmoor.console.session import ConsoleSession
    from posmoor.scenario.loader import ScenarioError, load_scenario
    from posmoor.scenario.validate import check_output_dir, default_output_dir
    from posmoor.simulation.engine import SimulationDiverged

    if not (speed >= 0.0):
        fail(f"--speed = {speed}; allowed: >= 0 (0: full speed)")
    if not 0 <= port <= 65535:
        fail(f"--port = {port}; allowed: 0..65535")
    try:
        tok = resolve_token(host, token)
    except ConsoleConfigError as e:
        fail(str(e))
    ov = list(set_ or [])
    if duration is not None:
        ov.append(f"duration={duration}")
    try:
        sc = load_scenario(scenario, ov)
    except ScenarioError as e:
        fail(str(e))
    outdir = output or default_output_dir(sc)
    check_output_dir(outdir, overwrite)
    try:
        sock = bind_socket(host, port)
    except ConsoleConfigError as e:
        fail(str(e))
    try:
        if probe and speed > 0:
            err.print(f"measuring the speed {escape(sc.name)} runs at on this machine ...")
            try:
                check_pace(sc.name, speed, probe_speed(sc))
            except ValueError as e:
                fail(str(e))
        try:
            session = ConsoleSession(sc, speed=speed, paused=paused)
        except (ScenarioError, ValueError) as e:
            fail(str(e))
        server = ServerThread(create_app(session, tok), sock)
        server.start()
        shown = "localhost" if host in ("127.0.0.1", "::1") else host
        url = f"http://{shown}:{server.port}/" + (f"?token={tok}" if tok else "")
        out.print(f"[bold]posmoor console[/]: {escape(sc.name)} at {escape(url)}")
        if tok and token == "auto":
            out.print(f"access token (generated): {escape(tok)}")
        out.print("stop with the page's stop button or Ctrl-C; the results are written then")
        # Ctrl-C and SIGTERM stop the run at the next chunk; the results are written then
        # (later signals are ignored while that happens). Handlers only in the main thread.
        signals_seen: list[int] = []

        def _on_signal(signum: int, frame: object) -> None:
            signals_seen.append(signum)
            session.stop()

        main = threading.current_thread() is threading.main_thread()
        handled = (signal.SIGINT, signal.SIGTERM) if main else ()
        previous = {sig: signal.signal(sig, _on_signal) for sig in handled}
        try:
            res = session.run()
        except SimulationDiverged as e:
            fail(str(e), 3)
        finally:
            for sig, handler in previous.items():
                signal.signal(sig, handler)
            server.stop()
    finally:
        sock.close()
    if session.behind:
        print_warning(session.behind)
    files = res.save(outdir, plots=plots and res.completed)
    p = session.pacing
    out.print(
        f"[bold]{escape(sc.name)}[/]: {res.dataset.attrs.get('wall_time_s', 0):.0f} s wall, "
        f"pacing lag max {1e3 * p.max_lag:.1f} ms, rms {1e3 * p.rms_lag:.1f} ms; results in "
        f"[bold]{escape(str(outdir))}[/]"
    )
    for key, val in files.items():
        for v in val if isinstance(val, list) else [val]:
            out.print(f"  {escape(str(key))}: {escape(str(v))}")
    if not res.completed:
        err.print("[yellow]stopped: results written up to the stop (completed = false)[/]")
