"""Model-test workflow: import with a channel mapping, Froude-scaled plan against the MCLab,
and simulation-versus-tank comparison on a synthetic test with a hidden damping change and on
the thesis's own decay tests (Tables 4.2 and 4.3), replayed through the full engine
(``waves.given``: the deterministic sea reconstructed from the measured elevation)."""

import dataclasses

import numpy as np
import pytest
import yaml

from posmoor.environment.waves import WaveComponents, wavenumber
from posmoor.tank.compare import (
    compare_decay,
    compare_record,
    reconstruct_waves,
    record_scenario,
    replay,
    simulate_record,
)
from posmoor.tank.io import TankError, check_mapping, import_tank
from posmoor.tank.plan import make_plan

DEG = np.pi / 180
NPERSEG = 8192


@pytest.fixture(scope="module")
def rig():
    from posmoor.scenario.loader import load_scenario
    from posmoor.simulation.engine import resolve_vessel_and_database

    sc = load_scenario("model-tank")
    vessel, db = resolve_vessel_and_database(sc)
    return sc, vessel, db


def _still() -> WaveComponents:
    z = np.zeros(0)
    return WaveComponents(z, z, z, z, z, z)


def _write_csv(path, columns: dict) -> None:
    names = list(columns)
    arr = np.column_stack([columns[n] for n in names])
    np.savetxt(path, arr, delimiter=",", header=",".join(names), comments="")


MAPPING = {
    "scale": 100,
    "frame": "z-up",
    "test": "waves",
    "shortest_wave_period": 0.6,
    "channels": {
        "time": {"channel": "Time", "unit": "s"},
        "wave_elevation": {"channel": "WaveProbe", "unit": "mm"},
        "heave": {"channel": "Z", "unit": "mm"},
        "pitch": {"channel": "Theta", "unit": "deg"},
    },
}


def test_import_converts_units_and_frame(tmp_path):
    t = np.arange(0, 20, 0.02)
    _write_csv(
        tmp_path / "r.csv",
        {"Time": t, "WaveProbe": 10 * np.cos(t), "Z": 5 + 0 * t, "Theta": 2 + 0 * t},
    )
    ds = import_tank(tmp_path / "r.csv", check_mapping(MAPPING))
    np.testing.assert_allclose(ds["wave_elevation"].values, 0.01 * np.cos(t))  # up stays up
    # z-up frame: heave up 5 mm is -0.005 m (z down), pitch flips sign with y
    assert ds["eta"].sel(dof="heave").values[0] == pytest.approx(-0.005)
    assert ds["eta"].sel(dof="pitch").values[0] == pytest.approx(-2 * DEG)
    assert np.isnan(ds["eta"].sel(dof="surge").values).all()
    full = import_tank(tmp_path / "r.csv", check_mapping(MAPPING), full_scale=True)
    assert full["time"].values[-1] == pytest.approx(t[-1] * 10)
    assert full["eta"].sel(dof="heave").values[0] == pytest.approx(-0.5)
    assert full["eta"].sel(dof="pitch").values[0] == pytest.approx(-2 * DEG)


def test_import_reads_mat_like_csv(tmp_path):
    from scipy.io import savemat

    t = np.arange(0, 20, 0.02)
    cols = {"Time": t, "WaveProbe": 10 * np.cos(t), "Z": 5 * np.sin(t), "Theta": 2 * np.cos(t)}
    _write_csv(tmp_path / "r.csv", cols)
    savemat(tmp_path / "r.mat", cols)
    a = import_tank(tmp_path / "r.csv", check_mapping(MAPPING))
    b = import_tank(tmp_path / "r.mat", check_mapping(MAPPING))
    np.testing.assert_allclose(b["eta"].values, a["eta"].values, rtol=1e-12, equal_nan=True)
    np.testing.assert_allclose(b["wave_elevation"].values, a["wave_elevation"].values)


