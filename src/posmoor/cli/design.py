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


CHECK_HELP = (
    "Code checks of a spread mooring (DNV-OS-E301; ISO 19901-7 or API RP 2SK with --standard): "
    "per line ULS (T_d = gamma_mean T_mean + "
    "gamma_dyn T_dyn, T_dyn from the most probable maximum over the seeds, against S_C = 0.95 "
    "MBL after corrosion), ALS (a line broken), anchor loads and uplift, offsets, thruster "
    "assistance (thrust needed against the thrust the notation credits) and FLS (rainflow, T-N "
    "curves, Miner, design fatigue factor). PLAN_OR_RESULTS is a check plan (YAML) or results "
    "of several seeds of one sea state (posmoor run folders or results.nc). Every factor is "
    "cited; 'check' marks values to verify against the edition in force. Exit code 1 when a "
    "check fails."
)


@app.command(name="check", help=CHECK_HELP + "\n\n" + CONVENTIONS_HELP, epilog=CONVENTIONS_HELP)
def check(
    plan_or_results: list[str] = typer.Argument(..., help="Plan YAML, or results of seeds"),  # noqa: B008
    consequence_class: int = typer.Option(2, "--cc", help="DNV consequence class (1 or 2)"),
    standard: str | None = typer.Option(
        None,
        help="Factor set: dnv (DNV-OS-E301, partial factors; default), iso (ISO 19901-7) or "
        "api (API RP 2SK), working stress; overrides the plan's 'standard'",
    ),
    life: float = typer.Option(20.0, help="Design life [years]"),
    offset_limit: float | None = typer.Option(None, help="Allowed horizontal offset [m]"),
    fls: bool = typer.Option(
        False, help="Also FLS with the results as the only sea state (probability 1)"
    ),
    skip: float = typer.Option(0.0, help="Start-up time dropped from each record [s]"),
    as_json: bool = typer.Option(False, "--json", help="Machine-readable output"),
    plot: Path | None = typer.Option(None, help="Write the utilisation bar chart (PNG)"),  # noqa: B008
) -> None:
    """Code checks of a mooring from results or a plan."""
    import json
    import sys

    from posmoor.design.checks import (
        CheckPlan,
        load_plan,
        load_results,
        plot_utilisation,
        run_checks,
    )
    from posmoor.design.standards import get_standard, partial_factors

    try:
        std = get_standard(standard) if standard is not None else None
        first = Path(plan_or_results[0])
        if first.suffix in (".yaml", ".yml"):
            if len(plan_or_results) > 1:
                _fail("give one plan YAML, or results files (not both)")
            plan = load_plan(first)
        else:
            partial_factors("ULS", consequence_class)
            rs = load_results(plan_or_results, "results", skip)
            plan = CheckPlan(
                uls=rs, consequence_class=consequence_class, design_life=life,
                offset_limit=offset_limit, fls=[(rs, 1.0)] if fls else [],
            )  # fmt: skip
        if std is not None:
            plan.standard = std.key
        res = run_checks(plan)
    except (ValueError, FileNotFoundError, OSError) as e:
        _fail(str(e))
    if plot is not None:
        plot_utilisation(res, plot)
    if as_json:
        sys.stdout.write(json.dumps(_plain(res), indent=2) + "\n")
    else:
        out.print(format_checks(res), highlight=False, soft_wrap=True)
    if res.get("pass") is False:
        raise typer.Exit(1)


