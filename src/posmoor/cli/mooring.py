"""``posmoor mooring``: quasi-static report of a spread-mooring layout (thin: no physics here).

``app`` is a one-command Typer app (runnable on its own); register the command in cli.py with
``app.command("mooring", epilog=CONVENTIONS_HELP, help=mooring.__doc__)(
cli_mooring.mooring)`` or ``app.registered_commands += cli_mooring.app.registered_commands``.
"""

from __future__ import annotations

import json
import math
import sys
import warnings
from pathlib import Path
from typing import Annotated

import numpy as np
import typer
from rich.console import Console

from posmoor.cli.errors import fail
from posmoor.constants import CONVENTIONS_HELP

MOORING_HELP = (
    "Quasi-static mooring report of a layout (built-in: north-sea (default), north-sea-cwc, "
    "north-sea-cpc, thesis; a YAML file or a MoorDyn .dat file): per line pretension, "
    "horizontal and vertical components, touchdown length, each segment's tension, anchor "
    "uplift and T/MBL; the 6x6 stiffness at rest (earth-fixed, about CO); moored natural "
    "periods with the vessel; the offset at which a line reaches MBL in 8 directions; intact "
    "and one-line-broken mean offset and maximum tension under --load. Line azimuths are "
    "clockwise from the rig's x-axis (North at rest); lines are numbered from 1; --load is the "
    "mean environmental load ON the rig about CO, fixed in earth (NED) axes as the rig yaws. "
    "'posmoor mooring import FILE.dat' reads a MoorDyn v1/v2 file (MoorDyn z up, y to port: "
    "converted to NED); 'posmoor mooring export "
    "LAYOUT -o FILE.dat' writes one that MoorDyn runs."
)

app = typer.Typer(
    help=MOORING_HELP + "\n\n" + CONVENTIONS_HELP,
    epilog=CONVENTIONS_HELP,
    add_completion=False,
    pretty_exceptions_enable=False,
    # Plain help text: Rich markup would swallow "[x,y,z,phi,theta,psi]" as a style tag.
    rich_markup_mode=None,
)

out = Console()
err = Console(stderr=True)


_fail = fail  # messages printed literally: brackets are units, not Rich markup


def _parse_load(text: str | None) -> list[float] | None:
    if text is None:
        return None
    try:
        vals = [float(v) for v in text.replace(" ", "").split(",") if v]
    except ValueError:
        _fail(f"--load={text!r} must be 3 numbers X,Y,N [N, N, N m] or 6 (X,Y,Z,K,M,N)")
    if len(vals) not in (3, 6):
        _fail(f"--load={text!r} has {len(vals)} numbers; give 3 (X,Y,N) or 6 (X,Y,Z,K,M,N)")
    if not all(math.isfinite(v) for v in vals):
        _fail(f"--load={text!r}: allowed: finite numbers")
    return vals


def _from_scenario(name: str, fairlead_z, vessel: str):
    """A scenario (built-in name or YAML) stands for its mooring layout, fairleads and vessel."""
    from posmoor.errors import LayoutError
    from posmoor.mooring.layouts import list_layouts
    from posmoor.safe_yaml import load_yaml_file
    from posmoor.scenario.loader import ScenarioError, builtin_names, load_scenario

    p = Path(name)
    if name in list_layouts():
        return name, fairlead_z, vessel
    if p.suffix in (".yaml", ".yml") and p.exists():
        data = load_yaml_file(p, LayoutError, "layout or scenario file")
        if isinstance(data, dict) and "azimuths_deg" in data:  # a layout file
            return name, fairlead_z, vessel
    elif name not in builtin_names():
        return name, fairlead_z, vessel  # let load_layout say what is wrong
    try:
        sc = load_scenario(name)
    except ScenarioError as e:
        _fail(str(e))
    if sc.mooring.layout is None:
        _fail(f"scenario {sc.name!r} has no mooring layout (mooring.type = {sc.mooring.type})")
    fz = fairlead_z if fairlead_z is not None else sc.mooring.fairlead_z
    return sc.mooring.layout, fz, sc.vessel


