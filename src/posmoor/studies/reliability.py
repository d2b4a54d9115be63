"""The reliability study's runs (docs/reliability-study.md, posmoor issue 7).

Fixed setpoint + PID, setpoint chasing + PID and the backstepping law on the built-in
``storm-reliability`` and ``line-break`` scenarios, with a passive storm survey and a calm-water
Lyapunov run (:data:`RUNS`). Every variant runs on the scenario's seed. The reliability index
is computed offline for all variants the same way (``posmoor.analysis.reliability_post``: the
setpoint-chasing block's statistics over a 1200-s moving window of the recorded fairlead
tensions) and reported online where a block records it. :func:`run_case` reduces one run to
the numbers of the page (and decimated series for the figures); :func:`save_results` keeps
the numbers as JSON (``docs/figures/reliability/results.json``), which the page renders from.
The study itself is the notebook ``studies/reliability-study.md``;
:mod:`posmoor.studies.reliability_report` makes its tables, CSV and figures.
"""

from __future__ import annotations

import json
import math
import subprocess
import time
from collections.abc import Iterable
from concurrent.futures import ProcessPoolExecutor, as_completed
from pathlib import Path
from typing import Any

import numpy as np

from posmoor.analysis.records import dump_records, load_records
from posmoor.studies.runs import run_keeping_partial, thrust_energy
from posmoor.thrusters.azimuth import cyberrig1_thrusters

__all__ = [
    "RUNS",
    "Runs",
    "bollard_capacity",
    "code_version",
    "load_results",
    "results_commit",
    "run_case",
    "run_study",
    "save_results",
    "select_runs",
]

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
# The scenarios say control.feedback: true-state (no sensors/observer in them); an observer
# variant must switch the law to the observer's estimate, or the observer only runs alongside.
OBS, SENS = "observer={kind: passive}", "sensors={}"
FB = "control.feedback=observer"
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
        [BACKSTEP, CHASE, OBS, SENS, FB],
    ),
    ("storm", "backstepping, gust allowance", [BACKSTEP, CHASE, GUST]),
    ("storm", "backstepping + observer, gust allowance", [BACKSTEP, CHASE, GUST, OBS, SENS, FB]),
    ("storm", "backstepping, no chasing", [BACKSTEP]),
    ("storm", "backstepping, bias_gain 0.1", [BACKSTEP, CHASE, "backstepping.bias_gain=0.1"]),
    ("storm", "fixed + PID, QP thrusters", [QP]),
    ("storm", "chasing + PID, QP thrusters", [CHASE, QP]),
    ("line-break", "backstepping, gust allowance", [BACKSTEP, CHASE, GUST]),
    ("storm", "backstepping, QP thrusters", [BACKSTEP, CHASE, QP]),
    ("storm", "backstepping + observer, QP thrusters", [BACKSTEP, CHASE, OBS, SENS, FB, QP]),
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
            OBS,
            SENS,
            FB,
            "duration=900",
        ],
    ),
]


def run_case(job: tuple[str, str, list[str]], extra: Iterable[str] = ()) -> dict:
    """Run one (case, variant, overrides) of :data:`RUNS` and reduce it to the page's numbers.

    Parameters
    ----------
    job : (str, str, list of str)
        Case (``storm``, ``line-break``; ``survey``, ``lyapunov`` run ``storm-reliability``),
        variant name and its ``key=value`` overrides.
    extra : iterable of str
        Overrides applied after the variant's (e.g. ``duration=120`` for a short check).

    Returns
    -------
    dict
        Scalars (maxima, the offline/online indices, thrust energy, Lyapunov figures, the
        mean surge position ``mean_x`` and the chasing setpoint's reach ``setpoint_x_max``,
        ``setpoint_y_absmax`` [m]) and, under ``series`` and ``offline_*``, arrays for the
        figures.
    """
    from posmoor.analysis.reliability_post import reliability_index
    from posmoor.scenario.loader import load_scenario

    case, name, ov = job
    scen = CASES.get(case, "storm-reliability")
    sc = load_scenario(scen, list(ov) + list(extra))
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
        row["V_largest_increase_rel"] = row["V_largest_increase"] / row["V_first"]
        row.update(v_after_peak(keep["V_t"], keep["V"]))
        row["ramp_mean"] = float(np.nanmean(ds.backstepping_ramp.values))
    row["mean_x"] = float(np.mean(keep["x"]))
    if "setpoint" in ds:
        keep["sp_x"] = np.asarray(ds.setpoint.values, dtype=float)[::dec, 0]
        keep["sp_y"] = np.asarray(ds.setpoint.values, dtype=float)[::dec, 1]
        row["setpoint_x_max"] = float(np.max(keep["sp_x"]))
        row["setpoint_y_absmax"] = float(np.max(np.abs(keep["sp_y"])))
    if "eta_hat" in ds:
        e = np.asarray(ds.eta_hat.values, dtype=float) - eta
        row["observer_max_error"] = float(np.nanmax(np.hypot(e[:, 0], e[:, 1])))
    row["series"] = keep
    return row


