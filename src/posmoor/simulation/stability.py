"""Stability report of a scenario's control design: builds the plant, designs the control
and analyses the linear closed loop (:mod:`posmoor.control.stability`).

It sits above the plant builder because it needs the scenario's plant; the linear model
itself is control design.
"""

from __future__ import annotations

import numpy as np

from posmoor.control.blocks import design_control
from posmoor.control.config import ControlConfig, RPDConfig
from posmoor.control.stability import StabilityModel, definiteness, rpd_verdict
from posmoor.simulation.plant import build_plant


def analyse_scenario(
    scenario, velocity_amplitude: float = 0.0, thruster_time_constant: float = 0.0
) -> tuple[dict, StabilityModel]:
    """Stability report of a scenario's control (or the default PID+RPD design if passive).

    Returns
    -------
    (report, model)
        ``report`` is JSON-ready: modes, D_total/G_total definiteness (thesis eq. 3.30-3.38),
        the RPD verdict and the gains.
    """
    sc = scenario.model_copy(deep=True)
    sc.waves.spectrum = "none"
    sc.wind.gusts = False
    plant = build_plant(sc, 1)
    cfg = getattr(scenario, "control", None)
    notes = []
    if cfg is None or cfg.mode == "passive":
        notes.append(
            "the scenario has no active control: the default pid+rpd design is "
            "analysed (rate source: true states)"
        )
        cfg = ControlConfig(
            mode="pid+rpd" if plant.mooring is not None else "dp", rpd=RPDConfig(rate_source="true")
        )
        if sc.scale != 1.0:
            cfg = cfg.froude_scaled(sc.scale)
            notes.append(f"default design Froude-scaled to 1:{sc.scale:g}")
    design = design_control(cfg, sc, plant)
    model = StabilityModel.from_design(design, plant.vessel)
    # RPD gains for the verdict: the design's, or what pid+rpd would use
    if cfg.rpd_on:
        D_rpd = design.D_rpd
    else:
        alt = cfg.model_copy(
            update={"mode": "pid+rpd", "rpd": cfg.rpd.model_copy(update={"rate_source": "true"})}
        )
        D_rpd = (
            design_control(alt, sc, plant).D_rpd if plant.mooring is not None else np.zeros((3, 2))
        )
        notes.append("mode without RPD: the verdict uses the gains pid+rpd would have")
    kw = {
        "velocity_amplitude": velocity_amplitude,
        "thruster_time_constant": thruster_time_constant,
    }
    cl = model.build(**kw)
    cl0 = model.build(D_rpd=np.zeros((3, 2)), **kw)
    verdict = rpd_verdict(model, D_rpd[0, 1], D_rpd[1, 0], **kw)
    report = {
        "scenario": scenario.name,
        "mode": cfg.mode,
        "notes": notes,
        "thruster_depth_m": design.l_z,
        "gains": {
            "Kp": np.diag(design.pid.Kp).tolist(),
            "Kd": np.diag(design.pid.Kd).tolist(),
            "Ki": np.diag(design.pid.Ki).tolist(),
            "Kp3": np.diag(design.pid.Kp3).tolist(),
            "d_xq": float(D_rpd[0, 1]),
            "d_yp": float(D_rpd[1, 0]),
        },
        "stable": cl.stable,
        "modes": [m.to_dict() for m in cl.modes],
        "modes_without_rpd": [m.to_dict() for m in cl0.modes],
        "D_total": definiteness(cl.D_total),
        "G_total": definiteness(cl.G_total),
        "rpd": verdict,
        "linearisation": {
            "velocity_amplitude": velocity_amplitude,
            "thruster_time_constant_s": thruster_time_constant,
            "observer": "none (true states)",
        },
    }
    return report, model
