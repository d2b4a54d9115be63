"""Simulation results as an ``xarray.Dataset`` (conventions.md "Results"), summary and plots."""

from __future__ import annotations

import datetime as _dt
import hashlib
import json
import os
import re
from pathlib import Path

import numpy as np
import xarray as xr

from posmoor.constants import CONVENTIONS_HELP, DOF_NAMES

_UNITS6 = ["m", "m", "m", "rad", "rad", "rad"]
_VUNITS6 = ["m/s", "m/s", "m/s", "rad/s", "rad/s", "rad/s"]
_LOADS = [
    ("tau_wave1", "first-order wave load on the rig, body axes about CO"),
    ("tau_wave2", "slow-drift (second-order, Newman) wave load, body axes about CO"),
    ("tau_wind", "wind load, body axes about CO"),
    ("tau_current", "load added by the current to the still-water hydrodynamic load"),
    ("tau_mooring", "mooring load, body axes about CO"),
]


def make_dataset(
    scenario,
    t,
    x,
    loads,
    zeta,
    completed: bool = True,
    version: str = "",
    extra: dict | None = None,
    events: list | None = None,
) -> xr.Dataset:
    """Pack the engine's arrays into the results dataset.

    Parameters
    ----------
    scenario : Scenario
    t : (n,) array
        Time. [s]
    x : (n, 12) array
        [eta, nu] per row.
    loads : (n, 6, 6) array
        Load records in the order of :data:`posmoor.simulation.kernel` ``L_*``.
    zeta : (n,) array
        Wave elevation at the rig (positive up). [m]
    extra : dict, optional
        More variables, ``name -> (dims, data, attrs)`` (recorded block signals); dimensions
        ``thruster`` and ``line`` get coordinates 1..N (conventions.md: users count from 1).
    events : list of (t, text), optional
        Discrete events (line breaks, faults), stored as the ``events`` attribute (JSON).
    """
    import yaml

    dof = list(DOF_NAMES)
    data = {
        "eta": (
            ("time", "dof"),
            x[:, :6],
            {
                "units": "m (surge, sway, heave), rad (roll, pitch, yaw)",
                "long_name": "NED position and zyx Euler angles of the rig (eta)",
            },
        ),
        "nu": (
            ("time", "dof"),
            x[:, 6:],
            {
                "units": "m/s (u, v, w), rad/s (p, q, r)",
                "long_name": "body-frame velocities (nu)",
            },
        ),
        "wave_elevation": (
            ("time",),
            zeta,
            {
                "units": "m",
                "long_name": "wave elevation at the rig's position, positive up",
            },
        ),
    }
    # (loads applied by blocks, such as tau_thrusters, are recorded by the blocks themselves)
    for i, (name, long) in enumerate(_LOADS):
        data[name] = (
            ("time", "dof"),
            loads[:, i, :],
            {
                "units": "N (surge, sway, heave), N m (roll, pitch, yaw)",
                "long_name": long,
            },
        )
    if getattr(getattr(scenario, "waves", None), "slow_drift", "newman") == "full-qtf":
        data["tau_wave2"][2]["long_name"] = (
            "slow-drift (second-order, full difference-frequency QTF) wave load, body axes about CO"
        )
    coords = {
        "time": ("time", t, {"units": "s", "long_name": "simulated time"}),
        "dof": ("dof", dof, {"long_name": "degree of freedom"}),
    }
    for name, (dims, arr, attrs) in (extra or {}).items():
        if name == "mode":  # the supervisor's mode: a CF flag variable (issue 13)
            from posmoor.supervision.config import MODE_FLAG_ATTRS

            arr = np.where(np.isfinite(arr), arr, -1).astype(np.int8)
            attrs = {k: v for k, v in attrs.items() if k != "units"}
            attrs |= {
                "flag_values": np.array(MODE_FLAG_ATTRS["flag_values"], dtype=np.int8),
                "flag_meanings": MODE_FLAG_ATTRS["flag_meanings"],
            }
        data[name] = (dims, arr, attrs)
        for d, size in zip(dims, np.shape(arr), strict=True):
            if d in ("thruster", "line") and d not in coords:
                coords[d] = (d, np.arange(1, size + 1), {"long_name": f"{d} number"})
    ds = xr.Dataset(
        data,
        coords=coords,
        attrs={
            "title": f"posmoor simulation of scenario '{scenario.name}'",
            "scenario": yaml.safe_dump(scenario.model_dump(mode="json"), sort_keys=False),
            "seed": int(scenario.seed),
            "posmoor_version": version,
            "completed": "true" if completed else "false",
            "events": json.dumps([[float(te), str(txt)] for te, txt in (events or [])]),
            "conventions": CONVENTIONS_HELP,
            "created": _dt.datetime.now(_dt.UTC).isoformat(timespec="seconds"),
            "git_revision": git_revision(),
            **_source_files(scenario),
        },
    )
    if getattr(scenario, "startup", None) is not None:
        ds.attrs["startup_s"] = float(scenario.startup)
    return ds


