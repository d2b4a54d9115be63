"""Reading and writing vessel files (YAML): the 6-DOF matrices of a rig and where they came from.

Layout of a vessel file (SI units, posmoor's body frame about CO, docs/conventions.md)::

    name: cyberrig1
    description: free text
    scale: 1.0            # Froude lambda relative to full scale (100 = 1:100 model)
    rho: 1025.0           # [kg/m^3] the matrices are dimensional with
    mass: 7.49e7          # [kg]
    r_g: [0, 0, 0]        # [m]
    draught: 23.0         # [m]
    hydro: cyberrig1      # hydrodynamic database name or path, or null
    matrices:
      M_RB: [[...6...], ...]                   # a 6x6 list of lists, or
      M_A: {diag: [...6...], offdiag: {"1,5": 2.6e8}}   # 1-based (row, column) entries
      D_L: ...
      D_Q: ...            # optional, zero if absent (load = -D_Q @ (|nu| * nu))
      G: ...
    wind: {frontal_area, lateral_area, frontal_height, lateral_height, length_overall,
           coefficients}  # or null
    extras: {}
    source: {field: "where the number came from", ...}
"""

from __future__ import annotations

import importlib.resources
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from posmoor.errors import VesselError
from posmoor.vessel.model import Vessel, WindAreas
from posmoor.vessel.schema import validate_vessel

MATRIX_NAMES = ("M_RB", "M_A", "D_L", "D_Q", "G")
_REQUIRED_MATRICES = ("M_RB", "M_A", "D_L", "G")
_TOP_KEYS = {
    "name",
    "description",
    "scale",
    "rho",
    "mass",
    "r_g",
    "draught",
    "hydro",
    "matrices",
    "wind",
    "extras",
    "source",
    "allow_unphysical",
}
_WIND_KEYS = (
    "frontal_area",
    "lateral_area",
    "frontal_height",
    "lateral_height",
    "length_overall",
)


def _vessel_dir():
    return importlib.resources.files("posmoor.scenario") / "vessels"


def list_vessels() -> list[str]:
    """Names of the built-in vessels (the YAML files in ``posmoor/scenario/vessels``)."""
    return sorted(
        p.name[: -len(".yaml")] for p in _vessel_dir().iterdir() if p.name.endswith(".yaml")
    )


def _resolve(name_or_path: str | Path) -> tuple[str, str]:
    """(text, where) of a built-in vessel name or a file path."""
    s = str(name_or_path)
    looks_like_path = (
        isinstance(name_or_path, Path) or s.endswith((".yaml", ".yml")) or ("/" in s or "\\" in s)
    )
    if not looks_like_path:
        res = _vessel_dir() / f"{s}.yaml"
        if res.is_file():
            return res.read_text(encoding="utf-8"), f"built-in vessel {s!r}"
        raise VesselError(
            f"vessel {s!r}: no built-in vessel of that name and not a path; "
            f"allowed: one of {list_vessels()} or a path to a .yaml file"
        )
    from posmoor.safe_yaml import read_text_file

    return read_text_file(Path(s), VesselError, "vessel file"), s


def load_vessel(name_or_path: str | Path) -> Vessel:
    """Read a vessel from a built-in name (``"cyberrig1"``) or a YAML file path.

    Parameters
    ----------
    name_or_path : str or Path
        A name from :func:`list_vessels`, or a path (anything ending in .yaml/.yml or
        containing a path separator).

    Raises
    ------
    ValueError
        Missing file, unknown key, malformed matrix or non-physical scalar, naming the field,
        the value and what is allowed.
    """
    from posmoor.safe_yaml import load_yaml_text

    text, where = _resolve(name_or_path)
    data = load_yaml_text(text, where, VesselError)
    if data is None:
        raise VesselError("the vessel file is empty (or holds only comments)", where)
    if isinstance(data, dict) and not where.startswith("built-in"):
        hydro = data.get("hydro")
        # a database path in a vessel file is relative to that file, wherever posmoor runs
        if isinstance(hydro, str) and ("/" in hydro or hydro.endswith(".nc")):
            if not Path(hydro).is_absolute():
                data = {**data, "hydro": str(Path(where).parent / hydro)}
    return vessel_from_dict(data, where=where)


