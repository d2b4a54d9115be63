"""The hybrid position-mooring studies of issue 13 (docs/hybrid-study.md): fuel and the storm.

The study itself is the notebook ``studies/hybrid-study.md`` (rendered into
``docs/hybrid-study.md`` from the committed results, ``RUN`` reruns parts); the actions are
also a command line, run from the repository root:

    nice python -m posmoor.studies.hybrid fuel  --store runs/hybrid [--workers 1]
    nice python -m posmoor.studies.hybrid storm --store runs/hybrid [--workers 1]
    python -m posmoor.studies.hybrid report --store runs/hybrid --out docs \
        [--reuse OLD_STORE --fresh "seed=1 mode=supervisor" ...] [--rows-from OLD.json]
    nice python -m posmoor.studies.hybrid storm --store runs/hybrid --only mode=supervisor
    python -m posmoor.studies.hybrid converge --store runs/hybrid --out docs [--seed 5]
    nice python -m posmoor.studies.hybrid stress --out docs

``fuel`` runs the plan ``studies/hybrid-fuel.yaml`` (thesis-study, 3 h, hybrid against DP on
5 seeds) and ``storm`` the plan ``studies/hybrid-storm.yaml`` (hybrid-storm, 12 h, supervisor,
PID+RPD, damping, passive and DP on 5 seeds), both through ``posmoor.batch`` (Dask, one
worker by default): a killed study resumes where it stopped, finished cases are kept.
``report`` reads every finished case's time series and writes
``OUT/figures/supervision/<plan>.json`` (per case and mean/spread per mode) and the figures
beside it. Metrics per case: thruster fuel (what the recorded thruster power adds to the
diesel-electric plant's fuel for the hotel load: ``fuel(P + hotel) - fuel(hotel)``, so a
passive rig burns none) [t] and its split by mode; largest offset of CO from the
mooring centre [m]; smallest line reliability index (thesis eq. 3.47, offline from the
recorded fairlead tensions, :func:`posmoor.analysis.reliability_post.reliability_index`) [-];
largest fairlead tension [N]; largest total thruster power as a share of installed [-]; time in
each mode [h]; number of switches and the shortest time between two [s]. The fuel report also
draws one hybrid seed over the 3 hours (``hybrid-fuel-seed3.png``: mode, offset, thruster
power against the 50 % criterion and the power limit, demand). ``converge`` compares one storm
seed's supervisor and fixed PID+RPD records after the supervisor's last switch into
positioning (``hybrid-storm-convergence.json`` / ``.png``: the largest difference of position,
fairlead tension and PID integrator per 200 s, and the smallest reliability index of both
runs at every shift of the index's 60-s update grid around the worst window). ``stress``
reruns the fuel plan's hybrid seed 3 with positioning forced (rule at 12 m, release 8 m),
with and without the allocation's thrust-sum bound (``hybrid-fuel-stress.json`` / ``.png``).
"""

from __future__ import annotations

import argparse
import json
import math
from collections.abc import Iterable
from pathlib import Path
from typing import Any

import numpy as np
import xarray as xr

#: the repository's studies/ folder, where the two plans live (the study runs from a checkout)
STUDIES = Path(__file__).resolve().parents[3] / "studies"
PLANS = {"fuel": STUDIES / "hybrid-fuel.yaml", "storm": STUDIES / "hybrid-storm.yaml"}
MODE_NAMES = ("passive", "damping", "positioning", "reliability", "dp-assist")
#: fixed-mode variants without a supervisor: the mode their whole run counts as
FIXED = {"pid+rpd": "positioning", "passive": "passive", "dp": "dp", "damping": "damping"}


def run(part: str, store: Path, workers: int, only: tuple[str, ...] = ()) -> None:
    """Run (or resume) one plan into the store; ``only``: just the cases whose label holds
    one of these strings (e.g. ``mode=supervisor`` after a rule change)."""
    import posmoor.batch
    from posmoor.batch.plan import ExpandedPlan, expand
    from posmoor.batch.runner import _loaded

    ex = expand(*_loaded(str(PLANS[part])))
    if only:
        cases = [c for c in ex.cases if any(o in c.label for o in only)]
        if not cases:
            raise SystemExit(f"--only {list(only)}: no case of {ex.plan.name} matches")
        ex = ExpandedPlan(ex.plan, ex.axes, cases, ex.source)
    # a changed plan replaces its manifest; the cases both versions share are kept
    rep = posmoor.batch.run(ex, store, workers=workers, replace_plan=True)
    print(rep)


def installed_power(plant: Any) -> float:
    """Sum of the rig's thrusters' rated motor power [W] (CyberRig I: 8 x 4 MW)."""
    from posmoor.thrusters.rig import vessel_thrusters

    return float(sum(t.max_power for t in vessel_thrusters(plant.vessel)))


