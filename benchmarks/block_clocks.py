"""Per-block update clocks for the benchmarks that time a closed loop block by block.

Shared by ``bench_voter.py`` and ``bench_rate_gyro.py`` (run as scripts, so this folder is on
``sys.path``). Not part of the package: it wraps ``update`` of a built simulation's blocks in
``time.perf_counter`` calls, which only a benchmark wants.
"""

from __future__ import annotations

import time

from posmoor.simulation.engine import Simulation


def run_with_block_clocks(sim: Simulation) -> tuple[dict[str, tuple[float, int]], float]:
    """Run ``sim`` with every block's ``update`` timed.

    Returns
    -------
    spent : dict
        Block name -> (wall time in its updates [s], number of updates [-]).
    wall : float
        Wall time of the whole run [s].
    """
    spent: dict[str, list] = {}
    for b in sim.blocks:
        spent[b.name] = [0.0, 0]

        def timed(t, bus, _f=b.update, _n=b.name):
            t0 = time.perf_counter()
            _f(t, bus)
            s = spent[_n]
            s[0] += time.perf_counter() - t0
            s[1] += 1

        b.update = timed
    t0 = time.perf_counter()
    sim.run()
    wall = time.perf_counter() - t0
    return {k: (v[0], v[1]) for k, v in spent.items()}, wall
