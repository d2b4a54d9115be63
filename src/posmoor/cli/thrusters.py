"""``posmoor thrusters [VESSEL]``: the thruster configuration of a vessel. Thin: no physics."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Annotated

import typer
from rich.console import Console

from posmoor.constants import CONVENTIONS_HELP

app = typer.Typer(
    help="Thruster configuration of a vessel: plan view, configuration matrix T(alpha) and "
    "the attainable force envelope, intact and with the worst single failure.\n\n"
    + CONVENTIONS_HELP,
    epilog=CONVENTIONS_HELP,
    add_completion=False,
)

out = Console()
err = Console(stderr=True)


# a group with no subcommands: options may follow the VESSEL argument
@app.callback(
    invoke_without_command=True,
    epilog=CONVENTIONS_HELP,
    context_settings={"allow_interspersed_args": True},
    subcommand_metavar="",
)
def thrusters(
    vessel: Annotated[
        str, typer.Argument(help="Built-in vessel name or vessel YAML path")
    ] = "cyberrig1",
    output: Annotated[
        Path | None,
        typer.Option(
            "-o", "--output", help="Folder for the PNGs (default posmoor-thrusters-VESSEL)"
        ),
    ] = None,
    scale: Annotated[
        float | None,
        typer.Option(
            help="Froude scale to show the thrusters at (1 full scale, 100 for 1:100); default "
            "the vessel file's"
        ),
    ] = None,
    directions: Annotated[
        int, typer.Option(help="Directions of the capability envelope over 360 deg", min=4, max=720)
    ] = 72,
    envelope: Annotated[bool, typer.Option(help="Compute the capability envelope")] = True,
    plots: Annotated[bool, typer.Option(help="Write the PNGs")] = True,
    as_json: Annotated[bool, typer.Option("--json", help="Machine-readable output")] = False,
) -> None:
    """Show a vessel's thrusters: plan view (PNG), T(alpha) at the installed angles, and the
    largest horizontal force against direction with zero yaw moment (LP), intact and with
    the worst single thruster failure (polar PNG). Force directions are in the body frame,
    degrees from forward (x) towards starboard (y)."""
    import math

    from posmoor.thrusters.capability import capability_envelope
    from posmoor.thrusters.config import ThrustersConfig, resolve_thrusters
    from posmoor.thrusters.report import (
        configuration_report,
        format_configuration_matrix,
        plot_envelope,
        plot_layout,
    )
    from posmoor.vessel.io import load_vessel
    from posmoor.vessel.scaling import scale_vessel

    try:
        v = load_vessel(vessel)
        if scale is not None and scale != v.scale:
            if not (math.isfinite(scale) and 1.0 <= scale <= 1000.0):
                raise ValueError(f"--scale = {scale}; allowed: 1 to 1000")
            rho = 1000.0 if scale > 1.0 else 1025.0
            v = scale_vessel(v, v.scale / scale, rho)
        th = resolve_thrusters(ThrustersConfig(), v)
    except ValueError as e:
        err.print(f"[bold red]error:[/] {e}", highlight=False, soft_wrap=True)
        raise typer.Exit(2) from None
    env = capability_envelope(th, n_directions=directions) if envelope else None
    report = configuration_report(th, env, v.name, float(v.scale))
    files = []
    if plots:
        outdir = output or Path(f"posmoor-thrusters-{v.name}")
        files.append(
            plot_layout(
                th,
                outdir / "thrusters_layout.png",
                f"{v.name}: thrusters, plan view (scale {v.scale:g})",
            )
        )
        if env is not None:
            files.append(
                plot_envelope(
                    env,
                    outdir / "thrusters_capability.png",
                    f"{v.name}: attainable force [MN], zero yaw moment",
                )
            )
    report["files"] = [str(f) for f in files]
    if as_json:
        print(json.dumps(report, indent=2))
        return
    out.print(
        f"[bold]{v.name}[/]: {len(th)} thrusters, scale {v.scale:g} "
        f"(body frame, z down; angles from x towards y)"
    )
    for t in report["thrusters"]:
        x, y, z = t["position_m"]
        out.print(
            f"  T{t['number']}: ({x:g}, {y:g}, {z:g}) m, alpha0 {t['alpha0_deg']:g} deg, "
            f"capacity {t['capacity_N'] / 1e3:.0f} kN",
            highlight=False,
        )
    out.print("T(alpha0), thesis eq. 2.31 (columns: load per unit thrust):")
    out.print(format_configuration_matrix(th), highlight=False, soft_wrap=True)
    if env is not None:
        c = report["capability"]
        out.print(
            f"capability: intact {c['min_intact_N'] / 1e6:.2f} to "
            f"{env.intact.max() / 1e6:.2f} MN; worst single failure (thruster "
            f"{c['worst_overall_thruster']}) down to "
            f"{c['min_worst_single_failure_N'] / 1e6:.2f} MN",
            highlight=False,
        )
    for f in files:
        out.print(f"  wrote {f}")
