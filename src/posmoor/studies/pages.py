"""Rendering a study's page: its prose (a Jinja2 Markdown template) with its numbers filled in.

The studies in the repository's ``studies/`` folder keep their prose in Markdown templates
beside the script (``studies/<name>.md.j2``) and render them into ``docs/``. Undefined names
are an error (``jinja2.StrictUndefined``), so a page never shows an empty cell for a number
the run did not produce.
"""

from __future__ import annotations

from pathlib import Path

__all__ = ["render_template", "table_sections"]


def render_template(folder: str | Path, name: str, **context: object) -> str:
    """The template ``folder/name`` rendered with ``context``; Markdown, so no HTML escaping.

    Parameters
    ----------
    folder : str or Path
        Folder of the template (a study's own folder).
    name : str
        File name, e.g. ``"closed-loop-study.md.j2"``.
    **context
        Names the template uses.

    Returns
    -------
    str
        The rendered page.

    Raises
    ------
    jinja2.UndefinedError
        The template uses a name that ``context`` does not give.
    """
    import jinja2  # the `studies` extra

    env = jinja2.Environment(
        loader=jinja2.FileSystemLoader(Path(folder)),
        undefined=jinja2.StrictUndefined,
        keep_trailing_newline=True,
        autoescape=False,  # Markdown, not HTML
    )
    return env.get_template(name).render(**context)


def table_sections(text: str) -> dict[str | None, list[str]]:
    """The Markdown tables of ``text`` by the ``###`` heading above them.

    Parameters
    ----------
    text : str
        Markdown with ``### heading`` lines and pipe tables (lines starting with ``|``).

    Returns
    -------
    dict
        Heading -> its tables in order (a heading may hold several), each table one string
        of its lines; tables before any heading are left out.
    """
    sections: dict[str | None, list[str]] = {}
    head: str | None = None
    block: list[str] = []
    for line in [*text.splitlines(), ""]:
        if line.startswith("|") and head is not None:
            block.append(line)
            continue
        if block:
            sections.setdefault(head, []).append("\n".join(block))
            block = []
        if line.startswith("### "):
            head = line[4:]
    return sections
