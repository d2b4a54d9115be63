"""Controller variants of one scenario on the same seed, tabulated like thesis Table 4.4.

Each variant is the scenario with ``key=value`` overrides (the ``--set`` syntax). By default a
variant runs the block chain its scenario asks for (sensors, observer, control, thrusters or,
without thrusters, an ideal actuator), as the engine wires it; a ``blocks_factory(scenario,
plant) -> list`` replaces that chain, e.g. :func:`default_blocks_factory` (true states,
guidance, controller and an :class:`~posmoor.control.blocks.IdealActuator`).
"""

from __future__ import annotations

import csv
import math
from collections.abc import Callable
from pathlib import Path

import numpy as np

from posmoor.control.blocks import IdealActuator, build_blocks

BlocksFactory = Callable[[object, object], list]

#: Metrics of the table: key, label, unit.
METRICS = (
    ("surge_mean", "Surge mean", "m"),
    ("surge_std", "Surge std. dev.", "m"),
    ("sway_mean", "Sway mean", "m"),
    ("sway_std", "Sway std. dev.", "m"),
    ("roll_mean", "Roll mean", "deg"),
    ("roll_std", "Roll std. dev.", "deg"),
    ("pitch_mean", "Pitch mean", "deg"),
    ("pitch_std", "Pitch std. dev.", "deg"),
    ("yaw_mean", "Yaw mean", "deg"),
    ("yaw_std", "Yaw std. dev.", "deg"),
    ("max_offset", "Max offset", "m"),
    ("power_mean", "Thruster power mean", "kW"),
    ("power_max", "Thruster power max", "kW"),
    ("fuel", "Fuel", "t"),
)

#: Hybrid position-mooring rows (issue 13), shown when some variant has them: the largest
#: fairlead tension, the supervisor's switches and the time in each mode (a variant without
#: a supervisor counts its whole run in its fixed mode: passive, or positioning for a PID).
_MODE_NAMES = ("passive", "damping", "positioning", "reliability", "dp-assist")
HYBRID_METRICS = (
    ("tension_max", "Max line tension", "kN"),
    ("switches", "Mode switches", "-"),
    *((f"time_{m}", f"Time in {m}", "h") for m in _MODE_NAMES),
)


def table_metrics(rows: list[dict]) -> tuple:
    """:data:`METRICS`, then :data:`HYBRID_METRICS` when some variant ran a supervisor."""
    if not any(r.get("supervised", 0.0) for r in rows):
        return METRICS
    return METRICS + HYBRID_METRICS


def parse_variant(text: str) -> tuple[str, list[str]]:
    """``"name:key=value[,key=value]"`` -> (name, overrides); a bare name has none.

    Commas inside brackets or braces belong to the value (``initial.position=[10,0,0]``).

    Raises
    ------
    ValueError
        For an empty name or an item without ``=``.
    """
    name, colon, rest = text.partition(":")
    name = name.strip()
    if not name:
        raise ValueError(f"--variant {text!r}: give name:key=value[,key=value]")
    if not colon and ("=" in name or any(c.isspace() for c in name)):
        # "a control.mode=pid" would silently run the baseline under that name (issue 11)
        raise ValueError(
            f"--variant {text!r}: no 'name:' before the overrides; allowed: "
            "name:key=value[,key=value] (e.g. pid:control.mode=pid) or a bare name"
        )
    items, depth, cur = [], 0, ""
    for ch in rest:
        depth += ch in "[{("
        depth -= ch in "]})"
        if ch == "," and depth == 0:
            items.append(cur)
            cur = ""
        else:
            cur += ch
    items.append(cur)
    items = [i.strip() for i in items if i.strip()]
    for i in items:
        if "=" not in i:
            raise ValueError(f"--variant {text!r}: item {i!r} is not key=value")
    return name, items


def default_blocks_factory(scenario, plant) -> list:
    """Blocks for a variant: none when passive, else guidance + control + ideal thrusters."""
    cfg = getattr(scenario, "control", None)
    if cfg is None or cfg.mode == "passive":
        return []
    blocks = build_blocks(cfg, scenario, plant)
    design = blocks[-1].design
    return blocks + [IdealActuator(design.sample_time, design.l_z)]