def test_import_refuses_bad_input(tmp_path):
    t = np.arange(0, 20, 0.02)
    _write_csv(tmp_path / "r.csv", {"Time": t, "WaveProbe": t, "Z": t})  # no Theta
    with pytest.raises(TankError, match="channels.pitch.channel = 'Theta'"):
        import_tank(tmp_path / "r.csv", check_mapping(MAPPING))
    bad = dict(
        MAPPING, channels=dict(MAPPING["channels"], pitch={"channel": "Theta", "unit": "mm"})
    )
    with pytest.raises(TankError, match="channels.pitch.unit = 'mm' is a length"):
        check_mapping(bad)
    no_time = dict(MAPPING, channels={k: v for k, v in MAPPING["channels"].items() if k != "time"})
    with pytest.raises(TankError, match="channels.time: missing"):
        check_mapping(no_time)
    slow = np.arange(0, 20, 0.2)  # 5 Hz for 0.6 s waves: 3 samples per period
    _write_csv(tmp_path / "s.csv", {"Time": slow, "WaveProbe": slow, "Z": slow, "Theta": slow})
    with pytest.raises(TankError, match="sample rate 5 Hz too low"):
        import_tank(tmp_path / "s.csv", check_mapping(MAPPING))


def test_plan_is_froude_scaled_and_checked_against_the_mclab():
    plan = make_plan(
        {
            "scale": 100,
            "water_depth": 150,
            "thruster_max_thrust": 2e5,
            "sea_states": [{"name": "thesis", "hs": 6.0, "tp": 12.5, "duration": 10800}],
            "lines": [
                {"name": "chain", "mass_per_length": 150, "axial_stiffness": 8e8, "length": 1000}
            ],
        }
    )
    s = plan["sea_states"][0]
    assert s["height"] == pytest.approx(0.06) and s["period"] == pytest.approx(1.25)
    assert s["duration"] == pytest.approx(1080.0)
    # statistics of the slow drift ask for 200 surge cycles of 166 s: 9.2 h full, 55.5 min model
    slow = make_plan(
        {
            "scale": 100,
            "water_depth": 150,
            "slowest_period": 166.4,
            "sea_states": [{"name": "t", "hs": 6.0, "tp": 12.5, "slow_cycles": 200}],
        }
    )
    assert slow["sea_states"][0]["duration"] == pytest.approx(200 * 166.4 / 10)
    assert plan["lines"][0]["mass_per_length"] == pytest.approx(150 / 1e4 * 1000 / 1025)
    assert plan["lines"][0]["axial_stiffness"] == pytest.approx(8e8 / 1e6 * 1000 / 1025)
    assert plan["thruster_max_thrust"] == pytest.approx(0.2 * 1000 / 1025)
    assert plan["violations"] == []
    storm = make_plan(
        {
            "scale": 100,
            "water_depth": 300,
            "mooring_radius": 900,
            "sea_states": [{"name": "storm", "hs": 16.0, "tp": 17.0}],
        }
    )
    text = " | ".join(storm["violations"])
    assert "height 0.16 m model above the wave maker's irregular limit 0.15 m" in text
    assert "period 1.7 s model outside the wave maker's irregular range 0.6-1.5 s" in text
    assert "water_depth = 300 m -> 3 m model: deeper than the tank (1.5 m)" in text
    assert "mooring_radius = 900 m -> spread 18 m model: wider than the tank (6.45 m)" in text
    with pytest.raises(TankError, match="scale"):
        make_plan({"scale": 0.5, "water_depth": 100, "sea_states": []})


def _engine_decay(sc, t, i, x0, vessel=None):
    eta0 = np.zeros(6)
    eta0[i] = x0
    return simulate_record(record_scenario(sc, t, eta0=eta0, vessel=vessel), t)[0]


