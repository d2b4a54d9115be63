"""The closed-loop study's runs (docs/closed-loop-study.md, posmoor issue 6): the parts.

``full``: ``thesis-study`` and ``thesis-study-harsh``, each variant of :data:`FULL_VARIANTS`
(Table 4.4 metrics, fuel, band standard deviations, spectra); ``model``: the 1:100 tank case
``model-tank-rpd`` with and without the camera delay, observer or gyro rates (rate-estimate
and thruster-chain transfer at the natural frequency); ``stability``: the default design's
linear closed loop and the model-scale verdict with each rate signal's gain and lag as a
delay. Each part writes its JSON (and figures) into one folder, the study's figures folder;
:mod:`posmoor.studies.closed_loop_tables` turns the JSON into the page's tables. The study
itself is the notebook ``studies/closed-loop-study.md``.
"""

from __future__ import annotations

import json
import math
import time
from collections.abc import Callable, Iterable, Iterator
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

from posmoor.analysis.delay import delayed_rates
from posmoor.analysis.signals import band_std, transfer_at
from posmoor.studies.closed_loop import band_series, resonance_energy_flow, tracked_damping_ratio
from posmoor.thrusters.rig import thruster_depth, vessel_thrusters

__all__ = [
    "BANDS",
    "FULL_VARIANTS",
    "MODEL_BAND",
    "MODEL_VARIANTS",
    "SEA_STATES",
    "part_full",
    "part_model",
    "part_stability",
    "run_parts",
]

NOISE_FREE = "sensors.position.noise_std=[0,0,0,0,0,0],sensors.position.bias_std=[0,0,0,0,0,0]"
FULL_VARIANTS = {
    "passive": "control.mode=passive,thrusters.enabled=false",
    "pid": "control.mode=pid",
    "pid+rpd": "control.mode=pid+rpd",
    "pid+rpd gyro": "control.mode=pid+rpd,observer.rate_source=gyro",
    # True-state feedback is said explicitly since issue 10 (never a fallback).
    "pid true": "control.mode=pid,control.feedback=true-state,sensors=null,observer=null",
    "pid+rpd true": "control.mode=pid+rpd,control.feedback=true-state,sensors=null,observer=null,"
    "control.rpd.rate_source='true'",
    "pid clean": "control.mode=pid," + NOISE_FREE,
    "pid+rpd clean": "control.mode=pid+rpd," + NOISE_FREE,
    "dp": "control.mode=dp,mooring.type=none,mooring.layout=null",
}
SEA_STATES = {"thesis-study": "Hs 5 m, Tp 7.854 s", "thesis-study-harsh": "Hs 9.5 m, Tp 13.5 s"}
#: Frequency bands of the spectra tables [rad/s]: slow drift, roll/pitch resonance, between,
#: wave band.
BANDS = {
    "slow (< 0.1)": (0.0, 0.1),
    "roll/pitch (0.1-0.25)": (0.1, 0.25),
    "gap (0.25-0.4)": (0.25, 0.4),
    "wave (> 0.4)": (0.4, 10.0),
}


def _map(fn: Callable, work: list, jobs: int) -> Iterator:
    """``fn`` over ``work`` in ``jobs`` processes, in order (in this process for one job)."""
    if jobs <= 1:
        yield from map(fn, work)
        return
    with ProcessPoolExecutor(max_workers=jobs) as ex:
        yield from ex.map(fn, work)


