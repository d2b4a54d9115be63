"""Scaled requirements for a model test: Froude-scaled sea states, durations, line properties
and the tank's limits (thesis section 4.2 and appendix A.3: the NTNU MCLab), each with a
pass/fail verdict and the range of scales that would pass."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from posmoor.constants import RHO_SEA
from posmoor.vessel.scaling import scale_factor

__all__ = ["MCLAB", "Tank", "model_test_requirements"]


@dataclass(frozen=True)
class Tank:
    """A model basin and its wave maker (model scale, SI).

    Attributes
    ----------
    name : str
    length, width, depth : float
        [m]
    hs_max : float
        Largest significant wave height of irregular waves. [m]
    t_min, t_max : float
        Wave-period range of irregular waves. [s]
    carriage_speed : float
        Largest carriage speed (to tow the model as a current). [m/s]
    scale_range : (float, float)
        Recommended scale ratios.
    rho : float
        Tank water density. [kg/m^3]
    source : str
    """

    name: str
    length: float
    width: float
    depth: float
    hs_max: float
    t_min: float
    t_max: float
    carriage_speed: float
    scale_range: tuple[float, float]
    rho: float = 1000.0
    source: str = ""


MCLAB = Tank(
    "NTNU MCLab", 40.0, 6.45, 1.5, 0.15, 0.6, 1.5, 2.0, (50.0, 150.0), 1000.0,
    "thesis section 4.2 and appendix A.3: L x B x D = 40 x 6.45 x 1.5 m, irregular waves "
    "Hs < 0.15 m, T = 0.6-1.5 s, carriage 2 m/s, recommended scale 50-150",
)  # fmt: skip


def model_test_requirements(
    *,
    scale: float,
    water_depth: float,
    spread_radius: float,
    hs: float,
    tp: float,
    duration: float,
    current_speed: float = 0.0,
    line_mass: float | None = None,
    line_ea: float | None = None,
    line_mbl: float | None = None,
    tank: Tank = MCLAB,
    rho_full: float = RHO_SEA,
) -> dict[str, Any]:
    """Froude-scaled test requirements and their verdicts against a tank.

    Lengths scale as lambda, times and velocities as sqrt(lambda), mass per length as
    (rho_m/rho_f) lambda^2, forces (EA, MBL) as (rho_m/rho_f) lambda^3
    (``posmoor.vessel.scaling.scale_factor``; thesis eq. 2.39 with errata 12).

    Parameters
    ----------
    scale : float
        lambda = L_full / L_model.
    water_depth, spread_radius : float
        Full-scale depth and anchor radius. [m]
    hs, tp, duration : float
        Full-scale design sea state [m, s] and its duration [s].
    current_speed : float
        [m/s]
    line_mass, line_ea, line_mbl : float, optional
        Full-scale line mass per length [kg/m], axial stiffness [N], MBL [N].
    tank : Tank
    rho_full : float
        [kg/m^3]

    Returns
    -------
    dict
        ``items`` (name, full, model, limit, unit, pass), ``scale_range_ok`` (the lambda
        interval that passes every item, or None), ``tank``.
    """
    if not (math.isfinite(scale) and scale > 0):
        raise ValueError(f"scale={scale!r} must be > 0 (lambda = L_full / L_model)")
    lam = 1.0 / scale  # full -> model
    rr = tank.rho / rho_full
    L = scale_factor("length", lam)
    T = scale_factor("time", lam)
    V = scale_factor("velocity", lam)
    items = []

    def item(name, full, model, limit, unit, ok, lam_bounds):
        items.append({"name": name, "full": full, "model": model, "limit": limit,
                      "unit": unit, "pass": bool(ok), "lambda_bounds": lam_bounds})  # fmt: skip

    d_m = water_depth * L
    item("water depth", water_depth, d_m, f"<= {tank.depth:g}", "m", d_m <= tank.depth,
         (water_depth / tank.depth, math.inf))  # fmt: skip
    span = 2.0 * spread_radius * L
    item("spread diameter vs tank width", 2 * spread_radius, span, f"<= {tank.width:g}", "m",
         span <= tank.width, (2 * spread_radius / tank.width, math.inf))  # fmt: skip
    item("spread diameter vs tank length", 2 * spread_radius, span, f"<= {tank.length:g}",
         "m", span <= tank.length, (2 * spread_radius / tank.length, math.inf))  # fmt: skip
    hs_m = hs * L
    item("significant wave height", hs, hs_m, f"< {tank.hs_max:g}", "m", hs_m < tank.hs_max,
         (hs / tank.hs_max, math.inf))  # fmt: skip
    tp_m = tp * T
    item("peak period", tp, tp_m, f"{tank.t_min:g}-{tank.t_max:g}", "s",
         tank.t_min <= tp_m <= tank.t_max,
         ((tp / tank.t_max) ** 2, (tp / tank.t_min) ** 2))  # fmt: skip
    item("storm duration", duration, duration * T, "", "s", True, (0.0, math.inf))
    if current_speed:
        c_m = current_speed * V
        item("current (carriage tow)", current_speed, c_m, f"<= {tank.carriage_speed:g}", "m/s",
             c_m <= tank.carriage_speed,
             ((current_speed / tank.carriage_speed) ** 2, math.inf))  # fmt: skip
    lo, hi = tank.scale_range
    item("scale ratio", scale, scale, f"{lo:g}-{hi:g}", "-", lo <= scale <= hi, (lo, hi))
    if line_mass is not None:
        item("line mass per length", line_mass, line_mass * rr * scale_factor("area", lam),
             "", "kg/m", True, (0.0, math.inf))  # fmt: skip
    for nm, v in (("line EA", line_ea), ("line MBL", line_mbl)):
        if v is not None:
            item(nm, v, v * rr * scale_factor("force", lam), "", "N", True, (0.0, math.inf))
    lo_all = max(b[0] for b in (i["lambda_bounds"] for i in items))
    hi_all = min(b[1] for b in (i["lambda_bounds"] for i in items))
    return {
        "scale": scale,
        "tank": tank.name,
        "tank_source": tank.source,
        "items": items,
        "pass": all(i["pass"] for i in items),
        "scale_range_ok": (lo_all, hi_all) if lo_all <= hi_all else None,
    }