def test_thesis_decay_tests_table_4_2(rig):
    # free decays of the calibrated model-scale rig through the engine against thesis
    # Table 4.2 (T0 [s], zeta [-] at model scale); the linear replay gives the same
    sc, vessel, db = rig
    t = np.arange(0, 60, 0.01)
    table = {2: (2.1994, 0.0152, 0.01), 3: (3.8488, 0.0597, 1 * DEG), 4: (3.8217, 0.0659, 1 * DEG)}
    for i, (t0, zeta, x0) in table.items():
        x = _engine_decay(sc, t, i, x0)[:, i]
        r = compare_decay(t, x, x)
        assert r["measured"]["T0"] == pytest.approx(t0, rel=0.01), i
        assert r["measured"]["zeta"] == pytest.approx(zeta, rel=0.05), i
        eta0 = np.zeros(6)
        eta0[i] = x0
        xl = replay(db, vessel, _still(), t, np.pi, eta0=eta0)[:, i]
        assert np.max(np.abs(xl - x)) < 0.01 * x0, i


def test_thesis_moored_periods_table_4_3(rig):
    # moored decays through the engine (the linear mooring slot tuned to the Table 4.3
    # periods, the vessel's quadratic damping) against Table 4.3: T0 and the linear and
    # quadratic damping of the Steen (2012) fit xi_eq = xi_1 + xi_2 x_a (errata 13 rows)
    sc, _, _ = rig
    t = np.arange(0, 200, 0.02)
    table = {
        0: (16.6436, 0.0649, 0.3347, 0.05),
        1: (15.7633, 0.0649, 0.3347, 0.05),
        5: (13.9242, 0.0123, 1.0471, 4 * DEG),
    }
    for i, (t0, xi1, xi2, x0) in table.items():
        x = _engine_decay(sc, t, i, x0)[:, i]
        r = compare_decay(t, x, x, threshold=0.05 * x0)["measured"]
        assert r["T0"] == pytest.approx(t0, rel=0.01), i
        assert r["xi_1"] == pytest.approx(xi1, rel=0.02), i
        assert r["xi_2"] == pytest.approx(xi2, rel=0.03), i


def test_given_sea_is_the_engine_sea(rig):
    # waves.given: the engine's recorded elevation at CO is the components' sum (after the
    # ramp), and the scaling of a scenario scales the given sea with it
    from posmoor.errors import ScenarioError
    from posmoor.scenario.models import Scenario
    from posmoor.simulation.engine import simulate
    from posmoor.simulation.scaling import scale_scenario

    sc, _, _ = rig
    rng = np.random.default_rng(3)
    w = np.sort(rng.uniform(3.0, 7.0, 40))
    waves = WaveComponents(
        w, np.full(40, 0.004), rng.uniform(0, 2 * np.pi, 40), w * 0 + np.pi, wavenumber(w, 1.5), w
    )  # going south (direction_deg 180 of record_scenario), in the 1.5 m deep tank
    t = np.arange(0, 40, 0.04)
    r = simulate(record_scenario(sc, t, waves=waves))
    ramp = r.dataset.attrs["ramp_s"]
    tt = r.dataset.time.values
    # the plant's sea is given at the NED origin and recorded at the rig (its drift offset)
    x, y = r.dataset["eta"].values[:, 0], r.dataset["eta"].values[:, 1]
    at_rig = np.array([waves.elevation(ti, xi, yi)[0] for ti, xi, yi in zip(tt, x, y, strict=True)])
    k = tt > ramp
    np.testing.assert_allclose(r.dataset["wave_elevation"].values[k], at_rig[k], atol=1e-9)
    full = scale_scenario(record_scenario(sc, t, waves=waves), 100.0)
    g = full.waves.given
    assert g.omega[0] == pytest.approx(w[0] / 10) and g.amplitude[0] == pytest.approx(0.4)
    d = record_scenario(sc, t, waves=waves).model_dump()
    d["waves"]["given"]["phase"] = d["waves"]["given"]["phase"][:-1]
    with pytest.raises(ValueError, match="waves.given.phase has 39 values, waves.given.omega 40"):
        Scenario.model_validate(d)
    d = record_scenario(sc, t, waves=waves).model_dump()
    d["weather"] = {"time": [0.0, 20.0], "hs": [0.05, 0.06]}
    with pytest.raises(ScenarioError, match="weather.hs/tp/gamma with waves.given"):
        simulate(Scenario.model_validate(d))
    d = record_scenario(sc, t, waves=waves).model_dump()
    d["waves"]["spreading_s"] = 4.0
    with pytest.raises(ValueError, match="waves.spreading_s = 4.0 with waves.given"):
        Scenario.model_validate(d)
    d = record_scenario(sc, t, waves=waves).model_dump()
    d["waves"]["given"]["omega"][0] = -1.0
    with pytest.raises(ValueError, match=r"waves.given.omega = -1.0 rad/s: allowed: > 0"):
        Scenario.model_validate(d)


