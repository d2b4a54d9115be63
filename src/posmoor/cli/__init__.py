"""The ``posmoor`` command line (Typer + Rich): one module per group of commands, no physics.

``posmoor.cli:app`` is the console entry point (``pyproject.toml``).
"""

from posmoor.cli.app import app

__all__ = ["app"]
