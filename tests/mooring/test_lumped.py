"""Lumped-mass lines: statics against the catenary, energy conservation order, MoorDyn peer."""

import dataclasses
import math

import numpy as np
import pytest

from posmoor.mooring.catenary import solve_catenary
from posmoor.mooring.line_types import studless_chain
from posmoor.mooring.lumped import LumpedMassLines, rk2_stable_dt

CHAIN = studless_chain(0.084, "R4")
DEPTH, LENGTH = 200.0, 1365.0
# The north-sea line: anchor on a 1400 m radius at 40 deg clockwise from x (NED, so towards
# east), fairlead at (59, 47.5, 15) in the body frame (= NED at rest).
_A = math.radians(40.0)
ANCHOR = np.array([[1400.0 * math.cos(_A), 1400.0 * math.sin(_A), DEPTH]])
FAIRLEAD = np.array([[59.0, 47.5, 15.0]])


def north_sea_line(n_segments: int = 20, **kwargs) -> LumpedMassLines:
    # Frictionless seabed unless asked (MoorDyn's default, and the catenary checks below).
    kwargs.setdefault("seabed_friction", 0.0)
    return LumpedMassLines.from_catenary(
        ANCHOR, FAIRLEAD, LENGTH, CHAIN, n_segments, DEPTH, **kwargs
    )


def hold(lines: LumpedMassLines, seconds: float, dt_vessel: float = 0.1) -> None:
    """Step with every fairlead held still."""
    fp = lines.r[:, -1, :].copy()
    zero = np.zeros_like(fp)
    for _ in range(int(round(seconds / dt_vessel))):
        lines.step(lines.t, dt_vessel, fp, fp, zero, zero)


def test_initial_state_is_the_catenary_at_rest():
    lines = north_sea_line(20)
    assert lines.r.shape == (1, 21, 3) and np.all(lines.v == 0.0)
    np.testing.assert_array_equal(lines.r[0, 0], ANCHOR[0])
    np.testing.assert_array_equal(lines.r[0, -1], FAIRLEAD[0])
    # The laid part rests on the seabed, the hanging part rises monotonically to the fairlead.
    z = lines.r[0, :, 2]
    assert np.all(np.diff(z) <= 1e-9) and np.sum(np.isclose(z, DEPTH)) >= 5


def test_static_state_converges_to_catenary_with_segments():
    """(1) Fairlead and anchor node forces after settling approach the catenary as n grows."""
    x_f = float(np.hypot(*(FAIRLEAD[0, :2] - ANCHOR[0, :2])))
    ref = None
    errors = []
    for n in (5, 10, 20):
        lines = north_sea_line(n)
        change = lines.settle(duration=300.0)
        assert change < 1e-6
        if ref is None:
            # Frictionless seabed in both (MoorDyn's default).
            ea, w = lines.ea[0, 0], lines.wet_weight[0, 0]
            ref = solve_catenary(x_f, DEPTH - 15.0, LENGTH, ea, w, 0.0)
        t_f, t_a = lines.tensions()
        errors.append((abs(t_f[0] / ref.t_f - 1.0), abs(t_a[0] / ref.t_a - 1.0)))
    e_f = [e[0] for e in errors]
    e_a = [e[1] for e in errors]
    assert e_f[0] > e_f[1] > e_f[2] and e_a[0] > e_a[1] > e_a[2]
    assert e_f[2] < 0.01 and e_a[2] < 0.01
    # Second order in the segment length (measured ratios 4.3 and 4.1).
    assert e_f[0] / e_f[1] > 3.0 and e_f[1] / e_f[2] > 3.0


def test_settled_state_is_static_under_the_dynamic_stepper():
    lines = north_sea_line(20)
    lines.settle()
    t0 = lines.tensions()[0].copy()
    hold(lines, 30.0)
    assert np.max(np.abs(lines.v)) < 1e-3
    np.testing.assert_allclose(lines.tensions()[0], t0, rtol=1e-4)


