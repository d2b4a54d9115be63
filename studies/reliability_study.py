"""Reliability study of posmoor issue 7: fixed setpoint + PID, setpoint chasing + PID, backstepping.

Regenerates docs/reliability-study.md, docs/reliability-study.csv and
docs/figures/reliability-*.png from the built-in scenarios storm-reliability and line-break:

    python studies/reliability_study.py --out docs [--workers 3] [--cache runs.json]

Every variant runs on the scenario's seed. The reliability index is computed offline for all
variants the same way (posmoor.analysis.reliability_post: the setpoint-chasing block's
statistics over a 1200-s moving window of the recorded fairlead tensions) and reported online
where a block records it. ``--cache`` keeps the runs' reduced results, so that the report can be
re-rendered without running again (``--render-only``).
"""

from __future__ import annotations

import argparse
import csv
import math
import time
from concurrent.futures import ProcessPoolExecutor, as_completed
from pathlib import Path

import numpy as np

from posmoor.analysis.records import dump_records, load_records
from posmoor.studies.pages import render_template
from posmoor.studies.runs import run_keeping_partial, thrust_energy
from posmoor.thrusters.azimuth import cyberrig1_thrusters

#: Smogeli (2006) 4 MW azimuth (references.md): bollard KT0, KQ0, diameter [m].
KT0, KQ0, D_PROP = 0.445, 0.0666, 4.0
N_THRUSTERS = 8  # CyberRig I azimuths (thesis Appendix D)
RHO = 1025.0  # [kg/m^3]
THRESHOLD = 3.0  # delta_s of the chasing and backstepping blocks [-]
MBL_COV = 0.1  # [-], as the blocks
WINDOW = 1200.0  # [s], the chasing block's window
DECIMATE = 5.0  # [s] step of the series kept for the plots

# The storm survey of passive runs (wind 30 m/s, current 1 m/s, collinear from the north):
# Hs [m], Tp [s] near the northern North Sea 100-year contour (references.md).
SURVEY = [(12.0, 14.5), (13.0, 15.0), (14.0, 15.5)]

CASES = {
    "storm": "storm-reliability",
    "line-break": "line-break",
}
CHASE = "setpoint_chasing={}"
BACKSTEP = "control.mode=backstepping"
GUST = "setpoint_chasing.route=gust"
OBS, SENS = "observer={kind: passive}", "sensors={}"
QP = "thrusters={method: qp}"
PD = [f"control.pid.{a}.integral_factor=0" for a in ("surge", "sway", "yaw")]
#: (case, variant, overrides); "fixed PID" is the scenario as written.
RUNS = [
    ("storm", "fixed + PID", []),
    ("storm", "chasing + PID", [CHASE]),
    ("storm", "backstepping", [BACKSTEP, CHASE]),
    (
        "storm",
        "backstepping + observer",
        [BACKSTEP, CHASE, "observer={kind: passive}", "sensors={}"],
    ),
    ("storm", "backstepping, gust allowance", [BACKSTEP, CHASE, GUST]),
    ("storm", "backstepping + observer, gust allowance", [BACKSTEP, CHASE, GUST, OBS, SENS]),
    ("storm", "backstepping, no chasing", [BACKSTEP]),
    ("storm", "backstepping, bias_gain 0.1", [BACKSTEP, CHASE, "backstepping.bias_gain=0.1"]),
    ("storm", "fixed + PID, QP thrusters", [QP]),
    ("storm", "chasing + PID, QP thrusters", [CHASE, QP]),
    ("line-break", "backstepping, gust allowance", [BACKSTEP, CHASE, GUST]),
    ("storm", "backstepping, QP thrusters", [BACKSTEP, CHASE, QP]),
    ("storm", "backstepping + observer, QP thrusters", [BACKSTEP, CHASE, OBS, SENS, QP]),
    ("line-break", "fixed + PID, QP thrusters", [QP]),
    ("line-break", "chasing + PID, QP thrusters", [CHASE, QP]),
    ("line-break", "backstepping, QP thrusters", [BACKSTEP, CHASE, QP]),
    ("line-break", "fixed + PID", []),
    ("line-break", "chasing + PID", [CHASE]),
    ("line-break", "backstepping", [BACKSTEP, CHASE]),
    ("storm", "fixed + PD", PD),
    ("storm", "chasing + PD", PD + [CHASE, "setpoint_chasing.update_mode=incremental"]),
    ("storm", "passive", ["control.mode=passive"]),
    ("line-break", "passive", ["control.mode=passive"]),
    *[
        (
            "survey",
            f"passive Hs {hs:g} Tp {tp:g}",
            [
                "control.mode=passive",
                f"waves.hs={hs}",
                f"waves.tp={tp}",
                "wind.speed=30",
                "current.speed=1.0",
            ],
        )
        for hs, tp in SURVEY
    ],
    # Lyapunov decay: calm water, rig released 30 m south of the centre (windward lines
    # 1 and 8 loaded), law forced fully on (f = 1), passive observer on the position sensor.
    (
        "lyapunov",
        "backstepping + observer, calm, f = 1",
        [
            "waves.hs=0",
            "wind.speed=0",
            "current.speed=0",
            "initial.position=[-30,0,0]",
            BACKSTEP,
            "backstepping.ramp_full=20",
            "backstepping.ramp_off=25",
            "observer={kind: passive}",
            "sensors={}",
            "duration=900",
        ],
    ),
]


