"""``posmoor batch`` and ``posmoor operability``: batch runs and operability (thin CLI)."""

from __future__ import annotations

import json
import textwrap
from pathlib import Path
from typing import Annotated

import typer
from rich.console import Console
from rich.markup import escape
from rich.table import Table
from typer.core import TyperGroup

from posmoor.constants import CONVENTIONS_HELP


class _BatchGroup(TyperGroup):
    """``posmoor batch PLAN.yaml`` means ``posmoor batch run PLAN.yaml``."""

    def resolve_command(self, ctx, args):
        if args and args[0] not in self.commands and not args[0].startswith("-"):
            args = ["run", *args]
        return super().resolve_command(ctx, args)


app = typer.Typer(help="Batch runs and operability.\n\n" + CONVENTIONS_HELP, no_args_is_help=True)
batch_app = typer.Typer(
    cls=_BatchGroup,
    help="Batch runs of a plan (a base scenario and a product of overrides) on dask: "
    "posmoor batch PLAN.yaml | run PLAN | list | show NAME | status STORE.\n\n" + CONVENTIONS_HELP,
    epilog=CONVENTIONS_HELP,
    no_args_is_help=True,
)
app.add_typer(batch_app, name="batch")

out = Console()
err = Console(stderr=True)


def _fail(message: str, code: int = 2) -> None:
    err.print(f"[bold red]error:[/] {escape(message)}", highlight=False, soft_wrap=True)
    raise typer.Exit(code)


def _default_store(plan: str) -> Path:
    from posmoor.batch import load_plan

    return Path(f"posmoor-batch-{load_plan(plan)[0].name}")


_STORE = Annotated[
    Path | None, typer.Option("--store", help="Results store folder (default posmoor-batch-NAME)")
]
_SCHED = Annotated[
    str | None,
    typer.Option("--scheduler", help="Address of a running dask scheduler (tcp://host:8786)"),
]
_WORKERS = Annotated[
    int | None, typer.Option("--workers", help="LocalCluster worker processes (default: cores)")
]
_SERIAL = Annotated[bool, typer.Option("--serial", help="Run in this process, no cluster")]
_REPLACE = Annotated[
    bool,
    typer.Option("--replace-plan", help="Replace the store's manifest of a changed plan"),
]


def _run(plan, store, scheduler, workers, serial, replace_plan, quiet=False):
    from posmoor.batch import BatchError, run
    from posmoor.scenario.loader import ScenarioError

    try:
        store = store or _default_store(plan)
        rep = run(
            plan,
            store,
            scheduler=scheduler,
            workers=workers,
            serial=serial,
            progress=not quiet,
            replace_plan=replace_plan,
        )
    except (BatchError, ScenarioError) as e:
        _fail(str(e))
    out.print(
        f"plan {rep.plan}: {rep.total} cases, {rep.skipped} already in {rep.store}, "
        f"{len(rep.computed)} computed, {len(rep.failed)} failed, {rep.wall_s:.1f} s",
        highlight=False,
    )
    if rep.screened or rep.checked:
        out.print(
            f"  {len(rep.screened)} cases decided by the frequency-domain screen (clear of the "
            f"limits by the margin), not run in time domain; {len(rep.checked)} decided cases "
            f"run all the same as its check (table: {rep.store / 'screen'})",
            highlight=False,
        )
    for h, msg in rep.failed.items():
        err.print(f"  failed {h}: {escape(msg)}", highlight=False)
    return rep


@batch_app.command("run", epilog=CONVENTIONS_HELP)
def run_cmd(
    plan: Annotated[str, typer.Argument(help="Built-in plan name or plan YAML")],
    store: _STORE = None,
    scheduler: _SCHED = None,
    workers: _WORKERS = None,
    serial: _SERIAL = False,
    replace_plan: _REPLACE = False,
    screen_only: Annotated[
        bool,
        typer.Option(
            "--screen-only",
            help="Only the frequency-domain screen of every case: print the table and save "
            "it as CSV (--screen-output); no time domain",
        ),
    ] = False,
    screen_output: Annotated[
        Path | None,
        typer.Option("--screen-output", help="CSV of --screen-only (default NAME-screen.csv)"),
    ] = None,
) -> None:
    """Run the unfinished cases of a plan (a killed batch resumes where it stopped)."""
    if screen_only:
        _screen(plan, screen_output)
        return
    rep = _run(plan, store, scheduler, workers, serial, replace_plan)
    if rep.failed:
        raise typer.Exit(1)


