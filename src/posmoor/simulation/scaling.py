"""Froude scaling of a whole scenario (vessel, mooring, environment, thrusters, control).

The scenario-level part of Froude scaling: it resolves the scenario's vessel and wave band
through the engine, so it sits at the engine's level of the layers (issue 10); the scaling
laws and the vessel and hydrodynamic database scaling are :mod:`posmoor.vessel.scaling`.
"""

from __future__ import annotations

import numpy as np

from posmoor.vessel.scaling import (
    _check_lam,
    scale_matrix,
)

__all__ = ["scale_scenario"]


def scale_scenario(scenario, lam: float, rho_to: float | None = None):
    """A copy of a :class:`~posmoor.scenario.models.Scenario` at another Froude scale.

    Every dimensional number is scaled (lengths by lam, times by sqrt(lam), speeds by
    sqrt(lam), densities to ``rho_to``), so that a run of the result is Froude-similar to a run
    of the original with the same seed: lengths x lam, times x sqrt(lam), angles equal. The
    vessel and its database are scaled by the engine to the new ``scale``.

    Parameters
    ----------
    scenario : Scenario
    lam : float
        Length ratio L_to / L_from: 0.01 takes a full-scale scenario to the 1:100 model.
    rho_to : float or None
        Water density of the result [kg/m^3]; None: 1000 (fresh tank water) when the result is
        at model scale, 1025 at full scale.

    Notes
    -----
    Air density scales with the water-density ratio, so that wind loads keep their ratio to the
    hydrodynamic loads (in a real tank the wind is set by its force, not its speed). A default
    wave band is made explicit before scaling (its search grid is not scale-invariant), so the
    wave components of both runs map one to one.
    """
    from posmoor.scenario.models import Scenario
    from posmoor.simulation.engine import resolve_vessel_and_database, wave_band

    sc = Scenario.model_validate(scenario.model_dump())
    new_scale = sc.scale / lam
    if rho_to is None:
        rho_to = 1000.0 if new_scale > 1.0 else 1025.0
    rr = rho_to / sc.water_density
    _check_lam(lam, rr)
    rt = lam**0.5
    d = sc.model_dump()
    if sc.waves.spectrum != "none" and sc.waves.hs > 0:
        _, db = resolve_vessel_and_database(sc)
        d["waves"]["omega_min"], d["waves"]["omega_max"] = wave_band(sc, db)
        d["waves"]["omega_min"] /= rt
        d["waves"]["omega_max"] /= rt
    d["waves"]["hs"] *= lam
    if d["waves"].get("given") is not None:  # a given sea: frequencies and heights scale
        g = d["waves"]["given"]
        g["omega"] = [w / rt for w in g["omega"]]
        g["amplitude"] = [a * lam for a in g["amplitude"]]
    d["waves"]["tp"] *= rt
    d["wind"]["speed"] *= rt
    d["current"]["speed"] *= rt
    d["scale"] = new_scale
    d["water_density"] = rho_to
    d["air_density"] = sc.air_density * rr
    d["water_depth"] *= lam
    d["duration"] *= rt
    d["dt"] *= rt
    if d["output"]["interval"] is not None:
        d["output"]["interval"] *= rt
    d["output"]["checkpoint_interval"] *= rt
    m = d["mooring"]
    if m["natural_periods"] is not None:
        m["natural_periods"] = {k: v * rt for k, v in m["natural_periods"].items()}
    if m["stiffness"] is not None:
        G = np.asarray(m["stiffness"], dtype=float)
        full = np.diag(G) if G.ndim == 1 else G
        Gs = scale_matrix(full, lam, rr, "restoring")
        m["stiffness"] = (np.diag(Gs) if G.ndim == 1 else Gs).tolist()
    if m["damping"] is not None:
        m["damping"] = np.diag(
            scale_matrix(np.diag(m["damping"]), lam, rr, "linear_damping")
        ).tolist()
    if d.get("thrusters") is not None:
        from posmoor.thrusters.config import ThrustersConfig, scale_thrusters_config

        d["thrusters"] = scale_thrusters_config(
            ThrustersConfig.model_validate(d["thrusters"]), lam, rr
        ).model_dump()
    if d.get("control") is not None:
        from posmoor.control.config import ControlConfig

        # froude_scaled takes the model scale 1:k, i.e. k = 1 / lam here
        d["control"] = (
            ControlConfig.model_validate(d["control"]).froude_scaled(1.0 / lam).model_dump()
        )
    unscaled = [
        k
        for k in ("sensors", "observer", "setpoint_chasing", "backstepping")
        if d.get(k) is not None
    ]
    if unscaled:
        raise ValueError(
            f"scale_scenario: the sections {', '.join(unscaled)} are not Froude-scaled yet "
            "(noise levels, sample times, gains); scale them by hand in the scaled scenario "
            "or remove them before scaling"
        )
    ini = d["initial"]
    ini["position"] = [v * lam for v in ini["position"]]
    ini["velocity"] = [v * rt for v in ini["velocity"][:3]] + [v / rt for v in ini["velocity"][3:]]
    d["name"] = f"{sc.name}-scaled"
    return Scenario.model_validate(d)
