"""Thruster, position-reference and gyrocompass faults, detected and recovered (issue 13):
the runs and figures of the FDI study page (``studies/fdi-refs-study.md``, rendered into
``docs/fdi-refs-study.md``), and the tables it shows, made from the results committed in
``studies/out/`` (``two_reference.jsonl``, ``gyrocompass.jsonl``, ``rate_gyro.jsonl``).

The parts (:func:`run_parts`, :data:`PARTS`) rerun the simulations and append one JSON line
per case to the results; the tables (:func:`two_reference_table` ...) only read them.
"""

from __future__ import annotations

import json
from collections.abc import Iterable
from pathlib import Path

import numpy as np

from posmoor.scenario.loader import load_scenario
from posmoor.simulation.engine import Simulation


def _first(events, prefix: str) -> float:
    return next(t for t, m in events if m.startswith(prefix))


#: The fault-free runs of the false-alarm check: (seed, extra overrides), 6 hours each.
FAULT_FREE = (
    (3, []),
    (4, []),
    (5, []),
    (6, ["waves.hs=9.5", "waves.tp=13.5", "wind.speed=25", "current.speed=0.8"]),  # storm
)


def false_alarms(hours: float = 6.0) -> None:
    """``fault-reference`` without the drift-off, with the thruster and gyro monitors added:
    every alarm, exclusion and readmission over ``len(FAULT_FREE) x hours`` of fault-free
    weather (printed as a table)."""
    print("| seed | sea | alarms, exclusions, readmissions | largest thruster speed error |")
    print("|---|---|---|---|")
    for seed, extra in FAULT_FREE:
        ov = [
            f"duration={hours * 3600.0}",
            f"seed={seed}",
            "sensors.position.faults=[]",
            "detection.thruster_monitor={speed_tolerance: 0.08}",
            "detection.gyro_monitor={noise_std: [1.0e-4], sample_time: 2.0}",
            "output.interval=2.0",
            *extra,
        ]
        ds = Simulation(load_scenario("fault-reference", ov)).run().dataset
        ev = json.loads(ds.attrs["events"])
        n = sum(m.split()[0] in ("alarm", "exclude", "readmit") for _, m in ev)
        sea = "storm Hs 9.5 m" if extra else "thesis Hs 5 m"
        err = float(np.nanmax(ds.thruster_speed_error.values))
        print(f"| {seed} | {sea} | {n} | {err:.4f} |")


#: Onset of the two-reference faults [s]: after the start-up and the calibration windows.
T_FAULT = 600.0
#: The two- and three-reference results file in the data folder.
TWO_REF_FILE = "two_reference.jsonl"


def _low_frequency(t: np.ndarray, x: np.ndarray) -> np.ndarray:
    """The true low-frequency motion: zero-phase 4th-order Butterworth at 0.3 rad/s (the
    wave band starts above 0.4 rad/s in this sea). [m]"""
    from scipy.signal import butter, filtfilt

    b, a = butter(4, 0.3 / (np.pi / (t[1] - t[0])), btype="low")
    return filtfilt(b, a, x, axis=0)


#: name -> (overrides, the faulty reference's label, drift rate [m/s] or None)
TWO_REF_CASES: dict[str, tuple[list[str], str | None, float | None]] = {}
for _rate in (0.02, 0.03, 0.05, 0.075, 0.10):
    for _seed in (1, 2):
        TWO_REF_CASES[f"dgnss drift {100 * _rate:g} cm/s, seed {_seed}"] = (
            [
                f"seed={_seed}",
                "sensors.position.faults=[{kind: drift, start: 600, end: 1e6, rate: "
                f"[{0.8 * _rate:.4g}, {0.6 * _rate:.4g}, 0, 0, 0, 0]}}]",
            ],
            "dgnss",
            _rate,
        )
TWO_REF_CASES["dgnss drift 5 cm/s north (along the sea), seed 1"] = (
    ["sensors.position.faults=[{kind: drift, start: 600, end: 1e6, rate: [0.05, 0, 0, 0, 0, 0]}]"],
    "dgnss",
    0.05,
)
TWO_REF_CASES["hpr drift 5 cm/s, seed 1"] = (
    [
        "sensors.position.faults=[]",
        "sensors.hydroacoustic.faults=[{kind: drift, start: 600, end: 1e6, rate: "
        "[0.04, 0.03, 0, 0, 0, 0]}]",
    ],
    "hpr",
    0.05,
)
TWO_REF_CASES["dgnss jump 2 m, seed 1"] = (
    [
        "sensors.position.faults=[{kind: jump, start: 600, end: 1e6, "
        "offset: [1.6, 1.2, 0, 0, 0, 0]}]"
    ],
    "dgnss",
    None,
)
TWO_REF_CASES["dgnss freeze, seed 1"] = (
    ["sensors.position.faults=[{kind: freeze, start: 600, end: 1e6}]"],
    "dgnss",
    None,
)


