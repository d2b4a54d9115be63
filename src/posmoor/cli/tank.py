"""``posmoor tank import | plan | compare``: a Typer sub-app, thin (no physics here)."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Annotated

import typer
from rich.console import Console
from rich.markup import escape
from rich.table import Table

from posmoor.constants import CONVENTIONS_HELP

app = typer.Typer(
    help="Model tests: import tank records, plan tests, compare simulation and tank.\n\n"
    + CONVENTIONS_HELP,
    no_args_is_help=True,
)
out = Console()
err = Console(stderr=True)


def _fail(message: str, code: int = 2) -> None:
    err.print(f"[bold red]error:[/] {escape(message)}", highlight=False, soft_wrap=True)
    raise typer.Exit(code)


@app.command("import", epilog=CONVENTIONS_HELP)
def tank_import(
    data: Annotated[Path, typer.Argument(help="CSV (header of channel names) or MAT record")],
    mapping: Annotated[Path, typer.Argument(help="YAML mapping: channels, units, frame, scale")],
    output: Annotated[Path, typer.Option("-o", "--output", help="NetCDF file to write")] = Path(
        "tank.nc"
    ),
    full_scale: Annotated[bool, typer.Option(help="Froude-scale to full scale")] = False,
) -> None:
    """Read a tank record into posmoor's results format (eta [m, rad], wave_elevation [m])."""
    from posmoor.tank.io import TankError, import_tank

    try:
        ds = import_tank(data, mapping, full_scale=full_scale)
    except (TankError, FileNotFoundError) as e:
        _fail(str(e))
    ds.to_netcdf(output, engine="h5netcdf")
    dofs = [str(d) for d in ds.dof.values if not bool(ds["eta"].sel(dof=d).isnull().all())]
    out.print(
        f"{ds.sizes['time']} samples, {float(ds.time[-1]):.4g} s, DOFs {', '.join(dofs)}"
        f"{', wave elevation' if 'wave_elevation' in ds else ''}; wrote {output}"
    )


@app.command("plan", epilog=CONVENTIONS_HELP)
def tank_plan(
    plan: Annotated[Path, typer.Argument(help="YAML test plan (full-scale values)")],
    output: Annotated[Path, typer.Option("-o", "--output", help="JSON plan to write")] = Path(
        "tank-plan.json"
    ),
) -> None:
    """Froude-scale a test plan and check it against the tank (default MCLab); exit 1 when
    the plan goes beyond the tank's limits (the plan is written anyway)."""
    import yaml

    from posmoor.tank.io import TankError
    from posmoor.tank.plan import make_plan

    try:
        data = yaml.safe_load(plan.read_text())
        p = make_plan(data if isinstance(data, dict) else {})
    except (OSError, yaml.YAMLError, TankError) as e:
        _fail(str(e))
    output.write_text(json.dumps(p, indent=2))
    t = Table(title=f"model tests at 1:{p['scale']:g} in {p['tank']}")
    for c in ("sea state", "kind", "H/Hs [m]", "T/Tp [s]", "duration [s]"):
        t.add_column(c)
    for s in p["sea_states"]:
        t.add_row(
            s["name"], s["kind"], f"{s['height']:.3g}", f"{s['period']:.3g}", f"{s['duration']:.4g}"
        )
    out.print(t)
    for v in p["violations"]:
        err.print(f"[bold red]beyond the tank:[/] {escape(v)}", highlight=False, soft_wrap=True)
    out.print(f"wrote {output}")
    if p["violations"]:
        raise typer.Exit(1)


@app.command("compare", epilog=CONVENTIONS_HELP)
def tank_compare(
    measured: Annotated[
        Path, typer.Argument(help="Record from 'posmoor tank import' (model scale)")
    ],
    scenario: Annotated[
        str, typer.Option(help="Model-scale scenario of the rig (vessel, database, mooring)")
    ] = "model-tank",
    heading_deg: Annotated[
        float, typer.Option(help="Relative wave heading (0 following, 180 head sea) [deg]")
    ] = 180.0,
    vessel: Annotated[str | None, typer.Option(help="Vessel file replacing the scenario's")] = None,
    linear: Annotated[
        bool,
        typer.Option(
            "--linear",
            help="Fast linear replay (the vessel's linear matrices and the mooring's "
            "linearisation) instead of the full engine",
        ),
    ] = False,
    output: Annotated[Path, typer.Option("-o", "--output", help="JSON report")] = Path(
        "tank-compare.json"
    ),
    plot: Annotated[
        Path | None, typer.Option(help="PNG: time series, spectra and H1 RAOs of both")
    ] = None,
) -> None:
    """Replay the measured wave elevation (deterministic reconstruction at the rig) or the
    measured initial offset of a decay test into a model-scale posmoor run of the scenario
    and compare: statistics, spectra, decay periods and damping, H1 RAOs with coherence and
    their resonance damping."""
    import xarray as xr

    from posmoor.scenario.loader import ScenarioError, load_scenario
    from posmoor.simulation.results import from_cf
    from posmoor.tank import compare as tc

    try:
        # a tank import or a posmoor run's CF-1.10 file (from_cf reads both)
        ds = from_cf(xr.load_dataset(measured, engine="h5netcdf"))
    except (OSError, ValueError) as e:
        _fail(f"{measured}: {e}")
    if float(ds.attrs.get("scale", 1.0)) == 1.0 and float(ds.attrs.get("model_scale", 1)) != 1:
        _fail(f"{measured}: imported at full scale; compare works at model scale")
    try:
        sc = load_scenario(scenario, None)
        report, series = tc.compare_record(
            ds, sc, heading_deg=heading_deg, linear=linear, vessel=vessel
        )
    except (ScenarioError, ValueError) as e:
        _fail(f"{measured} with scenario {scenario!r}: {e}")
    report = {"measured": str(measured), "scenario": scenario, **report}
    output.write_text(json.dumps(report, indent=2, default=float))
    out.print_json(json.dumps(report, default=float))
    out.print(f"wrote {output}")
    if plot is not None:
        from posmoor.tank.plots import plot_compare

        plot_compare(series, plot)
        out.print(f"wrote {plot}")