def _screen(plan: str, output: Path | None) -> None:
    from posmoor.batch import BatchError
    from posmoor.batch.plan import expand, load_plan
    from posmoor.batch.screen import screen_plan, write_table
    from posmoor.scenario.loader import ScenarioError

    try:
        ex = expand(*load_plan(plan))
        rows = screen_plan(ex)
    except (BatchError, ScenarioError) as e:
        _fail(str(e))
    path = output or Path(f"{ex.plan.name}-screen.csv")
    write_table(rows, path)
    tab = Table(title=f"frequency-domain screen: {ex.plan.name} ({len(rows)} cases)")
    cols = [
        ("case", "label", "{}"),
        ("surge mean [m]", "surge_mean_m", "{:.2f}"),
        ("surge std [m]", "surge_std_m", "{:.2f}"),
        ("sway std [m]", "sway_std_m", "{:.2f}"),
        ("offset max [m]", "offset_max_m", "{:.1f}"),
        ("line", "line", "{}"),
        ("T mean [kN]", "tension_mean_kN", "{:.0f}"),
        ("T std [kN]", "tension_std_kN", "{:.0f}"),
        ("util max", "line_utilisation_max", "{:.3f}"),
        ("decision", "decision", "{}"),
    ]
    for name, _, _ in cols:
        tab.add_column(name)
    for r in rows:
        if "error" in r:
            tab.add_row(escape(r["label"]), *(["-"] * (len(cols) - 3)), escape(r["error"]), "run")
            continue
        tab.add_row(*(escape(f.format(r[k])) for _, k, f in cols))
    out.print(tab)
    n = {d: sum(r["decision"] == d for r in rows) for d in ("run", "pass", "fail")}
    from posmoor.batch.screen import screen_limits

    if not screen_limits(ex.plan):
        out.print("no limits (screen.limits or operability.criteria): every case runs")
    out.print(
        f"time domain needed for {n['run']} of {len(rows)} cases ({n['pass']} clear pass, "
        f"{n['fail']} clear fail); table written to {path}",
        highlight=False,
    )


@batch_app.command("list")
def list_cmd() -> None:
    """Built-in plans."""
    from posmoor.batch import builtin_names, load_plan

    t = Table("plan", "cases", "description")
    for n in builtin_names():
        p = load_plan(n)[0]
        size = 1
        for v in p.product.values():
            size *= len(v)
        size *= len(p.cases or [None])
        t.add_row(n, str(size), textwrap.shorten(p.description, 160, placeholder=" ..."))
    out.print(t)


@batch_app.command("show")
def show_cmd(name: Annotated[str, typer.Argument(help="Built-in plan name")]) -> None:
    """Print a built-in plan's YAML (to copy and edit)."""
    from posmoor.batch import BatchError, builtin_text

    try:
        print(builtin_text(name), end="")
    except BatchError as e:
        _fail(str(e))


@batch_app.command("status")
def status_cmd(
    store: Annotated[Path, typer.Argument(help="Results store folder")],
    plan: Annotated[str | None, typer.Option("--plan", help="Plan name in the store")] = None,
) -> None:
    """Cases done, failed and unfinished in a store."""
    from posmoor.batch import BatchError, open_store

    try:
        ds = open_store(store, plan)
    except BatchError as e:
        _fail(str(e))
    a = ds.attrs
    out.print(
        f"plan {a['plan']} v{a['plan_version']}: {a['n_cases']} cases, {a['n_done']} done, "
        f"{a['n_failed']} failed, {a['n_screened']} screened (frequency domain), "
        f"{a['n_cases'] - a['n_done'] - a['n_failed'] - a['n_screened']} unfinished",
        highlight=False,
    )