def two_reference_case(name: str, duration: float = 1320.0) -> dict:
    """One ``fault-reference-2ref`` case: exclusions and alarms, and the errors of the
    estimate the controller uses (``eta_hat`` against the true low-frequency position) and of
    the observer's predicted measurement (``eta_hat + eta_wf_hat`` against ``eta``)."""
    ov, faulty, rate = TWO_REF_CASES[name]
    sc = load_scenario("fault-reference-2ref", [f"duration={duration}", *ov])
    ds = Simulation(sc).run().dataset
    ev = json.loads(ds.attrs["events"])
    t = ds.time.values
    eta = ds.eta.values
    lf = _low_frequency(t, eta[:, :2])
    eh = ds.eta_hat.values
    e_lf = np.hypot(eh[:, 0] - lf[:, 0], eh[:, 1] - lf[:, 1])
    p = eh + ds.eta_wf_hat.values
    e_p = np.hypot(p[:, 0] - eta[:, 0], p[:, 1] - eta[:, 1])
    excl = [(tt, m) for tt, m in ev if m.startswith("exclude")]
    alarms = [(tt, m) for tt, m in ev if m.startswith("alarm")]
    first = next(((tt, m) for tt, m in excl if tt >= T_FAULT), None)
    pre = (t > 100.0) & (t < T_FAULT)
    out = {
        "case": name,
        "faulty": faulty,
        "rate_m_s": rate,
        "exclusions": excl,
        "alarms": alarms,
        "false_before_fault": len([1 for tt, _ in excl + alarms if tt < T_FAULT]),
        "eta_hat_lf_error_max_before_m": float(e_lf[pre].max()),
        "prediction_error_max_before_m": float(e_p[pre].max()),
    }
    if first is not None:
        t_ex, msg = first
        won = f"({faulty})" in msg
        win = (t >= T_FAULT) & (t <= t_ex + 1e-9)
        after = t > t_ex
        out.update(
            t_exclusion_s=t_ex - T_FAULT,
            excluded_right_one=won,
            drift_at_exclusion_m=(rate * (t_ex - T_FAULT)) if rate else None,
            eta_hat_lf_error_max_to_exclusion_m=float(e_lf[win].max()),
            eta_hat_lf_error_max_after_m=float(e_lf[after].max()),
            eta_hat_lf_error_p99_after_m=float(np.quantile(e_lf[after], 0.99)),
            prediction_error_max_after_m=float(e_p[after].max()),
        )
    return out


def two_reference(data: Path, names=None) -> None:
    """Every two-reference case (or ``names``) into ``data`` / :data:`TWO_REF_FILE`, one JSON
    line each."""
    two_ref_path = Path(data) / TWO_REF_FILE
    two_ref_path.parent.mkdir(parents=True, exist_ok=True)
    for name in names or TWO_REF_CASES:
        r = two_reference_case(name)
        with two_ref_path.open("a") as f:
            f.write(json.dumps(r) + "\n")
        print(json.dumps(r), flush=True)


def two_reference_false_alarms(data: Path, hours: float = 6.0, seed: int = 7) -> None:
    """``fault-reference-2ref`` without the drift-off for ``hours``: every alarm and
    exclusion, the largest GLR statistic is in the events only if it alarms."""
    sc = load_scenario(
        "fault-reference-2ref",
        [
            f"duration={hours * 3600.0}",
            f"seed={seed}",
            "sensors.position.faults=[]",
            "output.interval=2.0",
        ],
    )
    ds = Simulation(sc).run().dataset
    ev = json.loads(ds.attrs["events"])
    bad = [(t, m) for t, m in ev if m.split()[0] in ("alarm", "exclude", "readmit")]
    two_ref_path = Path(data) / TWO_REF_FILE
    r = {
        "case": f"fault-free {hours:g} h, seed {seed}",
        "alarms_exclusions": bad,
        "real_time_factor": float(ds.attrs["real_time_factor"]),
    }
    two_ref_path.parent.mkdir(parents=True, exist_ok=True)
    with two_ref_path.open("a") as f:
        f.write(json.dumps(r) + "\n")
    print(json.dumps(r), flush=True)


