"""Thrust allocation (thesis eq. 2.30-2.31) and fuel: geometry, exactness, limits, failures."""

from __future__ import annotations

import math

import numpy as np
import pytest

from posmoor.thrusters.allocation import (
    DOFS_5,
    PseudoInverseAllocator,
    QPAllocator,
    configuration_matrix,
    extended_configuration_matrix,
)
from posmoor.thrusters.azimuth import ThrusterData, cyberrig1_thrusters, in_sector, wrap_pi
from posmoor.thrusters.power import SFOC_G_PER_KWH, fuel_rate, sfoc

TH = cyberrig1_thrusters()
POS = np.array([t.position for t in TH])
ALPHA0 = np.array([t.alpha0 for t in TH])
CAP = TH[0].thrust_capacity
N_POLY = 16
INNER = math.cos(math.pi / N_POLY)
DOF3 = [0, 1, 5]


def rel_residual(res) -> float:
    return float(np.linalg.norm(res.residual) / np.linalg.norm(res.tau_demand))


# -- configuration matrix ---------------------------------------------------------------------
@pytest.mark.parametrize("seed", [0, 1])
def test_columns_are_r_cross_f_for_every_thruster(seed: int) -> None:
    alpha = ALPHA0 if seed == 0 else np.random.default_rng(seed).uniform(-np.pi, np.pi, 8)
    t = configuration_matrix(alpha, POS)
    assert t.shape == (6, 8)
    for i in range(8):
        f = np.array([math.cos(alpha[i]), math.sin(alpha[i]), 0.0])
        np.testing.assert_allclose(t[:3, i], f, atol=1e-15)
        np.testing.assert_allclose(t[3:, i], np.cross(POS[i], f), rtol=1e-14, atol=1e-12)


def test_matches_thesis_eq_2_31_with_lz_plus_23() -> None:
    a = ALPHA0
    lx, ly, lz = POS.T
    expected = np.vstack(
        [
            np.cos(a),
            np.sin(a),
            0 * a,
            -lz * np.sin(a),
            lz * np.cos(a),
            lx * np.sin(a) - ly * np.cos(a),
        ]
    )
    np.testing.assert_allclose(configuration_matrix(a, POS), expected, atol=1e-12)


def test_sway_thrust_below_waterline_gives_negative_roll() -> None:
    t = configuration_matrix([math.pi / 2], [[0.0, 0.0, 23.0]])
    assert t[1, 0] == pytest.approx(1.0)
    assert t[3, 0] == pytest.approx(-23.0)  # errata 23 / section 3.6.1
    assert t[4, 0] == pytest.approx(0.0, abs=1e-12)
    # surge thrust below the waterline pitches the bow up: positive pitch moment
    assert configuration_matrix([0.0], [[0.0, 0.0, 23.0]])[4, 0] == pytest.approx(23.0)


def test_extended_form_is_exact() -> None:
    rng = np.random.default_rng(3)
    alpha, f = rng.uniform(-np.pi, np.pi, 8), rng.uniform(-1e5, 1e5, 8)
    fxy = np.column_stack([f * np.cos(alpha), f * np.sin(alpha)]).ravel()
    np.testing.assert_allclose(
        configuration_matrix(alpha, POS) @ f,
        extended_configuration_matrix(POS) @ fxy,
        rtol=1e-13,
        atol=1e-6,
    )


# -- exact allocation of attainable demands --------------------------------------------------
def random_demands(n: int, seed: int) -> list[np.ndarray]:
    """Attainable 3-DOF demands: the PI solution stays within half the capacity."""
    rng = np.random.default_rng(seed)
    pi = PseudoInverseAllocator(POS, ALPHA0)
    out = []
    for _ in range(n):
        d = rng.normal(size=3) * np.array([1e6, 1e6, 5e7])
        f = pi.allocate(d).thrust
        out.append(d * 0.5 * CAP / np.abs(f).max())
    return out


