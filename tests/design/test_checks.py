"""Code checks (issue 15 item 3): ULS arithmetic, characteristic strength, rainflow against
ASTM E1049, narrow-band fatigue damage against the closed-form Rayleigh result, bad input."""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest

from posmoor.design.checks import (
    CheckPlan,
    ResultSet,
    characteristic_strength,
    characteristic_tension,
    design_tension,
    run_checks,
)
from posmoor.design.fatigue import (
    SECONDS_PER_YEAR,
    cycles_to_failure,
    miner_damage,
    narrow_band_damage,
    rainflow_ranges,
)
from posmoor.design.standards import partial_factors
from posmoor.mooring.layouts import load_layout
from posmoor.mooring.line_types import polyester, spiral_strand_wire, studless_chain


def test_uls_design_tension_hand_case():
    # CC2: 1.40 x 2.0 MN + 2.10 x (3.5 - 2.0) MN = 5.95 MN; CC1: 1.10 x 2 + 1.50 x 1.5 = 4.45.
    assert design_tension(2.0e6, 3.5e6, "ULS", 2) == pytest.approx(5.95e6, rel=1e-15)
    assert design_tension(2.0e6, 3.5e6, "ULS", 1) == pytest.approx(4.45e6, rel=1e-15)
    assert design_tension(2.0e6, 3.5e6, "ALS", 1) == pytest.approx(3.65e6, rel=1e-15)


def test_characteristic_tension_from_seed_maxima():
    # Three 3-hour records with known means and maxima: the MPM is the Gumbel (moments) mode
    # u = mean(max) - gamma_E sqrt(6) s / pi, s the sample std of the maxima.
    dt = 1.0
    t = np.arange(0.0, 3 * 3600.0 + dt, dt)
    maxima = [3.2e6, 3.5e6, 3.9e6]
    series = []
    for mx in maxima:
        s = np.full(t.size, 2.0e6)
        s[5000] = mx
        s[5001] = 2.0e6 - (mx - 2.0e6)  # keeps the mean at 2.0 MN exactly
        series.append(s)
    ct = characteristic_tension(series, dt, method="moments")
    sd = np.std(maxima, ddof=1)
    u = np.mean(maxima) - 0.5772156649015329 * math.sqrt(6.0) * sd / math.pi
    assert ct["t_mean"] == pytest.approx(2.0e6, rel=1e-12)
    assert ct["t_mpm"] == pytest.approx(u, rel=1e-12)
    assert ct["t_dyn"] == pytest.approx(u - 2.0e6, rel=1e-12)


def test_characteristic_strength_with_corrosion():
    lt = studless_chain(0.084, "R4")
    s = characteristic_strength(lt, "bottom", 20.0)
    d_c = 84.0 - 0.4 * 20.0  # mm, DNV-OS-E301 bottom-zone allowance (check) over 20 years
    mbl_c = 0.0274 * d_c**2 * (44.0 - 0.08 * d_c) * 1e3
    assert s["mbl_corroded"] == pytest.approx(mbl_c, rel=1e-12)
    assert s["s_c"] == pytest.approx(0.95 * mbl_c, rel=1e-12)
    p = characteristic_strength(polyester(0.16), "catenary", 20.0)
    assert p["s_c"] == pytest.approx(0.95 * polyester(0.16).mbl)


def test_rainflow_reproduces_astm_e1049_example():
    # ASTM E1049-85 (reapproved 2017) section 5.4.4, Fig. 6: load -2 1 -3 5 -1 3 -4 4 -2.
    r, c = rainflow_ranges([-2, 1, -3, 5, -1, 3, -4, 4, -2])
    got = sorted(zip(r.tolist(), c.tolist(), strict=True))
    assert got == [(3.0, 0.5), (4.0, 1.5), (6.0, 0.5), (8.0, 1.0), (9.0, 0.5)]