def v_after_peak(t: Any, v: Any) -> dict:
    """V's peak and how it behaves after it, from a recorded ``lyapunov`` series.

    The law's V is of the error to the reference model's path (``z1 = eta - eta_d``), and
    the reference starts at the rig: V starts near zero, grows while the rig lags the
    reference's first acceleration (the law's transient), then decays. After the peak V may
    only grow by the sampling and observer-error terms (the block's notes).

    Parameters
    ----------
    t, v : (n,) array_like
        Sample times [s] and V [J].

    Returns
    -------
    dict
        ``V_peak_time`` [s]; ``V_increases_after_peak`` and ``V_steps_after_peak`` [-];
        ``V_largest_increase_after_peak`` [J] and ``..._rel`` (of the peak V) [-].
    """
    t, v = np.asarray(t, dtype=float), np.asarray(v, dtype=float)
    ok = np.isfinite(v)
    t, v = t[ok], v[ok]
    if v.size < 2:
        return {}
    k = int(np.argmax(v))
    dv = np.diff(v[k:])
    big = float(np.max(dv)) if dv.size else 0.0
    return {
        "V_peak_time": float(t[k]),
        "V_increases_after_peak": int(np.sum(dv > 0.0)),
        "V_steps_after_peak": int(dv.size),
        "V_largest_increase_after_peak": big,
        "V_largest_increase_after_peak_rel": big / float(v[k]) if v[k] > 0 else float("nan"),
    }


#: Keys of a row that hold arrays for the figures (not kept in the results file).
SERIES_KEYS = ("series", "offline_t", "offline_min_series", "offline_lines", "events")


def select_runs(only: Iterable[Iterable[str]] | None = None) -> list[tuple[str, str, list[str]]]:
    """The jobs of :data:`RUNS` whose (case, variant) is in ``only`` (None: all), in order.

    Raises
    ------
    ValueError
        A pair of ``only`` that is not in :data:`RUNS` (naming the pairs there are).
    """
    if only is None:
        return list(RUNS)
    want = [tuple(p) for p in only]
    known = {(c, n) for c, n, _ in RUNS}
    bad = [p for p in want if p not in known]
    if bad:
        raise ValueError(f"runs {bad} are not in the study; allowed: {sorted(known)}")
    return [job for job in RUNS if (job[0], job[1]) in set(want)]


def _run_job(args: tuple) -> dict:
    job, extra = args
    return run_case(job, extra)


def run_study(
    runs: Iterable[tuple[str, str, list[str]]] = RUNS,
    workers: int = 3,
    cache: str | Path | None = None,
    extra: Iterable[str] = (),
) -> tuple[list[dict], float]:
    """Run ``runs`` (default all of :data:`RUNS`) in ``workers`` processes; (rows, wall [s]).

    ``cache``: a JSON file of reduced runs (``posmoor.analysis.records``) written after each
    run; runs found there are not repeated. ``extra``: overrides for every run (a short
    check: ``["duration=120"]``).
    """
    t0 = time.perf_counter()
    rows: list[dict] = []
    if cache is not None and Path(cache).exists():  # reuse the runs already made
        rows = load_records(cache)[0]
    done = {(r["case"], r["variant"]) for r in rows}
    todo = [(job, list(extra)) for job in runs if job[:2] not in done]

    def keep(r: dict) -> None:
        note = f"  DIVERGED: {r['diverged']}" if r["diverged"] else ""
        print(f"{r['case']:>10} {r['variant']:<40} {r['wall_s']:6.1f} s{note}", flush=True)
        rows.append(r)
        if cache is not None:  # after every run, so that a failure loses nothing
            dump_records((rows, time.perf_counter() - t0), cache)

    if workers <= 1:
        for args in todo:
            keep(_run_job(args))
    else:
        with ProcessPoolExecutor(workers) as ex:
            for fut in as_completed([ex.submit(_run_job, args) for args in todo]):
                keep(fut.result())
    return rows, time.perf_counter() - t0