def test_engine_replay_of_an_engine_record_closes_the_loop(rig):
    # a model-tank run is the "tank record"; replayed from its own elevation (reconstructed
    # at 25 Hz) the engine gives back its wave-frequency motions, and the linear replay its
    # heave but not the surge slow drift it leaves out
    import xarray as xr

    from posmoor.simulation.engine import simulate

    sc, _, _ = rig
    r = simulate(sc.model_copy(update={"duration": 240.0}))
    d = r.dataset
    eta = d["eta"].values.copy()
    eta[:, [1, 3, 5]] = np.nan  # head sea: measure surge, heave, pitch
    probe = r.plant.waves.elevation(d.time.values)  # a fixed probe at the NED origin
    ds = xr.Dataset(
        {"eta": (("time", "dof"), eta), "wave_elevation": (("time",), probe)},
        coords={"time": d.time.values, "dof": d.dof.values},
        attrs={"test": "waves"},
    )
    rep, series = compare_record(ds, sc)
    sp = rep["spectra"]
    for dof in ("heave", "pitch"):
        assert sp[dof]["m0_simulated"] == pytest.approx(sp[dof]["m0_measured"], rel=0.03), dof
    k = series["t"] >= rep["reconstruction"]["startup_left_out_s"]
    err = series["eta_simulated"][k, 2] - eta[k, 2]
    assert np.sqrt(np.mean(err**2)) < 0.1 * np.std(eta[k, 2])
    lin, _ = compare_record(ds, sc, linear=True)
    assert lin["spectra"]["heave"]["m0_simulated"] == pytest.approx(
        sp["heave"]["m0_measured"], rel=0.05
    )
    assert lin["spectra"]["surge"]["m0_simulated"] < 0.2 * sp["surge"]["m0_measured"]