def _conservative_run(dt: float, seconds: float = 10.0) -> tuple[float, float]:
    # A suspended line (seabed far below) with fixed ends, no drag, no internal damping and no
    # added mass, started with a 2 m/s transverse velocity. Added mass is off because with a
    # tangent-dependent mass matrix M(r) the equation M(r) a = F (thesis eq. 2.17, MoorDyn)
    # omits the dM/dt v term and is not energy-conserving even in exact arithmetic.
    lt = dataclasses.replace(CHAIN, cd_normal=0.0, cd_axial=0.0, ca_normal=0.0, ca_axial=0.0)
    anc = np.array([[0.0, 0.0, 300.0]])
    fai = np.array([[400.0, 0.0, 50.0]])
    lines = LumpedMassLines.from_catenary(
        anc, fai, 500.0, lt, 10, 1000.0, internal_damping=0.0, seabed_damping=0.0, dt=dt
    )
    s = np.linspace(0.0, 1.0, 11)
    lines.v[0, :, 1] = 2.0 * np.sin(np.pi * s)
    e0 = lines.energy().sum()
    kinetic0 = lines.energy()[0, 0]
    drift = 0.0
    fp = lines.r[:, -1, :].copy()
    zero = np.zeros_like(fp)
    for _ in range(int(round(seconds / 0.1))):
        lines.step(lines.t, 0.1, fp, fp, zero, zero)
        drift = max(drift, abs(lines.energy().sum() - e0))
    return drift, kinetic0


def test_energy_is_conserved_to_the_scheme_order():
    """(2) Kinetic + elastic + gravitational-buoyant energy drift falls >= 4x per halved step.

    RK2 is second order; on the oscillatory modes its energy error is one order higher
    (|R(i y)|^2 = 1 + y^4/4 per step), and the measured ratios are about 8.5 and 7.7.
    """
    drifts = []
    for dt in (1e-3, 5e-4, 2.5e-4):
        drift, kinetic0 = _conservative_run(dt)
        drifts.append(drift / kinetic0)
    assert drifts[2] < 1e-3
    for coarse, fine in zip(drifts, drifts[1:], strict=False):
        assert coarse / fine > 4.0 * 0.9


def test_stable_dt_needs_internal_damping_and_is_respected_by_default():
    l0 = LENGTH / 20
    args = (l0, CHAIN.ea)
    rest = (CHAIN.mass_per_length, CHAIN.d_volume, 1.0, 0.5, 3.0e6, 3.0e5)
    assert rk2_stable_dt(*args, 0.0, *rest) == 0.0
    ba = 0.8 * l0 * math.sqrt(CHAIN.ea * CHAIN.mass_per_length)
    h = rk2_stable_dt(*args, ba, *rest)
    # Axial wave crossing time of a segment, l0/c, is the right order of magnitude.
    c = math.sqrt(CHAIN.ea / CHAIN.mass_per_length)
    assert 0.5 * l0 / c < h < 2.0 * l0 / c
    lines = north_sea_line(20)
    assert lines.dt == pytest.approx(0.8 * lines.stable_dt())


def test_released_line_stops_pulling_and_its_end_falls():
    lines = north_sea_line(20)
    lines.settle()
    fp = lines.r[:, -1, :].copy()
    zero = np.zeros_like(fp)
    f = lines.step(0.0, 0.1, fp, fp, zero, zero)
    assert np.linalg.norm(f[0]) > 5e5
    lines.release(0)
    for _ in range(100):
        f = lines.step(lines.t, 0.1, fp, fp, zero, zero)
    np.testing.assert_array_equal(f[0], 0.0)
    assert lines.tensions()[0][0] == 0.0
    end = lines.r[0, -1]
    assert end[2] > fp[0, 2] + 20.0  # the free end sinks (NED z down)
    assert np.all(np.isfinite(lines.r))


def test_current_drags_a_settled_line_downstream():
    lines = north_sea_line(20, current=(0.0, 1.0))
    y0 = lines.r[0, 1:-1, 1].copy()
    hold(lines, 20.0)
    # Suspended nodes move east with a 1 m/s eastward current (NED y).
    hanging = lines.r[0, 1:-1, 2] < DEPTH - 1.0
    assert np.all(lines.r[0, 1:-1, 1][hanging] > y0[hanging])


# ---- MoorDyn peer -------------------------------------------------------------------------


def _peer_module():
    pytest.importorskip("moordyn")
    from posmoor.mooring import moordyn_peer

    return moordyn_peer


