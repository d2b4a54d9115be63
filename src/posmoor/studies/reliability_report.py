"""The reliability study's tables, CSV and figures (docs/reliability-study.md).

From the rows of :mod:`posmoor.studies.reliability` (a :class:`~posmoor.studies.reliability.Runs`):
:func:`tables` gives the page's Markdown tables, :func:`write_csv` the CSV beside the page,
:func:`figures` the three PNG figures (they need the runs' series, so only after running).
A run that is not in the results is left out of a table (a short check runs a few).
"""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np

from posmoor.studies.reliability import THRESHOLD, Runs

__all__ = [
    "COLUMNS",
    "figures",
    "markdown_table",
    "num",
    "outcome",
    "survey_table",
    "tables",
    "write_csv",
]

COLUMNS = (
    ("duration", "Simulated (3 h unless it diverged)", "s", "{:.0f}"),
    ("offline_min", "Min. reliability index, offline", "-", "{:.2f}"),
    ("offline_min_line", "  at line", "-", "{:d}"),
    ("online_chasing_min", "Min. index online (chasing block, t >= 1200 s)", "-", "{:.2f}"),
    ("online_bs_min", "Min. index online (backstepping, delta_s + m)", "-", "{:.2f}"),
    ("max_tension", "Max. line tension", "MN", "{:.2f}"),
    ("max_tension_line", "  at line", "-", "{:d}"),
    ("max_util", "Max. tension / MBL", "-", "{:.2f}"),
    ("max_offset", "Max. offset", "m", "{:.1f}"),
    ("thrust_mean", "Mean horizontal thrust", "MN", "{:.2f}"),
    ("power_prop_mean", "Mean thruster power (bollard-law proxy)", "MW", "{:.2f}"),
    ("energy_prop", "Thruster energy (bollard-law proxy)", "MWh", "{:.1f}"),
    ("energy_mech", "Mechanical work |tau . nu| integrated", "MWh", "{:.3f}"),
    ("power_recorded_mean", "Mean thruster power, recorded (QP + shafts)", "MW", "{:.2f}"),
    ("energy_recorded", "Thruster energy, recorded power (QP + shafts)", "MWh", "{:.1f}"),
)


def _cell(row: dict, key: str, fmt: str) -> str:
    v = row.get(key)
    if v is None or (isinstance(v, float) and not np.isfinite(v)):
        return "-"
    if key in ("max_tension",):
        v = v / 1e6
    return fmt.format(v)


