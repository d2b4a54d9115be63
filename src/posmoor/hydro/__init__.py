"""Hydrodynamic databases (WAMIT reader, Capytaine builder) and wave loads."""

from __future__ import annotations

from importlib import resources
from pathlib import Path

from posmoor.hydro.database import HydroDatabase, load, save


def builtin_databases() -> list[str]:
    """Names of the databases shipped in the package (``posmoor/data/hydro/NAME.nc``)."""
    root = resources.files("posmoor") / "data" / "hydro"
    return sorted(p.name[:-3] for p in root.iterdir() if p.name.endswith(".nc"))


def load_database(name_or_path: str | Path) -> HydroDatabase:
    """Load a built-in database by name, a posmoor NetCDF file, or a WAMIT output stem."""
    p = Path(name_or_path)
    if p.suffix == ".nc" and p.exists():
        return load(p)
    if str(name_or_path) in builtin_databases():
        with resources.as_file(
            resources.files("posmoor") / "data" / "hydro" / f"{name_or_path}.nc"
        ) as f:
            return load(f)
    if p.with_suffix(".1").exists() or (p.is_dir() and any(p.glob("*.1"))):
        from posmoor.hydro.wamit import read_wamit

        return read_wamit(p)
    raise FileNotFoundError(
        f"no hydrodynamic database '{name_or_path}': give a built-in name "
        f"({', '.join(builtin_databases()) or 'none installed'}), a .nc file or a WAMIT stem"
    )


__all__ = ["HydroDatabase", "builtin_databases", "load", "load_database", "save"]