def vessel_from_dict(data: Any, where: str = "vessel") -> Vessel:
    """Build and validate a :class:`Vessel` from the mapping of a vessel file."""
    if not isinstance(data, Mapping):
        raise VesselError(f"{where}: top level is {type(data).__name__}; allowed: a mapping")
    validate_vessel(dict(data), where)  # keys, types, units and ranges (vessel/schema.py)
    unknown = set(data) - _TOP_KEYS
    if unknown:
        raise VesselError(f"{where}: unknown keys {sorted(unknown)}; allowed: {sorted(_TOP_KEYS)}")
    for key in ("name", "mass", "matrices"):
        if key not in data:
            raise VesselError(f"{where}: missing required field {key!r}")

    mass = _positive(data["mass"], "mass", where)
    rho = _positive(data.get("rho", 1025.0), "rho", where)
    scale = _positive(data.get("scale", 1.0), "scale", where)
    draught = _number(data.get("draught", 0.0), "draught", where)
    if draught < 0:
        raise VesselError(f"{where}: draught = {draught!r}; allowed: >= 0 [m]")
    try:
        r_g = np.asarray(data.get("r_g", [0.0, 0.0, 0.0]), dtype=float)
    except (TypeError, ValueError):
        raise VesselError(f"{where}: r_g = {data.get('r_g')!r}; allowed: 3 numbers [m]") from None
    if r_g.shape != (3,) or not np.all(np.isfinite(r_g)):
        raise VesselError(f"{where}: r_g = {data.get('r_g')!r}; allowed: 3 finite numbers [m]")

    mats_in = data["matrices"]
    if not isinstance(mats_in, Mapping):
        raise VesselError(f"{where}: matrices = {mats_in!r}; allowed: a mapping of {MATRIX_NAMES}")
    unknown = set(mats_in) - set(MATRIX_NAMES)
    if unknown:
        raise VesselError(
            f"{where}: unknown matrices {sorted(unknown)}; allowed: {list(MATRIX_NAMES)}"
        )
    mats = {}
    for m in MATRIX_NAMES:
        if m not in mats_in:
            if m in _REQUIRED_MATRICES:
                raise VesselError(f"{where}: missing matrix matrices.{m}")
            mats[m] = np.zeros((6, 6))
            continue
        mats[m] = parse_matrix(mats_in[m], f"{where}: matrices.{m}")
    # M_RB's translational block is m I (thesis eq. 2.25a); a mismatch is a typo in the file.
    if not np.allclose(np.diag(mats["M_RB"])[:3], mass, rtol=1e-9, atol=0.0):
        raise VesselError(
            f"{where}: matrices.M_RB diagonal {np.diag(mats['M_RB'])[:3].tolist()} does not "
            f"equal mass = {mass!r}; allowed: M_RB[0,0] = M_RB[1,1] = M_RB[2,2] = mass"
        )

    wind = None
    w = data.get("wind")
    if w is not None:
        if not isinstance(w, Mapping):
            raise VesselError(f"{where}: wind = {w!r}; allowed: a mapping or null")
        allowed = set(_WIND_KEYS) | {"coefficients"}
        if set(w) - allowed or set(_WIND_KEYS) - set(w):
            raise VesselError(
                f"{where}: wind keys {sorted(w)}; allowed: {sorted(allowed)} "
                f"(all but 'coefficients' required)"
            )
        vals = {k: _number(w[k], f"wind.{k}", where) for k in _WIND_KEYS}
        for k in ("frontal_area", "lateral_area", "length_overall"):
            if vals[k] < 0:
                raise VesselError(f"{where}: wind.{k} = {vals[k]!r}; allowed: >= 0")
        wind = WindAreas(**vals, coefficients=str(w.get("coefficients", "semisub-default")))

    extras = data.get("extras") or {}
    source = data.get("source") or {}
    for key, val in (("extras", extras), ("source", source)):
        if not isinstance(val, Mapping):
            raise VesselError(f"{where}: {key} = {val!r}; allowed: a mapping")
    hydro = data.get("hydro")
    if hydro is not None and not isinstance(hydro, str):
        raise VesselError(f"{where}: hydro = {hydro!r}; allowed: a database name, a path or null")

    if not data.get("allow_unphysical", False):
        for m in ("M_A", "D_L", "D_Q"):
            dg = np.diag(mats[m])
            if np.any(dg < 0):
                i = int(np.argmin(dg))
                raise VesselError(
                    f"matrices.{m}[{i + 1},{i + 1}] = {dg[i]:.4g}: a negative diagonal feeds "
                    "energy into the motion; allowed: >= 0 (or allow_unphysical: true)",
                    where,
                )
    return Vessel(
        name=str(data["name"]),
        mass=mass,
        r_g=r_g,
        M_RB=mats["M_RB"],
        M_A=mats["M_A"],
        D_L=mats["D_L"],
        D_Q=mats["D_Q"],
        G=mats["G"],
        rho=rho,
        scale=scale,
        hydro=hydro,
        wind=wind,
        draught=draught,
        extras=dict(extras),
        source=_plain(dict(source)) | _description(data),
    )


def _description(data: Mapping) -> dict:
    # The Vessel dataclass has no description field; keep it with the provenance.
    return {"description": str(data["description"])} if "description" in data else {}


