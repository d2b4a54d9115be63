"""Frequency-domain screen (posmoor.batch.screen): against time domain, and its plan option.

The time-domain reference: the default rig on the north-sea quasi-static catenaries, passive,
runs of RECORD + 600 s with the first 600 s left out (the release from the static equilibrium
rings the ~160 s surge mode). The statistical uncertainty of a standard deviation from a
record of length T of a narrow-band process at omega_n with damping ratio zeta is about
1 / (2 sqrt(zeta omega_n T)) (Bendat and Piersol 2010 sec. 8.2): for surge (T_n ~ 165 s,
zeta ~ 0.1) and a 60-min record, ~8 %; the wave-frequency part is far better determined. The
screen uses the run's own realised components (same amplitudes and frequencies), so only the
phases' beating is random.
"""

from __future__ import annotations

import numpy as np
import pytest
import yaml

import posmoor.batch as batch
from posmoor.batch import BatchError
from posmoor.batch.screen import _bin_pairs, _expected_abs, decide, screen_scenario
from posmoor.scenario.loader import load_scenario

RECORD = 3600.0  # [s] analysed record of the time-domain reference
SKIP = 600.0  # [s] start-up left out


SEEDS = (1, 2, 3)


@pytest.mark.slow
def test_fd_std_of_surge_and_most_loaded_line_within_10_percent_of_time_domain():
    """Default storm (Hs 5 m head sea, 15 m/s gusting wind, 0.5 m/s current), 3 seeds.

    Pooled over the seeds (3 x 60 min: sampling error of the pooled slow-drift std ~5 %);
    one seed alone scatters by +-8 % around the screen (measured: surge 0.89-1.08).
    """
    from posmoor.simulation.engine import simulate

    var_td = var_fd = tvar_td = tvar_fd = 0.0
    for seed in SEEDS:
        sc = load_scenario(
            "default", [f"duration={RECORD + SKIP}", "output.interval=1.0", f"seed={seed}"]
        )
        res = simulate(sc)
        ds = res.dataset
        sel = ds["time"].values >= SKIP
        eta = ds["eta"].values[sel]
        T = ds["line_tension_fairlead"].values[sel]
        fd = screen_scenario(sc, res.plant)
        i = int(np.argmax(fd.tension_max))  # the most loaded line by the screen
        assert i == int(np.argmax(T.max(axis=0))) or T.max(axis=0)[i] > 0.95 * T.max()
        var_td += eta[:, 0].var() / len(SEEDS)
        var_fd += fd.eta_std[0] ** 2 / len(SEEDS)
        tvar_td += T[:, i].var() / len(SEEDS)
        tvar_fd += fd.tension_std[i] ** 2 / len(SEEDS)
        # the mean offset is the static equilibrium: well inside the slow drift's scatter
        assert abs(fd.eta_mean[0] - eta[:, 0].mean()) < 0.15 * eta[:, 0].std()
    assert np.sqrt(var_fd) == pytest.approx(np.sqrt(var_td), rel=0.10)
    assert np.sqrt(tvar_fd) == pytest.approx(np.sqrt(tvar_td), rel=0.10)


def test_stochastic_linearisation_mean_abs_matches_monte_carlo():
    # E|Y| for Y ~ N(m, s^2): closed form against sampling (the drag linearisation 2 E|v|)
    rng = np.random.default_rng(3)
    m = np.array([0.0, -0.5, 0.3, 2.0])
    s = np.array([0.2, 0.1, 0.3, 0.0])
    y = m + s * rng.standard_normal((400_000, 4))
    np.testing.assert_allclose(_expected_abs(m, s), np.abs(y).mean(0), rtol=3e-3)


def test_pair_bins_keep_the_total_slow_drift_load_variance():
    # Newman's pair sums: the binned load spectrum holds exactly the variance of the pairs
    rng = np.random.default_rng(1)
    dw = rng.uniform(0.0, 1.5, 5000)
    F = rng.standard_normal((5000, 6))
    w, S = _bin_pairs(dw, F)
    np.testing.assert_allclose(S.sum(0), 0.5 * F.T @ F, rtol=1e-12)
    assert np.all(np.diff(w) > 0) and w.min() > 0


