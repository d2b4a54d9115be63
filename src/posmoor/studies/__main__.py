"""``python -m posmoor.studies render NOTEBOOK -o PAGE``: a study notebook into its page.

    python -m posmoor.studies render studies/reliability-study.md -o docs/reliability-study.md
    python -m posmoor.studies render studies/closed-loop-study.md -o docs/closed-loop-study.md \\
        --set 'RUN=("full", "model", "stability")'        # reruns the simulations first
    python -m posmoor.studies render studies/closed-loop-study.md -o docs/closed-loop-study.md \\
        --check                                           # the page is up to date?

``--set NAME=VALUE`` assigns a parameter after the notebook's parameters cell (the value is a
Python literal, else a string); ``--check`` renders and compares with PAGE instead of writing
it (exit 1 and a diff when they differ). Rendering from the committed results runs no
simulation.
"""

from __future__ import annotations

import ast
import difflib
import sys
from pathlib import Path
from typing import Annotated

import typer

app = typer.Typer(add_completion=False, help=__doc__.splitlines()[0] if __doc__ else None)


@app.callback()
def _main() -> None:
    """Study notebooks (studies/*.md) rendered into their documentation pages."""


def parse_set(items: list[str] | None) -> dict[str, object]:
    """``NAME=VALUE`` items -> {NAME: value}; the value is a Python literal, else a string.

    Raises
    ------
    typer.BadParameter
        An item without ``=`` or with an empty or non-identifier name.
    """
    out: dict[str, object] = {}
    for item in items or []:
        name, eq, text = item.partition("=")
        name = name.strip()
        if not eq or not name.isidentifier():
            raise typer.BadParameter(
                f"--set {item!r}: give NAME=VALUE with NAME a parameter of the notebook "
                "(e.g. RUN=True, DURATION=60)"
            )
        try:
            out[name] = ast.literal_eval(text.strip())
        except (ValueError, SyntaxError):
            out[name] = text.strip()
    return out


@app.command()
def render(
    notebook: Annotated[Path, typer.Argument(help="Study notebook (studies/*.md)")],
    out: Annotated[Path, typer.Option("--out", "-o", help="Page to write (docs/*.md)")],
    set_: Annotated[
        list[str] | None, typer.Option("--set", help="Parameter: NAME=VALUE (repeatable)")
    ] = None,
    check: Annotated[
        bool, typer.Option(help="Compare with OUT instead of writing it (exit 1 if different)")
    ] = False,
) -> None:
    """Run the notebook's code and write its page with the numbers filled in."""
    from posmoor.studies.notebook import render as render_notebook

    if not notebook.is_file():
        raise typer.BadParameter(f"{notebook}: no such notebook", param_hint="NOTEBOOK")
    parameters = parse_set(set_)
    try:
        page = render_notebook(notebook, parameters)
    except ValueError as err:  # a parameter the notebook does not have
        if parameters and "parameters cell" in str(err):
            raise typer.BadParameter(str(err), param_hint="--set") from None
        raise
    except RuntimeError as err:  # the prose names a number the code did not make
        typer.echo(f"error: {err}", err=True)
        raise typer.Exit(1) from None
    if check:
        old = out.read_text(encoding="utf-8") if out.is_file() else ""
        if old != page:
            sys.stdout.writelines(
                difflib.unified_diff(
                    old.splitlines(True), page.splitlines(True), str(out), f"{notebook} rendered"
                )
            )
            raise typer.Exit(1)
        typer.echo(f"{out}: up to date with {notebook}")
        return
    out.write_text(page, encoding="utf-8")
    typer.echo(f"wrote {out}")


if __name__ == "__main__":
    app()
