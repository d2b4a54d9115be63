"""The ``posmoor`` command line (Typer + Rich). Thin: no physics here."""

from __future__ import annotations

import json
import signal
import sys
import threading
from pathlib import Path
from typing import Annotated

import typer
from rich.console import Console
from rich.markup import escape
from rich.table import Table

from posmoor.cli.errors import PosmoorGroup, fail, print_warning, version_callback
from posmoor.constants import CONVENTIONS_HELP

app = typer.Typer(
    cls=PosmoorGroup,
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
    from posmoor.cli import batch as cli_batch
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
    from posmoor.cli import hydro_tools  # posmoor hydro fit-radiation, posmoor rao

    hydro_app.registered_commands += hydro_tools.app.registered_commands
    app.registered_commands += hydro_tools.rao_app.registered_commands
    from posmoor.cli import tank as cli_tank

    app.add_typer(cli_tank.app, name="tank")  # posmoor tank import | plan | compare
    app.add_typer(cli_batch.app)  # posmoor batch ..., posmoor operability
    from posmoor.cli import design as cli_design  # posmoor check, posmoor report (issue 15)

    app.registered_commands += cli_design.app.registered_commands
    from posmoor.cli import console as cli_console  # posmoor console (issue 16)

    app.registered_commands += cli_console.app.registered_commands
    from posmoor.cli import hil as cli_hil  # posmoor fmu build (issue 16)

    app.add_typer(cli_hil.app, name="fmu")


_register_blocks()

out = Console()
err = Console(stderr=True)
_fail = fail  # messages printed literally: brackets are units, not Rich markup


@app.callback()
def _root(
    version: Annotated[
        bool,
        typer.Option(
            "--version", callback=version_callback, is_eager=True, help="Print the version"
        ),
    ] = False,
) -> None:
    """posmoor: thruster-assisted position mooring of semi-submersibles."""


def _load(scenario: str, overrides: list[str] | None):
    from posmoor.scenario.loader import ScenarioError, load_scenario

    try:
        return load_scenario(scenario, overrides)
    except ScenarioError as e:
        _fail(str(e))


@app.command(epilog=CONVENTIONS_HELP)
def run(
    scenario: Annotated[
        str | None, typer.Argument(help="Built-in scenario name or YAML file (default: default)")
    ] = None,
    output: Annotated[
        Path | None, typer.Option("-o", "--output", help="Output folder (default posmoor-out-NAME)")
    ] = None,
    duration: Annotated[float | None, typer.Option(help="Simulated time [s]")] = None,
    seed: Annotated[int | None, typer.Option(help="Seed of every random source")] = None,
    set_: Annotated[
        list[str] | None, typer.Option("--set", help="Override: key.path=value")
    ] = None,
    plots: Annotated[bool, typer.Option(help="Write PNG plots")] = True,
    overwrite: Annotated[
        bool, typer.Option(help="Replace the results of an earlier run in the output folder")
    ] = False,
    allow_long: Annotated[
        bool, typer.Option(help="Accept runs of more plant steps than POSMOOR_MAX_STEPS")
    ] = False,
    resume: Annotated[
        Path | None,
        typer.Option(
            "--resume",
            help="Continue the interrupted or killed run in this output folder from its last "
            "checkpoint (same results as an uninterrupted run); its scenario is the "
            "checkpoint's, and a SCENARIO, --set, --seed or --duration given must agree",
        ),
    ] = None,
) -> None:
    """Run a scenario; write results.nc, summary.json and plots into a folder.

    Checkpoints (every output.checkpoint_interval of simulated time and every
    output.checkpoint_wall_interval of wall time, default 60 s) go to OUTPUT/checkpoint;
    after a Ctrl-C, SIGTERM, SIGKILL or crash, posmoor run --resume OUTPUT continues.
    """
    from rich.progress import BarColumn, Progress, TextColumn, TimeRemainingColumn

    from posmoor import __version__
    from posmoor.scenario.loader import scenario_from_dict
    from posmoor.scenario.validate import check_output_dir, default_output_dir, prepare
    from posmoor.simulation.checkpoint import (
        CheckpointError,
        CheckpointWriter,
        check_resumable,
        checkpoint_dir,
        read_manifest,
    )
    from posmoor.simulation.engine import SimulationDiverged

    ov = list(set_ or [])
    if duration is not None:
        ov.append(f"duration={duration}")
    if seed is not None:
        ov.append(f"seed={seed}")
    manifest = None
    if resume is not None:
        if output is not None and output.resolve() != resume.resolve():
            raise CheckpointError(
                f"--output {output} and --resume {resume} differ; allowed: the same folder "
                "(or --resume alone)"
            )
        manifest = read_manifest(resume)
        if scenario is None and not ov:
            sc = scenario_from_dict(manifest["scenario"], f"checkpoint in {resume}")
        else:
            sc = _load(scenario or "default", ov)
        check_resumable(manifest, sc, __version__, resume)
        outdir = resume
    else:
        sc = _load(scenario or "default", ov)
        outdir = output or default_output_dir(sc)
        if checkpoint_dir(outdir).exists():
            if not overwrite:
                raise CheckpointError(
                    f"{outdir} holds the checkpoint of an interrupted run; allowed: "
                    f"posmoor run --resume {outdir}, a new folder, or --overwrite"
                )
            import shutil

            shutil.rmtree(checkpoint_dir(outdir))
        # before any work: found at the first checkpoint is late
        check_output_dir(outdir, overwrite)
    prep = prepare(sc, allow_long=allow_long)  # the same path as scenario check
    for w in prep.warnings:
        print_warning(w)
    sim = prep.simulation
    writer = CheckpointWriter(outdir, sc, __version__, manifest)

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
        signals_seen: list[int] = []

        def _on_signal(signum: int, frame: object) -> None:
            # issue 12: SIGTERM (a batch system ending the job, `kill`) is handled like Ctrl-C:
            # the engine stops at the end of its chunk, writes a checkpoint (a consistent state
            # to resume from) and the partial results; later signals are only counted
            signals_seen.append(signum)

        main_thread = threading.current_thread() is threading.main_thread()
        handled = (signal.SIGINT, signal.SIGTERM) if main_thread else ()  # handlers: main only
        previous = {sig: signal.signal(sig, _on_signal) for sig in handled}
        try:
            try:
                res = sim.run(
                    progress=lambda t, T: bar.update(task, completed=t, t=t),
                    checkpoint=writer,
                    resume_from=resume,
                    stop=lambda: bool(signals_seen),
                )
            except SimulationDiverged as e:
                if e.results is not None:  # everything up to the divergence, recorded in it
                    e.results.save(outdir, plots=False)
                    _fail(f"{e}\n(results up to the divergence written to {outdir})", 3)
                _fail(str(e), 3)
            files = res.save(outdir, plots=plots and res.completed)
            if res.completed:
                writer.remove()  # the final results are in place: the checkpoint is spent
        finally:
            for sig, handler in previous.items():
                signal.signal(sig, handler)
    terminated = bool(signals_seen) and signals_seen[0] == signal.SIGTERM
    s = res.summary()["_run"]
    compiled = (
        f" (compiled in {sim.compile_time:.0f} s, cached for the next runs)"
        if sim.compile_time > 2
        else ""
    )
    out.print(
        f"[bold]{escape(sc.name)}[/]: {s['duration_s']:.0f} s simulated, real-time factor "
        f"{s['real_time_factor']:.0f}x{compiled}; results in [bold]{escape(str(outdir))}[/]"
    )
    for key, val in files.items():
        for v in val if isinstance(val, list) else [val]:
            out.print(f"  {escape(str(key))}: {escape(str(v))}")
    if not res.completed:
        why = "terminated (SIGTERM)" if terminated else "interrupted"
        err.print(
            f"[yellow]{why}: partial results written (completed = false); continue with "
            f"posmoor run --resume {escape(str(outdir))}[/]"
        )
        raise typer.Exit(143 if terminated else 130)


@app.command(epilog=CONVENTIONS_HELP)
def plot(
    results: Annotated[Path, typer.Argument(help="results.nc written by posmoor run")],
    output: Annotated[Path | None, typer.Option("-o", "--output", help="Folder for PNGs")] = None,
) -> None:
    """Plot a results file: 6-DOF time series, footprint, response spectra."""
    from posmoor.simulation.results import open_results

    if results.is_dir():
        _fail(f"{results} is a folder; allowed: a results.nc file written by posmoor run")
    if not results.is_file():
        _fail(f"results file not found: {results}")
    with open(results, "rb") as fh:
        magic = fh.read(8)
    # NetCDF-4 is HDF5 (\x89HDF), NetCDF classic starts with CDF
    if not (magic.startswith(b"\x89HDF") or magic.startswith(b"CDF")):
        _fail(f"{results} is not a NetCDF file; allowed: a results.nc written by posmoor run")
    try:
        res = open_results(results)
    except (OSError, ValueError, KeyError) as e:
        _fail(f"{results} is not a posmoor results file ({type(e).__name__}: {e})")
    target = output or results.parent
    if target.exists() and not target.is_dir():
        _fail(f"--output {target} is a file; allowed: a folder for the PNGs")
    try:
        paths = res.plot(target)
    except (KeyError, ValueError, AttributeError) as e:  # a NetCDF file of something else
        _fail(f"{results} is not a posmoor results file ({type(e).__name__}: {e})")
    for p in paths:
        out.print(f"  {escape(str(p))}")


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
    output: Annotated[
        Path | None,
        typer.Option("-o", "--output", help="Also check this output folder, as run would"),
    ] = None,
    overwrite: Annotated[bool, typer.Option(help="As run --overwrite")] = False,
    allow_long: Annotated[bool, typer.Option(help="As run --allow-long")] = False,
) -> None:
    """Validate a scenario as run would (builds everything, does not integrate); print derived
    quantities (periods, wave statistics, dt)."""
    from posmoor.scenario.check import derived_quantities
    from posmoor.scenario.validate import check_output_dir, prepare

    sc = _load(file, set_)
    if output is not None:
        check_output_dir(output, overwrite)
    prep = prepare(sc, allow_long=allow_long)
    for w in prep.warnings:
        print_warning(w)
    info = derived_quantities(sc, prep.simulation.plant)
    if as_json:
        sys.stdout.write(json.dumps(info, indent=2) + "\n")
        return
    out.print(f"[green]valid[/]: scenario [bold]{escape(sc.name)}[/]")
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