def two_reference_plot(data: Path, out: Path) -> None:
    """The 5 cm/s drift-off of ``fault-reference-2ref`` (seed 1) and the drift at exclusion
    of every rate in the two-reference results against the detection bound
    ``(3 h sigma^2 v)^(1/3)``."""
    import matplotlib.pyplot as plt

    from posmoor.supervision.voting import ramp_glr_threshold

    sc = load_scenario(
        "fault-reference-2ref",
        [
            "duration=720",
            "sensors.position.faults=[{kind: drift, start: 600, end: 1e6, "
            "rate: [0.04, 0.03, 0, 0, 0, 0]}]",
        ],
    )
    ds = Simulation(sc).run().dataset
    t, eta = ds.time.values, ds.eta.values
    lf = _low_frequency(t, eta[:, :2])
    ev = json.loads(ds.attrs["events"])
    t_ex = _first(ev, "exclude position-reference")
    k = (t > T_FAULT - 40.0) & (t < T_FAULT + 100.0)

    def err(y, ref):
        return np.hypot(y[:, 0] - ref[:, 0], y[:, 1] - ref[:, 1])

    fig, ax = plt.subplots(2, 1, figsize=(9, 8))
    ax[0].plot(t[k] - T_FAULT, err(ds.y_position_dgnss.values, eta)[k], lw=0.8, label="DGNSS")
    hp = ds.y_hydroacoustic.values
    tv = ds.t_hydroacoustic.values
    ok = np.isfinite(tv) & k
    eta_v = np.c_[np.interp(tv[ok], t, eta[:, 0]), np.interp(tv[ok], t, eta[:, 1])]
    hpr = np.hypot(hp[ok, 0] - eta_v[:, 0], hp[ok, 1] - eta_v[:, 1])
    ax[0].plot(t[ok] - T_FAULT, hpr, ".", ms=3, label="HPR (at its time of validity)")
    ax[0].plot(
        t[k] - T_FAULT, err(ds.eta_hat.values, lf)[k], "k", lw=1.5, label="eta_hat - true LF"
    )
    ax[0].axvline(t_ex - T_FAULT, color="r", lw=1, label="DGNSS excluded")
    ax[0].axhline(1.0, color="k", ls="--", lw=1)
    ax[0].set(
        xlabel="time from the drift-off [s]",
        ylabel="horizontal error [m]",
        title="fault-reference-2ref: 5 cm/s DGNSS drift-off, DGNSS + HPR only",
        ylim=(0.0, 3.0),
    )
    ax[0].legend(fontsize=7, loc="upper left")
    rows = read_rows(data, TWO_REF_FILE)
    h = ramp_glr_threshold(60.0, 1.0, 3.15e8)
    v = np.linspace(0.015, 0.11, 50)
    ax[1].plot(100 * v, (3.0 * h * 0.11 * v) ** (1.0 / 3.0), "k-", lw=1, label="bound")
    seen = set()
    for r in rows:
        if r.get("rate_m_s") and r.get("excluded_right_one"):
            lab = "HPR drifts" if r["faulty"] == "hpr" else "DGNSS drifts"
            ax[1].plot(
                100 * r["rate_m_s"],
                r["drift_at_exclusion_m"],
                "s" if r["faulty"] == "hpr" else "o",
                color="C1" if r["faulty"] == "hpr" else "C0",
                ms=6,
                label=None if lab in seen else lab,
            )
            seen.add(lab)
    ax[1].axhline(1.0, color="k", ls="--", lw=1)
    ax[1].set(
        xlabel="drift-off rate [cm/s]",
        ylabel="drift at exclusion [m]",
        title="drift at a right exclusion against the bound (3 h sigma_d^2 v)^(1/3), "
        "h = 47.3, sigma_d = 0.33 m",
        ylim=(0.0, 2.0),
    )
    ax[1].legend(fontsize=7)
    fig.tight_layout()
    out.mkdir(parents=True, exist_ok=True)
    fig.savefig(out / "two-reference.png", dpi=110)
    print(f"wrote {out / 'two-reference.png'}; exclusion at {t_ex - T_FAULT:.1f} s")


#: The gyrocompass results file in the data folder.
GYRO_FILE = "gyrocompass.jsonl"
#: The rate-aided heading of the two-compass cases and of the false-alarm runs.
AIDED = "detection.heading_voting.rate_aided={time_constant: 600.0, noise_std: 0.005}"
DEG_MIN = np.radians(1.0) / 60.0  # [rad/s] per deg/min


def _gyro_fault(unit: int, kind: str, value: float | None = None) -> str:
    extra = ""
    if kind == "drift":
        extra = f", rate: [0, 0, 0, 0, 0, {value:.6g}]"
    elif kind == "jump":
        extra = f", offset: [0, 0, 0, 0, 0, {value:.6g}]"
    return (
        f"sensors.gyrocompasses.faults=[{{unit: {unit}, kind: {kind}, start: {T_FAULT}, "
        f"end: 1e6{extra}}}]"
    )


#: name -> (overrides, the faulty unit's label, drift rate [rad/s] or None)
GYRO_CASES: dict[str, tuple[list[str], str, float | None]] = {}
for _r in (0.1, 0.25, 0.5, 1.0, 2.0, 5.0):
    for _seed in (1, 2):
        GYRO_CASES[f"3 compasses, unit 1 drifts {_r:g} deg/min, seed {_seed}"] = (
            [f"seed={_seed}", _gyro_fault(1, "drift", _r * DEG_MIN)],
            "gyrocompass-1",
            _r * DEG_MIN,
        )
for _r in (0.25, 0.5, 1.0):
    for _unit in (1, 2):
        GYRO_CASES[f"2 compasses + rate aid, unit {_unit} drifts {_r:g} deg/min, seed 1"] = (
            ["sensors.gyrocompasses.count=2", AIDED, _gyro_fault(_unit, "drift", _r * DEG_MIN)],
            f"gyrocompass-{_unit}",
            _r * DEG_MIN,
        )
GYRO_CASES["3 compasses, unit 2 freezes, seed 1"] = (
    [_gyro_fault(2, "freeze")],
    "gyrocompass-2",
    None,
)
GYRO_CASES["3 compasses, unit 3 jumps 0.5 deg, seed 1"] = (
    [_gyro_fault(3, "jump", np.radians(0.5))],
    "gyrocompass-3",
    None,
)
GYRO_CASES["2 compasses + rate aid, unit 1 freezes, seed 1"] = (
    ["sensors.gyrocompasses.count=2", AIDED, _gyro_fault(1, "freeze")],
    "gyrocompass-1",
    None,
)


