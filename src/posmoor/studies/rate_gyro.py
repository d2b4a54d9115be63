"""Rate-gyro (p, q, r) faults detected, isolated and recovered (issue 13): the built-in
``fault-rate-gyro`` (three units voted before the roll-pitch damping, which reads the gyros).

Results in ``studies/out/rate_gyro.jsonl``, shown on the FDI study page (notebook
``studies/fdi-refs-study.md``, :func:`posmoor.studies.fdi_refs.rate_gyro_tables`). Run from
the repository root, ``python -m posmoor.studies.rate_gyro [--out DIR]`` with one or more of:

``--closed-loop``
    ``fault-rate-gyro`` (30 min, seed 1) fault-free, and with unit 1's roll-rate drift and a
    freeze of unit 1, each with and without recovery (``recovery: false`` feeds unit 1 to the
    consumers anyway): roll and pitch std, the rate error the damping reads, the damping's sway
    force, the offset; one JSON line per run into ``studies/out/rate_gyro.jsonl``, and the
    fault-free run's true motion into ``DIR/motion.npz`` for the two replays below.
``--delays``
    Detection delays of 12 faults (bias jumps, drifts, a freeze and a dropout on units 1-3,
    seeds 1-3), replayed on the fault-free motion
    (:func:`posmoor.supervision.rate_gyros.replay`: the sensors and the voter alone, which the
    closed loop reproduces to the bit, a test holds it).
``--false-alarms``
    4 x 6 fault-free hours (seeds 11-14) replayed on the same motion, looped.
``--false-alarms-closed-loop``
    4 x 6 fault-free hours in closed loop (seeds 11-14, the last in an Hs 9.5 m storm).
``--plot``
    ``docs/figures/supervision/rate-gyro.png`` from the ``--closed-loop`` runs' DIR.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np

from posmoor.scenario.loader import load_scenario
from posmoor.simulation.engine import Simulation
from posmoor.supervision.rate_gyros import replay

OUT = Path("studies/out/rate_gyro.jsonl")
T0 = 600.0  # fault onset [s] (the scenario's)
NO_FAULT = "sensors.gyro.faults=[]"
FREEZE = f"sensors.gyro.faults=[{{unit: 1, kind: freeze, start: {T0}, end: 1800.0}}]"

#: The replayed faults: (label, unit, seed, fault window as YAML flow mapping).
FAULTS = (
    ("jump p 2e-3", 1, 1, "kind: jump, offset: [0, 0, 0, 2.0e-3, 0, 0]"),
    ("jump q 1e-3", 2, 2, "kind: jump, offset: [0, 0, 0, 0, 1.0e-3, 0]"),
    ("jump r 5e-4", 3, 3, "kind: jump, offset: [0, 0, 0, 0, 0, 5.0e-4]"),
    ("jump p 3e-4", 2, 1, "kind: jump, offset: [0, 0, 0, 3.0e-4, 0, 0]"),
    ("drift p 2e-5/s", 1, 1, "kind: drift, rate: [0, 0, 0, 2.0e-5, 0, 0]"),
    ("drift p 2e-5/s", 1, 2, "kind: drift, rate: [0, 0, 0, 2.0e-5, 0, 0]"),
    ("drift p 2e-5/s", 1, 3, "kind: drift, rate: [0, 0, 0, 2.0e-5, 0, 0]"),
    ("drift q 5e-6/s", 2, 1, "kind: drift, rate: [0, 0, 0, 0, 5.0e-6, 0]"),
    ("drift r 1e-6/s", 3, 2, "kind: drift, rate: [0, 0, 0, 0, 0, 1.0e-6]"),
    ("drift q -1e-5/s", 3, 3, "kind: drift, rate: [0, 0, 0, 0, -1.0e-5, 0]"),
    ("freeze", 2, 1, "kind: freeze"),
    ("dropout", 3, 2, "kind: dropout"),
)


def _events(ds) -> list:
    return json.loads(ds.attrs["events"])


def _run(overrides: list[str]):
    sc = load_scenario("fault-rate-gyro", ["output.interval=0.2", *overrides])
    t0 = time.perf_counter()
    ds = Simulation(sc).run().dataset
    return ds, time.perf_counter() - t0


def _metrics(ds, label: str, wall: float) -> dict:
    t = ds.time.values
    w = t >= T0
    eta, nu = ds.eta.values, ds.nu.values
    rate_err = ds.y_gyro.values[:, 3:5] - nu[:, 3:5]  # what the damping reads, minus truth
    excl = [(tt, m) for tt, m in _events(ds) if m.startswith("exclude")]
    off = ds.offset.values if "offset" in ds else np.full(t.size, np.nan)
    return {
        "case": label,
        "roll_std_deg": float(np.degrees(eta[w, 3].std())),
        "pitch_std_deg": float(np.degrees(eta[w, 4].std())),
        "roll_max_deg": float(np.degrees(np.abs(eta[w, 3]).max())),
        "roll_rate_error_rms": float(np.sqrt(np.nanmean(rate_err[w, 0] ** 2))),
        "pitch_rate_error_rms": float(np.sqrt(np.nanmean(rate_err[w, 1] ** 2))),
        "tau_rpd_sway_rms_kN": float(np.sqrt(np.mean(ds.tau_rpd.values[w, 1] ** 2)) / 1e3),
        "offset_max_m": float(np.nanmax(off[w])),
        "exclusions": excl,
        "wall_s": wall,
    }


def closed_loop(out: Path) -> None:
    """The five closed-loop runs (see the module docstring)."""
    out.mkdir(parents=True, exist_ok=True)
    cases = (
        ("fault-free", [NO_FAULT]),
        ("roll-rate drift, recovery", []),
        ("roll-rate drift, no recovery", ["detection.rate_gyro_voting.recovery=false"]),
        ("unit 1 freeze, recovery", [FREEZE]),
        ("unit 1 freeze, no recovery", [FREEZE, "detection.rate_gyro_voting.recovery=false"]),
    )
    OUT.parent.mkdir(parents=True, exist_ok=True)
    for label, ov in cases:
        ds, wall = _run(ov)
        if label == "fault-free":
            np.savez(out / "motion.npz", t=ds.time.values, nu=ds.nu.values)
        keep = ["eta", "nu", "y_gyro", "y_gyro_units", "rate_gyro_cusum", "tau_rpd"]
        ds[keep].to_netcdf(out / f"{label.replace(' ', '_').replace(',', '')}.nc")
        m = _metrics(ds, label, wall)
        print(json.dumps(m))
        with OUT.open("a") as f:
            f.write(json.dumps({"study": "closed-loop", **m}) + "\n")


def _motion(out: Path) -> tuple[np.ndarray, np.ndarray]:
    z = np.load(out / "motion.npz")
    return z["t"], z["nu"]


def delays(out: Path) -> None:
    """Detection delay and isolated unit of each fault of FAULTS (replayed)."""
    t, nu = _motion(out)
    base = load_scenario("fault-rate-gyro")
    rv = base.detection.rate_gyro_voting
    print("| fault | unit | seed | excluded | delay [s] | statistic |")
    print("|---|---|---|---|---|---|")
    for label, unit, seed, spec in FAULTS:
        sc = load_scenario(
            "fault-rate-gyro",
            [f"sensors.gyro.faults=[{{unit: {unit}, start: {T0}, end: 1800.0, {spec}}}]"],
        )
        r = replay(sc.sensors.gyro, rv, t, nu, seed)
        excl = [(tt, m) for tt, m in r["events"] if m.startswith("exclude")]
        first = excl[0] if excl else (np.nan, "none")
        hit = f"reference {unit} (rate-gyro-{unit})" in first[1]
        row = {
            "study": "delay",
            "fault": label,
            "unit": unit,
            "seed": seed,
            "excluded": [m for _, m in excl],
            "isolated": bool(hit and len(excl) == 1),
            "delay_s": float(first[0] - T0),
            "false_before_onset": sum(1 for tt, _ in excl if tt < T0),
        }
        print(f"| {label} | {unit} | {seed} | {hit} | {row['delay_s']:.1f} | {first[1][-60:]} |")
        with OUT.open("a") as f:
            f.write(json.dumps(row) + "\n")


def false_alarms(out: Path, hours: float = 6.0, seeds=(11, 12, 13, 14)) -> None:
    """Fault-free replays: every event and the largest CUSUM over its threshold."""
    t1, nu1 = _motion(out)
    h = float(t1[1] - t1[0])
    m = int(round(hours * 3600.0 / h))
    reps = -(-m // (t1.size - 1))
    nu = np.concatenate([nu1[:-1]] * reps)[:m]
    t = np.arange(m) * h
    sc = load_scenario("fault-rate-gyro", [NO_FAULT])
    for seed in seeds:
        w0 = time.perf_counter()
        r = replay(sc.sensors.gyro, sc.detection.rate_gyro_voting, t, nu, seed)
        row = {
            "study": "false-alarms",
            "seed": seed,
            "hours": hours,
            "events": r["events"],
            "cusum_max_over_threshold": float(r["cusum"].max()),
            "wall_s": time.perf_counter() - w0,
        }
        print(json.dumps(row))
        with OUT.open("a") as f:
            f.write(json.dumps(row) + "\n")


#: Closed-loop fault-free runs: (seed, extra overrides), 6 hours each (the last in a storm).
CLOSED_LOOP_FREE = (
    (11, []),
    (12, []),
    (13, []),
    (14, ["waves.hs=9.5", "waves.tp=13.5", "wind.speed=25", "current.speed=0.8"]),
)


def false_alarms_closed_loop(hours: float = 6.0) -> None:
    """``fault-rate-gyro`` without its fault, closed loop, for 4 x ``hours``: every event of
    the vote and the largest CUSUM over its threshold."""
    for seed, extra in CLOSED_LOOP_FREE:
        ov = [f"duration={hours * 3600.0}", f"seed={seed}", NO_FAULT, *extra]
        sc = load_scenario("fault-rate-gyro", [*ov, "output.interval=2.0"])
        w0 = time.perf_counter()
        ds = Simulation(sc).run().dataset
        ev = [(t, m) for t, m in _events(ds) if "rate-gyro" in m]
        row = {
            "study": "false-alarms-closed-loop",
            "seed": seed,
            "hours": hours,
            "sea": "storm Hs 9.5 m" if extra else "thesis Hs 5 m",
            "events": ev,
            # sampled every 2 s (the record), so a lower bound of the largest value
            "cusum_max_over_threshold_sampled": float(np.nanmax(ds.rate_gyro_cusum.values)),
            "wall_s": time.perf_counter() - w0,
        }
        print(json.dumps(row))
        with OUT.open("a") as f:
            f.write(json.dumps(row) + "\n")


def plot(out: Path, fig_path: Path = Path("docs/figures/supervision/rate-gyro.png")) -> None:
    """Unit rates and the voted rate at the drift's onset, the CUSUMs, and the roll-rate error
    the damping reads and its sway force with and without recovery."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import xarray as xr

    rec = xr.open_dataset(out / "roll-rate_drift_recovery.nc")
    bad = xr.open_dataset(out / "roll-rate_drift_no_recovery.nc")
    t = rec.time.values
    fig, ax = plt.subplots(3, 1, figsize=(8, 8.5), sharex=False)
    z = (t > T0 - 20) & (t < T0 + 60)
    for k in range(3):
        ax[0].plot(t[z], 1e3 * rec.y_gyro_units.values[z, k, 3], lw=0.8, label=f"unit {k + 1}")
    ax[0].plot(t[z], 1e3 * rec.y_gyro.values[z, 3], "k", lw=1.4, label="voted (consumers)")
    ax[0].plot(t[z], 1e3 * rec.nu.values[z, 3], "k:", lw=1.0, label="true p")
    ax[0].set_ylabel("roll rate p [mrad/s]")
    ax[0].legend(fontsize=7, ncol=5)
    ax[0].set_title("fault-rate-gyro: unit 1's p drifts at 2e-5 rad/s^2 from 600 s")
    for k in range(3):
        ax[1].plot(t[z], rec.rate_gyro_cusum.values[z, k], lw=1.0, label=f"unit {k + 1}")
    ax[1].axhline(1.0, color="r", ls="--", lw=0.8, label="threshold (10-year design)")
    ax[1].set_ylabel("CUSUM / threshold [-]")
    ax[1].legend(fontsize=7)
    for ds, lab, c in ((bad, "no recovery", "tab:red"), (rec, "recovery", "tab:green")):
        ax[2].plot(ds.time.values, ds.tau_rpd.values[:, 1] / 1e3, color=c, lw=0.8, label=lab)
    ax[2].set_ylabel("RPD sway force [kN]")
    ax[2].set_xlabel("time [s]")
    ax[2].legend(fontsize=7)
    for a in ax:
        a.grid(alpha=0.3)
    fig.tight_layout()
    fig_path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(fig_path, dpi=110)
    print(fig_path)


#: The command line's actions, run in this order when several are given.
ACTIONS = ("--closed-loop", "--delays", "--false-alarms", "--false-alarms-closed-loop", "--plot")


def main(argv: list[str] | None = None) -> None:
    """The command line (module docstring)."""
    ap = argparse.ArgumentParser(
        prog="python -m posmoor.studies.rate_gyro", description=(__doc__ or "").split("\n")[0]
    )
    ap.add_argument("--out", type=Path, default=Path("posmoor-out-rate-gyro"))
    for flag in ACTIONS:
        ap.add_argument(flag, action="store_true")
    a = ap.parse_args(argv)
    if not any(getattr(a, f[2:].replace("-", "_")) for f in ACTIONS):
        ap.error(f"no action given; allowed: {', '.join(ACTIONS)}")
    if a.closed_loop:
        closed_loop(a.out)
    if a.delays:
        delays(a.out)
    if a.false_alarms:
        false_alarms(a.out)
    if a.false_alarms_closed_loop:
        false_alarms_closed_loop()
    if a.plot:
        plot(a.out)


if __name__ == "__main__":
    main()