def parse_matrix(value: Any, field: str) -> np.ndarray:
    """A 6x6 float array from a list of 6 rows, or ``{diag: [6], offdiag: {"i,j": x}}``.

    ``offdiag`` keys are 1-based "row,column" with row != column, as a reader of the thesis
    numbers entries (``MA(1,5)``).
    """
    if isinstance(value, Mapping):
        unknown = set(value) - {"diag", "offdiag"}
        if unknown or "diag" not in value:
            raise VesselError(
                f"{field} = {dict(value)!r}; allowed: a 6x6 list of lists or a mapping "
                "{diag: [6 numbers], offdiag: {'i,j': number}} with 1-based i != j"
            )
        diag = value["diag"]
        if not isinstance(diag, list | tuple) or len(diag) != 6:
            raise VesselError(f"{field}.diag = {diag!r}; allowed: a list of 6 numbers")
        M = np.diag([_number(x, f"{field}.diag", "") for x in diag])
        off = value.get("offdiag") or {}
        if not isinstance(off, Mapping):
            raise VesselError(f"{field}.offdiag = {off!r}; allowed: a mapping 'i,j': number")
        for key, x in off.items():
            try:
                i, j = (int(s) for s in str(key).split(","))
            except ValueError:
                raise VesselError(
                    f"{field}.offdiag key {key!r}; allowed: 'i,j' with integers 1..6"
                ) from None
            if not (1 <= i <= 6 and 1 <= j <= 6) or i == j:
                raise VesselError(
                    f"{field}.offdiag key {key!r}; allowed: 'i,j' with 1 <= i, j <= 6, i != j"
                )
            M[i - 1, j - 1] = _number(x, f"{field}.offdiag[{key}]", "")
        return M
    try:
        M = np.array(value, dtype=float)
    except (TypeError, ValueError):
        raise VesselError(
            f"{field} = {value!r}; allowed: a 6x6 list of numbers or {{diag:, offdiag:}}"
        ) from None
    if M.shape != (6, 6):
        raise VesselError(
            f"{field} has shape {M.shape} (value {value!r}); allowed: 6 rows of 6 numbers"
        )
    if not np.all(np.isfinite(M)):
        raise VesselError(f"{field} = {value!r} has non-finite entries; allowed: finite numbers")
    return M


def _number(x: Any, field: str, where: str) -> float:
    prefix = f"{where}: " if where else ""
    if isinstance(x, bool) or not isinstance(x, int | float):
        raise VesselError(f"{prefix}{field} = {x!r}; allowed: a finite number")
    if not np.isfinite(x):
        raise VesselError(f"{prefix}{field} = {x!r}; allowed: a finite number")
    return float(x)


def _positive(x: Any, field: str, where: str) -> float:
    v = _number(x, field, where)
    if v <= 0:
        raise VesselError(f"{where}: {field} = {x!r}; allowed: a number > 0")
    return v


def _matrix_to_yaml(M: np.ndarray) -> dict:
    """Shorthand form: the diagonal plus the non-zero off-diagonal entries, 1-based."""
    out: dict[str, Any] = {"diag": [float(x) for x in np.diag(M)]}
    off = {
        f"{i + 1},{j + 1}": float(M[i, j])
        for i in range(6)
        for j in range(6)
        if i != j and M[i, j] != 0.0
    }
    if off:
        out["offdiag"] = off
    return out


def _plain(obj: Any) -> Any:
    """Convert numpy scalars/arrays inside a nested structure to plain YAML-safe Python."""
    if isinstance(obj, Mapping):
        return {str(k): _plain(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [_plain(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return _plain(obj.tolist())
    if isinstance(obj, np.generic):
        return obj.item()
    return obj


def vessel_to_dict(vessel: Vessel, description: str | None = None) -> dict:
    """The mapping of a vessel file for ``vessel`` (inverse of :func:`vessel_from_dict`).

    Floats are kept at full precision (YAML writes Python's shortest round-trip repr), so
    ``load -> save -> load`` is exact.
    """
    source = _plain(dict(vessel.source))
    desc = description if description is not None else source.pop("description", None)
    source.pop("description", None)
    out: dict[str, Any] = {"name": vessel.name}
    if desc is not None:
        out["description"] = desc
    out |= {
        "scale": float(vessel.scale),
        "rho": float(vessel.rho),
        "mass": float(vessel.mass),
        "r_g": [float(x) for x in np.asarray(vessel.r_g)],
        "draught": float(vessel.draught),
        "hydro": vessel.hydro,
        "matrices": {m: _matrix_to_yaml(np.asarray(getattr(vessel, m))) for m in MATRIX_NAMES},
        "wind": None,
        "extras": _plain(dict(vessel.extras)),
        "source": source,
    }
    if vessel.wind is not None:
        w = vessel.wind
        out["wind"] = {k: float(getattr(w, k)) for k in _WIND_KEYS} | {
            "coefficients": w.coefficients
        }
    return out


def save_vessel(vessel: Vessel, path: str | Path, description: str | None = None) -> Path:
    """Write ``vessel`` as a vessel YAML file; returns the path."""
    p = Path(path)
    text = yaml.safe_dump(
        vessel_to_dict(vessel, description), sort_keys=False, width=100, allow_unicode=True
    )
    p.write_text(text, encoding="utf-8")
    return p
