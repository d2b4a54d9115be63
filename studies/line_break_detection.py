"""Line-break detection study (issue 13): false alarms over fault-free harsh weather, and the
detection delay over many breaks with and without load cells.

Usage (one background run each, results appended as JSON lines, so a rerun skips what is done)::

    PYTHONPATH=src nice python3 studies/line_break_detection.py faultfree OUT_DIR [SEEDS...]
    PYTHONPATH=src nice python3 studies/line_break_detection.py breaks OUT_DIR
    PYTHONPATH=src python3 studies/line_break_detection.py plot OUT_DIR

``faultfree``: 8 h of Hs 9.5 m, Tp 13.5 s, wind 25 m/s, current 0.8 m/s per seed, no load
cells; counts detections and alarms and keeps the largest statistic. ``breaks``: each of the
8 lines breaks at 1400 s in three sea states (seeds differ), once with the model-based
detector (``fault-line-break``) and once with load cells (``fault-line-break-loadcells``).
``plot`` writes ``docs/figures/line-break-delays.png``.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np

from posmoor.scenario.loader import load_scenario
from posmoor.simulation.engine import Simulation

HARSH = ["waves.hs=9.5", "waves.tp=13.5", "wind.speed=25.0", "current.speed=0.8"]
SEAS = {  # name -> (seed, overrides)
    "thesis Hs 5 m": (31, []),
    "Hs 7 m": (32, ["waves.hs=7.0", "waves.tp=11.0", "wind.speed=20.0", "current.speed=0.6"]),
    "harsh Hs 9.5 m": (33, HARSH),
}
BREAK_AT = 1400.0


def _done(path: Path) -> list[dict]:
    if not path.exists():
        return []
    return [json.loads(x) for x in path.read_text().splitlines() if x.strip()]


def _events(ds) -> list:
    return json.loads(ds.attrs["events"])


def faultfree(out: Path, seeds: list[int], duration: float = 28800.0) -> None:
    path = out / "faultfree.jsonl"
    have = {r["seed"] for r in _done(path)}
    for seed in seeds:
        if seed in have:
            continue
        sc = load_scenario(
            "fault-line-break",
            [f"duration={duration}", f"seed={seed}", "mooring.failures=[]", *HARSH],
        )
        ds = Simulation(sc).run().dataset
        start = sc.detection.line_break_residual
        watched = duration - start.start_time - start.warmup
        ev = [(t, m) for t, m in _events(ds) if "line-break" in m]
        eta = ds.eta.values
        row = {
            "seed": seed,
            "duration_s": duration,
            "watched_s": watched,
            "events": ev,
            "max_statistic": float(np.nanmax(ds.line_break_statistic.values)),
            "max_offset_m": float(np.hypot(eta[:, 0], eta[:, 1]).max()),
        }
        with path.open("a") as f:
            f.write(json.dumps(row) + "\n")
        print(json.dumps(row)[:300], flush=True)


def breaks(out: Path) -> None:
    path = out / "breaks.jsonl"
    have = {(r["scenario"], r["sea"], r["line"]) for r in _done(path)}
    for sea, (seed, ov) in SEAS.items():
        for line in range(1, 9):
            for name in ("fault-line-break", "fault-line-break-loadcells"):
                if (name, sea, line) in have:
                    continue
                sc = load_scenario(
                    name,
                    [
                        f"duration={BREAK_AT + 200}",
                        f"seed={seed}",
                        f"mooring.failures=[{{line: {line}, time: {BREAK_AT}}}]",
                        *ov,
                    ],
                )
                ds = Simulation(sc).run().dataset
                ev = [(t, m) for t, m in _events(ds) if "line-break" in m]
                det = [t for t, m in ev if m.startswith(("detection", "alarm"))]
                alarms = [(t, m) for t, m in ev if m.startswith("alarm")]
                iso = alarms[0] if alarms else (None, "")
                row = {
                    "scenario": name,
                    "sea": sea,
                    "seed": seed,
                    "line": line,
                    "false_before": sum(1 for t in det if t < BREAK_AT),
                    "delay_detect_s": (min(det) - BREAK_AT) if det else None,
                    "delay_isolate_s": (iso[0] - BREAK_AT) if iso[0] is not None else None,
                    "isolated": iso[1].split(" broken")[0].split(": ")[-1] if iso[0] else None,
                    "right": f"line {line} broken" in iso[1],
                    "ambiguous": "(ambiguous" in iso[1],
                }
                with path.open("a") as f:
                    f.write(json.dumps(row) + "\n")
                print(json.dumps(row), flush=True)


#: Signals kept by ``record``: the residual detector is a function of eta_hat and bias_hat
#: alone, so any detector can be replayed on them offline (``replay``)
KEEP = ("eta", "nu", "eta_hat", "bias_hat", "env_load_residual", "line_break_statistic")
#: The in-run detector made inert (a threshold for one false alarm in 1e12 s per line): no
#: detection, so no recovery and no supervisor rule acts, and the record up to any detector's
#: first alarm is what that detector would have seen in its own run
INERT = "detection.line_break_residual.mean_time_between_false_alarms=1e12"


def record(out: Path, what: str) -> None:
    """Record eta_hat and bias_hat at 1 s of the break runs (``breaks``, no load cells) or of
    fault-free harsh weather (``faultfree``: seeds 42, 43, 10 h each), one NetCDF per run."""
    out.mkdir(parents=True, exist_ok=True)
    if what == "faultfree":
        cases = [(f"ff{seed}", seed, 36000.0, ["mooring.failures=[]", *HARSH]) for seed in (42, 43)]
    else:
        cases = [
            (f"break-{seed}-{line}", seed, BREAK_AT + 200.0,
             [f"mooring.failures=[{{line: {line}, time: {BREAK_AT}}}]", *ov])
            for seed, ov in SEAS.values() for line in range(1, 9)
        ]  # fmt: skip
    for name, seed, duration, ov in cases:
        path = out / f"{name}.nc"
        if path.exists():
            continue
        sc = load_scenario(
            "fault-line-break",
            [f"duration={duration}", f"seed={seed}", "output.interval=1.0", INERT, *ov],
        )
        ds = Simulation(sc).run().dataset
        ds[list(KEEP)].to_netcdf(path.with_suffix(".tmp"), engine="h5netcdf")
        path.with_suffix(".tmp").rename(path)
        print(name, flush=True)


def plot(out: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rows = _done(out / "breaks.jsonl")
    fig, ax = plt.subplots(1, 2, figsize=(10, 4))
    for a, name, title in (
        (ax[0], "fault-line-break-loadcells", "load cells"),
        (ax[1], "fault-line-break", "no load cells (bias residual)"),
    ):
        r = [x for x in rows if x["scenario"] == name]
        for key, lab in (("delay_detect_s", "detected"), ("delay_isolate_s", "isolated")):
            d = np.sort([x[key] for x in r if x[key] is not None])
            if d.size:
                a.step(d, np.arange(1, d.size + 1) / len(r), where="post", label=lab)
        a.axvline(2.0 if "loadcells" in name else 60.0, color="k", ls=":", label="target")
        a.set_title(f"{title}: {len(r)} breaks")
        a.set_xlabel("delay after the break [s]")
        a.set_ylabel("fraction of breaks")
        a.legend(loc="lower right")
    fig.tight_layout()
    Path("docs/figures").mkdir(parents=True, exist_ok=True)
    fig.savefig("docs/figures/line-break-delays.png", dpi=110)


def main() -> None:
    what, out = sys.argv[1], Path(sys.argv[2])
    out.mkdir(parents=True, exist_ok=True)
    if what == "faultfree":
        faultfree(out, [int(s) for s in sys.argv[3:]] or [21, 22, 23])
    elif what == "breaks":
        breaks(out)
    elif what == "record":
        record(out, sys.argv[3])
    else:
        plot(out)


if __name__ == "__main__":
    main()