def run_full_variant(job: tuple[str, str, str, float | None]) -> tuple:
    """One variant of one sea state: Table 4.4 metrics, fuel, band stds, spectra to plot.

    ``job`` is (scenario, variant name, overrides, duration [s] or None); returns (scenario,
    name, row of metrics, band standard deviations, spectra).
    """
    from posmoor.analysis.spectra import response_spectrum
    from posmoor.studies.compare import run_variants, variant_metrics
    from posmoor.thrusters.blocks import fuel_summary
    from posmoor.thrusters.power import fuel_rate

    scen, name, ov, duration = job
    extra = [f"duration={duration}"] if duration else []
    t0 = time.perf_counter()
    res = run_variants(scen, [f"{name}:{ov}"] if ov else [name], extra)[name]
    wall = time.perf_counter() - t0
    ds = res.dataset
    row = variant_metrics(res)
    t = ds.time.values
    dur = float(t[-1] - t[0])
    row["fuel_t_per_day_thrusters"] = row["fuel"] / dur * 86400.0 if dur > 0 else math.nan
    sc = res.scenario
    if "power" in ds and sc.thrusters is not None:
        fs = fuel_summary(ds, sc.thrusters)
        row["fuel_t_per_day_with_hotel"] = fs["fuel_tonnes_per_day"]
    else:  # the generators still carry the hotel load
        from posmoor.thrusters.config import PowerPlant

        pp = PowerPlant()
        row["fuel_t_per_day_with_hotel"] = float(
            fuel_rate(
                pp.hotel_load * pp.efficiency, pp.generators, pp.rating, pp.efficiency
            ).tonnes_per_day
        )
    row["wall_s"] = wall
    row["real_time_factor"] = float(ds.attrs.get("real_time_factor", math.nan))
    keep = t >= min(600.0, 0.1 * t[-1])  # drop the start-up transient
    xy = ds.eta.sel(dof=["surge", "sway"]).values[keep]
    row["max_offset_settled"] = float(np.nanmax(np.hypot(xy[:, 0], xy[:, 1])))
    if "power" in ds:  # the maximum once the start-up transient has passed
        row["power_max_settled"] = float(
            np.nanmax(ds["power"].sum("thruster", skipna=False).values[keep]) / 1e3
        )
    else:
        row["power_max_settled"] = math.nan
    row.update(
        resonance_energy_flow(
            ds,
            keep,
            res.plant.natural_periods,
            thruster_depth(vessel_thrusters(res.plant.vessel)),
        )
    )
    bands = {}
    spectra = {}
    for sig, (x, unit) in band_series(ds).items():
        bands[sig] = {b: band_std(t[keep], x[keep], lo, hi) for b, (lo, hi) in BANDS.items()}
        bands[sig]["unit"] = unit
        w, S = response_spectrum(t[keep], x[keep], nperseg=min(4096, int(keep.sum())))
        k = w <= 2.0
        spectra[sig] = (w[k].tolist(), S[k].tolist())
    return scen, name, row, bands, spectra


def part_full(
    out: Path,
    jobs: int = 2,
    duration: float | None = None,
    variants: Iterable[str] | None = None,
    sea_states: Iterable[str] | None = None,
) -> dict:
    """Run the full-scale part; writes ``full.json``, per sea state ``comparison.*`` and
    ``spectra.png`` into ``out``.

    Parameters
    ----------
    out : Path
        The study's figures folder.
    jobs : int
        Runs in parallel (processes).
    duration : float, optional
        Every run's duration [s]; None: the scenarios' 3 hours.
    variants, sea_states : iterable of str, optional
        Subsets of :data:`FULL_VARIANTS` and :data:`SEA_STATES` (default: all).
    """
    from posmoor.studies.compare import write_comparison

    names = list(FULL_VARIANTS) if variants is None else list(variants)
    seas = list(SEA_STATES) if sea_states is None else list(sea_states)
    work = [(s, n, FULL_VARIANTS[n], duration) for s in seas for n in names]
    results: dict = {s: {"rows": [], "bands": {}, "spectra": {}} for s in seas}
    for scen, name, row, bands, spectra in _map(run_full_variant, work, jobs):
        print(
            f"  {scen} / {name}: {row['wall_s']:.0f} s wall, RTF {row['real_time_factor']:.0f}",
            flush=True,
        )
        results[scen]["rows"].append({"variant": name, **row})
        results[scen]["bands"][name] = bands
        results[scen]["spectra"][name] = spectra
    for scen, r in results.items():
        write_comparison(r["rows"], out / scen, title=f"{scen}: {SEA_STATES[scen]}")
        plot_spectra(r["spectra"], out / scen / "spectra.png", scen)
    (out / "full.json").write_text(
        json.dumps(
            {s: {"rows": r["rows"], "bands": r["bands"]} for s, r in results.items()}, indent=1
        )
    )
    return results


