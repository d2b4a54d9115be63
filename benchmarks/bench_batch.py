"""Batch throughput on dask.distributed: cases per minute, speed-up over one worker, overhead.

For passive cases (the ``default`` scenario: eight quasi-static north-sea catenaries) and
closed-loop cases (``thesis-study``: sensors, observer, PID + RPD, QP allocation, thrusters),
a reduced count of short cases is timed, all in the same process:

1. baseline: a plain loop of ``posmoor.simulate`` + the case record, no store, no dask;
2. ``posmoor.batch.run(serial=True)``: the same loop through the store (what the store costs);
3. ``posmoor.batch.run`` on a 1-worker LocalCluster (workers warmed first: numba's cache is
   loaded once per worker process, a start-up cost, not a per-case one);
4. the same on a 2-worker LocalCluster.

The batch's overhead per case is (3.) minus (1.), as a share of (1.); on a shared machine
whose load moves the per-case time by 10-20 % from one loop to the next, the robust part of
it is what the batch adds outside the case itself: the 1-worker wall time minus the time the
worker spent inside the case (simulation + record, the same work as the plain loop), i.e.
dask's scheduling and transfer and the store's writes. The speed-up is (3.) / (4.), raw and
at equal per-case cost (each run's wall time over its cases' time in the workers). Before
the timing the per-case pieces of the batch are timed apart: the record
written as classic NetCDF (this version) and as NetCDF-4 through h5netcdf (the earlier
store), the record read back both ways, and the scenario validated again from its JSON
(what the worker did before it was handed the validated scenario).

The projection to 1 000 three-hour cases scales the measured per-case time by the duration
(the engine's cost is linear in simulated time) and divides by the workers and the measured
parallel efficiency: it is a projection, not a measurement. With ``--w1-cases M`` the plain
loop, serial and 1-worker batches run on the first M cases only and the 2-worker batch on all
N (a long 2-worker run with a short 1-worker subset); the 2-worker run's own rate then gives a
second projection (1 000 / N times its wall time), and its per-case spread is printed.

``--set KEY=VALUE`` adds scenario overrides to the plan (e.g. the batch's fast options
``dt=0.4 wind.gust_sum=rotation mooring.quasi_static=table``, docs/operability-study.md);
``--baseline N`` first times N cases as a plain loop without them and with them, back to
back in this process: the speed-up of the options on the same machine load.
Prints a table, asserts nothing.
Run: ``python benchmarks/bench_batch.py [--cases N] [--duration S] [--kinds passive]
[--w1-cases M] [--set ...] [--baseline N]``.
"""

from __future__ import annotations

import argparse
import json
import os
import tempfile
import time
from pathlib import Path

