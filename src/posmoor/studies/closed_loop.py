"""Measures of the closed-loop study (docs/closed-loop-study.md) that apply to any run.

Where the thrusters put energy in the roll/pitch resonance band and how far the observer's
velocity lags the true one (:func:`resonance_energy_flow`), and the damping ratio of a mode
pair followed along a gain path of the linear closed-loop model
(:func:`tracked_damping_ratio`). The study's notebook ``studies/closed-loop-study.md`` runs
the scenarios (:mod:`posmoor.studies.closed_loop_runs`) and tables them.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from posmoor.analysis.signals import band_power, transfer_at

__all__ = ["band_series", "resonance_energy_flow", "tracked_damping_ratio"]


def band_series(ds) -> dict[str, tuple[NDArray[np.float64], str]]:
    """Signals of a results dataset whose band content the study tabulates.

    Parameters
    ----------
    ds : xarray.Dataset
        Results (``eta``; ``tau_demand``, ``tau_thrusters`` when recorded).

    Returns
    -------
    dict
        Name -> (values, unit): surge, sway [m]; roll, pitch [deg]; X, Y demanded and
        delivered [kN] when present.
    """
    out = {}
    for dof in ("surge", "sway"):
        out[dof] = (ds.eta.sel(dof=dof).values, "m")
    for dof in ("roll", "pitch"):
        out[dof] = (np.rad2deg(ds.eta.sel(dof=dof).values), "deg")
    if "tau_demand" in ds:
        out["X demand"] = (ds.tau_demand.sel(dof="surge").values / 1e3, "kN")
        out["Y demand"] = (ds.tau_demand.sel(dof="sway").values / 1e3, "kN")
    if "tau_thrusters" in ds:
        out["X delivered"] = (ds.tau_thrusters.sel(dof="surge").values / 1e3, "kN")
        out["Y delivered"] = (ds.tau_thrusters.sel(dof="sway").values / 1e3, "kN")
    return out


def resonance_energy_flow(
    ds,
    keep: NDArray[np.bool_],
    natural_periods: dict[str, float],
    lever_arm: float,
    band: tuple[float, float] = (0.1, 0.25),
) -> dict[str, float]:
    """Energy the thrusters put into roll and pitch in their resonance band; observer lag.

    The delivered horizontal thrust at depth l_z below CO gives the roll and pitch moments
    ``K = -l_z Y``, ``M = +l_z X`` (thesis eq. 3.33, errata 23); their mean power on the roll
    and pitch rates inside ``band`` is ``analysis.signals.band_power`` (positive: energy
    INTO the mode). The lag of the observer's surge / sway velocity behind the true one at the
    pitch / roll natural frequency (the PID's D-term acts on it) is ``transfer_at``'s phase.

    Parameters
    ----------
    ds : xarray.Dataset
        Results with ``nu``; ``tau_thrusters`` (else all NaN) and ``nu_hat`` (else NaN lags).
    keep : (n,) bool array
        Samples used (e.g. after the start-up transient).
    natural_periods : dict
        ``"roll"`` and ``"pitch"`` natural periods (``Plant.natural_periods``). [s]
    lever_arm : float
        Thruster depth l_z below CO (``thrusters.rig.thruster_depth``). [m]
    band : (float, float)
        Roll/pitch resonance band. [rad/s]

    Returns
    -------
    dict
        ``pitch_power_from_thrust_kW``, ``roll_power_from_thrust_kW`` [kW],
        ``surge_velocity_lag_deg``, ``sway_velocity_lag_deg`` [deg].
    """
    out = {
        "pitch_power_from_thrust_kW": math.nan,
        "roll_power_from_thrust_kW": math.nan,
        "surge_velocity_lag_deg": math.nan,
        "sway_velocity_lag_deg": math.nan,
    }
    if "tau_thrusters" not in ds:
        return out
    t = ds.time.values[keep]
    pitch_moment = lever_arm * ds.tau_thrusters.sel(dof="surge").values[keep]
    roll_moment = -lever_arm * ds.tau_thrusters.sel(dof="sway").values[keep]
    q, p = ds.nu.sel(dof="pitch").values[keep], ds.nu.sel(dof="roll").values[keep]
    out["pitch_power_from_thrust_kW"] = band_power(t, pitch_moment, q, *band) / 1e3
    out["roll_power_from_thrust_kW"] = band_power(t, roll_moment, p, *band) / 1e3
    if "nu_hat" in ds:
        segment = (min(2048, int(keep.sum())) + 0.5) * float(t[1] - t[0])
        for i, dof, mode in ((0, "surge", "pitch"), (1, "sway", "roll")):
            wn = 2 * np.pi / natural_periods[mode]
            _, lag = transfer_at(
                t, ds.nu.values[keep, i], ds.nu_hat.values[keep, i], wn, segment=segment
            )
            out[f"{dof}_velocity_lag_deg"] = lag
    return out


def tracked_damping_ratio(
    model, D_dir: NDArray[np.float64], s_end: float, dof: str, hook=None, steps: int = 20
) -> float:
    """Damping ratio of the ``dof`` mode pair at ``D_rpd = s_end D_dir``, followed from s = 0.

    Roll and pitch have almost the same frequency, so naming the modes at each gain could swap
    them; instead the pair is followed along ``s`` in ``steps`` steps, among the eigenvalues
    that the gain moves (those not already in the loop without it), by nearest neighbour from
    the pair's eigenvalue at s = 0. ``zeta = -Re(lambda) / |lambda|``.

    Parameters
    ----------
    model : posmoor.control.stability.StabilityModel
        Linear closed-loop model.
    D_dir : (2, 2) or (6, 6) array
        Direction of the RPD gain (``StabilityModel.build``'s ``D_rpd`` at s = 1).
    s_end : float
        Gain scale at which the ratio is wanted. [-]
    dof : {"roll", "pitch"}
    hook : optional
        Observer passed to ``StabilityModel.build``.
    steps : int
        Continuation steps.

    Returns
    -------
    float
        zeta. [-]
    """
    cl0 = model.build(D_rpd=0 * D_dir, observer=hook)
    lam = cl0.mode(dof).eigenvalue
    if s_end == 0.0:
        return float(-lam.real / abs(lam))
    ev0 = np.linalg.eigvals(cl0.A)
    for s in np.linspace(0.0, s_end, steps + 1)[1:]:
        ev = np.linalg.eigvals(model.build(D_rpd=s * D_dir, observer=hook).A)
        moved = [e for e in ev if e.imag > 0 and np.min(np.abs(ev0 - e)) > 1e-7 * abs(e)]
        lam = min(moved, key=lambda e: abs(e - lam))
    return float(-lam.real / abs(lam))