def git_revision() -> str:
    """The git revision of the posmoor source tree, ``""`` when it is not a git checkout."""
    import subprocess

    here = Path(__file__).resolve().parent
    try:
        out = subprocess.run(
            ["git", "rev-parse", "--short=12", "HEAD"],
            cwd=here,
            capture_output=True,
            text=True,
            timeout=5,
            check=False,
        )
    except (OSError, subprocess.SubprocessError):
        return ""
    rev = out.stdout.strip() if out.returncode == 0 else ""
    if rev:
        dirty = subprocess.run(
            ["git", "status", "--porcelain", "--untracked-files=no"],
            cwd=here,
            capture_output=True,
            text=True,
            timeout=5,
            check=False,
        )
        if dirty.returncode == 0 and dirty.stdout.strip():
            rev += "-dirty"
    return rev


def _source_files(scenario) -> dict[str, str]:
    """The vessel and layout files of a scenario as text, so a results file is self-contained."""
    from importlib import resources

    out: dict[str, str] = {}

    def text(name: str, package: str, folder: str) -> str:
        p = Path(name)
        if p.suffix in (".yaml", ".yml") and p.is_file():
            return p.read_text(encoding="utf-8")
        res = resources.files(package) / folder / f"{name}.yaml"
        return res.read_text(encoding="utf-8") if res.is_file() else ""

    vessel = getattr(scenario, "vessel", None)
    if isinstance(vessel, str):
        out["vessel_file"] = text(vessel, "posmoor.scenario", "vessels")
    mooring = getattr(scenario, "mooring", None)
    layout = getattr(mooring, "layout", None)
    if isinstance(layout, str):
        out["layout_file"] = text(layout, "posmoor.mooring", "data")
    return out


# --------------------------------------------------------------------------------------------
# CF-1.10 files: the in-memory (time, dof) layout is converted at the file boundary
# --------------------------------------------------------------------------------------------

#: CF standard names of posmoor quantities (CF standard name table, v84); others have none.
STANDARD_NAMES = {
    "eta_roll": "platform_roll",
    "eta_pitch": "platform_pitch",
    "eta_yaw": "platform_yaw",
}
_TRANSLATIONS = ("surge", "sway", "heave")
_DOF_H = ("surge", "sway", "yaw")
#: posmoor unit strings that udunits does not know, and their udunits spelling
_UDUNITS = {"-": "1", "rev/s": "s-1", "": "1"}
_PART = re.compile(r"\s*([^,(]+?)\s*\(([^)]*)\)")


def _component_unit(units: str, label: str) -> str:
    """The unit of one DOF from a 6-DOF string ``"m (surge, sway, heave), rad (roll, ...)"``."""
    parts: list[tuple[str, str]] = _PART.findall(units)
    if parts:
        rot = label in ("roll", "pitch", "yaw")
        if len(parts) == 1:
            return parts[0][0]
        return parts[1][0] if rot else parts[0][0]
    if "," in units:  # "m/s, rad/s": translations, rotations
        a, b = (u.strip() for u in units.split(",", 1))
        return b if label in ("roll", "pitch", "yaw") else a
    return units.strip()


def _udunits(units: str) -> str:
    return _UDUNITS.get(units.strip(), units.strip())


