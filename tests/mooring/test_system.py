"""Spread mooring system against MoorPy (a free body in its z-up, y-port frame), against its own
finite differences, and against analytic facts (symmetry, linear offsets, equilibrium)."""

import math
import os
import warnings

import numpy as np
import pytest

from posmoor.mooring.layouts import load_layout
from posmoor.mooring.system import (
    MOORPY_FLIP,
    MooringWarning,
    _rot_small,
    moorpy_set_position,
    spread_force_kernel,
    to_moorpy,
)
from posmoor.vessel.kinematics import Rzyx

os.environ.setdefault("PYTHONBREAKPOINT", "0")
pytest.importorskip("moorpy")

FLIP = MOORPY_FLIP
# MoorPy 1.3's Line.staticSolve overwrites the seabed friction with 0 whenever the anchor is on
# the seabed (cb = -depth - z_anchor), so a MoorPy System is frictionless: compare with the same.
FRICTIONLESS = {
    "north-sea": {"kind": "studless_chain", "d": 0.084, "grade": "R4", "seabed_friction": 0.0},
    "thesis": {"kind": "studless_chain", "d": 0.080, "grade": "R4", "seabed_friction": 0.0},
}
OFFSETS = {
    "surge": [np.array([s, 0, 0, 0, 0, 0.0]) for s in (-15.0, -5.0, 5.0, 12.0)],
    "sway": [np.array([0, s, 0, 0, 0, 0.0]) for s in (-12.0, -4.0, 6.0, 14.0)],
    "yaw": [np.array([0, 0, 0, 0, 0, math.radians(a)]) for a in (-8.0, -2.0, 3.0, 10.0)],
}


def quiet_layout(name, **kw):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", MooringWarning)
        return load_layout(name, **kw)


@pytest.fixture(scope="module", params=["north-sea", "thesis"])
def pair(request):
    system = quiet_layout(request.param, line_type=FRICTIONLESS[request.param])
    return system, to_moorpy(system, body_type=-1)


def moorpy_state(ms, eta):
    moorpy_set_position(ms, eta)
    f = ms.bodyList[0].getForces(lines_only=True) * FLIP
    K = FLIP[:, None] * ms.getCoupledStiffnessA(lines_only=True) * FLIP[None, :]
    t = np.array([line.TB for line in ms.lineList])
    return f, K, t


def rel(a, b):
    return np.max(np.abs(a - b)) / np.max(np.abs(b))


def test_pretensions_and_stiffness_at_rest_match_moorpy(pair):
    system, ms = pair
    f_mp, K_mp, t_mp = moorpy_state(ms, np.zeros(6))
    t = np.array([s.t_fair for s in system.line_states(np.zeros(6))])
    np.testing.assert_allclose(t, t_mp, rtol=1e-3)
    assert rel(system.force_earth(np.zeros(6)), f_mp) < 1e-3
    K = system.stiffness()
    assert rel(K, K_mp) < 1e-3
    # Entry by entry on the diagonal (each DOF's own stiffness), not only relative to the max.
    np.testing.assert_allclose(np.diag(K), np.diag(K_mp), rtol=1e-3)


@pytest.mark.parametrize("dof", ["surge", "sway", "yaw"])
def test_offset_curves_and_stiffness_along_them_match_moorpy(pair, dof):
    system, ms = pair
    for eta in OFFSETS[dof]:
        f_mp, K_mp, t_mp = moorpy_state(ms, eta)
        np.testing.assert_allclose([s.t_fair for s in system.line_states(eta)], t_mp, rtol=1e-3)
        assert rel(system.force_earth(eta), f_mp) < 1e-3
        assert rel(system.stiffness(eta), K_mp) < 1e-3
        np.testing.assert_allclose(np.diag(system.stiffness(eta)), np.diag(K_mp), rtol=1e-3)
    # offset_curve (body axes) is the same physics: at zero yaw body = earth axes.
    if dof != "yaw":
        d = 0.0 if dof == "surge" else 90.0
        s = np.array([e[0] + e[1] for e in OFFSETS[dof]])
        c = system.offset_curve(s, d)
        np.testing.assert_allclose(
            c["force"], [system.force_earth(e) for e in OFFSETS[dof]], rtol=1e-12, atol=1e-6
        )