def case_metrics(
    ds: xr.Dataset, sc: Any, mbl: np.ndarray | None, label: str, installed: float
) -> dict:
    """The study's metrics of one run (module docstring)."""
    from posmoor.analysis.reliability_post import reliability_index
    from posmoor.analysis.summary import startup_mask
    from posmoor.thrusters.power import fuel_rate

    keep = ~startup_mask(ds)
    ds = ds.isel(time=np.flatnonzero(keep))
    t = np.asarray(ds.time.values, dtype=float)
    dt = np.gradient(t)
    eta = ds.eta.values
    row: dict = {"case": label, "duration_h": float(t[-1] - t[0]) / 3600.0}
    row["offset_max_m"] = float(np.nanmax(np.hypot(eta[:, 0], eta[:, 1])))
    if "mode" in ds:
        mode = np.asarray(ds["mode"].values, dtype=int)
        listed = [MODE_NAMES[m] for m in mode]
    else:
        fixed = FIXED[label.split("mode=")[-1]]
        listed = [fixed] * t.size
    names = np.asarray(listed)
    row["hours_in_mode"] = {
        m: float(dt[names == m].sum() / 3600.0) for m in dict.fromkeys(names.tolist())
    }
    if "power" in ds and sc.thrusters is not None:
        p = np.clip(np.nan_to_num(ds["power"].values), 0.0, None).sum(axis=1)
        pp = sc.thrusters.power_plant
        # the fuel the thrusters add to the hotel load's (passive: 0); the plant burning for
        # the thrusters alone would charge idle generators to them (13.7 t/day at no thrust)
        hotel = np.full_like(p, pp.hotel_load * pp.efficiency)
        fr = (
            fuel_rate(p + hotel, pp.generators, pp.rating, pp.efficiency).kg_per_s
            - fuel_rate(hotel, pp.generators, pp.rating, pp.efficiency).kg_per_s
        )
        alone = fuel_rate(p, pp.generators, pp.rating, pp.efficiency).kg_per_s
        row["fuel_t"] = float(np.sum(fr * dt) / 1e3)
        row["fuel_t_thrusters_alone"] = float(np.sum(alone * dt) / 1e3)
        row["fuel_t_by_mode"] = {
            m: float(np.sum((fr * dt)[names == m]) / 1e3) for m in dict.fromkeys(names.tolist())
        }
        row["power_max_share"] = float(p.max() / installed)
        row["power_mean_MW"] = float(p.mean() / 1e6)
    else:
        row["fuel_t"] = row["fuel_t_thrusters_alone"] = 0.0
        row["fuel_t_by_mode"] = {}
        row["power_max_share"] = 0.0
        row["power_mean_MW"] = 0.0
    row["fuel_t_per_day"] = row["fuel_t"] / (row["duration_h"] / 24.0)
    row["fuel_t_per_day_thrusters_alone"] = row["fuel_t_thrusters_alone"] / (
        row["duration_h"] / 24.0
    )
    if "line_tension_fairlead" in ds and mbl is not None:
        ten = ds["line_tension_fairlead"]
        row["tension_max_MN"] = float(np.nanmax(ten.values) / 1e6)
        row["utilisation_max"] = float(np.nanmax(np.nanmax(ten.values, axis=0) / mbl))
        if t[-1] - t[0] > 1200.0:  # the index's 20-minute window
            ri = reliability_index(ds, mbl, sample_time=float(t[1] - t[0]))
            row["reliability_index_min"] = float(np.nanmin(ri.values))
        else:
            row["reliability_index_min"] = math.nan
    else:
        row["tension_max_MN"] = row["utilisation_max"] = row["reliability_index_min"] = math.nan
    events = json.loads(ds.attrs.get("events", "[]"))
    sw = [float(te) for te, m in events if m.startswith("mode-switch")]
    row["switches"] = len(sw)
    row["switch_gap_min_s"] = float(np.min(np.diff(sw))) if len(sw) > 1 else math.nan
    row["switch_events"] = [m for _, m in events if m.startswith("mode-switch")]
    return row


def _summary(rows: list[dict]) -> dict:
    """Mean and spread (sample std, min, max) per mode over the seeds."""
    by: dict[str, list[dict]] = {}
    for r in rows:
        by.setdefault(r["case"].split("mode=")[-1], []).append(r)
    out = {}
    keys = (
        "fuel_t",
        "fuel_t_thrusters_alone",
        "fuel_t_per_day",
        "fuel_t_per_day_thrusters_alone",
        "offset_max_m",
        "reliability_index_min",
        "tension_max_MN",
        "utilisation_max",
        "power_max_share",
        "power_mean_MW",
        "switches",
        "switch_gap_min_s",
    )
    for mode, rs in by.items():
        s: dict = {"seeds": len(rs)}
        for k in keys:
            x = np.array([r[k] for r in rs], dtype=float)
            ok = x[np.isfinite(x)]
            s[k] = {
                "mean": float(ok.mean()) if ok.size else math.nan,
                "std": float(ok.std(ddof=1)) if ok.size > 1 else math.nan,
                "min": float(ok.min()) if ok.size else math.nan,
                "max": float(ok.max()) if ok.size else math.nan,
            }
        modes = sorted({m for r in rs for m in r["hours_in_mode"]})
        s["hours_in_mode"] = {
            m: float(np.mean([r["hours_in_mode"].get(m, 0.0) for r in rs])) for m in modes
        }
        s["fuel_t_by_mode"] = {
            m: float(np.mean([r["fuel_t_by_mode"].get(m, 0.0) for r in rs])) for m in modes
        }
        out[mode] = s
    return out


