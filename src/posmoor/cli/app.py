"""The ``posmoor`` command line (Typer + Rich). Thin: no physics here."""

from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import Annotated

import typer
from rich.console import Console
from rich.markup import escape
from rich.table import Table

from posmoor.constants import CONVENTIONS_HELP

app = typer.Typer(
    help="posmoor: thruster-assisted position mooring of semi-submersibles.\n\n" + CONVENTIONS_HELP,
    epilog=CONVENTIONS_HELP,
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
    rich_markup_mode=None,  # help texts carry [x, y, ...] brackets, which are not markup
)
scenario_app = typer.Typer(
    help="Built-in scenarios: list, show, check.\n\n" + CONVENTIONS_HELP,
    epilog=CONVENTIONS_HELP,
    no_args_is_help=True,
)
hydro_app = typer.Typer(
    help="Hydrodynamic databases.\n\n" + CONVENTIONS_HELP,
    epilog=CONVENTIONS_HELP,
    no_args_is_help=True,
)
app.add_typer(scenario_app, name="scenario")
app.add_typer(hydro_app, name="hydro")


def _register_blocks() -> None:
    """Commands that live beside their block's code (thin Typer apps of their own)."""
    from posmoor.cli import control as cli_control
    from posmoor.cli import mooring as cli_mooring
    from posmoor.cli import observer as cli_observer
    from posmoor.cli import thrusters as cli_thrusters

    # registered as a command, not a group: its positional LAYOUT argument would be read as a
    # sub-command name by add_typer
    app.registered_commands += cli_mooring.app.registered_commands
    app.add_typer(cli_thrusters.app, name="thrusters")
    app.add_typer(cli_observer.app, name="observer")
    app.add_typer(cli_control.app)  # posmoor stability, posmoor compare
    from posmoor.cli import design as cli_design  # posmoor check, posmoor report (issue 15)

    app.registered_commands += cli_design.app.registered_commands


_register_blocks()

out = Console()
err = Console(stderr=True)


def _fail(message: str, code: int = 2) -> None:
    err.print(f"[bold red]error:[/] {message}", highlight=False, soft_wrap=True)
    raise typer.Exit(code)


def _load(scenario: str, overrides: list[str] | None):
    from posmoor.scenario.loader import ScenarioError, load_scenario

    try:
        return load_scenario(scenario, overrides)
    except ScenarioError as e:
        _fail(str(e))


@app.command(epilog=CONVENTIONS_HELP)
def run(
    scenario: Annotated[
        str, typer.Argument(help="Built-in scenario name or YAML file")
    ] = "default",
    output: Annotated[
        Path | None, typer.Option("-o", "--output", help="Output folder (default posmoor-out-NAME)")
    ] = None,
    duration: Annotated[float | None, typer.Option(help="Simulated time [s]")] = None,
    seed: Annotated[int | None, typer.Option(help="Seed of every random source")] = None,
    set_: Annotated[
        list[str] | None, typer.Option("--set", help="Override: key.path=value")
    ] = None,
    plots: Annotated[bool, typer.Option(help="Write PNG plots")] = True,
) -> None:
    """Run a scenario; write results.nc, summary.json and plots into a folder."""
    from rich.progress import BarColumn, Progress, TextColumn, TimeRemainingColumn

    from posmoor.scenario.loader import ScenarioError
    from posmoor.simulation.engine import Simulation, SimulationDiverged

    ov = list(set_ or [])
    if duration is not None:
        ov.append(f"duration={duration}")
    if seed is not None:
        ov.append(f"seed={seed}")
    sc = _load(scenario, ov)
    outdir = output or Path(f"posmoor-out-{sc.name}")
    try:
        sim = Simulation(sc)
    except ScenarioError as e:
        _fail(str(e))
    ckpt_path = outdir / "results.nc"

    def checkpoint(partial) -> None:
        partial.to_netcdf(ckpt_path)

    with Progress(
        TextColumn("[bold]{task.description}"),
        BarColumn(),
        TextColumn("{task.fields[t]:>9.0f} / {task.total:.0f} s"),
        TimeRemainingColumn(),
        console=err,
        transient=True,
        disable=not err.is_terminal,
    ) as bar:
        task = bar.add_task(f"simulating {sc.name}", total=sc.duration, t=0.0)
        try:
            res = sim.run(
                progress=lambda t, T: bar.update(task, completed=t, t=t), checkpoint=checkpoint
            )
        except SimulationDiverged as e:
            _fail(str(e), 3)
    files = res.save(outdir, plots=plots and res.completed)
    s = res.summary()["_run"]
    compiled = (
        f" (compiled in {sim.compile_time:.0f} s, cached for the next runs)"
        if sim.compile_time > 2
        else ""
    )
    out.print(
        f"[bold]{sc.name}[/]: {s['duration_s']:.0f} s simulated, real-time factor "
        f"{s['real_time_factor']:.0f}x{compiled}; results in [bold]{outdir}[/]"
    )
    for key, val in files.items():
        for v in val if isinstance(val, list) else [val]:
            out.print(f"  {key}: {v}")
    if not res.completed:
        err.print("[yellow]interrupted: partial results written (completed = false)[/]")
        raise typer.Exit(130)