@app.command(name="mooring", epilog=CONVENTIONS_HELP, help=MOORING_HELP + "\n\n" + CONVENTIONS_HELP)
def mooring(
    layout: Annotated[
        str,
        typer.Argument(
            help="Layout (north-sea, thesis, a layout YAML) or a scenario "
            "(built-in name or YAML) whose mooring layout to report"
        ),
    ] = "north-sea",
    file: Annotated[
        str | None,
        typer.Argument(
            help="With LAYOUT = import: the MoorDyn file to read; with LAYOUT = export: the "
            "layout (or scenario) to write as a MoorDyn v2 file (to --output)"
        ),
    ] = None,
    output: Annotated[
        Path | None, typer.Option("-o", "--output", help="MoorDyn file written by export")
    ] = None,
    load: Annotated[
        str | None,
        typer.Option(
            help="Mean environmental load on the rig about CO, fixed in earth (NED) axes: "
            "'X,Y,N' [N, N, N m] or 'X,Y,Z,K,M,N'"
        ),
    ] = None,
    dofs: Annotated[
        int,
        typer.Option(
            help="Equilibrium DOFs for --load: 3 (x, y, yaw) or 6 "
            "(with the vessel's hydrostatics G)"
        ),
    ] = 3,
    vessel: Annotated[str, typer.Option(help="Vessel for periods and G")] = "cyberrig1",
    fairlead_z: Annotated[
        float | None,
        typer.Option(help="Override the fairlead depth below the waterline (body z, down) [m]"),
    ] = None,
    as_json: Annotated[bool, typer.Option("--json", help="Machine-readable output")] = False,
    plots: Annotated[
        Path | None,
        typer.Option(
            help="Folder for PNG plots (offset-tension curves, plan view East right / North up)"
        ),
    ] = None,
) -> None:
    """Quasi-static mooring report of a layout."""
    from posmoor.mooring.layouts import load_layout
    from posmoor.mooring.report import mooring_report, plot_offset_tension, plot_plan
    from posmoor.mooring.system import MooringError, MooringWarning
    from posmoor.vessel.io import load_vessel

    if layout in ("import", "export"):
        if file is None:
            _fail(f"posmoor mooring {layout} needs a FILE (MoorDyn file or layout)")
        if layout == "export":
            from posmoor.cli.design import export_layout

            lay, fz, _ = _from_scenario(file, fairlead_z, vessel)
            export_layout(lay, output, fz)
            return
        from posmoor.mooring.moordyn_io import is_moordyn_file

        if not is_moordyn_file(file):
            _fail(f"posmoor mooring import: {file!r} is not a MoorDyn input file (.dat)")
        layout = file  # import: report the MoorDyn file like a built-in layout
    load_vals = _parse_load(load)
    if dofs not in (3, 6):
        _fail(f"--dofs={dofs} must be 3 or 6")
    layout, fairlead_z, vessel = _from_scenario(layout, fairlead_z, vessel)
    try:
        with warnings.catch_warnings():
            # The report lists the diagnostics itself; do not print them twice.
            warnings.simplefilter("ignore", MooringWarning)
            system = load_layout(layout, fairlead_z=fairlead_z)
        v = load_vessel(vessel)
        if load_vals is not None:
            # the lines break long before a load beyond all their MBLs is held: say so, rather
            # than let the equilibrium solver wander
            cap = float(np.sum(system.mbl))
            fh = math.hypot(load_vals[0], load_vals[1])
            if fh > cap:
                _fail(
                    f"--load={load!r}: horizontal load {fh:.4g} N exceeds the sum of the "
                    f"lines' MBL ({cap:.4g} N) of layout {system.name!r}; no equilibrium "
                    "exists; allowed: a load the lines can hold"
                )
        rep = mooring_report(system, M=v.M, G=v.G, load=load_vals, dofs=dofs)
    except (MooringError, ValueError, FileNotFoundError) as e:
        _fail(str(e))
    except typer.Exit:
        raise
    except RuntimeError as e:  # the equilibrium solver did not converge under this load
        _fail(f"--load={load!r}: {e}; allowed: a load the layout can hold")
    if as_json:
        sys.stdout.write(json.dumps(rep.to_dict(), indent=2) + "\n")
    else:
        out.print(str(rep), highlight=False, soft_wrap=True)
    if plots is not None:
        plots.mkdir(parents=True, exist_ok=True)
        plot_offset_tension(system, plots / f"{system.name}-offset-tension.png")
        plot_plan(system, plots / f"{system.name}-plan.png")
        if not as_json:
            out.print(f"plots written to {plots}", highlight=False)
    if rep.warnings and not as_json:
        err.print(
            f"[yellow]{len(rep.warnings)} warning(s)[/] for layout {system.name!r}", highlight=False
        )