def _reused_record(reuse: Path | None, plan: str, label: str) -> Path | None:
    """The time series of the case ``label`` in an older store's manifest of ``plan``.

    For cases whose scenario did not change but whose hash did (the scenario model gained
    fields with defaults since that store was written; golden results are unchanged by
    such fields), so that only the changed cases are rerun.
    """
    if reuse is None:
        return None
    man = reuse / "plans" / f"{plan}.json"
    if not man.exists():
        return None
    for c in json.loads(man.read_text())["cases"]:
        if c["label"] == label:
            ts = reuse / "cases" / f"{c['hash']}.ts.nc"
            return ts if ts.exists() else None
    return None


def report(
    part: str,
    store: Path,
    out: Path,
    reuse: Path | None = None,
    fresh: tuple[str, ...] = (),
    rows_from: Path | None = None,
) -> dict:
    """Metrics of every finished case of a plan, written as JSON (and figures).

    A case missing from ``store`` is read from ``reuse`` (an older store of the same plan,
    matched by label, see :func:`_reused_record`) unless its label is in ``fresh`` (the cases
    a change touched: they must come from ``store``). Its row says ``"record": "reused"``.
    ``rows_from``: an earlier report's JSON (e.g. the committed one): its rows of reused
    records are taken as they are (the same record gives the same metrics; the offline
    reliability index is the slow part), and so is its row of a case that neither store
    holds and that is not in ``fresh`` (the stores those rows came from may be gone; their
    ``record`` then says "row from <file>").
    """
    known: dict[str, dict] = {}
    if rows_from is not None:
        known = {r["case"]: r for r in json.loads(rows_from.read_text())["cases"]}
    from posmoor.batch.plan import expand
    from posmoor.batch.runner import _loaded
    from posmoor.simulation.engine import Simulation

    ex = expand(*_loaded(str(PLANS[part])))
    rows = []
    mbl: np.ndarray | None = None
    installed = installed_power(Simulation(ex.cases[0].scenario, control_system=False).plant)
    for c in ex.cases:
        ts = store / "cases" / f"{c.hash}.ts.nc"
        source = "this store"
        if not ts.exists() and c.label not in fresh:
            ts = _reused_record(reuse, ex.plan.name, c.label) or ts
            source = "reused"
        if not ts.exists():
            if c.label in known and c.label not in fresh:
                row = dict(known[c.label])
                if row.get("record") != "reused":
                    row["record"] = f"row from {rows_from.name}"  # type: ignore[union-attr]
                rows.append(row)
            continue
        if source == "reused" and c.label in known and known[c.label].get("record") == "reused":
            rows.append(known[c.label])
            continue
        if mbl is None and c.scenario.mooring is not None and c.scenario.mooring.layout:
            plant: Any = Simulation(c.scenario, control_system=False).plant
            mbl = np.asarray(plant.mooring_system.mbl, dtype=float)
        with xr.open_dataset(ts, engine="h5netcdf") as ds:
            ds = ds.load()
        has_lines = c.scenario.mooring is not None and c.scenario.mooring.type != "none"
        rows.append(case_metrics(ds, c.scenario, mbl if has_lines else None, c.label, installed))
        rows[-1]["record"] = source
        if part == "storm" and "mode=supervisor" in c.label and "seed=1 " in c.label + " ":
            _storm_figure(ds, out / "figures" / "supervision" / "storm-supervisor-seed1.png")
    res: dict[str, Any] = {"plan": ex.plan.name, "cases": rows, "summary": _summary(rows)}
    if part == "storm":
        res["claim"] = storm_claim(rows)
    if part == "fuel":
        _fuel_figure(ex, store, reuse, installed, out / "figures" / "supervision")
    path = out / "figures" / "supervision" / f"{ex.plan.name}.json"
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(res, indent=1))
    _summary_figure(res["summary"], ex.plan.name, path.with_suffix(".png"))
    md = markdown_summary(res["summary"])
    if part == "storm":
        md += "\n" + markdown_claim(res["claim"])
    path.with_suffix(".md").write_text(md)
    print(json.dumps(res["summary"], indent=1))
    return res


#: the storm claim's safety figures: (key, larger is worse)
SAFETY = (("offset_max_m", True), ("tension_max_MN", True), ("reliability_index_min", False))
#: fixed modes that keep the lines (DP drifts off without them: no tension or index)
FIXED_MOORED = ("pid+rpd", "damping", "passive")


