"""Alternative factor sets (ISO 19901-7, API RP 2SK) and the FLS over a site's scatter
diagram (issue 15 items 2-3): hand cases, closed forms, bad input."""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest

from posmoor.design import checks
from posmoor.design.checks import CheckPlan, assign_scatter, plan_from_dict, run_checks
from posmoor.design.fatigue import (
    SECONDS_PER_YEAR,
    cycles_to_failure,
    miner_damage,
    narrow_band_damage,
)
from posmoor.design.standards import STANDARDS, get_standard
from posmoor.metocean import get_site, scatter_from_site, scatter_from_table
from posmoor.mooring.layouts import load_layout
from posmoor.mooring.line_types import studless_chain
from tests.design.test_checks import _narrow_band, _resultset


def _system():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return load_layout("north-sea")


def _sinusoid_seeds(system, mean, amp, period, n_seeds=3, dt=1.0, duration=3 * 3600.0):
    t = np.arange(0.0, duration + dt, dt)
    rng = np.random.default_rng(11)
    return [
        np.tile((mean + amp * np.sin(2 * np.pi * t / period + rng.uniform(0, 6)))[:, None],
                (1, system.n_lines))
        for _ in range(n_seeds)
    ]  # fmt: skip


def test_every_factor_of_the_alternative_standards_is_cited_and_marked():
    for key in ("iso", "api"):
        std = get_standard(key)
        assert std.method == "wsd"
        name = "ISO 19901-7" if key == "iso" else "API RP 2SK"
        for f in [*std.wsd.values(), std.fatigue_factor]:
            assert name in f.source and f.label().endswith("; check)")
        for c in std.tn.values():
            assert name in c.source and c.check
    assert get_standard("API-RP-2SK") is STANDARDS["api"]


def test_unknown_standard_is_refused_naming_it():
    with pytest.raises(ValueError, match=r"standard='abs' is not known; use one of dnv, iso, api"):
        get_standard("abs")
    with pytest.raises(ValueError, match=r"standard='abs'"):
        run_checks(CheckPlan(standard="abs"))
    with pytest.raises(ValueError, match=r"standard='abs'"):
        plan_from_dict({"standard": "abs", "uls": ["missing.nc"]}, ".")


def test_cli_check_refuses_an_unknown_standard(tmp_path):
    from typer.testing import CliRunner

    from posmoor.cli.app import app

    res = CliRunner().invoke(app, ["check", str(tmp_path / "none"), "--standard", "abs"])
    assert res.exit_code == 2
    assert "standard='abs'" in res.output


@pytest.mark.parametrize("key", ["iso", "api"])
def test_working_stress_uls_and_als_hand_case(key):
    """Intact: SF 1.67 x T_MPM <= MBL (corroded); the utilisation is exactly that ratio."""
    system = _system()
    seeds = _sinusoid_seeds(system, 1.2e6, 2.0e5, 12.0)
    rs = _resultset(system, seeds)
    res = run_checks(CheckPlan(uls=rs, standard=key, design_life=20))
    assert res["standard"] == get_standard(key).title
    for row in res["uls"]:
        lt = system.lines[row["line"] - 1].segments[0].line_type
        mbl_c = checks.characteristic_strength(lt, row["zone"], 20)["mbl_corroded"]
        assert row["gamma_mean"] == row["gamma_dyn"] == 1.67
        assert row["t_d"] == pytest.approx(1.67 * row["t_mpm"], rel=1e-12)
        assert row["utilisation"] == pytest.approx(1.67 * row["t_mpm"] / mbl_c, rel=1e-12)
    # DNV on the same runs: the partial factors against 0.95 MBL
    dnv = run_checks(CheckPlan(uls=rs, design_life=20))["uls"][0]
    assert dnv["t_d"] == pytest.approx(1.4 * dnv["t_mean"] + 2.1 * dnv["t_dyn"], rel=1e-12)
    assert res["uls"][0]["s_c"] == pytest.approx(dnv["s_c"] / 0.95, rel=1e-12)