def _run(job: tuple[str, str, list[str]]) -> dict:
    from posmoor.analysis.reliability_post import reliability_index
    from posmoor.scenario.loader import load_scenario

    case, name, ov = job
    scen = CASES.get(case, "storm-reliability")
    sc = load_scenario(scen, list(ov))
    t0 = time.perf_counter()
    res, diverged = run_keeping_partial(sc)  # diverged: the last checkpoint (every 1800 s)
    wall = time.perf_counter() - t0
    ds = res.dataset
    plant = getattr(res, "plant", None)
    mbl = plant.mooring_system.mbl if plant is not None else None
    if mbl is None:
        from posmoor.mooring.layouts import load_layout

        mbl = load_layout(sc.mooring.layout).mbl
    t = np.asarray(ds.time.values, dtype=float)
    dt_out = float(t[1] - t[0])
    eta = np.asarray(ds.eta.values, dtype=float)
    off = np.hypot(eta[:, 0], eta[:, 1])
    ten = np.asarray(ds.line_tension_fairlead.values, dtype=float)
    row: dict = {
        "case": case,
        "variant": name,
        "wall_s": wall,
        "diverged": diverged,
        "duration": float(ds.time.values[-1]),
        "events": [str(e) for e in np.atleast_1d(ds.attrs.get("events", []))],
    }
    row["max_tension"] = float(np.nanmax(ten))
    row["max_tension_line"] = int(np.nanargmax(np.nanmax(ten, axis=0))) + 1
    row["max_util"] = row["max_tension"] / float(np.max(mbl))
    row["max_offset"] = float(np.nanmax(off))
    # bollard |T|^(3/2) power of the load shared by the eight 4 MW units (a lower bound)
    row.update(thrust_energy(ds, cyberrig1_thrusters()[0], N_THRUSTERS))
    # offline index, the same for every variant
    if sc.duration >= WINDOW + 60.0:
        idx = reliability_index(ds, mbl, MBL_COV, WINDOW)
        v = idx.values
        row["offline_min"] = float(np.nanmin(v))
        k = np.unravel_index(np.nanargmin(v), v.shape)
        row["offline_min_line"] = int(idx.line.values[k[1]])
        row["offline_min_time"] = float(idx.time.values[k[0]])
        row["offline_t"] = np.asarray(idx.time.values)
        row["offline_min_series"] = np.nanmin(v, axis=1)
        row["offline_lines"] = v
    # online indices where a block records them
    if "reliability_index" in ds:
        ri = ds.reliability_index.sel(time=slice(WINDOW, None)).values
        row["online_chasing_min"] = float(np.nanmin(ri))
    if "reliability_margin" in ds:
        m = np.asarray(ds.reliability_margin.values, dtype=float)
        row["online_bs_min"] = float(np.nanmin(m) + THRESHOLD)
        row["online_bs_min_after_window"] = (
            float(np.nanmin(m[t >= WINDOW]) + THRESHOLD) if (t[-1] >= WINDOW) else float("nan")
        )
    dec = max(int(round(DECIMATE / dt_out)), 1)
    keep = {
        "t": t[::dec],
        "x": eta[::dec, 0],
        "y": eta[::dec, 1],
        "offset": off[::dec],
        "tmax": np.nanmax(ten, axis=1)[::dec],
    }
    if "lyapunov" in ds:
        # V every recorded sample for the calm run (its decrease is the point), else decimated
        d2 = 1 if case == "lyapunov" else dec
        keep["V_t"] = t[::d2]
        keep["V"] = np.asarray(ds.lyapunov.values, dtype=float)[::d2]
        keep["ramp"] = np.asarray(ds.backstepping_ramp.values, dtype=float)[::d2]
        vv = keep["V"][np.isfinite(keep["V"])]
        dv = np.diff(np.asarray(ds.lyapunov.values, dtype=float))
        dv = dv[np.isfinite(dv)]
        row["V_first"], row["V_last"], row["V_max"] = float(vv[1]), float(vv[-1]), float(np.max(vv))
        row["V_increases"] = int(np.sum(dv > 0.0))
        row["V_steps"] = int(dv.size)
        row["V_largest_increase"] = float(np.max(dv)) if dv.size else 0.0
        row["ramp_mean"] = float(np.nanmean(ds.backstepping_ramp.values))
    if "setpoint" in ds:
        keep["sp_x"] = np.asarray(ds.setpoint.values, dtype=float)[::dec, 0]
        keep["sp_y"] = np.asarray(ds.setpoint.values, dtype=float)[::dec, 1]
    if "eta_hat" in ds:
        e = np.asarray(ds.eta_hat.values, dtype=float) - eta
        row["observer_max_error"] = float(np.nanmax(np.hypot(e[:, 0], e[:, 1])))
    row["series"] = keep
    return row