def _simulation(scenario, factory: BlocksFactory):
    from posmoor.simulation.engine import Simulation

    if factory is None:  # the scenario's own block chain, as the engine wires it
        return Simulation(scenario)
    plant = Simulation(scenario, control_system=False).plant
    # the factory's blocks replace the scenario's control system (the dynamic lines stay)
    return Simulation(scenario, factory(scenario, plant), plant=plant, control_system=False)


def run_variants(
    scenario: str,
    variants: list[str],
    overrides: list[str] | None = None,
    blocks_factory: BlocksFactory | None = None,
    progress: Callable[[str], None] | None = None,
) -> dict:
    """Run each variant of a scenario on the scenario's seed; returns name -> Results.

    Parameters
    ----------
    scenario : str
        Built-in name or YAML path.
    variants : list of str
        ``name:key=value[,key=value]`` each (:func:`parse_variant`).
    overrides : list of str, optional
        Applied to every variant first (e.g. ``duration=3600``).
    blocks_factory : callable, optional
        ``(scenario, plant) -> list of blocks``; default: the blocks the scenario itself asks
        for (sensors, observer, control, thrusters), wired by the engine.
    """
    from posmoor.scenario.loader import load_scenario

    factory = blocks_factory
    base = load_scenario(scenario, list(overrides or []))
    out = {}
    for text in variants:
        name, ov = parse_variant(text)
        if name in out:
            raise ValueError(f"--variant {text!r}: the name {name!r} is used twice")
        if any(o.split("=", 1)[0].strip() == "seed" for o in ov):
            raise ValueError(
                f"--variant {text!r}: variants share the scenario's seed "
                f"({base.seed}); set it with --set seed=N for all"
            )
        sc = load_scenario(scenario, list(overrides or []) + ov + [f"seed={base.seed}"])
        if progress is not None:
            progress(name)
        out[name] = _simulation(sc, factory).run()
    return out


def _power_series(ds) -> np.ndarray | None:
    if "power" not in ds:
        return None
    p = ds["power"]
    if "thruster" in p.dims:
        p = p.sum("thruster", skipna=False)
    return np.asarray(p.values, dtype=float)


def variant_metrics(
    results, n_generators: int = 6, rating: float = 6.0e6, efficiency: float = 0.93
) -> dict:
    """Table 4.4 quantities of one run (rotations in degrees, power in kW, fuel in t).

    Fuel integrates ``fuel_rate`` [kg/s] when the run recorded it, else the fuel the
    diesel-electric plant burns for the recorded thruster ``power``
    (:func:`posmoor.thrusters.power.fuel_rate`: ``n_generators`` sets of ``rating`` W, shaft
    power through ``efficiency``); NaN without either. Every quantity, the fuel included, is
    taken over the statistics window: the start-up (``startup_s``,
    :func:`posmoor.analysis.summary.startup_mask`) is left out.
    """
    from posmoor.analysis.summary import startup_mask

    ds = results.dataset
    ds = ds.isel(time=np.flatnonzero(~startup_mask(ds)))
    t = np.asarray(ds.time.values, dtype=float)
    row: dict = {}
    for dof in ("surge", "sway", "roll", "pitch", "yaw"):
        x = np.asarray(ds.eta.sel(dof=dof).values, dtype=float)
        f = 1.0 if dof in ("surge", "sway") else 180.0 / math.pi
        row[f"{dof}_mean"] = float(np.nanmean(x) * f)
        row[f"{dof}_std"] = float(np.nanstd(x) * f)
    xy = np.asarray(ds.eta.sel(dof=["surge", "sway"]).values, dtype=float)
    row["max_offset"] = float(np.nanmax(np.hypot(xy[:, 0], xy[:, 1])))
    p = _power_series(ds)
    row["power_mean"] = float(np.nanmean(p) / 1e3) if p is not None else float("nan")
    row["power_max"] = float(np.nanmax(p) / 1e3) if p is not None else float("nan")
    if "fuel_rate" in ds:
        row["fuel"] = float(np.trapezoid(np.nan_to_num(ds["fuel_rate"].values), t) / 1e3)
    elif p is not None:
        from posmoor.thrusters.power import fuel_rate

        fr = fuel_rate(np.maximum(np.nan_to_num(p), 0.0), n_generators, rating, efficiency)
        row["fuel"] = float(np.trapezoid(fr.kg_per_s, t) / 1e3)
    else:
        row["fuel"] = float("nan")
    row.update(_hybrid_metrics(ds, t, getattr(results, "scenario", None)))
    return row