def gyro_case(name: str, duration: float = 1320.0) -> dict:
    """One ``fault-gyro`` case: exclusions, the faulty unit's error at its exclusion, and the
    largest errors of the voted heading (``y_position`` yaw) and of the observer's predicted
    heading (``eta_hat + eta_wf_hat``) against the true heading."""
    ov, faulty, rate = GYRO_CASES[name]
    sc = load_scenario("fault-gyro", [f"duration={duration}", *ov])
    ds = Simulation(sc).run().dataset
    ev = json.loads(ds.attrs["events"])
    t, eta = ds.time.values, ds.eta.values[:, 5]
    e_v = np.degrees(np.abs(ds.y_position.values[:, 5] - eta))
    e_o = np.degrees(np.abs(ds.eta_hat.values[:, 5] + ds.eta_wf_hat.values[:, 5] - eta))
    excl = [(tt, m) for tt, m in ev if m.startswith("exclude")]
    first = next(((tt, m) for tt, m in excl if tt >= T_FAULT), None)
    pre = (t > 100.0) & (t < T_FAULT)
    out: dict = {
        "case": name,
        "faulty": faulty,
        "rate_deg_min": rate / DEG_MIN if rate else None,
        "exclusions": excl,
        "false_before_fault": len([1 for tt, _ in excl if tt < T_FAULT]),
        "voted_heading_error_max_before_deg": float(e_v[pre].max()),
        "observer_heading_error_max_before_deg": float(e_o[pre].max()),
        "real_time_factor": float(ds.attrs["real_time_factor"]),
    }
    if first is not None:
        t_ex, msg = first
        after = t > t_ex + 1e-9
        win = (t >= T_FAULT) & ~after
        out.update(
            t_exclusion_s=t_ex - T_FAULT,
            excluded_right_one=f"({faulty})" in msg,
            unit_error_at_exclusion_deg=float(np.degrees(rate * (t_ex - T_FAULT)))
            if rate
            else None,
            voted_heading_error_max_to_exclusion_deg=float(e_v[win].max()),
            voted_heading_error_max_after_deg=float(e_v[after].max()),
            observer_heading_error_max_after_deg=float(e_o[after].max()),
        )
    return out


def _append(path: Path, rec: dict) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    with path.open("a") as f:
        f.write(json.dumps(rec) + "\n")
    print(json.dumps(rec), flush=True)


def gyro(data: Path, names=None) -> None:
    """Every gyrocompass case (or ``names``) into ``data`` / :data:`GYRO_FILE`, one JSON line
    each."""
    for name in names or GYRO_CASES:
        _append(Path(data) / GYRO_FILE, gyro_case(name))


def gyro_false_alarms(data: Path, hours: float = 6.0) -> None:
    """``fault-gyro`` without the drift, three compasses and the rate-aided heading, for
    ``len(FAULT_FREE) x hours`` (the seeds and storm of :data:`FAULT_FREE`): every exclusion
    and readmission, and the largest slow disagreement of a unit with the median of the other
    two in units of the CUSUM's reference value ``k sigma_pair`` (below 1: the CUSUM drains)."""
    for seed, extra in FAULT_FREE:
        ov = [
            f"duration={hours * 3600.0}",
            f"seed={seed}",
            "sensors.gyrocompasses.faults=[]",
            AIDED,
            "output.interval=2.0",
            *extra,
        ]
        sc = load_scenario("fault-gyro", ov)
        ds = Simulation(sc).run().dataset
        ev = json.loads(ds.attrs["events"])
        bad = [(t, m) for t, m in ev if m.split()[0] in ("alarm", "exclude", "readmit")]
        psi = ds.y_gyrocompass.values
        hv = sc.detection.heading_voting
        k_sigma = 0.5 * hv.drift.shift * np.sqrt(2.0) * hv.noise_std
        worst = 0.0
        for i in range(3):
            others = np.delete(psi, i, axis=1).mean(axis=1)
            # the slow part: a 60 s moving mean of the innovation (the noise averages out)
            d = np.convolve(psi[:, i] - others, np.ones(30) / 30.0, mode="valid")
            worst = max(worst, float(np.abs(d).max() / k_sigma))
        _append(
            Path(data) / GYRO_FILE,
            {
                "case": f"fault-free {hours:g} h, seed {seed}"
                + (", storm Hs 9.5 m" if extra else ", thesis sea"),
                "alarms_exclusions": bad,
                "slow_disagreement_max_over_k_sigma": worst,
                "voted_heading_error_max_deg": float(
                    np.degrees(np.abs(ds.y_position.values[:, 5] - ds.eta.values[:, 5]).max())
                ),
                "real_time_factor": float(ds.attrs["real_time_factor"]),
            },
        )


