"""Cost of the position-reference voter (issue 13) inside a closed loop, against the passive
observer measured in the same run.

Times every block's ``update`` in a ``fault-reference`` run without the drift-off (three
references voted: two DGNSS and the HPR) and in a ``fault-reference-2ref`` run without it
(DGNSS and HPR with the two-reference ramp GLR), and prints each block's share of the run's
wall time, the voter's cost per update and its ratio to the observer's (both run at every
DGNSS fix, 0.4 s). Asserts nothing.

Run: ``python benchmarks/bench_voter.py [--duration S]``; pin it to one core with
``taskset -c 0``. To compare with another tree, run it there (same machine, same load).
"""

from __future__ import annotations

import argparse
import os
import time

os.environ.setdefault("NUMBA_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

from block_clocks import run_with_block_clocks  # noqa: E402 (this folder, on sys.path)
from posmoor.scenario.loader import builtin_names, load_scenario  # noqa: E402
from posmoor.simulation.engine import Simulation  # noqa: E402


def timed_run(name: str, duration: float) -> tuple[dict[str, tuple[float, int]], float]:
    """Wall time and number of updates of each block in a fault-free run of ``name``, and
    the run's wall time. ([s], [-]), [s]"""
    ov = [f"duration={duration}", "sensors.position.faults=[]"]
    Simulation(load_scenario(name, [*ov[1:], "duration=20"])).run()  # compile / load caches
    sim = Simulation(load_scenario(name, ov))
    return run_with_block_clocks(sim)


def per_update(name: str) -> dict[str, float]:
    """Best of three timings of 5000 ``update`` calls of the voter and of the observer on
    the bus of a finished 60 s run of ``name`` (time moving on), per call. [s]"""
    sim = Simulation(load_scenario(name, ["duration=60", "sensors.position.faults=[]"]))
    sim.run()
    bus = sim.bus
    out = {}
    for b in sim.blocks:
        if b.name not in ("position_voter", "passive_observer"):
            continue
        best = float("inf")
        for r in range(3):
            t0 = time.perf_counter()
            for k in range(5000):
                b.update(60.0 + 0.4 * (r * 5000 + k), bus)
            best = min(best, (time.perf_counter() - t0) / 5000)
        out[b.name] = best
    return out


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--duration", type=float, default=600.0, help="[s]")
    a = ap.parse_args(argv)
    names = ["fault-reference"]
    if "fault-reference-2ref" in builtin_names():
        names.append("fault-reference-2ref")
    for name in names:
        spent, wall = timed_run(name, a.duration)
        print(f"\n{name}, {a.duration:g} s without the fault: wall {wall:.2f} s")
        print("| block | updates | per update [us] | share of the run [%] |")
        print("|---|---|---|---|")
        for b, (sec, n) in sorted(spent.items(), key=lambda kv: -kv[1][0]):
            if n:
                print(f"| {b} | {n} | {1e6 * sec / n:.1f} | {100 * sec / wall:.2f} |")
        v, o = spent.get("position_voter"), spent.get("passive_observer")
        if v and o and v[1] and o[1]:
            print(
                f"voter / observer per update: {(v[0] / v[1]) / (o[0] / o[1]):.2f}; "
                f"voter share {100 * v[0] / wall:.2f} %"
            )
        pu = per_update(name)
        print(
            "micro-benchmark, best of 3 x 5000 updates: "
            + ", ".join(f"{k} {1e6 * x:.1f} us" for k, x in pu.items())
        )


if __name__ == "__main__":
    main()