def plot_spectra(
    spectra: dict,
    path: Path,
    title: str,
    names: tuple[str, ...] = ("passive", "pid", "pid+rpd", "pid+rpd gyro", "pid true"),
) -> None:
    """Response spectra of the variants ``names`` (those in ``spectra``) in six panels."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(12, 8), layout="constrained")
    FigureCanvasAgg(fig)
    sigs = ("surge", "sway", "roll", "pitch", "X demand", "Y demand")
    units = {
        "surge": "m^2 s/rad",
        "sway": "m^2 s/rad",
        "roll": "deg^2 s/rad",
        "pitch": "deg^2 s/rad",
        "X demand": "kN^2 s/rad",
        "Y demand": "kN^2 s/rad",
    }
    for ax, sig in zip(fig.subplots(3, 2).ravel(), sigs, strict=True):
        for i, n in enumerate(names):
            if n in spectra and sig in spectra[n]:
                w, S = spectra[n][sig]
                ax.semilogy(w, np.maximum(S, 1e-12), color=f"C{i}", lw=1, label=n)
        ax.axvspan(0.1, 0.25, color="0.9", zorder=0)
        ax.set_xlim(0, 1.6)
        ax.set_title(sig)
        ax.set_xlabel("omega [rad/s]")
        ax.set_ylabel(f"S [{units[sig]}]")
    fig.axes[0].legend(fontsize=8)
    fig.suptitle(f"{title}: response spectra (grey: roll/pitch resonance band)")
    fig.savefig(path, dpi=100)


# -- part 2: the 1:100 tank case -------------------------------------------------------------
MODEL_VARIANTS = {
    "passive": "control.mode=passive",
    "pid": "control.mode=pid",
    "observer-RPD, 1.5 s delay": "",
    "observer-RPD, no delay": "sensors.position.latency_samples=0",
    "gyro-RPD": "observer.rate_source=gyro",
    "observer-RPD, thrusters": "thrusters.enabled=true",
    "gyro-RPD, thrusters": "observer.rate_source=gyro,thrusters.enabled=true",
}
#: Band around the model-scale roll/pitch natural frequency (1.63 rad/s, T 3.85 s). [rad/s]
MODEL_BAND = (1.0, 2.5)


def run_model_variant(job: tuple[str, str, float | None]) -> tuple:
    """One variant of ``model-tank-rpd``: band stds, rate-estimate and thruster-chain transfer
    at the roll and pitch natural frequencies, added-damping estimate; (name, row, spectra)."""
    from posmoor.analysis.spectra import response_spectrum
    from posmoor.studies.compare import run_variants

    name, ov, duration = job
    extra = [f"duration={duration}"] if duration else []
    t0 = time.perf_counter()
    res = run_variants("model-tank-rpd", [f"m:{ov}"] if ov else ["m"], extra)["m"]
    ds = res.dataset
    t = ds.time.values
    keep = t >= 20.0
    row = {"wall_s": time.perf_counter() - t0}
    spectra = {}
    for i, dof in ((3, "roll"), (4, "pitch")):
        x = np.rad2deg(ds.eta.values[:, i])
        row[f"{dof}_band_std"] = band_std(t[keep], x[keep], *MODEL_BAND, nperseg=2048)
        row[f"{dof}_std"] = float(np.std(x[keep]))
        wn = 2 * np.pi / res.plant.natural_periods[dof]
        gain, lag = transfer_at(t, ds.nu.values[:, i], ds.nu_hat.values[:, i], wn, t0=20.0)
        row[f"{dof}_rate_gain"], row[f"{dof}_rate_lag_deg"] = gain, lag
        row[f"{dof}_omega_n"] = wn
        # the horizontal thrust that makes the mode's moment: sway for roll, surge for pitch
        h = "sway" if dof == "roll" else "surge"
        thr_gain, thr_lag = 1.0, 0.0
        if "tau_thrusters" in ds and "allocation_residual" in ds and ov.find("thrusters") >= 0:
            thr_gain, thr_lag = transfer_at(
                t, ds.tau_demand.sel(dof=h).values, ds.tau_thrusters.sel(dof=h).values, wn, 20.0
            )
        row[f"{dof}_thruster_gain"], row[f"{dof}_thruster_lag_deg"] = thr_gain, thr_lag
        zeta = (
            res.scenario.control.rpd.roll_added_damping
            if dof == "roll"
            else res.scenario.control.rpd.pitch_added_damping
        )
        on = res.scenario.control.mode == "pid+rpd"
        # frequency-domain estimate of the damping ratio the law really adds: the design
        # value times the loop's gain and the cosine of its total lag at resonance
        row[f"{dof}_added_damping_estimate"] = (
            zeta * gain * thr_gain * float(np.cos(np.deg2rad(lag + thr_lag))) if on else 0.0
        )
        w, S = response_spectrum(t[keep], x[keep], nperseg=2048)
        k = w <= 8.0
        spectra[dof] = (w[k].tolist(), S[k].tolist())
    if "tau_demand" in ds:
        row["Y_demand_std_N"] = float(np.std(ds.tau_demand.sel(dof="sway").values[keep]))
    if "tau_thrusters" in ds:
        row["Y_delivered_std_N"] = float(np.std(ds.tau_thrusters.sel(dof="sway").values[keep]))
    return name, row, spectra


def part_model(
    out: Path,
    jobs: int = 2,
    duration: float | None = None,
    variants: Iterable[str] | None = None,
) -> dict:
    """Run the model-scale part; writes ``model.json`` and ``model-tank-rpd-spectra.png``.

    ``variants``: a subset of :data:`MODEL_VARIANTS` (default: all); ``duration`` [s] at
    model scale (None: 1080 s). Returns name -> row.
    """
    names = list(MODEL_VARIANTS) if variants is None else list(variants)
    work = [(n, MODEL_VARIANTS[n], duration) for n in names]
    rows, spectra = {}, {}
    for name, row, spec in _map(run_model_variant, work, jobs):
        print(f"  model-tank-rpd / {name}: {row['wall_s']:.0f} s wall", flush=True)
        rows[name], spectra[name] = row, spec
    (out / "model.json").write_text(json.dumps(rows, indent=1))
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(12, 4.5), layout="constrained")
    FigureCanvasAgg(fig)
    shown = ("passive", "observer-RPD, 1.5 s delay", "observer-RPD, no delay", "gyro-RPD")
    for ax, dof in zip(fig.subplots(1, 2), ("roll", "pitch"), strict=True):
        for i, n in enumerate(shown):
            if n not in spectra:
                continue
            w, S = spectra[n][dof]
            ax.semilogy(w, np.maximum(S, 1e-12), color=f"C{i}", lw=1, label=n)
        ax.axvspan(*MODEL_BAND, color="0.9", zorder=0)
        ax.set_xlim(0, 8)
        ax.set_title(f"{dof} (model scale)")
        ax.set_xlabel("omega [rad/s]")
        ax.set_ylabel("S [deg^2 s/rad]")
    fig.axes[0].legend(fontsize=8)
    fig.suptitle("model-tank-rpd: roll and pitch spectra (grey: band around the natural frequency)")
    fig.savefig(out / "model-tank-rpd-spectra.png", dpi=100)
    return rows


# -- part 3: linear stability ----------------------------------------------------------------


def design_zeta(sc, dof: str) -> float:
    """Damping ratio the scenario's RPD design adds to roll or pitch. [-]"""
    r = sc.control.rpd
    return r.roll_added_damping if dof == "roll" else r.pitch_added_damping