def test_api_tn_curve_and_sinusoid_miner_sum():
    api = get_standard("api")
    lt = studless_chain(0.084)
    # N R^3 = 316 (API RP 2SK studless chain): R = 0.1 -> N = 316 000
    assert cycles_to_failure(0.1 * lt.mbl, lt, api) == pytest.approx(316.0e3, rel=1e-12)
    amp, period, n_cyc = 0.05 * lt.mbl, 12.0, 400
    t = np.linspace(0.0, n_cyc * period, n_cyc * 48 + 1)
    d = miner_damage(0.3 * lt.mbl + amp * np.sin(2 * np.pi * t / period), lt, api)
    assert d == pytest.approx(n_cyc / (316.0 * (2 * amp / lt.mbl) ** -3.0), rel=2e-3)


def test_narrow_band_damage_with_the_api_curve_matches_rayleigh():
    # The closed form D = (T/T_z) (2 sqrt(2) sigma_R)^M Gamma(1 + M/2) / K for the range-ratio
    # curve (M = 3 for chain) against rainflow + Miner on a narrow-band Gaussian record.
    api = get_standard("api")
    lt = studless_chain(0.084)
    x, dur = _narrow_band(0, 5.0e5)
    tension = 0.3 * lt.mbl + 0.04 * lt.mbl * x
    tz = dur / np.count_nonzero((x[:-1] < 0) & (x[1:] >= 0))
    ref = narrow_band_damage(float(np.std(tension)), tz, dur, lt, api)
    sig_r = float(np.std(tension)) / lt.mbl
    assert ref == pytest.approx(
        dur / tz * (2 * math.sqrt(2) * sig_r) ** 3 * math.gamma(2.5) / 316.0, rel=1e-12
    )
    assert miner_damage(tension, lt, api) == pytest.approx(ref, rel=0.02)


def _small_scatter():
    # Hs bins 0-2-4-6 m (centres 1, 3, 5), Tp bins 0-8-12-20 s (centres 4, 10, 16)
    p = np.array([[0.20, 0.15, 0.05], [0.10, 0.20, 0.10], [0.02, 0.08, 0.10]])
    return scatter_from_table([0, 2, 4, 6], [0, 8, 12, 20], p)


def test_scatter_bins_are_lumped_into_no_milder_blocks():
    sc = _small_scatter()
    rows, above = assign_scatter(sc, [(3.0, 10.0), (5.0, 10.0), (5.0, 14.0)])
    # Hs 1 and Hs 3 rows -> the Hs 3 block (the lowest Hs at or above theirs); Hs 5 row:
    # Tp 4 and 10 -> Tp 10 block, Tp 16 -> Tp 14 block.
    assert [r["probability"] for r in rows] == pytest.approx([0.80, 0.10, 0.10], abs=1e-12)
    assert [r["bins"] for r in rows] == [6, 2, 1]
    assert above == 0.0
    rows, above = assign_scatter(sc, [(3.0, 10.0)])  # the Hs 5 row lies above every block
    assert rows[0]["probability"] == pytest.approx(1.0) and above == pytest.approx(0.20)


