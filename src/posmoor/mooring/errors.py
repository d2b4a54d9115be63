"""Errors and warnings of a mooring layout (each message names the field, value and limit)."""

from __future__ import annotations

from posmoor.errors import LayoutError

__all__ = ["MooringError", "MooringWarning"]


class MooringWarning(UserWarning):
    """A layout that works but is outside good practice (taut, anchor uplift, MBL close)."""


class MooringError(LayoutError):
    """A layout that cannot work (the message names the field, its value and what is allowed)."""