def test_same_static_state_as_moordyn():
    peer_mod = _peer_module()
    lines = north_sea_line(20)
    lines.settle()
    peer = peer_mod.MoorDynPeer.from_lumped(lines, dt=0.005, ic_threshold=1e-9)
    peer.init()
    try:
        np.testing.assert_allclose(peer.node_positions(0), lines.r[0], atol=0.05)
        np.testing.assert_allclose(peer.fairlead_tensions(), lines.tensions()[0], rtol=1e-3)
    finally:
        peer.close()


def test_forced_surge_tension_statistics_match_moordyn():
    """(3) x = 10 sin(2 pi t / 150) m after a 150 s ramp: mean, std, max, min within 2 %.

    Both models start from their own static lumped-mass state (posmoor: catenary + settle;
    MoorDyn: its IC solver at threshIC 1e-9, from its catenary) and see the same piecewise-
    linear fairlead path at a 0.1 s vessel step; MoorDyn RK2 at 5 ms, posmoor at its default
    sub-step (27 ms). Measured differences are below 0.03 %.
    """
    peer_mod = _peer_module()
    lines = north_sea_line(20)
    lines.settle()
    peer = peer_mod.MoorDynPeer.from_lumped(lines, dt=0.005, ic_threshold=1e-9)
    peer.init()
    period, amp, ramp, dt_v, t_end = 150.0, 10.0, 150.0, 0.1, 600.0

    def fairlead(t):
        s = min(t / ramp, 1.0)
        g, dg = s * s * (3.0 - 2.0 * s), (6.0 * s * (1.0 - s) / ramp if t < ramp else 0.0)
        w = 2.0 * math.pi / period
        x, xd = amp * math.sin(w * t), amp * w * math.cos(w * t)
        return FAIRLEAD + [[g * x, 0.0, 0.0]], np.array([[g * xd + dg * x, 0.0, 0.0]])

    n = int(round(t_end / dt_v))
    ten = np.empty((n, 2))
    try:
        for k in range(n):
            t = k * dt_v
            p0, v0 = fairlead(t)
            p1, v1 = fairlead(t + dt_v)
            lines.step(t, dt_v, p0, p1, v0, v1)
            peer.step(t, dt_v, p0, p1)
            ten[k] = lines.tensions()[0][0], peer.fairlead_tensions()[0]
    finally:
        peer.close()
    keep = np.arange(1, n + 1) * dt_v > ramp
    ours, theirs = ten[keep, 0], ten[keep, 1]
    assert np.std(theirs) > 1e5  # the motion really loads the line
    for stat in (np.mean, np.std, np.max, np.min):
        assert stat(ours) == pytest.approx(stat(theirs), rel=0.02), stat.__name__


def test_seabed_friction_holds_the_laid_chain():
    """Optional Coulomb friction: a 10 m offset drags the laid chain less, and stays stable."""
    moved = []
    for mu in (0.0, 1.0):
        lines = north_sea_line(20, seabed_friction=mu)
        lines.settle()
        r0 = lines.r[0].copy()
        for k in range(200):
            t = k * 0.1
            p0 = FAIRLEAD + [[10.0 * min(t / 20.0, 1.0), 0.0, 0.0]]
            p1 = FAIRLEAD + [[10.0 * min((t + 0.1) / 20.0, 1.0), 0.0, 0.0]]
            vel = np.array([[0.5 if t < 20.0 else 0.0, 0.0, 0.0]])
            lines.step(t, 0.1, p0, p1, vel, vel)
        assert np.all(np.isfinite(lines.r))
        laid = np.isclose(r0[:, 2], DEPTH, atol=0.01)
        laid[0] = False
        moved.append(np.max(np.linalg.norm(lines.r[0, laid, :2] - r0[laid, :2], axis=1)))
    assert moved[1] < 0.5 * moved[0]