# --------------------------------------------------------------------------------------------
# Tables and figures
# --------------------------------------------------------------------------------------------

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


def write_csv(rows: list[dict], path: Path) -> None:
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
        ax[0, j].legend(fontsize=7)
        ax[1, j].legend(fontsize=6, ncol=2)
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


# --------------------------------------------------------------------------------------------
# Report
# --------------------------------------------------------------------------------------------


def _get(by: dict, case: str, name: str) -> dict:
    return next(r for r in by[case] if r["variant"] == name)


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


def render(rows: list[dict], out: Path, wall_total: float) -> None:
    figs = out / "figures"
    figs.mkdir(parents=True, exist_ok=True)
    by: dict[str, list[dict]] = {}
    for r in rows:
        by.setdefault(r["case"], []).append(r)
    pick = lambda c, names: [_get(by, c, n) for n in names]  # noqa: E731
    main = pick("storm", list(dict.fromkeys(MAIN["storm"] + BACKSTEPPING + LOOPS + QPS)))
    main += pick("line-break", list(dict.fromkeys(MAIN["line-break"] + QPS_LB)))
    write_csv(main + by["survey"] + by["lyapunov"], out / "reliability-study.csv")
    sel = {c: pick(c, MAIN[c]) for c in MAIN}
    plot_comparison(sel, figs / "reliability-comparison.png")
    plot_index_time(sel, figs / "reliability-index-time.png")
    plot_lyapunov(
        by["lyapunov"][0],
        _get(by, "storm", "backstepping + observer, gust allowance"),
        figs / "reliability-lyapunov.png",
    )
    tables = {
        "storm": markdown_table(sel["storm"], "Storm (storm-reliability), 3 h, seed 1"),
        "line-break": markdown_table(
            sel["line-break"], "Line 1 breaks at t = 1800 s (line-break), 3 h, seed 1"
        ),
        "bs": markdown_table(pick("storm", BACKSTEPPING), "Storm: backstepping variants"),
        "loops": markdown_table(pick("storm", LOOPS), "Storm: PID against PD (ideal actuator)"),
        "qp": markdown_table(
            pick("storm", QPS), "Storm: QP allocation and azimuth thrusters in the loop"
        ),
        "qp-lb": markdown_table(
            pick("line-break", QPS_LB), "Line break: QP allocation and azimuth thrusters"
        ),
    }
    (out / "reliability-study.md").write_text(report(by, tables, wall_total))


def _f(v, fmt: str = "{:.2f}") -> str:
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
            f"{_f(r.get('offline_min'))} | {r['max_offset']:.1f} |"
        )
    return "\n".join(out) + "\n"


def _div(r: dict) -> str:
    return (
        "bounded for 3 h"
        if not r["diverged"]
        else ("diverged at t = " + r["diverged"].split("at t = ")[1].split(" s")[0] + " s")
    )