def storm_claim(rows: list[dict]) -> dict:
    """Per seed and for the mean: the supervisor against the best fixed mode on each safety
    figure (largest offset, largest tension, smallest reliability index), and fuel against
    fixed PID+RPD. ``ok`` is "no worse" at the printed precision (0.1 m, 0.01 MN, 0.01)."""
    by: dict[str, dict[str, dict]] = {}
    for r in rows:
        seed, mode = r["case"].split()[0].split("=")[1], r["case"].split("mode=")[-1]
        by.setdefault(seed, {})[mode] = r
    tol = {"offset_max_m": 0.05, "tension_max_MN": 0.005, "reliability_index_min": 0.005}
    seeds = sorted(s for s, m in by.items() if "supervisor" in m and "pid+rpd" in m)
    out: dict = {"seeds": {}, "mean": {}}

    def compare(sup: dict, fixed: dict[str, dict]) -> dict:
        res = {}
        for k, worse_up in SAFETY:
            vals = {m: fixed[m][k] for m in FIXED_MOORED if m in fixed}
            best = (min if worse_up else max)(vals, key=lambda m: vals[m])
            d = sup[k] - vals[best]
            ok = d <= tol[k] if worse_up else d >= -tol[k]
            res[k] = {"supervisor": sup[k], "best_fixed": best, "best": vals[best], "ok": ok}
        res["fuel_t"] = {
            "supervisor": sup["fuel_t"],
            "pid+rpd": fixed["pid+rpd"]["fuel_t"],
            "ok": sup["fuel_t"] < fixed["pid+rpd"]["fuel_t"],
        }
        return res

    for s in seeds:
        out["seeds"][s] = compare(by[s]["supervisor"], by[s])
    if seeds:
        keys = [k for k, _ in SAFETY] + ["fuel_t"]
        modes = ["supervisor", *FIXED_MOORED]
        mean = {
            m: {k: float(np.mean([by[s][m][k] for s in seeds])) for k in keys}
            for m in modes
            if all(m in by[s] for s in seeds)
        }
        out["mean"] = compare(mean["supervisor"], mean)
    return out


def markdown_claim(claim: dict) -> str:
    """The storm claim per seed and for the mean as a markdown table."""
    head = (
        "| seed | max offset [m] sup / best fixed | max tension [MN] sup / best fixed "
        "| min index sup / best fixed | fuel [t] sup / PID+RPD |"
    )
    out = [head, "|---|---|---|---|---|"]
    items = [*claim["seeds"].items()] + ([("mean", claim["mean"])] if claim["mean"] else [])
    for seed, c in items:
        cells = []
        for k, nd in (("offset_max_m", 1), ("tension_max_MN", 2), ("reliability_index_min", 2)):
            e = c[k]
            mark = "ok" if e["ok"] else "**worse**"
            cells.append(
                f"{e['supervisor']:.{nd}f} / {e['best']:.{nd}f} ({e['best_fixed']}) {mark}"
            )
        f = c["fuel_t"]
        more = "ok" if f["ok"] else "**more**"
        cells.append(f"{f['supervisor']:.1f} / {f['pid+rpd']:.1f} {more}")
        out.append(f"| {seed} | " + " | ".join(cells) + " |")
    return "\n".join(out) + "\n"


def markdown_summary(summary: dict) -> str:
    """The per-mode summary as a markdown table: mean +- sample std (min-max) over seeds."""

    def cell(d: dict, f: float = 1.0, nd: int = 2) -> str:
        m, sd, lo, hi = (d[k] * f for k in ("mean", "std", "min", "max"))
        if not math.isfinite(m):
            return "-"
        if not math.isfinite(sd):
            return f"{m:.{nd}f}"
        return f"{m:.{nd}f} +- {sd:.{nd}f} ({lo:.{nd}f}-{hi:.{nd}f})"

    rows = (
        ("seeds", None),
        ("thruster fuel [t]", ("fuel_t", 1.0, 1)),
        ("thruster fuel [t/day]", ("fuel_t_per_day", 1.0, 1)),
        ("max offset [m]", ("offset_max_m", 1.0, 1)),
        ("min reliability index [-]", ("reliability_index_min", 1.0, 2)),
        ("max line tension [MN]", ("tension_max_MN", 1.0, 2)),
        ("max tension / MBL [-]", ("utilisation_max", 1.0, 3)),
        ("max power / installed [%]", ("power_max_share", 100.0, 0)),
        ("mean thruster power [MW]", ("power_mean_MW", 1.0, 1)),
        ("switches", ("switches", 1.0, 1)),
        ("shortest gap between switches [s]", ("switch_gap_min_s", 1.0, 0)),
    )
    modes = list(summary)
    out = ["| | " + " | ".join(modes) + " |", "|---|" + "---|" * len(modes)]
    for label, spec in rows:
        if spec is None:
            vals = [str(summary[m]["seeds"]) for m in modes]
        else:
            k, f, nd = spec
            vals = [cell(summary[m][k], f, nd) for m in modes]
        out.append(f"| {label} | " + " | ".join(vals) + " |")
    hours = [
        ", ".join(f"{k} {v:.2f}" for k, v in summary[m]["hours_in_mode"].items()) for m in modes
    ]
    out.append("| time in mode [h] | " + " | ".join(hours) + " |")
    fuel = [
        ", ".join(f"{k} {v:.2f}" for k, v in summary[m]["fuel_t_by_mode"].items()) for m in modes
    ]
    out.append("| fuel by mode [t] | " + " | ".join(fuel) + " |")
    return "\n".join(out) + "\n"


