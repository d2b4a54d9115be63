"""Cost of checkpoints that append, against none and against rewriting the whole file.

Issue 12 measured a 60 s run taking 38 s instead of 3 s when every checkpoint rewrote
``results.nc``. Here, in one process, the same scenario runs three times: without
checkpoints, with appending checkpoints (:class:`posmoor.simulation.checkpoint.
CheckpointWriter`: a NetCDF part of the new rows plus the run's state) at the smallest
allowed simulated interval, and with the old way at the same interval (a callable that
writes the partial results to ``results.nc`` each time). Prints the wall times and the
ratios to the run without checkpoints; asserts nothing. Run:
``.venv/bin/python benchmarks/bench_checkpoint.py [--duration S] [--scenario NAME]``.
"""

from __future__ import annotations

import argparse
import os
import tempfile
import time
from pathlib import Path

os.environ.setdefault("NUMBA_NUM_THREADS", "1")

from posmoor import __version__  # noqa: E402
from posmoor.scenario.loader import load_scenario  # noqa: E402
from posmoor.scenario.models import MIN_CHECKPOINT_STEPS  # noqa: E402
from posmoor.simulation.checkpoint import CheckpointWriter  # noqa: E402
from posmoor.simulation.engine import Simulation  # noqa: E402


def _timed(sim: Simulation, **kw) -> float:
    t0 = time.perf_counter()
    sim.run(**kw)
    return time.perf_counter() - t0 - sim.compile_time


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--duration", type=float, default=3600.0, help="simulated time [s]")
    ap.add_argument("--scenario", default="default")
    a = ap.parse_args()
    base = load_scenario(a.scenario, [f"duration={a.duration}"])
    interval = MIN_CHECKPOINT_STEPS * base.dt
    sc = load_scenario(
        a.scenario, [f"duration={a.duration}", f"output.checkpoint_interval={interval}"]
    )
    Simulation(sc).run()  # compile / load the numba cache outside the timings
    with tempfile.TemporaryDirectory() as tmp:
        none = _timed(Simulation(sc))
        writer = CheckpointWriter(Path(tmp) / "append", sc, __version__)
        append = _timed(Simulation(sc), checkpoint=writer)
        parts = len(writer.manifest["parts"])
        target = Path(tmp) / "rewrite" / "results.nc"
        rewrite = _timed(Simulation(sc), checkpoint=lambda res: res.to_netcdf(target))
    print(f"{sc.name}: {a.duration:.0f} s simulated, a checkpoint every {interval:g} s "
          f"({parts} appended parts)")  # fmt: skip
    print(f"  {'checkpoints':<34} {'wall [s]':>9} {'ratio':>7}")
    for label, t in (
        ("none", none),
        ("append (part + state)", append),
        ("rewrite results.nc (before issue 12)", rewrite),
    ):
        print(f"  {label:<34} {t:9.2f} {t / none:7.2f}")


if __name__ == "__main__":
    main()