def test_pseudo_inverse_reproduces_attainable_demand() -> None:
    pi = PseudoInverseAllocator.from_thrusters(TH)
    for d in random_demands(5, 11):
        res = pi.allocate(d)
        assert rel_residual(res) < 1e-12
        assert res.shortfall < 1e-12


def test_qp_reproduces_attainable_demand_free_and_rate_limited() -> None:
    rng = np.random.default_rng(5)
    for d in random_demands(5, 12):
        qp = QPAllocator(TH)
        res = qp.allocate(d)  # free azimuths
        assert rel_residual(res) < 1e-9
        # the reported load is T(alpha) f of the reported thrusts and angles
        tau = configuration_matrix(res.alpha, POS) @ res.thrust
        np.testing.assert_allclose(res.tau, tau, rtol=1e-12, atol=1e-9 * np.linalg.norm(d))
        np.testing.assert_allclose(res.residual, d - tau[DOF3], atol=1e-9 * np.linalg.norm(d))
        assert np.all(np.abs(res.slack) <= 1e-9 * np.linalg.norm(d))
    # rate-limited: a demand made from angles inside each thruster's reachable wedge
    qp = QPAllocator(TH)
    dt = 0.5
    a = ALPHA0 + rng.uniform(-1, 1, 8) * TH[0].azimuth_rate * dt
    f = rng.uniform(0.1, 0.5, 8) * CAP
    d = (configuration_matrix(a, POS) @ f)[DOF3]
    res = qp.allocate(d, dt=dt)
    assert rel_residual(res) < 1e-9
    assert np.all(np.abs(wrap_pi(res.alpha - ALPHA0)) <= TH[0].azimuth_rate * dt + 1e-12)


def test_5dof_is_rank_3_when_all_thrusters_share_a_depth() -> None:
    # roll row = -l_z sway row, pitch row = l_z surge row (eq. 2.31 with one l_z)
    t = configuration_matrix(ALPHA0, POS)[list(DOFS_5)]
    assert np.linalg.matrix_rank(t) == 3
    consistent = np.array([4e5, -3e5, 0.0, 23 * 3e5, 23 * 4e5, 2e7])
    for alloc in (PseudoInverseAllocator(POS, ALPHA0, dofs=DOFS_5), QPAllocator(TH, DOFS_5)):
        assert rel_residual(alloc.allocate(consistent)) < 1e-9


# -- power ------------------------------------------------------------------------------------
def test_qp_power_never_above_pseudo_inverse() -> None:
    pi = PseudoInverseAllocator.from_thrusters(TH)
    for d in random_demands(12, 13):
        p_pi = pi.allocate(d)
        assert np.all(np.abs(p_pi.thrust) <= CAP * INNER)  # inside the QP's polygon too
        p_qp = QPAllocator(TH).allocate(d)
        assert rel_residual(p_qp) < 1e-9
        assert p_qp.total_power <= p_pi.total_power * (1 + 1e-12)


# -- beyond capacity ---------------------------------------------------------------------------
def check_limits(qp: QPAllocator, res, alpha_before: np.ndarray, dt: float | None) -> None:
    normals = (2 * np.arange(N_POLY) + 1) * math.pi / N_POLY
    for i, t in enumerate(qp.thrusters):
        fxy = res.thrust[i] * np.array([math.cos(res.alpha[i]), math.sin(res.alpha[i])])
        cap = qp.capacity[i] * qp._fail.factor[i]
        if qp._fail.stopped[i]:
            assert res.thrust[i] == 0.0
            continue
        if qp._fail.frozen[i]:
            assert res.alpha[i] == pytest.approx(wrap_pi(qp._fail.frozen_angle[i]))
            assert -qp.reverse_capacity[i] * qp._fail.factor[i] * (1 + 1e-9) <= res.thrust[i]
            assert res.thrust[i] <= cap * (1 + 1e-9)
            continue
        assert res.thrust[i] >= 0.0
        proj = np.cos(normals) * fxy[0] + np.sin(normals) * fxy[1]
        assert np.all(proj <= cap * INNER * (1 + 1e-9) + 1e-6)
        if dt is not None:
            turn = abs(wrap_pi(res.alpha[i] - alpha_before[i]))
            assert turn <= t.azimuth_rate * dt + 1e-9
        for sec in t.forbidden_sectors:
            assert not in_sector(res.alpha[i], *sec, tol=1e-9)