def code_version() -> str | None:
    """The commit of the posmoor source that runs, ``git describe --always --dirty`` of its
    folder (e.g. ``a896dcd``, ``a896dcd-dirty`` with uncommitted changes); None outside a git
    checkout (an installed package)."""
    try:
        out = subprocess.run(
            ["git", "describe", "--always", "--dirty", "--abbrev=7"],
            cwd=Path(__file__).resolve().parent,
            capture_output=True,
            text=True,
            timeout=10,
            check=True,
        )
    except (OSError, subprocess.SubprocessError):
        return None
    return out.stdout.strip() or None


def save_results(
    rows: list[dict], wall: float, path: str | Path, notes: str = "", commit: str | None = None
) -> Path:
    """Write the rows' scalars (no series) as JSON: ``{"wall_s", "commit", "notes", "runs"}``
    (``commit``: the code version that made them, :func:`code_version`); NaN as null. Returns
    the path."""

    def scalar(v: Any) -> Any:
        if isinstance(v, float | np.floating) and not np.isfinite(v):
            return None
        return v.item() if isinstance(v, np.generic) else v

    runs = [{k: scalar(v) for k, v in r.items() if k not in SERIES_KEYS} for r in rows]
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    data = {"wall_s": wall, "commit": commit, "notes": notes, "runs": runs}
    text = json.dumps(data, indent=1)
    path.write_text(text + "\n", encoding="utf-8")
    return path


def load_results(path: str | Path) -> tuple[list[dict], float]:
    """Rows and wall time [s] from :func:`save_results`'s file; null numbers come back NaN."""
    data = json.loads(Path(path).read_text(encoding="utf-8"))
    keep_none = {"diverged"}  # None there means "did not diverge"
    rows = [
        {k: (math.nan if v is None and k not in keep_none else v) for k, v in r.items()}
        for r in data["runs"]
    ]
    wall = data.get("wall_s")
    return rows, math.nan if wall is None else float(wall)


def results_commit(path: str | Path) -> str | None:
    """The code version :func:`save_results` recorded in ``path`` (None: not recorded)."""
    commit = json.loads(Path(path).read_text(encoding="utf-8")).get("commit")
    return None if commit is None else str(commit)


class Runs:
    """The study's rows by (case, variant): ``runs["storm", "passive"]``, ``runs.case("survey")``.

    Parameters
    ----------
    rows : list of dict
        Rows of :func:`run_case` or :func:`load_results`.
    """

    def __init__(self, rows: list[dict]) -> None:
        self.rows = list(rows)
        self.by_case: dict[str, list[dict]] = {}
        for r in self.rows:
            self.by_case.setdefault(r["case"], []).append(r)

    def __getitem__(self, key: tuple[str, str]) -> dict:
        case, name = key
        for r in self.by_case.get(case, []):
            if r["variant"] == name:
                return r
        raise KeyError(f"no run {name!r} in case {case!r} (not run, or --only left it out)")

    def get(self, case: str, name: str) -> dict | None:
        """The row, or None when that run is not in the results."""
        try:
            return self[case, name]
        except KeyError:
            return None

    def case(self, case: str) -> list[dict]:
        """The rows of one case, in run order (empty when none ran)."""
        return list(self.by_case.get(case, []))

    def pick(self, case: str, names: Iterable[str]) -> list[dict]:
        """The rows of ``names`` in ``case`` that ran, in the order of ``names``."""
        return [r for n in names if (r := self.get(case, n)) is not None]

    @property
    def wall_s(self) -> float:
        """Sum of the runs' wall times [s]."""
        return float(sum(r["wall_s"] for r in self.rows))


def bollard_capacity() -> float:
    """Horizontal thrust of the :data:`N_THRUSTERS` 4 MW units at bollard pull [N].

    One unit: T = (P sqrt(rho) D KT0^1.5 / (2 pi KQ0))^(2/3) (thesis eq. 2.28e-2.29 with
    the Smogeli (2006) coefficients, references.md).
    """
    unit = (4.0e6 * math.sqrt(RHO) * D_PROP * KT0**1.5 / (2 * math.pi * KQ0)) ** (2.0 / 3.0)
    return N_THRUSTERS * unit