#: name -> overrides of ``fault-reference-3ref`` (onset 600 s)
THREE_REF_CASES = {
    f"dgnss 1 drift {100 * r:g} cm/s north (along the sea), seed {s}": [
        f"seed={s}",
        "sensors.position.faults=[{kind: drift, start: 600, end: 1e6, rate: "
        f"[{r:.4g}, 0, 0, 0, 0, 0]}}]",
    ]
    for r, s in ((0.05, 1), (0.05, 2), (0.05, 3), (0.02, 1), (0.10, 1))
}


def three_reference(data: Path, duration: float = 1320.0) -> None:
    """``fault-reference-3ref`` along-sea drift-offs (two DGNSS + HPR, median voting) into
    ``data`` / :data:`TWO_REF_FILE`, then the two-reference along-sea bound from the motion's
    kink spread the two-reference runs learnt (their alarm events)."""
    for name, ov in THREE_REF_CASES.items():
        rate = float(ov[1].split("rate: [")[1].split(",")[0])
        sc = load_scenario("fault-reference-3ref", [f"duration={duration}", *ov])
        ds = Simulation(sc).run().dataset
        ev = json.loads(ds.attrs["events"])
        t, eta = ds.time.values, ds.eta.values
        lf = _low_frequency(t, eta[:, :2])
        eh = ds.eta_hat.values
        e_lf = np.hypot(eh[:, 0] - lf[:, 0], eh[:, 1] - lf[:, 1])
        y = ds.y_position.values
        e_fix = np.hypot(y[:, 0] - eta[:, 0], y[:, 1] - eta[:, 1])
        excl = [(tt, m) for tt, m in ev if m.startswith("exclude")]
        first = next(((tt, m) for tt, m in excl if tt >= T_FAULT), None)
        rec: dict = {
            "case": "fault-reference-3ref: " + name,
            "faulty": "dgnss-1",
            "rate_m_s": rate,
            "exclusions": excl,
            "false_before_fault": len([1 for tt, _ in excl if tt < T_FAULT]),
        }
        if first is not None:
            t_ex, msg = first
            win = (t >= T_FAULT) & (t <= t_ex + 1e-9)
            ok = t > 1.0
            rec.update(
                t_exclusion_s=t_ex - T_FAULT,
                excluded_right_one="(dgnss-1)" in msg,
                drift_at_exclusion_m=rate * (t_ex - T_FAULT),
                eta_hat_lf_error_max_to_exclusion_m=float(e_lf[win].max()),
                eta_hat_lf_error_max_after_m=float(e_lf[t > t_ex].max()),
                voted_fix_error_max_m=float(e_fix[ok].max()),
            )
        _append(Path(data) / TWO_REF_FILE, rec)
    _append(Path(data) / TWO_REF_FILE, along_sea_bound(data))


def along_sea_bound(data: Path) -> dict:
    """Why a drift along the sea cannot be isolated with two references at the design
    false-alarm rate: the isolation needs the drift's velocity step s to stand out of the
    true motion's own kink (std m, learnt per axis), ``L ~ s^2 / m^2 >= margin`` gives
    ``s >= sqrt(margin) m``; the detection needs ``D = (3 h sigma_d^2 s)^(1/3) <= 1 m``, i.e.
    ``s <= 1 / (3 h sigma_d^2)``. Both at once need ``sqrt(margin) m <= 1 / (3 h sigma_d^2)``.
    ``m`` comes from the two-reference runs' learnt spreads (their alarm / exclusion events)."""
    from posmoor.supervision.voting import ramp_glr_threshold

    rows = read_rows(data, TWO_REF_FILE)
    m_n: list[float] = []
    for r in rows:
        for _, msg in r.get("alarms", []) + r.get("exclusions", []):
            if "motion_kink_std_north = " in msg:
                m_n.append(float(msg.split("motion_kink_std_north = ")[1].split(",")[0]))
    h = ramp_glr_threshold(60.0, 1.0, 3.15e8)
    sigma_d = float(np.hypot(0.1, 0.3))
    margin = 9.0
    s_detect = 1.0 / (3.0 * h * sigma_d**2)  # [m/s] fastest drift detected before 1 m
    m = float(np.min(m_n)) if m_n else float("nan")
    s_isolate = float(np.sqrt(margin) * m)  # [m/s] slowest drift isolated along the sea
    return {
        "case": "two-reference along-sea bound",
        "glr_threshold": h,
        "sigma_d_m": sigma_d,
        "fastest_drift_detected_before_1m_m_s": s_detect,
        "motion_kink_std_north_m_s_min_max": [m, float(np.max(m_n)) if m_n else None],
        "isolation_margin": margin,
        "slowest_drift_isolated_along_sea_m_s": s_isolate,
        "drift_at_detection_of_that_m": float((3.0 * h * sigma_d**2 * s_isolate) ** (1 / 3)),
        "within_1m_possible": bool(s_isolate <= s_detect),
    }


