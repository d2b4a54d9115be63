"""Running one scenario for a study, and the thrust energy of its record.

:func:`run_keeping_partial` keeps what a diverging run produced up to its last checkpoint (a
study tables the diverged case instead of losing it); :func:`thrust_energy` gives the energy
figures the reliability study compares across control modes: the recorded shaft power when
the thrusters are simulated, the mechanical power of the load and a bollard power proxy of
the horizontal demand otherwise.
"""

from __future__ import annotations

import numpy as np

from posmoor.thrusters.azimuth import ThrusterData
from posmoor.thrusters.power import equal_share_power

__all__ = ["run_keeping_partial", "thrust_energy"]

J_PER_MWH = 3.6e9


def run_keeping_partial(scenario) -> tuple[object, str | None]:
    """Run a scenario; if it diverges, return its last checkpoint and the diagnosis.

    Parameters
    ----------
    scenario : posmoor.scenario.models.Scenario

    Returns
    -------
    (Results, str or None)
        The results (complete, or up to the last checkpoint before the divergence) and the
        divergence message (None when the run completed).

    Raises
    ------
    SimulationDiverged
        The run diverged before its first checkpoint: there is nothing to keep.
    """
    from posmoor.simulation.engine import Simulation, SimulationDiverged

    partial: list = []
    try:
        return Simulation(scenario).run(checkpoint=partial.append), None
    except SimulationDiverged as err:
        if not partial:
            raise
        return partial[-1], str(err)


def thrust_energy(ds, unit: ThrusterData, n_thrusters: int) -> dict[str, float]:
    """Energy and mean power of the thrust in a results dataset.

    Parameters
    ----------
    ds : xarray.Dataset
        Results: ``time``, ``nu``; ``power`` (per thruster, when thrusters are simulated);
        ``tau_thrusters_cmd`` or ``tau_thrusters`` (the load on the rig). NaNs count as 0.
    unit : ThrusterData
        The unit of the bollard proxy (``thrusters.power.equal_share_power``).
    n_thrusters : int
        Units sharing the horizontal load.

    Returns
    -------
    dict
        ``energy_recorded`` [MWh], ``power_recorded_mean`` [MW] (with ``power``);
        ``energy_mech`` = integral of ``|tau . nu|`` [MWh], ``energy_prop`` = integral of the
        bollard proxy [MWh], ``power_prop_mean`` [MW], ``thrust_mean`` = mean horizontal
        thrust magnitude [MN] (all 0 without a thrust record).
    """
    t = np.asarray(ds.time.values, dtype=float)
    row: dict[str, float] = {}
    if "power" in ds:
        pw = np.nan_to_num(np.asarray(ds.power.sum("thruster").values, dtype=float))
        row["energy_recorded"] = float(np.trapezoid(pw, t) / J_PER_MWH)
        row["power_recorded_mean"] = float(np.mean(pw) / 1e6)
    name = "tau_thrusters_cmd" if "tau_thrusters_cmd" in ds else "tau_thrusters"
    if name not in ds:
        row.update(energy_mech=0.0, energy_prop=0.0, power_prop_mean=0.0, thrust_mean=0.0)
        return row
    tau = np.nan_to_num(np.asarray(ds[name].values, dtype=float))
    nu = np.asarray(ds.nu.values, dtype=float)
    p_mech = np.abs(np.sum(tau * nu, axis=1))
    p_prop = equal_share_power(tau, unit, n_thrusters)
    row["energy_mech"] = float(np.trapezoid(p_mech, t) / J_PER_MWH)
    row["energy_prop"] = float(np.trapezoid(p_prop, t) / J_PER_MWH)
    row["power_prop_mean"] = float(np.mean(p_prop) / 1e6)
    row["thrust_mean"] = float(np.mean(np.hypot(tau[:, 0], tau[:, 1])) / 1e6)
    return row