def _summary_figure(summary: dict, title: str, path: Path) -> None:
    """Bars (mean, with the seeds' min-max) of fuel, max offset and power peak per mode."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    modes = list(summary)
    panels = (
        ("fuel_t_per_day", "thruster fuel [t/day]", 1.0),
        ("offset_max_m", "max offset [m]", 1.0),
        ("power_max_share", "max power / installed [%]", 100.0),
        ("tension_max_MN", "max line tension [MN]", 1.0),
    )
    fig, axes = plt.subplots(1, len(panels), figsize=(3.2 * len(panels), 3.4))
    for ax, (k, label, f) in zip(axes, panels, strict=True):
        m = np.array([summary[x][k]["mean"] for x in modes]) * f
        lo = np.array([summary[x][k]["min"] for x in modes]) * f
        hi = np.array([summary[x][k]["max"] for x in modes]) * f
        ok = np.isfinite(m)
        x = np.arange(len(modes))
        ax.bar(x[ok], m[ok], color=[f"C{i}" for i in x[ok]])
        ax.errorbar(x[ok], m[ok], yerr=[m[ok] - lo[ok], hi[ok] - m[ok]], fmt="none", c="k")
        ax.set_xticks(x, modes, rotation=30, ha="right")
        ax.set_title(label, fontsize=10)
    n = max(summary[x]["seeds"] for x in modes)
    fig.suptitle(f"{title}: mean over up to {n} seeds (bars: min-max)")
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


def _storm_figure(ds: xr.Dataset, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    t = ds.time.values / 3600.0
    fig, ax = plt.subplots(4, 1, figsize=(8, 9), sharex=True)
    if "weather_hs" in ds:
        ax[0].plot(t, ds.weather_hs.values, label="Hs (history)")
    ax[0].set_ylabel("Hs [m]")
    ax[1].step(t, ds["mode"].values, where="post")
    ax[1].set_yticks(range(len(MODE_NAMES)), MODE_NAMES)
    eta = ds.eta.values
    ax[2].plot(t, np.hypot(eta[:, 0], eta[:, 1]), lw=0.5)
    ax[2].set_ylabel("offset [m]")
    if "power" in ds:
        ax[3].plot(t, np.clip(ds["power"].values, 0, None).sum(axis=1) / 1e6, lw=0.5)
    ax[3].set_ylabel("thruster power [MW]")
    ax[3].set_xlabel("time [h]")
    fig.suptitle("hybrid-storm, seed 1, under the supervisor")
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=90)
    plt.close(fig)


#: the fuel study's seed shown as a time series (the one whose peak reached 100 % before the
#: bumpless, power-limited positioning)
FUEL_FIGURE_SEED = 3


def _fuel_figure(ex: Any, store: Path, reuse: Path | None, installed: float, out: Path) -> None:
    """Mode, offset, thruster power and demand of one hybrid seed of the fuel plan over 3 h,
    with the watch circle, the positioning rule, the 50 % power criterion and the power limit
    (``hybrid-fuel-seed<N>.png``)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    label = f"seed={FUEL_FIGURE_SEED} mode=hybrid"
    case = next((c for c in ex.cases if c.label == label), None)
    if case is None:
        return
    ts = store / "cases" / f"{case.hash}.ts.nc"
    if not ts.exists():
        ts = _reused_record(reuse, ex.plan.name, label) or ts
    if not ts.exists():
        return
    with xr.open_dataset(ts, engine="h5netcdf") as ds:
        ds = ds.load()
    t = ds.time.values / 3600.0
    eta = ds.eta.values
    p = np.clip(np.nan_to_num(ds["power"].values), 0.0, None).sum(axis=1)
    dem = ds.tau_demand.values
    fig, ax = plt.subplots(4, 1, figsize=(8, 8.5), sharex=True)
    ax[0].step(t, ds["mode"].values, where="post")
    ax[0].set_yticks(range(3), MODE_NAMES[:3])
    ax[1].plot(t, np.hypot(eta[:, 0], eta[:, 1]), lw=0.5)
    ax[1].axhline(20.0, c="r", lw=1, label="watch circle 20 m")
    ax[1].axhline(15.0, c="k", ls=":", lw=1, label="positioning rule 15 m")
    ax[1].set_ylabel("offset [m]")
    ax[1].legend(fontsize=7, loc="upper right")
    ax[2].plot(t, 100.0 * p / installed, lw=0.5)
    ax[2].axhline(50.0, c="r", lw=1, label="criterion 50 %")
    share = case.scenario.supervisor.power_limit
    if share is not None:
        ax[2].axhline(100.0 * share, c="k", ls=":", lw=1, label="power limit (demand)")
    ax[2].set_ylabel("thruster power [% inst.]")
    ax[2].legend(fontsize=7, loc="upper right")
    ax[3].plot(t, np.hypot(dem[:, 0], dem[:, 1]) / 1e6, lw=0.5)
    ax[3].set_ylabel("|X, Y| demand [MN]")
    ax[3].set_xlabel("time [h]")
    fig.suptitle(f"hybrid-fuel, seed {FUEL_FIGURE_SEED}: the supervisor in the thesis-study sea")
    fig.tight_layout()
    out.mkdir(parents=True, exist_ok=True)
    fig.savefig(out / f"hybrid-fuel-seed{FUEL_FIGURE_SEED}.png", dpi=90)
    plt.close(fig)