def gyro_plot(data: Path, out: Path) -> None:
    """``fault-gyro`` (unit 1 drifts 0.5 deg/min) around the exclusion, the two-compass case
    with the rate-aided heading, and the unit error at exclusion against the drift rate from
    the gyrocompass results."""
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(3, 1, figsize=(9, 11))
    for row, ov, title in (
        (0, [], "fault-gyro: three compasses, median vote; unit 1 drifts 0.5 deg/min"),
        (
            1,
            ["sensors.gyrocompasses.count=2", AIDED],
            "two compasses + the rate-aided heading; unit 1 drifts 0.5 deg/min",
        ),
    ):
        sc = load_scenario(
            "fault-gyro", ["duration=780", _gyro_fault(1, "drift", 0.5 * DEG_MIN), *ov]
        )
        ds = Simulation(sc).run().dataset
        t, eta = ds.time.values, ds.eta.values[:, 5]
        k = (t > T_FAULT - 30.0) & (t < T_FAULT + 150.0)
        psi = ds.y_gyrocompass.values
        for i in range(psi.shape[1]):
            ax[row].plot(
                t[k] - T_FAULT, np.degrees(psi[k, i] - eta[k]), lw=0.8, label=f"compass {i + 1}"
            )
        if row == 1:
            a = ds.heading_rate_aided.values
            ax[row].plot(
                t[k] - T_FAULT, np.degrees(a[k] - eta[k]), lw=1.0, label="rate-aided heading"
            )
        ax[row].plot(
            t[k] - T_FAULT,
            np.degrees(ds.y_position.values[k, 5] - eta[k]),
            "k",
            lw=1.5,
            label="voted heading",
        )
        ev = json.loads(ds.attrs["events"])
        t_ex = _first(ev, "exclude gyrocompass")
        ax[row].axvline(t_ex - T_FAULT, color="r", lw=1, label="unit 1 excluded")
        ax[row].axhline(0.5, color="k", ls="--", lw=1)
        ax[row].set(
            xlabel="time from the drift onset [s]",
            ylabel="heading error [deg]",
            title=title,
            ylim=(-0.15, 0.6),
        )
        ax[row].legend(fontsize=7, ncol=3, loc="upper left")
    rows = read_rows(data, GYRO_FILE)
    seen = set()
    for r in rows:
        if r.get("rate_deg_min") and r.get("excluded_right_one"):
            two = r["case"].startswith("2 compasses")
            lab = "2 compasses + rate aid" if two else "3 compasses"
            ax[2].plot(
                r["rate_deg_min"],
                r["unit_error_at_exclusion_deg"],
                "s" if two else "o",
                color="C1" if two else "C0",
                label=None if lab in seen else lab,
            )
            seen.add(lab)
    ax[2].axhline(0.5, color="k", ls="--", lw=1)
    ax[2].set(
        xscale="log",
        xlabel="drift rate of the faulty unit [deg/min]",
        ylabel="its heading error at exclusion [deg]",
        title="error of the drifting unit when it is excluded",
    )
    ax[2].legend(fontsize=7)
    fig.tight_layout()
    out.mkdir(parents=True, exist_ok=True)
    fig.savefig(out / "fault-gyro.png", dpi=110)
    print(f"wrote {out / 'fault-gyro.png'}")


def thruster_reference_plot(out: Path) -> None:
    """``fault-thruster`` and ``fault-reference`` (1 hour each): the thruster monitor's statistic
    around the trip, each reference's error and the voted fix around the drift-off, and the
    references' weights, into ``out`` / ``fdi-refs.png``."""
    import matplotlib.pyplot as plt

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)

    sc_t = load_scenario("fault-thruster")
    th = Simulation(sc_t).run().dataset
    sc_r = load_scenario("fault-reference")
    rf = Simulation(sc_r).run().dataset

    fig, ax = plt.subplots(3, 1, figsize=(9, 10))
    # 1: thruster monitor statistic around the trip
    t = th.time.values
    t_fail = sc_t.thrusters.failures[0].time
    k = (t > t_fail - 60.0) & (t < t_fail + 60.0)
    e = th.thruster_speed_error.values
    for i in range(e.shape[1]):
        ax[0].plot(t[k] - t_fail, e[k, i], lw=1.5 if i == 0 else 0.8, label=f"thruster {i + 1}")
    tol = sc_t.detection.thruster_monitor.speed_tolerance
    ax[0].axhline(tol, color="k", ls="--", lw=1, label="tolerance")
    ev = json.loads(th.attrs["events"])
    ax[0].axvline(_first(ev, "alarm thruster") - t_fail, color="r", lw=1, label="alarm")
    ax[0].set(
        xlabel="time from the trip of thruster 1 [s]",
        ylabel="|n - n_expected| / n_rated [-]",
        title="fault-thruster: shaft-speed mismatch (thruster 1 trips, then is removed)",
    )
    ax[0].legend(ncol=5, fontsize=7)
    # 2: reference errors against the truth, and the voted fix
    t = rf.time.values
    eta = rf.eta.values
    t0 = sc_r.sensors.position.faults[0].start
    k = (t > t0 - 60.0) & (t < t0 + 120.0)

    def err(y):
        return np.hypot(y[:, 0] - eta[:, 0], y[:, 1] - eta[:, 1])

    ax[1].plot(t[k] - t0, err(rf.y_position_dgnss.values)[k], label="DGNSS 1 (drifts off)")
    ax[1].plot(t[k] - t0, err(rf.y_position_dgnss_2.values)[k], label="DGNSS 2")
    hp = rf.y_hydroacoustic.values
    tv = rf.t_hydroacoustic.values
    ok = np.isfinite(tv) & k
    eta_v = np.c_[np.interp(tv[ok], t, eta[:, 0]), np.interp(tv[ok], t, eta[:, 1])]
    hpr_err = np.hypot(hp[ok, 0] - eta_v[:, 0], hp[ok, 1] - eta_v[:, 1])
    ax[1].plot(t[ok] - t0, hpr_err, ".", ms=3, label="HPR (at its time of validity)")
    ax[1].plot(t[k] - t0, err(rf.y_position.values)[k], "k", lw=1.5, label="voted fix")
    ev = json.loads(rf.attrs["events"])
    t_ex = _first(ev, "exclude position-reference")
    ax[1].axvline(t_ex - t0, color="r", lw=1, label="DGNSS 1 excluded")
    ax[1].axhline(1.0, color="k", ls="--", lw=1)
    ax[1].set(
        xlabel="time from the drift-off [s]",
        ylabel="horizontal error [m]",
        title="fault-reference: error of each reference and of the fix the observer reads",
        ylim=(0.0, 2.5),
    )
    ax[1].legend(fontsize=7)
    # 3: weights
    w = rf.reference_weights.values
    for i, name in enumerate(r.name for r in sc_r.detection.voting.references):
        ax[2].step(t[k] - t0, w[k, i], where="post", label=name)
    ax[2].set(xlabel="time from the drift-off [s]", ylabel="weight in the voted fix [-]")
    ax[2].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(out / "fdi-refs.png", dpi=110)
    print(f"wrote {out / 'fdi-refs.png'}; thruster alarm, reference exclusion at", t_ex)