@pytest.mark.parametrize("dt", [None, 0.2])
def test_beyond_capacity_limits_hold_and_slack_is_the_shortfall(dt: float | None) -> None:
    qp = QPAllocator(TH)
    demand = np.array([6e6, 3e6, 1e8])  # ~1.5x the total of the eight units
    for _ in range(5):
        before = qp.alpha.copy()
        res = qp.allocate(demand, dt=dt)
        check_limits(qp, res, before, dt)
        # slack equals the unmet demand recomputed from the thrusts and angles
        np.testing.assert_allclose(
            res.slack, res.residual, rtol=1e-9, atol=1e-9 * np.linalg.norm(demand)
        )
        assert res.shortfall > 0.1
        assert np.any(res.saturated)


# -- hand-worked cases on the symmetric Appendix D layout --------------------------------------
def test_hand_pure_surge() -> None:
    x = 8e5
    pi = PseudoInverseAllocator(POS, ALPHA0).allocate([x, 0, 0])
    # only the fore-aft units 1, 4, 5, 8 can push in surge; 4 and 5 face aft so run astern
    np.testing.assert_allclose(pi.thrust, [x / 4, 0, 0, -x / 4, -x / 4, 0, 0, x / 4], atol=1e-6)
    qp = QPAllocator(TH).allocate([x, 0, 0])
    # free azimuths: all eight turn ahead and share equally (sum y_i = 0 so no yaw)
    np.testing.assert_allclose(qp.thrust, np.full(8, x / 8), rtol=1e-12)
    np.testing.assert_allclose(qp.alpha, 0.0, atol=1e-12)
    # |T|^1.5 law, P = c |T|^1.5 with c astern / c ahead = (KQr/KQ)/(KTr/KT)^1.5 = 0.8/0.7^1.5:
    # 8 (x/8)^1.5 / ((2 + 2 c_r/c) (x/4)^1.5)
    astern = 0.8 / 0.7**1.5
    expected = 8 * (1 / 8) ** 1.5 / ((2 + 2 * astern) * (1 / 4) ** 1.5)
    assert qp.total_power / pi.total_power == pytest.approx(expected, rel=1e-12)


def test_hand_pure_yaw() -> None:
    n_z = 3e7
    pi = PseudoInverseAllocator(POS, ALPHA0).allocate([0, 0, n_z])
    # yaw arm of each unit at its fixed angle, l_x sin a - l_y cos a; sum of squares 17216
    arms = np.array([-40, 52, -52, 40, -40, 52, -52, 40], dtype=float)
    assert (arms**2).sum() == 17216
    np.testing.assert_allclose(pi.thrust, n_z * arms / 17216, rtol=1e-12, atol=1e-6)
    qp = QPAllocator(TH).allocate([0, 0, n_z])
    # free: each thrust perpendicular to its radius, T_i = N r_i / sum r^2, sum r^2 = 38312
    r = np.hypot(POS[:, 0], POS[:, 1])
    assert (r**2).sum() == pytest.approx(38312)
    np.testing.assert_allclose(qp.thrust, n_z * r / 38312, rtol=1e-12)
    np.testing.assert_allclose(
        np.cos(qp.alpha - np.arctan2(POS[:, 0], -POS[:, 1])), 1.0, atol=1e-12
    )


