"""The documentation runs: the site builds with warnings as errors, the tutorial executes."""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]


def test_docs_site_builds_strict_with_the_api_reference(tmp_path):
    env = {**os.environ, "NO_MKDOCS_2_WARNING": "1"}
    r = subprocess.run(
        [sys.executable, "-m", "mkdocs", "build", "--strict", "-d", str(tmp_path / "site")],
        cwd=ROOT,
        capture_output=True,
        text=True,
        env=env,
        timeout=120,
        check=False,
    )
    assert r.returncode == 0, r.stdout + r.stderr
    site = tmp_path / "site"
    for page in ("tutorial-own-rig", "results", "closed-loop-study", "reliability-study"):
        assert (site / page / "index.html").is_file(), page
    # the API reference comes from the docstrings (units in brackets, numpydoc sections)
    api = (site / "api" / "simulation" / "index.html").read_text()
    assert "static_equilibrium" in api and "make_dataset" in api and "[m, rad]" in api
    assert "summary_statistics" in (site / "api" / "analysis" / "index.html").read_text()


def test_tutorial_runs(tmp_path, monkeypatch):
    text = (ROOT / "docs" / "tutorial-own-rig.md").read_text(encoding="utf-8")
    code = re.findall(r"^```python\n(.*?)^```", text, re.M | re.S)
    assert len(code) == 4
    monkeypatch.chdir(tmp_path)
    scope: dict = {}
    for block in code:
        exec(compile(block, "docs/tutorial-own-rig.md", "exec"), scope)  # noqa: S102
    # the files the tutorial wrote are the ones the run used
    assert scope["rig"].wind.frontal_area == 1.25 * 1890.8
    assert scope["spread"].n_lines == 12 and scope["sc"].vessel == "my-rig.yaml"
    res, eq = scope["res"], scope["eq"]
    assert res.completed and (tmp_path / "my-storm" / "results.nc").is_file()
    # the sea from the north pushes the rig south; the run settles near the equilibrium
    s = res.summary()
    assert eq.eta[0] < 0.0 and s["eta"]["surge"]["mean"] < 0.0
    assert abs(s["eta"]["surge"]["mean"] - eq.eta[0]) < 0.2 * abs(eq.eta[0])
    assert np.isfinite(s["line_tension_fairlead"]["1"]["max"])