def test_forced_surge_damping_with_a_moordyn_line_type_matches_moordyn():
    """Energy the lines take per cycle of a 5 m, 30 s surge: within 1 % of MoorDyn v2.

    The line type's ``cd_axial`` goes to MoorDyn unchanged as ``CdAx``: both codes apply it to
    the surface pi D per length (MoorDyn v2 line types, MoorPy's library). Measured 0.2 %;
    with the axial drag on D instead (the definition before), 7.6 % less damping than MoorDyn.
    """
    peer_mod = _peer_module()
    lines = north_sea_line(20)
    lines.settle()
    peer = peer_mod.MoorDynPeer.from_lumped(lines, dt=0.005, ic_threshold=1e-9)
    peer.init()
    period, amp, dt_v, n_cyc = 30.0, 5.0, 0.1, 3
    w = 2.0 * math.pi / period

    def fairlead(t):
        s = min(t / period, 1.0)  # one period of smooth ramp
        g, dg = s * s * (3.0 - 2.0 * s), (6.0 * s * (1.0 - s) / period if t < period else 0.0)
        x, xd = amp * math.sin(w * t), amp * w * math.cos(w * t)
        return FAIRLEAD + [[g * x, 0.0, 0.0]], np.array([[g * xd + dg * x, 0.0, 0.0]])

    work = np.zeros(2)
    try:
        for k in range(int(round((n_cyc + 2) * period / dt_v))):
            t = k * dt_v
            p0, v0 = fairlead(t)
            p1, v1 = fairlead(t + dt_v)
            ours = lines.step(t, dt_v, p0, p1, v0, v1)[0]
            theirs = peer.step(t, dt_v, p0, p1)[0]
            if t >= 2.0 * period - 1e-9:  # after the ramp and one settling cycle
                dx = (p1 - p0)[0]
                work -= (ours @ dx, theirs @ dx)
    finally:
        peer.close()
    per_cycle = work / n_cyc
    assert per_cycle[1] > 5e5  # the motion really dissipates energy [J per cycle]
    assert per_cycle[0] == pytest.approx(per_cycle[1], rel=0.01)


def _surge_work_per_cycle(lines, peer, period=30.0, amp=5.0, n_cyc=3, dt_v=0.1):
    """Energy [J] per cycle each model's line takes from the fairlead in a 5 m, 30 s surge."""
    w = 2.0 * math.pi / period

    def fairlead(t):
        s = min(t / period, 1.0)
        g, dg = s * s * (3.0 - 2.0 * s), (6.0 * s * (1.0 - s) / period if t < period else 0.0)
        x, xd = amp * math.sin(w * t), amp * w * math.cos(w * t)
        return FAIRLEAD + [[g * x, 0.0, 0.0]], np.array([[g * xd + dg * x, 0.0, 0.0]])

    work = np.zeros(2)
    peer.init()
    try:
        for k in range(int(round((n_cyc + 2) * period / dt_v))):
            t = k * dt_v
            p0, v0 = fairlead(t)
            p1, v1 = fairlead(t + dt_v)
            ours = lines.step(t, dt_v, p0, p1, v0, v1)[0] if lines is not None else None
            theirs = peer.step(t, dt_v, p0, p1)[0]
            if t >= 2.0 * period - 1e-9:
                dx = (p1 - p0)[0]
                work -= (0.0 if ours is None else ours @ dx, theirs @ dx)
    finally:
        peer.close()
    return work / n_cyc


