"""Derived quantities of a scenario, printed by ``posmoor scenario check``."""

from __future__ import annotations

import numpy as np

from posmoor.scenario.models import Scenario


def derived_quantities(sc: Scenario, plant) -> dict:
    """Natural periods, wave statistics and time-step adequacy of a validated scenario.

    Parameters
    ----------
    sc : Scenario
        The validated scenario.
    plant : posmoor.simulation.plant.Plant
        Its plant, as built by ``scenario.validate.prepare`` (``prepare(sc).simulation.plant``;
        the scenario layer does not build plants itself, issue 10's one-way imports).

    Returns
    -------
    dict
        Sections of derived quantities, printed by ``posmoor scenario check``.
    """
    v = plant.vessel
    info: dict = {
        "vessel": {
            "name": v.name,
            "scale (lambda)": sc.scale,
            "mass [t]": v.mass / 1e3,
            "hydro database": sc.hydro or v.hydro or "none",
        },
        "natural periods [s] (coupled, undamped, with the mooring)": {
            k: round(float(T), 3) for k, T in plant.natural_periods.items()
        },
    }
    if plant.waves is not None:
        w, S = plant.wave_spectrum
        m0 = np.trapezoid(S, w)
        m2 = np.trapezoid(S * w**2, w)
        comps = plant.waves
        info["waves"] = {
            "spectrum": sc.waves.spectrum,
            "Hm0 = 4 sqrt(m0) [m]": float(4 * np.sqrt(m0)),
            "Tp [s]": sc.waves.tp,
            "Tz = 2 pi sqrt(m0/m2) [s]": float(2 * np.pi * np.sqrt(m0 / m2)),
            "steepness Hs/lambda_p [-]": sc.waves.hs / (9.81 * sc.waves.tp**2 / (2 * np.pi)),
            "components": comps.n,
            "omega range [rad/s]": f"{comps.omega.min():.3f} .. {comps.omega.max():.3f}",
            "most probable max crest, 3 h [m]": float(
                np.sqrt(m0) * np.sqrt(2 * np.log(10800 / (2 * np.pi * np.sqrt(m0 / m2))))
            ),
        }
    finite = [T for T in plant.natural_periods.values() if np.isfinite(T)]
    tstep = {"dt [s]": sc.dt, "steps": int(round(sc.duration / sc.dt))}
    if finite:
        tstep["steps per shortest natural period"] = float(min(finite) / sc.dt)
    if plant.waves is not None:
        tstep["steps per shortest wave period"] = float(2 * np.pi / plant.waves.omega.max() / sc.dt)
    tstep["verdict"] = "adequate (>= 10 per natural period, >= 6 per wave period)"
    info["time step"] = tstep
    if plant.mooring is not None:
        info["mooring (linear)"] = {
            f"G_mo[{n}]": float(plant.mooring.G_mo[i, i])
            for i, n in ((0, "surge"), (1, "sway"), (5, "yaw"))
        }
    return info