#: The rate-gyro results file (``posmoor.studies.rate_gyro``) in the data folder.
RATE_GYRO_FILE = "rate_gyro.jsonl"

#: Parts of the study (:func:`run_parts`) -> what each reruns (data folder, figure folder).
PARTS = {
    "faults": lambda data, fig: thruster_reference_plot(fig),
    "false-alarms": lambda data, fig: false_alarms(),
    "two-ref": lambda data, fig: two_reference(data),
    "two-ref-false-alarms": lambda data, fig: two_reference_false_alarms(data),
    "two-ref-plot": lambda data, fig: two_reference_plot(data, fig),
    "gyro": lambda data, fig: gyro(data),
    "gyro-false-alarms": lambda data, fig: gyro_false_alarms(data),
    "three-ref": lambda data, fig: three_reference(data),
    "gyro-plot": lambda data, fig: gyro_plot(data, fig),
}


def run_parts(parts: Iterable[str], data: str | Path, figures: str | Path) -> None:
    """Rerun the named parts of :data:`PARTS` in order (none: render from the committed
    results). The result parts append to the files in ``data``; the plots write into
    ``figures``.

    Raises
    ------
    ValueError
        A part that is not one of :data:`PARTS`, before anything runs.
    """
    parts = list(parts)
    unknown = [p for p in parts if p not in PARTS]
    if unknown:
        raise ValueError(f"RUN = {unknown}: unknown part; allowed: {', '.join(PARTS)}")
    for p in parts:
        PARTS[p](Path(data), Path(figures))


def read_rows(data: str | Path, name: str) -> list[dict]:
    """The JSON lines of one results file of the data folder (a missing file: none)."""
    path = Path(data) / name
    if not path.exists():
        return []
    return [json.loads(x) for x in path.read_text().splitlines() if x.strip()]


def _f(x, fmt: str = ".2f") -> str:
    return "-" if x is None else format(x, fmt)


def _table(head: list[str], rows: list[list[str]]) -> str:
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    lines += ["| " + " | ".join(r) + " |" for r in rows]
    return "\n".join(lines)


def _fault_free(r: dict) -> bool:
    return str(r.get("case", "")).startswith("fault-free")


def two_reference_table(rows: list[dict]) -> str:
    """The two-reference fault cases (``fault-reference-2ref``): exclusion or alarm, the
    drift then, the estimate's error up to the exclusion."""
    out = []
    for r in rows:
        if _fault_free(r) or r["case"].startswith(("fault-reference-3ref", "two-reference")):
            continue
        alarm = r["alarms"][0][0] - 600.0 if r["alarms"] else None
        out.append(
            [
                r["case"],
                _f(r.get("t_exclusion_s"), ".1f"),
                {True: "yes", False: "NO", None: "-"}[r.get("excluded_right_one")],
                _f(r.get("drift_at_exclusion_m")),
                _f(alarm, ".1f"),
                _f(r.get("eta_hat_lf_error_max_to_exclusion_m")),
                str(r["false_before_fault"]),
            ]
        )
    head = [
        "case",
        "exclusion [s after onset]",
        "right one",
        "drift then [m]",
        "first alarm [s after onset]",
        "eta_hat LF error to exclusion, max [m]",
        "events before onset",
    ]
    return _table(head, out)


