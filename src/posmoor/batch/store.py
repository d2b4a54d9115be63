"""A batch results store: one NetCDF file per case, named by the case's content hash.

Why one NetCDF per case and not one Zarr store: every finished case becomes visible with one
atomic ``os.replace`` of a complete file (a batch killed with SIGKILL leaves at most a ``.part``
file, which is ignored and overwritten), workers never write into a shared array (no locks,
no half-written chunks), a case shared by two plans is the same file, and each file opens in
any NetCDF tool. The index is derived, never edited in place: the per-plan manifest written
before the run maps each case to its hash, and a case is finished when its file exists.

Layout::

    STORE/store.json               format and version of the store
    STORE/plans/NAME.json          manifest of plan NAME (version, plan hash, cases)
    STORE/cases/HASH.nc            the record of a finished case (posmoor.batch.extract)
    STORE/cases/HASH.ts.nc         its time series, when the plan stores them
    STORE/cases/HASH.error.json    the error of a failed case (removed when it succeeds)
    STORE/cases/HASH.screen.nc     the frequency-domain screen of a case a plan screened
                                   (posmoor.batch.screen.screen_record); the plan's manifest
                                   says which it decided ("screened": not run) and which run
"""

from __future__ import annotations

import json
import os
from pathlib import Path

import xarray as xr

from posmoor import __version__
from posmoor.batch.plan import BatchError, ExpandedPlan

FORMAT = "posmoor-batch-store"
FORMAT_VERSION = 1


def _atomic_write_text(path: Path, text: str) -> None:
    tmp = path.with_name(path.name + f".{os.getpid()}.part")
    with open(tmp, "w") as f:
        f.write(text)
        f.flush()
        os.fsync(f.fileno())
    os.replace(tmp, path)


def _atomic_write_nc(path: Path, ds: xr.Dataset) -> None:
    """Write a small record as classic NetCDF (scipy), fsync it once, then rename it.

    A case's record is a few hundred numbers: classic NetCDF written by scipy takes ~3 ms
    and reads in ~10 ms, where NetCDF-4 through h5netcdf takes ~150 ms to write and ~130 ms
    to read (HDF5's file set-up dominates; measured in benchmarks/bench_batch.py). Any
    NetCDF tool reads both; the time series (large, compressed) stay NetCDF-4.
    """
    tmp = path.with_name(path.name + f".{os.getpid()}.part")
    with open(tmp, "wb") as f:
        f.write(ds.to_netcdf(engine="scipy"))  # bytes in memory: one write, one fsync
        f.flush()
        os.fsync(f.fileno())
    os.replace(tmp, path)


def _read_nc(path: Path) -> xr.Dataset:
    """Read a record written as classic NetCDF (this version) or NetCDF-4 (earlier ones)."""
    with open(path, "rb") as f:
        magic = f.read(4)
    engine = "scipy" if magic[:3] == b"CDF" else "h5netcdf"
    with xr.open_dataset(path, engine=engine) as ds:
        return ds.load()


