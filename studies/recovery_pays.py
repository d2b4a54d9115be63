"""Recovery pays (issue 13): the same windward line break (line 1, no load cells), with and
without the reconfiguration.

*Reconfigured*: the built-in ``fault-line-break``: the detector's ``lines_broken`` moves the
supervisor to dp-assist (the thrusters take the mean load off the remaining lines) and
``detection.recovery`` switches the observer, the PID gains and the detector to the reduced
mooring. *Not reconfigured*: the same detector raises the same alarm, but nothing acts on it
(``detection.recovery: false`` and no supervisor rule on ``lines_broken``). *Models only*:
recovery off, the supervisor rule kept (what the model switch alone adds).

Usage: ``PYTHONPATH=src python3 studies/recovery_pays.py [OUT_DIR] [SEEDS...]``
Writes ``OUT_DIR/recovery_pays.json`` (per sea and seed: worst remaining line's max tension
and the max offset after the break) and ``docs/figures/recovery-pays.png``.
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
SEAS = {"thesis Hs 5 m": [], "harsh Hs 9.5 m": HARSH}
CASES = ("reconfigured", "not reconfigured", "models only")
SETTLE = 120.0  # [s] after the alarm: the first excursion is over


def run(seed: int, case: str, sea: list):
    recovery = case == "reconfigured"
    sc = load_scenario(
        "fault-line-break",
        [
            f"duration={DURATION}",
            f"seed={seed}",
            f"mooring.failures=[{{line: 1, time: {BREAK_AT}}}]",
            f"detection.recovery={'true' if recovery else 'false'}",
            "output.interval=1.0",
            *sea,
        ],
    )
    if case == "not reconfigured":  # nothing acts on the alarm
        sc.supervisor.rules = [r for r in sc.supervisor.rules if r.signal != "lines_broken"]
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
    for sea, ov in SEAS.items():
        for seed in seeds:
            runs = {case: run(seed, case, ov) for case in CASES}
            row = {"sea": sea, "seed": seed, "alarm_time": alarm_time(runs["reconfigured"])}
            for case, ds in runs.items():
                row[case] = figures(ds, BREAK_AT)  # the whole stretch after the break
                # after the first excursion (its peak comes some 50 s after the break, before
                # any detection): what the reconfiguration can change
                row[case + ", from alarm + 120 s"] = figures(ds, row["alarm_time"] + SETTLE)
            if seed == seeds[0]:
                series[sea] = {c: runs[c] for c in CASES[:2]}
            rows.append(row)
            print(json.dumps(row), flush=True)
    (out / "recovery_pays.json").write_text(json.dumps(rows, indent=1))
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(2, len(series), figsize=(11, 6), sharex=True, squeeze=False)
    for j, (sea, runs) in enumerate(series.items()):
        for case, ds in runs.items():
            t = ds.time.values
            eta = ds.eta.values
            T = ds.line_tension_fairlead.values[:, 1:].max(axis=1) / 1e6
            ax[0, j].plot(t, np.hypot(eta[:, 0], eta[:, 1]), label=case, lw=0.8)
            ax[1, j].plot(t, T, label=case, lw=0.8)
        for a in ax[:, j]:
            a.axvline(BREAK_AT, color="k", ls=":", lw=0.8)
            a.legend(loc="upper left", fontsize=8)
        ax[0, j].set_title(f"{sea}, seed {seeds[0]}: line 1 breaks at {BREAK_AT:g} s")
        ax[1, j].set_xlabel("time [s]")
    ax[0, 0].set_ylabel("offset [m]")
    ax[1, 0].set_ylabel("largest tension, lines 2-8 [MN]")
    fig.tight_layout()
    Path("docs/figures").mkdir(parents=True, exist_ok=True)
    fig.savefig("docs/figures/recovery-pays.png", dpi=110)


if __name__ == "__main__":
    main()
