"""Recovery pays (issue 13): the same windward line break in harsh weather, with and without
the reconfiguration to the reduced mooring (``detection.recovery``), no load cells.

Usage: ``PYTHONPATH=src python3 studies/recovery_pays.py [OUT_DIR] [SEEDS...]``
Writes ``OUT_DIR/recovery_pays.json`` (per seed: worst remaining line's max tension and the
max offset after the break, both runs) and ``docs/figures/recovery-pays.png``.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np

from posmoor.scenario.loader import load_scenario
from posmoor.simulation.engine import Simulation

BREAK_AT = 1400.0
DURATION = 3600.0
HARSH = ["waves.hs=9.5", "waves.tp=13.5", "wind.speed=25.0", "current.speed=0.8"]


def run(seed: int, recovery: bool):
    sc = load_scenario(
        "fault-line-break",
        [
            f"duration={DURATION}",
            f"seed={seed}",
            f"mooring.failures=[{{line: 1, time: {BREAK_AT}}}]",
            f"detection.recovery={'true' if recovery else 'false'}",
            "output.interval=1.0",
            *HARSH,
        ],
    )
    return Simulation(sc).run().dataset


def alarm_time(ds) -> float:
    """Time of the isolation alarm (the reconfiguration acts from there)."""
    ev = json.loads(ds.attrs["events"])
    return min(t for t, m in ev if m.startswith("alarm line-break"))


def figures(ds, t_from: float) -> dict:
    t = ds.time.values
    after = t >= t_from
    T = ds.line_tension_fairlead.values[after][:, 1:]  # remaining lines 2..8
    eta = ds.eta.values[after]
    off = np.hypot(eta[:, 0], eta[:, 1])
    return {
        "max_tension_remaining": float(T.max()),
        "worst_line": int(np.argmax(T.max(axis=0)) + 2),
        "max_offset": float(off.max()),
        "mean_offset": float(off.mean()),
    }


def main() -> None:
    out = Path(sys.argv[1] if len(sys.argv) > 1 else "studies/out")
    seeds = [int(s) for s in sys.argv[2:]] or [1, 2, 3]
    out.mkdir(parents=True, exist_ok=True)
    rows, series = [], {}
    for seed in seeds:
        row = {"seed": seed}
        runs = {rec: run(seed, rec) for rec in (True, False)}
        t_alarm = alarm_time(runs[True])
        row["alarm_time"] = t_alarm
        for rec, ds in runs.items():
            key = "with" if rec else "without"
            row[key] = figures(ds, t_alarm)  # from the reconfiguration on
            row[key + "_from_break"] = figures(ds, BREAK_AT)
            if seed == seeds[0]:
                series[rec] = ds
        rows.append(row)
        print(json.dumps(row), flush=True)
    (out / "recovery_pays.json").write_text(json.dumps(rows, indent=1))
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
    for rec, ds in series.items():
        t = ds.time.values
        lab = "reconfigured" if rec else "not reconfigured"
        ax[0].plot(t, np.hypot(ds.eta.values[:, 0], ds.eta.values[:, 1]), label=lab, lw=0.8)
        ax[1].plot(t, ds.line_tension_fairlead.values[:, 1:].max(axis=1) / 1e6, label=lab, lw=0.8)
    for a in ax:
        a.axvline(BREAK_AT, color="k", ls=":", lw=0.8)
        a.legend(loc="upper left")
    ax[0].set_ylabel("offset [m]")
    ax[1].set_ylabel("largest tension, lines 2-8 [MN]")
    ax[1].set_xlabel("time [s]")
    ax[0].set_title(f"line 1 breaks at {BREAK_AT:g} s, Hs 9.5 m, no load cells (seed {seeds[0]})")
    fig.tight_layout()
    Path("docs/figures").mkdir(parents=True, exist_ok=True)
    fig.savefig("docs/figures/recovery-pays.png", dpi=110)


if __name__ == "__main__":
    main()