def test_hand_one_failed_thruster() -> None:
    """Thruster 1 stopped, pure surge X. With surge, sway, yaw rows of the other seven,
    T T' = [[3, 0, 40], [0, 4, 0], [40, 0, 15616]], so lambda = (244/707, 0, -5/5656) X
    and f = T' lambda."""
    x = 7.07e5
    pi = PseudoInverseAllocator(POS, ALPHA0)
    pi.mark_failed(0, "stopped")
    res = pi.allocate([x, 0, 0])
    expected = x * np.array(
        [0, -65 / 1414, 65 / 1414, -269 / 707, -219 / 707, -65 / 1414, 65 / 1414, 219 / 707]
    )
    np.testing.assert_allclose(res.thrust, expected, rtol=1e-12, atol=1e-6)
    assert rel_residual(res) < 1e-12
    # QP, free azimuths: F_i = (l1 - y_i l3, l2 + x_i l3) over the seven; solve the 3x3
    # normal equations [[7, 0, -sum y], [0, 7, sum x], [-sum y, sum x, sum r^2]] l = (X, 0, 0)
    qp = QPAllocator(TH)
    qp.mark_failed(0, "stopped")
    out = qp.allocate([x, 0, 0])
    p = POS[1:]
    sx, sy, sr = p[:, 0].sum(), p[:, 1].sum(), (p[:, 0] ** 2 + p[:, 1] ** 2).sum()
    assert (sx, sy, sr) == (-57, -40, 33463)
    lam = np.linalg.solve([[7, 0, -sy], [0, 7, sx], [-sy, sx, sr]], [x, 0, 0])
    fx, fy = lam[0] - p[:, 1] * lam[2], lam[1] + p[:, 0] * lam[2]
    assert out.thrust[0] == 0.0
    np.testing.assert_allclose(out.thrust[1:], np.hypot(fx, fy), rtol=1e-10)
    np.testing.assert_allclose(out.alpha[1:], np.arctan2(fy, fx), atol=1e-10)


# -- failures ---------------------------------------------------------------------------------
def test_failures_redistribute_and_respect_limits() -> None:
    d = random_demands(1, 21)[0]
    qp = QPAllocator(TH)
    qp.mark_failed(2, "stopped")
    qp.mark_failed(4, "frozen", angle=0.3)
    qp.mark_failed(6, "thrust_loss", fraction=0.75)
    before = qp.alpha.copy()
    res = qp.allocate(d)
    check_limits(qp, res, before, None)
    assert res.thrust[2] == 0.0 and res.alpha[4] == pytest.approx(0.3)
    assert rel_residual(res) < 1e-9
    # beyond capacity the weakened unit stays at a quarter of its capacity
    big = qp.allocate([0, 8e6, 0])
    check_limits(qp, big, qp.alpha, None)
    assert big.thrust[6] <= 0.25 * CAP * (1 + 1e-9)
    assert big.thrust[6] >= 0.25 * CAP * INNER * (1 - 1e-9)
    qp.restore(6)
    assert qp.allocate([0, 8e6, 0]).thrust[6] > 0.9 * CAP
    pi = PseudoInverseAllocator.from_thrusters(TH)
    pi.mark_failed(6, "thrust_loss", fraction=0.5)
    f_half = pi.allocate(d).thrust[6]
    pi.restore(6)
    assert abs(f_half) < abs(pi.allocate(d).thrust[6])


def test_qp_rate_limit_and_sector_over_a_reversal() -> None:
    sector = (0.5, 1.2)
    th = list(TH)
    th[0] = ThrusterData(position=th[0].position, alpha0=0.0, forbidden_sectors=(sector,))
    qp = QPAllocator(th)
    dt = 0.5
    visited = []
    for k in range(60):
        before = qp.alpha.copy()
        demand = [-2e6, 1e6, 0.0] if k >= 5 else [2e6, 0, 0]
        res = qp.allocate(demand, dt=dt)
        check_limits(qp, res, before, dt)
        visited.append(res.alpha[0])
    # unit 1 wants to point near 153 deg; the short way from 0 passes through the sector, so
    # it must have gone round through negative angles
    assert min(visited) < -1.0
    assert rel_residual(res) < 1e-9


# -- the fast paths give the problem's solution ------------------------------------------------
def _sequence(qp: QPAllocator, dt: float | None, n: int = 40) -> list:
    """Allocations of a turning demand that goes beyond capacity half of the time."""
    out = []
    for k in range(n):
        scale = 4e6 if k % 2 else 1.5e6
        d = [scale * math.cos(0.3 * k), scale * math.sin(0.3 * k), 3e7 * math.sin(0.7 * k)]
        out.append(qp.allocate(d, dt=dt))
    return out


