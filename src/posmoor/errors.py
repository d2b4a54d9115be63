"""posmoor's error classes: one hierarchy, at the bottom of the import graph.

Every error a user can cause is a :class:`PosmoorError`; the command line prints it without a
traceback. Messages name the file, the field, the value (a short excerpt) and the rule.
"""

from __future__ import annotations

import math
import reprlib

__all__ = [
    "HydroFileError",
    "InputError",
    "LayoutError",
    "OutputPathError",
    "PosmoorError",
    "ResourceLimitError",
    "ScenarioError",
    "VesselError",
    "excerpt",
]

_REPR = reprlib.Repr()
_REPR.maxlevel = 3
_REPR.maxlist = _REPR.maxtuple = _REPR.maxdict = _REPR.maxset = 6
_REPR.maxstring = 60
_REPR.maxother = 60
_REPR.maxlong = 40

EXCERPT_CHARS = 80
"""Longest excerpt of a value quoted in a message [characters]."""


def excerpt(value: object, limit: int = EXCERPT_CHARS) -> str:
    """A short, bounded ``repr`` of a user value for an error message.

    ``reprlib`` stops at a fixed depth and length, so a huge or alias-expanded value costs
    no more to quote than a small one (a plain ``repr`` of a YAML alias bomb does not end).
    """
    if isinstance(value, float) and not math.isfinite(value):
        return str(value)
    text = _REPR.repr(value)
    return text if len(text) <= limit else text[: limit - 3] + "..."


class PosmoorError(Exception):
    """Base of every error posmoor raises on purpose.

    Parameters
    ----------
    problems : str or list of str
        One message per problem (field path, value, rule).
    source : str, optional
        What was being read: a file path, ``--set``, a command-line option.
    """

    def __init__(self, problems: str | list[str] | None = None, source: str | None = None):
        if problems is None:
            problems = []
        self.problems = [problems] if isinstance(problems, str) else [str(p) for p in problems]
        self.source = source
        super().__init__(self._text())

    def _text(self) -> str:
        if len(self.problems) == 1:
            return self.problems[0] if self.source is None else f"{self.source}: {self.problems[0]}"
        text = "\n".join(f"  - {p}" for p in self.problems)
        return f"{self.source or 'input'}: {len(self.problems)} problem(s)\n{text}"


class InputError(PosmoorError, ValueError):
    """Invalid user input: a file, a field, an option. Raised before any work starts."""


class ScenarioError(InputError):
    """Invalid scenario: ``problems`` holds one message per problem (field path, value, rule)."""

    def __init__(self, problems: str | list[str] | None = None, source: str = "scenario"):
        super().__init__(problems, source)

    def _text(self) -> str:
        text = "\n".join(f"  - {p}" for p in self.problems)
        return f"{self.source}: {len(self.problems)} problem(s)\n{text}"


class VesselError(InputError):
    """Invalid vessel file."""


class LayoutError(InputError):
    """Invalid mooring layout or line-type file."""


class HydroFileError(InputError):
    """A hydrodynamic database that cannot be read or does not fit the vessel."""


class OutputPathError(InputError):
    """An output location that cannot be written or would overwrite results."""


class ResourceLimitError(InputError):
    """Input beyond a stated resource limit (file size, YAML nesting or aliases, run steps)."""
