"""``posmoor fmu build``: export a scenario as an FMI 2.0 co-simulation FMU. Thin: no physics.

(Hardware-in-the-loop runs need no command of their own: ``posmoor run SCENARIO`` with a
``hil:`` section emits NMEA and takes external thruster commands; docs/hil-and-fmu.md.)
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer
from rich.console import Console

from posmoor.constants import CONVENTIONS_HELP

app = typer.Typer(
    help="Co-simulation: a scenario's rig, mooring and environment as an FMI 2.0 FMU.\n\n"
    + CONVENTIONS_HELP,
    epilog=CONVENTIONS_HELP,
    add_completion=False,
    no_args_is_help=True,
)

out = Console()


@app.command("build", epilog=CONVENTIONS_HELP)
def build(
    scenario: Annotated[
        str, typer.Argument(help="Built-in scenario name or scenario YAML path")
    ] = "default",
    output: Annotated[Path, typer.Option("-o", "--output", help="FMU file to write")] = Path(
        "rig.fmu"
    ),
    set_: Annotated[
        list[str] | None,
        typer.Option("--set", help="Scenario override key.path=value (repeatable)"),
    ] = None,
) -> None:
    """Export SCENARIO as an FMI 2.0 co-simulation FMU (pythonfmu). Inputs: the thruster load
    tau_thrusters.surge ... yaw [N, N m] (body axes about CO); outputs: the scenario's sensor
    signals and the true eta, nu, line tensions; parameters: seed and the waves, wind,
    current and initial fields. The FMU runs posmoor inside the importing tool's Python,
    which must have posmoor installed."""
    from posmoor.fmu.build import build_fmu

    path = build_fmu(scenario, output, list(set_ or []))
    out.print(f"wrote {path}", highlight=False)