@app.command(epilog=CONVENTIONS_HELP)
def plot(
    results: Annotated[Path, typer.Argument(help="results.nc written by posmoor run")],
    output: Annotated[Path | None, typer.Option("-o", "--output", help="Folder for PNGs")] = None,
) -> None:
    """Plot a results file: 6-DOF time series, footprint, response spectra."""
    from posmoor.simulation.results import open_results

    if not results.exists():
        _fail(f"results file not found: {results}")
    res = open_results(results)
    for p in res.plot(output or results.parent):
        out.print(f"  {p}")


@scenario_app.command("list", epilog=CONVENTIONS_HELP)
def scenario_list() -> None:
    """List the built-in scenarios."""
    from posmoor.scenario.loader import builtin_names, load_scenario

    t = Table("name", "description")
    for n in builtin_names():
        t.add_row(n, load_scenario(n).description.strip())
    out.print(t)


@scenario_app.command("show", epilog=CONVENTIONS_HELP)
def scenario_show(name: Annotated[str, typer.Argument(help="Built-in scenario name")]) -> None:
    """Print a built-in scenario's YAML (to copy and edit)."""
    from posmoor.scenario.loader import ScenarioError, builtin_text

    try:
        sys.stdout.write(builtin_text(name))
    except ScenarioError as e:
        _fail(str(e))


@scenario_app.command("check", epilog=CONVENTIONS_HELP)
def scenario_check(
    file: Annotated[str, typer.Argument(help="Scenario YAML file or built-in name")],
    set_: Annotated[
        list[str] | None, typer.Option("--set", help="Override: key.path=value")
    ] = None,
    as_json: Annotated[bool, typer.Option("--json", help="Machine-readable output")] = False,
) -> None:
    """Validate a scenario and print derived quantities (periods, wave statistics, dt)."""
    from posmoor.scenario.check import derived_quantities
    from posmoor.scenario.loader import ScenarioError

    sc = _load(file, set_)
    try:
        info = derived_quantities(sc)
    except ScenarioError as e:
        _fail(str(e))
    if as_json:
        sys.stdout.write(json.dumps(info, indent=2) + "\n")
        return
    out.print(f"[green]valid[/]: scenario [bold]{sc.name}[/]")
    for section, values in info.items():
        t = Table(title=escape(section), show_header=False)
        for k, v in values.items():
            # keys carry units in brackets, which Rich would read as markup
            t.add_row(escape(k), escape(f"{v:.4g}" if isinstance(v, float) else str(v)))
        out.print(t)


@hydro_app.command("build", epilog=CONVENTIONS_HELP)
def hydro_build(
    output: Annotated[Path, typer.Option("-o", "--output", help="NetCDF file to write")] = Path(
        "cyberrig1.nc"
    ),
    quick: Annotated[bool, typer.Option(help="Coarse mesh, for a smoke test")] = False,
) -> None:
    """Compute the CyberRig I database with Capytaine (needs: pip install posmoor[hydro])."""
    try:
        import capytaine  # noqa: F401
    except ImportError:
        _fail("Capytaine is not installed: pip install 'posmoor[hydro]'")
    from posmoor.hydro.capytaine_build import build_default

    out.print(f"wrote {build_default(output, quick=quick)}")


def main() -> None:  # pragma: no cover
    app()


if __name__ == "__main__":  # pragma: no cover
    main()
