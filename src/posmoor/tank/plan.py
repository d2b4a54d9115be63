"""Froude-scaled model-test plans checked against the tank (default: NTNU MCLab).

MCLab (thesis section 4.4 and appendix A): L x B x D = 40 x 6.45 x 1.5 m; wave maker
H < 0.25 m with T = 0.3-3 s for regular waves, Hs < 0.15 m with T = 0.6-1.5 s for
irregular waves; recommended scale 1:50-1:150. Scaling by :mod:`posmoor.vessel.scaling`.
"""

from __future__ import annotations

from typing import Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, ValidationError

from posmoor.tank.io import TankError
from posmoor.vessel.scaling import scale_factor


class Band(BaseModel):
    model_config = ConfigDict(extra="forbid")
    max_height: float = Field(gt=0, description="H (regular) or Hs (irregular), model [m]")
    period: tuple[float, float] = Field(description="[T_min, T_max], model scale [s]")


class Tank(BaseModel):
    model_config = ConfigDict(extra="forbid")
    name: str = "MCLab"
    length: float = Field(40.0, gt=0, description="[m]")
    width: float = Field(6.45, gt=0, description="[m]")
    depth: float = Field(1.5, gt=0, description="[m]")
    regular: Band = Band(max_height=0.25, period=(0.3, 3.0))
    irregular: Band = Band(max_height=0.15, period=(0.6, 1.5))
    scale_range: tuple[float, float] = (50.0, 150.0)


class SeaState(BaseModel):
    model_config = ConfigDict(extra="forbid")
    name: str
    kind: Literal["irregular", "regular"] = "irregular"
    hs: float = Field(gt=0, description="Hs (irregular) or H (regular), full scale [m]")
    tp: float = Field(gt=0, description="Tp or T, full scale [s]")
    duration: float = Field(10800.0, gt=0, description="Full scale [s]")
    slow_cycles: float = Field(
        0.0, ge=0, description="Cycles of the slowest natural period the statistics need"
    )


class Line(BaseModel):
    model_config = ConfigDict(extra="forbid")
    name: str
    mass_per_length: float = Field(gt=0, description="[kg/m]")
    axial_stiffness: float = Field(gt=0, description="EA [N]")
    length: float = Field(gt=0, description="[m]")


class TestPlan(BaseModel):
    model_config = ConfigDict(extra="forbid")
    scale: float = Field(gt=1, description="Length ratio full / model")
    water_density_full: float = 1025.0
    water_density_model: float = 1000.0
    water_depth: float = Field(gt=0, description="Full scale [m]")
    mooring_radius: float | None = Field(None, gt=0, description="Anchor radius, full [m]")
    slowest_period: float | None = Field(None, gt=0, description="Surge/sway period, full [s]")
    thruster_max_thrust: float | None = Field(None, gt=0, description="Full scale [N]")
    tank: Tank = Tank()
    sea_states: list[SeaState]
    lines: list[Line] = []


def make_plan(data: dict) -> dict:
    """Froude-scale a test plan and check it against the tank.

    Parameters
    ----------
    data : dict
        A :class:`TestPlan` as loaded from YAML (full-scale values).

    Returns
    -------
    dict
        ``sea_states`` (model Hs/H, Tp/T, duration [m, s]), ``lines`` (model mass per length,
        EA, length), ``thruster_max_thrust``, ``water_depth``, ``violations`` (list of
        messages naming the field, the scaled value and the tank's limit; empty if it fits).

    Raises
    ------
    TankError
        A plan that does not validate (field, value, what is allowed).
    """
    try:
        p = TestPlan.model_validate(data)
    except ValidationError as e:
        msgs = [f"{'.'.join(str(x) for x in err['loc'])}: {err['msg']}" for err in e.errors()]
        raise TankError("test plan: " + "; ".join(msgs)) from None
    lam = 1.0 / p.scale  # full -> model
    rr = p.water_density_model / p.water_density_full
    tk = p.tank
    v: list[str] = []
    lo, hi = tk.scale_range
    if not lo <= p.scale <= hi:
        v.append(f"scale = {p.scale:g}: outside the tank's recommended {lo:g}-{hi:g}")
    depth_m = p.water_depth * lam
    if depth_m > tk.depth:
        v.append(
            f"water_depth = {p.water_depth:g} m -> {depth_m:.3g} m model: deeper than the tank "
            f"({tk.depth:g} m); use truncated or equivalent (linear) mooring"
        )
    if p.mooring_radius is not None and 2 * p.mooring_radius * lam > tk.width:
        v.append(
            f"mooring_radius = {p.mooring_radius:g} m -> spread {2 * p.mooring_radius * lam:.3g} m "
            f"model: wider than the tank ({tk.width:g} m); use truncated or equivalent mooring"
        )
    ts = scale_factor("time", lam)
    states = []
    for k, s in enumerate(p.sea_states):
        band = tk.irregular if s.kind == "irregular" else tk.regular
        h_m, t_m = s.hs * lam, s.tp * ts
        dur = s.duration
        if s.slow_cycles and p.slowest_period:
            dur = max(dur, s.slow_cycles * p.slowest_period)
        states.append(
            {"name": s.name, "kind": s.kind, "height": h_m, "period": t_m, "duration": dur * ts}
        )
        f = f"sea_states[{k + 1}] ({s.name})"
        if h_m > band.max_height:
            v.append(
                f"{f}: height {h_m:.3g} m model above the wave maker's {s.kind} limit "
                f"{band.max_height:g} m"
            )
        if not band.period[0] <= t_m <= band.period[1]:
            v.append(
                f"{f}: period {t_m:.3g} s model outside the wave maker's {s.kind} range "
                f"{band.period[0]:g}-{band.period[1]:g} s"
            )
        # deep-water wave length at the model; the tank should hold several
        wl = 9.81 * t_m**2 / (2 * np.pi)
        if 3 * wl > tk.length:
            v.append(f"{f}: wave length {wl:.3g} m: fewer than 3 in the tank ({tk.length:g} m)")
    lines = [
        {
            "name": ln.name,
            "mass_per_length": ln.mass_per_length * scale_factor("line_mass", lam, rr),
            "axial_stiffness": ln.axial_stiffness * scale_factor("axial_stiffness", lam, rr),
            "length": ln.length * lam,
        }
        for ln in p.lines
    ]
    thrust = None
    if p.thruster_max_thrust is not None:
        thrust = p.thruster_max_thrust * scale_factor("force", lam, rr)
    return {
        "scale": p.scale,
        "tank": tk.name,
        "water_depth": depth_m,
        "sea_states": states,
        "lines": lines,
        "thruster_max_thrust": thrust,
        "units": "model scale, SI (m, s, kg/m, N)",
        "violations": v,
    }