def test_free_body_and_coupled_body_stiffness_agree():
    system = quiet_layout("north-sea", line_type=FRICTIONLESS["north-sea"])
    eta = np.array([4.0, -3.0, 0.5, 0.01, -0.02, 0.04])
    free = to_moorpy(system, eta)
    K_free = FLIP[:, None] * free.getSystemStiffnessA(DOFtype="free", lines_only=True) * FLIP
    assert rel(system.stiffness(eta), K_free) < 1e-3


def test_seabed_friction_against_moorpy_catenary():
    # With friction (chain, C_B = 1) compare each line with MoorPy's catenary function, which
    # does honour C_B (its System does not).
    from moorpy.Catenary import catenary

    system = quiet_layout("north-sea")
    for st, L, ea, w in zip(
        system.line_states(np.zeros(6)), system.length, system.ea, system.w, strict=True
    ):
        *_, fbh, fbv, _info = catenary(st.span, st.rise, L, ea, w, CB=1.0, Tol=1e-10)
        assert st.h == pytest.approx(-fbh, rel=1e-6)
        assert st.v == pytest.approx(-fbv, rel=1e-6)
    frictionless = quiet_layout("north-sea", line_type=FRICTIONLESS["north-sea"])
    t1 = system.line_states(np.zeros(6))[0].t_fair
    t0 = frictionless.line_states(np.zeros(6))[0].t_fair
    # Friction holds back the stretch of the laid chain, so the line is effectively shorter and
    # the pretension higher (by about 2.4 % here, which is why the System check is frictionless).
    assert t1 > 1.01 * t0


ETAS = [np.zeros(6), np.array([12.0, -5.0, 1.5, 0.02, -0.03, 0.1]),
        np.array([-7.0, 9.0, -0.8, -0.015, 0.01, -0.2])]  # fmt: skip


@pytest.mark.parametrize("name", ["north-sea", "thesis"])
@pytest.mark.parametrize("k", range(len(ETAS)))
def test_analytic_stiffness_matches_finite_differences(name, k):
    system = quiet_layout(name)
    eta = ETAS[k]
    h = np.array([1e-3] * 3 + [1e-5] * 3)
    # Body-axes load against eta (Euler angles).
    Kb = system.stiffness_body(eta)
    J = np.empty((6, 6))
    for j in range(6):
        d = np.zeros(6)
        d[j] = h[j]
        J[:, j] = -(system.force(eta + d) - system.force(eta - d)) / (2 * h[j])
    scale = np.abs(Kb).max(axis=1, keepdims=True)  # per row: forces and moments separately
    assert np.max(np.abs(J - Kb) / scale) < 1e-4
    # Earth-axes load against small rotations about the NED axes (R -> Rot(delta) R).
    K = system.stiffness(eta)
    R = Rzyx(*eta[3:])
    for j in range(6):
        d = np.zeros(6)
        d[j] = h[j]
        fp = system.force_rotated(eta[:3] + d[:3], _rot_small(d[3:]) @ R)
        fm = system.force_rotated(eta[:3] - d[:3], _rot_small(-d[3:]) @ R)
        J[:, j] = -(fp - fm) / (2 * h[j])
    scale = np.abs(K).max(axis=1, keepdims=True)
    assert np.max(np.abs(J - K) / scale) < 1e-4


def call_kernel(system, eta, hv=None, active=None):
    ka = system.kernel_arrays()
    if active is not None:
        ka["active"] = active
    n = system.n_lines
    tau, tf, ta = np.zeros(6), np.zeros(n), np.zeros(n)
    hv = ka["hv"] if hv is None else hv
    nfail = spread_force_kernel(
        eta,
        ka["anchors"],
        ka["fairleads_body"],
        ka["length"],
        ka["ea"],
        ka["w"],
        ka["cb"],
        ka["active"],
        hv,
        tau,
        tf,
        ta,
    )
    return nfail, tau, tf, ta, hv


