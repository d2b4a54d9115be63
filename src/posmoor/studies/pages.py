"""Filling a study page's prose with its numbers, and reading the tables of a page.

A study's Markdown cells (:mod:`posmoor.studies.notebook`) carry ``{{ expression }}``
placeholders, filled by Jinja2 from the names the study's code defined. Undefined names are
an error (``jinja2.StrictUndefined``), so a page never shows an empty cell for a number the
run did not produce.
"""

from __future__ import annotations

from collections.abc import Mapping

__all__ = ["render_string", "table_sections"]


def render_string(text: str, context: Mapping[str, object]) -> str:
    """``text`` with its Jinja2 placeholders filled from ``context``; Markdown, no escaping.

    Parameters
    ----------
    text : str
        Markdown with ``{{ expression }}`` placeholders.
    context : mapping
        Names the expressions use (Python's builtins are not included: pass ``format`` etc.
        or use Jinja2's filters).

    Returns
    -------
    str
        The filled text; a trailing newline is kept.

    Raises
    ------
    jinja2.UndefinedError
        An expression uses a name that ``context`` does not give.
    """
    import jinja2  # the `studies` extra

    env = jinja2.Environment(
        undefined=jinja2.StrictUndefined,
        keep_trailing_newline=True,
        autoescape=False,  # Markdown, not HTML
    )
    return env.from_string(text).render(**context)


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
