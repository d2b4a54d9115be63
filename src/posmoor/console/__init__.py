"""Live operator console: a paced run of a scenario served to a browser (issue 16).

:class:`~posmoor.console.session.ConsoleSession` runs the engine paced to the wall clock
with an operator block in the diagram; :func:`~posmoor.console.server.create_app` serves
the operator page and its WebSocket (FastAPI/Starlette on uvicorn). docs/console.md.
"""

from posmoor.console.commands import CommandError, ConsoleLimits, parse_command
from posmoor.console.session import ConsoleSession, OperatorBlock

__all__ = ["CommandError", "ConsoleLimits", "ConsoleSession", "OperatorBlock", "parse_command"]
