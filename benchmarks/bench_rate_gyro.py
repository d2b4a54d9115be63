"""Cost of three rate-gyro units and their voter (issue 13) inside a closed loop, against the
single rate gyro of the same scenario in the same process.

Times every block's ``update`` in ``fault-rate-gyro`` without its fault (three units voted at
every 0.2 s gyro sample) and in the same scenario with one unit and no vote
(``sensors.gyro.count=1``, ``detection.rate_gyro_voting=null``), and prints each run's wall
time and real-time factor, the gyro blocks' shares of the run and their cost per update.
Asserts nothing.

Run: ``python benchmarks/bench_rate_gyro.py [--duration S]``; pin it to one core with
``taskset -c 0``.
"""

from __future__ import annotations

import argparse
import os

os.environ.setdefault("NUMBA_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

from block_clocks import run_with_block_clocks  # noqa: E402 (this folder, on sys.path)
from posmoor.scenario.loader import load_scenario  # noqa: E402
from posmoor.simulation.engine import Simulation  # noqa: E402

VOTED = ["sensors.gyro.faults=[]"]
SINGLE = [*VOTED, "sensors.gyro.count=1", "detection.rate_gyro_voting=null"]
GYRO_BLOCKS = ("gyro", "rate_gyros", "rate_gyro_voter")


def timed_run(overrides: list[str], duration: float) -> tuple[dict, float]:
    """Wall time and number of updates of each block in one run, and the run's wall time.
    ([s], [-]), [s]"""
    sim = Simulation(load_scenario("fault-rate-gyro", [f"duration={duration}", *overrides]))
    return run_with_block_clocks(sim)


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--duration", type=float, default=600.0, help="[s]")
    a = ap.parse_args(argv)
    for ov in (VOTED, SINGLE):  # compile and load caches
        Simulation(load_scenario("fault-rate-gyro", [*ov, "duration=20"])).run()
    walls = {}
    for label, ov in (("three units voted", VOTED), ("one unit", SINGLE)):
        best = None
        for _ in range(2):  # best of two, alternating with the other case's load
            spent, wall = timed_run(ov, a.duration)
            if best is None or wall < best[1]:
                best = (spent, wall)
        spent, wall = best
        walls[label] = wall
        print(f"\n{label}: {a.duration:g} s in {wall:.2f} s ({a.duration / wall:.0f}x real time)")
        print("| block | updates | per update [us] | share of the run [%] |")
        print("|---|---|---|---|")
        for b, (sec, n) in spent.items():
            if b in GYRO_BLOCKS and n:
                print(f"| {b} | {n} | {1e6 * sec / n:.1f} | {100 * sec / wall:.2f} |")
    ratio = walls["three units voted"] / walls["one unit"]
    print(f"\nwall time, three units voted / one unit: {ratio:.3f}")


if __name__ == "__main__":
    main()