def _failed_sectored() -> QPAllocator:
    th = list(TH)
    th[0] = ThrusterData(position=th[0].position, alpha0=0.0, forbidden_sectors=((0.5, 1.2),))
    qp = QPAllocator(th)
    qp.mark_failed(2, "stopped")
    qp.mark_failed(4, "frozen", angle=0.3)
    qp.mark_failed(6, "thrust_loss", fraction=0.5)
    return qp


@pytest.mark.parametrize("dt", [None, 0.05, 0.5, 1.0, 20.0])
@pytest.mark.parametrize("failed", [False, True])
def test_reduced_polygon_gives_the_full_polygon_optimum(dt: float | None, failed: bool) -> None:
    """With a rate-limit wedge only the polygon edges that span it can bind (the polygon is
    star-shaped about the origin): the strictly convex QP has the same unique optimum."""
    make = _failed_sectored if failed else (lambda: QPAllocator(TH))
    fast, full = make(), make()
    full._polygon_rows = lambda dt: 0  # every edge of every polygon, as rows that never move
    for k in range(40):
        scale = 4e6 if k % 2 else 1.5e6
        d = [scale * math.cos(0.3 * k), scale * math.sin(0.3 * k), 3e7 * math.sin(0.7 * k)]
        # both linearise about the same angles, so that each call is the same problem
        ref = full.alpha.copy()
        b = full.allocate(d, dt=dt, alpha_present=ref)
        a = fast.allocate(d, dt=dt, alpha_present=ref)
        np.testing.assert_allclose(a.thrust, b.thrust, rtol=1e-9, atol=1e-9 * CAP)
        np.testing.assert_allclose(a.slack, b.slack, rtol=1e-9, atol=1e-6)
        # an idle thruster's angle is where rounding noise and the idle turn put it
        busy = np.abs(b.thrust) > 1e-6 * CAP
        np.testing.assert_allclose(wrap_pi(a.alpha - b.alpha)[busy], 0.0, atol=1e-9)
    if dt is not None and 0.0 < dt <= 1.0:  # the rate limit leaves 2-3 edges per polygon
        assert fast._n_pk in (2, 3)


@pytest.mark.parametrize("dt", [None, 0.5])
def test_direct_solver_call_matches_quadprog_solve_qp(dt: float | None) -> None:
    from posmoor.thrusters import allocation

    if allocation._QPGEN2 is None:
        pytest.skip("this quadprog build does not export qpgen2_")
    direct, public = _failed_sectored(), _failed_sectored()
    public._direct = False
    for a, b in zip(_sequence(direct, dt), _sequence(public, dt), strict=True):
        for name in ("thrust", "alpha", "tau", "residual", "slack", "power", "saturated"):
            np.testing.assert_array_equal(getattr(a, name), getattr(b, name))
        assert a.shortfall == b.shortfall and a.iterations == b.iterations


# -- bad input ------------------------------------------------------------------------------
def test_bad_allocator_input_raises() -> None:
    with pytest.raises(ValueError, match=r"thrusters = \[\]"):
        QPAllocator([])
    with pytest.raises(ValueError, match="positions"):
        PseudoInverseAllocator(np.zeros((0, 3)), [])
    with pytest.raises(ValueError, match=r"position.*1 and 2"):
        PseudoInverseAllocator([[57, 40, 23], [57, 40, 23]], [0, 1])
    with pytest.raises(ValueError, match="dofs"):
        QPAllocator(TH, dofs=(0, 1, 2))
    with pytest.raises(ValueError, match="fraction"):
        QPAllocator(TH).mark_failed(0, "thrust_loss", fraction=1.5)
    with pytest.raises(ValueError, match="mode|stopped|valid"):
        QPAllocator(TH).mark_failed(0, "exploded")


