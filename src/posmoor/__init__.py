"""posmoor: simulation, design and control of thruster-assisted position mooring.

Quick use from a notebook::

    import posmoor
    sc = posmoor.load_scenario("default")
    res = posmoor.simulate(sc, duration=600)
    res.dataset          # xarray.Dataset (docs/conventions.md)
    res.summary()
"""

from __future__ import annotations

__version__ = "0.1.0"


def load_scenario(name_or_path=None, overrides=None):
    """Load and validate a scenario (see :func:`posmoor.scenario.loader.load_scenario`)."""
    from posmoor.scenario.loader import load_scenario as _load

    return _load(name_or_path, overrides)


def simulate(
    scenario="default",
    duration=None,
    seed=None,
    blocks=None,
    overrides=None,
    progress=None,
    checkpoint=None,
):
    """Run a scenario (see :func:`posmoor.simulation.engine.simulate`)."""
    from posmoor.simulation.engine import simulate as _simulate

    return _simulate(
        scenario,
        duration=duration,
        seed=seed,
        blocks=blocks,
        overrides=overrides,
        progress=progress,
        checkpoint=checkpoint,
    )


def open_results(path):
    """Open a results NetCDF file as :class:`posmoor.simulation.results.Results`."""
    from posmoor.simulation.results import open_results as _open

    return _open(path)


__all__ = ["__version__", "load_scenario", "open_results", "simulate"]