@pytest.mark.slow
def test_forced_surge_damping_with_seabed_friction_against_moordyn():
    """Friction on (chain, mu = 1): why MoorDyn-C and posmoor differed by 17 %, and how close
    they are with the same friction law.

    MoorDyn-C 2.7 applies ``min(FricDamp mu |v|, mu |B_z|)``: its ``FricDamp`` (200 by default)
    is a damping per node [N s/m], not per unit normal force, so on an 82 kN chain node it
    saturates only above 400 m/s and is a weak viscous term: friction changes MoorDyn's figure
    by 0.1 % and posmoor's Coulomb friction (regularised below v_c = 5 mm/s) takes 17 % more.
    With ``FricDamp = |B_z| / v_c`` on the laid nodes MoorDyn's law is posmoor's
    Coulomb law: 2.7 % apart at v_c = 5 mm/s (2.4 % at 1 mm/s, 4.0 % at 20 mm/s; MoorDyn
    converged in dtM). The rest is not explained yet (posmoor's stick springs hold a reversing
    node where MoorDyn's viscous regularisation lets it creep); docs/references.md.
    """
    peer_mod = _peer_module()
    v_c = 0.005
    lines = north_sea_line(20, seabed_friction=1.0, friction_velocity=v_c)
    lines.settle()
    # the laid node's normal force: its submerged weight
    normal = float(lines.wet_weight[0, 0] * lines.seg_length[0, 0])  # per element (L, n)
    plain = north_sea_line(20)
    plain.settle()
    md_plain = peer_mod.MoorDynPeer.from_lumped(plain, dt=0.005, ic_threshold=1e-9)
    md_default = peer_mod.MoorDynPeer.from_lumped(plain, dt=0.005, ic_threshold=1e-9, friction=1.0)
    w_plain = _surge_work_per_cycle(None, md_plain)[1]
    ours_default, w_default = _surge_work_per_cycle(
        north_sea_line(20, seabed_friction=1.0, friction_velocity=v_c), md_default
    )
    # MoorDyn's default FricDamp barely changes its damping; posmoor's Coulomb friction does
    assert abs(w_default / w_plain - 1.0) < 0.005
    assert ours_default / w_default - 1.0 > 0.1
    coulomb = peer_mod.MoorDynPeer.from_lumped(
        lines, dt=0.0005, ic_threshold=1e-9, friction=1.0, fric_damp=normal / v_c
    )
    ours, theirs = _surge_work_per_cycle(lines, coulomb)
    assert theirs > 1.1 * w_plain  # MoorDyn's friction now dissipates
    assert ours == pytest.approx(theirs, rel=0.03)


def test_dynamic_lines_at_rest_agree_with_the_catenary_with_its_friction():
    """Same layout, same line type (friction 1.0 for chain): the settled lumped-mass lines
    give the catenary's fairlead tension to 0.1 % at 80 segments (0.07 % measured; 0.63 % at
    20, converging as the segments shrink), instead of the frictionless state 2.4 % below it
    (the 1 076 kN against 1 108 kN on line 1 of the issue).
    """
    from posmoor.mooring.layouts import load_layout

    ms = load_layout("north-sea")
    qs = np.array([s.t_fair for s in ms.line_states(np.zeros(6))])
    types = [c.segments[0].line_type for c in ms.lines]
    errors = {}
    for n in (20, 80):
        pick = slice(None) if n == 80 else slice(0, 1)  # every line at 80, line 1 at 20
        lines = LumpedMassLines.from_catenary(
            ms.anchors[pick], ms.fairleads_body[pick], ms.length[pick], types[pick], n, ms.depth
        )
        np.testing.assert_array_equal(lines.mu, [t.seabed_friction for t in types][pick])
        lines.settle()
        errors[n] = np.abs(lines.tensions()[0] / qs[pick] - 1.0)
    assert np.max(errors[80]) < 1e-3 and errors[20][0] < 1e-2
    assert errors[20][0] > 3.0 * errors[80][0]
    # the same line without friction settles to the frictionless state, far from it
    plain = LumpedMassLines.from_catenary(
        ms.anchors[:1], ms.fairleads_body[:1], ms.length[:1], types[:1], 20, ms.depth,
        seabed_friction=0.0,
    )  # fmt: skip
    plain.settle()
    assert plain.tensions()[0][0] / qs[0] - 1.0 < -0.02


def test_static_friction_holds_the_settled_state():
    """A velocity-regularised friction alone vanishes at rest and the laid chain would creep
    back to the frictionless state; with the stick springs it stays where it settled."""
    lines = north_sea_line(20, seabed_friction=1.0)
    lines.settle()
    t0 = lines.tensions()[0].copy()
    hold(lines, 60.0)
    np.testing.assert_allclose(lines.tensions()[0], t0, rtol=1e-5)
    assert np.max(np.abs(lines.v)) < 1e-4


def test_lines_without_any_stable_step_are_refused_before_running():
    with pytest.raises(ValueError, match=r"seabed_damping=0\.0 Pa s/m must both be > 0"):
        north_sea_line(20, seabed_damping=0.0)
    with pytest.raises(ValueError, match=r"dt=-1\.0 must be a sub-step > 0 s"):
        north_sea_line(20, dt=-1.0)
