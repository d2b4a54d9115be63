"""``posmoor hydro fit-radiation``: a Typer sub-app, thin (no physics here)."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer
from rich.console import Console
from rich.markup import escape
from rich.table import Table

from posmoor.constants import CONVENTIONS_HELP

app = typer.Typer(help="Hydrodynamic database tools.", no_args_is_help=True)
out = Console()
err = Console(stderr=True)


def _fail(message: str, code: int = 2) -> None:
    err.print(f"[bold red]error:[/] {escape(message)}", highlight=False, soft_wrap=True)
    raise typer.Exit(code)


@app.command("fit-radiation", epilog=CONVENTIONS_HELP)
def fit_radiation_cmd(
    database: Annotated[
        str, typer.Argument(help="Built-in database name, posmoor .nc file or WAMIT stem")
    ],
    output: Annotated[
        Path, typer.Option("-o", "--output", help="NetCDF file to write (database + fit)")
    ],
    tol: Annotated[
        float, typer.Option(help="Relative tolerance of the order selection, 0 < tol < 1")
    ] = 0.02,
    max_order: Annotated[int, typer.Option(help="Largest number of states per DOF pair")] = 20,
) -> None:
    """Fit the state-space fluid-memory model K(jw) = B(w) + jw (A(w) - A_inf) per DOF pair
    (stable, passive, A(0) kept), store it and A_inf with the database, print the orders and
    errors."""
    import numpy as np

    from posmoor.hydro import load_database, save
    from posmoor.hydro.radiation import DOF, RadiationFitError, fit_radiation, passivity_grid

    try:
        db = load_database(database)
    except (FileNotFoundError, ValueError) as e:
        _fail(str(e))
    try:
        model = fit_radiation(db, tol=tol, max_order=max_order)
    except RadiationFitError as e:
        _fail(str(e))
    db.radiation = model
    if db.added_mass_inf is None:
        db.added_mass_inf = model.added_mass_inf
    save(db, output)
    t = Table(title=f"radiation fit ({model.attrs.get('added_mass_inf_source')} A_inf)")
    for c in ("DOF pair", "states", "max err A [%]", "max err B [%]"):
        t.add_column(c)
    for p in model.pairs:
        t.add_row(
            f"{DOF[p.i]}-{DOF[p.j]}",
            str(p.order),
            f"{100 * p.error_A:.2f}",
            f"{100 * p.error_B:.2f}",
        )
    out.print(t)
    grid = passivity_grid(np.array(model.omega_range))
    out.print(
        f"states {model.n_states}; largest pole real part {model.max_real_pole():.3g} 1/s; "
        f"passivity margin {model.passivity_margin(grid):.2g}; wrote {output}"
    )


rao_app = typer.Typer(help="Frequency-domain response.", no_args_is_help=True)


@rao_app.command("rao", epilog=CONVENTIONS_HELP)
def rao_cmd(
    scenario: Annotated[str, typer.Argument(help="Built-in scenario name or YAML file")],
    output: Annotated[Path, typer.Option("-o", "--output", help="Output folder")] = Path(
        "posmoor-rao"
    ),
    controller: Annotated[
        bool, typer.Option(help="Include the linearised PID + RPD (true states)")
    ] = False,
    added_mass: Annotated[
        str, typer.Option(help="'database' (A(omega)) or 'vessel' (the plant's constant M_A)")
    ] = "database",
    plot: Annotated[bool, typer.Option(help="Write rao.png")] = True,
) -> None:
    """RAOs of the moored rig (mooring linearised) and its response spectra in the scenario's
    sea state: rao.nc, rao.png and a table of significant responses (4 sqrt m0)."""
    from posmoor.analysis.rao import plot_rao
    from posmoor.scenario.loader import ScenarioError, load_scenario
    from posmoor.simulation.rao import scenario_rao

    try:
        sc = load_scenario(scenario, None)
    except ScenarioError as e:
        _fail(str(e))
    try:
        ds = scenario_rao(sc, controller=controller, added_mass=added_mass)
    except (ValueError, ScenarioError) as e:
        _fail(str(e))
    output.mkdir(parents=True, exist_ok=True)
    ds.to_netcdf(output / "rao.nc", engine="h5netcdf")
    if plot:
        plot_rao(ds).savefig(output / "rao.png", dpi=110)
    t = Table(title=f"{sc.name}: relative heading {ds.attrs['relative_heading_deg']:.0f} deg")
    for c in ("DOF", "peak RAO", "at period [s]", "significant response"):
        t.add_column(c)
    w = ds["omega"].values
    for k, d in enumerate(ds["dof"].values):
        r = ds["rao"].sel(dof=d).values
        i = int(r.argmax())
        f, u = (57.29577951308232, "deg") if k >= 3 else (1.0, "m")
        t.add_row(
            str(d),
            f"{r[i] * f:.3g} {u}/m",
            f"{2 * 3.141592653589793 / w[i]:.3g}",
            f"{float(ds['significant_response'].sel(dof=d)) * f:.3g} {u}",
        )
    out.print(t)
    out.print(f"wrote {output / 'rao.nc'}" + (f", {output / 'rao.png'}" if plot else ""))
