"""The built-in CyberRig I vessel files, built from the thesis numbers, reproducibly.

``cyberrig1-thesis`` (Appendix D matrices, errata 9 and 10, Froude-scaled entry by entry,
errata 12) and ``cyberrig1`` (the same calibrated to the decay tests of Tables 4.2 and 4.3,
errata 11 and 13). ``tools/make_vessels.py`` writes them into :data:`VESSEL_DIR`; the test
suite checks that the files there are what :func:`build` gives. It sits in the scenario layer
(it needs the vessel and the thrusters and writes the scenarios' built-in vessel files; it
was ``posmoor.vessel.builtin``, an upward import from the vessel to the thrusters).
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import numpy as np

from posmoor.constants import RHO_FRESH, RHO_SEA
from posmoor.thrusters.azimuth import ThrusterData, cyberrig1_thrusters
from posmoor.thrusters.config import UNIT_FIELDS
from posmoor.vessel.calibrate import calibrate
from posmoor.vessel.io import vessel_to_dict
from posmoor.vessel.model import Vessel, WindAreas
from posmoor.vessel.scaling import scale_vessel

#: where the built-in vessel files live (package data)
VESSEL_DIR = Path(__file__).resolve().parent / "vessels"
LAMBDA = 100.0  # thesis section 2.5.2
SQRT_LAMBDA = np.sqrt(LAMBDA)

# Thesis Table 4.2 (free-floating decay, model scale): damping ratio, period [s].
TABLE_4_2 = {"heave": (0.0152, 2.1994), "roll": (0.0597, 3.8488), "pitch": (0.0659, 3.8217)}
# Thesis Table 4.3 (moored decay, model scale, rows per errata 13): xi_1, xi_2 [1/m, 1/rad], T0.
# Sway damping was not measured; the thesis takes it equal to surge.
TABLE_4_3 = {
    "surge": (0.0649, 0.3347, 16.6436),
    "sway": (0.0649, 0.3347, 15.7633),
    "yaw": (0.0123, 1.0471, 13.9242),
}


def model_scale_vessel() -> Vessel:
    """CyberRig I at model scale 1:100 in tank water (Appendix D, errata 9 and 10)."""
    M_RB = np.diag([73.1, 73.1, 73.1, 1.2360, 1.2360, 13.7334])
    M_A = np.diag([21.6151, 21.6151, 70.6667, 5.0898, 5.0898, 2.9725])
    # 1-based (5,1), (4,2), (1,5), (2,4) of Appendix D; the WAMIT values are slightly
    # non-symmetric and are kept as published.
    M_A[4, 0], M_A[3, 1], M_A[0, 4], M_A[1, 3] = 2.5743, -2.5743, 2.5461, -2.5461
    D_L = np.diag([16.1482, 16.1481, 0.0319, 0.0, 0.0552, 3.2798])
    G = 1000.0 * np.diag([0.0, 0.0, 1.0284, 0.1622, 0.1622, 0.0])
    return Vessel(
        name="cyberrig1-model",
        mass=73.1,
        r_g=np.zeros(3),
        M_RB=M_RB,
        M_A=M_A,
        D_L=D_L,
        D_Q=np.zeros((6, 6)),
        G=G,
        rho=RHO_FRESH,
        scale=LAMBDA,
        hydro="cyberrig1",
        wind=None,
        draught=0.23,
    )


def wind_areas() -> tuple[WindAreas, dict]:
    """Full-scale wind areas of CyberRig I, estimated from its overall dimensions.

    Only L_oa = 118.5 m, B_oa = 95.4 m, the 23 m draught and a deck ~40 m above keel are
    trusted (errata 14). The above-water rig is built from blocks (centroid height above the
    waterline): 4 corner columns 14 m wide from the waterline to the deck underside at
    40 - 23 = 17 m, of which the 2 windward ones are counted (the leeward pair is shielded);
    a deck box 8 m deep over the full length/breadth (17-25 m); deckhouses and cranes 8 m high
    over half the length/breadth (25-33 m); a lattice derrick 12 m wide, 45 m high (33-78 m)
    with solidity 0.5. Blocks are summed without shape factors: the coefficient set
    (thesis eq. 2.11) carries those.
    """
    blocks = {  # name: (frontal area, lateral area, centroid height above waterline) [m^2, m]
        "columns": (2 * 14.0 * 17.0, 2 * 14.0 * 17.0, 8.5),
        "deck box": (95.4 * 8.0, 118.5 * 8.0, 21.0),
        "deckhouses": (0.5 * 95.4 * 8.0, 0.5 * 118.5 * 8.0, 29.0),
        "derrick": (0.5 * 12.0 * 45.0, 0.5 * 12.0 * 45.0, 55.5),
    }
    af = sum(b[0] for b in blocks.values())
    al = sum(b[1] for b in blocks.values())
    hf = sum(b[0] * b[2] for b in blocks.values()) / af
    hl = sum(b[1] * b[2] for b in blocks.values()) / al
    w = WindAreas(
        frontal_area=round(af, 1),
        lateral_area=round(al, 1),
        frontal_height=round(hf, 2),
        lateral_height=round(hl, 2),
        length_overall=118.5,
    )
    note = {
        "method": wind_areas.__doc__.split("\n\n")[1].replace("\n   ", "").strip(),
        "blocks_frontal_lateral_height": {k: [float(x) for x in v] for k, v in blocks.items()},
    }
    return w, note


def thruster_extras() -> dict:
    """``extras.thrusters``: the eight Appendix D azimuths at full scale, 4 MW units.

    Built from :func:`posmoor.thrusters.azimuth.cyberrig1_thrusters`, so the file and the code
    cannot drift apart: z = +23 m below the waterline in the z-down body frame (errata 23).
    """
    units = cyberrig1_thrusters()
    ref = ThrusterData(position=(0.0, 0.0, 0.0))
    return {
        "scale": 1.0,
        "rho": RHO_SEA,
        "unit": {k: getattr(ref, k) for k in UNIT_FIELDS},
        "units": [
            {"position": list(t.position), "alpha0_deg": float(np.degrees(t.alpha0))} for t in units
        ],
        "source": {
            "layout": "thesis Appendix D: x = [57, 52, -52, -57, -57, -52, 52, 57] m, y = [40, "
            "45, 45, 40, -40, -45, -45, -40] m, installed angles [0, pi/2, pi/2, pi, pi, "
            "-pi/2, -pi/2, 0]; z = +23 m (Appendix D writes -23 in its own convention; "
            "errata 23)",
            "unit": "4 MW azimuth of Smogeli (2006) / NTNU MarPowSim (references.md): D = 4 m, "
            "KT0 = 0.445, KQ0 = 0.0666, I_s = 25e3 kg m^2, P_max = 4 MW; reverse coefficients, "
            "motor lag, friction, speed and torque limits and the 2 rpm slewing rate are "
            "assumptions (posmoor.thrusters.azimuth.ThrusterData)",
            "max_thrust": "null: the bollard thrust the power and speed limits allow (509 kN)",
        },
    }


SOURCE_COMMON = {
    "mass": "Appendix D MRB_M(1,1) = 73.1 kg (rebuilt rig, errata 9), x rho_F/rho_M lambda^3",
    "r_g": "not given by the thesis; centre of gravity taken on the CO vertical in the "
    "waterplane (thesis section 2.4.1, r_g = 0)",
    "draught": "23 m operating draught (Table A.1, errata 14)",
    "rho": "sea water 1025 kg/m^3 (conventions.md; Appendix D rho_F)",
    "scale": "full scale; model is 1:100 (thesis section 2.5.2)",
    "M_RB": "Appendix D MRB_M = diag(73.1, 73.1, 73.1, 1.2360, 1.2360, 13.7334) (errata 9), "
    "Froude-scaled entry by entry (errata 12)",
    "M_A": "Appendix D MA_M = diag(21.6151, 21.6151, 70.6667, 5.0898, 5.0898, 2.9725) with "
    "MA(5,1) = 2.5743, MA(4,2) = -2.5743, MA(1,5) = 2.5461, MA(2,4) = -2.5461 (errata 10; "
    "slightly non-symmetric as published), scaled entry by entry (errata 12)",
    "D_L": "Appendix D D_M = diag(16.1482, 16.1481, 0.0319, 0, 0.0552, 3.2798), x lambda^2.5 "
    "(translation), lambda^4.5 (rotation) (errata 12)",
    "D_Q": "zero: the thesis matrices have no quadratic damping",
    "G": "Appendix D G_M = 1000 diag(0, 0, 1.0284, 0.1622, 0.1622, 0), x lambda^2 (heave), "
    "lambda^4 (roll, pitch) (errata 12)",
    "hydro": "cyberrig1 hydrodynamic database (built by the hydro issue)",
    "extras": "thrusters: the eight Appendix D azimuths with the 4 MW unit's data (see "
    "extras.thrusters.source)",
}


def build(log: Callable[[str], None] | None = None) -> dict[str, dict]:
    """The two vessel files as mappings, keyed by name.

    Parameters
    ----------
    log : callable, optional
        Receives the calibration report (text).

    Returns
    -------
    dict
        ``{"cyberrig1-thesis": ..., "cyberrig1": ...}``, what the YAML files hold.
    """
    model = model_scale_vessel()
    thesis = scale_vessel(model, LAMBDA, RHO_SEA)
    thesis.name = "cyberrig1-thesis"
    thesis.draught = 23.0  # 0.23 m x 100, written exactly
    wind, wind_note = wind_areas()
    thesis.wind = wind
    thesis.extras = dict(thesis.extras) | {"thrusters": thruster_extras()}
    thesis.source = dict(SOURCE_COMMON) | {
        "wind": wind_note,
        "scaling": thesis.source["scaling"],
        "warning": "these matrices contradict the decay tests (errata 11): roll period "
        "12.4 s against 38.5 s measured; use cyberrig1 for simulation",
    }
    thesis_desc = (
        "CyberRig I (1:100 semi-submersible model, NTNU MCLab) at full scale: the thesis "
        "Appendix D matrices, Froude-scaled entry by entry (errata 12), uncalibrated."
    )

    periods = {k: SQRT_LAMBDA * T for k, (_, T) in TABLE_4_2.items()}
    damping = {k: xi for k, (xi, _) in TABLE_4_2.items()}
    damping |= {k: xi1 for k, (xi1, _, _) in TABLE_4_3.items()}
    moored = {k: SQRT_LAMBDA * T for k, (_, _, T) in TABLE_4_3.items()}
    quad = {k: xi2 for k, (_, xi2, _) in TABLE_4_3.items()}
    cal, report = calibrate(
        thesis, periods, damping, moored_periods=moored, quadratic=quad, quadratic_scale=LAMBDA
    )
    cal.name = "cyberrig1"
    cal.source = dict(cal.source) | {
        "M_RB": SOURCE_COMMON["M_RB"] + "; I44, I55 calibrated to Table 4.2 roll/pitch "
        "periods (see calibration)",
        "M_A": SOURCE_COMMON["M_A"] + "; A33 calibrated to the Table 4.2 heave period",
        "D_L": "calibrated: heave, roll, pitch to Table 4.2 damping ratios (free-floating "
        "modes); surge, sway (= surge, thesis), yaw to Table 4.3 xi_1 at the moored periods",
        "D_Q": "calibrated: surge, sway, yaw to Table 4.3 xi_2 (Steen 2012 convention "
        "xi_eq = xi_1 + xi_2 x_a, x_a in model-scale m / rad); roll, pitch quadratic terms "
        "of Table 4.3 not used (Table 4.2 linear ratios are the free-floating measurement)",
        "tables": {
            "4.2": {k: list(v) for k, v in TABLE_4_2.items()},
            "4.3": {k: list(v) for k, v in TABLE_4_3.items()},
        },
        "warning": "the mooring stiffness in calibration.mooring_stiffness_diag only realises "
        "the Table 4.3 periods for the calibration; the scenario's mooring supplies its own",
    }
    cal_desc = (
        "CyberRig I at full scale, calibrated to the decay tests (Tables 4.2, 4.3; errata 11, "
        "13): the default vessel."
    )
    if log is not None:
        log(report)
    return {
        "cyberrig1-thesis": _round(vessel_to_dict(thesis, thesis_desc)),
        "cyberrig1": _round(vessel_to_dict(cal, cal_desc)),
    }


def _round(obj, sig: int = 12):
    """Round floats to ``sig`` significant digits, so that the files read 74927500.0 and not
    the binary noise of 73.1 x 1.025e6 (1e-12 relative: far below any tolerance)."""
    if isinstance(obj, dict):
        return {k: _round(v, sig) for k, v in obj.items()}
    if isinstance(obj, list):
        return [_round(v, sig) for v in obj]
    if isinstance(obj, float) and obj != 0.0 and np.isfinite(obj):
        return float(f"{obj:.{sig}g}")
    return obj