@app.command(epilog=CONVENTIONS_HELP)
def operability(
    plan: Annotated[str, typer.Argument(help="Plan with an operability section (name or YAML)")],
    store: _STORE = None,
    output: Annotated[
        Path | None,
        typer.Option("-o", "--output", help="Plots and JSON (default STORE/operability)"),
    ] = None,
    scheduler: _SCHED = None,
    workers: _WORKERS = None,
    serial: _SERIAL = False,
    replace_plan: _REPLACE = False,
    as_json: Annotated[bool, typer.Option("--json", help="Machine-readable output")] = False,
    no_run: Annotated[
        bool,
        typer.Option(
            "--no-run",
            help="Judge the cases already in the store; cells none of whose seeds has run "
            "are not judged",
        ),
    ] = False,
) -> None:
    """Run (or resume) a plan, then judge each sea state, heading and mode against the criteria.

    Prints the limiting Hs per heading and mode, the operability weighted by the site's
    scatter and sectors, the weather-window probabilities and the annual fuel; writes
    operability.json and the plots.
    """
    from posmoor.analysis.operability import evaluate, plot
    from posmoor.batch import BatchError, hotel_fuel_per_day, load_plan, open_store

    try:
        p = load_plan(plan)[0]
    except BatchError as e:
        _fail(str(e))
    if p.operability is None:
        _fail(
            f"plan '{p.name}' has no operability section (see posmoor batch show "
            "operability-north-sea)"
        )
    store = store or _default_store(plan)
    if not no_run:
        _run(plan, store, scheduler, workers, serial, replace_plan, quiet=as_json)
    else:  # record the plan's manifest so that the cases already stored can be opened
        from posmoor.batch import expand
        from posmoor.batch.store import Store

        try:
            Store(store).register(expand(*load_plan(plan)), replace=replace_plan)
        except BatchError as e:
            _fail(str(e))
    ds = open_store(store, p.name)
    duration = float(load_plan_duration(plan))
    try:
        res = evaluate(ds, p.operability, duration, hotel_fuel_per_day(plan))
    except ValueError as e:
        _fail(str(e))
    outdir = output or Path(store) / "operability"
    outdir.mkdir(parents=True, exist_ok=True)
    summ = res.summary()
    (outdir / "operability.json").write_text(json.dumps(summ, indent=2))
    files = plot(res, outdir)
    if as_json:
        print(json.dumps(summ, indent=2))
        return
    t = Table(
        "mode",
        "operability",
        "hours/year",
        "limiting Hs per heading [m]",
        "fuel [t/y]",
        "of it hotel load",
        "screened cells",
    )
    for m, d in summ["modes"].items():
        lim = ", ".join(f"{h}: {v:.1f}" for h, v in d["hs_limit_m"].items())
        t.add_row(
            m,
            f"{100 * d['operability']:.1f} %",
            f"{d['hours_per_year']:.0f}",
            lim,
            f"{d['fuel_tonnes_per_year']:.0f}",
            "-"
            if d.get("hotel_fuel_tonnes_per_year") is None
            else f"{d['hotel_fuel_tonnes_per_year']:.0f}",
            f"{d['screened_cells']} of {d['cells']}",
        )
    if any(d.get("judged_cells", d["cells"]) < d["cells"] for d in summ["modes"].values()):
        out.print(
            "not every cell has run: "
            + ", ".join(
                f"{m} {d['judged_cells']} of {d['cells']}" for m, d in summ["modes"].items()
            )
            + " judged (nan: a limit the cells run do not determine)",
            highlight=False,
        )
    out.print(t)
    chk = [d for d in summ["modes"].values() if d.get("screen_checked_cells")]
    if chk:
        n_chk = sum(d["screen_checked_cells"] for d in chk)
        n_ok = sum(d["screen_check_agrees"] for d in chk)
        out.print(
            f"screen check: {n_ok} of {n_chk} screen-decided cells run in time domain got "
            "the screen's verdict",
            highlight=False,
        )
    sup = {m: d for m, d in summ["modes"].items() if "supervisor_modes" in d}
    if sup:
        ts = Table("mode", "supervisor mode", "hours/year", "fuel [t/y]", "of it hotel load")
        for m, d in sup.items():
            for q, v in d["supervisor_modes"].items():
                hotel = v.get("hotel_fuel_tonnes_per_year")
                ts.add_row(
                    m,
                    q,
                    f"{v['hours_per_year']:.0f}",
                    f"{v['fuel_tonnes_per_year']:.0f}",
                    "-" if hotel is None else f"{hotel:.0f}",
                )
        out.print(ts)
    if any(d["screened_cells"] for d in summ["modes"].values()):
        out.print(
            "screened cells: sea state x heading judged by the frequency-domain screen "
            "(clear of every limit by the plan's screen margin), not run in time domain",
            highlight=False,
        )
    out.print(f"written: {outdir / 'operability.json'}, " + ", ".join(f.name for f in files))


def load_plan_duration(plan: str) -> float:
    """Recorded duration of the plan's cases (duration - transient) [s], one for all cases."""
    from posmoor.batch import expand, load_plan

    ex = expand(*load_plan(plan))
    durs = {float(c.scenario.duration) - ex.plan.transient for c in ex.cases}
    if len(durs) != 1:
        raise typer.BadParameter(f"cases of different durations {sorted(durs)}: not supported")
    return durs.pop()
