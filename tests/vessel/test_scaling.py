"""Froude scaling with the density ratio (thesis eq. 2.39, errata 12)."""

from __future__ import annotations

import numpy as np
import pytest

from posmoor.constants import GRAVITY, RHO_FRESH, RHO_SEA
from posmoor.hydro.database import HydroDatabase
from posmoor.vessel import linear_periods, load_vessel
from posmoor.vessel.model import Vessel, WindAreas, rigid_body_mass
from posmoor.vessel.scaling import (
    matrix_exponents,
    scale_factor,
    scale_hydro,
    scale_matrix,
    scale_vector,
    scale_vessel,
)

LAM = 100.0
RR = RHO_SEA / RHO_FRESH


def _random_vessel(rng: np.random.Generator, scale: float = 100.0) -> Vessel:
    mats = {k: rng.uniform(-1, 1, (6, 6)) + 10 * np.eye(6) for k in ("M_A", "D_L", "D_Q", "G")}
    return Vessel(
        name="random",
        mass=73.1,
        r_g=rng.uniform(-0.1, 0.1, 3),
        M_RB=rigid_body_mass(73.1, np.array([0.0, 0.0, 0.05]), np.diag([1.2, 1.3, 13.7])),
        rho=RHO_FRESH,
        scale=scale,
        wind=WindAreas(0.19, 0.22, 0.24, 0.25, 1.185),
        draught=0.23,
        **mats,
    )


def test_scalar_factors_match_thesis_eq_2_39():
    # Eq. 2.39b-g with lambda = 100 and rho 1000 -> 1025.
    assert scale_factor("mass", LAM, RR) == pytest.approx(1.025e6, rel=1e-14)
    assert scale_factor("force", LAM, RR) == pytest.approx(1.025e6, rel=1e-14)
    assert scale_factor("moment", LAM, RR) == pytest.approx(1.025e8, rel=1e-14)
    assert scale_factor("time", LAM) == pytest.approx(10.0, rel=1e-14)
    assert scale_factor("velocity", LAM) == pytest.approx(10.0, rel=1e-14)
    assert scale_factor("acceleration", LAM) == 1.0
    assert scale_factor("angle", LAM) == 1.0
    assert scale_factor("frequency", LAM) == pytest.approx(0.1, rel=1e-14)
    assert scale_factor("power", LAM, RR) == pytest.approx(1.025 * 100**3.5, rel=1e-14)
    assert scale_factor("area", LAM) == pytest.approx(1e4)
    assert scale_factor("volume", LAM) == pytest.approx(1e6)


def test_unknown_kind_and_bad_lambda_are_rejected_with_the_allowed_values():
    with pytest.raises(ValueError, match="allowed"):
        scale_factor("speed", LAM)
    with pytest.raises(ValueError, match="lambda"):
        scale_factor("length", -1.0)


def test_errata_12_exponents_of_specific_entries():
    ones = np.ones((6, 6))
    M = scale_matrix(ones, LAM, 1.0, "mass")
    D = scale_matrix(ones, LAM, 1.0, "linear_damping")
    G = scale_matrix(ones, LAM, 1.0, "restoring")
    assert M[4, 4] == pytest.approx(LAM**5, rel=1e-14)  # M55: lambda^5, not Appendix D's ^4
    assert M[0, 4] == pytest.approx(LAM**4, rel=1e-14)  # coupling MA15: lambda^4, not ^3
    assert M[4, 0] == pytest.approx(LAM**4, rel=1e-14)
    assert M[0, 0] == pytest.approx(LAM**3, rel=1e-14)
    assert D[3, 3] == pytest.approx(LAM**4.5, rel=1e-14)  # D44: lambda^4.5, not ^3.5
    assert G[3, 3] == pytest.approx(LAM**4, rel=1e-14)  # G44: lambda^4, not ^3
    assert G[2, 2] == pytest.approx(LAM**2, rel=1e-14)
    # The density ratio multiplies every entry once.
    assert scale_matrix(ones, LAM, RR, "mass")[4, 4] == pytest.approx(RR * LAM**5, rel=1e-14)