#: the convergence figure's bin [s] and the index grid shifts around the worst window [s]
CONVERGE_BIN = 200.0
CONVERGE_SPAN = 1400.0


def converge(store: Path, out: Path, seed: int = 5) -> dict:
    """The supervisor's and fixed PID+RPD's storm records of one seed compared state by state
    after the supervisor's last switch into positioning (module docstring).

    A damped closed loop driven by the same waves forgets its initial state, so once both
    runs are in positioning their difference must decay; the index's minimum is then compared
    at every position of its update grid (2-s shifts of the record over one 60-s update
    interval), which shows how far the minimum of one 20-minute window moves with the grid.
    Writes ``OUT/figures/supervision/hybrid-storm-convergence.json`` and ``.png``.
    """
    from posmoor.analysis.reliability_post import reliability_index
    from posmoor.analysis.summary import startup_mask
    from posmoor.batch.plan import expand
    from posmoor.batch.runner import _loaded

    ex = expand(*_loaded(str(PLANS["storm"])))
    ds = {}
    for name in ("supervisor", "pid+rpd"):
        case = next(c for c in ex.cases if c.label == f"seed={seed} mode={name}")
        with xr.open_dataset(store / "cases" / f"{case.hash}.ts.nc", engine="h5netcdf") as d:
            ds[name] = d.load()
    sup, pid = ds["supervisor"], ds["pid+rpd"]
    t = np.asarray(sup.time.values, dtype=float)
    mode = np.asarray(sup["mode"].values, dtype=int)
    pos = MODE_NAMES.index("positioning")
    entered = np.flatnonzero((mode[1:] == pos) & (mode[:-1] != pos)) + 1
    t_sw = float(t[entered[-1]])
    left = np.flatnonzero(mode[entered[-1] :] != pos)  # positioning left again (storm's end)
    stop = float(t[-1] if left.size == 0 else t[entered[-1] + left[0]])
    de = sup.eta.values[:, :2] - pid.eta.values[:, :2]
    diff = {
        "position_m": np.hypot(de[:, 0], de[:, 1]),
        "tension_N": np.abs(
            sup.line_tension_fairlead.values - pid.line_tension_fairlead.values
        ).max(axis=1),
        "integrator_surge_m_s": np.abs(
            sup.pid_integral.values[:, 0] - pid.pid_integral.values[:, 0]
        ),
    }
    edges = np.arange(t_sw, stop, CONVERGE_BIN)
    bins = {
        k: [float(v[(t >= lo) & (t < lo + CONVERGE_BIN)].max()) for lo in edges[:-1]]
        for k, v in diff.items()
    }
    mbl = np.asarray(sup.line_mbl.values, dtype=float)
    step = float(t[1] - t[0])
    index = {}
    for m, d in ds.items():
        d = d.isel(time=np.flatnonzero(~startup_mask(d)))
        index[m] = reliability_index(d, mbl, sample_time=step)
    ri = index["pid+rpd"].values
    i, line = np.unravel_index(np.nanargmin(ri), ri.shape)
    t_worst = float(index["pid+rpd"].time.values[i])
    shifts: dict[str, list[float]] = {m: [] for m in ds}
    lo = t_worst - CONVERGE_SPAN - 1200.0
    for m, d in ds.items():
        d = d.sel(time=slice(lo, t_worst + CONVERGE_SPAN))
        for k in range(int(round(60.0 / step))):
            r = reliability_index(d.isel(time=slice(k, None)), mbl, sample_time=step)
            shifts[m].append(float(np.nanmin(r.values)))
    res = {
        "seed": seed,
        "switch_into_positioning_s": t_sw,
        "bin_s": CONVERGE_BIN,
        "bin_start_s": [float(x) for x in edges[:-1]],
        "max_difference": bins,
        "worst_window_end_s": t_worst,
        "worst_line": int(line) + 1,
        "index_min": {m: float(np.nanmin(v.values)) for m, v in index.items()},
        "index_min_over_grid_shifts": shifts,
        "index_shift_difference_max": float(
            np.max(np.abs(np.subtract(shifts["supervisor"], shifts["pid+rpd"])))
        ),
    }
    path = out / "figures" / "supervision" / "hybrid-storm-convergence.json"
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(res, indent=1))
    _converge_figure(res, path.with_suffix(".png"))
    print(json.dumps({k: v for k, v in res.items() if k not in ("bin_start_s",)}, indent=1))
    return res


