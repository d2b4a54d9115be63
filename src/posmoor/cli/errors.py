"""How the command line reports errors: one message, no traceback, brackets kept.

Every command runs inside :class:`PosmoorGroup`, which turns a
:class:`~posmoor.errors.PosmoorError` (or a plain ``ValueError`` / ``OSError`` a library raised
on bad input) into ``error: ...`` on stderr and exit code 2, and anything else into an
"internal error" line naming the exception (exit code 70, EX_SOFTWARE of sysexits.h; set
``POSMOOR_DEBUG=1`` for the traceback). Messages are printed with Rich markup off, so that
units in brackets (``Hs [m]``) and install hints (``posmoor[hydro]``) survive.
"""

from __future__ import annotations

import os
import sys

import click
import typer
from rich.console import Console
from rich.markup import escape
from typer.core import TyperGroup

from posmoor.errors import PosmoorError

EXIT_INPUT = 2
EXIT_DIVERGED = 3
EXIT_INTERNAL = 70
EXIT_INTERRUPTED = 130

err_console = Console(stderr=True)


def print_error(message: str, label: str = "error") -> None:
    """``label: message`` on stderr, the message taken literally (no Rich markup)."""
    err_console.print(f"[bold red]{label}:[/] {escape(message)}", highlight=False, soft_wrap=True)


def print_warning(message: str) -> None:
    """``warning: message`` on stderr, literally."""
    err_console.print(f"[yellow]warning:[/] {escape(message)}", highlight=False, soft_wrap=True)


def fail(message: str, code: int = EXIT_INPUT) -> None:
    """Print an error and leave the command with ``code``."""
    print_error(message)
    raise typer.Exit(code)


class PosmoorGroup(TyperGroup):
    """The root command group: no traceback reaches the user from any input."""

    def invoke(self, ctx: click.Context):
        try:
            return super().invoke(ctx)
        except (click.exceptions.Exit, click.ClickException, click.Abort, typer.Exit, typer.Abort):
            raise
        except PosmoorError as e:
            print_error(str(e))
            raise typer.Exit(EXIT_INPUT) from None
        except KeyboardInterrupt:
            print_error("interrupted", "stopped")
            raise typer.Exit(EXIT_INTERRUPTED) from None
        except RecursionError:
            print_error("input nested too deeply to process")
            raise typer.Exit(EXIT_INPUT) from None
        except (ValueError, OSError) as e:
            if os.environ.get("POSMOOR_DEBUG"):
                raise
            print_error(f"{type(e).__name__}: {_short(str(e))}")
            raise typer.Exit(EXIT_INPUT) from None
        except Exception as e:
            if os.environ.get("POSMOOR_DEBUG"):
                raise
            print_error(
                f"{type(e).__name__}: {_short(str(e))} (this is a posmoor bug: please "
                "report it with the command; POSMOOR_DEBUG=1 shows the traceback)",
                "internal error",
            )
            raise typer.Exit(EXIT_INTERNAL) from None


def _short(text: str, limit: int = 600) -> str:
    return text if len(text) <= limit else text[: limit - 3] + "..."


def version_callback(value: bool) -> None:
    """``--version``: print the version and stop."""
    if value:
        from posmoor import __version__

        sys.stdout.write(f"posmoor {__version__}\n")
        raise typer.Exit(0)
