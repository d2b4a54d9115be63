"""Line-break detection and recovery studies (issue 13; docs/line-break-study.md).

The page is the notebook ``studies/line-break-study.md``, rendered from the committed records
in ``studies/out/`` (no simulation). Line-break detection: false alarms over fault-free harsh
weather, and the detection delay over many breaks with and without load cells. Recovery pays:
the same windward break with and without the reconfiguration (``recovery``).

Usage, from the repository root (one background run each, results appended as JSON lines, so a
rerun skips what is done)::

    PYTHONPATH=src nice python3 -m posmoor.studies.line_break faultfree OUT_DIR [SEEDS...]
    PYTHONPATH=src nice python3 -m posmoor.studies.line_break breaks OUT_DIR
    PYTHONPATH=src python3 -m posmoor.studies.line_break plot OUT_DIR
    PYTHONPATH=src nice python3 -m posmoor.studies.line_break record REC_DIR breaks|faultfree
    PYTHONPATH=src nice python3 -m posmoor.studies.line_break record REC_DIR faultfree-hs8 \
        SEEDS... [--duration=S]
    PYTHONPATH=src python3 -m posmoor.studies.line_break replay OUT_DIR REC_DIR
    PYTHONPATH=src python3 -m posmoor.studies.line_break bound OUT_DIR REC_DIR
    PYTHONPATH=src nice python3 -m posmoor.studies.line_break recovery OUT_DIR [SEEDS...]

``faultfree``: 8 h of Hs 9.5 m, Tp 13.5 s, wind 25 m/s, current 0.8 m/s per seed, no load
cells; counts detections and alarms and keeps the largest statistic. ``breaks``: each of the
8 lines breaks at 1400 s in three sea states (seeds differ), once with the model-based
detector (``fault-line-break``) and once with load cells (``fault-line-break-loadcells``).
``plot`` writes ``docs/figures/line-break-delays.png``. ``record`` keeps eta_hat and bias_hat
of the break runs (no load cells) and of 2 x 11 h of fault-free harsh weather with the in-run
detector inert (NetCDF, not committed; ``faultfree-hs8`` the second harsh sea, Hs 8 m);
``replay`` runs every detector setting of ``SETTINGS`` (the diagonal, the two whitened, the
lag-matched whitened and the radar's slow drift, whose radar inputs are made again from each
record's own waves and cached in ``REC_DIR/radar/``) over them (appended to
``replay.jsonl``), ``bound`` gives each line's signal-to-noise and Lorden's delay bound
(``bound.json``). The leeward session's records: the design set ff41-ff45 and the 24
breaks (fdi-line2), then, after the lag-matched setting was fixed, the fresh ff46 (harsh,
11 h), ff47 (harsh, 3.7 h: ``--duration=13200``) and ff8-48 (Hs 8 m, 11 h).

``recovery`` (formerly ``studies/recovery_pays.py``): line 1 (windward) breaks at 1400 s, no
load cells, in three cases. *Reconfigured*: the built-in ``fault-line-break``: the detector's
``lines_broken`` moves the supervisor to dp-assist (the thrusters take the mean load off the
remaining lines) and ``detection.recovery`` switches the observer, the PID gains and the
detector to the reduced mooring. *Not reconfigured*: the same detector raises the same alarm,
but nothing acts on it (``detection.recovery: false`` and no supervisor rule on
``lines_broken``). *Models only*: recovery off, the supervisor rule kept (what the model
switch alone adds). Writes ``OUT_DIR/recovery_pays.json`` (per sea and seed: worst remaining
line's max tension and the max offset after the break) and ``docs/figures/recovery-pays.png``.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np

from posmoor.scenario.loader import load_scenario
from posmoor.simulation.engine import Simulation
from posmoor.supervision.line_residual import DIAGONAL, LAG_MATCHED, RADAR_DRIFT

HARSH = ["waves.hs=9.5", "waves.tp=13.5", "wind.speed=25.0", "current.speed=0.8"]
#: A second harsh sea for the out-of-sample fault-free check (leeward: seas not used in the
#: design): shorter, steeper waves, less wind
HARSH8 = ["waves.hs=8.0", "waves.tp=11.5", "wind.speed=22.0", "current.speed=0.7"]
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
#: Kept as well where the run has them (records made from the leeward session on)
KEEP_MORE = ("nu_hat", "tau_thrusters")
#: The in-run detector made inert (a threshold for one false alarm in 1e12 s per line): no
#: detection, so no recovery and no supervisor rule acts, and the record up to any detector's
#: first alarm is what that detector would have seen in its own run
INERT = "detection.line_break_residual.mean_time_between_false_alarms=1e12"


def record(
    out: Path, what: str, seeds: tuple[int, ...] = (42, 43), duration: float = 39600.0
) -> None:
    """Record eta_hat and bias_hat at 1 s of the break runs (``breaks``, no load cells) or of
    fault-free harsh weather (``faultfree``: seeds 42, 43 or those given, 11 h each or
    ``duration`` [s]; ``faultfree-hs8``: the second harsh sea), one NetCDF per run."""
    out.mkdir(parents=True, exist_ok=True)
    if what in ("faultfree", "faultfree-hs8"):
        sea, tag = (HARSH, "ff") if what == "faultfree" else (HARSH8, "ff8-")
        cases = [(f"{tag}{seed}", seed, duration, ["mooring.failures=[]", *sea]) for seed in seeds]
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
        keep = list(KEEP) + [v for v in KEEP_MORE if v in ds]
        ds[keep].to_netcdf(path.with_suffix(".tmp"), engine="h5netcdf")
        path.with_suffix(".tmp").rename(path)
        print(name, flush=True)


#: The whitened detector (fdi-line2): 10 s windows; the noise covariance of the 10 s means
#: taken over a 160 s horizon (sums of 16 windows / 16: the means stay correlated that long),
#: correlation YN 0.70-0.77 (XY, XN under 0.2) in all three fault-free records. Std: the
#: largest of the three records ([1.44, 0.31, 1.75] MN / MN m) x 1.3, yaw x 1.8 for its heavy
#: tails (yaw transients of +-1.7 deg at 20 m excursions put -10 MN m spikes in the yaw
#: residual without their sway partner). Tighter settings false-alarmed or came close
#: (docs/supervision.md): x 1.39 on seed 41's std alone alarmed twice in seed 43. Out of
#: sample (seeds 44, 45, recorded after this was fixed) this setting alarmed once in 21 h,
#: in a fast 27 m surge the observer's bias did not follow: not the scenario's default
WHITENED = {
    "sample_time": 10.0,
    "noise_std": [1.9e6, 4.0e5, 3.2e6],
    "noise_correlation": [0.0, 0.0, 0.7],
    "model_lag": None,
    "wave_drift": None,
}
#: The same whitening calibrated on seed 41's 3.7 h alone (std x 1.39): the sharper design,
#: which false-alarmed twice in seed 43
WHITENED_SEED41 = {
    "sample_time": 10.0,
    "noise_std": [2.0e6, 2.8e5, 2.0e6],
    "noise_correlation": [0.0, 0.0, 0.7],
    "model_lag": None,
    "wave_drift": None,
}
#: The lag-matched whitened detector (leeward): the mooring model's load through the
#: observer's bias lag (``model_lag``, 3 stages of 7 s: the bias's measured step response,
#: 38 % of a break's load after 10-20 s and 77 % after 20-30 s; 7 s gave the least yaw
#: residual over the 46 fault-free hours of ff41-ff45, 0.45-0.51 MN m at 10 s against
#: 0.68-0.80 unlagged, and cut its largest 10 s mean from 5-20 to 2.8-3.8 MN m). The yaw
#: transients gone, no extra yaw margin: ``noise_std`` is the largest 160 s horizon std of
#: ff41-ff45 with this lag ([1.35, 0.30, 1.62] MN / MN m) x 1.1; YN correlation 0.78-0.83
LAGGED = LAG_MATCHED
#: The radar's slow drift (windward lane; the scenario's setting, ``RADAR_DRIFT``): a 3-point
#: wave radar on the bow (the default equilateral array of 15 m sides, mirrored ahead of the
#: hull: up-wave in a head sea), its mean direction from ``detection.sea_state_radar`` (a
#: 600 s window, so the direction is known when the residual starts). The scenario has them;
#: a record's radar inputs are made again from its run's own waves (``radar_inputs``)
RADAR_SENSORS = [
    "sensors.wave_radar.enabled=true",
    "sensors.wave_radar.points=[[80.0, 0.0], [95.0, 0.0], [87.5, 13.0]]",
    "detection.sea_state_radar={window: 600.0, segment: 200.0, update_interval: 300.0}",
]
RADAR = RADAR_DRIFT
SETTINGS = {
    # the keys name the records of replay.jsonl: "diagonal (scenario)" was the scenario's
    # setting until the windward lane switched fault-line-break to the lag-matched one
    "diagonal (scenario)": DIAGONAL,
    "whitened": WHITENED,
    "whitened, seed 41 calibration": WHITENED_SEED41,
    "lag-matched whitened": LAGGED,
    "radar slow drift": RADAR,
}


def _plant():
    from posmoor.simulation.plant import build_plant

    sc = load_scenario("fault-line-break", [])
    return sc, build_plant(sc, 10)


def radar_inputs(sc, plant, ds) -> tuple[np.ndarray, np.ndarray]:
    """The wave radar's elevations and the radar sea state's mean direction a run of ``sc``
    (with ``RADAR_SENSORS``) would have had, at the record's 1 s times: the radar block
    itself (its own noise stream) at the recorded true ``eta``, then the sea-state block fed
    with the recorded ``eta_hat`` heading in place of the position reference's (0.02 deg
    noise). ``plant`` must be built from ``sc`` (the run's own wave components)."""
    from posmoor.sensors.wave_radar import wave_radar_block
    from posmoor.signals import open_bus
    from posmoor.supervision.seastate_radar import sea_state_radar_block

    radar = wave_radar_block(sc.sensors.wave_radar, sc, plant)
    sea = sea_state_radar_block(sc.detection.sea_state_radar, sc, standalone=True)
    bus = open_bus([radar, sea], eta=np.zeros(6), y_position=np.zeros(6))
    radar.reset(0.0, bus)
    sea.reset(0.0, bus)
    t = ds.time.values
    eta, eh = ds.eta.values, ds.eta_hat.values
    z = np.full((t.size, radar.n), np.nan)
    beta = np.full(t.size, np.nan)
    for k, tk in enumerate(t):
        bus["eta"], bus["y_position"] = eta[k], eh[k]
        radar.update(float(tk), bus)
        z[k] = bus["y_wave_radar"]
        sea.update(float(tk), bus)
        beta[k] = float(bus["wave_direction"])
    return z, beta


def record_scenario(seed: int, overrides: list[str], duration: float):
    """The scenario and plant a record was made with, plus the radar (its waves, wind and
    noise streams are the record's)."""
    from posmoor.simulation.plant import build_plant

    sc = load_scenario(
        "fault-line-break", [f"duration={duration}", f"seed={seed}", *overrides, *RADAR_SENSORS]
    )
    return sc, build_plant(sc, int(round(duration / sc.dt)))


def _record_case(stem: str) -> tuple[int, list[str]]:
    """Seed and overrides of a record by its name (``ff<seed>``, ``ff8-<seed>``,
    ``break-<seed>-<line>``)."""
    if stem.startswith("ff8-"):
        return int(stem[4:]), ["mooring.failures=[]", *HARSH8]
    if stem.startswith("ff"):
        return int(stem[2:]), ["mooring.failures=[]", *HARSH]
    seed, line = (int(x) for x in stem.split("-")[1:])
    ov = next(v[1] for v in SEAS.values() if v[0] == seed)
    return seed, [f"mooring.failures=[{{line: {line}, time: {BREAK_AT}}}]", *ov]


def _radar_for(path: Path, ds) -> tuple[np.ndarray, np.ndarray]:
    """The radar inputs of a record (:func:`radar_inputs`), cached in ``radar/`` beside it."""
    cache = path.parent / "radar" / f"{path.stem}.npz"
    if cache.exists():
        d = np.load(cache)
        return d["z"], d["beta"]
    seed, ov = _record_case(path.stem)
    sc, plant = record_scenario(seed, ov, float(ds.time.values[-1]))
    z, beta = radar_inputs(sc, plant, ds)
    cache.parent.mkdir(exist_ok=True)
    np.savez(cache, t=ds.time.values, z=z, beta=beta)
    return z, beta


def _replay(sc, plant, path: Path, update: dict):
    import xarray as xr

    from posmoor.supervision.line_residual import replay

    ds = xr.open_dataset(path)
    t = ds.time.values
    ui = 1.0 if np.allclose(np.diff(t[:50]), 1.0) else 2.0  # a 0.4 s record: every 2 s
    sel = np.abs(t / ui - np.round(t / ui)) < 1e-6
    cfg = sc.detection.line_break_residual.model_copy(update={**update, "update_interval": ui})
    G = np.asarray(plant.mooring.G_mo)
    radar = {}
    if cfg.wave_drift is not None:
        if ui != 1.0:
            raise ValueError(f"{path.stem}: the radar setting needs a 1 s record")
        z, beta = _radar_for(path, ds)
        radar = {"hydro": plant.hydro, "wave_radar": z[sel], "wave_direction": beta[sel]}
    ev, st = replay(cfg, plant.mooring_system, G, t[sel], ds.eta_hat.values[sel],
                    ds.bias_hat.values[sel], **radar)  # fmt: skip
    return ds, cfg, ev, st, t[sel]


def replays(out: Path, rec: Path) -> None:
    """Replay every detector setting on the recorded runs (``record``), appended to
    ``replay.jsonl`` (a (record, setting) pair already there is skipped)."""
    sc, plant = _plant()
    done = {(r["record"], r["setting"]) for r in _done(out / "replay.jsonl")}
    rows = []

    def keep(row: dict) -> None:
        with (out / "replay.jsonl").open("a") as f:
            f.write(json.dumps(row) + "\n")
        print(row, flush=True)

    for path in sorted(rec.glob("ff*.nc")):
        for name, upd in SETTINGS.items():
            if (path.stem, name) in done or (path.stem == "ff41" and "wave_drift" in upd):
                continue  # ff41 is a 0.4 s record: no 1 s radar window
            ds, cfg, ev, st, t = _replay(sc, plant, path, upd)
            watched = float(t[-1] - cfg.start_time - cfg.warmup)
            rows.append({"record": path.stem, "setting": name, "watched_s": watched,
                         "sea": "Hs 8 m" if path.stem.startswith("ff8-") else "harsh Hs 9.5 m",
                         "alarms": [(e.time, e.message) for e in ev],
                         "max_statistic": float(np.nanmax(st))})  # fmt: skip
            keep(rows[-1])
    for path in sorted(rec.glob("break-*.nc")):
        seed, line = (int(x) for x in path.stem.split("-")[1:])
        sea = next(k for k, v in SEAS.items() if v[0] == seed)
        for name, upd in SETTINGS.items():
            if (path.stem, name) in done:
                continue
            ds, cfg, ev, st, t = _replay(sc, plant, path, upd)
            det = [e.time for e in ev if e.kind in ("detection", "alarm")]
            iso = [e for e in ev if e.kind == "alarm"]
            rows.append({
                "record": path.stem, "setting": name, "sea": sea, "line": line,
                "false_before": sum(1 for x in det if x < BREAK_AT),
                "delay_detect_s": (min(det) - BREAK_AT) if det else None,
                "delay_isolate_s": (iso[0].time - BREAK_AT) if iso else None,
                "isolated": iso[0].component if iso else None,
                "ambiguous": bool(iso and iso[0].values.get("ambiguous")),
            })  # fmt: skip
            keep(rows[-1])


def bound(out: Path, rec: Path) -> None:
    """Signal-to-noise of each line's break per CUSUM sample and Lorden's delay bound.

    For a CUSUM on white samples with a per-sample Kullback-Leibler information ``q/2``
    (``q = d' Sigma^-1 d``, d the line's load at the mean pre-break position), the least
    mean delay any detector with the same mean time between false alarms (ARL0 samples)
    can reach is ``~ 2 ln(ARL0) / q`` samples (Lorden 1971); Siegmund's ARL for the designed
    threshold is the CUSUM's own. Writes ``bound.json``.
    """
    from posmoor.supervision.cusum import siegmund_arl
    from posmoor.supervision.detectors import ResidualLineBreakDetector
    from posmoor.supervision.line_residual import LineLoadModel

    sc, plant = _plant()
    model = LineLoadModel(plant.mooring_system)
    res = {}
    for sea, (seed, _) in SEAS.items():
        ds = __import__("xarray").open_dataset(rec / f"break-{seed}-1.nc")
        t = ds.time.values
        pre = (t >= 1200.0) & (t < BREAK_AT)
        F = np.mean([model.loads(e) for e in ds.eta_hat.values[pre][::10]], axis=0)
        for name, upd in SETTINGS.items():
            cfg = sc.detection.line_break_residual.model_copy(update=upd)
            det = ResidualLineBreakDetector(cfg, F)
            arl0 = cfg.mean_time_between_false_alarms * det.n / cfg.sample_time
            res.setdefault(name, {})[sea] = [
                {"line": i + 1, "load_MN": (F[i] / 1e6).round(3).tolist(),
                 "snr": float(det.snr[i]),
                 "lorden_s": float(2 * np.log(arl0) / det.snr[i] ** 2 * cfg.sample_time),
                 "cusum_s": float(siegmund_arl(det.h_std[i], det.snr[i] / 2, det.snr[i])
                                  * cfg.sample_time)}
                for i in range(det.n)
            ]  # fmt: skip
    (out / "bound.json").write_text(json.dumps(res, indent=1))
    print(json.dumps(res)[:2000])


def plot(out: Path) -> None:
    """``docs/figures/line-break-delays.png``: the delay distributions with load cells
    (``breaks.jsonl``) and without, for both detector settings (``replay.jsonl``)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rows = _done(out / "breaks.jsonl")
    rep = [r for r in _done(out / "replay.jsonl") if "line" in r]
    panels = [
        ("load cells", [x for x in rows if x["scenario"] == "fault-line-break-loadcells"], 2.0)
    ]
    panels += [
        (f"no load cells, {k}", [x for x in rep if x["setting"] == k], 60.0) for k in SETTINGS
    ]
    fig, ax = plt.subplots(1, len(panels), figsize=(4.2 * len(panels), 3.8), sharey=True)
    for a, (title, r, target) in zip(ax, panels, strict=True):
        for key, lab in (("delay_detect_s", "detected"), ("delay_isolate_s", "isolated")):
            d = np.sort([x[key] for x in r if x[key] is not None])
            if d.size:
                a.step(d, np.arange(1, d.size + 1) / len(r), where="post", label=lab)
        a.axvline(target, color="k", ls=":", label="target")
        if target > 2.0:  # the two settings on one axis
            a.set_xlim(0.0, 200.0)
        a.set_title(f"{title}: {len(r)} breaks", fontsize=10)
        a.set_xlabel("delay after the break [s]")
        a.legend(loc="lower right")
    ax[0].set_ylabel("fraction of breaks")
    fig.tight_layout()
    Path("docs/figures").mkdir(parents=True, exist_ok=True)
    fig.savefig("docs/figures/line-break-delays.png", dpi=110)


#: Recovery pays (``recovery``): the run's length [s], the two seas and the three cases
RECOVERY_DURATION = 3600.0
RECOVERY_SEAS = {"thesis Hs 5 m": [], "harsh Hs 9.5 m": HARSH}
RECOVERY_CASES = ("reconfigured", "not reconfigured", "models only")
SETTLE = 120.0  # [s] after the alarm: the first excursion is over
RECOVERY_FILE = "recovery_pays.json"


def recovery_run(seed: int, case: str, sea: list[str]):
    """One run of the recovery study: line 1 breaks at ``BREAK_AT``, ``case`` one of
    ``RECOVERY_CASES``, ``sea`` the overrides of the sea state."""
    if case not in RECOVERY_CASES:
        raise ValueError(f"case {case!r}: unknown; allowed: {', '.join(RECOVERY_CASES)}")
    recovery = case == "reconfigured"
    sc = load_scenario(
        "fault-line-break",
        [
            f"duration={RECOVERY_DURATION}",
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
    """Time of the isolation alarm [s] (the reconfiguration acts from there)."""
    ev = json.loads(ds.attrs["events"])
    return min(t for t, m in ev if m.startswith("alarm line-break"))


def recovery_figures(ds, t_from: float) -> dict:
    """Worst remaining line's (2-8) max fairlead tension [N] and line, max and mean offset
    [m] from ``t_from`` [s] on."""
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


def recovery_pays(out: Path, seeds: list[int]) -> None:
    """Run the recovery study (module docstring) into ``out/recovery_pays.json`` and
    ``docs/figures/recovery-pays.png``."""
    rows, series = [], {}
    for sea, ov in RECOVERY_SEAS.items():
        for seed in seeds:
            runs = {case: recovery_run(seed, case, ov) for case in RECOVERY_CASES}
            row: dict = {"sea": sea, "seed": seed, "alarm_time": alarm_time(runs["reconfigured"])}
            for case, ds in runs.items():
                row[case] = recovery_figures(ds, BREAK_AT)  # the whole stretch after the break
                # after the first excursion (its peak comes some 50 s after the break, before
                # any detection): what the reconfiguration can change
                row[case + ", from alarm + 120 s"] = recovery_figures(
                    ds, row["alarm_time"] + SETTLE
                )
            if seed == seeds[0]:
                series[sea] = {c: runs[c] for c in RECOVERY_CASES[:2]}
            rows.append(row)
            print(json.dumps(row), flush=True)
    (out / RECOVERY_FILE).write_text(json.dumps(rows, indent=1))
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


# --- the page's tables, from the committed records (no simulation) ---


def read_jsonl(path: Path | str) -> list[dict]:
    """The rows of a JSON-lines results file (``replay.jsonl``, ``breaks.jsonl``, ...)."""
    return _done(Path(path))


def read_recovery(folder: Path | str) -> list[dict]:
    """The rows of ``recovery_pays.json`` in ``folder``."""
    return json.loads((Path(folder) / RECOVERY_FILE).read_text())


def _delay(x: float | None) -> str:
    return "-" if x is None else f"{x:g}"


def delay_table(replay_rows: list[dict], setting: str = "radar slow drift") -> str:
    """Markdown table of the break replays of one ``setting``: per line (rows) and sea
    (columns) the detection / isolation delay [s], "(ambiguous)" where the isolation had not
    reached its lead, "wrong: line k" where it named another line."""
    rows = [r for r in replay_rows if r["setting"] == setting and "line" in r]
    if not rows:
        raise ValueError(f"setting {setting!r}: no break replay; allowed: {sorted(SETTINGS)}")
    seas = list(SEAS)
    cell = {(r["line"], r["sea"]): r for r in rows}
    out = ["| line | " + " | ".join(seas) + " |", "|---" * (len(seas) + 1) + "|"]
    for line in range(1, 9):
        cells = []
        for sea in seas:
            r = cell[(line, sea)]
            c = f"{_delay(r['delay_detect_s'])} / {_delay(r['delay_isolate_s'])}"
            if r["isolated"] not in (None, f"line {line}"):
                c += f" (wrong: {r['isolated']})"
            elif r["ambiguous"]:
                c += " (ambiguous)"
            cells.append(c)
        out.append(f"| {line} | " + " | ".join(cells) + " |")
    return "\n".join(out) + "\n"


def _mn_m(fig: dict) -> str:
    return f"{fig['max_tension_remaining'] / 1e6:.2f} / {fig['max_offset']:.1f}"


def recovery_tables(rows: list[dict]) -> dict[str, str]:
    """The recovery study's two Markdown tables: ``from break`` (with the alarm's delay after
    the break [s]) and ``from alarm + 120 s``; each cell the worst remaining line's max
    tension [MN] / the max offset [m]."""
    cases = RECOVERY_CASES
    head = "| sea | seed | alarm [s] | " + " | ".join(cases) + " |"
    a = [head, "|---" * (len(cases) + 3) + "|"]
    b = ["| sea | seed | " + " | ".join(cases) + " |", "|---" * (len(cases) + 2) + "|"]
    for r in rows:
        alarm = f"{r['alarm_time'] - BREAK_AT:.0f}"
        a.append(
            f"| {r['sea']} | {r['seed']} | {alarm} | "
            + " | ".join(_mn_m(r[c]) for c in cases)
            + " |"
        )
        b.append(
            f"| {r['sea']} | {r['seed']} | "
            + " | ".join(_mn_m(r[f"{c}, from alarm + {SETTLE:.0f} s"]) for c in cases)
            + " |"
        )
    return {"from break": "\n".join(a) + "\n", "from alarm + 120 s": "\n".join(b) + "\n"}


ACTIONS = ("faultfree", "breaks", "plot", "record", "replay", "bound", "recovery")


def main(argv: list[str] | None = None) -> None:
    """The command line (module docstring)."""
    args = sys.argv[1:] if argv is None else argv
    if len(args) < 2 or args[0] not in ACTIONS:
        raise SystemExit(
            f"usage: python -m posmoor.studies.line_break ACTION OUT_DIR ...; "
            f"ACTION {args[0] if args else None!r}: allowed: {', '.join(ACTIONS)}"
        )
    what, out = args[0], Path(args[1])
    out.mkdir(parents=True, exist_ok=True)
    if what == "faultfree":
        faultfree(out, [int(s) for s in args[2:]] or [21, 22, 23])
    elif what == "breaks":
        breaks(out)
    elif what == "record":
        opt = [x for x in args[3:] if x.startswith("--duration=")]
        seeds = tuple(int(x) for x in args[3:] if not x.startswith("--"))
        dur = float(opt[0].split("=")[1]) if opt else 39600.0
        record(out, args[2], seeds or (42, 43), dur)
    elif what == "replay":
        replays(out, Path(args[2]))
    elif what == "bound":
        bound(out, Path(args[2]))
    elif what == "recovery":
        recovery_pays(out, [int(s) for s in args[2:]] or [1, 2, 3])
    else:
        plot(out)


if __name__ == "__main__":
    main()
