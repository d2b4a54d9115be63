"""Frequency-domain screen against the time domain of the same case: wall time and ratio.

The ``default`` scenario (passive, eight quasi-static north-sea catenaries) for ``--duration``
seconds, timed in the same process:

1. the time domain, ``posmoor.simulate`` (numba compiled first by a 60 s warm-up run);
2. the screen with its plant built (``posmoor.batch.screen_scenario(sc)``: the database read
   and the wave realisation are part of it);
3. the screen on the time domain's plant (the linear algebra alone).

Prints a table and the speed-up of (2.) and (3.) over (1.); asserts nothing. Run:
``python benchmarks/bench_screen.py [--duration S] [--repeat N]``.
"""

from __future__ import annotations

import argparse
import os
import time

os.environ.setdefault("NUMBA_NUM_THREADS", "1")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--duration", type=float, default=3600.0, help="simulated time [s]")
    ap.add_argument("--repeat", type=int, default=3, help="screens timed (best of) [-]")
    a = ap.parse_args()

    from posmoor.batch.screen import screen_scenario
    from posmoor.scenario.loader import load_scenario
    from posmoor.simulation.engine import simulate

    simulate(load_scenario("default", ["duration=60"]))  # numba compile / cache load
    sc = load_scenario("default", [f"duration={a.duration}", "output.interval=1.0"])
    t0 = time.perf_counter()
    res = simulate(sc)
    td = time.perf_counter() - t0
    screen_scenario(sc, res.plant)  # imports and first-call set-up
    full, alg = [], []
    for _ in range(a.repeat):
        t0 = time.perf_counter()
        screen_scenario(sc)
        full.append(time.perf_counter() - t0)
        t0 = time.perf_counter()
        screen_scenario(sc, res.plant)
        alg.append(time.perf_counter() - t0)
    print(f"default scenario, {a.duration:g} s simulated, load average {os.getloadavg()[0]:.1f}")
    print(f"{'what':<34}{'wall [s]':>12}{'speed-up':>12}")
    print(f"{'time domain':<34}{td:>12.3f}{1.0:>12.1f}")
    print(f"{'screen, plant built':<34}{min(full):>12.3f}{td / min(full):>12.1f}")
    print(f"{'screen on a built plant':<34}{min(alg):>12.4f}{td / min(alg):>12.1f}")


if __name__ == "__main__":
    main()