def to_cf(ds: xr.Dataset) -> xr.Dataset:
    """The results dataset in CF-1.10 form, as ``results.nc`` holds it.

    Every variable along ``dof`` (6) or ``dof_h`` (surge, sway, yaw) becomes one variable per
    DOF, ``<name>_<dof>``, with one udunits unit (``eta_surge`` [m], ``eta_roll`` [rad],
    ``tau_wind_yaw`` [N m]) and, where CF has one, a ``standard_name``; the attributes
    ``posmoor_vector``/``posmoor_component`` say how to put them together again
    (:func:`from_cf`). Events become the variables ``event_time`` and ``event_description``
    along ``event``; ``completed`` and the start-up become the flag variables
    ``run_completed`` and ``in_startup``. Global attributes: ``Conventions``, ``history``,
    ``source`` and the provenance (creation time, posmoor version, git revision, the scenario,
    vessel and layout files).
    """
    data: dict = {}
    for name, da in ds.data_vars.items():
        name = str(name)
        attrs = dict(da.attrs)
        units = str(attrs.pop("units", ""))
        long = str(attrs.pop("long_name", name))
        dim = next((d for d in da.dims if d in ("dof", "dof_h")), None)
        if dim is None:
            a = {**attrs, "long_name": long, "units": _udunits(units)}
            if units == "rev/s":
                a["long_name"] = f"{long} (revolutions per second)"
            data[name] = da.copy(deep=False).assign_attrs(a)
            continue
        labels = (
            [str(v) for v in da[dim].values]
            if dim in ds.coords
            else list(DOF_NAMES if dim == "dof" else _DOF_H)
        )
        for j, label in enumerate(labels):
            key = f"{name}_{label}"
            comp = da.isel({dim: j}, drop=True)
            a = {
                **attrs,
                "long_name": f"{long}: {label}",
                "units": _udunits(_component_unit(units, label)),
                "posmoor_vector": name,
                "posmoor_component": label,
                "posmoor_dimension": dim,
            }
            if key in STANDARD_NAMES:
                a["standard_name"] = STANDARD_NAMES[key]
            data[key] = comp.assign_attrs(a)
    out = xr.Dataset(data)
    out = out.drop_vars([c for c in ("dof", "dof_h") if c in out.coords])
    # Simulated time since the start of the run: no calendar date, so not a CF time
    # coordinate (those need "units since reference-date", CF 4.4; the CF checker refuses
    # standard_name time or axis T with plain seconds): a coordinate in seconds.
    out["time"].attrs.update({"units": "s", "long_name": "simulated time since the run's start"})
    for d in ("line", "thruster"):
        if d in out.coords:
            out[d].attrs.update({"long_name": f"{d} number (1-based)", "units": "1"})
    ev = json.loads(ds.attrs.get("events", "[]") or "[]")
    out["event_time"] = (
        ("event",),
        np.array([float(e[0]) for e in ev], dtype=float),
        {"long_name": "time of a discrete event (line break, fault, mode switch)", "units": "s"},
    )
    out["event_description"] = (
        ("event",),
        np.array([str(e[1]) for e in ev], dtype=object),
        {"long_name": "what happened at event_time"},
    )
    # as a character array (UTF-8): CF (checker 4.1) has no netCDF-4 variable-length strings
    out["event_description"].encoding["dtype"] = "S1"
    done = ds.attrs.get("completed", "true") == "true"
    out["run_completed"] = (
        (),
        np.int8(done),
        {
            "long_name": "the run reached its duration (0: interrupted, partial results)",
            "flag_values": np.array([0, 1], dtype=np.int8),
            "flag_meanings": "interrupted completed",
        },
    )
    from posmoor.analysis.summary import startup_mask

    out["in_startup"] = (
        ("time",),
        startup_mask(ds).astype(np.int8),
        {
            "long_name": "sample inside the start-up, excluded from every statistic",
            "flag_values": np.array([0, 1], dtype=np.int8),
            "flag_meanings": "analysed start_up",
        },
    )
    attrs = {k: v for k, v in ds.attrs.items() if k not in ("events", "completed", "conventions")}
    version = str(ds.attrs.get("posmoor_version", ""))
    created = str(ds.attrs.get("created", ""))
    attrs.update(
        {
            "Conventions": "CF-1.10",
            "source": f"posmoor {version}".strip(),
            "history": f"{created} created by posmoor {version}".strip(),
            "references": "thesis: thruster-assisted position mooring of CyberRig I, NTNU 2014",
            "posmoor_conventions": ds.attrs.get("conventions", CONVENTIONS_HELP),
        }
    )
    for k, v in list(attrs.items()):
        if isinstance(v, bool):
            attrs[k] = np.int8(v)
    out.attrs = attrs
    return out