def test_fls_over_the_scatter_hand_case():
    """Two blocks of sinusoidal tension (known ranges, counts): damage per year = sum over
    blocks of P_b x (cycles / duration) / N(range_b) x seconds per year; life = 1/D;
    utilisation = DFF x D x design life, per segment."""
    system = _system()
    sc = _small_scatter()
    blocks = [(3.0, 10.0), (5.0, 14.0)]
    rows, _ = assign_scatter(sc, blocks)
    probs = [r["probability"] for r in rows]
    assert probs == pytest.approx([0.80, 0.20], abs=1e-12)
    amps, period, dur = (1.0e5, 2.5e5), 10.0, 3600.0
    sets = [_resultset(system, _sinusoid_seeds(system, 1.2e6, a, period, 2, 0.25, dur), 0.25)
            for a in amps]  # fmt: skip
    plan = CheckPlan(
        fls=list(zip(sets, probs, strict=True)),
        fls_scatter={"source": "hand", "blocks": rows, "above_highest_block": 0.0},
        design_life=20,
    )
    res = run_checks(plan)
    lt = system.lines[0].segments[0].line_type
    area = 2 * math.pi * lt.d**2 / 4  # studless chain T-N on two bar sections (DNV)
    expected = (
        sum(
            p * (dur / period) / dur / (6.0e10 * (2 * a / area / 1e6) ** -3.0)
            for p, a in zip(probs, amps, strict=True)
        )
        * SECONDS_PER_YEAR
    )
    row = [r for r in res["fls"] if r["line"] == 1][0]
    assert row["damage_per_year"] == pytest.approx(expected, rel=3e-3)
    assert row["fatigue_life_years"] == pytest.approx(1.0 / row["damage_per_year"], rel=1e-12)
    assert row["utilisation"] == pytest.approx(
        row["design_fatigue_factor"] * row["damage_per_year"] * 20, rel=1e-12
    )
    assert sum(row["damage_per_year_by_sea_state"]) == pytest.approx(row["damage_per_year"])
    assert res["fls_scatter"]["source"] == "hand"
    assert any("studless_chain" in c and "DNV-OS-E301" in c for c in res["tn_curves"])
    # the same plan under API RP 2SK: its T-N curve and fatigue factor 3
    plan.standard = "api"
    api = run_checks(plan)
    row = [r for r in api["fls"] if r["line"] == 1][0]
    expected = (
        sum(
            p * (dur / period) / dur / (316.0 * (2 * a / lt.mbl) ** -3.0)
            for p, a in zip(probs, amps, strict=True)
        )
        * SECONDS_PER_YEAR
    )
    assert row["damage_per_year"] == pytest.approx(expected, rel=3e-3)
    assert row["design_fatigue_factor"] == 3.0


def test_plan_fls_over_a_site_scatter(monkeypatch, tmp_path):
    """``fls: {site, blocks}`` takes the probabilities from the site model's scatter diagram
    (they sum to 1 over the blocks) and reads each block's results; the plot shows them."""
    system = _system()
    made = {}

    def fake_load(paths, label, skip=0.0):
        made[label] = paths
        amp = 1.0e5 if "1" in label else 2.0e5
        return _resultset(system, _sinusoid_seeds(system, 1.2e6, amp, 10.0, 2, 0.5, 1800.0), 0.5)

    monkeypatch.setattr(checks, "load_results", fake_load)
    spec = {"site": "north-sea", "hs_step": 1.0, "tp_step": 1.0,
            "blocks": [{"hs": 3.0, "tp": 9.0, "results": ["a.nc"]},
                       {"hs": 20.0, "tp": 15.0, "results": ["b.nc"]}]}  # fmt: skip
    plan = plan_from_dict({"fls": spec}, tmp_path)
    ref, above = assign_scatter(scatter_from_site(get_site("north-sea"), 1.0, 1.0),
                                [(3.0, 9.0), (20.0, 15.0)])  # fmt: skip
    assert [p for _, p in plan.fls] == pytest.approx([r["probability"] for r in ref])
    assert sum(p for _, p in plan.fls) == pytest.approx(1.0, abs=1e-9) and above == 0.0
    assert sorted(made) == ["fls.blocks[1]", "fls.blocks[2]"]
    res = run_checks(plan)
    assert res["fls_scatter"]["source"].startswith("site 'north-sea'")
    png = checks.plot_utilisation(res, tmp_path / "u.png")
    assert png.stat().st_size > 10_000


@pytest.mark.parametrize(
    ("spec", "match"),
    [
        ({"site": "north-sea", "blocks": [], "bins": 3}, r"fls key 'bins' is unknown"),
        ({"site": "north-sea", "scatter": "s.csv", "blocks": []}, r"give one of 'site'"),
        ({"site": "north-sea", "blocks": [{"hs": -1, "tp": 9, "results": ["a"]}]},
         r"fls.blocks\[1\].hs=-1 must be a number > 0"),
        ({"site": "north-sea", "hs_step": 0, "blocks": []}, r"fls.hs_step=0 must be"),
        ({"site": "atlantis", "blocks": [{"hs": 1, "tp": 9, "results": ["a"]}]}, r"atlantis"),
    ],
)  # fmt: skip
def test_bad_fls_scatter_plans_are_refused_before_reading_results(spec, match, tmp_path):
    with pytest.raises(ValueError, match=match):
        plan_from_dict({"fls": spec}, tmp_path)
