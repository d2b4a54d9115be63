"""posmoor: simulation, design and control of thruster-assisted position mooring.

Quick use from a notebook::

    import posmoor
    sc = posmoor.load_scenario("default")
    res = posmoor.simulate(sc, duration=600)
    res.dataset          # xarray.Dataset (docs/conventions.md)
    res.summary()
"""

from __future__ import annotations

import os
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from posmoor.scenario.models import Scenario
    from posmoor.simulation.results import Results

__version__ = "0.1.0"


def load_scenario(
    name_or_path: str | Path | Scenario | None = None, overrides: list[str] | None = None
) -> Scenario:
    """Load and validate a scenario (see :func:`posmoor.scenario.loader.load_scenario`).

    Parameters
    ----------
    name_or_path : str, Path, Scenario or None
        A built-in scenario's name, a YAML file, an already loaded scenario, or None for
        ``default``.
    overrides : list of str, optional
        ``key.path=value`` overrides applied before validation.

    Returns
    -------
    Scenario
    """
    from posmoor.scenario.loader import load_scenario as _load

    return _load(name_or_path, overrides)


def simulate(
    scenario: Scenario | str = "default",
    duration: float | None = None,
    seed: int | None = None,
    blocks: Sequence[Any] | None = None,
    overrides: list[str] | None = None,
    progress: Callable[[float, float], None] | None = None,
    checkpoint: Any = None,
) -> Results:
    """Run a scenario (see :func:`posmoor.simulation.engine.simulate`).

    Parameters
    ----------
    scenario : Scenario or str
        A loaded scenario, or a name or path for :func:`load_scenario`.
    duration : float, optional
        Simulated time instead of the scenario's. [s]
    seed : int, optional
        Random seed instead of the scenario's.
    blocks : sequence, optional
        Blocks to run instead of those the scenario builds.
    overrides : list of str, optional
        ``key.path=value`` overrides.
    progress : callable, optional
        Called as ``progress(t, t_end)`` [s] during the run.
    checkpoint : optional
        Checkpoint settings (see the engine).

    Returns
    -------
    Results
    """
    from posmoor.simulation.engine import simulate as _simulate

    return _simulate(  # type: ignore[no-any-return]
        scenario,
        duration=duration,
        seed=seed,
        blocks=None if blocks is None else list(blocks),
        overrides=overrides,
        progress=progress,
        checkpoint=checkpoint,
    )


def open_results(path: str | os.PathLike[str]) -> Results:
    """Open a results NetCDF file as :class:`posmoor.simulation.results.Results`.

    Parameters
    ----------
    path : str or path-like
        A ``results.nc`` written by posmoor.

    Returns
    -------
    Results
    """
    from posmoor.simulation.results import open_results as _open

    return _open(path)


__all__ = ["__version__", "load_scenario", "open_results", "simulate"]