def test_sinusoid_miner_sum_is_exact():
    lt = studless_chain(0.084)
    amp, period, n_cyc = 3.0e5, 12.0, 500
    t = np.linspace(0.0, n_cyc * period, n_cyc * 48 + 1)
    d = miner_damage(1.5e6 + amp * np.sin(2 * np.pi * t / period), lt)
    # n cycles of range 2A: D = n / N(2A), N = a_D s^-m (studless: 6e10, m 3), s on 2 bars.
    s = 2 * amp / (2 * math.pi * 0.084**2 / 4) / 1e6
    assert d == pytest.approx(n_cyc / (6.0e10 * s**-3.0), rel=2e-3)


def _narrow_band(seed: int, duration: float, band: float = 0.10, t0: float = 10.0):
    """Unit-variance Gaussian process with a flat spectrum over a relative band around 1/t0,
    random phases, by inverse FFT (a periodic record of the given duration), 40 samples per
    period."""
    dt = t0 / 40.0
    n = int(duration / dt) // 2 * 2
    f = np.fft.rfftfreq(n, dt)
    on = (f >= (1 - band / 2) / t0) & (f <= (1 + band / 2) / t0)
    spec = np.zeros(f.size, complex)
    spec[on] = np.exp(1j * np.random.default_rng(seed).uniform(0, 2 * np.pi, on.sum()))
    x = np.fft.irfft(spec, n)
    return x / x.std(), n * dt


def _damage_against_rayleigh(lt, duration):
    x, dur = _narrow_band(0, duration)
    tension = 0.3 * lt.mbl + 0.04 * lt.mbl * x
    d = miner_damage(tension, lt)
    tz = dur / np.count_nonzero((x[:-1] < 0) & (x[1:] >= 0))
    return d, narrow_band_damage(float(np.std(tension)), tz, dur, lt)


def test_narrow_band_gaussian_damage_matches_rayleigh():
    # Chain T-N (m = 3), 10 % bandwidth, 5e5 s (about 50 000 cycles): rainflow + Miner against
    # D = (T / T_z) (2 sqrt(2) sigma_s)^m Gamma(1 + m/2) / a_D.
    d, ref = _damage_against_rayleigh(studless_chain(0.084), 5.0e5)
    assert d == pytest.approx(ref, rel=0.02)


@pytest.mark.slow
def test_narrow_band_wire_damage_matches_rayleigh():
    # Spiral strand (m = 4.8) weighs the large ranges more: a 2e6 s record for 2 %.
    # (The polyester curve's M = 13.5 puts the damage in the far tail, beyond any record.)
    d, ref = _damage_against_rayleigh(spiral_strand_wire(0.09), 2.0e6)
    assert d == pytest.approx(ref, rel=0.02)


def _resultset(system, tension, dt=1.0):
    n = tension[0].shape[0]
    eta = [np.zeros((n, 6)) for _ in tension]
    tau = [np.tile(system.rest_load(), (n, 1)) for _ in tension]
    return ResultSet("synthetic", tension, tension, eta, tau, dt, system)


def test_run_checks_table_and_fls_per_year():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        system = load_layout("north-sea")
    dt = 1.0
    t = np.arange(0.0, 3 * 3600.0 + dt, dt)
    rng = np.random.default_rng(3)
    seeds = []
    for _ in range(3):
        base = 1.1e6 + 2.0e5 * np.sin(2 * np.pi * t / 12.0 + rng.uniform(0, 6))
        seeds.append(np.tile(base[:, None], (1, system.n_lines)) + rng.normal(0, 1e3, (t.size, 1)))
    rs = _resultset(system, seeds, dt)
    res = run_checks(CheckPlan(uls=rs, fls=[(rs, 0.25)], consequence_class=2, design_life=20))
    row = res["uls"][0]
    assert row["t_d"] == pytest.approx(1.4 * row["t_mean"] + 2.1 * row["t_dyn"], rel=1e-12)
    assert row["utilisation"] == pytest.approx(row["t_d"] / row["s_c"], rel=1e-12)
    assert "check" in " ".join(row["factors"])
    # FLS: damage per year = probability x (seed damage / duration) x seconds per year.
    lt = system.lines[0].segments[0].line_type
    rate = np.mean([miner_damage(s[:, 0], lt) / (t[-1]) for s in seeds])
    fl = [r for r in res["fls"] if r["line"] == 1][0]
    assert fl["damage_per_year"] == pytest.approx(0.25 * rate * SECONDS_PER_YEAR, rel=1e-9)
    assert fl["utilisation"] == pytest.approx(
        fl["design_fatigue_factor"] * fl["damage_per_year"] * 20, rel=1e-12
    )
    assert res["anchors"][0]["uplift_angle_deg"] == 0.0  # at rest: chain on the seabed


