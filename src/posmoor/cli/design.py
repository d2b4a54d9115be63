"""Design-verification commands (issue 15): MoorDyn export, code checks, requirements report.

Thin: the physics and the rules live in ``posmoor.mooring.moordyn_io`` and ``posmoor.design``.
"""

from __future__ import annotations

import warnings
from pathlib import Path

import typer
from rich.console import Console

from posmoor.constants import CONVENTIONS_HELP

app = typer.Typer(
    add_completion=False,
    pretty_exceptions_enable=False,
    rich_markup_mode=None,
    epilog=CONVENTIONS_HELP,
)
out = Console()
err = Console(stderr=True)


def _fail(message: str, code: int = 2) -> None:
    err.print(f"[bold red]error:[/] {message}", highlight=False, soft_wrap=True)
    raise typer.Exit(code)


def export_layout(layout: str, output: Path | None, fairlead_z: float | None = None) -> None:
    """``posmoor mooring export LAYOUT -o FILE.dat``: write the layout as a MoorDyn v2 file."""
    from posmoor.mooring.layouts import load_layout
    from posmoor.mooring.moordyn_io import export_moordyn
    from posmoor.mooring.system import MooringError, MooringWarning

    if output is None:
        _fail("posmoor mooring export needs --output FILE.dat")
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", MooringWarning)
            system = load_layout(layout, fairlead_z=fairlead_z)
        path = export_moordyn(system, output)
    except (MooringError, ValueError, FileNotFoundError) as e:
        _fail(str(e))
    out.print(
        f"wrote {path} (MoorDyn v2, z up, y to port; {system.n_lines} lines)", highlight=False
    )