def from_cf(ds: xr.Dataset) -> xr.Dataset:
    """The in-memory layout of a results file: per-DOF variables back to (time, dof).

    Files written before CF (``eta`` (time, dof), events as JSON) are returned as they are.
    """
    if "Conventions" not in ds.attrs:
        return ds
    groups: dict[str, list[str]] = {}
    for name, da in ds.data_vars.items():
        if "posmoor_vector" in da.attrs:
            groups.setdefault(da.attrs["posmoor_vector"], []).append(str(name))
    data = {}
    for vec, names in groups.items():
        first = ds[names[0]]
        dim = first.attrs.get("posmoor_dimension", "dof")
        labels = [ds[n].attrs["posmoor_component"] for n in names]
        arr = xr.concat([ds[n] for n in names], dim=dim)
        if dim == "dof":
            arr = arr.assign_coords(dof=("dof", labels, {"long_name": "degree of freedom"}))
            order = [d for d in DOF_NAMES if d in labels]
            arr = arr.sel(dof=order)
        units = [ds[n].attrs.get("units", "") for n in names]
        by = dict(zip(labels, units, strict=True))
        # back to the composite string of the in-memory layout, "m (surge, ...), rad (...)"
        groups_u: dict[str, list[str]] = {}
        for lab in (d for d in (*DOF_NAMES, "surge", "sway", "yaw") if d in by):
            if lab not in groups_u.get(by[lab], []):
                groups_u.setdefault(by[lab], []).append(lab)
        arr.attrs = {
            "units": ", ".join(f"{u} ({', '.join(labs)})" for u, labs in groups_u.items()),
            "long_name": str(first.attrs.get("long_name", vec)).rsplit(":", 1)[0],
        }
        data[vec] = arr.transpose("time", dim, ...)
    skip = {n for ns in groups.values() for n in ns}
    skip |= {"event_time", "event_description", "run_completed", "in_startup"}
    for name, da in ds.data_vars.items():
        if name not in skip:
            data[str(name)] = da
    out = xr.Dataset(data, coords={k: v for k, v in ds.coords.items() if k != "event"})
    attrs = dict(ds.attrs)
    for k in ("Conventions", "source", "history", "references"):
        attrs.pop(k, None)
    attrs["conventions"] = attrs.pop("posmoor_conventions", CONVENTIONS_HELP)
    if "event_time" in ds:
        ev = zip(ds["event_time"].values, ds["event_description"].values, strict=True)
        attrs["events"] = json.dumps([[float(t), str(txt)] for t, txt in ev])
    if "run_completed" in ds:
        attrs["completed"] = "true" if int(ds["run_completed"].values) else "false"
    out.attrs = attrs
    return out


#: Offset directions for the offset at which a line reaches MBL (clockwise from North). [deg]
MBL_DIRECTIONS_DEG = tuple(range(0, 360, 45))


def annotate(ds: xr.Dataset, scenario, plant) -> xr.Dataset:
    """Add what the plots and a reader need beside the time series (in place).

    Attributes ``natural_period_<dof>_s`` [s], ``equilibrium_north_m``/``_east_m`` and
    ``equilibrium_yaw_deg`` (static equilibrium under the mean environment,
    :func:`posmoor.simulation.initial.static_equilibrium`), ``water_depth_m``; with mooring
    lines the variables ``line_mbl`` [N], ``anchor_north``/``anchor_east`` [m] (line) and the
    attribute ``offset_at_mbl_m``, the smallest horizontal offset at which a line reaches its
    MBL over eight directions [m]. Nothing is added twice.
    """
    if "natural_period_surge_s" in ds.attrs:
        return ds
    for dof, T in (plant.natural_periods or {}).items():
        ds.attrs[f"natural_period_{dof}_s"] = float(T)
    ds.attrs["water_depth_m"] = float(scenario.water_depth)
    from posmoor.simulation.initial import solve_static_equilibrium

    try:
        eq = solve_static_equilibrium(scenario, plant)
    except (RuntimeError, ValueError, np.linalg.LinAlgError):
        eq = None  # no restoring against the mean load (e.g. DP without thrusters)
    if eq is not None:
        ds.attrs["equilibrium_north_m"] = float(eq.eta[0])
        ds.attrs["equilibrium_east_m"] = float(eq.eta[1])
        ds.attrs["equilibrium_yaw_deg"] = float(np.degrees(eq.eta[5]))
    system = plant.mooring_system
    if system is not None and "line" in ds.dims and ds.sizes["line"] == system.n_lines:
        ds["line_mbl"] = (
            ("line",),
            np.asarray(system.mbl, dtype=float),
            {"units": "N", "long_name": "minimum breaking load of the line (weakest segment)"},
        )
        for k, name in ((0, "north"), (1, "east")):
            ds[f"anchor_{name}"] = (
                ("line",),
                np.asarray(system.anchors[:, k], dtype=float),
                {"units": "m", "long_name": f"anchor position, NED {name}"},
            )
        off = offset_at_mbl_cached(system)
        if off is not None:
            ds.attrs["offset_at_mbl_m"] = off
    return ds