def _hybrid_metrics(ds, t: np.ndarray, scenario) -> dict:
    """:data:`HYBRID_METRICS` of one run (NaN where the run has no such quantity)."""
    import json

    nan = float("nan")
    row: dict = {k: nan for k, _, _ in HYBRID_METRICS}
    row["supervised"] = float("mode" in ds)
    if "line_tension_fairlead" in ds:
        row["tension_max"] = float(np.nanmax(ds["line_tension_fairlead"].values) / 1e3)
    dt = np.diff(t, append=t[-1]) if t.size else t
    if "mode" in ds:
        mode = np.asarray(ds["mode"].values, dtype=int)
        for i, m in enumerate(_MODE_NAMES):
            row[f"time_{m}"] = float(dt[mode == i].sum() / 3600.0)
        events = json.loads(ds.attrs.get("events", "[]"))
        row["switches"] = float(sum(1 for _, e in events if e.startswith("mode-switch")))
    elif scenario is not None:
        ctl = getattr(scenario, "control", None)
        fixed = {"passive": "passive", "pid": "positioning", "pid+rpd": "positioning"}.get(
            "passive" if ctl is None else ctl.mode
        )
        if fixed is not None:
            for m in _MODE_NAMES:
                row[f"time_{m}"] = float(dt.sum() / 3600.0) if m == fixed else 0.0
            row["switches"] = 0.0
    return row


def comparison_table(results: dict, **fuel) -> list[dict]:
    """One row per variant: ``{"variant": name, metric: value, ...}``."""
    return [{"variant": name, **variant_metrics(res, **fuel)} for name, res in results.items()]


def _fmt(v: float) -> str:
    return "-" if not np.isfinite(v) else f"{v:.4g}"


def markdown_table(rows: list[dict], title: str = "") -> str:
    """Thesis Table 4.4 layout: a row per quantity, a column per variant, then the unit."""
    head = ["Parameter"] + [r["variant"] for r in rows] + ["Unit"]
    lines = [f"**{title}**", ""] if title else []
    lines += ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for key, label, unit in table_metrics(rows):
        lines.append("| " + " | ".join([label] + [_fmt(r[key]) for r in rows] + [unit]) + " |")
    return "\n".join(lines) + "\n"


def write_comparison(rows: list[dict], outdir: str | Path, title: str = "") -> dict:
    """Write ``comparison.csv``, ``comparison.md`` and ``comparison.png``; returns the paths."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    out = Path(outdir)
    out.mkdir(parents=True, exist_ok=True)
    paths = {
        "csv": out / "comparison.csv",
        "markdown": out / "comparison.md",
        "plot": out / "comparison.png",
    }
    with paths["csv"].open("w", newline="") as fh:
        w = csv.writer(fh)
        shown_metrics = table_metrics(rows)
        w.writerow(["variant"] + [f"{k} [{u}]" for k, _, u in shown_metrics])
        for r in rows:
            w.writerow([r["variant"]] + [r[k] for k, _, _ in shown_metrics])
    paths["markdown"].write_text(markdown_table(rows, title))
    shown = [m for m in METRICS if m[0].endswith("_std")] + [
        m for m in METRICS if m[0] in ("max_offset", "power_mean", "fuel")
    ]
    fig = Figure(figsize=(12, 6), layout="constrained")
    FigureCanvasAgg(fig)
    axes = fig.subplots(2, 4).ravel()
    names = [r["variant"] for r in rows]
    for ax, (key, label, unit) in zip(axes, shown, strict=False):
        vals = [r[key] if np.isfinite(r[key]) else 0.0 for r in rows]
        ax.bar(range(len(rows)), vals, color=[f"C{i}" for i in range(len(rows))])
        ax.set_xticks(range(len(rows)), names, rotation=30, ha="right")
        ax.set_title(f"{label} [{unit}]", fontsize=10)
    for ax in axes[len(shown) :]:
        ax.set_visible(False)
    if title:
        fig.suptitle(title)
    fig.savefig(paths["plot"], dpi=110)
    return paths
