"""Bad input of the ``hil`` section is refused before t = 0, naming the field and the rule."""

from __future__ import annotations

import socket

import pytest

from posmoor.errors import ScenarioError
from posmoor.simulation.engine import Simulation
from tests.hil.helpers import DATUM, free_port, hil_scenario

NMEA = {"datum_lat_deg": DATUM[0], "datum_lon_deg": DATUM[1]}


@pytest.mark.parametrize(
    ("hil", "words"),
    [
        ({"nmea": {**NMEA, "datum_lat_deg": 95.0}, "pacing": "none"}, ["datum_lat_deg", "95"]),
        ({"nmea": {**NMEA, "datum_lon_deg": -181.0}, "pacing": "none"}, ["datum_lon_deg"]),
        ({"nmea": {"datum_lon_deg": 2.0}, "pacing": "none"}, ["datum_lat_deg", "required"]),
        ({"nmea": {**NMEA, "host": "example.com"}, "pacing": "none"}, ["host", "IPv4"]),
        ({"nmea": {**NMEA, "port": 70000}, "pacing": "none"}, ["port", "65535"]),
        ({"nmea": {**NMEA, "start_utc": "yesterday"}, "pacing": "none"}, ["start_utc", "ISO"]),
        ({"nmea": {**NMEA, "sentences": ["gga", "gga"]}, "pacing": "none"}, ["repeats"]),
        ({"nmea": {**NMEA, "sentences": ["vtg"]}, "pacing": "none"}, ["sentences"]),
        (
            {"nmea": NMEA, "commands": {"period": 1.0, "watchdog_timeout": 0.5}},
            ["watchdog_timeout = 0.5", "period = 1.0", "watchdog_timeout > period"],
        ),
        ({"commands": {}}, ["lock-step", "hil.nmea"]),
        ({"nmea": {**NMEA, "port": 10111}, "commands": {}}, ["different ports"]),
        ({"pacing": "real-time", "speed": 0.0}, ["speed"]),
    ],
)
def test_bad_hil_fields_are_refused_with_field_and_rule(hil, words):
    with pytest.raises(ScenarioError) as err:
        hil_scenario(hil)
    text = str(err.value)
    for w in words:
        assert w in text, text


def test_port_in_use_is_a_clear_error_before_t0():
    holder = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    holder.bind(("127.0.0.1", 0))
    port = holder.getsockname()[1]
    sc = hil_scenario(
        {"pacing": "real-time", "nmea": NMEA, "commands": {"port": port}}, duration=2.0
    )
    sc.control.mode = "passive"
    with pytest.raises(ScenarioError) as err:
        Simulation(sc)
    holder.close()
    assert f"hil.commands.port = {port} on 127.0.0.1 is in use" in str(err.value)


def test_commands_refuse_posmoor_own_controller_and_a_missing_thruster_bank():
    sc = hil_scenario({"pacing": "none", "nmea": NMEA, "commands": {"port": free_port()}})
    with pytest.raises(ScenarioError, match="control.mode = 'pid\\+rpd'; allowed: passive"):
        Simulation(sc)
    sc.control.mode = "passive"
    sc.thrusters.enabled = False
    with pytest.raises(ScenarioError, match="thrusters.enabled: true"):
        Simulation(sc)


def test_nmea_needs_a_position_reference_and_pashr_a_6dof_one():
    sc = hil_scenario({"pacing": "none", "nmea": {**NMEA, "port": free_port()}})
    sc.sensors.position.dofs = "3dof"
    with pytest.raises(ScenarioError, match="pashr.*3dof"):
        Simulation(sc)
    sc.sensors.position.dofs = "6dof"
    sc.hil.nmea.interval = 0.6  # not a multiple of the sensor's 0.4 s
    with pytest.raises(ScenarioError, match="hil.nmea.interval = 0.6 s is not a whole multiple"):
        Simulation(sc)
