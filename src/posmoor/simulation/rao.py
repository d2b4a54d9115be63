"""RAO of a whole scenario: its vessel, database, mooring and (optionally) closed-loop control.

The scenario-level part of :mod:`posmoor.analysis.rao`: it resolves the scenario's vessel and
database and its linear closed-loop model through the engine (issue 10: it sits at the
engine's level of the layers); the RAO itself is :func:`posmoor.analysis.rao.rao`.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from posmoor.analysis.rao import rao, response_spectrum_from_rao
from posmoor.control.impedance import controller_impedance

__all__ = ["controller_impedance", "scenario_rao"]


def scenario_rao(
    scenario,
    omega: ArrayLike | None = None,
    controller: bool = False,
    added_mass: str = "database",
):
    """RAOs of the moored rig of a scenario and the response spectra in its sea state.

    The database gives A(omega), B(omega) and X(omega, beta); the vessel file its M_RB, its
    (calibrated) restoring G and linear damping D_L (viscous, added to B(omega)); the mooring
    enters linearised about the still-water position (G_mo, D_mo, as for ``posmoor
    stability``), the controller optionally (``controller``; true states, no wave filter, so
    it overstates the feedback at wave frequency). Long-crested sea at the scenario's heading
    relative to the rig's initial yaw. ``added_mass = "vessel"`` uses the vessel file's
    constant (calibrated) M_A instead of A(omega): the RAO of the time-domain plant as it is.

    Returns
    -------
    xarray.Dataset
        ``rao`` amplitude [m/m, rad/m], ``rao_phase`` [rad], ``wave_spectrum`` [m^2 s/rad],
        ``response_spectrum`` [m^2 s/rad, rad^2 s/rad], ``significant_response`` (4 sqrt m0)
        [m, rad]; coordinates omega [rad/s], dof.

    Raises
    ------
    ValueError
        The scenario has no hydrodynamic database (``hydro``) or no sea (``waves``).
    """
    import xarray as xr

    from posmoor.environment.spectra import make_spectrum
    from posmoor.simulation.engine import resolve_vessel_and_database
    from posmoor.simulation.stability import analyse_scenario

    if added_mass not in ("database", "vessel"):
        raise ValueError(f"added_mass = {added_mass!r}; allowed: 'database' or 'vessel'")
    if scenario.waves.spectrum == "none" or scenario.waves.hs <= 0:
        raise ValueError(
            f"waves.spectrum = {scenario.waves.spectrum!r}, waves.hs = {scenario.waves.hs!r}: "
            "the RAO needs a sea state (a spectrum other than 'none' and hs > 0)"
        )
    vessel, db = resolve_vessel_and_database(scenario)
    if db is None:
        raise ValueError("hydro: the scenario's vessel has no hydrodynamic database")
    _, model = analyse_scenario(scenario)
    w = (
        np.linspace(max(db.omega[0], 0.02), db.omega[-1], 400)
        if omega is None
        else np.asarray(omega, float)
    )
    beta = np.deg2rad(scenario.waves.direction_deg - scenario.initial.angles_deg[2])
    Z = controller_impedance(model, w) if controller else None
    r = rao(
        db,
        vessel.M_RB,
        w,
        float(beta),
        damping_extra=vessel.D_L + model.D_mo,
        restoring=vessel.G,
        restoring_extra=model.G_mo,
        impedance_extra=Z,
        added_mass=vessel.M_A if added_mass == "vessel" else None,
    )
    S = make_spectrum(
        scenario.waves.spectrum, scenario.waves.hs, scenario.waves.tp, scenario.waves.gamma
    )(w)
    Sr = response_spectrum_from_rao(r, S)
    sig = 4.0 * np.sqrt(np.trapezoid(Sr, w, axis=0))
    dof = ["surge", "sway", "heave", "roll", "pitch", "yaw"]
    unit = ["m/m", "m/m", "m/m", "rad/m", "rad/m", "rad/m"]
    return xr.Dataset(
        {
            "rao": (
                ("omega", "dof"),
                np.abs(r),
                {"units": ", ".join(unit), "long_name": "RAO amplitude"},
            ),
            "rao_phase": (
                ("omega", "dof"),
                np.angle(r),
                {"units": "rad", "long_name": "RAO phase (lead on the elevation at CO)"},
            ),
            "wave_spectrum": (("omega",), S, {"units": "m2 s/rad", "long_name": "wave spectrum"}),
            "response_spectrum": (
                ("omega", "dof"),
                Sr,
                {
                    "units": "m2 s/rad (translations), rad2 s/rad (rotations)",
                    "long_name": "response spectrum",
                },
            ),
            "significant_response": (("dof",), sig, {"units": "m, rad", "long_name": "4 sqrt(m0)"}),
        },
        coords={"omega": ("omega", w, {"units": "rad/s"}), "dof": dof},
        attrs={
            "scenario": scenario.name,
            "relative_heading_deg": float(np.rad2deg(beta)),
            "controller": "linearised PID+RPD (true states)" if controller else "none",
            "mooring": "linearised about the still-water position",
            "added_mass": "A(omega) of the database" if added_mass == "database" else "vessel M_A",
        },
    )