def part_stability(out: Path, model_rows: dict | None = None) -> dict:
    """Linear analysis: ``posmoor stability default --plot`` (its text and root locus), and
    the model-scale verdict for each rate signal (the linear observer with and without the
    camera delay, the gyro low-pass, and the gains and lags measured in ``model_rows``);
    writes ``stability.json``, ``stability-default.txt`` and ``stability-default.png``."""
    import subprocess
    import sys

    from posmoor.control.blocks import design_control
    from posmoor.control.stability import StabilityModel
    from posmoor.navigation import ControlPlantModel
    from posmoor.navigation.blocks import resolve_passive_gains
    from posmoor.navigation.model import rate_response
    from posmoor.scenario.loader import load_scenario
    from posmoor.simulation.engine import build_plant
    from posmoor.simulation.stability import analyse_scenario

    png = out / "stability-default.png"
    # the command line itself, in this interpreter (whatever its bin folder holds)
    code = (
        "import sys; from posmoor.cli import app; "
        "sys.argv = ['posmoor', 'stability', 'default', '--plot', sys.argv[1]]; app()"
    )
    txt = subprocess.run(
        [sys.executable, "-c", code, str(png)], capture_output=True, text=True, check=True
    ).stdout
    (out / "stability-default.txt").write_text(txt)
    rep, _ = analyse_scenario(load_scenario("default"))
    result = {"default": rep}
    # model scale: the verdict with the rate estimate's measured (or predicted) lag as a delay
    sc = load_scenario("model-tank-rpd")
    plant = build_plant(sc, 1)
    design = design_control(sc.control, sc, plant)
    model = StabilityModel.from_design(design, plant.vessel)
    cpm = ControlPlantModel.from_plant(plant)
    g = resolve_passive_gains(sc.observer, sc, cpm, check=False)
    gyro_wc = 2 * max(2 * np.pi / plant.natural_periods[d] for d in ("roll", "pitch"))
    latency = sc.sensors.position.latency_samples * sc.dt
    cases = {}
    for i, dof in ((3, "roll"), (4, "pitch")):
        wn = 2 * np.pi / plant.natural_periods[dof]
        obs_lag = float(-np.rad2deg(np.angle(rate_response(g, cpm, i, np.array([wn]))[0])))
        cases[dof] = {
            "omega_n": wn,
            "observer_lag_no_delay_deg": obs_lag,
            "observer_lag_with_delay_deg": obs_lag + float(np.rad2deg(wn * latency)),
            # first-order low-pass at twice the natural frequency + half a sample
            "gyro_lag_deg": float(np.rad2deg(np.arctan(wn / gyro_wc) + wn * sc.dt / 2)),
        }
        if model_rows:
            cases[dof]["simulated_lag_deg"] = {
                n: model_rows[n][f"{dof}_rate_lag_deg"] for n in model_rows
            }
    # (label, dof) -> (gain, lag [deg]) of the rate signal the RPD force follows; first the
    # linear decoupled observer (+ the camera delay) at full amplitude, then what the runs
    # measured (observer or gyro, times the thruster chain where it is in the loop)
    loops: dict = {}
    for dof in ("roll", "pitch"):
        c = cases[dof]
        loops[("linear observer, no delay (unit gain)", dof)] = (
            1.0,
            c["observer_lag_no_delay_deg"],
        )
        loops[("linear observer + 1.5 s delay (unit gain)", dof)] = (
            1.0,
            c["observer_lag_with_delay_deg"],
        )
        loops[("gyro low-pass (unit gain)", dof)] = (1.0, c["gyro_lag_deg"])
        for n, row in (model_rows or {}).items():
            if n in ("passive", "pid"):
                continue
            loops[(f"measured: {n}", dof)] = (
                row[f"{dof}_rate_gain"] * row.get(f"{dof}_thruster_gain", 1.0),
                row[f"{dof}_rate_lag_deg"] + row.get(f"{dof}_thruster_lag_deg", 0.0),
            )
    verdicts: dict = {}
    for (label, dof), (gain, lag) in loops.items():
        pos = (1, 0) if dof == "roll" else (0, 1)
        wn = cases[dof]["omega_n"]
        tau = max(np.deg2rad(lag) / wn, 0.0)  # a lead (lag < 0) is taken as no delay
        hook = delayed_rates(tau, gain=gain)
        unit = np.zeros((3, 2))
        unit[pos] = design.D_rpd[pos]
        verdicts.setdefault(label, {})[dof] = {
            "gain": gain,
            "lag_deg": lag,
            "equivalent_delay_s": tau,
            "zeta_without_rpd": tracked_damping_ratio(model, unit, 0.0, dof, hook),
            "zeta_at_half_gain": tracked_damping_ratio(model, unit, 0.5, dof, hook),
            "zeta_with_rpd": tracked_damping_ratio(model, unit, 1.0, dof, hook),
            "stable_with_rpd": bool(model.build(D_rpd=unit, observer=hook).stable),
            # frequency-domain estimate: design added damping x gain x cos(lag)
            "added_damping_estimate": float(design_zeta(sc, dof) * gain * np.cos(np.deg2rad(lag))),
        }
    result["model"] = {
        "gains": {"d_xq": float(design.D_rpd[0, 1]), "d_yp": float(design.D_rpd[1, 0])},
        "rates": cases,
        "verdicts": verdicts,
    }
    (out / "stability.json").write_text(json.dumps(result, indent=1, default=float))
    return result