def three_reference_table(rows: list[dict]) -> str:
    """The along-sea drift-offs with three references (``fault-reference-3ref``)."""
    out = [
        [
            r["case"].removeprefix("fault-reference-3ref: "),
            _f(r.get("t_exclusion_s"), ".1f"),
            {True: "yes", False: "NO", None: "-"}[r.get("excluded_right_one")],
            _f(r.get("drift_at_exclusion_m")),
            _f(r.get("eta_hat_lf_error_max_to_exclusion_m")),
            _f(r.get("voted_fix_error_max_m")),
        ]
        for r in rows
        if r["case"].startswith("fault-reference-3ref")
    ]
    head = [
        "case",
        "exclusion [s after onset]",
        "right one",
        "drift then [m]",
        "eta_hat LF error to exclusion, max [m]",
        "voted fix error, max [m]",
    ]
    return _table(head, out)


def along_sea_row(rows: list[dict]) -> dict:
    """The two-reference along-sea bound (:func:`along_sea_bound`) as recorded (the last)."""
    found = [r for r in rows if r["case"] == "two-reference along-sea bound"]
    if not found:
        raise ValueError("no 'two-reference along-sea bound' row in the results")
    return found[-1]


def false_alarm_table(rows: list[dict]) -> str:
    """The fault-free runs of a results file: alarms/exclusions and the real-time factor."""
    out = []
    for r in rows:
        if not _fault_free(r):
            continue
        extra = r.get("slow_disagreement_max_over_k_sigma")
        out.append(
            [
                r["case"],
                str(len(r["alarms_exclusions"])),
                _f(extra),
                _f(r.get("real_time_factor"), ".0f"),
            ]
        )
    head = ["run", "alarms and exclusions", "slow disagreement / k sigma, max", "real time [x]"]
    return _table(head, out)


def gyro_table(rows: list[dict]) -> str:
    """The gyrocompass fault cases (``fault-gyro``)."""
    out = [
        [
            r["case"],
            _f(r.get("t_exclusion_s"), ".1f"),
            {True: "yes", False: "NO", None: "-"}[r.get("excluded_right_one")],
            _f(r.get("unit_error_at_exclusion_deg")),
            _f(r.get("voted_heading_error_max_to_exclusion_deg"), ".3f"),
            _f(r.get("voted_heading_error_max_after_deg"), ".3f"),
            _f(r.get("observer_heading_error_max_after_deg"), ".3f"),
        ]
        for r in rows
        if not _fault_free(r)
    ]
    head = [
        "case",
        "exclusion [s after onset]",
        "right one",
        "unit's error then [deg]",
        "voted heading error to it, max [deg]",
        "voted heading error after, max [deg]",
        "observer heading error after, max [deg]",
    ]
    return _table(head, out)


def right_exclusions(rows: list[dict]) -> tuple[int, int]:
    """(faults whose first exclusion after the onset is the faulty unit, fault cases)."""
    cases = [r for r in rows if not _fault_free(r) and "excluded_right_one" in r]
    cases += [r for r in rows if not _fault_free(r) and "isolated" in r]
    right = sum(bool(r.get("excluded_right_one", r.get("isolated"))) for r in cases)
    return right, len(cases)


def rate_gyro_tables(rows: list[dict]) -> dict[str, str]:
    """The rate-gyro study's tables (``posmoor.studies.rate_gyro``): ``closed-loop``
    (recovery against none), ``delay`` (replayed faults), ``false-alarms`` (replayed) and
    ``false-alarms-closed-loop``."""
    cl = [
        [
            r["case"],
            _f(r["roll_std_deg"], ".4f"),
            _f(r["pitch_std_deg"], ".3f"),
            _f(r["roll_max_deg"], ".3f"),
            _f(r["roll_rate_error_rms"], ".2e"),
            _f(r["tau_rpd_sway_rms_kN"], ".0f"),
            _f(r["offset_max_m"]),
        ]
        for r in rows
        if r["study"] == "closed-loop"
    ]
    dl = [
        [
            r["fault"],
            str(r["unit"]),
            str(r["seed"]),
            "yes" if r["isolated"] else "NO",
            _f(r["delay_s"], ".1f"),
        ]
        for r in rows
        if r["study"] == "delay"
    ]
    fa = [
        [
            str(r["seed"]),
            _f(r["hours"], ".0f"),
            str(len(r["events"])),
            _f(r["cusum_max_over_threshold"]),
        ]
        for r in rows
        if r["study"] == "false-alarms"
    ]
    fcl = [
        [
            str(r["seed"]),
            r["sea"],
            _f(r["hours"], ".0f"),
            str(len(r["events"])),
            _f(r["cusum_max_over_threshold_sampled"]),
        ]
        for r in rows
        if r["study"] == "false-alarms-closed-loop"
    ]
    return {
        "false-alarms-closed-loop": _table(
            ["seed", "sea", "hours", "events", "largest CUSUM / threshold (2 s samples)"], fcl
        ),
        "closed-loop": _table(
            [
                "run",
                "roll std [deg]",
                "pitch std [deg]",
                "max roll [deg]",
                "roll-rate error read, RMS [rad/s]",
                "RPD sway force, RMS [kN]",
                "max offset [m]",
            ],
            cl,
        ),
        "delay": _table(["fault", "unit", "seed", "right unit excluded", "delay [s]"], dl),
        "false-alarms": _table(["seed", "hours", "events", "largest CUSUM / threshold"], fa),
    }
