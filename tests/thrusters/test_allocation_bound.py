"""The QP allocation's thrust-sum bound (opt-in, ``thrust_sum_ratio``): internal (opposing)
forces bounded while the azimuths slew, checked against an analytic two-thruster case and
against scipy's SLSQP on the same problem written independently."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.optimize import minimize

from posmoor.thrusters.allocation import QPAllocator
from posmoor.thrusters.azimuth import ThrusterData, cyberrig1_thrusters, wrap_pi

TH = cyberrig1_thrusters()
CAP = TH[0].thrust_capacity
L = 40.0  # [m] lever of the two-thruster rig
A60 = math.radians(60.0)


def _pair(rate: float = 1e-6) -> list[ThrusterData]:
    """Two azimuths abeam of CO at y = +-L, pointing 60 deg either side of ahead, with an
    azimuth rate so small that in one call they keep their angle (wedge +-1e-6 rad)."""
    return [
        ThrusterData(position=(0.0, L, 20.0), alpha0=A60, azimuth_rate=rate),
        ThrusterData(position=(0.0, -L, 20.0), alpha0=-A60, azimuth_rate=rate),
    ]


def test_opposing_thrusts_are_bounded_two_thruster_case() -> None:
    """Pure surge X for two units at +-60 deg: the plain QP meets it with thrust X on each
    (2X in all, 2 X sin 60 of opposing sway); with the bound at ratio 1.2, T_min = X and
    each unit gives 0.6 X: 0.6 X of surge, the rest left to the slack (analytic)."""
    x = 2e5
    plain = QPAllocator(_pair()).allocate([x, 0.0, 0.0], dt=1.0)
    np.testing.assert_allclose(plain.thrust, [x, x], rtol=1e-5)
    np.testing.assert_allclose(plain.tau[[0, 1, 5]], [x, 0.0, 0.0], atol=1e-6 * x)
    bounded = QPAllocator(_pair(), thrust_sum_ratio=1.2).allocate([x, 0.0, 0.0], dt=1.0)
    np.testing.assert_allclose(bounded.thrust, [0.6 * x, 0.6 * x], rtol=1e-5)
    np.testing.assert_allclose(bounded.tau[[0, 1, 5]], [0.3 * x * 2, 0.0, 0.0], atol=1e-5 * x)
    np.testing.assert_allclose(bounded.residual, [0.4 * x, 0.0, 0.0], atol=1e-5 * x)
    # a floor B0 adds B0 to the budget
    floored = QPAllocator(_pair(), thrust_sum_ratio=1.2, thrust_sum_floor=0.2 * x)
    np.testing.assert_allclose(floored.allocate([x, 0, 0], dt=1.0).thrust, [0.7 * x] * 2, rtol=1e-5)


def test_yaw_demand_budget_uses_the_horizontal_lever() -> None:
    """Pure yaw N for the pair: T_min = |N| / L_h (L_h = 40 m, the units' horizontal lever,
    not their 3-D distance); ratio 1 lets the aligned pair (turned to +-90 deg: free) meet it
    with N / (2 L) each, a budget of exactly N / L."""
    n = 4e6
    pair = [
        ThrusterData(position=(0.0, L, 20.0), alpha0=math.pi, azimuth_rate=1e-6),
        ThrusterData(position=(0.0, -L, 20.0), alpha0=0.0, azimuth_rate=1e-6),
    ]
    res = QPAllocator(pair, thrust_sum_ratio=1.0).allocate([0.0, 0.0, n], dt=1.0)
    np.testing.assert_allclose(res.thrust, [n / (2 * L)] * 2, rtol=1e-6)
    np.testing.assert_allclose(res.residual, 0.0, atol=1e-6 * n)


def _slsqp(qp: QPAllocator, tau: np.ndarray, alpha: np.ndarray, dt: float) -> np.ndarray:
    """The bounded allocation written from the class docstring and solved by SLSQP: minimise
    sum w |F_i / F0|^2 + sum (q s_j^2 + l |s_j|) (s = s+ - s-, both >= 0) subject to the
    scaled demand equality, each thrust in its inscribed 16-gon and its rate wedge
    [alpha_i - h, alpha_i + h], and the thrust-sum bound. Returns the thrusts F (r, 2) [N]."""
    pos = np.array([t.position for t in qp.thrusters])
    r = len(pos)
    cap = np.array([t.thrust_capacity for t in qp.thrusters])
    f0 = cap.max()
    lever = max(np.linalg.norm(pos, axis=1).max(), 1.0)
    scales = np.array([f0, f0, f0 * lever])
    lever_h = np.hypot(pos[:, 0], pos[:, 1]).max()
    h = np.array([min(t.azimuth_rate * dt, math.pi / 2) for t in qp.thrusters])
    q, lin = 1e4, 1e4

    def split(z):
        return z[: 2 * r].reshape(r, 2), z[2 * r : 2 * r + 3], z[2 * r + 3 :]

    def cost(z):
        f, sp, sm = split(z)
        # divided by l (SLSQP's line search fails on the raw 1e4 weights)
        return float(np.sum(f**2) / lin + q / lin * np.sum((sp - sm) ** 2) + np.sum(sp + sm))

    def load(f):
        fx, fy = f[:, 0] * f0, f[:, 1] * f0
        return np.array([fx.sum(), fy.sum(), np.sum(pos[:, 0] * fy - pos[:, 1] * fx)])

    def eq(z):
        f, sp, sm = split(z)
        return load(f) / scales + sp - sm - tau / scales

    th = (2 * np.arange(16) + 1) * math.pi / 16
    normals = np.stack([np.cos(th), np.sin(th)], axis=1)

    def ineq(z):
        f, sp, sm = split(z)
        rows = [sp, sm]
        for i in range(r):
            rows.append(cap[i] / f0 * math.cos(math.pi / 16) - normals @ f[i])
            lo, hi = alpha[i] - h[i], alpha[i] + h[i]
            rows.append([math.cos(lo) * f[i, 1] - math.sin(lo) * f[i, 0]])
            rows.append([f[i, 0] * math.sin(hi) - f[i, 1] * math.cos(hi)])
        u = np.stack([np.cos(alpha), np.sin(alpha)], axis=1)
        t_min = max(math.hypot(tau[0], tau[1]), abs(tau[2]) / lever_h)
        budget = (qp.thrust_sum_ratio * t_min + qp.thrust_sum_floor) / f0
        rows.append([budget - np.sum(u * f)])
        return np.concatenate([np.ravel(x) for x in rows])

    z0 = np.zeros(2 * r + 6)
    z0[: 2 * r] = (0.01 * np.stack([np.cos(alpha), np.sin(alpha)], axis=1)).ravel()
    sol = minimize(
        cost,
        z0,
        method="SLSQP",
        constraints=[{"type": "eq", "fun": eq}, {"type": "ineq", "fun": ineq}],
        options={"ftol": 1e-14, "maxiter": 500},
    )
    assert sol.success, sol.message
    return split(sol.x)[0] * f0


@pytest.mark.parametrize("case", [0, 1, 2])
def test_bounded_allocation_matches_slsqp(case: int) -> None:
    """CyberRig I's eight azimuths scattered at random angles, a 1 s rate wedge, demands of
    the stress run's kind (about 1 MN and 3 MN m), bound at ratio 1.5: the QP's thrusts equal
    the independent SLSQP solution to 1e-4 of the capacity, and the bound holds."""
    rng = np.random.default_rng(10 + case)
    alpha = wrap_pi(rng.uniform(-math.pi, math.pi, len(TH)))
    tau = np.array([1e6 * rng.uniform(-1, 1), 1e6 * rng.uniform(-1, 1), 3e6 * rng.uniform(-1, 1)])
    qp = QPAllocator(TH, thrust_sum_ratio=1.5)
    res = qp.allocate(tau, dt=1.0, alpha_present=alpha)
    f_ref = _slsqp(qp, tau, alpha, 1.0)
    f_qp = np.stack([res.thrust * np.cos(res.alpha), res.thrust * np.sin(res.alpha)], axis=1)
    busy = res.thrust > 1e-9 * CAP  # idle ones are turned after the solve (angle moves)
    np.testing.assert_allclose(f_qp[busy], f_ref[busy], atol=1e-4 * CAP)
    np.testing.assert_allclose(np.hypot(*f_ref[~busy].T), 0.0, atol=1e-4 * CAP)
    t_min = max(math.hypot(tau[0], tau[1]), abs(tau[2]) / 69.6)
    h = TH[0].azimuth_rate * 1.0
    assert np.sum(np.abs(res.thrust)) <= 1.5 * t_min / math.cos(h) * (1 + 1e-9)


def _scattered_reversals(qp: QPAllocator, n: int = 80) -> tuple[list, float]:
    """Small demands whose direction turns about fast (the stress run's kind) on a rig whose
    azimuths start scattered: the results and the largest thrust sum per T_min."""
    rng = np.random.default_rng(7)
    alpha = wrap_pi(rng.uniform(-math.pi, math.pi, len(TH)))
    out, worst = [], 0.0
    for k in range(n):
        ang = 0.9 * k
        tau = np.array([4e5 * math.cos(ang), 4e5 * math.sin(ang), 2e6 * math.sin(0.5 * k)])
        res = qp.allocate(tau, dt=1.0, alpha_present=alpha)
        alpha = res.alpha
        t_min = max(math.hypot(tau[0], tau[1]), abs(tau[2]) / 69.6)
        worst = max(worst, float(np.sum(np.abs(res.thrust))) / t_min)
        out.append(res)
    return out, worst


def test_reversing_small_demands_thrust_sum_bounded() -> None:
    """The opposing-thrust case over a sequence: the plain QP answers the turning demand with
    several times the thrust it needs; the bounded one never exceeds ratio / cos h."""
    _, plain = _scattered_reversals(QPAllocator(TH))
    _, bounded = _scattered_reversals(QPAllocator(TH, thrust_sum_ratio=1.5))
    assert plain > 2.0
    assert bounded <= 1.5 / math.cos(TH[0].azimuth_rate) * (1 + 1e-9)


def test_bound_not_binding_changes_nothing() -> None:
    """An aligned bank meeting a steady demand: the inactive bound row leaves the
    solution as the plain QP's (to rounding)."""
    tau = [1.2e6, 3e5, 5e6]
    a, b = QPAllocator(TH), QPAllocator(TH, thrust_sum_ratio=2.0)
    for qp in (a, b):
        qp.allocate(tau)  # free: aligned
    ra, rb = a.allocate(tau, dt=1.0), b.allocate(tau, dt=1.0)
    np.testing.assert_allclose(rb.thrust, ra.thrust, rtol=1e-12, atol=1e-9)
    np.testing.assert_allclose(rb.alpha, ra.alpha, rtol=0, atol=1e-12)
    assert rb.shortfall < 1e-12


def test_bounded_paths_agree() -> None:
    """With the bound: the compiled call, quadprog's solve_qp and allocate_into (the loop's
    and the fused chain's path) give the same allocation."""
    tau_seq = [np.array([4e5 * math.cos(k), 4e5 * math.sin(k), 0, 0, 0, 2e6]) for k in range(20)]
    direct, public, into = (QPAllocator(TH, thrust_sum_ratio=1.5) for _ in range(3))
    public._direct = False
    r = len(TH)
    thrust, alpha, residual = np.zeros(r), np.zeros(r), np.zeros(6)
    for tau in tau_seq:
        a = direct.allocate(tau, dt=1.0)
        b = public.allocate(tau, dt=1.0)
        if direct.compiled:
            into.allocate_into(tau, 1.0, None, np.ones(r), thrust, alpha, residual)
            np.testing.assert_array_equal(thrust, a.thrust)
            np.testing.assert_array_equal(alpha, a.alpha)
        np.testing.assert_allclose(b.thrust, a.thrust, rtol=1e-9, atol=1e-6)
        np.testing.assert_allclose(b.alpha, a.alpha, atol=1e-9)


def test_rate_term_ramps_the_total_thrust() -> None:
    """A step of surge demand on an aligned bank with the rate term R: each call the total
    thrust rises by at least R dt and at most to (S_prev + R dt) / cos h (the row bounds
    sum u(mid_i) . F_i, and a unit may point up to h off mid), the slack taking the rest,
    until it meets the demand, then holds it; a step down is followed at once."""
    x, rate, dt = 8e5, 1.5e5, 1.0
    cos_h = math.cos(TH[0].azimuth_rate * dt)
    qp = QPAllocator(TH, thrust_sum_ratio=1.5, thrust_sum_rate=rate)
    qp.allocate([0.0, 0.0, 0.0])  # free: the units stay at their installed angles
    prev = float(np.sum(qp.allocate([1.0, 0.0, 0.0]).thrust))  # free: all turn ahead
    steps = 0
    for _ in range(8):
        res = qp.allocate([x, 0.0, 0.0], dt=dt)
        total = float(np.sum(res.thrust))
        assert min(prev + rate * dt, x) * (1 - 1e-9) <= total
        assert total <= (prev + rate * dt) / cos_h * (1 + 1e-9)
        steps += res.shortfall > 1e-9
        prev = total
    assert 4 <= steps <= 5  # 0.8 MN at 0.15 MN/s: 5.3 s (less with the cos h leeway)
    assert res.shortfall < 1e-12
    np.testing.assert_allclose(np.sum(res.thrust), x, rtol=1e-9)
    down = qp.allocate([0.2 * x, 0.0, 0.0], dt=dt)
    np.testing.assert_allclose(np.sum(down.thrust), 0.2 * x, rtol=1e-9)
    assert down.shortfall < 1e-12


def test_bad_bound_input_raises() -> None:
    with pytest.raises(ValueError, match="thrust_sum_ratio = 0.5"):
        QPAllocator(TH, thrust_sum_ratio=0.5)
    with pytest.raises(ValueError, match="thrust_sum_floor = -1"):
        QPAllocator(TH, thrust_sum_ratio=1.5, thrust_sum_floor=-1.0)
    with pytest.raises(ValueError, match="thrust_sum_rate = 0.0"):
        QPAllocator(TH, thrust_sum_ratio=1.5, thrust_sum_rate=0.0)
    with pytest.raises(ValueError, match="needs thrust_sum_ratio"):
        QPAllocator(TH, thrust_sum_rate=1e5)


def test_cap_bounds_the_steady_power_however_the_azimuths_stand() -> None:
    """The cap S_max: a unit's bollard power c |F|^(3/2) <= (P_u / T_u) |F| below its
    capacity, so the planned thrusts' power stays below (P_u / T_u) S_max / cos h over the
    scattered, turning demands (where the plain QP exceeds it); and an aligned bank asked
    for more than the cap gives exactly the cap (analytic)."""
    s_max = 1.2e6
    per_newton = max(t.max_power / t.thrust_capacity for t in TH)
    limit = per_newton * s_max / math.cos(TH[0].azimuth_rate)
    bounded = QPAllocator(TH, thrust_sum_ratio=1.5, thrust_sum_max=s_max)
    plain = QPAllocator(TH)
    big = [(np.array([2e6 * math.cos(k), 2e6 * math.sin(k), 5e6]), k) for k in range(40)]
    worst_b = worst_p = 0.0
    alpha = ALPHA_SCATTER.copy()
    for tau, _ in big:
        rb = bounded.allocate(tau, dt=1.0, alpha_present=alpha)
        rp = plain.allocate(tau, dt=1.0, alpha_present=alpha)
        alpha = rb.alpha
        worst_b = max(worst_b, rb.total_power)
        worst_p = max(worst_p, rp.total_power)
    assert worst_b <= limit * (1 + 1e-9)
    assert worst_p > limit
    aligned = QPAllocator(TH, thrust_sum_ratio=1.5, thrust_sum_max=s_max)
    aligned.allocate([1.0, 0.0, 0.0])  # free: all turn ahead
    res = aligned.allocate([2e6, 0.0, 0.0], dt=1.0)
    np.testing.assert_allclose(np.sum(res.thrust), s_max, rtol=1e-9)
    np.testing.assert_allclose(res.residual, [2e6 - s_max, 0.0, 0.0], atol=1e-6 * s_max)


ALPHA_SCATTER = wrap_pi(np.random.default_rng(5).uniform(-math.pi, math.pi, len(TH)))


def test_scenario_field_checked_scaled_and_passed_on() -> None:
    """``thrusters.thrust_sum_bound``: refused with the field for a bad ratio or with the
    pseudo-inverse; floor and cap scale as forces (x lam^3), the rate as force per time
    (x lam^2.5); the allocation block builds its QP with the bound."""
    from pydantic import ValidationError

    from posmoor.thrusters.blocks import AllocationBlock
    from posmoor.thrusters.config import ThrustersConfig, scale_thrusters_config

    with pytest.raises(ValidationError, match="ratio"):
        ThrustersConfig.model_validate({"thrust_sum_bound": {"ratio": 0.9}})
    with pytest.raises(ValidationError, match="thrust_sum_bound is set with method"):
        ThrustersConfig.model_validate(
            {"method": "pseudo-inverse", "thrust_sum_bound": {"ratio": 1.5}}
        )
    cfg = ThrustersConfig.model_validate(
        {"thrust_sum_bound": {"ratio": 1.5, "floor": 1e4, "rate": 3e5, "max": 1.8e6}}
    )
    small = scale_thrusters_config(cfg, 1.0 / 50.0).thrust_sum_bound
    assert small.ratio == 1.5
    assert small.floor == pytest.approx(1e4 / 50.0**3, rel=1e-12)
    assert small.max == pytest.approx(1.8e6 / 50.0**3, rel=1e-12)
    assert small.rate == pytest.approx(3e5 / 50.0**2.5, rel=1e-12)
    assert ThrustersConfig().thrust_sum_bound is None
    block = AllocationBlock(cfg, TH, open_loop=True)
    qp = block._make_allocator()
    assert (qp.thrust_sum_ratio, qp.thrust_sum_floor) == (1.5, 1e4)
    assert (qp.thrust_sum_rate, qp.thrust_sum_max) == (3e5, 1.8e6)
    assert AllocationBlock(ThrustersConfig(), TH, open_loop=True)._make_allocator()._bound[0] == 0


# -- in the loop ------------------------------------------------------------------------------
BOUND_OV = [
    "duration=60",
    "output.interval=1.0",
    "thrusters.thrust_sum_bound={ratio: 1.5, rate: 1.0e5, max: 1.0e6}",
]


@pytest.fixture(scope="module")
def bounded_runs():
    """thesis-study for 60 s with a bound that binds (PID positioning from the start), run
    with the fused control samples, one block at a time, and without the bound."""
    import posmoor
    from posmoor.simulation.engine import Simulation

    out = {}
    for key, extra in (("fused", BOUND_OV), ("blocks", BOUND_OV), ("plain", BOUND_OV[:2])):
        sim = Simulation(posmoor.load_scenario("thesis-study", extra))
        sim.fuse = key != "blocks"
        out[key] = sim.run().dataset
    return out


def test_in_the_loop_bound_holds_and_fused_path_is_bit_identical(bounded_runs) -> None:
    """The chain's fused samples (simulation/chain.py) give the same numbers as the blocks
    one by one with the bound on; the commanded total thrust keeps to the cap and the rate
    (within cos h), which the plain allocation exceeds in the same run."""
    from tests.equality import assert_same_results

    fused, blocks, plain = bounded_runs["fused"], bounded_runs["blocks"], bounded_runs["plain"]
    assert_same_results(fused, blocks)
    cos_h = math.cos(TH[0].azimuth_rate * 1.0)
    total = np.abs(fused.thrust_cmd.values).sum(axis=1)
    assert total.max() <= 1.0e6 / cos_h * (1 + 1e-9)
    assert np.all(np.diff(total) <= (total[:-1] + 1.0e5) / cos_h - total[:-1] + 1e-6)
    assert np.abs(plain.thrust_cmd.values).sum(axis=1).max() > 1.2e6


def test_resumed_bounded_run_is_the_whole_run(bounded_runs, tmp_path) -> None:
    """Checkpoint and resume mid-run (the bound's S_prev is allocator state): the resumed
    record equals the run without a stop."""
    import posmoor
    from tests.equality import assert_same_results
    from tests.stopping import stop_and_resume

    _, res = stop_and_resume(posmoor.load_scenario("thesis-study", BOUND_OV), tmp_path, 25.0)
    assert_same_results(res.dataset, bounded_runs["fused"])
