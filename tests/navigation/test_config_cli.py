"""Configuration errors and the ``posmoor observer`` command."""

import json

import numpy as np
import pytest
from pydantic import ValidationError
from typer.testing import CliRunner

from posmoor.cli.observer import app
from posmoor.constants import CONVENTIONS_HELP
from posmoor.navigation import ObserverConfig, build_blocks
from posmoor.navigation.observers import GyroRates
from posmoor.sensors import SensorsConfig
from posmoor.signals import open_bus
from posmoor.simulation.engine import build_plant
from tests.navigation.helpers import calm

runner = CliRunner()
LINEAR = [
    "--set",
    "mooring.type=linear",
    "--set",
    "mooring.layout=null",
    "--set",
    "mooring.natural_periods={surge: 166.4, sway: 157.6, yaw: 139.2}",
]


@pytest.fixture(scope="module")
def setup():
    sc = calm(duration=10.0)
    return sc, build_plant(sc, 10)


def test_block_order_and_gyro_rates(setup):
    sc, plant = setup
    blocks = build_blocks(
        SensorsConfig(gyro={"enabled": True}, wind={"enabled": True}),
        ObserverConfig(rate_source="gyro"),
        sc,
        plant,
    )
    assert [b.name for b in blocks] == [
        "position_reference",
        "gyro",
        "wind_sensor",
        "passive_observer",
        "gyro_rates",
    ]
    gr = blocks[-1]
    # the observer leaves nu_hat to the gyro-aided rates (one producer per signal)
    assert "nu_hat" not in blocks[-2].outputs and "nu_hat" in gr.outputs
    gyro = np.r_[np.nan, np.nan, np.nan, 0.1, 0.2, 0.3]
    bus = open_bus([gr], nu_hat_model=np.arange(6.0), y_gyro=gyro)
    gr.reset(0.0, bus)
    gr.update(0.0, bus)
    np.testing.assert_allclose(bus["nu_hat"], [0, 1, 2, 0.1, 0.2, 5])  # p, q replaced
    # first-order low-pass: lag atan(w / w_c) at w (exact ZOH discretisation)
    lp = GyroRates(cutoff=1.0, sample_time=0.01)
    b = open_bus([lp], nu_hat_model=np.zeros(6))
    lp.reset(0.0, b)
    t = np.arange(0, 60, 0.01)
    out = []
    for tk in t:
        b["y_gyro"] = np.r_[np.zeros(3), np.sin(tk), 0.0, 0.0]
        lp.update(tk, b)
        out.append(b["nu_hat"][3])
    s = t > 30
    a, c = np.linalg.lstsq(np.c_[np.sin(t[s]), np.cos(t[s])], np.array(out)[s], rcond=None)[0]
    assert abs(np.rad2deg(np.arctan2(-c, a)) - 45.0) < 0.5


def test_bad_input_names_field_value_and_allowed(setup):
    sc, plant = setup
    with pytest.raises(
        ValueError,
        match=r"sensors.position.sample_time = 0.1 s is shorter "
        r"than the simulation step dt = 0.2 s",
    ):
        build_blocks(SensorsConfig(position={"sample_time": 0.1}), ObserverConfig(), sc, plant)
    with pytest.raises(ValueError, match=r"observer.sample_time = 0.1 s"):
        build_blocks(SensorsConfig(), ObserverConfig(sample_time=0.1), sc, plant)
    with pytest.raises(ValueError, match="needs sensors.gyro.enabled"):
        build_blocks(SensorsConfig(), ObserverConfig(rate_source="gyro"), sc, plant)
    with pytest.raises(ValidationError, match=r"omega_c\.2[\s\S]*greater than 0"):
        ObserverConfig(omega_c=[1.0, 1.0, -1.0, 1.0, 1.0, 1.0])
    with pytest.raises(ValidationError, match=r"K4\.0[\s\S]*greater than 0"):
        ObserverConfig(raw={"K4": [0.0, 1, 1, 1, 1, 1]})
    with pytest.raises(ValidationError, match="Extra inputs"):
        ObserverConfig(knd="ekf")
    with pytest.raises(ValueError, match="heave: .*K3/K4"):
        build_blocks(
            SensorsConfig(), ObserverConfig(omega_b=[0.08, 0.08, 1e-5, 0.08, 0.08, 0.08]), sc, plant
        )


def test_cli_json_and_plot(tmp_path):
    png = tmp_path / "bode.png"
    r = runner.invoke(app, ["default", *LINEAR, "--json", "--plot", str(png)])
    assert r.exit_code == 0, r.output
    rep = json.loads(r.output)
    assert rep["ok"] and len(rep["dofs"]) == 6
    assert all(abs(d["phase_min_deg"]) < 90 and abs(d["phase_max_deg"]) < 90 for d in rep["dofs"])
    assert png.stat().st_size > 10_000


def test_cli_names_the_dof_that_breaks_eq_3_16():
    r = runner.invoke(app, ["default", *LINEAR, "--gain", "omega_c=[1.2, 1.2, 1.2, 1.2, 1.2, 0.6]"])
    print(r.output)
    assert r.exit_code == 1
    assert "yaw: omega_o = 0.8 rad/s is not below omega_c = 0.6 rad/s" in " ".join(r.output.split())
    r = runner.invoke(app, ["default", *LINEAR, "--gain", "zeta_n=[-1, 1, 1, 1, 1, 1]"])
    assert r.exit_code == 2 and "zeta_n" in r.output


def test_help_states_conventions():
    r = runner.invoke(app, ["--help"], terminal_width=200)
    assert "TOWARDS" in r.output and "NED" in r.output
    assert CONVENTIONS_HELP.split(";")[0][:30] in " ".join(r.output.split())
