"""Code checks of a spread mooring from simulation results (DNV-OS-E301; issue 15 item 3).

Per line: ULS (characteristic tension T_d = gamma_mean T_mean + gamma_dyn T_dyn, T_dyn from the
most probable maximum over the seeds), ALS (the same with a line broken), thruster assistance
(the mean thrust needed for each criterion against the thrust the notation may credit), anchor
loads (horizontal, vertical, uplift angle at the anchor), offsets and FLS (rainflow, T-N, Miner
over the scatter diagram with the design fatigue factor). Every factor is a
:class:`posmoor.design.standards.Factor` with its source; unverified ones print "check".
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import xarray as xr

from posmoor.analysis.extremes import MIN_SEEDS, fit_gumbel, most_probable_maximum
from posmoor.design.fatigue import SECONDS_PER_YEAR, miner_damage, tn_curve_label
from posmoor.design.standards import (
    CORROSION_MM_PER_YEAR,
    STANDARDS,
    STRENGTH_FACTOR,
    TA_CREDIT,
    Factor,
    Standard,
    design_fatigue_factor,
    get_standard,
    limit_state_factors,
    partial_factors,
)
from posmoor.mooring.line_types import LineType
from posmoor.mooring.system import MooringSystem

__all__ = [
    "CheckPlan",
    "assign_scatter",
    "ResultSet",
    "characteristic_strength",
    "characteristic_tension",
    "design_tension",
    "load_plan",
    "load_results",
    "plan_from_dict",
    "plot_utilisation",
    "run_checks",
]

STORM_DURATION = 3 * 3600.0
"""Duration of the design sea state the extremes refer to (DNV-OS-E301 Ch.2 Sec.2 [2.2]). [s]"""


@dataclass
class ResultSet:
    """Seeds of one sea state (and one mooring condition).

    Attributes
    ----------
    label : str
    tension : list of (nt, n) arrays
        Fairlead tension per seed. [N]
    tension_anchor : list of (nt, n) arrays
        Anchor tension per seed. [N]
    eta : list of (nt, 6) arrays
        Rig motion per seed. [m, rad]
    tau_mooring : list of (nt, 6) arrays
        Mooring load on the rig. [N, N m]
    dt : float
        Sample step. [s]
    system : MooringSystem
        The layout of the runs (intact; ``broken`` lists the lines broken in them, 0-based).
    broken : list of int
    """

    label: str
    tension: list[np.ndarray]
    tension_anchor: list[np.ndarray]
    eta: list[np.ndarray]
    tau_mooring: list[np.ndarray]
    dt: float
    system: MooringSystem
    broken: list[int] = field(default_factory=list)
    break_time: float = 0.0
    thrust: list[np.ndarray] | None = None
    """Thruster load (nt, 6) per seed, delivered (or commanded, ideal actuator). [N, N m]"""

    @property
    def n_seeds(self) -> int:
        return len(self.tension)

    @property
    def duration(self) -> float:
        return float(self.tension[0].shape[0] - 1) * self.dt


def _open(path: Path) -> xr.Dataset:
    p = path / "results.nc" if path.is_dir() else path
    if not p.is_file():
        raise FileNotFoundError(f"results={str(path)!r}: no results.nc there")
    from posmoor.simulation.results import from_cf

    # posmoor run writes CF-1.10 files (one variable per DOF); from_cf reads those and the
    # earlier (time, dof) files alike
    with xr.open_dataset(p, engine="h5netcdf") as ds:
        return from_cf(ds.load())


def load_results(paths: list[str | Path], label: str = "", skip: float = 0.0) -> ResultSet:
    """Read results of several seeds of one condition (``posmoor run`` folders or .nc files).

    Parameters
    ----------
    paths : list of path
        Results (``results.nc`` or the folder holding it), same scenario apart from the seed.
    label : str
    skip : float
        Start-up time dropped from every record. [s]

    Raises
    ------
    ValueError
        If the runs differ in layout, time step or duration, or lack line tensions.
    """
    import yaml

    from posmoor.mooring.layouts import load_layout
    from posmoor.scenario.loader import scenario_from_dict

    if not paths:
        raise ValueError("results: give at least one results file")
    ts, ta, et, tm, th = [], [], [], [], []
    dt = None
    system = None
    broken: list[int] = []
    t_break = 0.0
    for p in map(Path, paths):
        ds = _open(p)
        if "line_tension_fairlead" not in ds:
            raise ValueError(
                f"results={str(p)!r} has no line_tension_fairlead: the check needs a catenary "
                "(quasi-static or dynamic) mooring"
            )
        t = ds["time"].values
        d = float(t[1] - t[0])
        if dt is not None and abs(d - dt) > 1e-9 * dt:
            raise ValueError(f"results={str(p)!r}: time step {d} s differs from {dt} s")
        dt = d
        keep = t >= t[0] + skip
        ts.append(ds["line_tension_fairlead"].values[keep])
        ta.append(ds["line_tension_anchor"].values[keep])
        et.append(ds["eta"].values[keep])
        tm.append(ds["tau_mooring"].values[keep])
        # Delivered thruster load when the thruster block ran (saturation, failures),
        # otherwise the command of the ideal actuator.
        for name in ("tau_thrusters", "tau_thrusters_cmd"):
            if name in ds:
                th.append(ds[name].values[keep])
                break
        if system is None:
            sc = scenario_from_dict(yaml.safe_load(ds.attrs["scenario"]), str(p))
            over = {} if sc.mooring.fairlead_z is None else {"fairlead_z": sc.mooring.fairlead_z}
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                system = load_layout(sc.mooring.layout, **over)
            for f in sc.mooring.failures or []:
                broken.append(int(f.line) - 1)
                t_break = max(t_break, float(f.time))
    n = {a.shape for a in ts}
    if len(n) != 1:
        raise ValueError(f"results: the seeds have different lengths/line counts {sorted(n)}")
    return ResultSet(
        label or str(paths[0]), ts, ta, et, tm, dt, system, broken, t_break,
        th if len(th) == len(ts) else None,
    )  # fmt: skip


def characteristic_tension(
    series: list[np.ndarray],
    dt: float,
    duration: float = STORM_DURATION,
    method: str = "mle",
) -> dict[str, Any]:
    """Mean tension and most probable maximum over seeds (DNV-OS-E301 Ch.2 Sec.2 [2.2.3]).

    With at least ``MIN_SEEDS`` seeds the per-seed maxima are fitted by a Gumbel distribution
    whose mode is the MPM (the standard's "most probable largest value" from several
    realisations); with fewer, the Weibull-peak MPM of each record over ``duration`` is
    averaged. The records should each last ``duration`` (3 h); a note says when not.

    Parameters
    ----------
    series : list of (nt,) arrays
        One tension record per seed. [N]
    dt : float
        [s]
    duration : float
        Duration the MPM refers to. [s]
    method : {"mle", "moments"}
        Gumbel fit of the seed maxima.

    Returns
    -------
    dict
        ``t_mean``, ``t_mpm``, ``t_dyn`` [N], ``method``, ``maxima`` [N].
    """
    means = [float(np.mean(s)) for s in series]
    maxima = [float(np.max(s)) for s in series]
    t_mean = float(np.mean(means))
    rec = (series[0].size - 1) * dt
    if np.ptp(maxima) == 0.0 and np.ptp(np.concatenate(series)) == 0.0:
        mpm, how = maxima[0], "constant record"
    elif len(series) >= MIN_SEEDS and abs(rec - duration) <= 0.05 * duration:
        g = fit_gumbel(maxima, method=method)  # type: ignore[arg-type]
        mpm, how = float(g.mode), f"Gumbel ({method}) mode of {len(series)} seed maxima"
    else:
        mpm = float(
            np.mean([most_probable_maximum(s, dt, duration, route="weibull") for s in series])
        )
        how = (
            f"Weibull-peak MPM over {duration / 3600:g} h, mean of {len(series)} seed(s) of "
            f"{rec:.0f} s"
        )
    return {
        "t_mean": t_mean,
        "t_mpm": mpm,
        "t_dyn": mpm - t_mean,
        "method": how,
        "maxima": maxima,
    }


def design_tension(t_mean: float, t_mpm: float, limit_state: str, consequence_class: int) -> float:
    """Design line tension T_d = gamma_mean T_c,mean + gamma_dyn (T_MPM - T_c,mean).

    DNV-OS-E301 Ch.2 Sec.2 [2.2.2] (ULS) and [2.3] (ALS), factors of
    :func:`posmoor.design.standards.partial_factors`.

    Parameters
    ----------
    t_mean, t_mpm : float
        Mean tension and most probable maximum tension in the design sea state. [N]
    limit_state : {"ULS", "ALS"}
    consequence_class : {1, 2}

    Returns
    -------
    float
        [N]
    """
    g_mean, g_dyn = partial_factors(limit_state, consequence_class)
    return g_mean.value * t_mean + g_dyn.value * (t_mpm - t_mean)


def _chain_mbl_ratio(d: float, d_c: float) -> float:
    # MBL = c d^2 (44 - 0.08 d) kN, d in mm (DNV-OS-E302): ratio at the corroded diameter.
    f = lambda x: (x * 1e3) ** 2 * (44.0 - 0.08 * x * 1e3)  # noqa: E731
    return f(max(d_c, 0.0)) / f(d)


def characteristic_strength(lt: LineType, zone: str, design_life: float) -> dict[str, Any]:
    """S_C = 0.95 MBL at the end of the design life (corrosion/wear on chain diameter).

    Parameters
    ----------
    lt : LineType
    zone : {"splash", "catenary", "bottom"}
    design_life : float
        [years]

    Returns
    -------
    dict
        ``s_c`` [N], ``mbl`` [N], ``mbl_corroded`` [N], ``allowance_mm``, ``zone``, sources.
    """
    if zone not in CORROSION_MM_PER_YEAR:
        raise ValueError(f"zone={zone!r} must be one of {', '.join(CORROSION_MM_PER_YEAR)}")
    if lt.kind.endswith("_chain"):
        rate = CORROSION_MM_PER_YEAR[zone]
        allow = rate.value * design_life
        mbl_c = lt.mbl * _chain_mbl_ratio(lt.d, lt.d - allow * 1e-3)
        src = rate.label()
    else:
        allow, mbl_c, src = 0.0, lt.mbl, "no diameter allowance for rope (DNV-OS-E301 Ch.2 Sec.4)"
    return {
        "s_c": STRENGTH_FACTOR.value * mbl_c,
        "mbl": lt.mbl,
        "mbl_corroded": mbl_c,
        "allowance_mm": allow,
        "zone": zone,
        "corrosion_source": src,
        "strength_source": STRENGTH_FACTOR.label(),
    }


def _segment_zones(system: MooringSystem, i: int) -> list[str]:
    from posmoor.mooring.composition import line_details

    det = line_details(system)[i]
    zones = []
    n = len(det["segments"])
    for k, sg in enumerate(det["segments"]):
        if sg["laid"] > 0.0:
            zones.append("bottom")
        elif k == n - 1 and system.fairleads_body[i, 2] <= 5.0:
            zones.append("splash")
        else:
            zones.append("catenary")
    return zones


def _line_strength(system: MooringSystem, i: int, life: float) -> dict[str, Any]:
    zones = _segment_zones(system, i)
    best = None
    for k, (sg, z) in enumerate(zip(system.lines[i].segments, zones, strict=True)):
        s = characteristic_strength(sg.line_type, z, life)
        s["segment"] = k + 1
        if best is None or s["s_c"] < best["s_c"]:
            best = s
    return best


def _limit_state(
    rs: ResultSet,
    limit_state: str,
    cc: int,
    life: float,
    duration: float,
    standard: Standard = STANDARDS["dnv"],
) -> list[dict[str, Any]]:
    g_mean, g_dyn, strength = limit_state_factors(standard, limit_state, cc)
    rows = []
    t0 = rs.break_time if rs.broken else 0.0
    i0 = int(round(t0 / rs.dt)) if rs.broken else 0
    for i in range(rs.system.n_lines):
        if i in rs.broken:
            continue
        ser = [s[i0:, i] for s in rs.tension]
        ct = characteristic_tension(ser, rs.dt, duration)
        st = _line_strength(rs.system, i, life)
        # S_C = 0.95 MBL (DNV) or the MBL (working stress), after corrosion
        st["s_c"] = strength.value * st["mbl_corroded"]
        st["strength_source"] = strength.label()
        t_d = g_mean.value * ct["t_mean"] + g_dyn.value * (ct["t_mpm"] - ct["t_mean"])
        u = t_d / st["s_c"]
        rows.append({
            "line": i + 1, "t_mean": ct["t_mean"], "t_mpm": ct["t_mpm"], "t_dyn": ct["t_dyn"],
            "gamma_mean": g_mean.value, "gamma_dyn": g_dyn.value, "t_d": t_d,
            "s_c": st["s_c"], "weakest_segment": st["segment"], "zone": st["zone"],
            "allowance_mm": st["allowance_mm"], "utilisation": u, "pass": bool(u <= 1.0),
            "extreme_method": ct["method"],
            "factors": [g_mean.label(), g_dyn.label(), st["strength_source"],
                        st["corrosion_source"]],
        })  # fmt: skip
    return rows


def _anchor_rows(rs: ResultSet) -> list[dict[str, Any]]:
    """Anchor load at the instant of each seed's largest fairlead tension (quasi-static line
    state at that rig position): horizontal and vertical force, uplift angle."""
    rows = []
    for i in range(rs.system.n_lines):
        if i in rs.broken:
            continue
        h_a = v_a = ang = 0.0
        t_a = 0.0
        for s, e, sa in zip(rs.tension, rs.eta, rs.tension_anchor, strict=True):
            k = int(np.argmax(s[:, i]))
            act = rs.system.active.copy()
            act[rs.broken] = False
            st = rs.system.line_states(e[k], act)[i]
            h_a, v_a = max(h_a, st.h_a), max(v_a, st.v_a)
            ang = max(ang, st.uplift_angle_deg)
            t_a = max(t_a, float(np.max(sa[:, i])))
        rows.append({
            "line": i + 1, "h_anchor": h_a, "v_anchor": v_a, "uplift_angle_deg": ang,
            "t_anchor_max": t_a, "pass": bool(v_a <= 0.0),
            "rule": "drag anchor: no uplift at the anchor in the intact ULS (DNV-RP-E301 "
                    "(2012) sec. 2; check)",
        })  # fmt: skip
    return rows


def _offset(rs: ResultSet, limit: float | None, duration: float) -> dict[str, Any]:
    off = [np.hypot(e[:, 0], e[:, 1]) for e in rs.eta]
    ct = characteristic_tension(off, rs.dt, duration)
    out = {
        "mean": ct["t_mean"],
        "mpm": ct["t_mpm"],
        "limit": limit,
        "method": ct["method"],
    }
    if limit is not None:
        out["utilisation"] = ct["t_mpm"] / limit
        out["pass"] = bool(ct["t_mpm"] <= limit)
    return out


def _thrust_needed(rs: ResultSet, rows: list[dict], cc: int, limit_state: str) -> dict[str, Any]:
    """Mean thrust against the mean load that brings every line's T_d down to S_c.

    The mean environmental load is minus the mean mooring and thruster loads of the runs
    (3 DOF); the mean tensions follow the quasi-static equilibrium under the load reduced by
    the thrust (shifted so that at the runs' own mean thrust they are the simulated means);
    the dynamic parts are kept from the runs (a mean thrust does not change them).
    """
    from scipy.optimize import brentq

    sysm = rs.system
    act = sysm.active.copy()
    act[rs.broken] = False
    tau = np.mean([m.mean(axis=0) for m in rs.tau_mooring], axis=0)
    thr = np.zeros(6)
    if rs.thrust is not None:
        thr = np.mean([t.mean(axis=0) for t in rs.thrust], axis=0)
    # Mean environmental load: it balances the mean mooring and thruster loads.
    load = -(tau + thr)[[0, 1, 5]]
    mag = float(math.hypot(load[0], load[1]))
    u_dir = load[:2] / mag if mag > 0.0 else np.zeros(2)
    f_used = max(-float(thr[:2] @ u_dir), 0.0)  # mean thrust against the load in the runs
    by_line = {r["line"] - 1: r for r in rows}
    # Static model at the runs' own mean thrust: its tensions shift the simulated means.
    ld0 = load.copy()
    ld0[:2] -= f_used * u_dir
    eq0 = sysm.equilibrium(ld0, dofs=3, active=act)
    t0 = np.array([s.t_fair for s in sysm.line_states(eq0, act)])

    def worst(f: float) -> float:
        ld = load.copy()
        ld[:2] -= f * u_dir
        eq = sysm.equilibrium(ld, dofs=3, active=act)
        t = np.array([s.t_fair for s in sysm.line_states(eq, act)])
        u = []
        for i, r in by_line.items():
            t_mean = r["t_mean"] + (t[i] - t0[i])
            u.append((r["gamma_mean"] * t_mean + r["gamma_dyn"] * r["t_dyn"]) / r["s_c"])
        return max(u) - 1.0

    if worst(0.0) <= 0.0:
        need = 0.0
    elif mag == 0.0 or worst(mag) > 0.0:
        need = math.inf
    else:
        need = float(brentq(worst, 0.0, mag, xtol=1e-3 * mag))
    out = {"mean_load": load.tolist(), "thrust_needed": need}
    if rs.thrust is not None:
        # Thrust the runs used: the mean horizontal command and its largest value.
        h = [np.hypot(t[:, 0], t[:, 1]) for t in rs.thrust]
        mean_vec = np.mean([t[:, :2].mean(axis=0) for t in rs.thrust], axis=0)
        out["thrust_used_mean"] = float(np.hypot(*mean_vec))
        out["thrust_used_max"] = float(max(x.max() for x in h))
    return out


@dataclass
class CheckPlan:
    """What to check: result sets and the design basis.

    Attributes
    ----------
    uls : ResultSet
        Intact runs in the design (e.g. 100-year) sea state, several seeds.
    als : list of ResultSet
        Runs with the most loaded line broken (transient and/or new equilibrium).
    fls : list of (ResultSet, float)
        Sea-state bins of the scatter diagram with their probability of occurrence.
    consequence_class : int
        1 or 2 (DNV-OS-E301 Ch.2 Sec.2 [1.3]).
    design_life : float
        [years]
    offset_limit : float, optional
        Largest allowed horizontal offset (riser, gangway, well). [m]
    thruster_notation : str, optional
        "TA" or "ATA" (DNV POSMOOR-TA / POSMOOR-ATA).
    available_thrust : float, optional
        Thrust left after the worst single failure of the thruster system, in the direction of
        the mean load (e.g. from ``posmoor thrusters``). [N]
    standard : str
        Factor set: ``dnv`` (DNV-OS-E301, partial factors), ``iso`` (ISO 19901-7) or ``api``
        (API RP 2SK), working stress (:data:`posmoor.design.standards.STANDARDS`).
    fls_scatter : dict, optional
        How ``fls`` was built from a site's scatter diagram: ``source``, ``blocks`` (per
        block its sea state, the bins it stands for and their probability) and
        ``above_highest_block`` (probability of the bins above the highest block).
    """

    uls: ResultSet | None = None
    als: list[ResultSet] = field(default_factory=list)
    fls: list[tuple[ResultSet, float]] = field(default_factory=list)
    consequence_class: int = 2
    design_life: float = 20.0
    offset_limit: float | None = None
    thruster_notation: str | None = None
    available_thrust: float | None = None
    storm_duration: float = STORM_DURATION
    standard: str = "dnv"
    fls_scatter: dict[str, Any] | None = None


def assign_scatter(
    scatter: Any, blocks: list[tuple[float, float]]
) -> tuple[list[dict[str, Any]], float]:
    """Lump the bins of a scatter diagram into the sea states that were simulated (blocks).

    Each bin goes to the block of the lowest Hs at or above the bin's centre Hs (no block
    stands for a sea state more severe than itself), and among the blocks at that Hs to the
    one of the nearest Tp; a bin above the highest block goes to the highest block (nearest
    Tp), and its probability is returned apart, as the part of the year the blocks
    under-represent. This is the blocking of the scatter diagram into a few representative
    sea states of DNV-OS-E301 Ch.2 Sec.2 [4.4] (check) and DNV-RP-C205 (a bin's damage
    taken at a sea state no milder than it).

    Parameters
    ----------
    scatter : posmoor.metocean.Scatter
        Bins and probabilities (summing to 1).
    blocks : list of (hs, tp)
        The simulated sea states. [m], [s]

    Returns
    -------
    (list of dict, float)
        Per block ``hs``, ``tp``, ``probability`` (sum of its bins'), ``bins`` (how many);
        and the probability of the bins above the highest block. [-]
    """
    if not blocks:
        raise ValueError("fls.blocks must list at least one simulated sea state")
    hs_b = np.array([b[0] for b in blocks], dtype=float)
    tp_b = np.array([b[1] for b in blocks], dtype=float)
    prob = np.zeros(len(blocks))
    count = np.zeros(len(blocks), dtype=int)
    above = 0.0
    for h, t, p in scatter.states(0.0):
        cand = np.flatnonzero(hs_b >= h - 1e-9)
        if cand.size == 0:
            cand = np.flatnonzero(hs_b == hs_b.max())
            above += p
        else:
            cand = cand[hs_b[cand] == hs_b[cand].min()]
        j = int(cand[np.argmin(np.abs(tp_b[cand] - t))])
        prob[j] += p
        count[j] += 1
    rows = [
        {"hs": float(hs_b[j]), "tp": float(tp_b[j]), "probability": float(prob[j]),
         "bins": int(count[j])}
        for j in range(len(blocks))
    ]  # fmt: skip
    return rows, float(above)


def _fls(plan: CheckPlan, std: Standard = STANDARDS["dnv"]) -> tuple[list[dict], Factor, list[str]]:
    notes = []
    total = sum(p for _, p in plan.fls)
    if not 0.0 < total <= 1.0 + 1e-9:
        raise ValueError(
            f"fls: probabilities sum to {total:g}; they must be > 0 and at most 1 (the "
            "scatter-diagram bins' occurrence)"
        )
    if total < 0.999:
        notes.append(f"FLS: the sea states given cover {100 * total:.1f} % of the year")
    sysm = plan.fls[0][0].system
    damage = {}  # (line, segment) -> annual damage
    by_state: dict[tuple[int, int], list[float]] = {}  # its contribution per sea state
    for rs, prob in plan.fls:
        for i in range(sysm.n_lines):
            for k, sg in enumerate(sysm.lines[i].segments):
                rate = np.mean([
                    miner_damage(s[:, i], sg.line_type, std) / rs.duration for s in rs.tension
                ])  # fmt: skip
                damage[(i, k)] = damage.get((i, k), 0.0) + prob * rate * SECONDS_PER_YEAR
                by_state.setdefault((i, k), []).append(float(prob * rate * SECONDS_PER_YEAR))
    per_line = sorted((max(damage[(i, k)] for k in range(sysm.lines[i].n_segments)), i)
                      for i in range(sysm.n_lines))  # fmt: skip
    ratio = per_line[-2][0] / per_line[-1][0] if len(per_line) > 1 and per_line[-1][0] else 0.0
    dff = design_fatigue_factor(ratio) if std.fatigue_factor is None else std.fatigue_factor
    rows = []
    for (i, k), d in sorted(damage.items()):
        lt = sysm.lines[i].segments[k].line_type
        u = dff.value * d * plan.design_life
        rows.append({
            "line": i + 1, "segment": k + 1, "kind": lt.kind, "damage_per_year": d,
            "fatigue_life_years": 1.0 / d if d > 0 else math.inf,
            "design_fatigue_factor": dff.value, "utilisation": u, "pass": bool(u <= 1.0),
            "tn_curve": tn_curve_label(lt, std),
            "damage_per_year_by_sea_state": by_state[(i, k)],
        })  # fmt: skip
    notes.append(
        "FLS: every segment sees the fairlead tension ranges (conservative below the "
        "fairlead in a quasi-static line)"
    )
    return rows, dff, notes


def run_checks(plan: CheckPlan) -> dict[str, Any]:
    """All checks of a plan; JSON-serialisable result with pass/fail and the cited factors.

    Raises
    ------
    ValueError
        For an unknown consequence class, thruster notation, or inconsistent input.
    """
    cc = plan.consequence_class
    std = get_standard(plan.standard)  # validates the standard before any work
    partial_factors("ULS", cc)  # and the class (DNV's, recorded for every standard)
    if plan.thruster_notation is not None and plan.thruster_notation not in TA_CREDIT:
        raise ValueError(
            f"thruster_notation={plan.thruster_notation!r} must be one of {', '.join(TA_CREDIT)}"
        )
    if not (math.isfinite(plan.design_life) and plan.design_life > 0):
        raise ValueError(f"design_life={plan.design_life!r} years must be > 0")
    out: dict[str, Any] = {
        "standard": std.title,
        "standard_key": std.key,
        "design_method": "partial safety factors"
        if std.method == "partial"
        else "working stress (safety factors on MBL)",
        "consequence_class": cc,
        "design_life_years": plan.design_life,
        "notes": [],
    }
    dur = plan.storm_duration
    if plan.uls is not None:
        rs = plan.uls
        if rs.duration < 0.95 * dur:
            out["notes"].append(
                f"ULS: records of {rs.duration:.0f} s are shorter than the {dur / 3600:g} h "
                "design storm: the MPM is extrapolated (check)"
            )
        uls = _limit_state(rs, "ULS", cc, plan.design_life, dur, std)
        out["uls"] = uls
        out["most_loaded_line"] = max(uls, key=lambda r: r["utilisation"])["line"]
        out["anchors"] = _anchor_rows(rs)
        out["offset"] = _offset(rs, plan.offset_limit, dur)
        if plan.thruster_notation is not None:
            need = _thrust_needed(rs, uls, cc, "ULS")
            out["thruster_assistance"] = {"ULS": need}
    out["als"] = []
    for rs in plan.als:
        if not rs.broken:
            raise ValueError(f"als results {rs.label!r}: the runs break no line")
        rows = _limit_state(rs, "ALS", cc, plan.design_life, dur, std)
        case = {"label": rs.label, "broken": [b + 1 for b in rs.broken], "lines": rows}
        if plan.thruster_notation is not None:
            case["thruster_assistance"] = _thrust_needed(rs, rows, cc, "ALS")
        out["als"].append(case)
    if plan.thruster_notation is not None:
        credit = TA_CREDIT[plan.thruster_notation]
        avail = plan.available_thrust
        credited = None if avail is None else credit.value * avail
        ta = out.setdefault("thruster_assistance", {})
        ta.update({
            "notation": plan.thruster_notation, "credit": credit.label(),
            "available_thrust": avail, "credited_thrust": credited,
            "failure_case": "worst single failure of the thruster system (DNV-OS-E301 "
                            "Ch.2 Sec.2 [2.6]; check)",
        })  # fmt: skip
        for c in [ta.get("ULS"), *[a.get("thruster_assistance") for a in out["als"]]]:
            if c is not None and credited is not None:
                # The simulated tensions hold only if the runs used no more thrust than the
                # notation credits: the mean command must not exceed it.
                used_ok = c.get("thrust_used_mean", 0.0) <= credited
                c["used_within_credit"] = bool(used_ok)
                c["pass"] = bool(credited >= c["thrust_needed"] and used_ok)
    if std.method != "partial":
        out["notes"].append(
            f"{std.title}: working-stress design, utilisation = SF T_MPM / MBL; the "
            "consequence class is DNV-OS-E301's and does not enter"
        )
    if plan.fls:
        rows, dff, notes = _fls(plan, std)
        out["fls"] = rows
        out["design_fatigue_factor"] = dff.label()
        out["tn_curves"] = sorted({r["tn_curve"] for r in rows})
        if plan.fls_scatter:
            out["fls_scatter"] = plan.fls_scatter
            above = plan.fls_scatter.get("above_highest_block", 0.0)
            if above > 0.0:
                notes.append(
                    f"FLS: {100 * above:.2g} % of the sea states lie above the highest block "
                    "and are counted at it (unconservative: add a block)"
                )
        out["notes"] += notes
    verdicts = [r["pass"] for r in out.get("uls", [])]
    verdicts += [r["pass"] for a in out["als"] for r in a["lines"]]
    verdicts += [r["pass"] for r in out.get("fls", [])]
    verdicts += [r["pass"] for r in out.get("anchors", [])]
    ta_out = out.get("thruster_assistance", {})
    verdicts += [c["pass"] for c in [ta_out.get("ULS")] if c and "pass" in c]
    verdicts += [a["thruster_assistance"]["pass"] for a in out["als"]
                 if "pass" in a.get("thruster_assistance", {})]  # fmt: skip
    if "pass" in out.get("offset", {}):
        verdicts.append(out["offset"]["pass"])
    out["pass"] = bool(all(verdicts)) if verdicts else None
    out["checks_marked"] = (
        "values marked 'check' are recalled, not read from the standard: verify against the "
        "edition in force before signing"
    )
    return out


def plot_utilisation(result: dict[str, Any], path: str | Path) -> Path:
    """Bar chart of the utilisations (ULS, ALS, FLS per line) against 1 (PNG)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    groups = []
    if "uls" in result:
        groups.append(("ULS", {r["line"]: r["utilisation"] for r in result["uls"]}))
    for a in result.get("als", []):
        groups.append((f"ALS (line {a['broken']} broken)", {
            r["line"]: r["utilisation"] for r in a["lines"]}))  # fmt: skip
    if "fls" in result:
        fl: dict[int, float] = {}
        for r in result["fls"]:
            fl[r["line"]] = max(fl.get(r["line"], 0.0), r["utilisation"])
        groups.append(("FLS", fl))
    sc = result.get("fls_scatter")
    if sc and "fls" in result:
        fig, (ax, ax2) = plt.subplots(1, 2, figsize=(13, 4.5), width_ratios=(3, 2))
        # FLS over the scatter diagram: where the most damaged segment's damage comes from
        worst = max(result["fls"], key=lambda r: r["damage_per_year"])
        used = [b for b in sc["blocks"] if b["probability"] > 0.0]
        labels = [f"Hs {b['hs']:g}\nTp {b['tp']:g}" for b in used]
        ax2.bar(range(len(used)), worst["damage_per_year_by_sea_state"], color="C2")
        ax2.set_xticks(range(len(used)), labels, fontsize=7)
        ax2.set_ylabel("damage per year [-]")
        ax2.set_title(
            f"FLS by sea-state block, line {worst['line']} segment {worst['segment']}",
            fontsize=9,
        )
        ax2.grid(True, alpha=0.3)
    else:
        fig, ax = plt.subplots(figsize=(9, 4.5))
    w = 0.8 / max(len(groups), 1)
    for j, (name, d) in enumerate(groups):
        x = np.array(sorted(d)) + (j - (len(groups) - 1) / 2) * w
        ax.bar(x, [d[k] for k in sorted(d)], width=w, label=name)
    ax.axhline(1.0, color="r", ls="--", label="limit")
    ax.set_xlabel("line")
    ax.set_ylabel("utilisation [-]")
    cc = f", consequence class {result['consequence_class']}" if result.get(
        "standard_key", "dnv") == "dnv" else ""  # fmt: skip
    ax.set_title(f"Code checks{cc} ({result['standard']})", fontsize=9)
    ax.legend(fontsize=8)
    ax.grid(True, alpha=0.3)
    fig.tight_layout()
    path = Path(path)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def load_plan(path: str | Path) -> CheckPlan:
    """A check plan from YAML (paths relative to the file).

    Keys: ``consequence_class`` (1, 2), ``design_life_years``, ``uls`` (list of results),
    ``als`` (list of lists of results: one list per broken-line case), ``fls`` (list of
    ``{results: [...], probability: p}``, or a mapping over a site's scatter diagram:
    ``site`` (a built-in site model, ``posmoor.metocean.get_site``) or ``scatter`` (a CSV of
    ``posmoor.metocean.read_scatter_csv``), ``hs_step`` [m], ``tp_step`` [s] (the site's
    bins, default 1), ``blocks`` (list of ``{hs, tp, results: [...]}``, the simulated sea
    states the bins are lumped into, :func:`assign_scatter`)), ``offset_limit`` [m],
    ``thruster_assistance`` (``notation`` TA/ATA, ``available_thrust`` [N]), ``skip`` [s]
    start-up dropped, ``standard`` (``dnv``, ``iso``, ``api``).
    """
    import yaml

    p = Path(path)
    data = yaml.safe_load(p.read_text()) or {}
    if not isinstance(data, dict):
        raise ValueError(f"plan {str(p)!r} must be a mapping")
    return plan_from_dict(data, p.parent)


def plan_from_dict(data: dict[str, Any], base: Path) -> CheckPlan:
    """A check plan from a mapping (the keys of :func:`load_plan`), paths relative to base."""
    known = {"consequence_class", "design_life_years", "uls", "als", "fls", "offset_limit",
             "thruster_assistance", "skip", "name", "description", "standard",
             # keys of a report plan (posmoor report), not used by the checks
             "site", "layout", "storm", "model_test", "vessel"}  # fmt: skip
    for k in data:
        if k not in known:
            raise ValueError(f"plan key {k!r} is unknown; use {', '.join(sorted(known))}")
    cc = data.get("consequence_class", 2)
    partial_factors("ULS", cc)  # an unknown class is refused before any results are read
    std = get_standard(data.get("standard", "dnv"))  # and an unknown standard
    base = Path(base)
    skip = float(data.get("skip", 0.0))

    def rs(lst, label):
        if not isinstance(lst, list) or not lst:
            raise ValueError(f"plan {label} must be a non-empty list of results paths")
        return load_results([base / x for x in lst], label, skip)

    ta = data.get("thruster_assistance") or {}

    def num(val, where):
        if val is None:
            return None
        try:
            x = float(val)
        except (TypeError, ValueError):
            raise ValueError(f"plan {where}={val!r} must be a number") from None
        if not (math.isfinite(x) and x >= 0.0):
            raise ValueError(f"plan {where}={val!r} must be a finite number >= 0")
        return x

    fls_spec = data.get("fls") or []
    scatter_rows: dict[str, Any] | None = None
    if isinstance(fls_spec, dict):
        fls, scatter_rows = _fls_from_scatter(fls_spec, base, rs)
    else:
        fls = [
            (rs(b.get("results"), f"fls[{j + 1}]"), float(b.get("probability", 0)))
            for j, b in enumerate(fls_spec)
        ]
    plan = CheckPlan(
        uls=rs(data["uls"], "uls") if "uls" in data else None,
        als=[rs(x, f"als[{j + 1}]") for j, x in enumerate(data.get("als") or [])],
        fls=fls,
        fls_scatter=scatter_rows,
        standard=std.key,
        consequence_class=cc,
        design_life=num(data.get("design_life_years", 20.0), "design_life_years"),
        offset_limit=num(data.get("offset_limit"), "offset_limit"),
        thruster_notation=ta.get("notation"),
        available_thrust=num(ta.get("available_thrust"), "thruster_assistance.available_thrust"),
    )
    return plan


def _fls_from_scatter(spec: dict[str, Any], base: Path, rs) -> tuple[list, dict[str, Any]]:
    """FLS sea states and probabilities from a site's scatter diagram (plan ``fls`` mapping).

    The scatter is validated and the bins assigned before any results file is read."""
    from posmoor.metocean import get_site, read_scatter_csv, scatter_from_site

    known = {"site", "scatter", "hs_step", "tp_step", "blocks"}
    for k in spec:
        if k not in known:
            raise ValueError(f"plan fls key {k!r} is unknown; use {', '.join(sorted(known))}")
    if ("site" in spec) == ("scatter" in spec):
        raise ValueError("plan fls: give one of 'site' (a site model) or 'scatter' (a CSV)")
    if "site" in spec:
        steps = {}
        for key in ("hs_step", "tp_step"):
            val = spec.get(key, 1.0)
            if not (isinstance(val, (int, float)) and math.isfinite(val) and val > 0):
                raise ValueError(f"plan fls.{key}={val!r} must be a number > 0")
            steps[key] = float(val)
        sc = scatter_from_site(get_site(str(spec["site"])), steps["hs_step"], steps["tp_step"])
        source = f"site {spec['site']!r} ({steps['hs_step']:g} m x {steps['tp_step']:g} s bins)"
    else:
        sc = read_scatter_csv(base / str(spec["scatter"]))
        source = f"scatter {spec['scatter']!r}"
    blocks = spec.get("blocks")
    if not isinstance(blocks, list) or not blocks:
        raise ValueError("plan fls.blocks must be a non-empty list of {hs, tp, results}")
    states = []
    for j, b in enumerate(blocks):
        if not isinstance(b, dict):
            raise ValueError(f"plan fls.blocks[{j + 1}] must be a mapping {{hs, tp, results}}")
        for key in ("hs", "tp"):
            val = b.get(key)
            if not (isinstance(val, (int, float)) and math.isfinite(val) and val > 0):
                raise ValueError(f"plan fls.blocks[{j + 1}].{key}={val!r} must be a number > 0")
        states.append((float(b["hs"]), float(b["tp"])))
    rows, above = assign_scatter(sc, states)
    fls = []
    for j, (b, row) in enumerate(zip(blocks, rows, strict=True)):
        if row["probability"] > 0.0:
            fls.append((rs(b.get("results"), f"fls.blocks[{j + 1}]"), row["probability"]))
    return fls, {"source": source, "blocks": rows, "above_highest_block": above}
