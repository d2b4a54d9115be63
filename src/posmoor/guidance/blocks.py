"""The guidance blocks a scenario asks for (the reference model is built with the controller)."""

from __future__ import annotations

from posmoor.guidance.setpoint_chasing import SetpointChasingBlock, validate

#: Signals this package's blocks can produce, and what in a scenario switches them on.
PROVIDES = {
    "eta_d": "the reference model (control.mode other than passive)",
    "nu_d": "the reference model (control.mode other than passive)",
    "eta_r": "setpoint chasing (setpoint_chasing: {...})",
    "setpoint": "setpoint chasing (setpoint_chasing: {...})",
    "line_tension_allowance": "setpoint chasing (setpoint_chasing: {...})",
    "line_index_scale": "setpoint chasing (setpoint_chasing: {...})",
}


def _feedback(scenario) -> str:
    ctl = scenario.control
    return "eta" if ctl is not None and ctl.feedback == "true-state" else "eta_hat"


def scenario_blocks(scenario, plant) -> list:
    """The setpoint-chasing block when the scenario has ``setpoint_chasing`` (else none)."""
    cfg = scenario.setpoint_chasing
    if cfg is None:
        return []
    validate(cfg, scenario)  # window vs the sea state, sample time vs dt
    w = scenario.waves
    tp = float(w.tp) if (w.spectrum != "none" and w.hs > 0.0) else None
    return [SetpointChasingBlock(cfg, plant.mooring_system, tp, position_input=_feedback(scenario))]
