"""Tank records (CSV or MAT) and their YAML channel mapping into posmoor's results format.

The mapping names, per posmoor quantity, the file's channel, its unit and sign; the frame
(posmoor NED/body z down, or a z-up frame as most tank tracking systems use) and the model
scale. Everything is converted at this boundary (conventions.md): SI, z down, 1-based nothing.
"""

from __future__ import annotations

from pathlib import Path
from typing import Literal

import numpy as np
from numpy.typing import NDArray
from pydantic import BaseModel, ConfigDict, Field, ValidationError

Array = NDArray[np.float64]

DOF = ("surge", "sway", "heave", "roll", "pitch", "yaw")
QUANTITIES = ("time", "wave_elevation") + DOF

# unit -> (dimension, factor to SI)
UNITS: dict[str, tuple[str, float]] = {
    "s": ("time", 1.0),
    "ms": ("time", 1e-3),
    "m": ("length", 1.0),
    "cm": ("length", 1e-2),
    "mm": ("length", 1e-3),
    "rad": ("angle", 1.0),
    "deg": ("angle", np.pi / 180.0),
}
_DIMENSION = {"time": "time", "wave_elevation": "length", "surge": "length", "sway": "length"}
_DIMENSION |= {"heave": "length", "roll": "angle", "pitch": "angle", "yaw": "angle"}
# A z-up frame (x forward, y port, z up; e.g. Qualisys, WAMIT) differs from posmoor's by a
# rotation of pi about x: sway, heave, pitch and yaw change sign (as wamit.DOF_SIGN).
_Z_UP_SIGN = {"surge": 1, "sway": -1, "heave": -1, "roll": 1, "pitch": -1, "yaw": -1}


class TankError(ValueError):
    """A tank record or mapping that cannot be used, with the field, value and what is allowed."""


class Channel(BaseModel):
    model_config = ConfigDict(extra="forbid")
    channel: str = Field(description="Column (CSV header) or variable (MAT) name")
    unit: str = Field(description=f"One of {', '.join(UNITS)}")
    sign: Literal[1, -1] = Field(1, description="Extra sign applied after the frame change")


class TankMapping(BaseModel):
    """The YAML mapping file of a tank record."""

    model_config = ConfigDict(extra="forbid")
    scale: float = Field(gt=0, description="Length ratio full / model (100 for 1:100)")
    frame: Literal["posmoor", "z-up"] = Field(
        "posmoor", description="posmoor (x fwd, y stbd, z down) or z-up (x fwd, y port, z up)"
    )
    water_density: float = Field(1000.0, gt=0, description="Tank water [kg/m^3]")
    test: Literal["decay", "waves", "other"] = "other"
    shortest_wave_period: float | None = Field(
        None, gt=0, description="Shortest wave period of the test, model scale [s]"
    )
    samples_per_period: float = Field(10.0, gt=0, description="Required samples per period")
    channels: dict[str, Channel]


def read_mapping(path: str | Path) -> TankMapping:
    """Load and check a mapping YAML file.

    Raises
    ------
    TankError
        Unreadable YAML, unknown fields or quantities, units that do not match the quantity.
    """
    import yaml

    try:
        data = yaml.safe_load(Path(path).read_text())
    except (OSError, yaml.YAMLError) as e:
        raise TankError(f"mapping {path}: {e}") from None
    return check_mapping(data, str(path))


def check_mapping(data: dict, source: str = "mapping") -> TankMapping:
    """Validate a mapping given as a dict (see :func:`read_mapping`)."""
    try:
        m = TankMapping.model_validate(data)
    except ValidationError as e:
        msgs = [f"{'.'.join(str(x) for x in err['loc'])}: {err['msg']}" for err in e.errors()]
        raise TankError(f"{source}: " + "; ".join(msgs)) from None
    problems = []
    for q, ch in m.channels.items():
        if q not in QUANTITIES:
            problems.append(f"channels.{q}: unknown quantity; allowed: {', '.join(QUANTITIES)}")
            continue
        if ch.unit not in UNITS:
            problems.append(f"channels.{q}.unit = {ch.unit!r}; allowed: {', '.join(UNITS)}")
            continue
        if UNITS[ch.unit][0] != _DIMENSION[q]:
            allowed = [u for u, (d, _) in UNITS.items() if d == _DIMENSION[q]]
            problems.append(
                f"channels.{q}.unit = {ch.unit!r} is a {UNITS[ch.unit][0]}, but {q} is a "
                f"{_DIMENSION[q]}; allowed: {', '.join(allowed)}"
            )
    if "time" not in m.channels:
        problems.append("channels.time: missing; the record needs a time channel")
    if problems:
        raise TankError(f"{source}: " + "; ".join(problems))
    return m