def _converge_figure(res: dict, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    t = (np.array(res["bin_start_s"]) + res["bin_s"] - res["switch_into_positioning_s"]) / 3600
    labels = {
        "position_m": "position [m]",
        "tension_N": "fairlead tension [N]",
        "integrator_surge_m_s": "PID integrator, surge [m s]",
    }
    fig, ax = plt.subplots(1, 2, figsize=(10, 3.8))
    for k, label in labels.items():
        ax[0].semilogy(t, np.maximum(res["max_difference"][k], 1e-12), label=label)
    tw = (res["worst_window_end_s"] - res["switch_into_positioning_s"]) / 3600
    ax[0].axvline(tw, c="k", ls=":", lw=1, label="worst index window ends")
    ax[0].set_xlabel("time after the switch into positioning [h]")
    ax[0].set_ylabel("largest difference per 200 s")
    ax[0].legend(fontsize=7)
    ax[0].set_title("supervisor against fixed PID+RPD", fontsize=10)
    sh = res["index_min_over_grid_shifts"]
    x = 2.0 * np.arange(len(sh["pid+rpd"]))
    ax[1].plot(x, sh["pid+rpd"], "o", ms=6, mfc="none", label="fixed PID+RPD")
    ax[1].plot(x, sh["supervisor"], "x", ms=5, label="supervisor")
    ax[1].set_xlabel("shift of the index's update grid [s]")
    ax[1].set_ylabel("min reliability index [-]")
    ax[1].legend(fontsize=7)
    ax[1].set_title("around the worst window", fontsize=10)
    fig.suptitle(f"hybrid-storm, seed {res['seed']}: the two runs converge")
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


#: the stress case (docs/supervision.md, "Positioning under stress"): the fuel plan's hybrid
#: seed 3 with its positioning rule at 12 m (release 8 m), with and without the allocation bound
STRESS_SEED = 3
STRESS_RULE = {"threshold": 12.0, "hysteresis": 4.0}
#: the power share that counts a positioning sample as a peak [-]
STRESS_PEAK_SHARE = 0.4


def stress_scenario(bound: bool = True) -> Any:
    """The stress case's scenario: the fuel plan's ``seed=3 mode=hybrid`` case, its offset rule
    (positioning) at :data:`STRESS_RULE`; ``bound=False`` drops ``thrusters.thrust_sum_bound``."""
    from posmoor.batch.plan import expand
    from posmoor.batch.runner import _loaded
    from posmoor.scenario.loader import scenario_from_dict

    ex = expand(*_loaded(str(PLANS["fuel"])))
    case = next(c for c in ex.cases if c.label == f"seed={STRESS_SEED} mode=hybrid")
    d = case.scenario.model_dump(mode="json")
    rules = [r for r in d["supervisor"]["rules"] if r["mode"] == "positioning"]
    if len(rules) != 1 or rules[0]["signal"] != "offset":
        raise ValueError(f"{PLANS['fuel'].name}: expected one offset rule into positioning")
    rules[0].update(STRESS_RULE)
    if not bound:
        d["thrusters"]["thrust_sum_bound"] = None
    return scenario_from_dict(d, f"hybrid-fuel stress (bound {'on' if bound else 'off'})")


def stress_metrics(ds: xr.Dataset, sc: Any, installed: float) -> dict:
    """Positioning figures of one stress run (after the start-up): the peak of the delivered
    thruster power [-] of installed, positioning samples above :data:`STRESS_PEAK_SHARE`,
    time in positioning [h] and its entries, the largest offset in positioning and overall
    [m], the mean thruster power [MW]."""
    from posmoor.analysis.summary import startup_mask

    ds = ds.isel(time=np.flatnonzero(~startup_mask(ds)))
    t = np.asarray(ds.time.values, dtype=float)
    dt = np.gradient(t)
    mode = np.asarray(ds["mode"].values, dtype=int)
    pos = mode == MODE_NAMES.index("positioning")
    p = np.clip(np.nan_to_num(ds["power"].values), 0.0, None).sum(axis=1)
    eta = ds.eta.values
    off = np.hypot(eta[:, 0], eta[:, 1])
    return {
        "power_max_share": float(p.max() / installed),
        "positioning_samples_above_peak_share": int(
            np.sum(pos & (p > STRESS_PEAK_SHARE * installed))
        ),
        "positioning_samples": int(pos.sum()),
        "positioning_hours": float(dt[pos].sum() / 3600.0),
        "positioning_entries": int(np.sum(pos[1:] & ~pos[:-1]) + pos[0]),
        "offset_max_in_positioning_m": float(off[pos].max()) if pos.any() else math.nan,
        "offset_max_m": float(off.max()),
        "power_mean_MW": float(p.mean() / 1e6),
    }


def stress(out: Path) -> dict:
    """Run the stress case with and without the allocation bound (two 3-h runs, 1-2 min each)
    and write ``OUT/figures/supervision/hybrid-fuel-stress.json`` and ``.png`` (delivered
    thruster power of both runs over the 3 h, mode of the bounded run)."""
    from posmoor.simulation.engine import Simulation, simulate

    res: dict = {"seed": STRESS_SEED, "rule": STRESS_RULE, "peak_share": STRESS_PEAK_SHARE}
    series = {}
    for name, bound in (("bound", True), ("plain", False)):
        sc = stress_scenario(bound)
        installed = installed_power(Simulation(sc, control_system=False).plant)
        ds = simulate(sc).dataset
        res[name] = stress_metrics(ds, sc, installed)
        p = np.clip(np.nan_to_num(ds["power"].values), 0.0, None).sum(axis=1)
        series[name] = (ds.time.values / 3600.0, 100.0 * p / installed, ds["mode"].values)
        print(name, json.dumps(res[name]))
    path = out / "figures" / "supervision" / "hybrid-fuel-stress.json"
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(res, indent=1))
    _stress_figure(series, path.with_suffix(".png"))
    return res