class Store:
    """A results store folder (created on first use)."""

    def __init__(self, path: str | os.PathLike, create: bool = True):
        self.path = Path(path)
        meta = self.path / "store.json"
        if meta.exists():
            try:
                info = json.loads(meta.read_text())
            except json.JSONDecodeError:
                raise BatchError([f"{meta}: not a posmoor batch store (unreadable)"]) from None
            if info.get("format") != FORMAT or info.get("format_version") != FORMAT_VERSION:
                raise BatchError(
                    [
                        f"{self.path}: store format {info.get('format')!r} version "
                        f"{info.get('format_version')!r}; this posmoor reads {FORMAT!r} "
                        f"version {FORMAT_VERSION}: use another store folder"
                    ]
                )
        elif create:
            if self.path.exists() and any(self.path.iterdir()):
                raise BatchError(
                    [f"{self.path}: folder exists and is not a batch store; choose a new one"]
                )
            (self.path / "cases").mkdir(parents=True, exist_ok=True)
            (self.path / "plans").mkdir(exist_ok=True)
            _atomic_write_text(
                meta,
                json.dumps(
                    {"format": FORMAT, "format_version": FORMAT_VERSION, "created_by": __version__}
                ),
            )
        else:
            raise BatchError([f"{self.path}: no batch store here (no store.json)"])

    # manifests -----------------------------------------------------------------------------
    def plan_names(self) -> list[str]:
        return sorted(p.stem for p in (self.path / "plans").glob("*.json"))

    def manifest(self, name: str) -> dict:
        p = self.path / "plans" / f"{name}.json"
        if not p.exists():
            raise BatchError(
                [
                    f"{self.path}: no plan '{name}' in this store; it holds: "
                    f"{', '.join(self.plan_names()) or 'none'}"
                ]
            )
        return json.loads(p.read_text())

    def register(self, ex: ExpandedPlan, replace: bool = False) -> None:
        """Write the plan's manifest; refuse a different plan under the same name.

        Raises
        ------
        BatchError
            The store holds plan NAME at another version or with other cases (unless
            ``replace``): its results would mix with this plan's.
        """
        name = ex.plan.name
        p = self.path / "plans" / f"{name}.json"
        new = ex.manifest()
        old = json.loads(p.read_text()) if p.exists() else None
        if (
            old is not None
            and "screen_decisions" in new
            and old.get("plan_hash") == new["plan_hash"]
            and old.get("screen") == new["screen"]
        ):  # the same plan and screen: its decisions stand (posmoor operability --no-run)
            new["screen_decisions"] = old.get("screen_decisions", {})
        if old is not None and not replace:
            if old.get("plan_hash") != new["plan_hash"]:
                raise BatchError(
                    [
                        f"{self.path}: holds plan '{name}' version {old.get('version')} "
                        f"(plan hash {old.get('plan_hash')}, {len(old.get('cases', []))} cases), "
                        f"but this plan is version {ex.plan.version} (plan hash "
                        f"{new['plan_hash']}, {len(ex.cases)} cases): use another store, "
                        "rename the plan, or replace its manifest (--replace-plan; finished "
                        "cases both versions share are kept)"
                    ]
                )
        _atomic_write_text(p, json.dumps(new, indent=1))

    def write_decisions(self, name: str, decisions: dict[str, dict]) -> None:
        """Record the plan's screen decisions in its manifest (hash -> decision, ratio, check).

        Plan-scoped, not per case file: the same case may be cleared by one plan's margin and
        run by another's.
        """
        man = self.manifest(name)
        man["screen_decisions"] = decisions
        _atomic_write_text(self.path / "plans" / f"{name}.json", json.dumps(man, indent=1))

    # cases ---------------------------------------------------------------------------------
    def case_path(self, h: str) -> Path:
        return self.path / "cases" / f"{h}.nc"

    def error_path(self, h: str) -> Path:
        return self.path / "cases" / f"{h}.error.json"

    def done(self, h: str) -> bool:
        return self.case_path(h).exists()

    def write_case(self, h: str, record: xr.Dataset, timeseries: xr.Dataset | None = None) -> None:
        """Store a finished case (its time series first: the record marks it finished)."""
        if timeseries is not None:
            enc = {v: {"zlib": True, "complevel": 4} for v in timeseries.data_vars}
            tmp = self.path / "cases" / f"{h}.ts.nc.{os.getpid()}.part"
            timeseries.to_netcdf(tmp, engine="h5netcdf", encoding=enc)
            os.replace(tmp, self.path / "cases" / f"{h}.ts.nc")
        _atomic_write_nc(self.case_path(h), record)
        self.error_path(h).unlink(missing_ok=True)

    def screen_path(self, h: str) -> Path:
        return self.path / "cases" / f"{h}.screen.nc"

    def screened(self, h: str) -> bool:
        """The case has a stored frequency-domain screen (it may also have a record)."""
        return self.screen_path(h).exists()

    def write_screen(self, h: str, record: xr.Dataset) -> None:
        """Store the screen of a case its plan's screen cleared (no time-domain record)."""
        _atomic_write_nc(self.screen_path(h), record)

    def read_screen(self, h: str) -> xr.Dataset:
        return _read_nc(self.screen_path(h))

    def write_error(self, h: str, label: str, error: str) -> None:
        _atomic_write_text(self.error_path(h), json.dumps({"label": label, "error": error}))

    def error(self, h: str) -> dict | None:
        p = self.error_path(h)
        return json.loads(p.read_text()) if p.exists() else None

    def read_case(self, h: str) -> xr.Dataset:
        return _read_nc(self.case_path(h))
