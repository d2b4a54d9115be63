"""What a posmoor hydrodynamic database file must hold, checked before it is used (issue 11).

A NetCDF file given as ``hydro:`` that is not a database (a results file, another program's
output) is refused naming the missing or malformed variable, instead of a ``KeyError``.
"""

from __future__ import annotations

import numpy as np

from posmoor.errors import HydroFileError

__all__ = ["REQUIRED", "check_dataset"]

REQUIRED = {
    "added_mass": ("omega", "dof_i", "dof_j"),
    "damping": ("omega", "dof_i", "dof_j"),
    "restoring": ("dof_i", "dof_j"),
    "excitation_re": ("omega", "heading", "dof"),
    "excitation_im": ("omega", "heading", "dof"),
}
"""Variables of the schema written by :func:`posmoor.hydro.database.to_dataset`, with dims."""


def check_dataset(ds, source: str) -> None:
    """Refuse a dataset that does not follow the posmoor database schema.

    Raises
    ------
    HydroFileError
        Naming the variable or coordinate, what was found and what is allowed.
    """
    problems = []
    missing = [n for n in REQUIRED if n not in ds.variables]
    if missing:
        raise HydroFileError(
            f"not a posmoor hydrodynamic database: variables {', '.join(missing)} are missing; "
            "allowed: a file written by posmoor hydro build (or a WAMIT output stem)",
            source,
        )
    for name, dims in REQUIRED.items():
        if tuple(ds[name].dims) != dims:
            problems.append(f"variable {name!r} has dims {tuple(ds[name].dims)}; allowed: {dims}")
    if problems:
        raise HydroFileError(problems, source)
    omega = np.asarray(ds["omega"].values, dtype=float)
    if omega.size < 2 or not np.all(np.isfinite(omega)) or np.any(omega <= 0):
        problems.append("omega: allowed: at least 2 finite frequencies > 0 [rad/s]")
    elif np.any(np.diff(omega) <= 0):
        problems.append("omega: allowed: strictly increasing frequencies [rad/s]")
    for dim in ("dof", "dof_i", "dof_j"):
        if ds.sizes.get(dim) != 6:
            problems.append(f"dimension {dim!r} has {ds.sizes.get(dim)} entries; allowed: 6")
    if not problems:
        for name in REQUIRED:
            if not np.all(np.isfinite(np.asarray(ds[name].values, dtype=float))):
                problems.append(f"variable {name!r} holds non-finite values; allowed: finite")
    if problems:
        raise HydroFileError(problems, source)