def markdown_table(rows: list[dict], title: str) -> str:
    head = ["Quantity"] + [r["variant"] for r in rows] + ["Unit"]
    out = [f"**{title}**", "", "| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for key, label, unit, fmt in COLUMNS:
        out.append("| " + " | ".join([label] + [_cell(r, key, fmt) for r in rows] + [unit]) + " |")
    return "\n".join(out) + "\n"


def _write_csv(rows: list[dict], path: Path) -> None:
    with path.open("w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["case", "variant"] + [f"{k} [{u}]" for k, _, u, _ in COLUMNS] + ["wall_s [s]"])
        for r in rows:
            vals = []
            for k, _, _, _ in COLUMNS:
                v = r.get(k, float("nan"))
                vals.append(v / 1e6 if k == "max_tension" else v)
            w.writerow([r["case"], r["variant"]] + vals + [f"{r['wall_s']:.1f}"])


def _fig(w: float, h: float, rows: int, cols: int):
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(w, h), layout="constrained")
    FigureCanvasAgg(fig)
    return fig, fig.subplots(rows, cols, squeeze=False)


def plot_comparison(by_case: dict, path: Path) -> None:
    cases = ["storm", "line-break"]
    shown = [
        ("offline_min", "Min. reliability index (offline) [-]", 1.0),
        ("max_tension", "Max. line tension [MN]", 1e-6),
        ("max_offset", "Max. offset [m]", 1.0),
        ("energy_prop", "Thruster energy, bollard proxy [MWh]", 1.0),
    ]
    fig, ax = _fig(15, 7.5, 2, 4)
    for i, case in enumerate(cases):
        rows = by_case[case]
        for j, (key, label, f) in enumerate(shown):
            a = ax[i, j]
            vals = [r.get(key, np.nan) * f for r in rows]
            bars = a.bar(range(len(rows)), vals, color=[f"C{k}" for k in range(len(rows))])
            for b, r in zip(bars, rows, strict=True):
                if r["diverged"]:  # the metric covers the run up to its last checkpoint
                    b.set_hatch("//")
            labels = [r["variant"] + (" (diverged)" if r["diverged"] else "") for r in rows]
            a.set_xticks(range(len(rows)), labels, rotation=30, ha="right", fontsize=7)
            a.set_title(f"{case}: {label}", fontsize=9)
            if key == "offline_min":
                a.axhline(THRESHOLD, color="k", ls="--", lw=1, label="threshold")
                a.legend(fontsize=7)
    fig.savefig(path, dpi=110)


def plot_index_time(by_case: dict, path: Path) -> None:
    fig, ax = _fig(13, 7.5, 2, 2)
    for j, case in enumerate(["storm", "line-break"]):
        for k, r in enumerate(by_case[case]):
            if "offline_t" not in r:
                continue
            ls = ":" if r["variant"] == "passive" else "-"
            ax[0, j].plot(
                r["offline_t"] / 3600,
                r["offline_min_series"],
                ls,
                color=f"C{k}",
                label=r["variant"],
            )
            s = r["series"]
            ax[1, j].plot(s["t"] / 3600, s["x"], ls, color=f"C{k}", lw=0.7, label=r["variant"])
            if "sp_x" in s:
                ax[1, j].plot(
                    s["t"] / 3600,
                    s["sp_x"],
                    "--",
                    color=f"C{k}",
                    lw=1.2,
                    label=f"{r['variant']}: setpoint x",
                )
        ax[0, j].axhline(THRESHOLD, color="k", ls="--", lw=1)
        ax[0, j].set_title(
            f"{case}: smallest line index over a 1200-s window (offline)", fontsize=9
        )
        ax[0, j].set_ylabel("delta [-]")
        ax[1, j].set_title(f"{case}: surge position x (north) and chasing setpoint", fontsize=9)
        ax[1, j].set_ylabel("x [m]")
        ax[1, j].set_xlabel("time [h]")
        if case == "line-break":
            for a in ax[:, j]:
                a.axvline(0.5, color="r", lw=0.8, ls=":")
        for a, kw in ((ax[0, j], {"fontsize": 7}), (ax[1, j], {"fontsize": 6, "ncol": 2})):
            if a.get_legend_handles_labels()[0]:  # a short check may have no series to draw
                a.legend(**kw)
    fig.savefig(path, dpi=110)


def plot_lyapunov(calm: dict, storm: dict, path: Path) -> None:
    fig, ax = _fig(13, 4.5, 1, 2)
    s = calm["series"]
    ax[0, 0].semilogy(s["V_t"], np.maximum(s["V"], 1e-6))
    ax[0, 0].set_title("Calm water, released 30 m south, f = 1, passive observer", fontsize=9)
    ax[0, 0].set_xlabel("time [s]")
    ax[0, 0].set_ylabel("V [J] (recorded `lyapunov`)")
    s = storm["series"]
    a = ax[0, 1]
    a.plot(s["V_t"] / 3600, s["V"] / 1e6, lw=0.7, label="V")
    a.set_ylabel("V [MJ]")
    a.set_xlabel("time [h]")
    b = a.twinx()
    b.plot(s["V_t"] / 3600, s["ramp"], color="C3", lw=0.7, label="ramp f")
    b.set_ylabel("f [-]", color="C3")
    b.set_ylim(0, 1.05)
    a.set_title("Storm, backstepping + chasing + passive observer", fontsize=9)
    fig.savefig(path, dpi=110)


MAIN = {
    c: [
        "passive",
        "fixed + PID",
        "chasing + PID",
        "backstepping",
        "backstepping, gust allowance",
        "fixed + PID, QP thrusters",
        "chasing + PID, QP thrusters",
    ]
    for c in ("storm", "line-break")
}
BACKSTEPPING = [
    "backstepping",
    "backstepping + observer",
    "backstepping, gust allowance",
    "backstepping + observer, gust allowance",
    "backstepping, no chasing",
    "backstepping, bias_gain 0.1",
]
LOOPS = ["fixed + PID", "chasing + PID", "fixed + PD", "chasing + PD"]
QPS = [
    "fixed + PID, QP thrusters",
    "chasing + PID, QP thrusters",
    "backstepping, QP thrusters",
    "backstepping + observer, QP thrusters",
]
QPS_LB = ["fixed + PID, QP thrusters", "chasing + PID, QP thrusters", "backstepping, QP thrusters"]


def num(v: float | None, fmt: str = "{:.2f}") -> str:
    """``v`` formatted, ``-`` for a missing or non-finite number."""
    if v is None or (isinstance(v, float) and not np.isfinite(v)):
        return "-"
    return fmt.format(v)


def survey_table(rows: list[dict]) -> str:
    out = [
        "| Storm (passive) | Max. tension [MN] | Max. T/MBL [-] | "
        "Min. index, 1200-s window [-] | Max. offset [m] |",
        "|---|---|---|---|---|",
    ]
    for r in rows:
        out.append(
            f"| {r['variant']} | {r['max_tension'] / 1e6:.2f} | {r['max_util']:.2f} | "
            f"{num(r.get('offline_min'))} | {r['max_offset']:.1f} |"
        )
    return "\n".join(out) + "\n"


def outcome(r: dict) -> str:
    """``bounded for 3 h`` or ``diverged at t = ... s`` for a run's row."""
    return (
        "bounded for 3 h"
        if not r["diverged"]
        else ("diverged at t = " + r["diverged"].split("at t = ")[1].split(" s")[0] + " s")
    )


def _main_rows(runs: Runs) -> list[dict]:
    rows = runs.pick("storm", list(dict.fromkeys(MAIN["storm"] + BACKSTEPPING + LOOPS + QPS)))
    return rows + runs.pick("line-break", list(dict.fromkeys(MAIN["line-break"] + QPS_LB)))


def write_csv(runs: Runs, path: str | Path) -> Path:
    """The CSV of every run (the tables' rows, then the survey and the Lyapunov run)."""
    path = Path(path)
    _write_csv(_main_rows(runs) + runs.case("survey") + runs.case("lyapunov"), path)
    return path


def tables(runs: Runs) -> dict[str, str]:
    """The page's tables by name: ``storm``, ``line-break``, ``bs``, ``loops``, ``qp``,
    ``qp-lb`` (:func:`markdown_table`) and ``survey`` (:func:`survey_table`, with the chosen
    storm's passive run last)."""
    sel = {c: runs.pick(c, MAIN[c]) for c in MAIN}
    return {
        "storm": markdown_table(sel["storm"], "Storm (storm-reliability), 3 h, seed 1"),
        "line-break": markdown_table(
            sel["line-break"], "Line 1 breaks at t = 1800 s (line-break), 3 h, seed 1"
        ),
        "bs": markdown_table(runs.pick("storm", BACKSTEPPING), "Storm: backstepping variants"),
        "loops": markdown_table(
            runs.pick("storm", LOOPS), "Storm: PID against PD (ideal actuator)"
        ),
        "qp": markdown_table(
            runs.pick("storm", QPS), "Storm: QP allocation and azimuth thrusters in the loop"
        ),
        "qp-lb": markdown_table(
            runs.pick("line-break", QPS_LB), "Line break: QP allocation and azimuth thrusters"
        ),
        "survey": survey_table(runs.case("survey") + runs.pick("storm", ["passive"])),
    }


def figures(runs: Runs, folder: str | Path) -> list[Path]:
    """``reliability-comparison.png``, ``reliability-index-time.png`` and
    ``reliability-lyapunov.png`` in ``folder``, from the runs' series; returns the paths
    written (the Lyapunov figure needs the calm run and the storm's backstepping + observer
    with the gust allowance)."""
    figs = Path(folder)
    figs.mkdir(parents=True, exist_ok=True)
    sel = {c: runs.pick(c, MAIN[c]) for c in MAIN}
    paths = [figs / "reliability-comparison.png", figs / "reliability-index-time.png"]
    plot_comparison(sel, paths[0])
    plot_index_time(sel, paths[1])
    calm = runs.case("lyapunov")
    storm = runs.get("storm", "backstepping + observer, gust allowance")
    if calm and storm is not None and "V_t" in calm[0]["series"] and "V_t" in storm["series"]:
        paths.append(figs / "reliability-lyapunov.png")
        plot_lyapunov(calm[0], storm, paths[-1])
    return paths
