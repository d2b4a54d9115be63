"""``posmoor stability`` and ``posmoor compare``: a Typer sub-app, thin (no physics here)."""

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
    help="Closed-loop stability and controller comparisons.\n\n" + CONVENTIONS_HELP,
    epilog=CONVENTIONS_HELP,
    no_args_is_help=True,
)

#: ``(scenario, plant) -> list of blocks`` used by ``compare``; None: the default of
#: :func:`posmoor.studies.compare.default_blocks_factory` (ideal thrusters, true states).
blocks_factory = None

out = Console()
err = Console(stderr=True)


def _fail(message: str, code: int = 2) -> None:
    err.print(f"[bold red]error:[/] {escape(message)}", highlight=False, soft_wrap=True)
    raise typer.Exit(code)


def _jsonable(obj):
    if isinstance(obj, float) and obj != obj:
        return None
    if isinstance(obj, dict):
        return {k: _jsonable(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [_jsonable(v) for v in obj]
    if isinstance(obj, float) and obj in (float("inf"), float("-inf")):
        return str(obj)
    return obj


@app.command(epilog=CONVENTIONS_HELP)
def stability(
    scenario: Annotated[
        str, typer.Argument(help="Built-in scenario name or YAML file")
    ] = "default",
    set_: Annotated[
        list[str] | None, typer.Option("--set", help="Override: key.path=value")
    ] = None,
    as_json: Annotated[bool, typer.Option("--json", help="Machine-readable output")] = False,
    plot: Annotated[
        Path | None, typer.Option(help="Write the root-locus PNG to this file (none unless asked)")
    ] = None,
    velocity_amplitude: Annotated[
        float, typer.Option(help="Velocity amplitude at which D_Q is linearised [m/s, rad/s]")
    ] = 0.0,
    thruster_lag: Annotated[
        float, typer.Option(help="First-order thruster time constant [s]; 0: none")
    ] = 0.0,
) -> None:
    """Closed-loop eigenvalues, D_total/G_total definiteness and the RPD sign verdict."""
    import numpy as np

    from posmoor.control.stability import plot_root_locus
    from posmoor.scenario.loader import ScenarioError, load_scenario
    from posmoor.simulation.stability import analyse_scenario

    try:
        sc = load_scenario(scenario, set_)
        report, model = analyse_scenario(sc, velocity_amplitude, thruster_lag)
    except ScenarioError as e:
        _fail(str(e))
    v = report["rpd"]
    d_dir = np.array(
        [
            [0.0, v["d_xq"]["gain_tested"] * v["d_xq"]["damping_sign"]],
            [v["d_yp"]["gain_tested"] * v["d_yp"]["damping_sign"], 0.0],
            [0.0, 0.0],
        ]
    )
    crit = max(
        abs(v["d_xq"]["destabilising_gain"]) / max(v["d_xq"]["gain_tested"], 1.0),
        abs(v["d_yp"]["destabilising_gain"]) / max(v["d_yp"]["gain_tested"], 1.0),
    )
    s_max = min(1.5 * crit, 10.0) if np.isfinite(crit) else 3.0
    png = plot  # files only where asked (issue 11): no PNG into the working folder by default
    if png is not None and png.is_dir():
        _fail(f"--plot {png} is a folder; allowed: a PNG file name")
    if png is not None and np.any(d_dir):
        kw = {"velocity_amplitude": velocity_amplitude, "thruster_time_constant": thruster_lag}
        plot_root_locus(model, d_dir, np.linspace(-s_max, s_max, 121), png, **kw)
        report["root_locus_png"] = str(png)
    if as_json:
        sys.stdout.write(json.dumps(_jsonable(report), indent=2) + "\n")
        return
    state = "[green]stable[/]" if report["stable"] else "[bold red]UNSTABLE[/]"
    out.print(
        f"scenario [bold]{escape(sc.name)}[/], mode {report['mode']}: {state}; thrusters "
        f"at l_z = {report['thruster_depth_m']:g} m (z down)"
    )
    for n in report["notes"]:
        out.print(f"  note: {escape(n)}")
    t = Table(
        "mode",
        "eigenvalue [1/s]",
        "damping ratio [-]",
        "natural period [s]",
        "without RPD: zeta [-]",
        title="closed-loop modes",
    )
    zero = {m["name"]: m for m in report["modes_without_rpd"]}
    for m in report["modes"]:
        z0 = zero.get(m["name"], {}).get("damping_ratio")
        t.add_row(
            escape(m["name"]),
            f"{m['real']:+.5f} {m['imag']:+.5f}j",
            f"{m['damping_ratio']:.4f}",
            f"{m['natural_period_s']:.1f}",
            "-" if z0 is None else f"{z0:.4f}",
        )
    out.print(t)
    g = report["gains"]
    out.print(
        "gains: K_p "
        + ", ".join(f"{x:.3g}" for x in g["Kp"])
        + "; K_d "
        + ", ".join(f"{x:.3g}" for x in g["Kd"])
        + "; K_i "
        + ", ".join(f"{x:.3g}" for x in g["Ki"])
        + escape(f"; d_xq {g['d_xq']:.3g}, d_yp {g['d_yp']:.3g} N s/rad (tau_rpd = +D_rpd [p, q])")
    )
    for key in ("D_total", "G_total"):
        d = report[key]
        ev = ", ".join(f"{x:.3g}" for x in d["symmetric_part_eigenvalues"])
        out.print(
            f"{key} (thesis eq. 3.30): symmetric part "
            f"{'positive definite' if d['positive_definite'] else 'NOT positive definite'}"
            f" (eigenvalues {ev}); {'symmetric' if d['symmetric'] else 'not symmetric'}"
        )
    for gain in ("d_yp", "d_xq"):
        r = v[gain]
        out.print(
            f"[bold]{gain}[/]: {escape(r['verdict'])}; zeta {r['mode']} "
            f"{r['zeta_at_zero']:.4f} at 0, {r['zeta_at_plus_gain']:.4f} at "
            f"+{r['gain_tested']:.3g}, {r['zeta_at_minus_gain']:.4f} at "
            f"-{r['gain_tested']:.3g}; slope {r['dzeta_per_gain']:.3g} (eigen-sensitivity "
            f"{r['dzeta_per_gain_sensitivity']:.3g}, energy estimate "
            f"{r['dzeta_per_gain_energy_estimate']:.3g}) per N s/rad"
        )
    if "root_locus_png" in report:
        out.print(f"root locus: {escape(report['root_locus_png'])}")


@app.command(epilog=CONVENTIONS_HELP)
def compare(
    scenario: Annotated[str, typer.Argument(help="Built-in scenario name or YAML file")],
    variant: Annotated[
        list[str],
        typer.Option(
            "--variant",
            help="name:key=value[,key=value] (e.g. rpd:control.mode=pid+rpd); "
            "repeat for each variant",
        ),
    ],
    set_: Annotated[
        list[str] | None, typer.Option("--set", help="Override for all variants")
    ] = None,
    output: Annotated[
        Path | None, typer.Option("-o", "--output", help="Folder (default posmoor-compare-NAME)")
    ] = None,
    duration: Annotated[float | None, typer.Option(help="Simulated time [s]")] = None,
) -> None:
    """Run variants on the same seed; print and write a table like thesis Table 4.4."""
    from posmoor.scenario.loader import ScenarioError
    from posmoor.simulation.engine import SimulationDiverged
    from posmoor.studies.compare import comparison_table, run_variants, write_comparison

    ov = list(set_ or [])
    if duration is not None:
        ov.append(f"duration={duration}")
    try:
        results = run_variants(
            scenario,
            variant,
            ov,
            blocks_factory,
            progress=lambda n: err.print(f"running {escape(n)} ..."),
        )
    except (ScenarioError, ValueError) as e:
        _fail(str(e))
    except SimulationDiverged as e:
        _fail(str(e), 3)
    rows = comparison_table(results)
    name = next(iter(results.values())).scenario.name
    outdir = output or Path(f"posmoor-compare-{name}")
    paths = write_comparison(rows, outdir, f"{name}: controller variants (same seed)")
    from posmoor.studies.compare import table_metrics

    seed = next(iter(results.values())).scenario.seed
    t = Table(
        "Parameter",
        *[escape(r["variant"]) for r in rows],
        "Unit",
        title=f"{escape(name)}: variants on seed {seed}",
    )
    for key, label, unit in table_metrics(rows):
        t.add_row(label, *[("-" if r[key] != r[key] else f"{r[key]:.4g}") for r in rows], unit)
    out.print(t)
    for k, p in paths.items():
        out.print(f"  {k}: {escape(str(p))}")
