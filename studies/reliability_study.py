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
from posmoor.thrusters.azimuth import cyberrig1_thrusters
from posmoor.thrusters.power import equal_share_power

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
    from posmoor.simulation.engine import Simulation, SimulationDiverged

    case, name, ov = job
    scen = CASES.get(case, "storm-reliability")
    sc = load_scenario(scen, list(ov))
    t0 = time.perf_counter()
    partial: list = []
    diverged = None
    try:
        res = Simulation(sc).run(checkpoint=partial.append)
    except SimulationDiverged as err:  # keep the last checkpoint (every 1800 s) and say so
        diverged = str(err)
        res = partial[-1]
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
    tname = "tau_thrusters_cmd" if "tau_thrusters_cmd" in ds else "tau_thrusters"
    if "power" in ds:  # QP allocation and thruster dynamics: the recorded shaft power
        pw = np.nan_to_num(np.asarray(ds.power.sum("thruster").values, dtype=float))
        row["energy_recorded"] = float(np.trapezoid(pw, t) / 3.6e9)  # [MWh]
        row["power_recorded_mean"] = float(np.mean(pw) / 1e6)  # [MW]
    if tname in ds:
        tau = np.asarray(ds[tname].values, dtype=float)
        tau = np.nan_to_num(tau)
        nu = np.asarray(ds.nu.values, dtype=float)
        p_mech = np.abs(np.sum(tau * nu, axis=1))
        # bollard |T|^(3/2) power of the load shared by the eight 4 MW units (a lower bound)
        p_prop = equal_share_power(tau, cyberrig1_thrusters()[0], N_THRUSTERS)
        row["energy_mech"] = float(np.trapezoid(p_mech, t) / 3.6e9)  # [MWh]
        row["energy_prop"] = float(np.trapezoid(p_prop, t) / 3.6e9)  # [MWh]
        row["power_prop_mean"] = float(np.mean(p_prop) / 1e6)  # [MW]
        row["thrust_mean"] = float(np.mean(np.hypot(tau[:, 0], tau[:, 1])) / 1e6)  # [MN]
    else:
        row.update(energy_mech=0.0, energy_prop=0.0, power_prop_mean=0.0, thrust_mean=0.0)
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
    """The Markdown report: the tables from the runs and the prose, numbers filled in."""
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
    return f"""# Reliability study: setpoint chasing and backstepping on the north-sea spread

posmoor issue 7. Regenerate with `python studies/reliability_study.py --out docs`: {n_runs}
runs, {walls / 60:.0f} min of run time in all, about {walls / 180:.0f} min of wall time in the
default 3 worker processes on this project's 2-core machines (measured under load from other
work). Tables: `docs/reliability-study.csv`
and below; figures: `docs/figures/reliability-*.png`. Scenarios: `storm-reliability` and
`line-break` (built in; every number commented with its unit and source).

Conventions: NED earth frame (x north, y east), body x forward, SI units. Waves, wind and
current are given by the direction they travel **towards**, clockwise from North: the storm
here has `direction_deg: 180`, i.e. it comes **from the north**, a head sea for heading 0.
Lines are numbered from 1; their anchors lie at azimuths 40, 50 (lines 1, 2: north-east),
130, 140, 220, 230, 310, 320 deg (lines 7, 8: north-west), so a storm from the north loads
lines 1, 2, 7 and 8 (windward) and slackens 3-6.

## 1. The storm and the cases

All three environmental loads come from the north, collinear: on a spread moored rig the
mean wave drift, wind and current loads then add, which is the design combination (and the
rig's head sea, so the hydrodynamic database is used at its main heading). A passive survey
with wind 30 m/s and current 1 m/s near the northern North Sea 100-year contour (Hs 14.5-14.9
m at Tp 15.4-15.8 s, references.md) shows that those sea states are far beyond this spread:

{survey_table(by["survey"] + [sp])}
(last row: the storm chosen.) At Hs 12-14 m the passive worst line reaches
{min(r["max_util"] for r in by["survey"]):.2f}-{max(r["max_util"] for r in by["survey"]):.2f} of
its MBL (7.21 MN) and the index is well below zero: no controller comparison "near the limit"
is possible there, because the passive reference is already broken. The study storm is
therefore **Hs 10 m, Tp 14 s** (the median Tp given Hs = 10 m of the Johannessen-Nygaard /
Haver model; about a 1-year 3-hour sea state of its marginal Weibull, marked "check" in
references.md), **wind 26 m/s, current 0.8 m/s**, all from the north, 3 hours, seed 1. There
the passive worst line reaches {sp["max_util"]:.2f} MBL ({m(sp):.2f} MN, line
{sp["max_tension_line"]}) and its index, by the study's moving-window measure, falls to
{sp["offline_min"]:.2f}: below the threshold delta_s = {THRESHOLD:g}, so thruster assistance is
needed, and the storm is where the choice of controller matters. (The moving-window minimum is a
severe measure: the lowest of about 160 overlapping 20-minute windows, each extrapolated to a
3-hour extreme.)

The **line-break** case is the same storm with windward line 1 breaking at t = 1800 s. Passive,
the rig then reaches {lp["max_util"]:.2f} MBL on line {lp["max_tension_line"]} and an index of
{lp["offline_min"]:.2f}.

Variants (same seed, same storm):

- **fixed + PID**: PID (periods 100/100/90 s, integral factor 0.1) on a fixed setpoint at
  the mooring centre, through the reference model; ideal actuator (the demand is delivered).
- **chasing + PID**: the same PID on the setpoint of the setpoint-chasing block (defaults:
  1200-s window, 60-s updates, Weibull route, threshold 3, mbl_cov 0.1, 20-m safety radius,
  2 m per update).
- **backstepping**: `control.mode: backstepping` with the chasing block (sec. 3.9: law and
  chasing work together; the block publishes the dynamic allowance D_i and the index scale the
  barrier uses), block defaults except `bias_gain: 0` (section 4). "gust allowance": the
  chasing block's `route: gust` (D = k sigma, eq. 3.44) instead of the Weibull/Gumbel route.

Measures, the same for every variant:

- **Reliability index, offline**: `posmoor.analysis.reliability_post.reliability_index` on the
  recorded `line_tension_fairlead`, sampled at 1 s, over a 1200-s window moved every 60 s: the
  chasing block's own statistics (Weibull fit of the window's peaks, Gumbel law of the 3-hour
  maximum, eq. 3.42-3.43, with the block's gust-factor fallbacks), delta = (T_c - T - D) /
  sqrt((0.1 T_c)^2 + sigma_ex^2). The minimum over lines and windows is tabulated. It
  reproduces the block's online index to 2e-3 relative (test_reliability_study.py; the small
  difference is finding 1 below). **Online**: the chasing block's recorded
  `reliability_index` (t >= 1200 s) and, for backstepping, delta_s + the recorded
  `reliability_margin` (its barrier's instantaneous quasi-static index with the chasing block's
  allowance).
- **Max. line tension** and **max. offset** |(x, y)| over the 3 hours (0.2-s samples).
- **Thruster energy**. The ideal actuator records the delivered load `tau_thrusters_cmd`, not
  a power. Two measures: the integral of the bollard-pull shaft power of the horizontal thrust
  shared equally by the eight 4 MW azimuths, P = 8 * 2 pi KQ / KT^1.5 (F/8)^1.5 / (sqrt(rho) D)
  (thesis eq. 2.28e-2.29, Smogeli 2006 unit: KT0 0.445, KQ0 0.0666, D 4 m), a lower bound of
  what an allocator needs; and the mechanical work integral of |tau . nu| that the brief
  names (small, because a station-keeping rig hardly moves: it measures work done on the
  rig, not fuel). The two "QP thrusters" rows use `thrusters: {{method: qp}}` and its recorded
  shaft `power`.

## 2. Results

{tables["storm"]}
{tables["line-break"]}
![comparison](figures/reliability-comparison.png)

![index over time](figures/reliability-index-time.png)

{tables["loops"]}
{tables["qp"]}
{tables["qp-lb"]}
## 3. What the numbers say

**Fixed setpoint + PID on the intact spread.** With integral action the PID holds the rig at
the mooring centre (max offset {spid["max_offset"]:.1f} m), so every line stays near its
pretension: max tension {m(spid):.2f} MN ({spid["max_util"]:.2f} MBL), minimum index
{spid["offline_min"]:.2f}. The price is that the thrusters carry the whole mean environmental
load: a mean horizontal thrust of {spid["thrust_mean"]:.2f} MN. The eight azimuths together
deliver at most about {cap / 1e6:.1f} MN at bollard pull (4 MW each, Smogeli's coefficients), so
**with the ideal actuator this loop asks for more than the rig has**; its bollard-law power,
{spid["power_prop_mean"]:.0f} MW mean, is more than the 32 MW installed. With the QP allocation
and the azimuth-thruster dynamics in the loop ("QP thrusters" tables) the thrust saturates
(mean {sqp["thrust_mean"]:.2f} MN delivered), the rig is pushed downwind (mean x
{mx(sqp):.1f} m, max offset {sqp["max_offset"]:.1f} m) and the smallest index falls to
{_f(sqp["offline_min"])}, max tension {m(sqp):.2f} MN, at {_f(sqp.get("power_recorded_mean"))} MW
mean recorded shaft power.

**Setpoint chasing + PID, intact.** With the ideal actuator, chasing moves the setpoint up to
{float(np.max(sch["series"]["sp_x"])):.1f} m upwind to unload the windward lines: minimum index
{sch["offline_min"]:.2f} against {spid["offline_min"]:.2f} for the fixed setpoint, max tension
{m(sch):.2f} against {m(spid):.2f} MN, at
{100 * (sch["energy_prop"] / spid["energy_prop"] - 1):+.0f} % thruster energy (bollard proxy).
Both are far above the threshold: **a fixed setpoint with integral action and unlimited thrust
leaves chasing almost nothing to gain**, because a rig held at the centre already has every
line at its pretension, and the dynamic part of the tension hardly depends on the setpoint.
**Where chasing does help is with real thrusters.** With the QP allocation the fixed setpoint
cannot be held, and chasing moves the setpoint up to
{float(np.max(scqp["series"]["sp_x"])):.1f} m north (the safety radius is 20 m), which brings
the rig's mean position back to x = {mx(scqp):.1f} m (fixed: {mx(sqp):.1f} m): smallest index
{_f(scqp["offline_min"])} against {_f(sqp["offline_min"])}, max tension {m(scqp):.2f} against
{m(sqp):.2f} MN, max offset {scqp["max_offset"]:.1f} against {sqp["max_offset"]:.1f} m, for
{100 * (scqp.get("energy_recorded", np.nan) / sqp.get("energy_recorded", np.nan) - 1):+.0f} %
recorded thruster energy. In effect the chasing setpoint makes the saturated loop push harder
upwind; the reliability criterion tells it in which direction and how far.

**After the line break.** Ideal actuator: fixed + PID minimum index {lpid["offline_min"]:.2f},
max tension {m(lpid):.2f} MN; chasing + PID {lch["offline_min"]:.2f} and {m(lch):.2f} MN.
{
        "Chasing does better"
        if lch["offline_min"] > lpid["offline_min"]
        else "Chasing does **not** do better"
    } here: with unlimited thrust holding the rig near the centre,
the break of line 1 moves its share onto line 2 and the thrusters, and the chasing objective
(eq. 3.48, the weighted **sum** of squared shortfalls from the target index) trades the worst
line against the others rather than maximising the smallest index, and it reacts only as its
1200-s windows fill with post-break statistics. **With the QP thrusters the picture turns:**
the saturated fixed-setpoint loop lets the rig fall back onto line 2 (smallest index
{_f(lqp["offline_min"])}, max tension {m(lqp):.2f} MN, offset {lqp["max_offset"]:.1f} m),
while chasing moves the setpoint to relieve it and reaches {_f(lcqp["offline_min"])}
({m(lcqp):.2f} MN, {lcqp["max_offset"]:.1f} m) at
{100 * (lcqp["energy_recorded"] / lqp["energy_recorded"] - 1):+.0f} % recorded thruster energy:
the largest gain of chasing in the study, although neither meets the threshold of
{THRESHOLD:g} after the break in this storm. Backstepping with the QP thrusters:
{_f(lbq["offline_min"])} ({m(lbq):.2f} MN, {lbq["max_offset"]:.1f} m, {_div(lbq)}). Passive,
the broken spread reaches {lp["max_util"]:.2f} MBL and an index of {lp["offline_min"]:.2f}, offset
{lp["max_offset"]:.1f} m.

**Without integral action (PD)**, the rig settles downwind: fixed + PD max offset
{spd["max_offset"]:.1f} m, index {spd["offline_min"]:.2f}; chasing + PD (incremental update,
which works off the static offset) {scpd["max_offset"]:.1f} m and {scpd["offline_min"]:.2f}.
{
        "Chasing brings the offset back"
        if scpd["max_offset"] < spd["max_offset"]
        else "Chasing does not reduce the offset"
    } but {"raises" if scpd["offline_min"] > spd["offline_min"] else "does not raise"} the smallest
index, for the reason above (its incremental setpoint also wanders: up to
{float(np.max(scpd["series"]["sp_x"])):.1f} m north and {pd_y:.1f} m sideways). The honest
summary: **with unlimited thrust, chasing does not beat a fixed setpoint on the minimum
index, with or without integral action, intact or after the break; with the real, saturating
thrusters it does, a little on the intact spread ({_f(sqp["offline_min"])} -> {
        _f(scqp["offline_min"])
    }) and clearly after the line break ({_f(lqp["offline_min"])} -> {_f(lcqp["offline_min"])})**.

**Backstepping** acts only where it is needed: the ramp f of eq. 3.54 is zero while every
margin delta - delta_s exceeds 3 (law off, passive mooring) and one below a margin of 1. In the
intact storm (true states, Weibull allowance) it keeps every line above the threshold by both
measures (offline {sbs["offline_min"]:.2f}, online {_f(sbs.get("online_bs_min"))}) with a mean
thrust of {sbs["thrust_mean"]:.2f} MN, {100 * sbs["energy_prop"] / spid["energy_prop"]:.0f} % of
the PID's thruster energy, letting the rig move up to {sbs["max_offset"]:.1f} m (max tension
{m(sbs):.2f} MN, {sbs["max_util"]:.2f} MBL). That is the best reliability per unit of energy in
the study, but only with the ideal actuator, and the law is **fragile** (section 4). With
the QP thrusters the law is {_div(sbq)} (the thrust saturates, so the run-away of finding 2
cannot happen) but it **no longer keeps the index above the threshold**: offline
{_f(sbq["offline_min"])}, its own online index {_f(sbq.get("online_bs_min"))}, max tension
{m(sbq):.2f} MN, at {_f(sbq.get("power_recorded_mean"))} MW mean recorded power; with the
observer {_div(sboq)}, index {_f(sboq["offline_min"])}; after the line break
{_f(lbq["offline_min"])}. The barrier argument assumes the demanded tau is delivered; the law
switches on late (margin below 3) and then asks for more than the azimuths give, whereas the
PID has been pushing all along.

## 4. Backstepping: nominal index, observer, Lyapunov function

{tables["bs"]}
- **Nominal case, every index above the threshold**: yes for "backstepping" (true states,
  Weibull allowance, ideal actuator, 3 h bounded): offline minimum {sbs["offline_min"]:.2f},
  online {_f(sbs.get("online_bs_min"))}; **not** with the QP thrusters
  ({_f(sbq["offline_min"])}, section 3). With the gust-factor allowance the loop is bounded in every
  case run (storm {_div(sg)}, storm with observer {_div(sgo)}, line break {_div(lg)}) and its
  own online index stays above 3 ({_f(sg.get("online_bs_min"))}, {_f(sgo.get("online_bs_min"))},
  {_f(lg.get("online_bs_min"))}), but by the Weibull measure the index falls to
  {sg["offline_min"]:.2f} / {sgo["offline_min"]:.2f} / {lg["offline_min"]:.2f}: the Gaussian gust
  factor underestimates the extreme of a tension dominated by slow drift, so the law believes it
  has margin it does not have. Without the chasing block (allowance 0, the quasi-static index
  only) the law hardly ever switches on (mean f {snc["ramp_mean"]:.3f}) and the offline index
  is {snc["offline_min"]:.2f}, as passive.
- **With the observer** (`observer: {{kind: passive}}`, `sensors: {{}}`): with the gust
  allowance the closed loop is {_div(sgo)}; |eta_hat - eta| in (x, y) stays below
  {_f(sgo.get("observer_max_error"), "{:.1f}")} m, which is the wave-frequency motion the
  observer leaves out of its low-frequency estimate. With the Weibull allowance it
  **{_div(sbo)}**, and so does the line-break run ({_div(lbs)}) and the run with the block's
  default bias adaptation, `bias_gain: 0.1` ({_div(sdef)}); the table's rows for those runs
  cover the run up to its last 1800-s checkpoint before the divergence. The causes are
  findings 2 and 3.
- **Lyapunov function**: in calm water with the rig released 30 m south (windward lines 1 and
  8 loaded), the law forced fully on (f = 1) and the passive observer in the loop, the recorded
  `lyapunov` V falls from {calm["V_first"]:.3g} J to {calm["V_last"]:.3g} J in 900 s; it grows
  in {calm["V_increases"]} of {calm["V_steps"]} steps, by at most {calm["V_largest_increase"]:.3g}
  J ({calm["V_largest_increase"] / calm["V_first"]:.1e} of V(0)): the O(sample time) and
  observer-error terms the block's notes predict. In the storm V is bounded but not decreasing,
  as it must be: the waves and the slow drift feed it (V' = -w^T K1 P^-1 w - z2^T K2 z2 + the
  disturbance's work), and most of the time f < 1, where the design makes no claim.

![Lyapunov](figures/reliability-lyapunov.png)

## 5. Findings in other modules (not fixed here)

1. **`bus["line_tension"]` is not the tension at the state the blocks see**
   (`src/posmoor/simulation/engine.py` line 487, `bus["line_tension"] = p.ml[8].copy()`). The
   kernel leaves in `ml[8]` the fairlead tension of the last RK4 stage evaluated (the k4 stage
   of the previous step, `src/posmoor/simulation/kernel.py`), while the recorded
   `line_tension_fairlead` is the k1 stage at the step's start state. Reproduction: run
   `storm-reliability` with `setpoint_chasing={{}}`, `setpoint_chasing.window=300`, 400 s, and
   compare the block's `_tw[0].values()` with `line_tension_fairlead` at 1-s samples: up to
   15.6 N apart (1.3e-5 relative), enough to move the Weibull index by 3e-4. Fix: call
   `spread_force_kernel(x[:6], *p.ml[:8], np.zeros(6), p.ml[8], p.ml[9])` before writing the
   bus, as line 453 does at t = 0 (or keep a copy of the k1-stage tensions in the kernel).
2. **The backstepping law diverges when its allowance jumps**
   (`src/posmoor/control/backstepping.py`, `BacksteppingBlock.update`/`evaluate`, `barrier`).
   The law holds the chasing block's `line_tension_allowance` D_i constant, but the block
   re-estimates it every `update_interval` from a Weibull fit, and it jumps (in the observer
   run the smallest margin fell from 3.07 to 0.64 at t = 6119 s, a chasing update, with no
   change in tension, and back to 3.55 one update later). A jump to a margin <= 0 puts
   `barrier` on its floor (1e-3 m_on, gradient -1/m ~ -1000), the backward difference
   `(gradB - gradB_prev) / h` of one sample multiplies it, and the ideal actuator delivers
   tens of MN (the demand alternated +20/-4.5 MN before the divergence; the thrusters can give
   about {cap / 1e6:.0f} MN). Reproduction: `posmoor run storm-reliability --set
   control.mode=backstepping --set setpoint_chasing={{}} --set "observer={{kind: passive}}"
   --set "sensors={{}}"` diverges at t = 6239.8 s; `posmoor run line-break --set
   control.mode=backstepping --set setpoint_chasing={{}}` at t = 5341.2 s. Proposed fix: blend
   D_i and s_i in over one update interval (continuous margins, so B is continuous in time),
   drop the d gradB/dt term on a sample where the statistics changed, cap the barrier force
   (e.g. at the attainable thrust) instead of flooring the margin at 1e-3 m_on, and saturate
   tau at the thruster envelope.
3. **The bias adaptation winds up while the law is ramped down** (same file, `update`:
   `b_hat += h f Gamma R z2`). It is frozen only at f = 0; for 0 < f < 1 with the rig far from
   its setpoint (the chasing setpoint walks to the 20-m safety radius while the ramped law does
   not hold the rig there) b_hat integrated to -7.8 MN in surge by t = 8900 s, and the run with
   the default `bias_gain: 0.1` diverges at t = 9179.4 s (`posmoor run storm-reliability --set
   control.mode=backstepping --set setpoint_chasing={{}} --set backstepping.bias_gain=0.1`).
   Proposed fix: adapt only at f = 1 (where the error equation holds) and project b_hat onto a
   bounded set (|b_hat| below the attainable thrust). The study scenarios set `bias_gain: 0`.
4. **Setpoint chasing in "absolute" mode assumes the loop holds the rig on its setpoint**
   (`src/posmoor/guidance/setpoint_chasing.py`, `_chase`): with a loop that does not (the ramped
   backstepping law, or saturated thrusters) it keeps adding `max_step` towards its optimum and
   parks the setpoint on the safety circle (x = +20 m here, 30 m upwind of the passive rig).
   Proposed fix: limit the setpoint to a band around the measured mean position, or use the
   incremental mode when the positioning loop has no integral action.
5. **A statistics window too short for the sea state is reported as a bare `ValueError` at
   run time** (`SetpointChasingBlock.reset` -> `check_window`, raised from `Simulation.run`),
   not as a `ScenarioError` when the scenario is built (`scenario_blocks` only wraps the
   blocks' constructors). Reproduction: `posmoor run storm-reliability --set
   setpoint_chasing.window=60`. Fix: call `check_window` in `scenario_blocks` (the sea state
   is known there), or wrap `reset` errors the same way.

## 6. Limits of this study

One seed per variant (no Gumbel fit to per-seed maxima, references.md), quasi-static lines,
the ideal actuator outside the "QP thrusters" tables (unlimited thrust, which flatters the PID
and lets the backstepping law's demand run away), thruster energy by the bollard-law proxy
there (the QP runs used `posmoor.thrusters` allocation/azimuth code that had uncommitted
changes in the working tree when this study was run), and a storm of about a 1-year return
period, chosen because the 100-year contour sea states break the passive spread.
"""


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