os.environ.setdefault("NUMBA_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import xarray as xr  # noqa: E402

import posmoor  # noqa: E402
import posmoor.batch as batch  # noqa: E402
from posmoor.batch.extract import case_record  # noqa: E402
from posmoor.batch.store import _atomic_write_nc, _read_nc  # noqa: E402

KINDS = {"passive": "default", "closed-loop": "thesis-study"}
#: The batch's fast options per kind, used unless --set is given: shown accurate in
#: docs/operability-study.md (catenary tables within 3e-5 of the exact tension, the gust sum
#: by rotation within 1e-10 m/s, RK4 at dt 0.4 s within 1e-5 of dt 0.1 s on the default sea;
#: the closed loop keeps dt, its blocks' sample times are multiples of 0.2 s).
FAST = {
    "passive": ("dt=0.4", "wind.gust_sum=rotation", "mooring.quasi_static=table"),
    "closed-loop": ("wind.gust_sum=rotation", "mooring.quasi_static=table"),
}


def dt_study(base: str = "default", duration: float = 3600.0) -> None:
    """RK4 convergence in the time step: response statistics of one case (seed 1) after a
    600 s start-up, at dt = 0.1 ... 0.4 s, exact catenaries and the direct gust sum, sampled
    every 0.8 s (0.1 s runs with interval 0.8 too). Prints a table."""
    print(f"dt study: {base}, {duration:.0f} s, statistics over t > 600 s")
    print(f"{'dt':>5}{'surge std':>11}{'sway std':>10}{'heave std':>11}{'pitch std':>11}"
          f"{'mean x':>9}{'max T_f':>11}{'T_f std':>10}{'wall s':>8}")  # fmt: skip
    for dt in (0.1, 0.2, 0.4):
        sc = posmoor.load_scenario(
            base, [f"duration={duration}", f"dt={dt}", "output.interval=0.8"]
        )
        t0 = time.perf_counter()
        ds = posmoor.simulate(sc).dataset.sel(time=slice(600.0, None))
        wall = time.perf_counter() - t0
        eta = ds["eta"].values
        tf = ds["line_tension_fairlead"].values
        sd = eta.std(0)
        print(
            f"{dt:>5.2f}{sd[0]:>11.6f}{sd[1]:>10.6f}{sd[2]:>11.6f}{sd[4]:>11.3e}"
            f"{eta[:, 0].mean():>9.4f}{tf.max() / 1e3:>11.3f}{tf.std(0).max() / 1e3:>10.3f}"
            f"{wall:>8.1f}"
        )


def _warm(base: str, sets: tuple[str, ...] = ()) -> None:
    """Load the compiled kernels in a worker (numba cache) before timing."""
    posmoor.simulate(posmoor.load_scenario(base, [*sets, "duration=8"]))


def _plan(base: str, n: int, duration: float, sets: tuple[str, ...] = ()) -> dict:
    return {
        "name": f"bench-{base}-{n}",
        "base": base,
        "set": [*sets, f"duration={duration}"],
        "product": {"seed": list(range(1, n + 1))},
    }


def baseline(base: str, n: int, duration: float, sets: tuple[str, ...]) -> dict:
    """Plain loops of the same n cases without and with ``sets``, interleaved case by case
    (so the machine's load moves both alike); per-case times [s]."""
    _warm(base)
    _warm(base, sets)
    t_off, t_on = [], []
    for seed in range(1, n + 1):
        for opts, acc in (((), t_off), (sets, t_on)):
            sc = posmoor.load_scenario(base, [*opts, f"duration={duration}", f"seed={seed}"])
            t0 = time.perf_counter()
            case_record(posmoor.simulate(sc))
            acc.append(time.perf_counter() - t0)
    return {"off": t_off, "on": t_on}


def _pieces(ex, rec: xr.Dataset, tmp: Path, reps: int = 5) -> dict:
    """Per-case costs of the batch's own steps, best of ``reps``. [s]"""
    from posmoor.scenario.loader import scenario_from_dict

    def best(fn) -> float:
        ts = []
        for _ in range(reps):
            t0 = time.perf_counter()
            fn()
            ts.append(time.perf_counter() - t0)
        return min(ts)

    p3, p4 = tmp / "r3.nc", tmp / "r4.nc"

    def write4() -> None:  # the earlier store's write: NetCDF-4 through h5netcdf + fsync
        rec.to_netcdf(p4, engine="h5netcdf")
        with open(p4, "rb") as f:
            os.fsync(f.fileno())

    js = ex.cases[0].scenario_json()
    return {
        "write_nc3": best(lambda: _atomic_write_nc(p3, rec)),
        "write_nc4": best(write4),
        "read_nc3": best(lambda: _read_nc(p3)),
        "read_nc4": best(lambda: _read_nc(p4)),
        "validate_json": best(lambda: scenario_from_dict(json.loads(js), "case")),
    }


def _plain(ex) -> tuple[float, xr.Dataset]:
    t0 = time.perf_counter()
    rec = None
    for c in ex.cases:
        rec = case_record(posmoor.simulate(c.scenario))
    return time.perf_counter() - t0, rec


def measure(
    base: str,
    n: int,
    duration: float,
    rounds: int,
    sets: tuple[str, ...] = (),
    n1: int | None = None,
) -> dict:
    """Time the plain loop, the serial batch and the 1-worker batch in interleaved rounds.

    The machine's load moves on the scale of minutes: each round runs the three back to back
    and the overheads are the medians over the rounds of the per-round ratios.
    """
    import statistics

    from distributed import Client, LocalCluster

    n1 = n if n1 is None else min(n1, n)
    ex = batch.expand(*batch.load_plan(_plan(base, n1, duration, sets)))
    ex_all = ex if n1 == n else batch.expand(*batch.load_plan(_plan(base, n, duration, sets)))
    _warm(base, sets)
    out: dict = {"base": base, "n": n1, "n_all": n, "duration": duration}
    keys = ("baseline_s", "serial_s", "w1_s", "w1_case_s")
    runs: dict[str, list[float]] = {k: [] for k in keys}
    with (
        LocalCluster(
            n_workers=1, threads_per_worker=1, dashboard_address=":0", silence_logs=40
        ) as cluster,
        Client(cluster) as client,
        tempfile.TemporaryDirectory() as tmp,
    ):
        client.run(_warm, base, sets)
        for r in range(rounds):
            t, rec = _plain(ex)
            runs["baseline_s"].append(t)
            rep = batch.run(ex, Path(tmp) / f"serial{r}", serial=True, progress=False)
            runs["serial_s"].append(rep.wall_s)
            rep = batch.run(
                ex, Path(tmp) / f"w1-{r}", scheduler=cluster.scheduler_address, progress=False
            )
            assert len(rep.computed) == n1, rep.failed
            runs["w1_s"].append(rep.wall_s)
            runs["w1_case_s"].append(rep.case_wall_s)
        out.update(_pieces(ex, rec, Path(tmp)))
    b = runs["baseline_s"]
    out.update({k: statistics.median(v) for k, v in runs.items()})
    out["over_serial"] = statistics.median(
        (s - x) / x for s, x in zip(runs["serial_s"], b, strict=True)
    )
    out["over_w1"] = statistics.median((s - x) / x for s, x in zip(runs["w1_s"], b, strict=True))
    out["outside_w1"] = statistics.median(
        (w - c) / x for w, c, x in zip(runs["w1_s"], runs["w1_case_s"], b, strict=True)
    )
    with (
        LocalCluster(
            n_workers=2, threads_per_worker=1, dashboard_address=":0", silence_logs=40
        ) as cluster,
        Client(cluster) as client,
        tempfile.TemporaryDirectory() as tmp,
    ):
        client.run(_warm, base, sets)
        rep = batch.run(
            ex_all, Path(tmp) / "w2", scheduler=cluster.scheduler_address, progress=False
        )
    assert len(rep.computed) == n, rep.failed
    out["w2_s"] = rep.wall_s
    out["w2_case_s"] = rep.case_wall_s
    out["w2_case_walls"] = rep.case_walls
    return out


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--cases", type=int, default=8, help="cases per kind (reduced count)")
    ap.add_argument("--duration", type=float, default=600.0, help="simulated time per case [s]")
    ap.add_argument("--kinds", nargs="+", default=list(KINDS), choices=list(KINDS))
    ap.add_argument("--rounds", type=int, default=3, help="interleaved rounds (medians)")
    ap.add_argument("--w1-cases", type=int, default=None, help="cases of the 1-worker part")
    ap.add_argument(
        "--set", nargs="*", default=None, help="scenario overrides (default: FAST; none: '')"
    )
    ap.add_argument("--baseline", type=int, default=0, help="cases timed without/with --set")
    ap.add_argument("--dt-study", action="store_true", help="RK4 time-step convergence only")
    a = ap.parse_args()
    if a.dt_study:
        dt_study()
        return
    given = None if a.set is None else tuple(x for x in a.set if x)
    sets = {k: FAST[k] if given is None else given for k in a.kinds}
    for k in a.kinds:
        print(f"{k} overrides: {' '.join(sets[k]) or '(none)'}")
    print(f"load average {os.getloadavg()[0]:.1f}")
    if a.baseline:
        import statistics

        for k in a.kinds:
            if not sets[k]:
                continue
            b = baseline(KINDS[k], a.baseline, a.duration, sets[k])
            ratio = [x / y for x, y in zip(b["off"], b["on"], strict=True)]
            print(
                f"  {k}: plain loop of {a.baseline} x {a.duration:.0f} s, per case without the "
                f"overrides {statistics.median(b['off']):.2f} s, with them "
                f"{statistics.median(b['on']):.2f} s (medians); speed-up per case "
                f"{min(ratio):.2f}..{max(ratio):.2f}, median {statistics.median(ratio):.2f}"
            )
    rows = [
        (k, measure(KINDS[k], a.cases, a.duration, a.rounds, sets[k], a.w1_cases)) for k in a.kinds
    ]
    print("per-case steps of the batch [ms] (best of 5):")
    for kind, r in rows:
        print(
            f"  {kind:<12} record write: classic NetCDF {1e3 * r['write_nc3']:.1f}, NetCDF-4 "
            f"(earlier) {1e3 * r['write_nc4']:.1f}; read: {1e3 * r['read_nc3']:.1f} / "
            f"{1e3 * r['read_nc4']:.1f}; scenario re-validated from JSON (earlier) "
            f"{1e3 * r['validate_json']:.2f}"
        )
    print(
        f"{'kind':<14}{'cases':>6}{'sim s':>7}{'base s/case':>12}{'serial':>8}{'1w s/case':>10}"
        f"{'overhead':>10}{'outside':>9}{'2w cases/min':>13}{'speed-up raw/equal':>19}"
        f"{'1000 x 3 h, 2 workers':>23}"
    )
    for kind, r in rows:
        n = r["n"]
        per = r["baseline_s"] / n
        over, over_s, outside = r["over_w1"], r["over_serial"], r["outside_w1"]
        raw = (r["w1_s"] / n) / (r["w2_s"] / r["n_all"])  # per case: the counts may differ
        # 2 workers against 1 at equal per-case cost: each run's wall time over the time its
        # cases took inside the workers (which the machine's load moves between the runs)
        speed = (r["w1_s"] / r["w1_case_s"]) / (r["w2_s"] / r["w2_case_s"])
        cpm = 60.0 * r["n_all"] / r["w2_s"]
        proj = 1000 * per * (10800.0 / r["duration"]) * (1 + max(over, 0.0)) / speed / 60.0
        print(
            f"{kind:<14}{n:>6}{r['duration']:>7.0f}{per:>12.3f}{100 * over_s:>7.1f}%"
            f"{r['w1_s'] / n:>10.3f}{100 * over:>9.1f}%{100 * outside:>8.1f}%{cpm:>13.1f}"
            f"{raw:>11.2f} / {speed:.2f}"
            f"{proj:>18.0f} min"
        )
    print(
        "medians over interleaved rounds of plain loop, serial batch, 1-worker batch; "
        "serial / overhead: (batch.run serial | 1-worker batch - plain loop) / plain loop; "
        "outside: (1-worker wall - time inside the cases) / plain loop's per-case time; "
        "speed-up: 1-worker wall / 2-worker wall (raw), and at equal per-case cost (wall over "
        "the cases' time inside the workers, per run); the last column is a projection "
        "(per-case time x 10800 / duration), not a run. Load average now: "
        f"{os.getloadavg()[0]:.1f}."
    )
    import numpy as np

    for kind, r in rows:
        w = np.asarray(r["w2_case_walls"])
        na = r["n_all"]
        proj = 1000.0 / na * r["w2_s"] * (10800.0 / r["duration"]) / 60.0
        print(
            f"{kind}: 2-worker batch of {na} x {r['duration']:.0f} s: {r['w2_s']:.0f} s wall, "
            f"{60.0 * na / r['w2_s']:.2f} cases/min, {w.sum() / 2 / r['w2_s']:.1%} of two "
            f"workers' time inside the cases; per case [s] median {np.median(w):.2f}, "
            f"p10 {np.percentile(w, 10):.2f}, p90 {np.percentile(w, 90):.2f}, max {w.max():.2f} "
            f"(real time {r['duration'] / np.median(w):.0f}x median); 1 000 x 3 h at this "
            f"run's rate: {proj:.0f} min (projection)"
        )


if __name__ == "__main__":
    main()