@pytest.mark.slow
def test_synthetic_tank_test_finds_hidden_damping_change(rig, tmp_path):
    # the "tank" is a model-scale posmoor run of a rig whose heave and pitch linear damping
    # is 30 % higher than the model's, measured with sensor noise; tank compare (engine path)
    # must find the damping difference within 10 % from the decay and from the H1 RAO
    from posmoor.vessel.io import load_vessel, save_vessel

    sc, vessel, _ = rig
    hidden = 0.30
    full = load_vessel(sc.vessel)
    DL = full.D_L.copy()
    DL[2, 2] *= 1 + hidden
    DL[4, 4] *= 1 + hidden
    truth = save_vessel(dataclasses.replace(full, D_L=DL), tmp_path / "truth.yaml")
    rng = np.random.default_rng(11)
    M = vessel.M_RB + vessel.M_A
    # 1) pitch decay, written as a z-up record in degrees with 0.005 deg noise
    fs = 50.0
    t = np.arange(0, 40, 1 / fs)
    x = _engine_decay(sc, t, 4, 3 * DEG, vessel=truth)[:, 4]
    _write_csv(
        tmp_path / "decay.csv",
        {"Time": t, "Theta": -x / DEG + 0.005 * rng.standard_normal(t.size)},
    )
    mp = dict(
        MAPPING, test="decay", channels={k: MAPPING["channels"][k] for k in ("time", "pitch")}
    )
    (tmp_path / "decay.yaml").write_text(yaml.safe_dump(mp))
    meas = import_tank(tmp_path / "decay.csv", tmp_path / "decay.yaml")
    rep, _ = compare_record(meas, sc)
    assert rep["path"] == "engine"
    r = rep["decay"]["pitch"]
    w0 = np.sqrt(vessel.G[4, 4] / M[4, 4])
    dzeta_true = hidden * vessel.D_L[4, 4] / (2 * w0 * M[4, 4])
    assert r["zeta_difference"] == pytest.approx(dzeta_true, rel=0.10)
    assert r["T0_ratio"] == pytest.approx(1.0, abs=0.01)
    # 2) broadband irregular waves (1-6 rad/s model) as a given sea of the "tank" run,
    # elevation and motions with sensor noise; the heave resonance (2.2 s) stands out of
    # the wave-frequency RAO, pitch's does not
    fs = 20.0  # 12 samples in the shortest (0.6 s) wave period
    t = np.arange(0, 1200, 1 / fs)
    # both runs (the "tank" and the model's) step at the record's 0.05 s, not the scenario's
    # 0.02 s (a third of the steps): omega dt <= 0.35 up to the probe band's 7 rad/s, where
    # RK4's amplitude and phase errors are below 1e-4 a cycle; measured, the heave damping
    # found moves from 4.41348e-3 to 4.41341e-3 (true 4.56e-3) and the spectra's m0 by 1e-4
    sc = sc.model_copy(update={"dt": 1 / fs})
    n = 1500  # dense enough that the narrow heave resonance (zeta 1.5 %) sees many
    w = np.sort(rng.uniform(1.0, 6.0, n))
    a = np.full(n, 0.03 / np.sqrt(n))
    waves = WaveComponents(
        w, a, rng.uniform(0, 2 * np.pi, n), np.zeros(n), wavenumber(w), np.full(n, 5 / n)
    )
    y, _ = simulate_record(record_scenario(sc, t, waves=waves, vessel=truth), t)
    zeta = waves.elevation(t)
    _write_csv(
        tmp_path / "waves.csv",
        {
            "Time": t,
            "WaveProbe": 1e3 * zeta + 0.2 * rng.standard_normal(t.size),
            "Z": -1e3 * y[:, 2] + 0.2 * rng.standard_normal(t.size),
            "Theta": -y[:, 4] / DEG + 0.01 * rng.standard_normal(t.size),
        },
    )
    (tmp_path / "waves.yaml").write_text(yaml.safe_dump(MAPPING))
    meas = import_tank(tmp_path / "waves.csv", tmp_path / "waves.yaml")
    tm = meas.time.values
    zm = meas["wave_elevation"].values
    rec = reconstruct_waves(tm, zm, 0.0, omega_band=(0.8, 7.0))
    # the band-limited reconstruction reproduces the record but for the probe noise (and the
    # periodic-extension mismatch at the two ends)
    assert np.sqrt(np.mean((rec.elevation(tm) - (zm - zm.mean())) ** 2)) < 0.05 * np.std(zm)
    rep, series = compare_record(meas, sc, nperseg=NPERSEG)
    assert rep["reconstruction"]["hm0"] == pytest.approx(4 * np.std(zeta), rel=0.03)
    sp = rep["spectra"]["heave"]
    # more damping in the tank: less heave variance than the model predicts, same peak
    assert sp["m0_measured"] < sp["m0_simulated"]
    assert sp["omega_peak_measured"] == pytest.approx(sp["omega_peak_simulated"], rel=0.05)
    c = rep["rao"]["heave"]
    assert c["n_band"] >= 4
    w3 = np.sqrt(vessel.G[2, 2] / M[2, 2])
    assert c["omega_n"]["measured"] == pytest.approx(w3, rel=0.02)
    dzeta3 = hidden * vessel.D_L[2, 2] / (2 * w3 * M[2, 2])
    assert c["zeta_difference"] == pytest.approx(dzeta3, rel=0.10)
    # pitch, resonant at 1.64 rad/s inside the band, also moves less in the tank
    pp = rep["spectra"]["pitch"]
    assert pp["m0_measured"] < pp["m0_simulated"]
    assert series["eta_simulated"].shape == (tm.size, 6)


