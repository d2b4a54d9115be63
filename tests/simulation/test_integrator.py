"""The plant kernel's numerics: kinetic-energy conservation and the RK4 convergence order."""

import numpy as np

from posmoor.vessel.model import coriolis_added, coriolis_rb, rigid_body_mass

from .plant_helpers import free_integrate


def _rig():
    """A 75 000 t rig-like body with an off-centre CG and symmetric added-mass couplings."""
    m = 7.49e7
    M_RB = rigid_body_mass(
        m, np.array([0.5, -0.3, -2.0]), np.diag([4.0e11, 4.2e11, 2.0e11]) + 1e9 * np.ones((3, 3))
    )
    M_A = np.diag([2.2e7, 2.2e7, 7.2e7, 5.2e10, 5.2e10, 3.0e10])
    M_A[0, 4] = M_A[4, 0] = 2.6e8
    M_A[1, 3] = M_A[3, 1] = -2.6e8
    return M_RB, M_A


def test_coriolis_matrices_are_skew_symmetric():
    M_RB, M_A = _rig()
    nu = np.array([0.3, -0.2, 0.1, 0.01, -0.02, 0.03])
    for C in (coriolis_rb(M_RB, nu), coriolis_added(M_A, nu)):
        np.testing.assert_allclose(C + C.T, 0.0, atol=1e-6 * np.abs(C).max())
        assert abs(nu @ C @ nu) < 1e-9 * np.abs(C).max()


def test_kinetic_energy_conserved_without_damping_waves_or_mooring():
    M_RB, M_A = _rig()
    Z = np.zeros((6, 6))
    x0 = np.zeros(12)
    x0[6:] = [0.5, -0.3, 0.2, 0.02, -0.015, 0.03]
    t, x = free_integrate(M_RB, M_A, Z, Z, Z, x0, 0.1, 10000, stride=100)
    M = M_RB + M_A
    T = 0.5 * np.einsum("ni,ij,nj->n", x[:, 6:], M, x[:, 6:])
    assert t[-1] == 1000.0
    rel = np.max(np.abs(T - T[0])) / T[0]
    assert rel < 1e-6, rel
    # the motion really exercised the Coriolis terms: angular velocity changed direction
    assert np.max(np.abs(x[:, 9:] - x[0, 9:])) > 1e-3


def test_rk4_observed_order_on_a_free_decay():
    M_RB, M_A = _rig()
    D_L = np.diag([1e5, 1e5, 2e6, 1e8, 1e8, 1e7])
    D_Q = np.diag([1e6, 1e6, 1e7, 0, 0, 1e9])
    G = np.diag([0.0, 0.0, 1.05e7, 1.66e10, 1.66e10, 0.0])
    G_mo = np.diag([1.1e5, 1.2e5, 0.0, 0.0, 0.0, 6e7])
    x0 = np.zeros(12)
    x0[:6] = [10.0, -5.0, 2.0, 0.05, -0.04, 0.03]
    T_end = 200.0
    errs = []
    ref = free_integrate(M_RB, M_A, D_L, D_Q, G, x0, 0.0125, int(T_end / 0.0125), G_mo)[1][-1]
    dts = [0.8, 0.4, 0.2]
    for dt in dts:
        xe = free_integrate(M_RB, M_A, D_L, D_Q, G, x0, dt, int(round(T_end / dt)), G_mo)[1][-1]
        errs.append(np.linalg.norm((xe - ref)[:6] / np.maximum(np.abs(x0[:6]), 1e-3)))
    orders = np.log2(np.array(errs[:-1]) / np.array(errs[1:]))
    print("RK4 errors", errs, "observed orders", orders)
    assert np.all(orders >= 3.5), orders