def test_kernel_equals_python_model_and_updates_warm_start():
    system = quiet_layout("north-sea")
    for eta in ETAS:
        nfail, tau, tf, ta, hv = call_kernel(system, eta)
        assert nfail == 0
        np.testing.assert_allclose(tau, system.force(eta), rtol=1e-9, atol=1e-3)
        st = system.line_states(eta)
        np.testing.assert_allclose(tf, [s.t_fair for s in st], rtol=1e-9)
        np.testing.assert_allclose(ta, [s.t_anchor for s in st], rtol=1e-9, atol=1e-6)
        np.testing.assert_allclose(hv[:, 0], [s.h for s in st], rtol=1e-9)
    # Cold start (hv = 0) gives the same answer.
    _, tau_cold, *_ = call_kernel(system, ETAS[1], hv=np.zeros((8, 2)))
    np.testing.assert_allclose(tau_cold, system.force(ETAS[1]), rtol=1e-9, atol=1e-3)


def test_broken_line_does_not_pull():
    system = quiet_layout("north-sea")
    act = np.ones(8)
    act[2] = 0.0
    _, tau, tf, ta, _ = call_kernel(system, ETAS[1], active=act)
    assert tf[2] == 0.0 and ta[2] == 0.0
    np.testing.assert_allclose(tau, system.with_broken(2).force(ETAS[1]), rtol=1e-9, atol=1e-3)
    # ...and the missing pull is exactly that line's contribution.
    single = system.force(ETAS[1]) - tau
    others = np.ones(8, dtype=bool)
    others[2] = False
    only = np.zeros(8, dtype=bool)
    only[2] = True
    np.testing.assert_allclose(single, system.force(ETAS[1], active=only), rtol=1e-9, atol=1e-3)


def test_symmetric_spread_at_rest():
    # A spread symmetric about both body axes: no horizontal force or moment at rest; the
    # vertical pull is the sum of the V's; K has the mirror-symmetry zeros. A conservative
    # (frictionless) spread with zero net moment has a symmetric K: the geometric term
    # -sum S(F_i) S(r_i) = -sum (r_i F_i^T - (F_i . r_i) I) is symmetric when sum r_i x F_i = 0.
    system = quiet_layout("north-sea", line_type=FRICTIONLESS["north-sea"])
    f = system.force(np.zeros(6))
    fz = sum(s.v for s in system.line_states(np.zeros(6)))
    assert np.max(np.abs(f[[0, 1, 3, 4, 5]])) < 1e-6 * fz
    assert f[2] == pytest.approx(fz, rel=1e-12)
    K = system.stiffness()
    assert np.max(np.abs(K - K.T)) < 1e-9 * np.abs(K).max()
    for i, j in [(0, 1), (0, 5), (1, 5), (2, 0), (3, 4)]:
        assert abs(K[i, j]) < 1e-9 * np.abs(K).max()
    # Seabed friction is not conservative: the touchdown lines' dH/dZ != dV/dX, so K is not.
    Kf = quiet_layout("north-sea").stiffness()
    assert abs(Kf[0, 4] - Kf[4, 0]) > 1e-3 * abs(Kf[0, 4])


def test_equilibrium_balances_load_and_small_load_is_linear():
    from posmoor.vessel.io import load_vessel

    system = quiet_layout("north-sea")
    load = np.array([2e6, -1e6, 0, 0, 0, 5e6])
    eta = system.equilibrium(load, frame="body")
    assert np.max(np.abs((system.force(eta) + load)[[0, 1, 5]])) < 1e-3 * 100
    # Small load: eta_h = K_h^-1 load_h to second order.
    small = 1e-3 * load
    e_small = system.equilibrium(small, tol=1e-6)
    Kh = system.stiffness()[np.ix_([0, 1, 5], [0, 1, 5])]
    lin = np.linalg.solve(Kh, small[[0, 1, 5]])
    np.testing.assert_allclose(e_small[[0, 1, 5]], lin, rtol=2e-3)
    # 6 DOF with hydrostatics: tau_moor - tau_ballast + load - G eta = 0.
    G = load_vessel("cyberrig1").G
    e6 = system.equilibrium(load, frame="body", G=G, dofs=6)
    ballast = np.zeros(6)
    ballast[2:5] = system.force(np.zeros(6))[2:5]
    r = system.force(e6) - ballast + load - G @ e6
    assert np.max(np.abs(r[:3])) < 1e-3 and np.max(np.abs(r[3:])) < 0.1
    # The horizontal offset hardly depends on the heave/roll/pitch freedom.
    assert e6[0] == pytest.approx(eta[0], rel=0.02)