def test_quadratic_damping_exponent_is_dimensionally_right():
    # load_i = D_Q[i, j] |nu_j| nu_j: load ~ lam^(3 + r_i), nu_j^2 ~ lam^(1 - 2 r_j).
    E = matrix_exponents("quadratic_damping")
    r = np.array([0, 0, 0, 1, 1, 1])
    assert np.array_equal(E, 3 + r[:, None] - (1 - 2 * r[None, :]))
    assert E[0, 0] == 2.0  # kg/m ~ rho L^2
    assert E[3, 3] == 5.0  # kg m^2 ~ rho L^5
    assert E[0, 4] == 4.0 and E[4, 0] == 3.0  # not symmetric
    # Check through the load itself: scaled D_Q times scaled velocities = scaled load.
    rng = np.random.default_rng(1)
    DQ = rng.uniform(0, 1, (6, 6))
    nu = rng.uniform(-1, 1, 6)
    load = DQ @ (np.abs(nu) * nu)
    # Velocities: translation lam^0.5, rotation lam^-0.5.
    nu_f = nu * np.where(r == 0, LAM**0.5, LAM**-0.5)
    load_f = scale_matrix(DQ, LAM, RR, "quadratic_damping") @ (np.abs(nu_f) * nu_f)
    np.testing.assert_allclose(load_f, scale_vector(load, LAM, RR, 3.0), rtol=1e-13)


def test_vessel_round_trip_is_identity():
    v = _random_vessel(np.random.default_rng(0))
    full = scale_vessel(v, LAM, RHO_SEA)
    back = scale_vessel(full, 1.0 / LAM, RHO_FRESH)
    assert full.scale == pytest.approx(1.0) and back.scale == pytest.approx(100.0)
    assert full.rho == RHO_SEA and back.rho == RHO_FRESH
    for name in ("M_RB", "M_A", "D_L", "D_Q", "G", "r_g"):
        np.testing.assert_allclose(getattr(back, name), getattr(v, name), rtol=1e-12, atol=0)
    assert back.mass == pytest.approx(v.mass, rel=1e-12)
    assert back.draught == pytest.approx(v.draught, rel=1e-12)
    assert back.wind.lateral_area == pytest.approx(v.wind.lateral_area, rel=1e-12)
    assert full.wind.frontal_area == pytest.approx(0.19 * LAM**2, rel=1e-12)
    assert full.wind.frontal_height == pytest.approx(0.24 * LAM, rel=1e-12)
    assert full.mass == pytest.approx(73.1 * 1.025e6, rel=1e-12)
    assert len(back.source["scaling"]) == 2


def test_natural_periods_scale_with_sqrt_lambda():
    full = load_vessel("cyberrig1")
    model = scale_vessel(full, 1.0 / LAM, RHO_FRESH)
    Tf, Tm = linear_periods(full), linear_periods(model)
    assert set(Tf) == {"heave", "roll", "pitch"}
    for dof in Tf:
        assert Tf[dof] / Tm[dof] == pytest.approx(np.sqrt(LAM), rel=1e-12)
    # Table 4.2 is model scale: the calibrated vessel taken back to 1:100 reproduces it.
    assert Tm["roll"] == pytest.approx(3.8488, rel=1e-6)


def _box_rig(rho: float, L: float, B: float, T: float, GM: float, zg: float):
    """First-principles mass and restoring of a box barge: M_RB (eq. 2.25a), G (eq. 2.27)."""
    m = rho * L * B * T
    inertia = m * np.diag([(B**2 + T**2) / 12, (L**2 + T**2) / 12, (L**2 + B**2) / 12])
    M = rigid_body_mass(m, np.array([0.0, 0.0, zg]), inertia)
    G = np.diag([0.0, 0.0, rho * GRAVITY * L * B, m * GRAVITY * GM, m * GRAVITY * GM, 0.0])
    return M, G


