"""Hydrodynamic databases (WAMIT reader, Capytaine builder) and wave loads."""

from __future__ import annotations

import copy
import hashlib
from importlib import resources
from pathlib import Path

from posmoor.hydro.database import HydroDatabase, load, save


def builtin_databases() -> list[str]:
    """Names of the databases shipped in the package (``posmoor/data/hydro/NAME.nc``)."""
    root = resources.files("posmoor") / "data" / "hydro"
    return sorted(p.name[:-3] for p in root.iterdir() if p.name.endswith(".nc"))


#: Databases read from NetCDF in this process, by the SHA-256 of the file's bytes (a batch
#: worker runs hundreds of cases on one database: reading and checking it took 6 % of a
#: passive hour). Keyed by content, so a file rewritten under the same name is read again.
_CACHE: dict[str, HydroDatabase] = {}
_CACHE_SIZE = 4


def _load_cached(path: Path) -> HydroDatabase:
    """:func:`load` of a NetCDF database, from the per-process cache when its bytes match;
    a deep copy, so a caller that modifies its database does not modify the cache."""
    key = hashlib.sha256(path.read_bytes()).hexdigest()
    db = _CACHE.get(key)
    if db is None:
        db = load(path)
        if len(_CACHE) >= _CACHE_SIZE:
            _CACHE.pop(next(iter(_CACHE)))
        _CACHE[key] = db
    return copy.deepcopy(db)


def load_database(name_or_path: str | Path) -> HydroDatabase:
    """Load a built-in database by name, a posmoor NetCDF file, or a WAMIT output stem.

    NetCDF databases (built-in or a file) are read once per process and content (their
    bytes' SHA-256); every call returns its own copy.
    """
    p = Path(name_or_path)
    if p.suffix == ".nc" and p.exists():
        return _load_cached(p)
    if str(name_or_path) in builtin_databases():
        with resources.as_file(
            resources.files("posmoor") / "data" / "hydro" / f"{name_or_path}.nc"
        ) as f:
            return _load_cached(Path(f))
    if p.with_suffix(".1").exists() or (p.is_dir() and any(p.glob("*.1"))):
        from posmoor.hydro.wamit import read_wamit

        return read_wamit(p)
    raise FileNotFoundError(
        f"no hydrodynamic database '{name_or_path}': give a built-in name "
        f"({', '.join(builtin_databases()) or 'none installed'}), a .nc file or a WAMIT stem"
    )


__all__ = ["HydroDatabase", "builtin_databases", "load", "load_database", "save"]