def _read_table(path: Path) -> dict[str, Array]:
    if path.suffix.lower() == ".mat":
        from scipy.io import loadmat

        raw = loadmat(path, squeeze_me=True)
        return {k: np.asarray(v, float).ravel() for k, v in raw.items() if not k.startswith("__")}
    if path.suffix.lower() in (".csv", ".txt"):
        import csv

        with open(path, newline="") as f:
            rows = list(csv.reader(f))
        header = [h.strip() for h in rows[0]]
        arr = np.array([[float(v) for v in r] for r in rows[1:] if r], float)
        return {h: arr[:, k] for k, h in enumerate(header)}
    raise TankError(f"{path}: unsupported file type {path.suffix!r}; allowed: .csv, .txt, .mat")


def import_tank(data_path: str | Path, mapping: TankMapping | str | Path, full_scale: bool = False):
    """Read a tank record into a results-format ``xarray.Dataset`` (model scale by default).

    Parameters
    ----------
    data_path : str or Path
        CSV (header row of channel names) or MAT file.
    mapping : TankMapping or path of its YAML
    full_scale : bool
        Froude-scale to full scale (time x sqrt(lambda), lengths x lambda, angles kept).

    Returns
    -------
    xarray.Dataset
        ``eta`` (time, dof) [m, rad] with NaN for DOFs the record does not have,
        ``wave_elevation`` (time) [m] if mapped; attrs: scale, frame, test, the mapping.

    Raises
    ------
    TankError
        A mapped channel missing from the file, a non-increasing or non-uniform time, a sample
        rate too low for the shortest wave period (model scale), no motion channel.
    """
    import xarray as xr

    m = mapping if isinstance(mapping, TankMapping) else read_mapping(mapping)
    path = Path(data_path)
    table = _read_table(path)
    missing = [
        f"channels.{q}.channel = {c.channel!r}"
        for q, c in m.channels.items()
        if c.channel not in table
    ]
    if missing:
        raise TankError(
            f"{path}: {', '.join(missing)} not in the file; its channels: {', '.join(table)}"
        )

    def si(q: str) -> Array:
        c = m.channels[q]
        v = table[c.channel] * UNITS[c.unit][1] * c.sign
        if m.frame == "z-up" and q in _Z_UP_SIGN:
            v = v * _Z_UP_SIGN[q]
        return v

    t = si("time")
    dt = np.diff(t)
    if t.size < 4 or np.any(dt <= 0):
        raise TankError(f"{path}: channel {m.channels['time'].channel!r} must increase strictly")
    if not np.allclose(dt, dt.mean(), rtol=1e-3):
        raise TankError(f"{path}: time step varies by {np.ptp(dt) / dt.mean():.2%}; resample first")
    fs = 1.0 / dt.mean()
    t_min = m.shortest_wave_period
    if t_min is None:
        t_min = 3.0 / np.sqrt(m.scale)  # a 3 s full-scale wave, Froude-scaled
    if fs < m.samples_per_period / t_min:
        raise TankError(
            f"{path}: sample rate {fs:.4g} Hz too low: the shortest wave period {t_min:.3g} s "
            f"(model scale) needs >= {m.samples_per_period / t_min:.3g} Hz "
            f"(samples_per_period = {m.samples_per_period:g})"
        )
    dofs = [d for d in DOF if d in m.channels]
    if not dofs:
        raise TankError(f"{path}: the mapping has no motion channel ({', '.join(DOF)})")
    eta = np.full((t.size, 6), np.nan)
    for k, d in enumerate(DOF):
        if d in m.channels:
            eta[:, k] = si(d)
    zeta = si("wave_elevation") if "wave_elevation" in m.channels else None
    lam = 1.0
    if full_scale:
        lam = m.scale
        t = t * np.sqrt(lam)
        eta[:, :3] *= lam
        zeta = None if zeta is None else zeta * lam
    data = {
        "eta": (
            ("time", "dof"),
            eta,
            {
                "units": "m (surge, sway, heave), rad (roll, pitch, yaw)",
                "long_name": "position and Euler angles",
            },
        )
    }
    if zeta is not None:
        data["wave_elevation"] = (
            "time",
            zeta,
            {"units": "m", "long_name": "wave elevation at the rig, positive up"},
        )
    return xr.Dataset(
        data,
        coords={"time": ("time", t - t[0], {"units": "s"}), "dof": list(DOF)},
        attrs={
            "source": path.name,
            "scale": 1.0 if full_scale else m.scale,
            "model_scale": m.scale,
            "frame_in_file": m.frame,
            "test": m.test,
            "water_density": m.water_density,
            "mapping": m.model_dump_json(),
        },
    )
