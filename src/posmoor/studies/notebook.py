"""Studies as Jupytext notebooks rendered into documentation pages.

A study is a Markdown notebook (Jupytext's ``md`` format: Markdown prose, ```` ```python ````
blocks as code cells) in the repository's ``studies/`` folder. Rendering runs its code cells
in order, in one namespace, with the notebook's folder as the working folder (as Jupyter
does), then fills the ``{{ expression }}`` placeholders of the Markdown cells from the names
the code defined, so an introduction may quote a total computed further down
(:func:`posmoor.studies.pages.render_string`: Jinja2, an undefined name is an error, no HTML
escaping; Python's builtins such as ``format`` are available). The page is the notebook
written back by Jupytext with the numbers filled in: prose, code cells and tables, without
the Jupytext header. Jupytext reads and writes the cells, so the page keeps the notebook's
Markdown as it is, blank lines included.

The first code cell holds the parameters (papermill's convention; a cell tagged
``parameters`` takes precedence): :func:`render` and :func:`run_code` assign the given
overrides right after it, each checked against the names that cell assigns before anything
runs. A rendered page keeps its code cells, so a test can run a page's own code on the
committed data or on a short case (:func:`page_code`, :func:`run_code`) without reading the
notebook.
"""

from __future__ import annotations

import builtins
import contextlib
import os
from collections.abc import Iterator, Mapping
from pathlib import Path
from typing import Any

__all__ = ["page_code", "render", "render_text", "run_code"]


@contextlib.contextmanager
def _working_folder(folder: Path) -> Iterator[None]:
    old = Path.cwd()
    os.chdir(folder)
    try:
        yield
    finally:
        os.chdir(old)


def _parameters_cell(code_cells: list[Any]) -> int | None:
    """Index of the parameters cell: the one tagged ``parameters``, else the first."""
    for i, cell in enumerate(code_cells):
        if "parameters" in cell.get("metadata", {}).get("tags", []):
            return i
    return 0 if code_cells else None


def _check_overrides(names: Mapping[str, object], parameters: str) -> None:
    """Every override must name a parameter the cell assigns (a typo would be ignored)."""
    import ast

    assigned = {
        t.id
        for node in ast.parse(parameters).body
        if isinstance(node, ast.Assign | ast.AnnAssign)
        for t in (node.targets if isinstance(node, ast.Assign) else [node.target])
        if isinstance(t, ast.Name)
    }
    unknown = sorted(set(names) - assigned)
    if unknown:
        raise ValueError(
            f"parameter {', '.join(unknown)} is not set in the notebook's parameters cell; "
            f"allowed: {', '.join(sorted(assigned)) or 'none'}"
        )


def _execute(
    cells: list[Any],
    parameters: Mapping[str, object] | None,
    source: str,
    markdown: bool,
) -> dict[str, Any]:
    """Run the code cells; then, when ``markdown``, fill the Markdown cells' placeholders in
    place from the names the code defined."""
    from posmoor.studies.pages import render_string

    code_cells = [(k, c) for k, c in enumerate(cells) if c.cell_type == "code"]
    at = _parameters_cell([c for _, c in code_cells])
    if parameters:  # checked before anything runs
        if at is None:
            raise ValueError(f"{source}: no code cell takes the parameters {sorted(parameters)}")
        _check_overrides(parameters, code_cells[at][1].source)
    scope: dict[str, Any] = {"__name__": "__study__"}
    for i, (k, cell) in enumerate(code_cells):  # k + 1: the cell's number in the notebook
        code = compile(cell.source, f"{source}, cell {k + 1} (code)", "exec")
        exec(code, scope)  # noqa: S102 - the study's own code, run as Jupyter would
        if parameters and i == at:
            scope.update(parameters)
    if markdown:  # Python's builtins (format, max, ...) are names the prose may use
        names = {**vars(builtins), **scope}
        for k, cell in enumerate(cells):
            if cell.cell_type != "markdown":
                continue
            try:
                cell.source = render_string(cell.source, names)
            except Exception as err:
                raise RuntimeError(f"{source}, cell {k + 1} (Markdown): {err}") from err
    return scope


def render_text(
    text: str,
    folder: str | os.PathLike[str] = ".",
    parameters: Mapping[str, object] | None = None,
    source: str = "<notebook>",
) -> str:
    """The page of a Markdown notebook given as text (see the module notes).

    Parameters
    ----------
    text : str
        The notebook (Jupytext ``md`` format).
    folder : path-like
        Working folder while its code runs (the notebook's own folder).
    parameters : mapping, optional
        Values assigned after the parameters cell; each must be a name that cell assigns.
    source : str
        Name in error messages.

    Returns
    -------
    str
        The page: the notebook's Markdown with the placeholders filled in and its code cells,
        without Jupytext's YAML header.
    """
    import jupytext  # the `studies` extra

    nb = jupytext.reads(text, fmt="md")
    with _working_folder(Path(folder)):
        _execute(nb.cells, parameters, source, markdown=True)
    nb.metadata = {"jupytext": {"notebook_metadata_filter": "-all"}}  # a page: no header
    page = str(jupytext.writes(nb, fmt="md"))
    return page if page.endswith("\n") else page + "\n"


def render(notebook: str | os.PathLike[str], parameters: Mapping[str, object] | None = None) -> str:
    """The page of the notebook file ``notebook`` (:func:`render_text`, in its folder)."""
    path = Path(notebook)
    return render_text(
        path.read_text(encoding="utf-8"), path.resolve().parent, parameters, source=str(path)
    )


def page_code(page: str) -> list[str]:
    """The code cells of a notebook or a rendered page, in order."""
    import jupytext

    return [c.source for c in jupytext.reads(page, fmt="md").cells if c.cell_type == "code"]


def run_code(
    page: str,
    parameters: Mapping[str, object] | None = None,
    folder: str | os.PathLike[str] = ".",
    source: str = "<page>",
) -> dict[str, Any]:
    """Run the code cells of a notebook or rendered page; returns the namespace.

    Parameters
    ----------
    page : str
        Notebook or page text (Jupytext ``md`` format).
    parameters : mapping, optional
        Assigned after the first code cell (the parameters cell).
    folder : path-like
        Working folder while the code runs.
    source : str
        Name in error messages.
    """
    import jupytext

    nb = jupytext.reads(page, fmt="md")
    with _working_folder(Path(folder)):
        return _execute(nb.cells, parameters, source, markdown=False)