def test_cli_tank_import_compare_and_plan(rig, tmp_path):
    import json

    from typer.testing import CliRunner

    from posmoor.cli.app import app
    from posmoor.vessel.io import load_vessel, save_vessel

    sc, vessel, _ = rig
    full = load_vessel(sc.vessel)
    DL = full.D_L.copy()
    DL[3, 3] *= 1.25  # hidden: roll damping 25 % higher
    truth = save_vessel(dataclasses.replace(full, D_L=DL), tmp_path / "truth.yaml")
    t = np.arange(0, 40, 0.02)
    x = _engine_decay(sc, t, 3, 4 * DEG, vessel=truth)[:, 3]
    _write_csv(tmp_path / "d.csv", {"Time": t, "Phi": x / DEG})
    mp = {
        "scale": 100,
        "test": "decay",
        "channels": {
            "time": {"channel": "Time", "unit": "s"},
            "roll": {"channel": "Phi", "unit": "deg"},
        },
    }
    (tmp_path / "d.yaml").write_text(yaml.safe_dump(mp))
    run = CliRunner().invoke
    r = run(
        app,
        [
            "tank",
            "import",
            str(tmp_path / "d.csv"),
            str(tmp_path / "d.yaml"),
            "-o",
            str(tmp_path / "d.nc"),
        ],
    )
    assert r.exit_code == 0, r.output
    r = run(
        app,
        [
            "tank",
            "compare",
            str(tmp_path / "d.nc"),
            "-o",
            str(tmp_path / "c.json"),
            "--heading-deg",
            "90",
            "--plot",
            str(tmp_path / "c.png"),
        ],
    )
    assert r.exit_code == 0, r.output
    assert (tmp_path / "c.png").read_bytes()[:4] == b"\x89PNG"
    rep = json.loads((tmp_path / "c.json").read_text())
    assert rep["path"] == "engine"
    M = vessel.M_RB + vessel.M_A
    w0 = np.sqrt(vessel.G[3, 3] / M[3, 3])
    dzeta = 0.25 * vessel.D_L[3, 3] / (2 * w0 * M[3, 3])
    assert rep["decay"]["roll"]["zeta_difference"] == pytest.approx(dzeta, rel=0.10)
    # the fast linear replay finds the same (roll has no quadratic damping to miss)
    r = run(
        app,
        ["tank", "compare", str(tmp_path / "d.nc"), "--linear", "-o", str(tmp_path / "l.json")],
    )
    assert r.exit_code == 0, r.output
    lin = json.loads((tmp_path / "l.json").read_text())
    assert lin["path"] == "linear"
    assert lin["decay"]["roll"]["zeta_difference"] == pytest.approx(dzeta, rel=0.10)
    # a mapping naming a channel the file lacks
    mp["channels"]["pitch"] = {"channel": "Theta", "unit": "deg"}
    (tmp_path / "bad.yaml").write_text(yaml.safe_dump(mp))
    r = run(
        app,
        [
            "tank",
            "import",
            str(tmp_path / "d.csv"),
            str(tmp_path / "bad.yaml"),
            "-o",
            str(tmp_path / "x.nc"),
        ],
    )
    assert r.exit_code == 2 and "Theta" in r.output
    # a plan beyond the wave maker
    plan = {"scale": 100, "water_depth": 100, "sea_states": [{"name": "storm", "hs": 20, "tp": 14}]}
    (tmp_path / "p.yaml").write_text(yaml.safe_dump(plan))
    r = run(app, ["tank", "plan", str(tmp_path / "p.yaml"), "-o", str(tmp_path / "p.json")])
    assert r.exit_code == 1 and "irregular limit" in r.output
    assert json.loads((tmp_path / "p.json").read_text())["violations"]
