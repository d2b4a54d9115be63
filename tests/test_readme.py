"""Every code block of the README is executed or checked (issue 11 item 7).

``python`` blocks run as they are (in a scratch folder); ``yaml`` blocks are scenario sections
and must validate on top of the default scenario; ``sh`` blocks name ``make`` targets, which
must exist in the Makefile, and ``posmoor`` commands, whose ``--help`` must work (the synopsis
lines hold placeholders, so the commands themselves are run elsewhere: tests/test_cli.py).
"""

from __future__ import annotations

import re
from pathlib import Path

import pytest
import yaml
from typer.testing import CliRunner

ROOT = Path(__file__).resolve().parents[1]
FENCE = re.compile(r"^```(\w*)\n(.*?)^```", re.M | re.S)


def blocks(lang: str | None = None) -> list[str]:
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    found = [(m.group(1), m.group(2)) for m in FENCE.finditer(text)]
    return [code for lg, code in found if lang is None or lg == lang]


def test_readme_blocks_all_have_a_checked_language():
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    langs = [m.group(1) for m in FENCE.finditer(text)]
    assert langs and set(langs) <= {"python", "yaml", "sh"}, langs
    # no indented (unfenced) code blocks that would escape this test
    assert not re.search(r"\n\n {4}\S", text)


@pytest.mark.parametrize("code", blocks("python"))
def test_readme_python_blocks_run(code, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    scope: dict = {}
    exec(compile(code, "README.md", "exec"), scope)  # noqa: S102 (the README's own example)
    res = scope["res"]
    assert res.completed and (tmp_path / "out" / "results.nc").exists()
    s = res.summary()
    assert s["eta"]["surge"]["mean"] < 0.0  # pushed south by the storm from the north


@pytest.mark.parametrize("code", blocks("yaml"))
def test_readme_yaml_blocks_are_valid_scenario_sections(code):
    import posmoor
    from posmoor.scenario.models import Scenario

    section = yaml.safe_load(code)
    base = posmoor.load_scenario("default").model_dump(mode="json")
    Scenario.model_validate({**base, **section})


def test_readme_sh_blocks_name_real_targets_and_commands():
    from posmoor.cli import app

    makefile = (ROOT / "Makefile").read_text()
    targets = set(re.findall(r"^([\w-]+):", makefile, re.M))
    runner = CliRunner()
    seen = 0
    for code in blocks("sh"):
        for line in code.splitlines():
            words = line.split("#")[0].split()
            if not words:
                continue
            if words[0] == "make":
                assert words[1] in targets, line
            else:
                assert words[0] == "posmoor", line
                cmd = [w for w in words[1:3] if re.fullmatch(r"[a-z]+", w)]
                r = runner.invoke(app, [*cmd, "--help"])
                assert r.exit_code == 0, (line, r.output)
            seen += 1
    assert seen >= 10