#: Offset at MBL per mooring layout content (:func:`offset_at_mbl_cached`), this process.
_MBL_CACHE: dict[str, float | None] = {}


def _layout_key(system) -> str:
    """SHA-256 of what a layout's static solution depends on: anchors, fairleads, the line
    compositions (their dataclass repr holds every number exactly), depth, intact lines and
    the strain limit."""
    h = hashlib.sha256()
    for a in (system.anchors, system.fairleads_body, system.active):
        arr = np.ascontiguousarray(a)
        h.update(str((arr.dtype.str, arr.shape)).encode())
        h.update(arr.tobytes())
    h.update(repr((system.lines, float(system.depth), system.max_strain)).encode())
    return h.hexdigest()


def offset_at_mbl_cached(system) -> float | None:
    """Smallest horizontal offset at which a line reaches its MBL over
    :data:`MBL_DIRECTIONS_DEG` (:meth:`MooringSystem.offset_at_mbl`) [m], None if never.

    Computed once per process and layout content (about 300 catenary solves, 6 % of a
    passive hour's case before): a batch worker runs hundreds of cases on one layout.
    """
    key = _layout_key(system)
    if key not in _MBL_CACHE:
        offs = [system.offset_at_mbl(d)[0] for d in MBL_DIRECTIONS_DEG]
        finite = [o for o in offs if np.isfinite(o)]
        _MBL_CACHE[key] = float(min(finite)) if finite else None
    return _MBL_CACHE[key]