def test_unknown_consequence_class_is_refused():
    with pytest.raises(ValueError, match=r"consequence_class=3 is not a DNV-OS-E301 .*\[1, 2\]"):
        partial_factors("ULS", 3)
    with pytest.raises(ValueError, match=r"consequence_class=0"):
        run_checks(CheckPlan(consequence_class=0))


def test_cli_check_refuses_bad_class(tmp_path):
    from typer.testing import CliRunner

    from posmoor.cli.app import app

    res = CliRunner().invoke(app, ["check", str(tmp_path / "none"), "--cc", "3"])
    assert res.exit_code == 2
    assert "consequence_class=3" in res.output


def test_polyester_tn_curve():
    lt = polyester(0.16)
    # N = K R^-M (API RP 2SK): R = 0.1 -> 0.259 x 10^13.46.
    assert cycles_to_failure(0.1 * lt.mbl, lt) == pytest.approx(0.259 * 10**13.46, rel=1e-12)


def test_thruster_assistance_credit_and_use():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        system = load_layout("north-sea")
    dt = 1.0
    t = np.arange(0.0, 3 * 3600.0 + dt, dt)
    rng = np.random.default_rng(5)
    seeds = [np.tile((1.1e6 + 1e5 * np.sin(2 * np.pi * t / 12.0 + k))[:, None], (1, 8))
             + rng.normal(0, 1e3, (t.size, 1)) for k in range(3)]  # fmt: skip
    rs = _resultset(system, seeds, dt)
    thrust = np.zeros((t.size, 6))
    thrust[:, 0] = 2.0e6  # the runs pushed north with 2 MN on average
    rs.thrust = [thrust] * 3
    plan = CheckPlan(uls=rs, thruster_notation="TA", available_thrust=2.5e6)
    ta = run_checks(plan)["thruster_assistance"]
    # TA credits 70 % of the thrust left after the worst failure: 1.75 MN < 2 MN used.
    assert ta["credited_thrust"] == pytest.approx(0.7 * 2.5e6)
    assert ta["ULS"]["thrust_needed"] == 0.0  # the tensions pass without thrust
    assert ta["ULS"]["thrust_used_mean"] == pytest.approx(2.0e6)
    assert ta["ULS"]["pass"] is False
    plan.thruster_notation = "ATA"
    assert run_checks(plan)["thruster_assistance"]["ULS"]["pass"] is True
    plan.thruster_notation = "DP2"
    with pytest.raises(ValueError, match=r"thruster_notation='DP2' must be one of TA, ATA"):
        run_checks(plan)


def test_results_written_by_posmoor_run_are_read(tmp_path):
    # posmoor run writes CF-1.10 files (one variable per DOF): the checks read them, with the
    # same line tensions as the run's own dataset
    import posmoor
    from posmoor.design.checks import load_results

    res = posmoor.simulate("default", duration=300.0, seed=3)
    res.save(tmp_path, plots=False)
    rs = load_results([tmp_path])
    # (the start-up is not part of the record the checks read)
    keep = res.dataset["time"].values >= res.startup
    np.testing.assert_allclose(rs.tension[0], res.dataset["line_tension_fairlead"].values[keep])
