"""Batch throughput on dask.distributed: cases per minute, speed-up over one worker, overhead.

For passive cases (the ``default`` scenario: eight quasi-static north-sea catenaries) and
closed-loop cases (``thesis-study``: sensors, observer, PID + RPD, QP allocation, thrusters),
a reduced count of short cases is timed three ways in the same process:

1. baseline: a plain loop of ``posmoor.simulate`` + the case record, no store, no dask;
2. ``posmoor.batch.run`` on a 1-worker LocalCluster (workers warmed first: numba's cache is
   loaded once per worker process, a start-up cost, not a per-case one);
3. the same on a 2-worker LocalCluster.

Dask's overhead per case is (2.) minus (1.) per case, as a share of (1.); the speed-up is
(2.) / (3.). The projection to 1 000 three-hour cases scales the measured per-case time by
the duration (the engine's cost is linear in simulated time) and divides by the workers and
the measured parallel efficiency: it is a projection, not a measurement. Prints a table,
asserts nothing. Run: ``python benchmarks/bench_batch.py [--cases N] [--duration S]``.
"""

from __future__ import annotations

import argparse
import os
import tempfile
import time
from pathlib import Path

os.environ.setdefault("NUMBA_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import posmoor  # noqa: E402
import posmoor.batch as batch  # noqa: E402
from posmoor.batch.extract import case_record  # noqa: E402


def _warm(base: str) -> None:
    """Load the compiled kernels in a worker (numba cache) before timing."""
    posmoor.simulate(posmoor.load_scenario(base, ["duration=5"]))


def _plan(base: str, n: int, duration: float) -> dict:
    return {
        "name": f"bench-{base}",
        "base": base,
        "set": [f"duration={duration}"],
        "product": {"seed": list(range(1, n + 1))},
    }


def measure(base: str, n: int, duration: float) -> dict:
    from distributed import Client, LocalCluster

    plan = _plan(base, n, duration)
    ex = batch.expand(*batch.load_plan(plan))
    _warm(base)
    t0 = time.perf_counter()
    for c in ex.cases:
        case_record(posmoor.simulate(c.scenario))
    t_base = time.perf_counter() - t0
    out = {"base": base, "n": n, "duration": duration, "baseline_s": t_base}
    for workers in (1, 2):
        with (
            LocalCluster(
                n_workers=workers, threads_per_worker=1, dashboard_address=":0", silence_logs=40
            ) as cluster,
            Client(cluster) as client,
        ):
            client.run(_warm, base)
            with tempfile.TemporaryDirectory() as tmp:
                rep = batch.run(
                    ex, Path(tmp) / "store", scheduler=cluster.scheduler_address, progress=False
                )
        assert len(rep.computed) == n, rep.failed
        out[f"w{workers}_s"] = rep.wall_s
        out[f"w{workers}_case_s"] = rep.case_wall_s
    return out


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--cases", type=int, default=8, help="cases per kind (reduced count)")
    ap.add_argument("--duration", type=float, default=600.0, help="simulated time per case [s]")
    a = ap.parse_args()
    rows = [measure(b, a.cases, a.duration) for b in ("default", "thesis-study")]
    print(
        f"{'kind':<14}{'cases':>6}{'sim s':>7}{'base s/case':>12}{'1w s/case':>10}"
        f"{'overhead':>10}{'2w cases/min':>13}{'speed-up':>9}{'1000 x 3 h, 2 workers':>23}"
    )
    for r, kind in zip(rows, ("passive", "closed-loop"), strict=True):
        n = r["n"]
        per = r["baseline_s"] / n
        over = (r["w1_s"] - r["baseline_s"]) / r["baseline_s"]
        speed = r["w1_s"] / r["w2_s"]
        cpm = 60.0 * n / r["w2_s"]
        proj = 1000 * per * (10800.0 / r["duration"]) * (1 + max(over, 0.0)) / speed / 60.0
        print(
            f"{kind:<14}{n:>6}{r['duration']:>7.0f}{per:>12.3f}{r['w1_s'] / n:>10.3f}"
            f"{100 * over:>9.1f}%{cpm:>13.1f}{speed:>9.2f}{proj:>18.0f} min"
        )
    print(
        "overhead: (1-worker batch - plain loop) / plain loop; speed-up: 1 worker / 2 workers; "
        "the last column is a projection (per-case time x 10800 / duration), not a run."
    )


if __name__ == "__main__":
    main()