def test_dimensional_check_forces_lambda3_moments_lambda4():
    # A box rig built from its dimensions at both scales must agree with scale_matrix.
    Mm, Gm = _box_rig(RHO_FRESH, 0.845, 0.845, 0.23, 0.02, 0.05)
    Mf, Gf = _box_rig(RHO_SEA, 84.5, 84.5, 23.0, 2.0, 5.0)
    np.testing.assert_allclose(scale_matrix(Mm, LAM, RR, "mass"), Mf, rtol=1e-12)
    np.testing.assert_allclose(scale_matrix(Gm, LAM, RR, "restoring"), Gf, rtol=1e-12)
    assert Mf[0, 4] != 0  # the m z_g coupling is exercised (lambda^4)
    # The restoring load of a Froude-similar displacement (heave x lam, roll angle kept).
    eta_m = np.array([0.0, 0.0, 0.01, 0.05, 0.0, 0.0])
    eta_f = eta_m * np.array([LAM, LAM, LAM, 1, 1, 1])
    ratio = (Gf @ eta_f)[[2, 3]] / (Gm @ eta_m)[[2, 3]]
    assert ratio[0] == pytest.approx(RR * LAM**3, rel=1e-12)  # force
    assert ratio[1] == pytest.approx(RR * LAM**4, rel=1e-12)  # moment


def test_pendulum_period_scales_with_sqrt_lambda():
    # A compound pendulum: I = m l^2 about the pivot (lambda^5), restoring m g l (lambda^4).
    m, l = 2.0, 0.3
    T_m = 2 * np.pi * np.sqrt(m * l**2 / (m * GRAVITY * l))
    I_f = m * l**2 * scale_factor("inertia", LAM, RR)
    K_f = scale_matrix(np.diag([0, 0, 0, m * GRAVITY * l, 0, 0]), LAM, RR, "restoring")[3, 3]
    T_f = 2 * np.pi * np.sqrt(I_f / K_f)
    assert T_f / T_m == pytest.approx(scale_factor("time", LAM), rel=1e-12)
    assert T_f == pytest.approx(2 * np.pi * np.sqrt(l * LAM / GRAVITY), rel=1e-12)


def _hydro(rng: np.random.Generator) -> HydroDatabase:
    nw, nb = 5, 3
    return HydroDatabase(
        omega=np.linspace(1.0, 10.0, nw),
        heading=np.linspace(0, np.pi, nb),
        added_mass=rng.uniform(0, 1, (nw, 6, 6)),
        damping=rng.uniform(0, 1, (nw, 6, 6)),
        restoring=np.diag(rng.uniform(1, 2, 6)),
        excitation=rng.uniform(-1, 1, (nw, nb, 6)) + 1j * rng.uniform(-1, 1, (nw, nb, 6)),
        drift=rng.uniform(-1, 1, (nw, nb, 6)),
        added_mass_inf=rng.uniform(0, 1, (6, 6)),
        rho=RHO_FRESH,
        water_depth=1.5,
        displaced_volume=0.07,
    )


def test_hydro_scaling_exponents_and_round_trip():
    db = _hydro(np.random.default_rng(2))
    f = scale_hydro(db, LAM, RHO_SEA)
    np.testing.assert_allclose(f.omega, db.omega / 10.0, rtol=1e-14)
    assert f.added_mass[0, 4, 4] / db.added_mass[0, 4, 4] == pytest.approx(RR * LAM**5)
    assert f.added_mass[0, 0, 4] / db.added_mass[0, 0, 4] == pytest.approx(RR * LAM**4)
    assert f.damping[0, 3, 3] / db.damping[0, 3, 3] == pytest.approx(RR * LAM**4.5)
    assert f.restoring[3, 3] / db.restoring[3, 3] == pytest.approx(RR * LAM**4)
    # Excitation per unit amplitude: force/m ~ lam^2, moment/m ~ lam^3; phases kept.
    assert f.excitation[1, 1, 0] / db.excitation[1, 1, 0] == pytest.approx(RR * LAM**2)
    assert f.excitation[1, 1, 5] / db.excitation[1, 1, 5] == pytest.approx(RR * LAM**3)
    assert f.drift[1, 1, 0] / db.drift[1, 1, 0] == pytest.approx(RR * LAM)
    assert f.drift[1, 1, 4] / db.drift[1, 1, 4] == pytest.approx(RR * LAM**2)
    assert f.water_depth == pytest.approx(150.0) and f.displaced_volume == pytest.approx(7e4)
    back = scale_hydro(f, 1 / LAM, RHO_FRESH)
    for name in ("omega", "added_mass", "damping", "restoring", "excitation", "drift"):
        np.testing.assert_allclose(getattr(back, name), getattr(db, name), rtol=1e-12)
    assert back.added_mass_zero is None
