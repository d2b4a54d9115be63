"""Stop a run at a simulated time, for the checkpoint/resume tests.

Chunks are not plant steps (blocks on in-chunk samples do not cut them), so a stop after a
number of chunks lands at a time that moves whenever the schedule changes; these tests stop
at the first chunk end past a simulated time instead.
"""

from __future__ import annotations

from collections.abc import Callable


def stop_past(t_stop: float) -> tuple[Callable[[float, float], None], Callable[[], bool]]:
    """``(progress, stop)`` for ``Simulation.run``: stop at the first chunk end past
    ``t_stop`` [s] of simulated time."""
    now = [0.0]

    def progress(t: float, duration: float) -> None:
        now[0] = t

    return progress, lambda: now[0] > t_stop