def report(by: dict, tables: dict, wall_total: float) -> str:
    """The Markdown report: the prose of ``studies/reliability-study.md.j2`` with the tables
    and numbers from the runs filled in."""
    g = lambda c, n: _get(by, c, n)  # noqa: E731
    sp, spid, sch = g("storm", "passive"), g("storm", "fixed + PID"), g("storm", "chasing + PID")
    sbs, sbo = g("storm", "backstepping"), g("storm", "backstepping + observer")
    sg, sgo = (
        g("storm", "backstepping, gust allowance"),
        g("storm", "backstepping + observer, gust allowance"),
    )
    snc, sdef = g("storm", "backstepping, no chasing"), g("storm", "backstepping, bias_gain 0.1")
    spd, scpd = g("storm", "fixed + PD"), g("storm", "chasing + PD")
    sqp, scqp = g("storm", "fixed + PID, QP thrusters"), g("storm", "chasing + PID, QP thrusters")
    lp, lpid, lch = (g("line-break", n) for n in ("passive", "fixed + PID", "chasing + PID"))
    lbs, lg = g("line-break", "backstepping"), g("line-break", "backstepping, gust allowance")
    sbq = g("storm", "backstepping, QP thrusters")
    sboq = g("storm", "backstepping + observer, QP thrusters")
    lqp, lcqp = (
        g("line-break", "fixed + PID, QP thrusters"),
        g("line-break", "chasing + PID, QP thrusters"),
    )
    lbq = g("line-break", "backstepping, QP thrusters")
    mx = lambda r: float(np.mean(r["series"]["x"]))  # noqa: E731
    pd_y = float(np.max(np.abs(scpd["series"]["sp_y"])))
    calm = by["lyapunov"][0]
    cap = N_THRUSTERS * (4.0e6 * math.sqrt(RHO) * D_PROP * KT0**1.5 / (2 * math.pi * KQ0)) ** (
        2.0 / 3.0
    )
    walls = sum(r["wall_s"] for rs in by.values() for r in rs)
    n_runs = sum(len(rs) for rs in by.values())
    m = lambda r: r["max_tension"] / 1e6  # noqa: E731
    survey_util_min = min(r["max_util"] for r in by["survey"])
    survey_util_max = max(r["max_util"] for r in by["survey"])
    names = dict(locals())
    names.update(
        format=format, float=float, int=int, abs=abs, min=min, max=max, len=len, np=np,
        math=math, survey_table=survey_table, _f=_f, _div=_div, THRESHOLD=THRESHOLD,
        N_THRUSTERS=N_THRUSTERS, WINDOW=WINDOW, MBL_COV=MBL_COV,
    )  # fmt: skip
    return render_template(Path(__file__).parent, "reliability-study.md.j2", **names)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="docs", help="output directory (docs)")
    ap.add_argument("--workers", type=int, default=3, help="parallel runs")
    ap.add_argument(
        "--cache",
        default=None,
        help="JSON file of the reduced runs (posmoor.analysis.records): runs found there are "
        "not repeated; written after each",
    )
    ap.add_argument("--render-only", action="store_true", help="render from --cache")
    a = ap.parse_args()
    out = Path(a.out)
    t0 = time.perf_counter()
    if a.render_only:
        rows, wall = load_records(a.cache)
    else:
        rows, done = [], set()
        if a.cache and Path(a.cache).exists():  # reuse the runs already made
            rows = load_records(a.cache)[0]
            done = {(r["case"], r["variant"]) for r in rows}
        todo = [job for job in RUNS if job[:2] not in done]
        with ProcessPoolExecutor(a.workers) as ex:
            for fut in as_completed([ex.submit(_run, job) for job in todo]):
                r = fut.result()
                note = f"  DIVERGED: {r['diverged']}" if r["diverged"] else ""
                print(f"{r['case']:>10} {r['variant']:<40} {r['wall_s']:6.1f} s{note}", flush=True)
                rows.append(r)
                if a.cache:  # after every run, so that a failure loses nothing
                    dump_records((rows, time.perf_counter() - t0), a.cache)
        wall = time.perf_counter() - t0
    render(rows, out, wall)
    print(f"wrote {out / 'reliability-study.md'} ({wall:.0f} s of runs)")


if __name__ == "__main__":
    import sys

    sys.path.insert(0, str(Path(__file__).parent))
    main()