def test_screen_is_fast_and_consistent_with_the_equilibrium():
    from posmoor.simulation.engine import build_plant
    from posmoor.simulation.initial import static_equilibrium

    sc = load_scenario("default", ["duration=3600"])
    plant = build_plant(sc, 2)
    fd = screen_scenario(sc, plant)
    np.testing.assert_allclose(fd.eta_mean, static_equilibrium(sc, plant), atol=1e-9)
    # the storm drives the rig south (waves, wind and current going to ~190 deg)
    assert fd.eta_mean[0] < -3.0
    # total variance is the sum of its wave-frequency and slow-drift parts
    np.testing.assert_allclose(fd.eta_std**2, fd.eta_std_wf**2 + fd.eta_std_lf**2, rtol=1e-9)
    # slow drift dominates surge of a moored semi, wave frequency dominates heave
    assert fd.eta_std_lf[0] > 3 * fd.eta_std_wf[0] and fd.eta_std_wf[2] > 10 * fd.eta_std_lf[2]
    assert fd.line_utilisation_max < 1.0 and fd.offset_max > abs(fd.eta_mean[0])
    assert fd.wall_s < 30.0  # includes the plant's wave set-up; not a timing assertion of speed


def test_linearised_controller_holds_the_setpoint_and_cuts_the_slow_drift():
    sc = load_scenario("thesis-study", ["duration=3600"])
    passive = screen_scenario(sc)
    pm = screen_scenario(sc, controller=True)
    assert "controller is not in the screen" in passive.notes[0]
    # integral action: the mean position is the setpoint (0, 0, heading 0)
    np.testing.assert_allclose(pm.eta_mean[[0, 1, 5]], 0.0, atol=1e-9)
    # PID stiffness and damping at low frequency only: slow drift down, wave frequency kept
    assert pm.eta_std_lf[0] < 0.5 * passive.eta_std_lf[0]
    np.testing.assert_allclose(pm.eta_std_wf[2], passive.eta_std_wf[2], rtol=1e-6)
    with pytest.raises(ValueError, match="control mode"):
        screen_scenario(load_scenario("default", ["duration=600"]), controller=True)


def test_decide_runs_time_domain_only_near_a_limit():
    lim = {"offset": 20.0, "line_utilisation": 0.5}
    row = {"offset_max_m": 10.0, "line_utilisation_max": 0.3}
    assert decide(row, lim, 0.2, False) == "pass"
    assert decide(dict(row, offset_max_m=18.0), lim, 0.2, False) == "run"
    assert decide(dict(row, offset_max_m=30.0), lim, 0.2, False) == "fail"
    assert decide(row, lim, 0.2, True) == "run"  # closed loop: the screen has no controller
    assert decide({"error": "x"}, lim, 0.2, False) == "run"


def test_bad_screen_options_are_refused_naming_the_field():
    base = {"name": "s", "base": "default", "product": {"seed": [1]}}
    with pytest.raises(BatchError) as e:
        batch.load_plan(dict(base, screen={"margin": 1.5}))
    assert "screen.margin" in str(e.value) and "1.5" in str(e.value)
    with pytest.raises(BatchError) as e:
        batch.load_plan(dict(base, screen={"limits": {"offsett": 20.0}}))
    assert "offsett" in str(e.value) and "allowed" in str(e.value)


def test_plan_screen_skips_clear_cases_and_cli_screen_only_writes_the_table(tmp_path):
    from typer.testing import CliRunner

    from posmoor.cli import app

    plan = {
        "name": "scr",
        "base": "default",
        "set": ["duration=20", "output.interval=1.0"],
        "product": {"waves.hs": [2.0, 5.0]},
        # a generous offset limit: Hs 2 m is a clear pass; Hs 5 m is put near its limit
        "screen": {"margin": 0.2, "limits": {"offset": 200.0}},
    }
    ex = batch.expand(*batch.load_plan(plan))
    rows = batch.screen_plan(ex)
    lim = rows[1]["offset_max_m"]  # put the second case exactly on the limit
    plan["screen"]["limits"]["offset"] = lim
    rep = batch.run(plan, tmp_path / "store", serial=True, progress=False)
    dec = {r["hash"]: decide(r, {"offset": lim}, 0.2, False) for r in rows}
    assert dec[rows[1]["hash"]] == "run"
    assert set(rep.computed) == {h for h, d in dec.items() if d == "run"}
    assert set(rep.screened) == {h for h, d in dec.items() if d != "run"}
    assert (tmp_path / "store" / "screen" / "scr.csv").exists()

    pfile = tmp_path / "p.yaml"
    pfile.write_text(yaml.safe_dump(plan))
    out = tmp_path / "t.csv"
    r = CliRunner().invoke(app, ["batch", str(pfile), "--screen-only", "--screen-output", str(out)])
    assert r.exit_code == 0, r.output
    lines = out.read_text().splitlines()
    assert len(lines) == 3 and "surge_std_m" in lines[0] and "tension_std_kN" in lines[0]