# -- fuel ---------------------------------------------------------------------------------------
def test_fuel_rate_at_full_and_part_load() -> None:
    rating = 5e6
    full = fuel_rate(4 * rating, 4, rating)
    # 20 MW at 198 g/kWh = 3960 kg/h
    assert float(full.kg_per_s) == pytest.approx(20e3 * SFOC_G_PER_KWH[-1] / 1e3 / 3600)
    assert float(full.tonnes_per_day) == pytest.approx(float(full.kg_per_s) * 86.4)
    p = np.linspace(0, 20e6, 41)
    fr = fuel_rate(p, 4, rating)
    assert np.all(np.diff(fr.kg_per_s) > 0)  # more power, more fuel
    assert fr.kg_per_s[0] > 0  # running sets burn fuel at idle
    # part load is dearer per kWh
    assert float(sfoc(0.3)) > float(sfoc(0.8))
    # the same 8 MW on fewer sets is cheaper (higher load share)
    assert float(fuel_rate(8e6, 2, rating).kg_per_s) < float(fuel_rate(8e6, 4, rating).kg_per_s)
    with pytest.raises(ValueError, match="n_generators"):
        fuel_rate(1e6, 0, rating)


def _reversing_demand(k: int) -> list[float]:
    """A surge demand that reverses every 15 calls and goes beyond capacity at times, so that
    with a rate limit the azimuths' whole wedges point the wrong way (idle, turned towards
    T_e,i' lambda) for a while after each reversal."""
    s = (1.0 if (k // 15) % 2 == 0 else -1.0) * (4e6 if k % 3 == 0 else 1.5e6)
    return [s, 2e5 * math.sin(0.3 * k), 3e6 * math.sin(0.7 * k)]


@pytest.mark.parametrize("dt", [0.5, 1.0])
@pytest.mark.parametrize("failed", [False, True])
def test_allocate_into_is_allocate_bit_for_bit(dt: float, failed: bool) -> None:
    """The loop's one-call path (allocate_into, used by the allocation block) is the same
    arithmetic as allocate + its result: equal thrust, angle, residual, shortfall and
    allocator angles, with measured azimuths, idle turns, sectors and failures."""
    if not QPAllocator(TH).compiled:
        pytest.skip("this quadprog build does not export qpgen2_")
    make = _failed_sectored if failed else (lambda: QPAllocator(TH))
    ref, fast = make(), make()
    r = len(TH)
    factor = np.ones(r)
    factor[6] = 0.5 if failed else 1.0
    thrust, alpha, residual = np.zeros(r), np.zeros(r), np.zeros(6)
    rng = np.random.default_rng(3)
    idle = 0
    for k in range(60):
        d = np.zeros(6)
        d[[0, 1, 5]] = _reversing_demand(k)
        measured = wrap_pi(ref.alpha + 0.01 * rng.standard_normal(r))
        a = ref.allocate(d, dt=dt, alpha_present=measured)
        shortfall = fast.allocate_into(d, dt, measured, factor, thrust, alpha, residual)
        np.testing.assert_array_equal(thrust, a.thrust / factor)
        np.testing.assert_array_equal(alpha, a.alpha)
        np.testing.assert_array_equal(residual[[0, 1, 5]], a.residual)
        np.testing.assert_array_equal(fast.alpha, ref.alpha)
        assert shortfall == a.shortfall
        idle += int(np.sum((np.abs(a.thrust) <= 1e-12 * CAP) & ~ref._fail.stopped))
    assert idle > 0  # the idle turn was exercised


def test_allocate_into_refuses_a_non_finite_demand() -> None:
    qp = QPAllocator(TH)
    if not qp.compiled:
        pytest.skip("this quadprog build does not export qpgen2_")
    z = np.zeros(8)
    with pytest.raises(ValueError, match="tau = .*must be finite"):
        qp.allocate_into(np.array([np.nan, 0, 0, 0, 0, 0.0]), 1.0, None, np.ones(8), z, z.copy(),
                         np.zeros(6))  # fmt: skip