def test_failure_cases_mirror_symmetry():
    # north-sea is symmetric about the x-axis: line k (azimuth a) and line 9-k (360 - a) mirror,
    # so under a pure surge load their broken cases have the same offset and opposite yaw.
    system = quiet_layout("north-sea")
    cases = system.failure_cases(np.array([2e6, 0.0, 0.0]))
    assert cases[0]["broken"] is None and len(cases) == 9
    for k in range(1, 5):
        a, b = cases[k], cases[9 - k]
        assert a["offset"] == pytest.approx(b["offset"], rel=1e-6)
        assert a["yaw_deg"] == pytest.approx(-b["yaw_deg"], abs=1e-6)
        assert a["t_max"] == pytest.approx(b["t_max"], rel=1e-6)
    # Losing a line on the loaded (south, leeward-resisting) side increases the offset most.
    worst = max(cases[1:], key=lambda c: c["offset"])
    assert worst["broken"] in (4, 5) and worst["offset"] > 1.5 * cases[0]["offset"]


def test_offset_at_mbl_is_where_a_line_reaches_mbl():
    system = quiet_layout("thesis")
    off, k = system.offset_at_mbl(0.0)
    st = system.line_states(np.array([off, 0, 0, 0, 0, 0]))
    assert st[k].t_fair == pytest.approx(system.mbl[k], rel=1e-6)
    assert (
        max(s.t_fair for s in system.line_states(np.array([off - 0.1, 0, 0, 0, 0, 0])))
        < system.mbl[k]
    )


def test_linearised_mooring_is_the_rest_stiffness():
    system = quiet_layout("north-sea")
    lin = system.linearised()
    np.testing.assert_array_equal(lin.G_mo, system.stiffness())
    np.testing.assert_array_equal(lin.D_mo, np.zeros((6, 6)))
    # thesis eq. 2.22 slot reproduces the nonlinear surge restoring for a small offset.
    eta = np.array([0.5, 0, 0, 0, 0, 0])
    tau_lin = lin.force(eta, np.zeros(6))
    tau = system.force(eta) - system.force(np.zeros(6))
    assert tau_lin[0] == pytest.approx(tau[0], rel=5e-3)


def test_equilibrium_under_earth_fixed_load_solves_the_earth_frame_balance():
    # An environmental load from fixed directions: [F_n; M_n] in NED. The rig yaws, so in
    # body axes the load turns; the earth-frame balance F_moor,n(eta) + F_n = 0 is solved
    # independently with SciPy (hybrid Powell) on the NED line load.
    from scipy.optimize import root

    system = quiet_layout("north-sea")
    load = np.array([2e6, -1.5e6, 0, 0, 0, 8e7])  # a large yaw moment: the rig turns ~4 deg
    eta = system.equilibrium(load, tol=1e-7)
    assert abs(np.degrees(eta[5])) > 2.0

    def balance(z):
        e = np.array([z[0], z[1], 0.0, 0.0, 0.0, z[2]])
        return (system.force_earth(e) + load)[[0, 1, 5]] / np.array([1e6, 1e6, 1e8])

    sol = root(balance, np.zeros(3), method="hybr", tol=1e-12)
    assert np.max(np.abs(balance(sol.x))) < 1e-9
    np.testing.assert_allclose(eta[[0, 1, 5]], sol.x, rtol=0, atol=1e-6)
    # Held in body axes the same numbers give another equilibrium (the 6 %).
    eb = system.equilibrium(load, frame="body", tol=1e-7)
    assert np.max(np.abs(eb[[0, 1]] - eta[[0, 1]])) > 1e-3 * np.hypot(eta[0], eta[1])
    with pytest.raises(ValueError, match="frame='ned'"):
        system.equilibrium(load, frame="ned")