def _stress_figure(series: dict, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(2, 1, figsize=(8, 5.5), sharex=True)
    t, _, mode = series["bound"]
    ax[0].step(t, mode, where="post")
    ax[0].set_yticks(range(3), MODE_NAMES[:3])
    ax[0].set_title("mode (with the bound)", fontsize=10)
    for name, label in (("plain", "plain QP"), ("bound", "thrust-sum bound")):
        ax[1].plot(series[name][0], series[name][1], lw=0.5, label=label)
    ax[1].axhline(100.0 * STRESS_PEAK_SHARE, c="k", ls=":", lw=1, label="40 %")
    ax[1].axhline(50.0, c="r", lw=1, label="criterion 50 %")
    ax[1].set_ylabel("thruster power [% inst.]")
    ax[1].set_xlabel("time [h]")
    ax[1].legend(fontsize=7, loc="upper right")
    fig.suptitle(f"hybrid-fuel, seed {STRESS_SEED}, positioning forced at 12 m (release 8 m)")
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


#: the study's parts, in the order they run (``run_parts``): the two plans, their report,
#: the storm seed's convergence, the stress case
PARTS = ("fuel", "storm", "report", "converge", "stress")
#: the committed results a page is rendered from, under ``OUT/figures/supervision/``
RESULTS = {
    "fuel": "hybrid-fuel.json",
    "storm": "hybrid-storm-study.json",
    "converge": "hybrid-storm-convergence.json",
    "stress": "hybrid-fuel-stress.json",
}


def run_parts(parts: Iterable[str], store: str | Path, out: str | Path, workers: int = 1) -> None:
    """Run the study's ``parts`` (any of :data:`PARTS`, in that order) with the plans' store
    ``store`` and results under ``out`` (``OUT/figures/supervision/``); none: nothing runs.

    Raises
    ------
    ValueError
        A part not in :data:`PARTS`, before anything runs.
    """
    parts = tuple(parts)
    unknown = [x for x in parts if x not in PARTS]
    if unknown:
        raise ValueError(f"RUN = {unknown}: unknown part; allowed: {', '.join(PARTS)}")
    store, out = Path(store), Path(out)
    for part in (x for x in PARTS if x in parts):
        if part in ("fuel", "storm"):
            run(part, store, workers)
        elif part == "report":
            for plan in ("fuel", "storm"):
                report(plan, store, out)
        elif part == "converge":
            converge(store, out)
        else:
            stress(out)


def load_results(out: str | Path) -> dict[str, dict]:
    """The study's results (:data:`RESULTS`) read from ``OUT/figures/supervision/``."""
    folder = Path(out) / "figures" / "supervision"
    return {k: json.loads((folder / name).read_text()) for k, name in RESULTS.items()}


def stress_table(res: dict) -> str:
    """The stress case, plain QP against the bound, as a markdown table."""
    rows = (
        ("peak thruster power / installed [%]", "power_max_share", 100.0, 1),
        (
            f"positioning samples above {STRESS_PEAK_SHARE:.0%}",
            "positioning_samples_above_peak_share",
            1.0,
            0,
        ),
        ("time in positioning [h]", "positioning_hours", 1.0, 2),
        ("entries into positioning", "positioning_entries", 1.0, 0),
        ("max offset in positioning [m]", "offset_max_in_positioning_m", 1.0, 1),
        ("max offset [m]", "offset_max_m", 1.0, 1),
        ("mean thruster power [MW]", "power_mean_MW", 1.0, 2),
    )
    out = ["| | plain QP | thrust-sum bound |", "|---|---|---|"]
    for label, k, f, nd in rows:
        out.append(f"| {label} | {res['plain'][k] * f:.{nd}f} | {res['bound'][k] * f:.{nd}f} |")
    return "\n".join(out) + "\n"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("action", choices=["fuel", "storm", "report", "converge", "stress"])
    ap.add_argument("--part", choices=["fuel", "storm"], default=None, help="for report")
    ap.add_argument("--store", type=Path, default=Path("runs/hybrid"))
    ap.add_argument("--out", type=Path, default=Path("docs"))
    ap.add_argument("--workers", type=int, default=1)
    ap.add_argument(
        "--reuse", type=Path, default=None, help="report: an older store of the same plans"
    )
    ap.add_argument(
        "--fresh",
        action="append",
        default=[],
        help="report: a case label that must come from --store (repeatable)",
    )
    ap.add_argument(
        "--rows-from",
        type=Path,
        default=None,
        help="report: rows of reused records, and of cases no store holds, from a JSON",
    )
    ap.add_argument(
        "--only",
        action="append",
        default=[],
        help="fuel/storm: run only the cases whose label holds this (repeatable)",
    )
    ap.add_argument("--seed", type=int, default=5, help="converge: the storm seed")
    a = ap.parse_args()
    if a.action == "stress":
        stress(a.out)
    elif a.action == "converge":
        converge(a.store, a.out, a.seed)
    elif a.action == "report":
        for part in [a.part] if a.part else ["fuel", "storm"]:
            report(part, a.store, a.out, a.reuse, tuple(a.fresh), a.rows_from)
    else:
        run(a.action, a.store, a.workers, tuple(a.only))


if __name__ == "__main__":
    main()