PARTS = ("full", "model", "stability")


def run_parts(
    parts: Iterable[str],
    out: str | Path,
    jobs: int = 2,
    duration: float | None = None,
    variants: Iterable[str] | None = None,
) -> None:
    """Run the study's ``parts`` (of :data:`PARTS`, in that order) into the folder ``out``.

    ``variants`` limits both the full-scale and the model-scale variants to those names (a
    short check of the study); the stability part reads the model part's ``model.json``.

    Raises
    ------
    ValueError
        An unknown part or variant name (before anything runs).
    """
    parts = list(parts)
    bad = sorted(set(parts) - set(PARTS))
    if bad:
        raise ValueError(f"parts {bad}: allowed {list(PARTS)}")
    names = None if variants is None else list(variants)
    if names is not None:
        unknown = sorted(set(names) - set(FULL_VARIANTS) - set(MODEL_VARIANTS))
        if unknown:
            raise ValueError(
                f"variants {unknown}: allowed {sorted(set(FULL_VARIANTS) | set(MODEL_VARIANTS))}"
            )
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    if "full" in parts:
        full = None if names is None else [n for n in names if n in FULL_VARIANTS]
        part_full(out, jobs, duration, full)
    if "model" in parts:
        model = None if names is None else [n for n in names if n in MODEL_VARIANTS]
        part_model(out, jobs, duration, model)
    if "stability" in parts:
        path = out / "model.json"
        part_stability(out, json.loads(path.read_text()) if path.exists() else None)