class Results:
    """Results of one run.

    Attributes
    ----------
    dataset : xarray.Dataset
        Time series per conventions.md.
    scenario : Scenario
    plant : Plant or None
        The resolved plant (vessel, database, mooring, wave realisation), when available.
    """

    def __init__(self, dataset: xr.Dataset, scenario=None, plant=None):
        self.dataset = dataset
        self.scenario = scenario
        self.plant = plant
        if "startup_s" not in dataset.attrs and scenario is not None:
            from posmoor.simulation.initial import startup_duration

            periods = plant.natural_periods if plant is not None else None
            dataset.attrs["startup_s"] = startup_duration(scenario, periods)
        if plant is not None and scenario is not None:
            annotate(dataset, scenario, plant)

    @property
    def startup(self) -> float:
        """Start-up at the head of the record, excluded from every statistic. [s]"""
        return float(self.dataset.attrs.get("startup_s", 0.0))

    @property
    def eta(self) -> xr.DataArray:
        """NED position and Euler angles (time, dof). [m, rad]"""
        return self.dataset["eta"]

    @property
    def nu(self) -> xr.DataArray:
        """Body velocities (time, dof). [m/s, rad/s]"""
        return self.dataset["nu"]

    @property
    def completed(self) -> bool:
        return bool(self.dataset.attrs.get("completed", "true") == "true")

    def summary(self) -> dict:
        """Statistics and both-sided extremes per variable, DOF and line, start-up excluded.

        See :func:`posmoor.analysis.summary.summary_statistics`; ``_run`` adds the run's
        facts (scenario, seed, duration, start-up, the window the statistics use [s]).
        """
        from posmoor.analysis.summary import summary_statistics

        out = summary_statistics(self.dataset)
        t = self.dataset.time.values
        t_end = float(t[-1]) if t.size else 0.0
        out["_run"] = {
            "scenario": self.scenario.name if self.scenario is not None else "",
            "seed": int(self.dataset.attrs.get("seed", -1)),
            "duration_s": t_end,
            "startup_s": self.startup,
            "statistics_window_s": [min(self.startup, t_end), t_end],
            "completed": self.completed,
            "real_time_factor": float(self.dataset.attrs.get("real_time_factor", np.nan)),
            "posmoor_version": self.dataset.attrs.get("posmoor_version", ""),
            "git_revision": self.dataset.attrs.get("git_revision", ""),
            "units": "SI; keys ending _deg in degrees; every entry names its units",
        }
        if self.plant is not None:
            out["_run"]["natural_periods_s"] = self.plant.natural_periods
        th = getattr(self.scenario, "thrusters", None)
        if th is not None and "power" in self.dataset:
            from posmoor.analysis.summary import startup_mask
            from posmoor.thrusters.blocks import fuel_summary

            # power and fuel of the analysed window, as every other statistic
            keep = np.flatnonzero(~startup_mask(self.dataset))
            out["fuel"] = fuel_summary(self.dataset.isel(time=keep), th)
        return out

    def to_netcdf(self, path: str | os.PathLike) -> Path:
        """Write CF-1.10 NetCDF4 (h5netcdf, :func:`to_cf`) atomically.

        A partial file never replaces a good one.
        """
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_name(path.name + ".part")
        cf = to_cf(self.dataset)
        # Lossless compression: a 3-hour run is ~4x smaller, at ~0.5 s of write time.
        enc = {
            v: {"zlib": True, "complevel": 4}
            for v in cf.data_vars
            if cf[v].ndim and cf[v].dtype.kind in "fiub"
        }
        cf.to_netcdf(tmp, engine="h5netcdf", encoding=enc)
        os.replace(tmp, path)
        return path

    def write_summary(self, path: str | os.PathLike) -> Path:
        """Write :meth:`summary` as strict JSON (a non-finite number, e.g. the infinite
        period of an unrestrained DOF, becomes ``null``)."""
        path = Path(path)
        tmp = path.with_name(path.name + ".part")
        tmp.write_text(json.dumps(_finite(self.summary()), indent=2, allow_nan=False))
        os.replace(tmp, path)
        return path

    def plot(self, outdir: str | os.PathLike) -> list[Path]:
        """Write the standard PNG plots (:func:`posmoor.analysis.plots.plot_all`)."""
        import shutil

        from posmoor.analysis.plots import plot_all

        ws = self.plant.wave_spectrum if self.plant is not None else None
        outdir = Path(outdir)
        # atomic: drawn into a temporary folder beside them, then each moved into place, so a
        # run killed while plotting never leaves a truncated PNG under its final name
        tmp = outdir / ".plots.part"
        shutil.rmtree(tmp, ignore_errors=True)
        drawn = plot_all(
            self.dataset,
            tmp,
            wave_omega=None if ws is None else ws[0],
            wave_S=None if ws is None else ws[1],
        )
        paths = []
        for p in drawn:
            dst = outdir / Path(p).relative_to(tmp)
            dst.parent.mkdir(parents=True, exist_ok=True)
            os.replace(p, dst)
            paths.append(dst)
        shutil.rmtree(tmp, ignore_errors=True)
        return paths

    def save(self, outdir: str | os.PathLike, plots: bool = True) -> dict:
        """Write ``results.nc``, ``summary.json`` and the plots into ``outdir``."""
        outdir = Path(outdir)
        outdir.mkdir(parents=True, exist_ok=True)
        files: dict[str, Path | list[Path]] = {
            "results": self.to_netcdf(outdir / "results.nc"),
            "summary": self.write_summary(outdir / "summary.json"),
        }
        if plots:
            files["plots"] = self.plot(outdir)
        return files


def _finite(x):
    """A JSON-safe copy: numpy scalars to Python, non-finite floats to None."""
    if isinstance(x, dict):
        return {str(k): _finite(v) for k, v in x.items()}
    if isinstance(x, list | tuple | np.ndarray):
        return [_finite(v) for v in x]
    if isinstance(x, np.generic):
        x = x.item()
    if isinstance(x, float) and not np.isfinite(x):
        return None
    return x


def open_results(path: str | os.PathLike) -> Results:
    """Open a ``results.nc`` written by posmoor (CF-1.10, or the earlier (time, dof) files)."""
    with xr.open_dataset(path, engine="h5netcdf") as ds:
        return Results(from_cf(ds.load()))