def _plain(x):
    import math

    import numpy as np

    if isinstance(x, dict):
        return {k: _plain(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_plain(v) for v in x]
    if isinstance(x, (np.floating, float)):
        return float(x) if math.isfinite(x) else None
    if isinstance(x, np.integer):
        return int(x)
    if isinstance(x, np.bool_):
        return bool(x)
    return x


def format_checks(res: dict) -> str:
    """Plain-text table of a ``run_checks`` result."""
    cc = (f", consequence class {res['consequence_class']}"
          if res.get("standard_key", "dnv") == "dnv" else ", working stress")  # fmt: skip
    lines = [f"Code checks ({res['standard']}){cc}, "
             f"design life {res['design_life_years']:g} years"]  # fmt: skip

    def ok(b):
        return "pass" if b else "FAIL"

    if "uls" in res:
        lines.append("ULS (intact):  line  T_mean kN  T_MPM kN  T_d kN  S_C kN  util")
        for r in res["uls"]:
            lines.append(
                f"  {r['line']:>4} {r['t_mean'] / 1e3:10.0f} {r['t_mpm'] / 1e3:9.0f} "
                f"{r['t_d'] / 1e3:7.0f} {r['s_c'] / 1e3:7.0f} {r['utilisation']:6.3f} "
                f"{ok(r['pass'])}"
            )
        r0 = res["uls"][0]
        lines.append("  factors: " + "; ".join(r0["factors"]))
        lines.append(f"  extremes: {r0['extreme_method']}; most loaded line "
                     f"{res['most_loaded_line']}")  # fmt: skip
    for a in res.get("als", []):
        lines.append(f"ALS (line {a['broken']} broken, {a['label']}):")
        for r in a["lines"]:
            lines.append(
                f"  {r['line']:>4} T_d {r['t_d'] / 1e3:7.0f} kN  S_C {r['s_c'] / 1e3:7.0f} kN  "
                f"{r['utilisation']:6.3f} {ok(r['pass'])}"
            )
    for r in res.get("anchors", []):
        lines.append(
            f"Anchor {r['line']}: H {r['h_anchor'] / 1e3:.0f} kN, V {r['v_anchor'] / 1e3:.0f} kN, "
            f"uplift {r['uplift_angle_deg']:.1f} deg {ok(r['pass'])}"
        )
    if "offset" in res:
        o = res["offset"]
        lim = "" if o["limit"] is None else f" (limit {o['limit']:g} m: {ok(o['pass'])})"
        lines.append(f"Offset: mean {o['mean']:.1f} m, MPM {o['mpm']:.1f} m{lim}")
    ta = res.get("thruster_assistance")
    if ta:
        lines.append(f"Thruster assistance {ta.get('notation')}: credit {ta.get('credit')}")
        crit = [("ULS", ta.get("ULS"))] + [
            (f"ALS line {a['broken']} broken", a.get("thruster_assistance"))
            for a in res.get("als", [])
        ]
        for name, c in crit:
            if c is None:
                continue
            used = c.get("thrust_used_mean")
            lines.append(
                f"  {name}: mean thrust needed {c['thrust_needed'] / 1e3:.0f} kN"
                + ("" if used is None else f", used in the runs {used / 1e3:.0f} kN")
                + ("" if ta.get("credited_thrust") is None
                   else f", credited {ta['credited_thrust'] / 1e3:.0f} kN")
                + (f" {ok(c['pass'])}" if "pass" in c else "")
            )  # fmt: skip
    if "fls" in res:
        lines.append(f"FLS (DFF {res['design_fatigue_factor']}):")
        sc = res.get("fls_scatter")
        if sc:
            lines.append(f"  over the scatter diagram of {sc['source']}:")
            for b in sc["blocks"]:
                lines.append(
                    f"    block Hs {b['hs']:g} m Tp {b['tp']:g} s: {b['bins']} bins, "
                    f"P {b['probability']:.4f}"
                )
        for c in res.get("tn_curves", []):
            lines.append(f"  T-N {c}")
        for r in res["fls"]:
            lines.append(
                f"  line {r['line']} segment {r['segment']} {r['kind']:20s} D/yr "
                f"{r['damage_per_year']:.3g}  life {r['fatigue_life_years']:.3g} yr  "
                f"{r['utilisation']:.3f} {ok(r['pass'])}"
            )
    lines += [f"NOTE: {n}" for n in res["notes"]]
    lines.append(f"NOTE: {res['checks_marked']}")
    lines.append(f"Verdict: {'pass' if res['pass'] else 'FAIL'}")
    return "\n".join(lines)


REPORT_HELP = (
    "Requirements report of a POSMOOR design as one HTML file with its plots embedded: site, "
    "metocean (the stated design storm), spread (plan view, line compositions, pretensions), "
    "static and dynamic analysis, the code checks, the thruster-assistance requirement and the "
    "Froude-scaled model-test requirements against the MCLab tank (thesis: 40 x 6.45 x 1.5 m, "
    "Hs < 0.15 m, T 0.6-1.5 s), each with pass/fail. PLAN is a YAML file (see "
    "posmoor.report.html)."
)


@app.command(name="report", help=REPORT_HELP + "\n\n" + CONVENTIONS_HELP, epilog=CONVENTIONS_HELP)
def report(
    plan: Path = typer.Argument(..., help="Report plan YAML"),  # noqa: B008
    output: Path = typer.Option(Path("report"), "-o", "--output", help="Output folder"),  # noqa: B008
) -> None:
    """HTML requirements report of a design plan."""
    from posmoor.mooring.system import MooringError
    from posmoor.report.html import build_report

    try:
        path = build_report(plan, output)
    except (MooringError, ValueError, FileNotFoundError, OSError) as e:
        _fail(str(e))
    out.print(f"report written to {path}", highlight=False)
