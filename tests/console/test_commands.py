"""Server-side validation of operator commands (issue 16 item 2): no arbitrary writes."""

from __future__ import annotations

import json

import pytest

from posmoor.console.commands import (
    MAX_MESSAGE_BYTES,
    BreakLine,
    CommandError,
    ConsoleLimits,
    SetSetpoint,
    parse_command,
)

LIM = ConsoleLimits(
    n_lines=8,
    modes=("passive", "damping", "positioning"),
    setpoint=True,
    setpoint_radius=10.0,
    origin=(0.0, 0.0),
)


def test_valid_commands_parse():
    c = parse_command('{"type": "break_line", "line": 3}', LIM)
    assert isinstance(c, BreakLine) and c.line == 3
    c = parse_command('{"type": "setpoint", "north": 6, "east": -8, "heading_deg": 5}', LIM)
    assert isinstance(c, SetSetpoint) and (c.north, c.east) == (6.0, -8.0)


@pytest.mark.parametrize(
    "msg, words",
    [
        # 14.1 m from the scenario's setpoint, 10 m allowed
        ({"type": "setpoint", "north": 10, "east": 10, "heading_deg": 0}, ["14.1 m", "10 m"]),
        ({"type": "setpoint", "north": 0, "east": 0, "heading_deg": 400}, ["heading_deg", "400"]),
        ({"type": "launch_missiles"}, ["unknown command", "launch_missiles"]),
        ({"type": "break_line", "line": 9}, ["break_line.line = 9", "1..8"]),
        ({"type": "break_line", "line": 0}, ["line = 0"]),
        ({"type": "mode", "mode": "dp-assist"}, ["'dp-assist'", "allowed"]),
        ({"type": "speed", "speed": -1}, ["speed.speed = -1"]),
        ({"type": "break_line", "line": 3, "plant.ml": 0}, ["plant.ml", "xtra"]),
        ({"line": 3}, ["'type'"]),
        ({"type": "setpoint", "north": "NaN", "east": 0, "heading_deg": 0}, ["north"]),
    ],
)
def test_refused_commands_name_field_value_and_allowed(msg, words):
    with pytest.raises(CommandError) as e:
        parse_command(json.dumps(msg), LIM)
    for w in words:
        assert w in str(e.value)


def test_oversize_and_malformed_messages_refused_before_parsing():
    with pytest.raises(CommandError, match=f"at most {MAX_MESSAGE_BYTES}"):
        parse_command('{"type": "stop", "x": "' + "a" * 100 * 2**20 + '"}', LIM)
    with pytest.raises(CommandError, match="not JSON"):
        parse_command("{type: stop", LIM)
    with pytest.raises(CommandError, match="object with a 'type'"):
        parse_command("[1, 2]", LIM)


def test_scenario_without_lines_or_modes_refuses_them():
    lim = ConsoleLimits()
    with pytest.raises(CommandError, match="no quasi-static lines"):
        parse_command('{"type": "break_line", "line": 1}', lim)
    with pytest.raises(CommandError, match="no operator modes"):
        parse_command('{"type": "mode", "mode": "passive"}', lim)
    with pytest.raises(CommandError, match="no reference model"):
        parse_command('{"type": "setpoint", "north": 0, "east": 0, "heading_deg": 0}', lim)


def test_controller_mode_flags_agree_with_the_supervisor_modes():
    from posmoor.console.session import MODE_FLAG
    from posmoor.control.blocks import MODE_DAMPING, MODE_PASSIVE

    assert MODE_FLAG["passive"] == MODE_PASSIVE
    assert MODE_FLAG["damping"] == MODE_DAMPING
