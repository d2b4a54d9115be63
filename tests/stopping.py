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


def stop_and_resume(scenario, outdir, t_stop: float):
    """Run ``scenario`` with checkpoints in ``outdir``, stopped at the first chunk end past
    ``t_stop`` [s], then resumed from there: ``(manifest at the stop, resumed Results)``."""
    from posmoor import __version__
    from posmoor.simulation.checkpoint import CheckpointWriter, read_manifest
    from posmoor.simulation.engine import Simulation

    progress, stop = stop_past(t_stop)
    part = Simulation(scenario).run(
        checkpoint=CheckpointWriter(outdir, scenario, __version__), progress=progress, stop=stop
    )
    assert not part.completed
    man = read_manifest(outdir)
    res = Simulation(scenario).run(
        checkpoint=CheckpointWriter(outdir, scenario, __version__, man), resume_from=outdir
    )
    return man, res
